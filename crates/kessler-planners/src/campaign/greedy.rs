//! Campaign greedy: the best weight per Δv, one stop at a time.

use rayon::prelude::*;

use super::{Campaign, CampaignPlan, CampaignState, Dest, trim_depot};
use crate::objective::Objective;
use crate::plan::{Limit, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES};

/// From each stop, the reachable object with the most weight per km/s of its leg
/// (`w / max(Δv, 1 mm/s)`; ties to the earlier arrival, then the lower index). When nothing is
/// reachable and refuelling is on, it refuels at the depot if that makes an object reachable.
/// It stops when nothing is.
///
/// Legs are computed in order of the bound on their ratio (`w / lower bound`), a few at a
/// time in parallel, and the search of a stop ends once no remaining bound can beat the best
/// ratio found: the same choice as computing every leg, at a fraction of the cost.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignGreedy;

/// Legs below this Δv count as this much in the ratio (a free leg is not infinitely good).
const MIN_DV_KM_S: f64 = 1e-3;

/// The best next object from `state` and the state after it (`None`: nothing reachable).
pub(crate) fn best_next(
    campaign: &Campaign,
    ctx: &PlanContext,
    state: &CampaignState,
) -> Result<Option<CampaignState>, PlanError> {
    let weights = campaign.weights();
    let mut candidates = campaign.candidates(state, false)?;
    let ratio_bound = |(j, lb): &(usize, f64)| weights[*j] / lb.max(MIN_DV_KM_S);
    candidates.sort_by(|a, b| {
        ratio_bound(b)
            .total_cmp(&ratio_bound(a))
            .then(a.0.cmp(&b.0))
    });
    let chunk = rayon::current_num_threads().max(1);
    let mut best: Option<(f64, CampaignState, usize)> = None;
    for group in candidates.chunks(chunk) {
        if let Some((r, ..)) = &best
            && group.first().is_some_and(|c| ratio_bound(c) < *r)
        {
            break;
        }
        let results: Vec<_> = group
            .par_iter()
            .map(|&(j, _)| campaign.step(ctx, state, Dest::Object(j)).map(|s| (j, s)))
            .collect::<Result<_, _>>()?;
        for (j, next) in results {
            let Some(next) = next else { continue };
            let leg_dv = next.dv_km_s - state.dv_km_s;
            let r = weights[j] / leg_dv.max(MIN_DV_KM_S);
            let better = best.as_ref().is_none_or(|(br, bs, bj)| {
                r > *br || (r == *br && (next.end_s, j) < (bs.end_s, *bj))
            });
            if better {
                best = Some((r, next, j));
            }
        }
    }
    Ok(best.map(|(_, s, _)| s))
}

/// Greedy's walk from `state` (shared with the searches that start from it), and the limit
/// that stopped it, if one did.
pub fn greedy_from(
    campaign: &Campaign,
    ctx: &PlanContext,
    mut state: CampaignState,
) -> Result<(CampaignState, Option<Limit>), PlanError> {
    loop {
        if ctx.out_of_time() {
            return Ok((state, Some(Limit::TimeLimit)));
        }
        if let Some(next) = best_next(campaign, ctx, &state)? {
            state = next;
            continue;
        }
        if campaign.refuels()
            && state.dv_since_refuel_km_s > 0.0
            && let Some(refuelled) = campaign.step(ctx, &state, Dest::Depot)?
            && let Some(next) = best_next(campaign, ctx, &refuelled)?
        {
            state = next;
            continue;
        }
        return Ok((state, None));
    }
}

impl Planner for CampaignGreedy {
    fn name(&self) -> String {
        "greedy".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        let ctx = PlanContext::new(campaign, None);
        let (state, stopped) = greedy_from(campaign, &ctx, campaign.start())?;
        ctx.count_tour();
        ctx.finish_stops(self.name(), &trim_depot(state.dests()), None, stopped)
    }
}
