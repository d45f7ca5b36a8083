//! Fleets of spacecraft, each flying one mission (a chain of rendezvous) in succession, that
//! together visit every target of a set: GTOC9's "Kessler Run" and problems like it.
//!
//! - [`mass`]: a mission's launch mass (Tsiolkovsky, a package left at each target) and cost.
//! - [`problem`]: targets with an ephemeris, the spacecraft, the rules; GTOC9 built in.
//! - [`planned`]: the search's settings; missions and campaigns as planned.
//! - [`search`]: chains by beam search on the leg estimate, then the campaign synthesis.
//! - [`pool`]: the campaign recombined from every mission the synthesis judged.
//! - [`reshape`]: runs of a campaign's missions planned again together.
//! - [`whole`]: the search over whole campaigns (synthesis, reshaping, the pool).
//! - [`repair`]: leftovers and small missions inserted into the others.
//! - [`fly`]: a fleet as a `min-cost` [`crate::Problem`], and its `fly`.
//! - [`campaign`]: a campaign planned and flown, re-planned where the flight disagrees.
//! - [`planner`]: the registry's fleet planners (`fleet-greedy`, `fleet-beam`, `fleet-pilot`).
//! - [`source`]: where a fleet problem comes from (GTOC9, a debris file, a catalogue).
//! - [`realize`]: the chosen chains flown with J2 legs, their epochs and impulses refined.

pub mod campaign;
pub mod fly;
pub mod mass;
pub mod planned;
pub mod planner;
pub mod pool;
pub mod problem;
pub mod realize;
pub mod repair;
pub mod reshape;
pub mod search;
pub mod source;
pub mod whole;

pub use fly::{
    FleetStop, fleet_rules, fleet_stops, flight_of, parse_fleet_stops, parse_stop_token,
};
pub use mass::{CostModel, GTOC9_COST, GTOC9_SPACECRAFT, MassError, MassModel, MissionMass};
pub use planned::{PlannedCampaign, PlannedMission, SearchOptions};
pub use planner::{FLEET_OBJECTIVES, FleetOptions, FleetPlanner};
pub use problem::{
    DEFAULT_FLIGHT, FleetProblem, FleetTarget, GTOC9_RULES, MissionRules, TargetMotion, utc_of_day,
};
pub use source::{FleetSource, SourceError};
