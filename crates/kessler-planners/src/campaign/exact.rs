//! Campaign exact search: depth-first branch and bound over stop lists.

use kessler_transfers::{Origin, span_lower_bound_km_s};
use serde::{Deserialize, Serialize};

use super::beam::children;
use super::greedy::greedy_from;
use super::{Campaign, CampaignPlan, CampaignState, trim_depot};
use crate::objective::{Objective, Outcome};
use crate::plan::{
    Limit, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES, bad_option, check_time_limit,
};

/// Options of [`CampaignExact`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignExactOptions {
    /// Most candidates it accepts (beyond, the search is hopeless).
    pub max_objects: usize,
    /// Wall-clock limit, s (`null`: none). Stopped by it, the plan is the best found and is
    /// marked not proven.
    pub time_limit_s: Option<f64>,
    /// Sample spacing of the campaign-wide Δv bounds between objects, s.
    pub bound_step_s: f64,
}

impl Default for CampaignExactOptions {
    fn default() -> Self {
        Self {
            max_objects: 24,
            time_limit_s: Some(30.0),
            bound_step_s: 900.0,
        }
    }
}

impl CampaignExactOptions {
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(1..=64).contains(&self.max_objects) {
            return Err(bad_option(
                "exact",
                "max_objects",
                format!("{} must be in 1..=64", self.max_objects),
            ));
        }
        if !(self.bound_step_s.is_finite() && self.bound_step_s >= 60.0) {
            return Err(bad_option(
                "exact",
                "bound_step_s",
                format!("{} must be a number ≥ 60 s", self.bound_step_s),
            ));
        }
        check_time_limit("exact", self.time_limit_s)
    }
}

/// The optimum of the campaign under the model's legs: every stop list (objects of any
/// weight; depot stops, also first, when refuelling is on) is enumerated depth first
/// (children cheapest leg first), from greedy's plan as the incumbent, and a branch is
/// cut when even its optimistic completion cannot beat the incumbent (SPEC §10's order). The
/// optimistic completion adds, to the weight so far, a fractional knapsack of the unvisited
/// objects: object j costs at least `c_j`, the least rigorous Δv bound of any leg into j during
/// the horizon (from the current position or another unvisited object), and the budget left
/// is the capacity (unbounded with refuelling). Completed without hitting the time limit, the
/// result is proven optimal: no plan whose legs are the model's legs does better.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignExact {
    pub options: CampaignExactOptions,
}

/// `into[j][k]`: the least Δv of any leg into object j from origin k over the horizon, where
/// k indexes objects, then the parking orbit (n), then the depot (n + 1).
struct EntryBounds {
    into: Vec<Vec<f64>>,
}

impl EntryBounds {
    /// `None` when the context's time limit passed first.
    fn new(campaign: &Campaign, ctx: &PlanContext, step_s: f64) -> Result<Option<Self>, PlanError> {
        use rayon::prelude::*;
        let oracle = campaign.oracle();
        let n = campaign.len();
        let h = campaign.horizon_s();
        // At most ~3,000 samples a track (10⁷ sample pairs a bound): a long horizon takes a
        // coarser step (a weaker bound, still sound) instead of hours.
        let step_s = step_s.max(h / 3_000.0);
        let mut origins: Vec<Origin> = (0..n).map(Origin::Object).collect();
        origins.push(Origin::Parking);
        if campaign.refuels() {
            origins.push(Origin::Depot);
        }
        let into = (0..n)
            .into_par_iter()
            .map(|j| {
                if ctx.out_of_time() {
                    return Ok(None);
                }
                let target = oracle.track(Origin::Object(j))?;
                origins
                    .iter()
                    .map(|&o| {
                        if o == Origin::Object(j) {
                            return Ok(f64::INFINITY);
                        }
                        let chaser = oracle.track(o)?;
                        Ok(span_lower_bound_km_s(
                            chaser,
                            target,
                            (0.0, h),
                            (0.0, h),
                            step_s,
                        ))
                    })
                    .collect::<Result<Vec<f64>, PlanError>>()
                    .map(Some)
            })
            .collect::<Result<Option<Vec<_>>, _>>()?;
        Ok(into.map(|into| Self { into }))
    }

