//! Plain Monte Carlo tree search over visiting orders (UCT, single player).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::objective::Objective;
use crate::plan::{
    Limit, Plan, PlanContext, PlanError, Planner, Stop, TOUR_OBJECTIVES, bad_option,
    check_time_limit,
};
use crate::planners::greedy::{best_next, complete_greedily, remaining};
use crate::planners::random::random_next;
use crate::problem::Problem;
use crate::rng;

/// Default for [`MctsPlanner::iterations`].
pub const DEFAULT_MCTS_ITERATIONS: usize = 200;
/// Default for [`MctsPlanner::exploration`].
pub const DEFAULT_MCTS_EXPLORATION: f64 = 0.1;
/// Most iterations accepted: each adds a node of about 10 × n bytes, so 10⁶ iterations at 50
/// objects hold about half a gigabyte.
pub const MAX_MCTS_ITERATIONS: usize = 1_000_000;

/// How a leaf is completed to a whole tour for its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rollout {
    /// Greedy's completion (SPEC §8): the shortest leg at each stop.
    Greedy,
    /// A uniformly random feasible completion (seeded).
    Random,
}

/// Monte Carlo tree search: each iteration descends the tree of partial tours by UCT
/// (mean value + `exploration` × √(ln N / n)), adds one child (its exact leg), completes it by
/// a `rollout` and backs the value up; the value of a tour is greedy's TTR divided by its TTR
/// (about 1; above 1 is better than greedy; when greedy dead-ends, the first complete
/// rollout's TTR is the unit). Greedy's own tour is the first incumbent, so the result — the
/// best complete tour any rollout found — is never worse than greedy's. Subtrees
/// searched to the end are passed by; when the whole tree is, the search stops early and the
/// plan is proven optimal.
/// Deterministic for a seed, except where `time_limit_s` stops it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MctsPlanner {
    /// Tree iterations (default [`DEFAULT_MCTS_ITERATIONS`]).
    pub iterations: usize,
    /// The UCT exploration constant, in units of the value (default
    /// [`DEFAULT_MCTS_EXPLORATION`]: values differ by a few per cent between tours).
    pub exploration: f64,
    pub rollout: Rollout,
    /// Wall-clock limit, s; the best tour found by then is returned (none by default).
    pub time_limit_s: Option<f64>,
}

impl Default for MctsPlanner {
    fn default() -> Self {
        Self {
            iterations: DEFAULT_MCTS_ITERATIONS,
            exploration: DEFAULT_MCTS_EXPLORATION,
            rollout: Rollout::Greedy,
            time_limit_s: None,
        }
    }
}

impl MctsPlanner {
    /// Rejects option values it cannot run with.
    pub fn validate(&self) -> Result<(), PlanError> {
        check_mcts_options(self.iterations, self.exploration, self.time_limit_s)
    }
}

/// The checks of every `mcts`'s options (tours and campaigns): iterations in
/// 1..=[`MAX_MCTS_ITERATIONS`], exploration in [0, 100], a valid time limit.
pub(crate) fn check_mcts_options(
    iterations: usize,
    exploration: f64,
    time_limit_s: Option<f64>,
) -> Result<(), PlanError> {
    if !(1..=MAX_MCTS_ITERATIONS).contains(&iterations) {
        return Err(bad_option(
            "mcts",
            "iterations",
            format!("must be in 1..={MAX_MCTS_ITERATIONS}, got {iterations}"),
        ));
    }
    if !(exploration.is_finite() && (0.0..=100.0).contains(&exploration)) {
        return Err(bad_option(
            "mcts",
            "exploration",
            format!("must be in [0, 100], got {exploration}"),
        ));
    }
    check_time_limit("mcts", time_limit_s)
}

/// A node of the tree: a partial tour ending at `object`.
struct Node {
    parent: Option<usize>,
    object: Option<usize>,
    stop: Stop,
    visited: Vec<bool>,
    children: Vec<usize>,
    /// Objects not expanded yet (their legs not tried).
    untried: Vec<usize>,
    visits: u32,
    value: f64,
    /// Every tour through it has been tried: selection passes it by.
    exhausted: bool,
}

impl Node {
    fn order(tree: &[Node], mut k: usize) -> Vec<usize> {
        let mut order = Vec::new();
        while let Some(j) = tree[k].object {
            order.push(j);
            k = tree[k].parent.unwrap_or(0);
        }
        order.reverse();
        order
    }
}

/// Completes the tour at `stop` (with `visited` done) by `rollout`; `None` at a dead end.
fn complete(
    ctx: &PlanContext<'_>,
    rollout: Rollout,
    visited: &[bool],
    stop: Stop,
    r: &mut ChaCha8Rng,
) -> Result<Option<(Vec<usize>, f64)>, PlanError> {
    let mut order = Vec::new();
    let mut left: Vec<usize> = (0..ctx.n).filter(|&j| !visited[j]).collect();
    let mut stop = stop;
    while !left.is_empty() {
        let next = match rollout {
            Rollout::Greedy => best_next(ctx, &stop, &left)?,
            Rollout::Random => random_next(ctx, &stop, &left, r)?,
        };
        let Some((j, s)) = next else {
            return Ok(None);
        };
        order.push(j);
        left.retain(|&u| u != j);
        stop = s;
    }
    ctx.count_tour();
    Ok(Some((order, stop.arrive_s)))
}

