//! Mission planning for kessler: scenario files and sampling (SPEC §5), and planners that
//! choose the visiting order of a scenario's objects (SPEC §7, §8 and beyond).
//!
//! - [`scenario`]: versioned, self-contained JSON scenarios (epoch, parking orbit, transfer
//!   model, objects with their TLE lines); the 70/15/15 object split and scenario sampling.
//! - [`Planner`]: `random`, `greedy`, `ga`, `beam`, `exact` and `local` (see [`planners`]),
//!   by name and options through the [`registry`].
//!   Every plan is a permutation whose tour is [`kessler_transfers::fly`]'s, and planners
//!   never return an infeasible tour.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use kessler_planners::{Planner, scenario::Scenario, planners::GreedyPlanner};
//! let scenario = Scenario::load(std::path::Path::new("scenario.json"))?;
//! let oracle = scenario.oracle()?;
//! let plan = GreedyPlanner.plan(&oracle, 0)?;
//! println!("{} s via {:?}", plan.ttr_s(), plan.norad);
//! # Ok(()) }
//! ```
//!
//! Timing note: an oracle caches legs, so a planner run after another on the same oracle
//! reuses its legs. Give each planner a fresh [`Scenario::oracle`](scenario::Scenario::oracle)
//! when comparing execution times.

pub mod campaign;
pub mod disturb;
pub mod plan;
pub mod planners;
pub mod registry;
pub mod rng;
pub mod scenario;

pub use plan::{
    Limit, MAX_TIME_LIMIT_S, Plan, PlanContext, PlanError, PlanStats, Planner, Stop, Walk,
    bad_option, check_time_limit,
};
pub use registry::{NamedPlanner, PlannerEntry, PlannerRegistry, PlannerSpec};
