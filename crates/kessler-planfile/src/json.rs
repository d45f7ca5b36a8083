//! Plans and legs as the CLI prints them (`plan --json`, `score --json`, `leg --json`) and the
//! Python package returns them: one shape for every kind of problem, defined once. Every leg
//! carries what an independent check needs (`depart_utc`, `tof_s`, `revs`, `branch`,
//! `dv_km_s`; docs/campaigns.md shows how to recompute its Δv with python-sgp4 and pykep).

use chrono::{DateTime, Utc};
use kessler_orbits::NoradId;
use kessler_orbits::time::{add_seconds, format_utc};
use kessler_planners::fleet::{fleet_rules, utc_of_day};
use kessler_planners::scenario::{FleetScenario, Scenario};
use kessler_planners::{Dest, Flight, Limit, MissionCost, Outcome, Plan, Problem, Rules};
use kessler_transfers::{Branch, Leg};
use serde::Serialize;

/// How long a run took: `exec_s` from start to complete sequence, legs included (the seed's
/// execution time), of which `oracle_s` building the leg oracle (its SGP4 tables are filled
/// lazily, so the legs themselves are in the planner's share).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub exec_s: f64,
    pub oracle_s: f64,
}

/// Where a leg starts or ends: an object's NORAD id (a JSON number), or an orbit by name (the
/// string `parking` or `depot`, or the parking-orbit spec `leg --from` was given).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LegFrom {
    Object(NoradId),
    Parking(String),
}

/// A stop of a plan's `sequence`: an object's NORAD id (a JSON number), the string `depot`
/// (a refuelling stop, where it was flown) or the string `launch` (a fleet's next mission).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopId {
    Object(NoradId),
    Depot,
    Launch,
}

impl Serialize for StopId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Object(n) => n.serialize(s),
            Self::Depot => s.serialize_str("depot"),
            Self::Launch => s.serialize_str("launch"),
        }
    }
}

impl std::fmt::Display for StopId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Object(n) => write!(f, "{n}"),
            Self::Depot => f.write_str("depot"),
            Self::Launch => f.write_str("launch"),
        }
    }
}

/// What a plan's JSON needs of its problem: t0, the objects' ids and the rules. The same for
/// a scenario file's problem and a fleet's.
#[derive(Debug, Clone)]
pub struct PlanFrame {
    pub t0: DateTime<Utc>,
    pub norads: Vec<NoradId>,
    pub rules: Rules,
}

impl PlanFrame {
    pub fn of_scenario(scenario: &Scenario) -> Self {
        Self {
            t0: scenario.t0(),
            norads: scenario.objects().iter().map(|o| o.norad).collect(),
            rules: scenario.rules(),
        }
    }

    /// A fleet scenario's frame, without building its problem: t0 at the window's start.
    pub fn of_fleet(scenario: &FleetScenario) -> Self {
        let f = scenario.fleet();
        Self {
            t0: utc_of_day(f.rules.window_start_day),
            norads: f.targets.iter().map(|t| t.id).collect(),
            rules: fleet_rules(f),
        }
    }

    pub fn of_problem(problem: &Problem) -> Self {
        Self {
            t0: problem.t0(),
            norads: problem.objects().iter().map(|o| o.norad).collect(),
            rules: *problem.rules(),
        }
    }
}

