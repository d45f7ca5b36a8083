//! A campaign chosen from a pool of missions: set partitioning by branch and bound.
//!
//! The synthesis ([`super::search`]) builds a campaign mission after mission, so an early
//! choice can only be judged by a completion of the rest. Every completion it judges is a whole
//! campaign, though, and their missions (with their contiguous sub-chains, whose legs and epochs
//! are the same) form a pool of missions that can be recombined: the campaign sought is the set
//! of pool missions that visits every target exactly once, whose missions keep the gap between
//! them, of least estimated cost. Missions from different completions (different prefixes,
//! different settings) combine where their targets and times do not collide.
//!
//! The selection is a depth-first branch and bound, exact within its node budget: it branches
//! on the uncovered target with the fewest pool missions, tries the missions that visit it
//! cheapest per target first, and bounds by the cost so far plus, for every uncovered target,
//! the least share of a mission's cost per target among the pool missions that visit it. It
//! starts from an incumbent (the synthesis' best campaign), so it never returns a dearer one.

use super::planned::PlannedMission;
use super::problem::FleetProblem;

/// Whether target `t` is in the set `bits` (64 targets a word).
fn has(bits: &[u64], t: usize) -> bool {
    bits[t / 64] >> (t % 64) & 1 == 1
}

/// The pool's missions priced and placed in time, for the selection.
#[derive(Debug, Clone)]
struct Column {
    bits: Vec<u64>,
    targets: usize,
    start_day: f64,
    /// The end plus the mission gap: the earliest start of a later mission.
    free_day: f64,
    cost_meur: f64,
}

/// What the selection found.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The missions chosen, in time order, and Σ of their estimated costs (MEUR); `None`
    /// when none is cheaper than the incumbent.
    pub found: Option<(Vec<PlannedMission>, f64)>,
    /// Nodes of the branch and bound visited.
    pub nodes: usize,
    /// Whether the search ended within its budget: then no selection from the pool is cheaper.
    pub proven: bool,
}

/// Every mission of `missions` with its contiguous sub-chains that drop at most `trim` targets
/// from each end (the legs kept are flown at the same epochs, so their estimates hold),
/// without repeats, in a fixed order.
pub fn with_sub_chains(missions: &[PlannedMission], trim: usize) -> Vec<PlannedMission> {
    let mut out: Vec<PlannedMission> = Vec::new();
    for m in missions {
        let n = m.targets.len();
        if n == 0 || m.arrivals_day.len() != n || m.est_dv_km_s.len() + 1 != n {
            continue;
        }
        for i in 0..=trim.min(n - 1) {
            for j in (i + 1..=n).rev().take(trim + 1) {
                out.push(PlannedMission {
                    targets: m.targets[i..j].to_vec(),
                    arrivals_day: m.arrivals_day[i..j].to_vec(),
                    est_dv_km_s: m.est_dv_km_s[i..j - 1].to_vec(),
                });
            }
        }
    }
    dedupe(out)
}

