//! Planning and scoring from Python: the registry, `plan` and `score` of tours and campaigns
//! (the CLI's JSON), and the chaser's states along a flown plan.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;

use kessler_orbits::NoradId;
use kessler_planfile::{PlanFrame, PlanJson};
use kessler_planners::Dest;
use kessler_planners::scenario::{Scenario, SequenceError};

use crate::{PyScenario, norad_ids, require_file, to_json, value_error};

pub(crate) fn registry(policy: Option<&Path>) -> PyResult<kessler_planners::PlannerRegistry> {
    if let Some(p) = policy {
        require_file(p)?;
    }
    Ok(kessler_learn::registry(policy))
}

/// Every planner of the registry: ``[{"name", "options": {key: default}, "about"}]`` as
/// JSON (what ``kessler planners --json`` prints).
#[pyfunction]
pub(crate) fn _planners() -> PyResult<String> {
    let all: Vec<serde_json::Value> = kessler_learn::registry(None)
        .entries()
        .iter()
        .map(|e| e.describe())
        .collect();
    to_json(&all)
}

/// The one planner of `spec` (a list of several is an error: plan one at a time).
pub(crate) fn one_planner(
    registry: &kessler_planners::PlannerRegistry,
    spec: &str,
    objective: kessler_planners::Objective,
) -> PyResult<kessler_planners::registry::NamedPlanner> {
    let named = registry.build_list(spec, objective).map_err(value_error)?;
    <[_; 1]>::try_from(named)
        .map(|[one]| one)
        .map_err(|v: Vec<_>| {
            value_error(format!(
                "planner {spec:?} names {} planners: plan one at a time",
                v.len()
            ))
        })
}

/// Plans ``scenario`` with the planner spec ``planner`` (the CLI's, e.g. ``beam[width=32]``);
/// returns the plan as ``kessler plan --json`` lists it.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "greedy", seed = 0, policy = None))]
pub(crate) fn _plan(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    seed: u64,
    policy: Option<PathBuf>,
) -> PyResult<String> {
    let named = one_planner(
        &registry(policy.as_deref())?,
        planner,
        scenario.scenario.objective(),
    )?;
    let scenario = scenario.scenario.clone();
    py.detach(move || {
        let (plan, timing) =
            kessler_eval::run_planner(scenario.as_ref(), named.planner.as_ref(), seed)
                .map_err(value_error)?;
        to_json(&PlanJson::new(
            &named.label,
            &PlanFrame::of_scenario(&scenario),
            &plan,
            timing,
        ))
    })
}

/// Flies ``sequence`` (NORAD ids) on ``scenario``; as ``kessler score --json``.
#[pyfunction]
#[pyo3(signature = (scenario, sequence, partial = false))]
pub(crate) fn _score(
    py: Python<'_>,
    scenario: &PyScenario,
    sequence: Vec<i64>,
    partial: bool,
) -> PyResult<String> {
    let scenario = scenario.scenario.clone();
    let ids = norad_ids(sequence)?;
    // A campaign visits a subset by design (none at all, too); a tour only with `partial`.
    let partial = partial || !scenario.objective().visits_all();
    if ids.is_empty() && !scenario.objective().visits_all() {
        return py.detach(move || fly_json(&scenario, &[], true));
    }
    let order = scenario.order_of(&ids, partial).map_err(|e| match e {
        SequenceError::Missing { .. } => value_error(format!(
            "the sequence {e}; pass partial=True to score an incomplete tour"
        )),
        e => value_error(format!("the sequence {e}")),
    })?;
    let dests: Vec<Dest> = order.into_iter().map(Dest::Object).collect();
    py.detach(move || fly_json(&scenario, &dests, partial))
}

/// Flies `dests` under the scenario's rules; as `kessler score --json`.
fn fly_json(scenario: &Scenario, dests: &[Dest], partial: bool) -> PyResult<String> {
    let problem = scenario.problem().map_err(value_error)?;
    let flight = problem.fly(dests, partial).map_err(|e| {
        value_error(format!(
            "the stops do not fly under the scenario's rules ({}): {e}",
            scenario.objective()
        ))
    })?;
    to_json(&PlanJson::scored(
        &PlanFrame::of_scenario(scenario),
        &flight,
    ))
}

