//! Exact planning: dynamic programming for FIFO models, branch and bound otherwise.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{
    Limit, Plan, PlanContext, PlanError, Planner, Stop, TOUR_OBJECTIVES, bad_option,
    check_time_limit,
};
use crate::planners::beam::beam_search;
use crate::problem::Problem;

/// Default wall-clock limit of [`ExactPlanner`], s.
pub const DEFAULT_EXACT_TIME_LIMIT_S: f64 = 60.0;
/// Default beam width of the incumbent search of [`ExactPlanner`].
pub const DEFAULT_EXACT_INCUMBENT_WIDTH: usize = 8;
/// Most objects the dynamic programme takes (its states are subsets: 2ⁿ·n of them).
pub const MAX_DP_OBJECTS: usize = 24;
/// Slack of the bound per remaining leg, s: covers float rounding of a sum of leg times, so a
/// branch is never cut by rounding alone.
const BOUND_SLACK_S: f64 = 1e-6;

/// Lowest TTR any completion can reach: the arrival plus, for each remaining leg, the service
/// time and the shortest leg (less the rounding slack). Exactly the arrival when nothing
/// remains or the per-leg bound is 0.
fn lower_bound(arrive_s: f64, remaining: f64, per_leg: f64) -> f64 {
    arrive_s + remaining * (per_leg - BOUND_SLACK_S).max(0.0)
}

/// Which exact method to use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExactMethod {
    /// Dynamic programming when the model is FIFO (`min-time`) and the mission has no finite
    /// Δv budget; branch and bound otherwise.
    #[default]
    Auto,
    /// Dynamic programming over (visited set, current object) keeping the earliest arrival.
    /// Exact only for FIFO models without a Δv budget; on others it is a heuristic and the
    /// plan says `proven_optimal: Some(false)`.
    Dp,
    /// Depth-first branch and bound, exact for every model.
    BranchAndBound,
}

/// Optimal visiting order, or the best found within a time limit.
///
/// - **DP** (`min-time`, SPEC §4): the state is (set of visited objects, current object) and
///   only the earliest arrival of a state is kept. That is exact because the model is FIFO:
///   arriving earlier can never make a later leg arrive later, so an earlier state dominates.
///   About n²·2ⁿ⁻¹ legs, computed in parallel per state.
/// - **Branch and bound** (`paper`, or a finite Δv budget where states also differ in Δv):
///   depth first, children in order of arrival (the first dive is greedy); a branch is cut when
///   arrival + (objects left) × (service time + `min_leg_duration_s`) cannot beat the
///   incumbent. The bound is admissible when `min_leg_duration_s` is a true lower bound on leg
///   time; every leg seen is checked against it and a violation voids the optimality claim.
///   Without a useful bound this enumerates most of the n! orders: practical to ~8 objects
///   for `paper`.
///
/// Both start from an incumbent found by beam search (`incumbent_width`), which is also the
/// answer if the time limit stops the search (`proven_optimal: Some(false)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExactPlanner {
    /// Method (default [`ExactMethod::Auto`]).
    pub method: ExactMethod,
    /// Wall-clock limit, s; `None` runs to the end (default
    /// [`DEFAULT_EXACT_TIME_LIMIT_S`]). A limit that is reached makes the result depend on
    /// the machine.
    pub time_limit_s: Option<f64>,
    /// Lower bound on every leg's duration used by branch and bound, s; `None` (the default)
    /// takes the model's own ([`kessler_transfers::TransferModel::min_leg_duration_s`], its
    /// shortest time of flight). 0 is always admissible.
    pub min_leg_duration_s: Option<f64>,
    /// Beam width of the incumbent search; 0 starts without one (default
    /// [`DEFAULT_EXACT_INCUMBENT_WIDTH`]).
    pub incumbent_width: usize,
}

impl Default for ExactPlanner {
    fn default() -> Self {
        Self {
            method: ExactMethod::Auto,
            time_limit_s: Some(DEFAULT_EXACT_TIME_LIMIT_S),
            min_leg_duration_s: None,
            incumbent_width: DEFAULT_EXACT_INCUMBENT_WIDTH,
        }
    }
}

impl ExactPlanner {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        if let Some(m) = self.min_leg_duration_s
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(bad_option(
                "exact",
                "min_leg_duration_s",
                format!("{m} must be finite and ≥ 0"),
            ));
        }
        check_time_limit("exact", self.time_limit_s)
    }
}

/// Whether earliest-arrival DP is exact for this oracle's model and mission.
fn dp_is_exact(ctx: &PlanContext<'_>) -> bool {
    ctx.oracle.model().is_fifo() && !ctx.has_budget()
}

/// Outcome of a search: the best order found (if it beat the incumbent) and whether it ran to
/// the end.
struct Outcome {
    best: Option<(Vec<usize>, f64)>,
    finished: bool,
}

