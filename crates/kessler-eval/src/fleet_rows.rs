//! A fleet's result rows (objective `min-cost`): the sequence is the fleet's stops with their
//! epochs — `launch` before each mission, `ID@T/R` per target (T: the rendezvous epoch, s
//! after the window's start; R: the final arc's revolutions), what `kessler score --sequence`
//! takes — so that a row is re-flown by `Problem::fly_fleet` exactly as any other row is by
//! `Problem::fly`.

use kessler_planners::fleet::{FleetStop, parse_fleet_stops};
use kessler_planners::scenario::FleetScenario;
use kessler_planners::{Dest, Problem};
use kessler_transfers::Leg;

use crate::rows::{ResultRow, finite, same};

/// A fleet plan's stops as a row's sequence.
pub(crate) fn fleet_sequence(norads: &[u32], stops: &[(Dest, Leg)]) -> String {
    stops
        .iter()
        .map(|(d, l)| match d {
            Dest::Launch => "launch".to_string(),
            Dest::Object(i) => format!("{}@{}/{}", norads[*i], l.arrive_s, l.revs),
            Dest::Depot => "depot".to_string(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The row's stops on `problem` (a fleet's).
fn stops(r: &ResultRow, problem: &Problem) -> Result<Vec<FleetStop>, String> {
    let fleet = problem
        .fleet_problem()
        .ok_or_else(|| "the scenario is not a fleet".to_string())?;
    parse_fleet_stops(&r.sequence, fleet, None)
        .map_err(|e| format!("sequence: {e} (scenario {})", r.scenario))
}

/// A fleet row carries its cost and missions, visits every target, and no tour or campaign
/// figure.
pub(crate) fn check(r: &ResultRow, scenario: &FleetScenario) -> Result<(), String> {
    if let Some(o) = &r.objective
        && o != "min-cost"
    {
        return Err(format!("objective {o:?}, but the scenario's is min-cost"));
    }
    if r.ttr_s.is_some() || r.weight.is_some() || r.refuels.is_some() {
        return Err("ttr_s, weight or refuels is set, but a fleet (min-cost) has none".into());
    }
    let (Some(cost), Some(_)) = (r.cost_meur, r.missions) else {
        return Err("cost_meur or missions is empty (a fleet's row carries them)".into());
    };
    finite("cost_meur", cost)?;
    let targets = scenario.fleet().targets.len();
    if let Some(c) = r.candidates
        && c != targets
    {
        return Err(format!(
            "candidates = {c}, but the scenario has {targets} targets"
        ));
    }
    if let Some(v) = r.visits
        && v != targets
    {
        return Err(format!(
            "visits = {v}, but a fleet removes every one of its {targets} targets"
        ));
    }
    r.check_alone()
}

/// Re-flies a fleet row on its problem: its cost, Δv, visits and missions are the flight's.
pub(crate) fn refly(r: &ResultRow, problem: &Problem) -> Result<(), String> {
    let given = stops(r, problem)?;
    let flight = problem
        .fly_fleet(&given, false)
        .map_err(|e| format!("the sequence does not fly: {e}"))?;
    let differs = |name: &str, row: f64, flown: f64| {
        (!same(row, flown)).then(|| format!("{name} = {row}, but the sequence flies to {flown}"))
    };
    let checks = [
        r.cost_meur
            .and_then(|c| differs("cost_meur", c, flight.cost_meur)),
        differs("total_dv_km_s", r.total_dv_km_s, flight.dv_km_s),
        r.end_s.and_then(|e| differs("end_s", e, flight.end_s)),
        r.missions
            .and_then(|m| differs("missions", m as f64, flight.missions.len() as f64)),
    ];
    match checks.into_iter().flatten().next() {
        Some(m) => Err(m),
        None => Ok(()),
    }
}
