//! A `plan --json` file read back (`kessler view`, `kessler export`): its scenario and its
//! plans, each re-flown on the scenario so that what is drawn or exported is what kessler
//! flies, and refused when the file's figures are not.
//!
//! Accepted shapes: `plan --json`'s `{"plans": [...], "scenario": {...}}`; the same without
//! `scenario` (older files) with the scenario given apart; one plan object (`score --json`,
//! or one element of `plans`) with the scenario given apart.

use std::path::Path;

use kessler_planners::scenario::Scenario;
use kessler_planners::{Dest, Flight, Problem};
use serde::Deserialize;
use serde_json::Value;

/// Why a plan file cannot be shown or exported.
#[derive(Debug, thiserror::Error)]
pub enum PlanFileError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: not a plan file ({message})")]
    Shape { path: String, message: String },
    #[error(
        "{path} holds no scenario (a file from an older `plan --json`, or one plan): give the scenario with --scenario"
    )]
    NoScenario { path: String },
    #[error("{path}: its scenario: {message}")]
    Scenario { path: String, message: String },
    #[error("{path}: plan {index} ({planner}): {message}")]
    Plan {
        path: String,
        index: usize,
        planner: String,
        message: String,
    },
    #[error("{path} has no plans")]
    Empty { path: String },
}

/// One plan of the file, re-flown.
#[derive(Debug)]
pub struct FlownPlan {
    /// The planner as the file names it (`plan 1` when it names none).
    pub planner: String,
    pub stops: Vec<Dest>,
    pub flight: Flight,
}

/// A plan file: its scenario, the problem every plan was re-flown on, and the plans.
#[derive(Debug)]
pub struct PlanFile {
    pub scenario: Scenario,
    pub problem: Problem,
    pub plans: Vec<FlownPlan>,
}

#[derive(Deserialize)]
struct PlanEntry {
    #[serde(default)]
    planner: Option<String>,
    sequence: Vec<Value>,
    #[serde(default)]
    total_dv_km_s: Option<f64>,
    #[serde(default)]
    end_s: Option<f64>,
}

/// Figures of the file and of the re-flight agree to within this (the JSON's 17 digits hold
/// far more; a hand-edited or foreign file does not).
const AGREE: f64 = 1e-6;

/// Reads `path`; `scenario` (from `--scenario`) replaces the file's own.
pub fn read_plan_file(path: &Path, scenario: Option<Scenario>) -> Result<PlanFile, PlanFileError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| PlanFileError::Read {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    // A byte-order mark (some editors write one) is not JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let value: Value = serde_json::from_str(text).map_err(|e| PlanFileError::Shape {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    let shape = |message: &str| PlanFileError::Shape {
        path: shown.clone(),
        message: message.into(),
    };
    let (entries, embedded) = match &value {
        Value::Object(map) if map.contains_key("plans") => {
            let plans = map
                .get("plans")
                .and_then(Value::as_array)
                .ok_or_else(|| shape("`plans` must be a list"))?;
            (plans.clone(), map.get("scenario").cloned())
        }
        Value::Object(map) if map.contains_key("sequence") => (vec![value.clone()], None),
        _ => {
            return Err(shape(
                "expected the output of `kessler plan --json` (an object with `plans`) or one plan (an object with `sequence`)",
            ));
        }
    };
    if entries.is_empty() {
        return Err(PlanFileError::Empty { path: shown });
    }
    let scenario = match (scenario, embedded) {
        (Some(s), _) => s,
        (None, Some(v)) => Scenario::from_json(&v.to_string(), &format!("{shown} (scenario)"))
            .map_err(|e| PlanFileError::Scenario {
                path: shown.clone(),
                message: e.to_string(),
            })?,
        (None, None) => return Err(PlanFileError::NoScenario { path: shown }),
    };
    let problem = scenario.problem().map_err(|e| PlanFileError::Scenario {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    let mut plans = Vec::with_capacity(entries.len());
    for (k, raw) in entries.into_iter().enumerate() {
        let index = k + 1;
        let named = raw
            .get("planner")
            .and_then(Value::as_str)
            .map_or_else(|| format!("plan {index}"), str::to_string);
        let entry: PlanEntry = serde_json::from_value(raw).map_err(|e| PlanFileError::Plan {
            path: shown.clone(),
            index,
            planner: named.clone(),
            message: e.to_string(),
        })?;
        let planner = entry
            .planner
            .clone()
            .unwrap_or_else(|| format!("plan {index}"));
        let fail = |message: String| PlanFileError::Plan {
            path: shown.clone(),
            index,
            planner: planner.clone(),
            message,
        };
        let stops = parse_sequence(&entry.sequence, &scenario).map_err(fail)?;
        let flight = problem
            .fly(&stops, true)
            .map_err(|e| fail(format!("does not fly on this scenario: {e}")))?;
        let agree = |a: f64, b: f64| (a - b).abs() <= AGREE * (1.0 + b.abs());
        if let Some(dv) = entry.total_dv_km_s
            && !agree(flight.dv_km_s, dv)
        {
            return Err(fail(format!(
                "the file says total_dv_km_s {dv} but its sequence flies {} km/s on this scenario: the plan was made on another scenario or edited",
                flight.dv_km_s
            )));
        }
        if let Some(end) = entry.end_s
            && !agree(flight.end_s, end)
        {
            return Err(fail(format!(
                "the file says end_s {end} but its sequence ends at {} s on this scenario: the plan was made on another scenario or edited",
                flight.end_s
            )));
        }
        plans.push(FlownPlan {
            planner,
            stops,
            flight,
        });
    }
    Ok(PlanFile {
        scenario,
        problem,
        plans,
    })
}

/// A plan's `sequence`: NORAD ids of the scenario and `"depot"`.
fn parse_sequence(sequence: &[Value], scenario: &Scenario) -> Result<Vec<Dest>, String> {
    sequence
        .iter()
        .enumerate()
        .map(|(k, v)| match v {
            Value::String(s) if s.eq_ignore_ascii_case("depot") => Ok(Dest::Depot),
            Value::Number(n) => n
                .as_u64()
                .and_then(|n| {
                    scenario
                        .objects()
                        .iter()
                        .position(|o| u64::from(o.norad) == n)
                })
                .map(Dest::Object)
                .ok_or_else(|| format!("sequence[{k}] = {n} is not a NORAD id of the scenario")),
            other => Err(format!(
                "sequence[{k}] = {other} is neither a NORAD id nor \"depot\""
            )),
        })
        .collect()
}