impl Planner for ExactPlanner {
    fn proves_optimality(&self) -> bool {
        true
    }

    fn name(&self) -> String {
        "exact".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        self.validate()?;
        let min_leg_s = self
            .min_leg_duration_s
            .unwrap_or_else(|| problem.model().min_leg_duration_s());
        let ctx = PlanContext::new(problem, self.time_limit_s);
        let use_dp = match self.method {
            ExactMethod::Auto => dp_is_exact(&ctx),
            ExactMethod::Dp => true,
            ExactMethod::BranchAndBound => false,
        };
        if use_dp && ctx.n > MAX_DP_OBJECTS {
            return Err(PlanError::TooManyObjects {
                planner: "exact (dp)".into(),
                objects: ctx.n,
                max: MAX_DP_OBJECTS,
            });
        }
        let incumbent = if self.incumbent_width > 0 {
            match beam_search(&ctx, self.incumbent_width, true) {
                Ok(found) => found,
                // Out of time already: the search below stops at once and says so.
                Err(PlanError::TimeLimit { .. }) => None,
                Err(e) => return Err(e),
            }
        } else {
            None
        };
        let cut = incumbent.as_ref().map_or(f64::INFINITY, |b| b.1);
        let (outcome, exact_method) = if use_dp {
            let (outcome, bound_held) = dp(&ctx, cut, min_leg_s)?;
            (outcome, bound_held && dp_is_exact(&ctx))
        } else {
            let mut bnb = Bnb {
                ctx: &ctx,
                per_leg: ctx.service_s() + min_leg_s,
                min_leg: min_leg_s,
                best: None,
                cut,
                aborted: false,
                bound_violated: false,
            };
            let mut order = Vec::with_capacity(ctx.n);
            let mut visited = vec![false; ctx.n];
            bnb.dfs(Stop::START, &mut order, &mut visited)?;
            let valid = !bnb.bound_violated;
            (
                Outcome {
                    best: bnb.best,
                    finished: !bnb.aborted,
                },
                valid,
            )
        };
        let proven = outcome.finished && exact_method;
        let stopped_by = (!outcome.finished).then_some(Limit::TimeLimit);
        let order = match (outcome.best, incumbent) {
            (Some((order, _)), _) => order,
            (None, Some((order, _))) => order,
            (None, None) if proven => {
                return Err(ctx.infeasible("exact", "no order flies every leg (proven)"));
            }
            (None, None) if outcome.finished => {
                return Err(ctx.infeasible("exact", "the search found no order that flies"));
            }
            (None, None) => return Err(ctx.time_limit_error("exact")),
        };
        ctx.finish(self.name(), order, Some(proven), stopped_by)
    }
}

/// A DP state: how the chaser got to (`mask`, `last`) earliest.
#[derive(Clone, Copy)]
struct State {
    mask: u32,
    last: usize,
    stop: Stop,
    /// Index of the predecessor in the previous layer.
    parent: usize,
}

/// Earliest-arrival DP layer by layer (layer k: states with k objects visited). Children whose
/// bound cannot beat `cut` (the incumbent's TTR) are dropped.
/// A DP run's result and whether the leg bound held on every leg it saw.
fn dp(ctx: &PlanContext<'_>, cut: f64, min_leg: f64) -> Result<(Outcome, bool), PlanError> {
    let per_leg = ctx.service_s() + min_leg;
    let violated = AtomicBool::new(false);
    let outcome = dp_layers(ctx, cut, per_leg, min_leg, &violated)?;
    Ok((outcome, !violated.load(Ordering::Relaxed)))
}

fn dp_layers(
    ctx: &PlanContext<'_>,
    cut: f64,
    per_leg: f64,
    min_leg: f64,
    violated: &AtomicBool,
) -> Result<Outcome, PlanError> {
    let n = ctx.n;
    let mut layers: Vec<Vec<State>> = vec![vec![State {
        mask: 0,
        last: usize::MAX,
        stop: Stop::START,
        parent: usize::MAX,
    }]];
    let timed_out = AtomicBool::new(false);
    for depth in 0..n {
        let remaining_after = (n - depth - 1) as f64;
        let layer = &layers[depth];
        let expanded = layer
            .par_iter()
            .map(|s| {
                let mut out = Vec::new();
                if timed_out.load(Ordering::Relaxed) || ctx.out_of_time() {
                    timed_out.store(true, Ordering::Relaxed);
                    return Ok(out);
                }
                for j in (0..n).filter(|j| s.mask & (1 << j) == 0) {
                    if let Some((next, leg)) = ctx.step(&s.stop, j)? {
                        if leg.duration_s() < min_leg - BOUND_SLACK_S {
                            violated.store(true, Ordering::Relaxed);
                        }
                        if lower_bound(next.arrive_s, remaining_after, per_leg) < cut {
                            out.push((j, next));
                        }
                    }
                }
                Ok(out)
            })
            .collect::<Result<Vec<_>, PlanError>>()?;
        if timed_out.load(Ordering::Relaxed) {
            return Ok(Outcome {
                best: None,
                finished: false,
            });
        }
        let next = merge_children(layer, expanded);
        if next.is_empty() {
            // Nothing can beat the incumbent (or nothing is feasible).
            return Ok(Outcome {
                best: None,
                finished: true,
            });
        }
        layers.push(next);
    }
    let best = earliest_tour(&layers);
    ctx.count_tour();
    Ok(Outcome {
        best: Some(best),
        finished: true,
    })
}

