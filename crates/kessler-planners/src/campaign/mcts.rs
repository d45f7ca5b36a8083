//! Campaign Monte Carlo tree search (UCT, single player), the plain baseline of the seed
//! authors' campaign follow-up (arXiv 2602.17685).

use serde::{Deserialize, Serialize};

use super::beam::children;
use super::greedy::{best_next, greedy_from};
use super::{Campaign, CampaignPlan, CampaignState, Dest, trim_depot};
use crate::objective::Objective;
use crate::plan::{Limit, PlanContext, PlanError, Planner, SUBSET_OBJECTIVES};
use crate::planners::mcts::{Rollout, check_mcts_options};
use crate::rng;

/// Options of [`CampaignMcts`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignMctsOptions {
    /// Tree iterations.
    pub iterations: usize,
    /// The UCT exploration constant, in units of greedy's weight (one more visit of ~6 is
    /// worth about 0.15).
    pub exploration: f64,
    pub rollout: Rollout,
    /// Wall-clock limit, s (`null`: none); the best campaign found by then is returned.
    pub time_limit_s: Option<f64>,
}

impl Default for CampaignMctsOptions {
    fn default() -> Self {
        Self {
            iterations: 200,
            exploration: 0.3,
            rollout: Rollout::Greedy,
            time_limit_s: None,
        }
    }
}

impl CampaignMctsOptions {
    pub fn validate(&self) -> Result<(), PlanError> {
        check_mcts_options(self.iterations, self.exploration, self.time_limit_s)
    }
}

/// Monte Carlo tree search over partial campaigns: each iteration descends by UCT (the mean
/// value plus `exploration` × √(ln N / n)), adds one child — the next untried stop (object or depot,
/// the same moves as `beam`), flown exactly — completes it by a `rollout` (greedy's walk, or
/// uniformly random stops that fly) and backs the value up: the campaign's weight over
/// greedy's (1 = greedy's; at least 1 visit's weight as the unit when greedy visits none).
/// Greedy's campaign is the first incumbent, so the result is never worse than greedy's; a
/// tree searched to the end stops the search and the plan is proven optimal (every plan of
/// the model's legs). Deterministic for a seed, except where `time_limit_s` stops it.
#[derive(Debug, Clone, Copy, Default)]
pub struct CampaignMcts {
    pub options: CampaignMctsOptions,
}

struct Node {
    parent: Option<usize>,
    state: CampaignState,
    children: Vec<usize>,
    /// Children not flown yet (None: not listed yet).
    untried: Option<Vec<CampaignState>>,
    visits: u32,
    value: f64,
    exhausted: bool,
}

/// A uniformly random completion of `state`: random stops (objects, or the depot when
/// nothing else flies and refuelling helps) until none flies.
fn random_rollout(
    campaign: &Campaign,
    ctx: &PlanContext,
    mut state: CampaignState,
    r: &mut rand_chacha::ChaCha8Rng,
) -> Result<CampaignState, PlanError> {
    loop {
        let mut left: Vec<usize> = campaign
            .candidates(&state, false)?
            .into_iter()
            .map(|(j, _)| j)
            .collect();
        let mut next = None;
        while !left.is_empty() {
            let k = rng::below(r, left.len());
            let j = left.swap_remove(k);
            if let Some(s) = campaign.step(ctx, &state, Dest::Object(j))? {
                next = Some(s);
                break;
            }
        }
        match next {
            Some(s) => state = s,
            None => {
                if campaign.refuels()
                    && state.dv_since_refuel_km_s > 0.0
                    && let Some(refuelled) = campaign.step(ctx, &state, Dest::Depot)?
                    && let Some(s) = best_next(campaign, ctx, &refuelled)?
                {
                    state = s;
                    continue;
                }
                return Ok(state);
            }
        }
    }
}

impl Planner for CampaignMcts {
    fn proves_optimality(&self) -> bool {
        true
    }