/// The campaign planners (SPEC §10) as ``kessler planners --json`` lists planners.
#[pyfunction]
pub(crate) fn _campaign_planners() -> PyResult<String> {
    let entries: Vec<serde_json::Value> = registry(None)?
        .entries()
        .iter()
        .filter(|e| !e.objectives.iter().any(|o| o.visits_all()))
        .map(|e| e.describe())
        .collect();
    to_json(&entries)
}

/// Plans the campaign ``scenario`` (one with a ``mission`` block) with one campaign planner;
/// returns the plan as ``kessler plan --json`` lists a campaign's.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "greedy", seed = 0))]
pub(crate) fn _plan_campaign(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    seed: u64,
) -> PyResult<String> {
    let named = one_planner(&registry(None)?, planner, scenario.scenario.objective())?;
    let scenario = scenario.scenario.clone();
    py.detach(move || {
        let (plan, timing) =
            kessler_eval::run_planner(scenario.as_ref(), named.planner.as_ref(), seed)
                .map_err(value_error)?;
        to_json(&PlanJson::new(
            &named.label,
            &PlanFrame::of_scenario(&scenario),
            &plan,
            timing,
        ))
    })
}

/// Flies a campaign's stops (NORAD ids, or ``"depot"``), checking the budget and the horizon;
/// as ``kessler score --json`` of a campaign.
#[pyfunction]
pub(crate) fn _score_campaign(
    py: Python<'_>,
    scenario: &PyScenario,
    stops: Vec<String>,
) -> PyResult<String> {
    let scenario = scenario.scenario.clone();
    let dests = parse_stops(&scenario, &stops)?;
    py.detach(move || fly_json(&scenario, &dests, true))
}

/// Stops as NORAD ids (strings or numbers as text) or ``"depot"``.
fn parse_stops(scenario: &Scenario, stops: &[String]) -> PyResult<Vec<Dest>> {
    stops
        .iter()
        .map(|s| {
            if s.eq_ignore_ascii_case("depot") {
                return Ok(Dest::Depot);
            }
            let n: NoradId = s.trim().parse().map_err(|_| {
                value_error(format!("stop {s:?} is neither a NORAD id nor \"depot\""))
            })?;
            scenario
                .objects()
                .iter()
                .position(|o| o.norad == n)
                .map(Dest::Object)
                .ok_or_else(|| {
                    let what = if scenario.objective().visits_all() {
                        "an object of this scenario"
                    } else {
                        "a candidate of this campaign"
                    };
                    value_error(format!("NORAD {n} is not {what}"))
                })
        })
        .collect()
}

/// The chaser's TEME states (km, km/s) at ``times`` (s after t0) along the flown ``stops``:
/// what ``kessler export`` samples and ``kessler view`` draws.
#[pyfunction]
pub(crate) fn _chaser_states(
    py: Python<'_>,
    scenario: &PyScenario,
    stops: Vec<String>,
    times: Vec<f64>,
) -> PyResult<Vec<[f64; 6]>> {
    let scenario = scenario.scenario.clone();
    let dests = parse_stops(&scenario, &stops)?;
    py.detach(move || {
        let problem = scenario.problem().map_err(value_error)?;
        let flight = problem.fly(&dests, true).map_err(|e| {
            value_error(format!(
                "the stops do not fly under the scenario's rules ({}): {e}",
                scenario.objective()
            ))
        })?;
        let path = kessler_trajectory::trajectory::Trajectory::new(&problem, &flight.stops)
            .map_err(value_error)?;
        times
            .iter()
            .map(|&t| {
                let s = path.state_at(t).map_err(value_error)?;
                let (r, v) = (s.position_km, s.velocity_km_s);
                Ok([r.x, r.y, r.z, v.x, v.y, v.z])
            })
            .collect()
    })
}