/// The states of the next layer from each parent's children, merged in (parent, object)
/// order; a strictly earlier arrival replaces.
fn merge_children(layer: &[State], expanded: Vec<Vec<(usize, Stop)>>) -> Vec<State> {
    let mut index: HashMap<(u32, usize), usize> = HashMap::new();
    let mut next: Vec<State> = Vec::new();
    for (parent, children) in expanded.into_iter().enumerate() {
        let mask = layer[parent].mask;
        for (j, stop) in children {
            let key = (mask | (1 << j), j);
            let cand = State {
                mask: key.0,
                last: j,
                stop,
                parent,
            };
            match index.get(&key) {
                Some(&k) if next[k].stop.arrive_s <= stop.arrive_s => {}
                Some(&k) => next[k] = cand,
                None => {
                    index.insert(key, next.len());
                    next.push(cand);
                }
            }
        }
    }
    next
}

/// The order and TTR of the earliest arrival in the last layer (ties to the first state),
/// traced back through its parents.
fn earliest_tour(layers: &[Vec<State>]) -> (Vec<usize>, f64) {
    let n = layers.len() - 1;
    let last = &layers[n];
    let mut best = 0;
    for (k, s) in last.iter().enumerate() {
        if s.stop.arrive_s < last[best].stop.arrive_s {
            best = k;
        }
    }
    let ttr = last[best].stop.arrive_s;
    let mut order = Vec::with_capacity(n);
    let mut k = best;
    for depth in (1..=n).rev() {
        let s = layers[depth][k];
        order.push(s.last);
        k = s.parent;
    }
    order.reverse();
    (order, ttr)
}

struct Bnb<'c, 'a> {
    ctx: &'c PlanContext<'a>,
    per_leg: f64,
    min_leg: f64,
    best: Option<(Vec<usize>, f64)>,
    /// TTR to beat: the best so far (incumbent included).
    cut: f64,
    aborted: bool,
    bound_violated: bool,
}

impl Bnb<'_, '_> {
    fn dfs(
        &mut self,
        stop: Stop,
        order: &mut Vec<usize>,
        visited: &mut Vec<bool>,
    ) -> Result<(), PlanError> {
        if self.aborted {
            return Ok(());
        }
        if self.ctx.out_of_time() {
            self.aborted = true;
            return Ok(());
        }
        let n = self.ctx.n;
        if order.len() == n {
            self.ctx.count_tour();
            if stop.arrive_s < self.cut {
                self.cut = stop.arrive_s;
                self.best = Some((order.clone(), stop.arrive_s));
            }
            return Ok(());
        }
        let ctx = self.ctx;
        let unvisited: Vec<usize> = (0..n).filter(|&j| !visited[j]).collect();
        let legs = unvisited
            .par_iter()
            .map(|&j| {
                Ok(ctx
                    .step(&stop, j)?
                    .map(|(next, leg)| (j, next, leg.duration_s())))
            })
            .collect::<Result<Vec<_>, PlanError>>()?;
        let mut children: Vec<(usize, Stop)> = Vec::with_capacity(legs.len());
        for (j, next, duration) in legs.into_iter().flatten() {
            if duration < self.min_leg - BOUND_SLACK_S && !self.bound_violated {
                // Not a lower bound after all: continue with the service time alone (always
                // admissible); cuts made so far may have been wrong, so nothing is proven.
                self.bound_violated = true;
                self.per_leg = self.ctx.service_s();
            }
            children.push((j, next));
        }
        children.sort_by(|a, b| a.1.arrive_s.total_cmp(&b.1.arrive_s).then(a.0.cmp(&b.0)));
        let remaining_after = (n - order.len() - 1) as f64;
        for (j, next) in children {
            // Children are sorted by arrival, so the bounds of the rest are no smaller.
            if lower_bound(next.arrive_s, remaining_after, self.per_leg) >= self.cut {
                break;
            }
            order.push(j);
            visited[j] = true;
            self.dfs(next, order, visited)?;
            visited[j] = false;
            order.pop();
            if self.aborted {
                break;
            }
        }
        Ok(())
    }
}
