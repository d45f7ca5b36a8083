//! The random baseline: a uniformly random visiting order.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{Plan, PlanContext, PlanError, Planner, Stop, bad_option};
use crate::problem::Problem;
use crate::rng;

/// Default for [`RandomPlanner::max_attempts`].
pub const DEFAULT_RANDOM_ATTEMPTS: usize = 100;

/// Builds the order one object at a time, each drawn uniformly from the unvisited objects
/// whose leg is feasible (an infeasible draw is set aside for that step and another is drawn).
/// When every leg of every object is feasible this is a uniformly random permutation that
/// costs exactly one leg per object. A dead end (no feasible next object) restarts the draw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomPlanner {
    /// Restarts after dead ends before giving up with [`PlanError::Infeasible`]
    /// (default [`DEFAULT_RANDOM_ATTEMPTS`]).
    pub max_attempts: usize,
}

impl RandomPlanner {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.max_attempts == 0 {
            return Err(bad_option(
                "random",
                "max_attempts",
                "must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

impl Default for RandomPlanner {
    fn default() -> Self {
        Self {
            max_attempts: DEFAULT_RANDOM_ATTEMPTS,
        }
    }
}

/// A uniformly random feasible next object from `stop` among `unvisited`, and where it leaves
/// the chaser: objects are drawn without replacement until one's leg flies (`None`: none does).
pub(crate) fn random_next(
    ctx: &PlanContext<'_>,
    stop: &Stop,
    unvisited: &[usize],
    r: &mut ChaCha8Rng,
) -> Result<Option<(usize, Stop)>, PlanError> {
    let mut candidates = unvisited.to_vec();
    while !candidates.is_empty() {
        let to = candidates.swap_remove(rng::below(r, candidates.len()));
        if let Some((next, _)) = ctx.step(stop, to)? {
            return Ok(Some((to, next)));
        }
    }
    Ok(None)
}

impl Planner for RandomPlanner {
    fn name(&self) -> String {
        "random".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        // A random order is as good a draw for one objective as for another.
        &[Objective::MinTime, Objective::MinDv]
    }

    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError> {
        self.validate()?;
        let ctx = PlanContext::new(problem, None);
        let mut r = rng::rng(seed, 0);
        let n = ctx.n;
        let mut deepest = 0;
        for _ in 0..self.max_attempts {
            ctx.count_tour();
            let mut order = Vec::with_capacity(n);
            let mut unvisited: Vec<usize> = (0..n).collect();
            let mut stop = Stop::START;
            loop {
                if unvisited.is_empty() {
                    return ctx.finish(self.name(), order, None, None);
                }
                let Some((to, next)) = random_next(&ctx, &stop, &unvisited, &mut r)? else {
                    deepest = deepest.max(order.len());
                    break;
                };
                stop = next;
                order.push(to);
                unvisited.retain(|&u| u != to);
            }
        }
        Err(ctx.infeasible(
            "random",
            format!(
                "{} attempts all reached a dead end (at best after {deepest} of {n} objects)",
                self.max_attempts
            ),
        ))
    }
}