    /// The least entry cost of each unvisited object from the current position or another
    /// unvisited object (or the depot, when refuelling).
    fn entry_costs(&self, campaign: &Campaign, state: &CampaignState) -> Vec<(usize, f64)> {
        let n = campaign.len();
        let at = match state.at {
            Origin::Object(i) => i,
            Origin::Parking => n,
            Origin::Depot => n + 1,
        };
        (0..n)
            .filter(|&j| !state.visited[j] && campaign.weights()[j] > 0.0)
            .map(|j| {
                let row = &self.into[j];
                let mut c = row[at];
                for (k, &v) in row.iter().enumerate().take(n) {
                    if !state.visited[k] && k != j {
                        c = c.min(v);
                    }
                }
                if campaign.refuels()
                    && let Some(&d) = row.get(n + 1)
                {
                    c = c.min(d);
                }
                (j, c)
            })
            .collect()
    }

    /// Most weight any completion of `state` can add.
    fn weight_bound(&self, campaign: &Campaign, state: &CampaignState) -> f64 {
        let mut items = self.entry_costs(campaign, state);
        let budget = campaign.budget_km_s();
        if campaign.refuels() {
            return items
                .iter()
                .filter(|(_, c)| *c <= budget)
                .map(|(j, _)| campaign.weights()[*j])
                .sum();
        }
        let w = campaign.weights();
        let mut left = campaign.budget_left_km_s(state);
        items.retain(|(_, c)| *c <= left);
        // Fractional knapsack: the best weight per Δv first.
        items.sort_by(|a, b| {
            let ra = w[a.0] / a.1.max(1e-12);
            let rb = w[b.0] / b.1.max(1e-12);
            rb.total_cmp(&ra)
        });
        let mut gain = 0.0;
        for (j, c) in items {
            if c <= left {
                gain += w[j];
                left -= c;
            } else {
                gain += w[j] * left / c;
                break;
            }
        }
        gain
    }
}

struct Search<'a> {
    campaign: &'a Campaign,
    ctx: &'a PlanContext<'a>,
    bounds: EntryBounds,
    best: CampaignState,
    timed_out: bool,
}

impl Search<'_> {
    fn dfs(&mut self, state: &CampaignState) -> Result<(), PlanError> {
        if self.timed_out || self.ctx.out_of_time() {
            self.timed_out = true;
            return Ok(());
        }
        self.ctx.count_tour();
        if self
            .campaign
            .objective()
            .beats(&state.outcome(), &self.best.outcome())
        {
            self.best = state.clone();
        }
        // Weight sums are compared exactly; a hair of slack keeps round-off in the bound's
        // sum from cutting a branch that ties.
        let optimistic = Outcome {
            weight: state.weight + self.bounds.weight_bound(self.campaign, state) + 1e-9,
            dv_km_s: state.dv_km_s,
            end_s: state.end_s,
            cost_meur: 0.0,
        };
        if !self
            .campaign
            .objective()
            .beats(&optimistic, &self.best.outcome())
        {
            return Ok(());
        }
        let mut kids = children(self.campaign, self.ctx, state)?;
        // Cheapest leg first: good incumbents early.
        kids.sort_by(|a, b| {
            a.dv_km_s
                .total_cmp(&b.dv_km_s)
                .then_with(|| a.dests().cmp(&b.dests()))
        });
        for kid in &kids {
            self.dfs(kid)?;
            if self.timed_out {
                break;
            }
        }
        Ok(())
    }
}

impl Planner for CampaignExact {
    fn proves_optimality(&self) -> bool {
        true
    }

    fn name(&self) -> String {
        "exact".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        if campaign.len() > self.options.max_objects {
            return Err(PlanError::TooManyObjects {
                planner: self.name(),
                objects: campaign.len(),
                max: self.options.max_objects,
            });
        }
        let ctx = PlanContext::new(campaign, self.options.time_limit_s);
        let (incumbent, _) = greedy_from(campaign, &ctx, campaign.start())?;
        let Some(bounds) = EntryBounds::new(campaign, &ctx, self.options.bound_step_s)? else {
            let dests = trim_depot(incumbent.dests());
            return ctx.finish_stops(self.name(), &dests, Some(false), Some(Limit::TimeLimit));
        };
        let mut search = Search {
            campaign,
            ctx: &ctx,
            bounds,
            best: incumbent,
            timed_out: false,
        };
        search.dfs(&campaign.start())?;
        let proven = !search.timed_out;
        let stopped = search.timed_out.then_some(Limit::TimeLimit);
        let dests = trim_depot(search.best.dests());
        ctx.finish_stops(self.name(), &dests, Some(proven), stopped)
    }
}
