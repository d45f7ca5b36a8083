use kessler_orbits::display::shown;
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
    /// A fleet's cost, MEUR (`min-cost`; empty otherwise).
    #[serde(default)]
    pub cost_meur: Option<f64>,
    /// A fleet's missions (`min-cost`; empty otherwise).
    #[serde(default)]
    pub missions: Option<usize>,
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

/// `x` as a figure of a result: finite and non-negative.
pub(crate) fn finite(name: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(format!(
            "{name} = {} is not a finite, non-negative number",
            shown(x)
        ))
    }
}

/// Beyond these no plan goes (a tour of a thousand objects takes years, not 30; a thousand
/// legs of 10 km/s make 1e4 km/s; no plan is computed for four months): a figure past them was
/// edited, and would overflow the statistics.
const MOST: [(&str, f64); 7] = [
    ("ttr_s", 1e9),
    ("end_s", 1e9),
    ("disturbed_ttr_s", 1e9),
    ("total_dv_km_s", 1e4),
    ("exec_s", 1e7),
    ("oracle_s", 1e7),
    ("weight", 1e9),
];

/// A metric of `rows` and of `base`'s row of the same scenario, for the scenarios both
/// planned: (this planner's values, the base's), in `rows`' order.
pub(crate) fn paired_values(
    rows: &[&ResultRow],
    base: &[&ResultRow],
    metric: impl Fn(&ResultRow) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    rows.iter()
        .filter_map(|r| {
            let q = base.iter().find(|q| q.scenario == r.scenario)?;
            Some((metric(r), metric(q)))
        })
        .unzip()
}

/// Whether two figures of the same flight agree (they are computed by the same code, so only
/// a text round trip separates them).
pub(crate) fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-9
}

impl ResultRow {
    /// Every figure finite, non-negative and within what any plan has.
    fn check_figures(&self) -> Result<(), String> {
        for (name, x) in [
            ("ttr_s", self.ttr_s),
            ("total_dv_km_s", Some(self.total_dv_km_s)),
            ("exec_s", Some(self.exec_s)),
            ("oracle_s", self.oracle_s),
            ("disturbed_ttr_s", self.disturbed_ttr_s),
            ("weight", self.weight),
            ("end_s", self.end_s),
            ("cost_meur", self.cost_meur),
        ] {
            if let Some(x) = x {
                finite(name, x)?;
                if let Some((_, most)) = MOST.iter().find(|(n, _)| *n == name)
                    && x > *most
                {
                    return Err(format!(
                        "{name} = {} is more than any plan has ({})",
                        shown(x),
                        shown(*most)
                    ));
                }
            }
        }
        Ok(())
    }

    /// What can be checked of a row without its scenario: every figure finite and
    /// non-negative, the sequence NORAD ids and `depot`s, `visits` and `refuels` its counts, a
    /// tour's TTR its last arrival, a `max-visits` weight its visits. The message says what is
    /// wrong.
    pub fn check_alone(&self) -> Result<(), String> {
        self.check_figures()?;
        use kessler_planners::Limit;
        if let Some(by) = &self.stopped_by {
            let names =
                [Limit::TimeLimit, Limit::LegBudget, Limit::EvaluationBudget].map(Limit::name);
            if !names.contains(&by.as_str()) {
                return Err(format!(
                    "stopped_by = {by:?} is none of the limits a planner reports ({})",
                    names.join(", ")
                ));
            }
        }
        if let Some(o) = self.oracle_s
            && o > self.exec_s
        {
            return Err(format!(
                "oracle_s = {} is more than exec_s = {}, of which it is a part",
                shown(o),
                shown(self.exec_s)
            ));
        }
        let canonical = self
            .sequence
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        if canonical != self.sequence {
            return Err(format!(
                "sequence {:?} is not as kessler writes it ({canonical:?})",
                self.sequence
            ));
        }
        let (objects, depots, launches) = self.stop_counts()?;
        if let Some(m) = self.missions
            && m != launches
        {
            return Err(format!(
                "missions = {m}, but the sequence has {launches} launch(es)"
            ));
        }
        if let Some(v) = self.visits
            && v != objects
        {
            return Err(format!(
                "visits = {v}, but the sequence names {objects} objects"
            ));
        }
        if let Some(r) = self.refuels
            && r != depots
        {
            return Err(format!(
                "refuels = {r}, but the sequence has {depots} depot stop(s)"
            ));
        }
        if let (Some(t), Some(e)) = (self.ttr_s, self.end_s)
            && !same(t, e)
        {
            return Err(format!(
                "ttr_s = {t}, but the last arrival (end_s) is {e}: a tour's TTR is its last arrival"
            ));
        }
        if self.objective.as_deref() == Some("max-visits")
            && let Some(w) = self.weight
            && w != objects as f64
        {
            return Err(format!(
                "weight = {w} for {objects} visits, but max-visits counts every object as 1"
            ));
        }
        Ok(())
    }

