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
