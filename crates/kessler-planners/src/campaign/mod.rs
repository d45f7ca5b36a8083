//! The subset planners (SPEC §10's budgeted campaigns): which debris to visit, and in what
//! order, within a Δv budget and a horizon, with optional refuelling at a depot —
//! `greedy`, `beam`, `mcts`, `ga`, `local` and `exact` for the objectives `max-visits` and
//! `max-weight`. They plan a [`Problem`] like every planner, taking every move through
//! [`Problem::step`] (the one rule) and ending with [`crate::PlanContext::finish_stops`].

mod beam;
mod exact;
mod greedy;
mod mcts;
mod search;

pub use crate::problem::{Dest, Flight, Problem};
pub use beam::{CampaignBeam, CampaignBeamOptions, next_beam};
pub use exact::{CampaignExact, CampaignExactOptions};
pub use greedy::{CampaignGreedy, greedy_from};
pub use mcts::{CampaignMcts, CampaignMctsOptions};
pub use search::{CampaignGa, CampaignGaOptions, CampaignLocal, CampaignLocalOptions};

/// A campaign is a [`Problem`] whose objective chooses a subset.
pub type Campaign = Problem;
/// Where a campaign stands: a [`Flight`].
pub type CampaignState = Flight;
/// A campaign planner's result: a [`crate::Plan`].
pub type CampaignPlan = crate::Plan;

/// Drops trailing depot stops: a plan that ends by refuelling gains nothing from it.
pub fn trim_depot(mut dests: Vec<Dest>) -> Vec<Dest> {
    while dests.last() == Some(&Dest::Depot) {
        dests.pop();
    }
    dests
}
