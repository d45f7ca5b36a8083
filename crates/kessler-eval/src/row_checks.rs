//! What a result row may claim, checked the same way by a resumed evaluation and by merge:
//! proofs and disturbance columns its planner can have produced, a proof no other row of the
//! same scenario beats, and every row re-flown on its scenario.

use kessler_planners::scenario::AnyScenario;

use crate::rows::ResultRow;

/// What a row claims that its planner cannot have done, if anything: a proof from a planner
/// that never proves an optimum, disturbance columns other than the run's (evaluate's resume
/// and merge ask the same).
pub(crate) fn claims_error(
    r: &ResultRow,
    planner: &dyn kessler_planners::Planner,
    disturbed: bool,
) -> Option<String> {
    if r.proven.is_some() && !planner.proves_optimality() {
        return Some(format!(
            "proven = {}, but {} never proves an optimum",
            r.proven.unwrap_or_default(),
            r.planner
        ));
    }
    disturbance_error(r, disturbed, planner.replans_online())
}

/// Re-flies rows on their scenarios ([`ResultRow::refly`]), each scenario's problem built
/// once (its legs then cached across the rows of that scenario).
#[derive(Default)]
pub(crate) struct Reflights {
    problems: std::collections::HashMap<usize, kessler_planners::Problem>,
}

impl Reflights {
    /// Re-flies `r` on `scenario` (number `index` of the run).
    pub(crate) fn check(
        &mut self,
        r: &ResultRow,
        index: usize,
        scenario: &AnyScenario,
    ) -> Result<(), String> {
        let problem = match self.problems.entry(index) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(scenario.problem().map_err(|e| e.to_string())?)
            }
        };
        match scenario {
            AnyScenario::Legs(s) => r.refly(s, problem),
            AnyScenario::Fleet(_) => crate::fleet_rows::refly(r, problem),
        }
    }
}

/// Whether `r` is a complete, possible result on `scenario`, of either kind
/// ([`ResultRow::check`] for a tour or campaign, its fleet twin for a fleet).
pub(crate) fn check_row(r: &ResultRow, scenario: &AnyScenario) -> Result<(), String> {
    match scenario {
        AnyScenario::Legs(s) => r.check(s),
        AnyScenario::Fleet(f) => crate::fleet_rows::check(r, f),
    }
}

/// What is wrong with a row's disturbance columns, if anything: a run without `--disturb`
/// has none; with it, `replanned` says whether the planner re-plans online.
pub(crate) fn disturbance_error(r: &ResultRow, disturbed: bool, online: bool) -> Option<String> {
    match (disturbed, r.disturbed_ttr_s, r.replanned) {
        (false, None, None) | (true, None, None) => None,
        (false, ..) => Some(
            "disturbed_ttr_s or replanned is set, but the run had no disturbance (--disturb)"
                .into(),
        ),
        (true, Some(_), Some(re)) if re == online => None,
        (true, Some(_), Some(re)) => Some(format!(
            "replanned = {re}, but the planner {} re-plan online",
            if online { "does" } else { "does not" }
        )),
        (true, ..) => Some("disturbed_ttr_s and replanned go together".into()),
    }
}

/// The first row that claims a proven optimum which another row of the same scenario beats
/// (its index and why): a proof that a plan of the same problem refutes was edited.
pub(crate) fn beaten_proof(
    rows: &[ResultRow],
    objective_of: impl Fn(&str) -> Option<kessler_planners::Objective>,
) -> Option<(usize, String)> {
    // The objective's first criterion only: a proof is of the best TTR, Δv or weight; ties
    // on it are broken differently by different searches.
    let better = |objective: kessler_planners::Objective, o: &ResultRow, r: &ResultRow| {
        let time = |x: &ResultRow| x.end_s.or(x.ttr_s).unwrap_or(0.0);
        match objective {
            kessler_planners::Objective::MinTime => time(o) < time(r) * (1.0 - 1e-12),
            kessler_planners::Objective::MinDv => o.total_dv_km_s < r.total_dv_km_s * (1.0 - 1e-12),
            _ => {
                o.weight.unwrap_or(0.0)
                    > r.weight.unwrap_or(0.0) + kessler_planners::objective::WEIGHT_TIE
            }
        }
    };
    for (i, r) in rows.iter().enumerate() {
        if r.proven != Some(true) {
            continue;
        }
        if r.stopped_by.is_some() {
            return Some((
                i,
                format!(
                    "proven = true, but stopped_by = {}: a stopped search proves nothing",
                    r.stopped_by.as_deref().unwrap_or_default()
                ),
            ));
        }
        let objective = objective_of(&r.scenario)?;
        if let Some(other) = rows
            .iter()
            .find(|o| o.scenario == r.scenario && better(objective, o, r))
        {
            return Some((
                i,
                format!(
                    "proven = true, but {} planned a better {} on {}",
                    other.planner, objective, r.scenario
                ),
            ));
        }
    }
    None
}

#[cfg(test)]
mod proof_tests {
    use super::*;
    use kessler_planners::Objective;

    fn row(planner: &str, weight: f64, proven: Option<bool>) -> ResultRow {
        ResultRow {
            scenario: "s".into(),
            planner: planner.into(),
            weight: Some(weight),
            proven,
            ..ResultRow::default()
        }
    }

    #[test]
    fn a_proof_that_another_plan_refutes_is_refused() {
        let of = |_: &str| Some(Objective::MaxVisits);
        let rows = vec![row("greedy", 2.0, None), row("exact", 1.0, Some(true))];
        let (i, m) = beaten_proof(&rows, of).unwrap();
        assert_eq!(i, 1);
        assert!(m.contains("greedy planned a better"), "{m}");
        // A tie, or a better plan that claims no proof against an unproven one: fine.
        let rows = vec![row("greedy", 2.0, None), row("exact", 2.0, Some(true))];
        assert!(beaten_proof(&rows, of).is_none());
        let rows = vec![row("greedy", 2.0, None), row("exact", 1.0, Some(false))];
        assert!(beaten_proof(&rows, of).is_none());
        // A proof from a search that a limit stopped.
        let mut stopped = row("exact", 2.0, Some(true));
        stopped.stopped_by = Some("time-limit".into());
        assert!(
            beaten_proof(&[stopped], of)
                .unwrap()
                .1
                .contains("stopped_by")
        );
    }

    #[test]
    fn disturbance_columns_belong_to_disturbed_runs() {
        let mut r = row("greedy", 1.0, None);
        assert!(disturbance_error(&r, false, true).is_none());
        r.disturbed_ttr_s = Some(5.0);
        r.replanned = Some(true);
        assert!(
            disturbance_error(&r, false, true)
                .unwrap()
                .contains("no disturbance")
        );
        assert!(disturbance_error(&r, true, true).is_none());
        assert!(
            disturbance_error(&r, true, false)
                .unwrap()
                .contains("does not")
        );
        r.replanned = None;
        assert!(disturbance_error(&r, true, true).is_some());
    }
}