    fn name(&self) -> String {
        match self.options.rollout {
            Rollout::Greedy => "mcts".into(),
            Rollout::Random => "mcts-random".into(),
        }
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn plan(&self, campaign: &Campaign, seed: u64) -> Result<CampaignPlan, PlanError> {
        self.options.validate()?;
        let ctx = PlanContext::new(campaign, self.options.time_limit_s);
        let mut r = rng::rng(seed, 0xC3A7);
        let objective = campaign.objective();
        let (mut best, mut stopped) = greedy_from(campaign, &ctx, campaign.start())?;
        let unit = value_unit(campaign, best.weight);
        let mut tree = vec![Node {
            parent: None,
            state: campaign.start(),
            children: Vec::new(),
            untried: None,
            visits: 0,
            value: 0.0,
            exhausted: false,
        }];
        for _ in 0..self.options.iterations {
            if stopped.is_some() || tree[0].exhausted {
                break;
            }
            if ctx.out_of_time() {
                stopped = Some(Limit::TimeLimit);
                break;
            }
            let k = select(campaign, &ctx, &mut tree, self.options.exploration, &mut r)?;
            let k = expand(&mut tree, k);
            // Rollout.
            let end = match self.options.rollout {
                Rollout::Greedy => {
                    let (end, limit) = greedy_from(campaign, &ctx, tree[k].state.clone())?;
                    stopped = stopped.or(limit);
                    end
                }
                Rollout::Random => random_rollout(campaign, &ctx, tree[k].state.clone(), &mut r)?,
            };
            ctx.count_tour();
            if objective.beats(&end.outcome(), &best.outcome()) {
                best = end.clone();
            }
            back_up(&mut tree, k, end.weight / unit);
        }
        // Past the time limit a node's children may have been listed in part: no proof then.
        let proven = (tree[0].exhausted && stopped.is_none() && !ctx.out_of_time()).then_some(true);
        ctx.finish_stops(self.name(), &trim_depot(best.dests()), proven, stopped)
    }
}

/// The unit of a rollout's value: greedy's weight, else the least positive weight, else 1.
fn value_unit(campaign: &Campaign, greedy_weight: f64) -> f64 {
    let min_weight = campaign
        .weights()
        .iter()
        .copied()
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    if greedy_weight > 0.0 {
        greedy_weight
    } else if min_weight.is_finite() {
        min_weight
    } else {
        1.0
    }
}

/// Selection by UCT, past exhausted subtrees; a node's children are listed (and shuffled by
/// `r`) when it is first reached. The node reached.
fn select(
    campaign: &Campaign,
    ctx: &PlanContext,
    tree: &mut [Node],
    exploration: f64,
    r: &mut rand_chacha::ChaCha8Rng,
) -> Result<usize, PlanError> {
    let mut k = 0;
    loop {
        if tree[k].untried.is_none() {
            let mut kids = children(campaign, ctx, &tree[k].state)?;
            rng::shuffle(r, &mut kids);
            tree[k].untried = Some(kids);
        }
        if tree[k].untried.as_ref().is_some_and(|u| !u.is_empty()) || tree[k].children.is_empty() {
            break;
        }
        let pick = crate::uct::uct_pick(tree, tree[k].visits, &tree[k].children, exploration);
        let Some(c) = pick else { break };
        k = c;
    }
    Ok(k)
}

/// Expansion: the next untried child of node `k`, or `k` itself when none is left.
fn expand(tree: &mut Vec<Node>, k: usize) -> usize {
    let Some(child) = tree[k].untried.as_mut().and_then(Vec::pop) else {
        return k;
    };
    tree.push(Node {
        parent: Some(k),
        state: child,
        children: Vec::new(),
        untried: None,
        visits: 0,
        value: 0.0,
        exhausted: false,
    });
    let c = tree.len() - 1;
    tree[k].children.push(c);
    c
}

/// Backpropagation of `value` from node `k`, marking the subtrees now searched to the end.
fn back_up(tree: &mut [Node], k: usize, value: f64) {
    // A leaf with no child flies no further: its subtree is searched.
    if tree[k].untried.as_ref().is_some_and(Vec::is_empty) && tree[k].children.is_empty() {
        tree[k].exhausted = true;
    }
    let mut up = Some(k);
    while let Some(u) = up {
        tree[u].visits += 1;
        tree[u].value += value;
        if !tree[u].exhausted
            && tree[u].untried.as_ref().is_some_and(Vec::is_empty)
            && tree[u].children.iter().all(|&c| tree[c].exhausted)
        {
            tree[u].exhausted = true;
        }
        up = tree[u].parent;
    }
}

impl crate::uct::UctNode for Node {
    fn stats(&self) -> crate::uct::ChildStats {
        crate::uct::ChildStats {
            visits: self.visits,
            value: self.value,
            exhausted: self.exhausted,
        }
    }
}
