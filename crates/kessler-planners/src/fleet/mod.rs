//! Fleets of spacecraft, each flying one mission (a chain of rendezvous) in succession, that
//! together visit every target of a set: GTOC9's "Kessler Run" and problems like it.
//!
//! - [`mass`]: a mission's launch mass (Tsiolkovsky, a package left at each target) and cost.
//! - [`problem`]: targets with an ephemeris, the spacecraft, the rules; GTOC9 built in.
//! - [`planned`]: the search's settings; missions and campaigns as planned.
//! - [`search`]: chains by beam search on the leg estimate, then the campaign synthesis.
//! - [`repair`]: leftovers and small missions inserted into the others.
//! - [`realize`]: the chosen chains flown with J2 legs, their epochs and impulses refined.

pub mod mass;
pub mod planned;
pub mod problem;
pub mod realize;
pub mod repair;
pub mod search;

pub use mass::{CostModel, GTOC9_COST, GTOC9_SPACECRAFT, MassError, MassModel, MissionMass};
pub use planned::{PlannedCampaign, PlannedMission, SearchOptions};
pub use problem::{FleetProblem, FleetTarget, GTOC9_RULES, MissionRules, TargetMotion};
