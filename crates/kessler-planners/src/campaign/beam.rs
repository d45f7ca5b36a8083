//! Campaign beam search.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Campaign, CampaignPlan, CampaignState, Dest, trim_depot};
use crate::objective::Objective;
use crate::plan::{
    Limit, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES, bad_option, check_time_limit,
};

/// Options of [`CampaignBeam`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignBeamOptions {
    /// States kept per depth.
    pub width: usize,
    /// Wall-clock limit, s (`null`: none). When it stops the search the best state so far is
    /// the plan and the plan says so.
    pub time_limit_s: Option<f64>,
}

impl Default for CampaignBeamOptions {
    fn default() -> Self {
        Self {
            width: 8,
            time_limit_s: None,
        }
    }
}

impl CampaignBeamOptions {
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(1..=4096).contains(&self.width) {
            return Err(bad_option(
                "beam",
                "width",
                format!("{} must be in 1..=4096", self.width),
            ));
        }
        check_time_limit("beam", self.time_limit_s)
    }
}

/// Beam search over partial campaigns: every state of a depth is expanded by every reachable
/// object (and the depot, when refuelling is on and some budget is spent); of the children,
/// one per (visited set, position) is kept — the best-ranked — and the `width` best go on.
/// Rank: more weight; then less of the two resources used, `Δv since refuel / B + last
/// arrival / H` (a state that kept more budget and time has more ahead of it); then less total
/// Δv; then the lexicographically smaller stop list (determinism). Every state is a plan; the
/// best seen under SPEC §10's objective is returned, or greedy's plan if that is better.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignBeam {
    pub options: CampaignBeamOptions,
}

fn rank_key(c: &Campaign, s: &CampaignState) -> (f64, f64, f64) {
    let used = s.dv_since_refuel_km_s / c.budget_km_s() + s.end_s / c.horizon_s();
    (-s.weight, used, s.dv_km_s)
}

fn rank(c: &Campaign, a: &CampaignState, b: &CampaignState) -> std::cmp::Ordering {
    let (ka, kb) = (rank_key(c, a), rank_key(c, b));
    ka.0.total_cmp(&kb.0)
        .then(ka.1.total_cmp(&kb.1))
        .then(ka.2.total_cmp(&kb.2))
        .then_with(|| a.dests().cmp(&b.dests()))
}

/// The next depth of a beam from the children of the current one: `best` updated with any
/// child that beats it (SPEC §10's order), one child kept per (visited set, position) — the
/// best-ranked — and the `width` best of those, in rank order.
pub fn next_beam(
    campaign: &Campaign,
    ctx: &PlanContext,
    children: impl IntoIterator<Item = CampaignState>,
    width: usize,
    best: &mut CampaignState,
) -> Vec<CampaignState> {
    let mut all = Vec::new();
    for child in children {
        ctx.count_tour();
        if campaign
            .objective()
            .beats(&child.outcome(), &best.outcome())
        {
            *best = child.clone();
        }
        all.push(child);
    }
    // A total order (the stop lists break every tie): the best of a key is its first.
    crate::beam_depth::next_depth(
        all,
        width,
        |c| Some((c.visited.clone(), c.at)),
        |a, b| rank(campaign, a, b),
    )
}

/// Every state one stop after `state`.
pub(crate) fn children(
    campaign: &Campaign,
    ctx: &PlanContext,
    state: &CampaignState,
) -> Result<Vec<CampaignState>, PlanError> {
    // The bounds of every candidate cost milliseconds a state: none past the time limit.
    if ctx.out_of_time() {
        return Ok(Vec::new());
    }
    let mut dests: Vec<Dest> = campaign
        .candidates(state, true)?
        .into_iter()
        .map(|(j, _)| Dest::Object(j))
        .collect();
    // The depot once some budget is spent, or first of all: the parking orbit may be farther
    // from the debris than the depot is.
    let worth_refuelling = state.dv_since_refuel_km_s > 0.0 || state.stops.is_empty();
    if worth_refuelling && campaign.allowed(state, Dest::Depot).is_ok() {
        dests.push(Dest::Depot);
    }
    // Past the time limit the rest are skipped: a wide depth takes seconds, and the limit is
    // kept to about one leg (the caller stops after this depth).
    let out: Vec<Option<CampaignState>> = dests
        .par_iter()
        .map(|&d| {
            if ctx.out_of_time() {
                return Ok(None);
            }
            campaign.step(ctx, state, d)
        })
        .collect::<Result<_, _>>()?;
    Ok(out.into_iter().flatten().collect())
}

impl Planner for CampaignBeam {
    fn name(&self) -> String {
        "beam".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        let ctx = PlanContext::new(campaign, self.options.time_limit_s);
        // Greedy's plan is the incumbent: the beam never returns less than greedy.
        let (mut best, _) = super::greedy::greedy_from(campaign, &ctx, campaign.start())?;
        let mut beam = vec![campaign.start()];
        let mut stopped = None;
        while !beam.is_empty() {
            if ctx.out_of_time() {
                stopped = Some(Limit::TimeLimit);
                break;
            }
            let expanded: Vec<Vec<CampaignState>> = beam
                .par_iter()
                .map(|s| children(campaign, &ctx, s))
                .collect::<Result<_, _>>()?;
            beam = next_beam(
                campaign,
                &ctx,
                expanded.into_iter().flatten(),
                self.options.width,
                &mut best,
            );
            if ctx.out_of_time() && !beam.is_empty() {
                stopped = Some(Limit::TimeLimit);
                break;
            }
        }
        ctx.finish_stops(self.name(), &trim_depot(best.dests()), None, stopped)
    }
}
