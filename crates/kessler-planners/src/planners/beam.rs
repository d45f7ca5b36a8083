//! Beam search over partial tours.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{Plan, PlanContext, PlanError, Planner, Stop, TOUR_OBJECTIVES, bad_option};
use crate::problem::Problem;

/// Default for [`BeamPlanner::width`].
pub const DEFAULT_BEAM_WIDTH: usize = 8;

/// Breadth-first over tour prefixes, keeping after each step the `width` prefixes whose
/// chaser arrived earliest (elapsed time is the natural score: TTR is the elapsed time of the
/// full tour). Width 1 is greedy by arrival time (what SPEC §8's greedy is when legs start at
/// the ready time). Work is about `width × n² / 2` legs, computed in parallel per step.
///
/// With `merge` (default), prefixes with the same visited set and current object keep only the
/// earliest-arriving one: exact dominance under a FIFO model (`min-time`), a diversity
/// heuristic otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BeamPlanner {
    /// Prefixes kept per step (default [`DEFAULT_BEAM_WIDTH`]).
    pub width: usize,
    /// Merge prefixes with the same visited set and current object (default true).
    pub merge: bool,
}

impl BeamPlanner {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.width == 0 {
            return Err(bad_option("beam", "width", "must be at least 1".into()));
        }
        Ok(())
    }
}

impl Default for BeamPlanner {
    fn default() -> Self {
        Self {
            width: DEFAULT_BEAM_WIDTH,
            merge: true,
        }
    }
}

#[derive(Clone)]
struct Prefix {
    order: Vec<usize>,
    stop: Stop,
}

/// Beam search on `ctx`: the best complete order and its TTR, or `None` if every prefix died.
pub(crate) fn beam_search(
    ctx: &PlanContext<'_>,
    width: usize,
    merge: bool,
) -> Result<Option<(Vec<usize>, f64)>, PlanError> {
    beam_search_from(ctx, Vec::new(), Stop::START, width, merge)
}

/// Beam search completing the tour that visited `done` and stands at `stop`.
fn beam_search_from(
    ctx: &PlanContext<'_>,
    done: Vec<usize>,
    stop: Stop,
    width: usize,
    merge: bool,
) -> Result<Option<(Vec<usize>, f64)>, PlanError> {
    let n = ctx.n;
    let steps = n.saturating_sub(done.len());
    let mut beam = vec![Prefix { order: done, stop }];
    for _ in 0..steps {
        // The time limit is kept: past it there is no complete tour to return.
        if ctx.out_of_time() {
            return Err(ctx.time_limit_error("beam"));
        }
        let children: Vec<(usize, usize)> = beam
            .iter()
            .enumerate()
            .flat_map(|(p, prefix)| {
                (0..n)
                    .filter(|j| !prefix.order.contains(j))
                    .map(move |j| (p, j))
            })
            .collect();
        let stepped = children
            .par_iter()
            .map(|&(p, j)| Ok(ctx.step(&beam[p].stop, j)?.map(|(s, _)| (p, j, s))))
            .collect::<Result<Vec<_>, PlanError>>()?;
        let next: Vec<(usize, usize, Stop)> = stepped.into_iter().flatten().collect();
        // Earliest arrival first; ties by parent rank then object index (deterministic). With
        // `merge`, one prefix per (visited set, last object).
        let kept: Vec<Prefix> = crate::beam_depth::next_depth(
            next,
            width,
            |&(p, j, _)| {
                merge.then(|| {
                    let mut set = vec![false; n];
                    for &i in &beam[p].order {
                        set[i] = true;
                    }
                    set[j] = true;
                    (set, j)
                })
            },
            |a, b| {
                a.2.arrive_s
                    .total_cmp(&b.2.arrive_s)
                    .then(a.0.cmp(&b.0))
                    .then(a.1.cmp(&b.1))
            },
        )
        .into_iter()
        .map(|(p, j, stop)| {
            let mut order = beam[p].order.clone();
            order.push(j);
            Prefix { order, stop }
        })
        .collect();
        if kept.is_empty() {
            return Ok(None);
        }
        beam = kept;
    }
    for _ in &beam {
        ctx.count_tour();
    }
    // The beam is sorted: its first prefix arrived earliest.
    Ok(beam.into_iter().next().map(|p| (p.order, p.stop.arrive_s)))
}

impl Planner for BeamPlanner {
    fn name(&self) -> String {
        "beam".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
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
        self.validate()?;
        let ctx = PlanContext::new(problem, None);
        let found = beam_search_from(&ctx, done.to_vec(), *stop, self.width, self.merge)?;
        Ok(found.and_then(|(order, _)| order.get(done.len()).copied()))
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        self.validate()?;
        let ctx = PlanContext::new(problem, None);
        match beam_search(&ctx, self.width, self.merge)? {
            Some((order, _)) => ctx.finish(self.name(), order, None, None),
            None => Err(ctx.infeasible(
                "beam",
                format!(
                    "every prefix of the beam (width {}) reached a dead end",
                    self.width
                ),
            )),
        }
    }
}
