//! Local search: improves another planner's tour by swap, 2-opt and or-opt moves.

use std::collections::HashSet;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{
    Limit, Plan, PlanContext, PlanError, Planner, Stop, TOUR_OBJECTIVES, bad_option,
    check_time_limit,
};
use crate::problem::Problem;

/// Default budget of [`LocalOptions::max_evaluations`] (about the GA's default budget).
pub const DEFAULT_LOCAL_MAX_EVALUATIONS: u64 = 10_000;
/// Default longest segment moved by or-opt.
pub const DEFAULT_OR_OPT_MAX_SEGMENT: usize = 3;
/// Default smallest TTR gain that counts as an improvement, s (guards against cycling on
/// float noise).
pub const DEFAULT_MIN_IMPROVEMENT_S: f64 = 1e-3;
/// Neighbours scored per parallel batch in first-improvement mode. A constant, not the thread
/// count, so the accepted move does not depend on the machine.
const BATCH: usize = 32;

/// How a neighbourhood is searched.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// Take the first improving neighbour in the fixed move order (default).
    #[default]
    FirstImprovement,
    /// Score the whole neighbourhood and take the best neighbour.
    BestImprovement,
}

/// Options of [`LocalSearch`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocalOptions {
    /// Exchange two objects (default true).
    pub swap: bool,
    /// Reverse a stretch of the order (default true).
    pub two_opt: bool,
    /// Move a stretch of 1..=`or_opt_max_segment` objects elsewhere; 0 disables it (default
    /// [`DEFAULT_OR_OPT_MAX_SEGMENT`]).
    pub or_opt_max_segment: usize,
    /// Default [`Strategy::FirstImprovement`].
    pub strategy: Strategy,
    /// Neighbours scored before stopping (default [`DEFAULT_LOCAL_MAX_EVALUATIONS`]).
    pub max_evaluations: u64,
    /// Wall-clock limit, s (default none; a reached limit makes the result machine-dependent).
    pub time_limit_s: Option<f64>,
    /// Smallest TTR gain accepted, s (default [`DEFAULT_MIN_IMPROVEMENT_S`]).
    pub min_improvement_s: f64,
}

impl LocalOptions {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.min_improvement_s >= 0.0 && self.min_improvement_s.is_finite()) {
            return Err(bad_option(
                "local",
                "min_improvement_s",
                "must be finite and ≥ 0".into(),
            ));
        }
        check_time_limit("local", self.time_limit_s)
    }
}

impl Default for LocalOptions {
    fn default() -> Self {
        Self {
            swap: true,
            two_opt: true,
            or_opt_max_segment: DEFAULT_OR_OPT_MAX_SEGMENT,
            strategy: Strategy::FirstImprovement,
            max_evaluations: DEFAULT_LOCAL_MAX_EVALUATIONS,
            time_limit_s: None,
            min_improvement_s: DEFAULT_MIN_IMPROVEMENT_S,
        }
    }
}

/// Runs `start`, then moves to an improving neighbour (swap, 2-opt, or-opt) until none
/// improves by `min_improvement_s` or the budget runs out. Neighbours share the unchanged
/// prefix of the current tour (its legs are cached) and a neighbour is abandoned as soon as
/// its elapsed time reaches the current TTR, since it can no longer improve. Infeasible
/// neighbours are skipped, so the tour stays feasible.
pub struct LocalSearch {
    pub start: Box<dyn Planner>,
    pub options: LocalOptions,
}

impl LocalSearch {
    pub fn new(start: Box<dyn Planner>) -> Self {
        Self {
            start,
            options: LocalOptions::default(),
        }
    }
}

/// Every neighbour of `order` (deduplicated, in a fixed order) with the first position where
/// it differs.
fn neighbours(order: &[usize], o: &LocalOptions) -> Vec<(Vec<usize>, usize)> {
    let n = order.len();
    let mut out = Vec::new();
    let mut seen: HashSet<Vec<usize>> = HashSet::new();
    let mut push = |cand: Vec<usize>| {
        if let Some(first) = cand.iter().zip(order).position(|(a, b)| a != b)
            && seen.insert(cand.clone())
        {
            out.push((cand, first));
        }
    };
    if o.two_opt {
        for i in 0..n {
            for j in i + 1..n {
                let mut c = order.to_vec();
                c[i..=j].reverse();
                push(c);
            }
        }
    }
    if o.swap {
        for i in 0..n {
            for j in i + 1..n {
                let mut c = order.to_vec();
                c.swap(i, j);
                push(c);
            }
        }
    }
    for len in 1..=o.or_opt_max_segment.min(n.saturating_sub(1)) {
        for i in 0..=n - len {
            let mut rest = order.to_vec();
            let segment: Vec<usize> = rest.drain(i..i + len).collect();
            for p in 0..=rest.len() {
                if p == i {
                    continue;
                }
                let mut c = rest.clone();
                c.splice(p..p, segment.iter().copied());
                push(c);
            }
        }
    }
    out
}

