//! What `plan` and `score` print for every kind of scenario: the legs table, the plans as
//! JSON with their scenario, the planners that failed.

use anyhow::{Result, bail};
use kessler_planfile::LegJson;
use serde::Serialize;

use crate::output::emit_json;

pub(crate) fn legs_table(legs: &[LegJson]) -> String {
    let mut s = format!(
        "  {:>8} {:>8} {:>24} {:>24} {:>9} {:>9} {:>4} {:>9}\n",
        "from", "to", "depart (UTC)", "arrive (UTC)", "wait_s", "tof_s", "revs", "dv_km_s"
    );
    for l in legs {
        s += &format!(
            "  {:>8} {:>8} {:>24} {:>24} {:>9.1} {:>9.1} {:>4} {:>9.4}\n",
            l.from, l.to, l.depart_utc, l.arrive_utc, l.wait_s, l.tof_s, l.revs, l.dv_km_s
        );
    }
    s
}

/// `plan --json` of plans of any kind, with their scenario file's text (of either kind).
pub(crate) fn emit_plans_json_text<T: Serialize>(
    plans: &[T],
    errors: &[String],
    scenario: &str,
) -> Result<()> {
    #[derive(Serialize)]
    struct Out<'a, T> {
        plans: &'a [T],
        #[serde(skip_serializing_if = "<[String]>::is_empty")]
        errors: &'a [String],
        scenario: serde_json::Value,
    }
    let scenario = serde_json::from_str(scenario)?;
    emit_json(&Out {
        plans,
        errors,
        scenario,
    })
}

/// Every planner's failure on stderr, and a non-zero exit when there was one.
pub(crate) fn report_failures(failures: &[String], planners: usize) -> Result<()> {
    for f in failures {
        eprintln!("error: {f}");
    }
    if !failures.is_empty() {
        bail!("{} of {planners} planner(s) found no plan", failures.len());
    }
    Ok(())
}
