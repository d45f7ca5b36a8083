//! The fleet planners of the registry (objective `min-cost`): one search — missions grown as
//! chains on the leg estimate, the campaign synthesised mission after mission, leftovers
//! repaired — at three strengths, each flown with drift legs and re-planned where the flight
//! disagrees ([`super::campaign::plan_and_fly`]).
//!
//! - `fleet-greedy`: each mission's chain grown one best step at a time (a beam of 1), the
//!   campaign synthesised greedily;
//! - `fleet-beam`: each chain by beam search, the campaign synthesised greedily;
//! - `fleet-pilot`: chains by beam search, each mission chosen by the pilot method (the
//!   candidate whose greedy completion of the campaign costs least): `fleet solve --quick`.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::campaign::{CampaignError, FlightOptions, InMemory, plan_and_fly};
use super::fly::flight_of;
use super::planned::SearchOptions;
use crate::objective::Objective;
use crate::plan::{Plan, PlanError, PlanStats, Planner, bad_option};
use crate::problem::Problem;

/// The objective of the fleet planners.
pub const FLEET_OBJECTIVES: &[Objective] = &[Objective::MinCost];

/// Options of the fleet planners (the same keys for each; their defaults differ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FleetOptions {
    /// Partial chains kept at each length.
    pub beam: usize,
    /// Children kept from each partial chain before the beam is cut.
    pub children: usize,
    /// Candidate missions tried at each step of the synthesis, each judged by a greedy
    /// completion (1: greedy synthesis).
    pub pilot: usize,
    /// The beam width of the pilot's completions.
    pub pilot_beam: usize,
    /// Planned targets per mission: sets each mission's share of the window.
    pub targets_per_mission: f64,
    /// The price of a day of mission time, km/s per day.
    pub day_price_km_s: f64,
    /// The final refinement: each rendezvous epoch tried this many days earlier and later
    /// (in an option string, numbers separated by spaces: `refine_shifts_days=-1 1`).
    #[serde(deserialize_with = "one_or_many")]
    pub refine_shifts_days: Vec<f64>,
    /// Rounds of the moves that plan runs of the campaign's missions again (0: none).
    pub reshape_rounds: usize,
}

/// A list of numbers, or one number as a list of one (an option string's `key=1`).
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(f64),
        Many(Vec<f64>),
    }
    Ok(match OneOrMany::deserialize(d)? {
        OneOrMany::One(x) => vec![x],
        OneOrMany::Many(v) => v,
    })
}

impl Default for FleetOptions {
    fn default() -> Self {
        PilotOptions::default().0
    }
}

impl FleetOptions {
    fn with(beam: usize, pilot: usize, reshape_rounds: usize) -> Self {
        let d = SearchOptions::default();
        Self {
            beam,
            children: if beam == 1 { 1 } else { d.children_per_chain },
            pilot,
            pilot_beam: d.pilot_beam_width,
            targets_per_mission: d.targets_per_mission,
            day_price_km_s: d.day_price_km_s,
            refine_shifts_days: Vec::new(),
            reshape_rounds,
        }
    }

    /// The search's settings.
    pub fn search(&self) -> SearchOptions {
        SearchOptions {
            beam_width: self.beam,
            children_per_chain: self.children,
            pilot_candidates: self.pilot,
            pilot_beam_width: self.pilot_beam,
            targets_per_mission: self.targets_per_mission,
            day_price_km_s: self.day_price_km_s,
            reshape_rounds: self.reshape_rounds,
            ..SearchOptions::default()
        }
    }

    pub fn validate(&self, planner: &str) -> Result<(), PlanError> {
        // The search's own check, said with these options' names.
        self.search().validate().map_err(|e| {
            let option = match e.field {
                "beam_width" => "beam",
                "children_per_chain" => "children",
                "pilot_candidates" => "pilot",
                "pilot_beam_width" => "pilot_beam",
                field => field,
            };
            bad_option(planner, option, format!("{} must be {}", e.value, e.range))
        })?;
        if let Some(x) = self
            .refine_shifts_days
            .iter()
            .find(|x| !(x.is_finite() && x.abs() <= 10.0))
        {
            return Err(bad_option(
                planner,
                "refine_shifts_days",
                format!(
                    "{} is not a number of days within ±10",
                    kessler_orbits::display::shown(*x)
                ),
            ));
        }
        Ok(())
    }
}

/// `fleet-greedy`'s options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct GreedyOptions(pub FleetOptions);
/// `fleet-beam`'s options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct BeamOptions(pub FleetOptions);
/// `fleet-pilot`'s options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PilotOptions(pub FleetOptions);

impl Default for GreedyOptions {
    fn default() -> Self {
        Self(FleetOptions::with(1, 1, 0))
    }
}
impl Default for BeamOptions {
    fn default() -> Self {
        Self(FleetOptions::with(24, 1, 0))
    }
}
impl Default for PilotOptions {
    fn default() -> Self {
        Self(FleetOptions::with(24, 4, 2))
    }
}

/// A fleet planner: the search at one strength.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetPlanner {
    pub name: &'static str,
    pub options: FleetOptions,
}

impl Planner for FleetPlanner {
    fn name(&self) -> String {
        self.name.to_string()
    }

    fn objectives(&self) -> &'static [Objective] {
        FLEET_OBJECTIVES
    }

    fn fingerprint(&self) -> String {
        format!(
            "{}{}",
            self.name,
            serde_json::to_string(&self.options).unwrap_or_default()
        )
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        let start = Instant::now();
        let other = |message: String| PlanError::Other {
            planner: self.name(),
            message,
        };
        let fleet = problem
            .fleet_problem()
            .ok_or_else(|| other("the problem is not a fleet".into()))?;
        let flight = FlightOptions {
            legs: fleet.flight,
            refine_shifts_days: self.options.refine_shifts_days.clone(),
        };
        let mut store = InMemory::default();
        plan_and_fly(
            fleet,
            &[self.options.search()],
            &flight,
            &mut store,
            &|_| {},
        )
        .map_err(|e| match e {
            CampaignError::Search(e) => PlanError::Infeasible {
                planner: self.name(),
                reason: e.to_string(),
            },
            CampaignError::Store(never) => match never {},
            e => other(e.to_string()),
        })?;
        let missions: Vec<_> = store.missions.into_iter().flatten().collect();
        let flight = flight_of(problem, &missions);
        let stats = PlanStats {
            tours_evaluated: missions.len() as u64,
            elapsed_s: start.elapsed().as_secs_f64(),
            ..PlanStats::default()
        };
        Ok(Plan::from_flight(self.name(), problem, flight, None, stats))
    }
}