/// States after each prefix of `order` (`stops[k]` after k legs); `None` if a leg fails.
fn prefix_stops(ctx: &PlanContext<'_>, order: &[usize]) -> Result<Option<Vec<Stop>>, PlanError> {
    let mut stops = Vec::with_capacity(order.len() + 1);
    stops.push(Stop::START);
    for &to in order {
        let Some((next, _)) = ctx.step(stops.last().unwrap_or(&Stop::START), to)? else {
            return Ok(None);
        };
        stops.push(next);
    }
    Ok(Some(stops))
}

impl Planner for LocalSearch {
    fn name(&self) -> String {
        format!("local({})", self.start.name())
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError> {
        let o = &self.options;
        o.validate()?;
        let ctx = PlanContext::new(problem, o.time_limit_s);
        // The start planner runs under this search's time limit.
        let start = crate::plan::with_deadline(ctx.deadline(), || self.start.plan(problem, seed))?;
        let n = ctx.n;
        let mut order = start.order.clone();
        let mut stops = prefix_stops(&ctx, &order)?
            .ok_or_else(|| ctx.infeasible("local", "the start planner's tour does not fly"))?;
        let mut ttr = stops.last().map_or(0.0, |s| s.arrive_s);
        let mut evaluations: u64 = 0;
        let mut stopped_by = None;

        'search: loop {
            let moves = neighbours(&order, o);
            let mut accepted: Option<(Vec<usize>, f64)> = None;
            let target = ttr - o.min_improvement_s;
            for batch in moves.chunks(BATCH) {
                if ctx.out_of_time() {
                    stopped_by = Some(Limit::TimeLimit);
                    break 'search;
                }
                let room = o.max_evaluations.saturating_sub(evaluations);
                if room == 0 {
                    stopped_by = Some(Limit::EvaluationBudget);
                    break 'search;
                }
                let batch = &batch[..batch.len().min(room as usize)];
                evaluations += batch.len() as u64;
                let scored = batch
                    .par_iter()
                    .map(|(cand, first)| {
                        let w = ctx.walk(stops[*first], cand, *first, target)?;
                        Ok((w.complete(n) && w.stop.arrive_s < target).then_some(w.stop.arrive_s))
                    })
                    .collect::<Result<Vec<_>, PlanError>>()?;
                for (k, s) in scored.into_iter().enumerate() {
                    let Some(t) = s else { continue };
                    if accepted.as_ref().is_none_or(|a| t < a.1) {
                        accepted = Some((batch[k].0.clone(), t));
                        if o.strategy == Strategy::FirstImprovement {
                            break;
                        }
                    }
                }
                if accepted.is_some() && o.strategy == Strategy::FirstImprovement {
                    break;
                }
            }
            let Some((better, t)) = accepted else {
                break;
            };
            order = better;
            ttr = t;
            stops = prefix_stops(&ctx, &order)?
                .ok_or_else(|| ctx.infeasible("local", "an accepted neighbour does not fly"))?;
        }
        let mut plan = ctx.finish(self.name(), order, None, stopped_by)?;
        plan.stats.leg_queries += start.stats.leg_queries;
        plan.stats.tours_evaluated += start.stats.tours_evaluated;
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbourhood_is_distinct_permutations() {
        let order: Vec<usize> = (0..6).collect();
        let moves = neighbours(&order, &LocalOptions::default());
        let set: HashSet<&Vec<usize>> = moves.iter().map(|m| &m.0).collect();
        assert_eq!(set.len(), moves.len());
        for (m, first) in &moves {
            assert_ne!(m, &order);
            let mut s = m.clone();
            s.sort_unstable();
            assert_eq!(s, order);
            assert!(m[..*first] == order[..*first] && m[*first] != order[*first]);
        }
        // 2-opt gives all 15 reversals; swaps of adjacent pairs coincide with them.
        let two_opt_only = LocalOptions {
            swap: false,
            or_opt_max_segment: 0,
            ..LocalOptions::default()
        };
        assert_eq!(neighbours(&order, &two_opt_only).len(), 15);
    }
}
