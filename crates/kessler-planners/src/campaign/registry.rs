//! The campaign planners by name: the same specs, options and errors as the tour planners'
//! [`PlannerRegistry`] (`beam[width=16]`), over [`CampaignPlanner`].

use serde_json::Map;

use super::{
    CampaignBeam, CampaignBeamOptions, CampaignExact, CampaignExactOptions, CampaignGa,
    CampaignGaOptions, CampaignGreedy, CampaignLocal, CampaignLocalOptions, CampaignPlanner,
};
use crate::registry::{NamedPlanner, PlannerEntry, PlannerRegistry};

/// One campaign planner of the registry.
pub type CampaignPlannerEntry = PlannerEntry<dyn CampaignPlanner>;
/// Campaign planners by name.
pub type CampaignRegistry = PlannerRegistry<dyn CampaignPlanner>;
/// A built campaign planner and its label.
pub type NamedCampaignPlanner = NamedPlanner<dyn CampaignPlanner>;

fn boxed(p: impl CampaignPlanner + 'static) -> Box<dyn CampaignPlanner> {
    Box::new(p)
}

/// This crate's campaign planners: greedy, beam, ga, local, exact.
pub fn builtin() -> CampaignRegistry {
    let mut r = CampaignRegistry::new();
    r.register(PlannerEntry::new(
        "greedy",
        "the reachable object with the most weight per km/s of its leg, refuelling when stuck",
        Map::new(),
        |_, _| Ok(boxed(CampaignGreedy)),
    ));
    r.register(PlannerEntry::from_options::<CampaignBeamOptions>(
        "beam",
        "beam search over partial campaigns, ranked by weight, then budget and time used",
        CampaignBeamOptions::validate,
        |options| boxed(CampaignBeam { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignGaOptions>(
        "ga",
        "genetic algorithm over priority orders decoded into a subset and an order",
        CampaignGaOptions::validate,
        |options| boxed(CampaignGa { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignLocalOptions>(
        "local",
        "local search (insertion moves over priority orders) from greedy's campaign",
        CampaignLocalOptions::validate,
        |options| boxed(CampaignLocal { options }),
    ));
    r.register(PlannerEntry::from_options::<CampaignExactOptions>(
        "exact",
        "depth-first branch and bound with knapsack bounds: the proven optimum of small sets",
        CampaignExactOptions::validate,
        |options| boxed(CampaignExact { options }),
    ));
    r
}
