//! Plans and legs as the CLI prints them (`plan --json`, `score --json`, `leg --json`) and the
//! Python package returns them: one shape, defined once.

use chrono::{DateTime, Utc};
use kessler_orbits::NoradId;
use kessler_orbits::time::{add_seconds, format_utc};
use kessler_planners::Plan;
use kessler_planners::scenario::Scenario;
use kessler_transfers::{Branch, Leg, Tour};
use serde::Serialize;

use crate::Timing;

/// Where a leg starts or ends: an object's NORAD id (a JSON number), or an orbit by name (the
/// string `parking` or `depot`, or the parking-orbit spec `leg --from` was given).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LegFrom {
    Object(NoradId),
    Parking(String),
}

impl From<NoradId> for LegFrom {
    fn from(n: NoradId) -> Self {
        Self::Object(n)
    }
}

impl std::fmt::Display for LegFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Object(n) => write!(f, "{n}"),
            Self::Parking(s) => f.write_str(s),
        }
    }
}

/// One leg: times in s after t0 and as UTC, the arc (revolutions, branch) and its impulses.
#[derive(Debug, Clone, Serialize)]
pub struct LegJson {
    /// The object the chaser leaves (a NORAD number), or the parking orbit or depot (a string).
    pub from: LegFrom,
    /// The object reached (a NORAD number), or `"depot"` (a campaign's refuelling stop).
    pub to: LegFrom,
    pub ready_s: f64,
    pub depart_s: f64,
    pub arrive_s: f64,
    pub depart_utc: String,
    pub arrive_utc: String,
    pub wait_s: f64,
    pub tof_s: f64,
    pub revs: u32,
    pub branch: Branch,
    pub dv_km_s: f64,
    pub dv_depart_km_s: [f64; 3],
    pub dv_arrive_km_s: [f64; 3],
}

impl LegJson {
    pub fn new(from: LegFrom, to: impl Into<LegFrom>, t0: &DateTime<Utc>, leg: &Leg) -> Self {
        let to = to.into();
        let utc = |s: f64| {
            add_seconds(t0, s)
                .map(|t| format_utc(&t))
                .unwrap_or_default()
        };
        Self {
            from,
            to,
            ready_s: leg.ready_s,
            depart_s: leg.depart_s,
            arrive_s: leg.arrive_s,
            depart_utc: utc(leg.depart_s),
            arrive_utc: utc(leg.arrive_s),
            wait_s: leg.wait_s,
            tof_s: leg.tof_s,
            revs: leg.revs,
            branch: leg.branch,
            dv_km_s: leg.dv_km_s,
            dv_depart_km_s: leg.dv_depart_km_s.to_array(),
            dv_arrive_km_s: leg.dv_arrive_km_s.to_array(),
        }
    }
}

/// Every leg of `tour` on `scenario`, the first from `parking`.
pub fn legs_json(scenario: &Scenario, tour: &Tour) -> Vec<LegJson> {
    let t0 = scenario.t0();
    let norad = |i: usize| scenario.objects()[i].norad;
    tour.legs
        .iter()
        .zip(&tour.order)
        .enumerate()
        .map(|(k, (leg, &to))| {
            let from = if k == 0 {
                LegFrom::Parking("parking".into())
            } else {
                LegFrom::Object(norad(tour.order[k - 1]))
            };
            LegJson::new(from, norad(to), &t0, leg)
        })
        .collect()
}

/// One plan as `plan --json` lists it.
#[derive(Debug, Clone, Serialize)]
pub struct PlanJson {
    /// The planner as it was given (`ga` and `ga[population=50]` stay apart).
    pub planner: String,
    pub sequence: Vec<NoradId>,
    pub ttr_s: f64,
    pub total_dv_km_s: f64,
    pub exec_s: f64,
    /// Of `exec_s`, building the leg oracle.
    pub oracle_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub proven: Option<bool>,
    pub legs: Vec<LegJson>,
}

impl PlanJson {
    pub fn new(label: &str, scenario: &Scenario, plan: &Plan, timing: Timing) -> Self {
        Self {
            planner: label.to_string(),
            sequence: plan.norad.clone(),
            ttr_s: plan.tour.ttr_s,
            total_dv_km_s: plan.tour.total_dv_km_s,
            exec_s: timing.exec_s,
            oracle_s: timing.oracle_s,
            proven: plan.proven_optimal,
            legs: legs_json(scenario, &plan.tour),
        }
    }
}

/// A flown sequence as `score --json` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct ScoreJson {
    pub ttr_s: f64,
    pub total_dv_km_s: f64,
    /// Whether every object of the scenario is visited.
    pub complete: bool,
    pub visited: usize,
    pub objects: usize,
    pub sequence: Vec<NoradId>,
    pub legs: Vec<LegJson>,
}

impl ScoreJson {
    pub fn new(scenario: &Scenario, tour: &Tour) -> Self {
        let objects = scenario.objects().len();
        Self {
            ttr_s: tour.ttr_s,
            total_dv_km_s: tour.total_dv_km_s,
            complete: tour.order.len() == objects,
            visited: tour.order.len(),
            objects,
            sequence: tour
                .order
                .iter()
                .map(|&i| scenario.objects()[i].norad)
                .collect(),
            legs: legs_json(scenario, tour),
        }
    }
}
