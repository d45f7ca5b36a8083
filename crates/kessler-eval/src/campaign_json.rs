//! Campaign plans as the CLI prints them (`plan --json`, `score --json` of a campaign scenario)
//! and the Python package returns them. Every leg carries what an independent check needs
//! (`depart_utc`, `tof_s`, `revs`, `branch`, `dv_km_s`; docs/campaigns.md shows how to
//! recompute its Δv with python-sgp4 and pykep).

use std::time::Instant;

use kessler_orbits::time::{add_seconds, format_utc};
use kessler_planners::PlanError;
use kessler_planners::campaign::{CampaignPlan, CampaignPlanner, CampaignState, Dest};
use kessler_planners::scenario::Scenario;
use kessler_transfers::Leg;
use serde::Serialize;

use crate::{LegFrom, LegJson, Timing};

/// A campaign's plan or scored stop list.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignJson {
    /// The planner as given (absent for `score`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<String>,
    pub objective: &'static str,
    /// Objects visited.
    pub visits: usize,
    /// Their total weight (= visits for max-visits).
    pub weight: f64,
    /// Candidates in the scenario.
    pub candidates: usize,
    /// The visited objects in order (NORAD ids).
    pub sequence: Vec<kessler_orbits::NoradId>,
    pub refuels: usize,
    pub total_dv_km_s: f64,
    pub dv_budget_km_s: f64,
    /// The final arrival, s after t0 (0 when nothing is visited), and as UTC.
    pub end_s: f64,
    pub end_utc: String,
    pub horizon_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exec_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oracle_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub proven: Option<bool>,
    /// The search limit that stopped the planner, if one did (`time-limit`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped_by: Option<kessler_planners::Limit>,
    /// Every leg, depot stops included (`"to": "depot"`).
    pub legs: Vec<LegJson>,
}

fn end_name(scenario: &Scenario, d: Dest) -> LegFrom {
    match d {
        Dest::Object(i) => LegFrom::Object(scenario.objects()[i].norad),
        Dest::Depot => LegFrom::Parking("depot".into()),
    }
}

/// The legs of a stop list, the first from the parking orbit.
pub fn campaign_legs_json(scenario: &Scenario, stops: &[(Dest, Leg)]) -> Vec<LegJson> {
    let t0 = scenario.t0();
    let mut from = LegFrom::Parking("parking".into());
    stops
        .iter()
        .map(|(d, leg)| {
            let to = end_name(scenario, *d);
            let j = LegJson::new(from.clone(), to.clone(), &t0, leg);
            from = to;
            j
        })
        .collect()
}

impl CampaignJson {
    fn build(
        scenario: &Scenario,
        planner: Option<String>,
        stops: &[(Dest, Leg)],
        totals: (usize, f64, usize, f64, f64),
    ) -> Self {
        let (visits, weight, refuels, dv, end_s) = totals;
        let mission = scenario.mission().copied().unwrap_or_default();
        let sequence = stops
            .iter()
            .filter_map(|(d, _)| match d {
                Dest::Object(i) => Some(scenario.objects()[*i].norad),
                Dest::Depot => None,
            })
            .collect();
        Self {
            planner,
            objective: mission.objective.name(),
            visits,
            weight,
            candidates: scenario.objects().len(),
            sequence,
            refuels,
            total_dv_km_s: dv,
            dv_budget_km_s: mission.dv_budget_km_s,
            end_s,
            end_utc: add_seconds(&scenario.t0(), end_s)
                .map(|t| format_utc(&t))
                .unwrap_or_default(),
            horizon_s: mission.horizon_s,
            exec_s: None,
            oracle_s: None,
            proven: None,
            stopped_by: None,
            legs: campaign_legs_json(scenario, stops),
        }
    }

    /// A planner's plan, labelled as the planner was given.
    pub fn from_plan(
        label: &str,
        scenario: &Scenario,
        plan: &CampaignPlan,
        timing: Timing,
    ) -> Self {
        let mut j = Self::build(
            scenario,
            Some(label.to_string()),
            &plan.stops,
            (
                plan.visits,
                plan.weight,
                plan.refuels,
                plan.dv_km_s,
                plan.end_s,
            ),
        );
        j.exec_s = Some(timing.exec_s);
        j.oracle_s = Some(timing.oracle_s);
        j.proven = plan.proven_optimal;
        j.stopped_by = plan.stats.stopped_by;
        j
    }

    /// A flown stop list (`score`).
    pub fn from_state(scenario: &Scenario, state: &CampaignState) -> Self {
        Self::build(
            scenario,
            None,
            &state.stops,
            (
                state.visits,
                state.weight,
                state.refuels,
                state.dv_km_s,
                state.end_s,
            ),
        )
    }
}

/// Runs one campaign planner on a fresh campaign (its own leg cache) and times it.
pub fn run_campaign_planner(
    scenario: &Scenario,
    planner: &dyn CampaignPlanner,
    seed: u64,
) -> Result<(CampaignPlan, Timing), PlanError> {
    let start = Instant::now();
    let campaign = scenario.campaign().map_err(|e| PlanError::Other {
        planner: planner.name(),
        message: e.to_string(),
    })?;
    let oracle_s = start.elapsed().as_secs_f64();
    let plan = planner.plan(&campaign, seed)?;
    Ok((
        plan,
        Timing {
            exec_s: start.elapsed().as_secs_f64(),
            oracle_s,
        },
    ))
}
