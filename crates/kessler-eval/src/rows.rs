use kessler_planners::scenario::SequenceError;
use serde::{Deserialize, Serialize};

/// One planner on one scenario (a row of `results.csv`). The first six columns are a
/// contract: other tools read them by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub scenario: String,
    /// The planner's spec as given (`ga`, `ga[population=50]`, …).
    pub planner: String,
    pub ttr_s: f64,
    pub total_dv_km_s: f64,
    /// Wall time from start to complete sequence, legs included, s.
    pub exec_s: f64,
    /// NORAD ids in visiting order, space-separated.
    pub sequence: String,
    /// With `--disturb`: the TTR when removals take longer than planned.
    #[serde(default)]
    pub disturbed_ttr_s: Option<f64>,
    /// With `--disturb`: whether the planner re-planned after each rendezvous (online) or its
    /// plan was flown as made.
    #[serde(default)]
    pub replanned: Option<bool>,
    /// Whether the planner proved its tour optimal (exact planners; empty otherwise).
    #[serde(default)]
    pub proven: Option<bool>,
    /// Of `exec_s`, the time to build the leg oracle, s (empty in results of older versions).
    #[serde(default)]
    pub oracle_s: Option<f64>,
}

/// A planner that returned no plan for a scenario (a row of `failures.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureRow {
    pub scenario: String,
    pub planner: String,
    pub error: String,
}

impl std::fmt::Display for FailureRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} / {}: {}", self.scenario, self.planner, self.error)
    }
}

impl ResultRow {
    /// Whether the row is a complete, possible result on `scenario`: finite, non-negative
    /// numbers and a sequence that visits each of its objects once. The message says what is
    /// wrong.
    pub fn check(&self, scenario: &kessler_planners::scenario::Scenario) -> Result<(), String> {
        let finite = |name: &str, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {x} is not a finite, non-negative number"))
            }
        };
        finite("ttr_s", self.ttr_s)?;
        finite("total_dv_km_s", self.total_dv_km_s)?;
        finite("exec_s", self.exec_s)?;
        if let Some(o) = self.oracle_s {
            finite("oracle_s", o)?;
        }
        if let Some(d) = self.disturbed_ttr_s {
            finite("disturbed_ttr_s", d)?;
        }
        let norads: Vec<kessler_orbits::NoradId> = self
            .sequence
            .split_whitespace()
            .map(|t| {
                t.parse()
                    .map_err(|_| format!("sequence: {t:?} is not a NORAD id"))
            })
            .collect::<Result<_, _>>()?;
        scenario.order_of(&norads, false).map_err(|e| match e {
            SequenceError::Unknown(ids) => format!(
                "sequence names objects that are not in scenario {}: {}",
                self.scenario,
                ids.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            e => format!("sequence {e}"),
        })?;
        Ok(())
    }
}