impl Planner for MctsPlanner {
    fn proves_optimality(&self) -> bool {
        true
    }

    fn name(&self) -> String {
        match self.rollout {
            Rollout::Greedy => "mcts".into(),
            Rollout::Random => "mcts-random".into(),
        }
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError> {
        self.validate()?;
        let ctx = PlanContext::new(problem, self.time_limit_s);
        let n = ctx.n;
        let mut r = rng::rng(seed, 0x3C75);
        let mut best = greedy_incumbent(&ctx)?;
        let mut unit = best.as_ref().map(|b| b.1.max(1.0));
        let mut tree = vec![Node {
            parent: None,
            object: None,
            stop: Stop::START,
            visited: vec![false; n],
            children: Vec::new(),
            untried: (0..n).collect(),
            visits: 0,
            value: 0.0,
            exhausted: n == 0,
        }];
        let mut stopped_by = None;
        for _ in 0..self.iterations {
            if tree[0].exhausted {
                break;
            }
            if ctx.out_of_time() {
                stopped_by = Some(Limit::TimeLimit);
                break;
            }
            let k = select(&tree, self.exploration);
            let k = expand(&ctx, &mut tree, k, &mut r)?;
            // Rollout: the value of a complete tour through the node (0 at a dead end).
            let value = match complete(&ctx, self.rollout, &tree[k].visited, tree[k].stop, &mut r)?
            {
                Some((tail, ttr)) => {
                    if best.as_ref().is_none_or(|b| ttr < b.1) {
                        let mut order = Node::order(&tree, k);
                        order.extend(tail);
                        best = Some((order, ttr));
                    }
                    *unit.get_or_insert(ttr.max(1.0)) / ttr.max(1.0)
                }
                None => 0.0,
            };
            back_up(&mut tree, k, value);
        }
        let Some((order, _)) = best else {
            return Err(ctx.infeasible(
                "mcts",
                format!(
                    "greedy's tour and every rollout of {} iterations reached a dead end",
                    self.iterations
                ),
            ));
        };
        // A tree searched to the end tried every order: its best is the optimum.
        let proven = tree[0].exhausted.then_some(true);
        ctx.finish(self.name(), order, proven, stopped_by)
    }
}

/// Greedy's tour and its TTR, when it flies: the first incumbent and the value's unit (else
/// the first complete rollout's TTR is the unit).
fn greedy_incumbent(ctx: &PlanContext<'_>) -> Result<Option<(Vec<usize>, f64)>, PlanError> {
    let n = ctx.n;
    let mut greedy = Vec::with_capacity(n);
    let mut unvisited = remaining(n, &[]);
    let mut best: Option<(Vec<usize>, f64)> = None;
    if complete_greedily(ctx, Stop::START, &mut greedy, &mut unvisited)? {
        let walk = ctx.walk(Stop::START, &greedy, 0, f64::INFINITY)?;
        best = Some((greedy, walk.stop.arrive_s));
    }
    Ok(best)
}

/// Selection: down the fully expanded nodes by UCT (ties to the earlier child), past the
/// subtrees already searched to the end; the node reached.
fn select(tree: &[Node], exploration: f64) -> usize {
    let mut k = 0;
    while tree[k].untried.is_empty() && !tree[k].children.is_empty() {
        let pick = crate::uct::uct_pick(tree, tree[k].visits, &tree[k].children, exploration);
        // Not exhausted, so some child is not.
        let Some(c) = pick else { break };
        k = c;
    }
    k
}

/// Expansion: one untried object of node `k` whose leg exists, drawn by `r`; the new child,
/// or `k` itself when no untried leg exists.
fn expand(
    ctx: &PlanContext<'_>,
    tree: &mut Vec<Node>,
    k: usize,
    r: &mut ChaCha8Rng,
) -> Result<usize, PlanError> {
    let n = ctx.n;
    while !tree[k].untried.is_empty() {
        let i = rng::below(r, tree[k].untried.len());
        let j = tree[k].untried.swap_remove(i);
        if let Some((stop, _)) = ctx.step(&tree[k].stop, j)? {
            let mut visited = tree[k].visited.clone();
            visited[j] = true;
            let untried = (0..n).filter(|&u| !visited[u]).collect();
            tree.push(Node {
                parent: Some(k),
                object: Some(j),
                stop,
                visited,
                children: Vec::new(),
                untried,
                visits: 0,
                value: 0.0,
                exhausted: false,
            });
            let child = tree.len() - 1;
            tree[k].children.push(child);
            return Ok(child);
        }
    }
    Ok(k)
}

/// Backpropagation of `value` from node `k`, and which subtrees are now searched to the end:
/// a complete tour or a dead end, then every parent whose children all are.
fn back_up(tree: &mut [Node], k: usize, value: f64) {
    if tree[k].untried.is_empty() && tree[k].children.is_empty() {
        tree[k].exhausted = true;
    }
    let mut up = Some(k);
    while let Some(u) = up {
        tree[u].visits += 1;
        tree[u].value += value;
        if !tree[u].exhausted
            && tree[u].untried.is_empty()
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