    /// The sequence's objects, depot stops and launches; an error names a token that is
    /// none of them.
    fn stop_counts(&self) -> Result<(usize, usize, usize), String> {
        let (mut objects, mut depots, mut launches) = (0, 0, 0);
        for t in self.sequence.split_whitespace() {
            if t == "depot" {
                depots += 1;
            } else if t == "launch" {
                launches += 1;
            } else if t.parse::<kessler_orbits::NoradId>().is_ok()
                || kessler_planners::fleet::parse_stop_token(t, None).is_ok()
            {
                objects += 1;
            } else {
                return Err(format!(
                    "sequence: {t:?} is neither a NORAD id, `depot`, `launch` nor a fleet's ID@T/R"
                ));
            }
        }
        Ok((objects, depots, launches))
    }

    /// Flies the row's stops on `problem` (its scenario's) and checks that the row's figures
    /// are the flight's: TTR, Δv, last arrival, visits, weight, refuels. A sequence that does
    /// not fly, or figures edited after the run, are an error naming the difference.
    /// The row's `sequence` as stops of `scenario` (NORAD ids and `depot`, as kessler writes
    /// them).
    pub fn stops(
        &self,
        scenario: &kessler_planners::scenario::Scenario,
    ) -> Result<Vec<kessler_planners::Dest>, String> {
        let mut stops = Vec::new();
        for t in self.sequence.split_whitespace() {
            if t == "depot" {
                stops.push(kessler_planners::Dest::Depot);
                continue;
            }
            let n: kessler_orbits::NoradId = t
                .parse()
                .map_err(|_| format!("sequence: {t:?} is neither a NORAD id nor `depot`"))?;
            let i = scenario
                .objects()
                .iter()
                .position(|o| o.norad == n)
                .ok_or_else(|| {
                    format!("sequence: NORAD {n} is not in scenario {}", self.scenario)
                })?;
            stops.push(kessler_planners::Dest::Object(i));
        }
        Ok(stops)
    }

    pub fn refly(
        &self,
        scenario: &kessler_planners::scenario::Scenario,
        problem: &kessler_planners::Problem,
    ) -> Result<(), String> {
        let stops = self.stops(scenario)?;
        let flight = problem
            .fly(&stops, !problem.objective().visits_all())
            .map_err(|e| format!("the sequence does not fly: {e}"))?;
        let differs = |name: &str, row: f64, flown: f64| {
            (!same(row, flown)).then(|| {
                format!(
                    "{name} = {}, but the sequence flies to {}",
                    shown(row),
                    shown(flown)
                )
            })
        };
        let checks = [
            self.ttr_s.and_then(|t| differs("ttr_s", t, flight.end_s)),
            differs("total_dv_km_s", self.total_dv_km_s, flight.dv_km_s),
            self.end_s.and_then(|e| differs("end_s", e, flight.end_s)),
            self.weight
                .and_then(|w| differs("weight", w, flight.weight)),
            self.visits
                .and_then(|v| differs("visits", v as f64, flight.visits as f64)),
            self.refuels
                .and_then(|r| differs("refuels", r as f64, flight.refuels as f64)),
        ];
        match checks.into_iter().flatten().next() {
            Some(m) => Err(m),
            None => Ok(()),
        }
    }

    /// Whether the row is a complete, possible result on `scenario`: [`ResultRow::check_alone`]
    /// and a sequence that visits each of its objects once (every one for a tour), within the
    /// campaign's rules. The message says what is wrong.
    pub fn check(&self, scenario: &kessler_planners::scenario::Scenario) -> Result<(), String> {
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
        let depots = self
            .sequence
            .split_whitespace()
            .filter(|t| *t == "depot")
            .count();
        let norads: Vec<kessler_orbits::NoradId> = self
            .sequence
            .split_whitespace()
            .filter(|t| *t != "depot")
            .map(|t| {
                t.parse()
                    .map_err(|_| format!("sequence: {t:?} is neither a NORAD id nor `depot`"))
            })
            .collect::<Result<_, _>>()?;
        if depots > 0 && scenario.rules().refuel.is_none() {
            return Err(format!(
                "sequence has {depots} depot stop(s), but the scenario has no depot"
            ));
        }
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
        // What holds of any row, after what names the scenario (the clearer message).
        self.check_alone()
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