/// The stops as flown, depot and launch stops included.
pub fn stop_ids(frame: &PlanFrame, stops: &[(Dest, Leg)]) -> Vec<StopId> {
    stops
        .iter()
        .map(|(d, _)| match d {
            Dest::Object(i) => StopId::Object(frame.norads[*i]),
            Dest::Depot => StopId::Depot,
            Dest::Launch => StopId::Launch,
        })
        .collect()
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

/// Every leg of a stop list on `scenario`, the first from the parking orbit; a depot stop is
/// `"to": "depot"`.
pub fn legs_json(scenario: &Scenario, stops: &[(Dest, Leg)]) -> Vec<LegJson> {
    let norads: Vec<NoradId> = scenario.objects().iter().map(|o| o.norad).collect();
    legs_of(&scenario.t0(), &norads, stops)
}

/// [`legs_json`] of a problem's stops (an environment's episode).
pub fn legs_json_of(problem: &kessler_planners::Problem, stops: &[(Dest, Leg)]) -> Vec<LegJson> {
    let norads: Vec<NoradId> = problem.objects().iter().map(|o| o.norad).collect();
    legs_of(&problem.t0(), &norads, stops)
}

fn legs_of(t0: &DateTime<Utc>, norads: &[NoradId], stops: &[(Dest, Leg)]) -> Vec<LegJson> {
    let t0 = *t0;
    let name = |d: Dest| match d {
        Dest::Object(i) => LegFrom::Object(norads[i]),
        Dest::Depot => LegFrom::Parking("depot".into()),
        Dest::Launch => LegFrom::Parking("launch".into()),
    };
    let mut from = LegFrom::Parking("parking".into());
    stops
        .iter()
        .map(|(d, leg)| {
            let to = name(*d);
            let j = LegJson::new(from.clone(), to.clone(), &t0, leg);
            from = to;
            j
        })
        .collect()
}

/// One plan as `plan --json` lists it and `score --json` prints it, for every kind of problem:
/// the same keys for a tour and a campaign, a metric that does not apply to the objective
/// `null` (a campaign's `ttr_s`, a tour's `weight`, an unlimited budget or horizon).
#[derive(Debug, Clone, Serialize)]
pub struct PlanJson {
    /// The planner as it was given (`ga` and `ga[population=50]` stay apart); `null` for
    /// `score`.
    pub planner: Option<String>,
    pub objective: &'static str,
    /// The stops in order as flown: NORAD ids, and `"depot"` for each refuelling stop.
    pub sequence: Vec<StopId>,
    /// Objects visited.
    pub visits: usize,
    /// The same as `visits` (the name `score --json` has always used).
    pub visited: usize,
    /// Objects in the scenario (a campaign's candidates).
    pub candidates: usize,
    /// The same as `candidates` (the name `score --json` has always used).
    pub objects: usize,
    /// Whether every object is visited.
    pub complete: bool,
    /// Time to rendezvous (the last arrival − t0, s): for the objectives that visit every
    /// object.
    pub ttr_s: Option<f64>,
    /// The visited weight: for the objectives that choose a subset.
    pub weight: Option<f64>,
    /// Depot stops: where a depot may be used or a subset is chosen.
    pub refuels: Option<usize>,
    pub total_dv_km_s: f64,
    /// The Δv budget since a refuel, km/s (`null`: none beyond the model's legs).
    pub dv_budget_km_s: Option<f64>,
    /// The last arrival, s after t0 (0 when nothing is visited), and as UTC.
    pub end_s: f64,
    pub end_utc: String,
    /// The horizon, s after t0 (`null`: none).
    pub horizon_s: Option<f64>,
    /// Wall time of the planner, its problem's legs included, s (`null` for `score`).
    pub exec_s: Option<f64>,
    /// Of `exec_s`, building the leg oracle.
    pub oracle_s: Option<f64>,
    /// `true`: proven optimal; `false`: an exact planner could not prove it; `null`: no claim.
    pub proven: Option<bool>,
    /// The search limit that stopped the planner, if one did (`time-limit`).
    pub stopped_by: Option<Limit>,
    /// Every leg, depot stops included (`"to": "depot"`); a fleet's launch as a leg to
    /// `"launch"` from the previous mission's end to the next's first rendezvous.
    pub legs: Vec<LegJson>,
    /// A fleet's cost, MEUR (objective `min-cost`; `null` otherwise).
    pub cost_meur: Option<f64>,
    /// A fleet's missions in launch order (`min-cost`; `null` otherwise).
    pub missions: Option<Vec<MissionJson>>,
}

/// One mission of a fleet: its debris, rendezvous epochs, Δv, launch mass and cost.
#[derive(Debug, Clone, Serialize)]
pub struct MissionJson {
    pub debris: Vec<NoradId>,
    pub arrivals_s: Vec<f64>,
    pub arrivals_utc: Vec<String>,
    pub dv_km_s: f64,
    pub m0_kg: f64,
    pub cost_meur: f64,
}

fn missions_json(frame: &PlanFrame, missions: &[MissionCost]) -> Vec<MissionJson> {
    missions
        .iter()
        .map(|m| MissionJson {
            debris: m.objects.iter().map(|&i| frame.norads[i]).collect(),
            arrivals_s: m.arrivals_s.clone(),
            arrivals_utc: m
                .arrivals_s
                .iter()
                .map(|&s| {
                    add_seconds(&frame.t0, s)
                        .map(|t| format_utc(&t))
                        .unwrap_or_default()
                })
                .collect(),
            dv_km_s: m.dv_km_s,
            m0_kg: m.m0_kg,
            cost_meur: m.cost_meur,
        })
        .collect()
}

impl PlanJson {
    /// A planner's plan, labelled as the planner was given.
    pub fn new(label: &str, frame: &PlanFrame, plan: &Plan, timing: Timing) -> Self {
        let mut j = Self::of_stops(frame, &plan.stops, plan.outcome(), plan.refuels);
        if let Some(m) = &plan.missions {
            j.missions = Some(missions_json(frame, m));
        }
        j.planner = Some(label.to_string());
        j.exec_s = Some(timing.exec_s);
        j.oracle_s = Some(timing.oracle_s);
        j.proven = plan.proven_optimal;
        j.stopped_by = plan.stats.stopped_by;
        j
    }

    /// A flown stop list (`score`).
    pub fn scored(frame: &PlanFrame, flight: &Flight) -> Self {
        let mut j = Self::of_stops(frame, &flight.stops, flight.outcome(), flight.refuels);
        if frame.rules.objective.is_fleet() {
            j.missions = Some(missions_json(frame, &flight.missions));
        }
        j
    }

    fn of_stops(
        frame: &PlanFrame,
        stops: &[(Dest, Leg)],
        outcome: Outcome,
        refuels: usize,
    ) -> Self {
        let rules = frame.rules;
        let objective = rules.objective;
        let metrics = objective.metrics();
        let sequence = stop_ids(frame, stops);
        let visits = sequence
            .iter()
            .filter(|s| matches!(s, StopId::Object(_)))
            .count();
        let objects = frame.norads.len();
        let finite = |x: f64| Some(x).filter(|x| x.is_finite());
        Self {
            planner: None,
            objective: objective.name(),
            visits,
            visited: visits,
            candidates: objects,
            objects,
            complete: visits == objects,
            sequence,
            ttr_s: metrics.ttr.then_some(outcome.end_s),
            weight: metrics.weight.then_some(outcome.weight),
            refuels: (rules.refuel.is_some() || !objective.visits_all()).then_some(refuels),
            total_dv_km_s: outcome.dv_km_s,
            // The budget the plan was held to: the mission's, or a tour's model's own.
            dv_budget_km_s: finite(rules.dv_budget_km_s),
            end_s: outcome.end_s,
            end_utc: add_seconds(&frame.t0, outcome.end_s)
                .map(|t| format_utc(&t))
                .unwrap_or_default(),
            horizon_s: finite(rules.horizon_s),
            exec_s: None,
            oracle_s: None,
            proven: None,
            stopped_by: None,
            legs: legs_of(&frame.t0, &frame.norads, stops),
            cost_meur: metrics.cost.then_some(outcome.cost_meur),
            missions: None,
        }
    }
}
