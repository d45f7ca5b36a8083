//! The seed's greedy planner (SPEC §8).

use rayon::prelude::*;

use crate::objective::Objective;
use crate::plan::{Plan, PlanContext, PlanError, Planner, Stop};
use crate::problem::Problem;

/// The objects not in `done`.
pub(crate) fn remaining(n: usize, done: &[usize]) -> Vec<usize> {
    (0..n).filter(|j| !done.contains(j)).collect()
}

/// From the current object, go to the unvisited object whose leg takes the least time
/// (arrive − ready; ties go to the lower object index); under the objective `min-dv`, the one
/// whose leg costs the least Δv. The legs of one step are computed in parallel. Infeasible
/// legs are skipped; if every remaining leg is infeasible greedy does not backtrack and fails
/// with [`PlanError::Infeasible`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GreedyPlanner;

/// One greedy step: the best feasible next object from `stop`, by leg duration (by leg Δv
/// under `min-dv`).
pub(crate) fn best_next(
    ctx: &PlanContext<'_>,
    stop: &Stop,
    unvisited: &[usize],
) -> Result<Option<(usize, Stop)>, PlanError> {
    let by_dv = ctx.problem.objective() == Objective::MinDv;
    let legs = unvisited
        .par_iter()
        .map(|&j| {
            Ok(ctx.step(stop, j)?.map(|(next, leg)| {
                let cost = if by_dv { leg.dv_km_s } else { leg.duration_s() };
                (cost, j, next)
            }))
        })
        .collect::<Result<Vec<_>, PlanError>>()?;
    Ok(legs
        .into_iter()
        .flatten()
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
        .map(|(_, j, next)| (j, next)))
}

/// Greedy from `stop` over `unvisited`, appending to `order`; `false` at a dead end.
pub(crate) fn complete_greedily(
    ctx: &PlanContext<'_>,
    mut stop: Stop,
    order: &mut Vec<usize>,
    unvisited: &mut Vec<usize>,
) -> Result<bool, PlanError> {
    while !unvisited.is_empty() {
        // Under a time limit (greedy run by a planner that has one) the limit is kept.
        if ctx.out_of_time() {
            return Err(ctx.time_limit_error("greedy"));
        }
        let Some((j, next)) = best_next(ctx, &stop, unvisited)? else {
            return Ok(false);
        };
        order.push(j);
        unvisited.retain(|&u| u != j);
        stop = next;
    }
    Ok(true)
}

impl Planner for GreedyPlanner {
    fn name(&self) -> String {
        "greedy".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        &[Objective::MinTime, Objective::MinDv]
    }

    fn replans_online(&self) -> bool {
        true
    }

    fn next_from(
        &self,
        problem: &Problem,
        done: &[usize],
        stop: &Stop,
        _seed: u64,
    ) -> Result<Option<usize>, PlanError> {
        let ctx = PlanContext::new(problem, None);
        Ok(best_next(&ctx, stop, &remaining(ctx.n, done))?.map(|(j, _)| j))
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        let ctx = PlanContext::new(problem, None);
        ctx.count_tour();
        let mut order = Vec::with_capacity(ctx.n);
        let mut unvisited: Vec<usize> = (0..ctx.n).collect();
        if complete_greedily(&ctx, Stop::START, &mut order, &mut unvisited)? {
            ctx.finish(self.name(), order, None, None)
        } else {
            Err(ctx.infeasible(
                "greedy",
                format!(
                    "dead end after {} of {} objects: no feasible leg to any of the objects \
                     left (NORAD {:?})",
                    order.len(),
                    ctx.n,
                    ctx.norads(&unvisited)
                ),
            ))
        }
    }
}