/// `missions` without repeats, sorted by start epoch, then targets (a fixed order whatever the
/// order they were found in, so that the selection is deterministic).
pub fn dedupe(mut missions: Vec<PlannedMission>) -> Vec<PlannedMission> {
    missions.sort_by(|a, b| {
        let start = |m: &PlannedMission| m.arrivals_day.first().copied().unwrap_or(f64::NAN);
        start(a)
            .total_cmp(&start(b))
            .then_with(|| a.targets.cmp(&b.targets))
            .then_with(|| {
                a.arrivals_day
                    .iter()
                    .zip(&b.arrivals_day)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
    });
    missions.dedup_by(|a, b| a.targets == b.targets && a.arrivals_day == b.arrivals_day);
    missions
}

/// The cheapest set of `pool` missions (estimates priced at `calibration`) that visits every
/// target of `problem` exactly once with the mission gap between missions, found in at most
/// `node_limit` nodes, if it is cheaper than `incumbent_meur` (the cost of a campaign already
/// known). `None`: the pool cannot visit every target.
pub fn select_campaign(
    problem: &FleetProblem,
    pool: &[PlannedMission],
    calibration: f64,
    incumbent_meur: f64,
    node_limit: usize,
) -> Option<Selection> {
    let n = problem.targets.len();
    let words = n.div_ceil(64);
    let gap = problem.rules.mission_gap_days;
    let mut columns: Vec<(Column, usize)> = Vec::new();
    for (k, m) in pool.iter().enumerate() {
        let Some((_, cost)) = m.estimated_cost(problem, calibration) else {
            continue;
        };
        let mut bits = vec![0u64; words];
        let mut repeated = false;
        for &t in &m.targets {
            if t >= n || has(&bits, t) {
                repeated = true;
            } else {
                bits[t / 64] |= 1 << (t % 64);
            }
        }
        let start = m.arrivals_day.first().copied().unwrap_or(f64::NAN);
        let end = m.end_day(problem);
        if repeated || !cost.is_finite() || !start.is_finite() || !end.is_finite() {
            continue;
        }
        columns.push((
            Column {
                bits,
                targets: m.targets.len(),
                start_day: start,
                free_day: end + gap,
                cost_meur: cost,
            },
            k,
        ));
    }
    let (cols, origin): (Vec<Column>, Vec<usize>) = columns.into_iter().unzip();
    let mut bb = BranchAndBound::new(n, cols, incumbent_meur, node_limit)?;
    bb.search();
    let found = bb.best.as_ref().map(|chosen| {
        let mut missions: Vec<PlannedMission> =
            chosen.iter().map(|&c| pool[origin[c]].clone()).collect();
        missions.sort_by(|a, b| a.arrivals_day[0].total_cmp(&b.arrivals_day[0]));
        (missions, bb.best_cost)
    });
    Some(Selection {
        found,
        nodes: bb.nodes.min(node_limit),
        proven: bb.nodes <= node_limit,
    })
}

struct BranchAndBound {
    cols: Vec<Column>,
    /// For each target, the columns that visit it, cheapest per target first.
    by_target: Vec<Vec<usize>>,
    /// Targets in the order they are branched on: fewest columns first.
    order: Vec<usize>,
    /// For each target, the least cost per target of a column that visits it.
    share: Vec<f64>,
    /// For each column, the shares of its targets: what choosing it takes off the bound.
    col_share: Vec<f64>,
    covered: Vec<u64>,
    chosen: Vec<usize>,
    best: Option<Vec<usize>>,
    best_cost: f64,
    nodes: usize,
    node_limit: usize,
}

impl BranchAndBound {
    /// `None` when some target is in no column.
    fn new(n: usize, cols: Vec<Column>, incumbent: f64, node_limit: usize) -> Option<Self> {
        let mut by_target: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (c, col) in cols.iter().enumerate() {
            for (t, list) in by_target.iter_mut().enumerate() {
                if has(&col.bits, t) {
                    list.push(c);
                }
            }
        }
        let per = |c: usize| cols[c].cost_meur / cols[c].targets as f64;
        let mut share = vec![0.0; n];
        for (t, list) in by_target.iter_mut().enumerate() {
            list.sort_by(|&a, &b| per(a).total_cmp(&per(b)).then(a.cmp(&b)));
            share[t] = per(*list.first()?);
        }
        let col_share = cols
            .iter()
            .map(|col| {
                (0..n)
                    .filter(|&u| has(&col.bits, u))
                    .map(|u| share[u])
                    .sum()
            })
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&t| (by_target[t].len(), t));
        Some(Self {
            covered: vec![0; n.div_ceil(64)],
            cols,
            by_target,
            order,
            share,
            col_share,
            chosen: Vec::new(),
            best: None,
            best_cost: incumbent,
            nodes: 0,
            node_limit,
        })
    }

    fn search(&mut self) {
        let bound: f64 = self.share.iter().sum();
        self.visit(0.0, bound);
    }

    /// Extends the chosen columns (costing `cost`, the uncovered targets' shares summing to
    /// `bound`).
    fn visit(&mut self, cost: f64, bound: f64) {
        self.nodes += 1;
        if self.nodes > self.node_limit {
            return;
        }
        let next = self.order.iter().copied().find(|&t| !has(&self.covered, t));
        let Some(t) = next else {
            if cost < self.best_cost - 1e-9 {
                self.best_cost = cost;
                self.best = Some(self.chosen.clone());
            }
            return;
        };
        for i in 0..self.by_target[t].len() {
            let c = self.by_target[t][i];
            let col = &self.cols[c];
            if col.bits.iter().zip(&self.covered).any(|(a, b)| a & b != 0) {
                continue;
            }
            let clash = self.chosen.iter().any(|&o| {
                let other = &self.cols[o];
                col.start_day < other.free_day - 1e-9 && other.start_day < col.free_day - 1e-9
            });
            if clash {
                continue;
            }
            let (c_cost, rest) = (cost + col.cost_meur, bound - self.col_share[c]);
            if c_cost + rest >= self.best_cost - 1e-9 {
                continue;
            }
            for (w, b) in self.covered.iter_mut().zip(&self.cols[c].bits) {
                *w |= b;
            }
            self.chosen.push(c);
            self.visit(c_cost, rest);
            self.chosen.pop();
            for (w, b) in self.covered.iter_mut().zip(&self.cols[c].bits) {
                *w &= !b;
            }
            if self.nodes > self.node_limit {
                return;
            }
        }
    }
}
