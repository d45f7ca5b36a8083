//! Mission planning for kessler: scenario files and sampling (SPEC §5), one description of a
//! planning problem, and the planners that solve it (SPEC §7, §8, §10 and beyond).
//!
//! - [`scenario`]: versioned, self-contained JSON scenarios (epoch, parking orbit, transfer
//!   model, objects with their TLE lines, the `mission` block); the 70/15/15 object split and
//!   scenario sampling. [`Scenario::problem`](scenario::Scenario::problem) turns one into a
//!   [`Problem`].
//! - [`Problem`]: the legs (a [`kessler_transfers::LegOracle`]), the [`Rules`] (budget,
//!   horizon, service, depot) and the [`Objective`] (`min-time`, `min-dv`, `max-visits`,
//!   `max-weight`); its [`Problem::try_step`] is the one rule of a move and [`Problem::fly`] the
//!   one scoring of a plan.
//! - [`Planner`]: one trait for every planner; each says which objectives it plans for. The
//!   tour planners `random`, `greedy`, `ga`, `beam`, `exact` and `local` ([`planners`]) visit
//!   every object; the subset planners of [`campaign`] choose which. By name and options
//!   through the [`registry`], which refuses a planner on an objective it does not support.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use kessler_planners::{Planner, scenario::Scenario, planners::GreedyPlanner};
//! let scenario = Scenario::load(std::path::Path::new("scenario.json"))?;
//! let problem = scenario.problem()?;
//! let plan = GreedyPlanner.plan(&problem, 0)?;
//! println!("{} s via {:?}", plan.ttr_s(), plan.norad);
//! # Ok(()) }
//! ```
//!
//! Timing note: a problem's oracle caches legs, so a planner run after another on the same
//! problem reuses its legs. Give each planner a fresh
//! [`Scenario::problem`](scenario::Scenario::problem) when comparing execution times.

mod beam_depth;
pub mod campaign;
pub mod disturb;
pub mod fleet;
pub mod objective;
pub mod plan;
pub mod planners;
pub mod problem;
pub mod registry;
pub mod rng;
pub mod scenario;
mod uct;

pub use objective::{Objective, Outcome};
pub use plan::{
    Limit, MAX_TIME_LIMIT_S, Plan, PlanContext, PlanError, PlanStats, Planner, SUBSET_OBJECTIVES,
    Stop, TOUR_OBJECTIVES, Walk, bad_option, check_supports, check_time_limit,
};
pub use problem::{Dest, Flight, FlyError, MissionCost, Problem, Rules, StopError};
pub use registry::{NamedPlanner, PlannerEntry, PlannerRegistry, PlannerSpec};
