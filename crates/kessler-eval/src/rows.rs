use kessler_planners::scenario::SequenceError;
use serde::{Deserialize, Serialize};

/// One planner on one scenario (a row of `results.csv`), whatever the problem: the one results
/// schema. The first six columns are a contract: other tools read them by name. The objective
/// decides which metrics a row carries: `ttr_s` for the objectives that visit every object,
/// `weight` and `refuels` for those that choose a subset; the others are empty.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub scenario: String,
    /// The planner's spec as given (`ga`, `ga[population=50]`, …).
    pub planner: String,
    /// Time to rendezvous with every object, s (empty for a campaign).
    pub ttr_s: Option<f64>,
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
    /// The scenario's objective (`min-time`, `max-visits`, …; empty in older results: a tour).
    #[serde(default)]
    pub objective: Option<String>,
    /// Objects visited (empty in older results).
    #[serde(default)]
    pub visits: Option<usize>,
    /// Objects in the scenario (a campaign's candidates).
    #[serde(default)]
    pub candidates: Option<usize>,
    /// The visited weight: for the objectives that choose a subset.
    #[serde(default)]
    pub weight: Option<f64>,
    /// The last arrival, s after t0.
    #[serde(default)]
    pub end_s: Option<f64>,
    /// Depot stops: for the objectives that choose a subset.
    #[serde(default)]
    pub refuels: Option<usize>,
    /// `time-limit` when a limit stopped the search (empty otherwise).
    #[serde(default)]
    pub stopped_by: Option<String>,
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
        let objective = scenario.objective();
        let metrics = objective.metrics();
        if let Some(o) = &self.objective
            && o != objective.name()
        {
            return Err(format!(
                "objective {o:?}, but the scenario's is {objective}"
            ));
        }
        match (self.ttr_s, metrics.ttr) {
            (Some(t), true) => finite("ttr_s", t)?,
            (None, true) => return Err("ttr_s is empty".into()),
            (Some(t), false) => {
                return Err(format!(
                    "ttr_s = {t}, but a campaign ({objective}) has no time to visit every object"
                ));
            }
            (None, false) => {}
        }
        finite("total_dv_km_s", self.total_dv_km_s)?;
        finite("exec_s", self.exec_s)?;
        for (name, x) in [
            ("oracle_s", self.oracle_s),
            ("disturbed_ttr_s", self.disturbed_ttr_s),
            ("weight", self.weight),
            ("end_s", self.end_s),
        ] {
            if let Some(x) = x {
                finite(name, x)?;
            }
        }
        let norads: Vec<kessler_orbits::NoradId> = self
            .sequence
            .split_whitespace()
            .map(|t| {
                t.parse()
                    .map_err(|_| format!("sequence: {t:?} is not a NORAD id"))
            })
            .collect::<Result<_, _>>()?;
        let objects = scenario.objects().len();
        if let Some(c) = self.candidates
            && c != objects
        {
            return Err(format!(
                "candidates = {c}, but the scenario has {objects} objects"
            ));
        }
        // An empty campaign is a valid plan.
        if !norads.is_empty() || objective.visits_all() {
            self.check_sequence(scenario, &norads)?;
        }
        if !objective.visits_all() {
            self.check_campaign(scenario, norads.len())?;
        }
        if let Some(v) = self.visits
            && v != norads.len()
        {
            return Err(format!(
                "visits = {v}, but the sequence names {} objects",
                norads.len()
            ));
        }
        Ok(())
    }

    /// A campaign's row carries its figures, and they are possible under its rules: the weight
    /// of its visits (their count for `max-visits`), the last arrival by the horizon, no depot
    /// stop without a depot, no more Δv than a budget per refuel.
    fn check_campaign(
        &self,
        scenario: &kessler_planners::scenario::Scenario,
        visits: usize,
    ) -> Result<(), String> {
        let missing = |name: &str| format!("{name} is empty (a campaign's row carries it)");
        let (Some(weight), Some(end_s), Some(refuels)) = (self.weight, self.end_s, self.refuels)
        else {
            return Err(missing("weight, end_s or refuels"));
        };
        if self.visits.is_none() {
            return Err(missing("visits"));
        }
        let rules = scenario.rules();
        if !rules.objective.weighted() && weight != visits as f64 {
            return Err(format!(
                "weight = {weight} for {visits} visits, but {} counts every object as 1",
                rules.objective
            ));
        }
        if end_s > rules.horizon_s {
            return Err(format!(
                "end_s = {end_s} is after the horizon of {} s",
                rules.horizon_s
            ));
        }
        if refuels > 0 && rules.refuel.is_none() {
            return Err(format!(
                "refuels = {refuels}, but the scenario has no depot"
            ));
        }
        // Each refuel restores the budget: at most one budget per leg of refuels.
        let most = rules.dv_budget_km_s * (refuels + 1) as f64;
        if self.total_dv_km_s > most * (1.0 + 1e-12) {
            return Err(format!(
                "total_dv_km_s = {} is more than {} refuel(s) of a {} km/s budget allow",
                self.total_dv_km_s, refuels, rules.dv_budget_km_s
            ));
        }
        Ok(())
    }

    /// The sequence names the scenario's objects, each once (every one of them when the
    /// objective visits every object).
    fn check_sequence(
        &self,
        scenario: &kessler_planners::scenario::Scenario,
        norads: &[kessler_orbits::NoradId],
    ) -> Result<(), String> {
        scenario
            .order_of(norads, !scenario.objective().visits_all())
            .map_err(|e| match e {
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

    /// The TTR of a tour's row (NaN for a campaign's, which has none): for the tour tables.
    pub fn ttr(&self) -> f64 {
        self.ttr_s.unwrap_or(f64::NAN)
    }
}
