//! The `paper` model's search for the best point of its time-of-flight grid (SPEC §4): which
//! grid τ gives the least single-revolution Δv, before the golden-section refinement.
//!
//! Two implementations of one answer:
//! - [`best_grid_point`], the model's search. It solves Lambert on about a sixth of the grid
//!   and gives the full scan's leg on all but 2 of 20,000 stored random real pairs
//!   (`tests/paper_search.rs`).
//! - [`best_grid_point_full_scan`], every point of the grid: the test oracle.
//!
//! Why a sixth of the grid suffices. Along the grid the chaser's departure state is fixed and
//! the target moves, so Δv(τ) is the sum of two parts:
//! - the *plane bound* b(τ) = |v_c·n̂| + |v_t·n̂| (n̂ the normal of the plane of r₁ and r₂(τ)):
//!   any arc from r₁ to r₂ lies in that plane, so both burns must cancel the velocities normal
//!   to it. b is exact and cheap (no Lambert solve) and carries the sharp structure of Δv:
//!   V-shaped dips where one normal component crosses zero, spikes where r₂ passes ±r₁;
//! - the rest, Δv − b, which varies slowly between a few broad basins.
//!
//! Δv's minima therefore sit (a) in broad basins, which a coarse sample every
//! [`COARSE_STRIDE`] points followed by a descent on the fine grid finds, or (b) next to one of
//! three features that the fine grid's states show without a solve: a local minimum of b, a
//! local minimum of |sin θ| (θ the transfer angle, where the arc's plane swings), and a flip of
//! the arc's way (where r₁ × r₂ turns against the chaser's angular momentum and the arc changes
//! from the short to the long way, a jump in Δv). The points beside every feature are solved,
//! in increasing order of b, while b is below the best Δv found: Δv ≥ b, so the others cannot
//! win. Last, between solved points, b plus the linearly interpolated Δv − b estimates Δv, and
//! the points whose estimate is below the best are solved too.

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2;

use crate::lambert::{Branch, BranchStart, LambertBranches, two_impulse_dv};
use crate::track::Track;

/// Spacing of the coarse sample, in grid points (16 × 30 s = 8 minutes for the default grid).
pub const COARSE_STRIDE: usize = 16;

/// The plane geometry is read on every second grid point (its features span several).
const FEATURE_STRIDE: usize = 2;

/// A descent on the fine grid starts from every sampled local minimum within this fraction of
/// the best Δv sampled (a basin that looks a little worse at the sample may be the best).
const DESCENT_MARGIN: f64 = 0.4;

/// The grid of times of flight: `first_s + k · step_s` for k in 0..=`last`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TauGrid {
    pub first_s: f64,
    pub step_s: f64,
    pub last: usize,
}

impl TauGrid {
    pub fn tau(&self, k: usize) -> f64 {
        self.first_s + k as f64 * self.step_s
    }
}

/// What the grid's states say about its points before any solve (one entry per point).
struct Points {
    /// Whether the point has been computed (the fields below are meaningless where not).
    known: Vec<bool>,
    arrival: Vec<StateVector>,
    /// Whether the target has a state there (the other fields are meaningless where not).
    valid: Vec<bool>,
    /// The plane bound b (a lower bound on the Δv of every arc to the point); ∞ where invalid.
    bound_km_s: Vec<f64>,
    /// sin² of the transfer angle.
    sin2_angle: Vec<f64>,
    /// Whether r₁ × r₂ turns with the chaser (the short way).
    short_way: Vec<bool>,
}

/// The plane bound b of an arc from `dep` to `arrival`, whose plane has the normal `normal`
/// (r₁ × r₂) of length `len`.
fn plane_bound(dep: &StateVector, arrival: &StateVector, normal: DVec3, len: f64) -> f64 {
    if len > 0.0 {
        (dep.velocity_km_s.dot(normal).abs() + arrival.velocity_km_s.dot(normal).abs()) / len
    } else {
        0.0
    }
}

/// Δv of the single-revolution arc from the departure state to a grid point (∞ if none), and
/// where Lambert's iteration converged; it starts from `start` if given.
fn grid_dv(
    dep: &StateVector,
    h: DVec3,
    arrival: &StateVector,
    tau_s: f64,
    start: Option<BranchStart>,
) -> (f64, Option<BranchStart>) {
    let solved = LambertBranches::new(
        dep.position_km,
        arrival.position_km,
        tau_s,
        MU_EARTH_KM3_S2,
        h,
    )
    .and_then(|p| {
        p.arc(0, Branch::Single, start)
            .or_else(|_| p.arc(0, Branch::Single, None))
    });
    match solved {
        Ok((arc, x)) => {
            let dv = two_impulse_dv(dep.velocity_km_s, &arc, arrival.velocity_km_s);
            if dv.is_finite() {
                (dv, Some(x))
            } else {
                (f64::INFINITY, None)
            }
        }
        Err(_) => (f64::INFINITY, None),
    }
}

impl Points {
    fn new(n: usize, dep: &StateVector) -> Self {
        Self {
            known: vec![false; n],
            arrival: vec![*dep; n],
            valid: vec![false; n],
            bound_km_s: vec![f64::INFINITY; n],
            sin2_angle: vec![f64::INFINITY; n],
            short_way: vec![false; n],
        }
    }
}

/// Where the grid's states come from.
struct Grid<'a> {
    dep: &'a StateVector,
    h: DVec3,
    r1_squared: f64,
    target: &'a dyn Track,
    ready_s: f64,
    taus: TauGrid,
}

impl Grid<'_> {
    /// Computes point `k` of `p` if it is not yet known.
    fn ensure(&self, p: &mut Points, k: usize) {
        if p.known[k] {
            return;
        }
        p.known[k] = true;
        let Ok(arrival) = self.target.state_at(self.ready_s + self.taus.tau(k)) else {
            return;
        };
        let normal = self.dep.position_km.cross(arrival.position_km);
        let len_squared = normal.length_squared();
        p.valid[k] = true;
        p.bound_km_s[k] = plane_bound(self.dep, &arrival, normal, len_squared.sqrt());
        p.sin2_angle[k] = len_squared / (self.r1_squared * arrival.position_km.length_squared());
        p.short_way[k] = normal.dot(self.h) > 0.0;
        p.arrival[k] = arrival;
    }
}

/// The best so far: least Δv, ties to the lower index (as a first-minimum scan would choose).
#[derive(Debug, Clone, Copy)]
struct Best {
    k: usize,
    dv: f64,
}

impl Best {
    fn offer(&mut self, k: usize, dv: f64) {
        if dv < self.dv || (dv == self.dv && k < self.k) {
            *self = Best { k, dv };
        }
    }
}

/// Lazily computed points and Δv.
struct Solver<'a> {
    grid: Grid<'a>,
    points: Points,
    dv: Vec<Option<f64>>,
    /// Where each solved point's iteration converged: a start for its neighbours.
    starts: Vec<Option<BranchStart>>,
    best: Best,
}

impl Solver<'_> {
    fn last(&self) -> usize {
        self.grid.taus.last
    }

    fn dv(&mut self, k: usize) -> f64 {
        if let Some(v) = self.dv[k] {
            return v;
        }
        self.grid.ensure(&mut self.points, k);
        let v = if self.points.valid[k] {
            let (v, x) = grid_dv(
                self.grid.dep,
                self.grid.h,
                &self.points.arrival[k],
                self.grid.taus.tau(k),
                self.neighbours_start(k),
            );
            self.starts[k] = x;
            v
        } else {
            f64::INFINITY
        };
        self.dv[k] = Some(v);
        self.best.offer(k, v);
        v
    }

    /// The solution of a solved point at most two grid steps away on the same way, if any.
    fn neighbours_start(&self, k: usize) -> Option<BranchStart> {
        let way = self.points.short_way[k];
        [k.checked_sub(1), Some(k + 1), k.checked_sub(2), Some(k + 2)]
            .into_iter()
            .flatten()
            .filter(|&j| j <= self.last() && self.points.short_way[j] == way)
            .find_map(|j| self.starts[j])
    }

    fn bound(&mut self, k: usize) -> f64 {
        self.grid.ensure(&mut self.points, k);
        self.points.bound_km_s[k]
    }
}

/// The grid points beside a feature of the plane geometry (see the module documentation),
/// found on the points known (every [`FEATURE_STRIDE`]-th): the fine grid's feature lies
/// within a stride of the known point that shows it, so a stride and one more either side is
/// marked.
fn feature_points(p: &Points) -> Vec<usize> {
    let n = p.known.len();
    let known: Vec<usize> = (0..n).filter(|&k| p.known[k] && p.valid[k]).collect();
    let mut marked = vec![false; n];
    let mut mark = |from: usize, to: usize| {
        for m in &mut marked[from.saturating_sub(1)..=(to + 1).min(n - 1)] {
            *m = true;
        }
    };
    for w in known.windows(3) {
        let (a, k, c) = (w[0], w[1], w[2]);
        let b = &p.bound_km_s;
        let s = &p.sin2_angle;
        if (b[k] <= b[a] && b[k] <= b[c]) || (s[k] <= s[a] && s[k] <= s[c]) {
            mark(a + 1, c - 1);
        }
    }
    for w in known.windows(2) {
        if p.short_way[w[0]] != p.short_way[w[1]] {
            mark(w[0], w[1]);
        }
    }
    (0..n).filter(|&k| marked[k]).collect()
}

/// The grid point of least Δv for a chaser leaving `dep` (its state at `ready_s`) towards
/// `target`: (index, Δv), or None if no grid point has an arc. See the module documentation.
pub(crate) fn best_grid_point(
    dep: &StateVector,
    target: &dyn Track,
    ready_s: f64,
    grid: TauGrid,
) -> Option<(usize, f64)> {
    let n = grid.last + 1;
    let mut s = Solver {
        grid: Grid {
            dep,
            h: dep.angular_momentum(),
            r1_squared: dep.position_km.length_squared(),
            target,
            ready_s,
            taus: grid,
        },
        points: Points::new(n, dep),
        dv: vec![None; n],
        starts: vec![None; n],
        best: Best {
            k: usize::MAX,
            dv: f64::INFINITY,
        },
    };
    for k in (0..n).step_by(FEATURE_STRIDE).chain([grid.last]) {
        s.grid.ensure(&mut s.points, k);
    }
    // (a) The coarse sample, both ends included.
    for k in (0..=grid.last).step_by(COARSE_STRIDE) {
        s.dv(k);
    }
    s.dv(grid.last);
    // (b) Beside the features, in increasing order of the bound, while it can still win.
    let mut features: Vec<(f64, usize)> = Vec::new();
    for k in feature_points(&s.points) {
        let bound = s.bound(k);
        if bound <= s.best.dv && s.dv[k].is_none() {
            features.push((bound, k));
        }
    }
    features.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (bound, k) in features {
        if bound > s.best.dv {
            break;
        }
        s.dv(k);
    }
    // (c) Between samples, Δv ≈ b + (Δv − b) interpolated from the samples on either side:
    // the points where that estimate is below the best, in increasing order of it.
    let below = s.best.dv;
    for (estimate, k) in interpolated_estimates(&s, below) {
        if estimate >= s.best.dv {
            break;
        }
        s.dv(k);
    }
    // Descents on the fine grid from the sampled local minima.
    let sampled: Vec<(usize, f64)> = (0..=grid.last)
        .filter_map(|k| s.dv[k].map(|v| (k, v)))
        .collect();
    let threshold = s.best.dv * (1.0 + DESCENT_MARGIN);
    for (i, &(k, v)) in sampled.iter().enumerate() {
        let left = i.checked_sub(1).map_or(f64::INFINITY, |j| sampled[j].1);
        let right = sampled.get(i + 1).map_or(f64::INFINITY, |x| x.1);
        if v.is_finite() && v <= left && v <= right && v <= threshold {
            descend(&mut s, k);
        }
    }
    s.best.dv.is_finite().then_some((s.best.k, s.best.dv))
}

/// For every unsolved point between two solved ones, b plus the linear interpolation of
/// Δv − b between them (an arc-less sample counts as Δv − b = 0): those below `below`,
/// cheapest first.
fn interpolated_estimates(s: &Solver<'_>, below: f64) -> Vec<(f64, usize)> {
    let bound = |k: usize| s.points.bound_km_s[k];
    let rest = |k: usize| match s.dv[k] {
        Some(v) if v.is_finite() => v - bound(k),
        _ => 0.0,
    };
    let sampled: Vec<usize> = (0..s.dv.len()).filter(|&k| s.dv[k].is_some()).collect();
    let mut out = Vec::new();
    for w in sampled.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ra, rb) = (rest(a), rest(b));
        for k in (a + 1..b).filter(|&k| s.points.known[k]) {
            let t = (k - a) as f64 / (b - a) as f64;
            let estimate = bound(k) + ra + (rb - ra) * t;
            if estimate < below {
                out.push((estimate, k));
            }
        }
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    out
}

/// Walks from `k` to a neighbour of lower Δv until neither neighbour is lower (a neighbour
/// whose bound is not below the current Δv cannot be, and is not solved).
fn descend(s: &mut Solver<'_>, mut k: usize) {
    loop {
        let here = s.dv(k);
        let mut next = None;
        for j in [k.checked_sub(1), Some(k + 1)].into_iter().flatten() {
            if j <= s.last() && s.bound(j) < here && s.dv(j) < here {
                next = Some(j);
                break;
            }
        }
        match next {
            Some(j) => k = j,
            None => return,
        }
    }
}

/// The first minimum over every grid point: the test oracle of [`best_grid_point`], and the
/// search the model used before it. Points are solved in increasing order of the plane bound
/// until the bound exceeds the best Δv found, which skips only points that cannot win
/// (`tests/paper_search.rs` checks it against the plain scan of every point).
pub(crate) fn best_grid_point_full_scan(
    dep: &StateVector,
    target: &dyn Track,
    ready_s: f64,
    grid: TauGrid,
) -> Option<(usize, f64)> {
    let h = dep.angular_momentum();
    let mut candidates: Vec<(f64, usize, StateVector)> = (0..=grid.last)
        .filter_map(|k| {
            let arrival = target.state_at(ready_s + grid.tau(k)).ok()?;
            let normal = dep.position_km.cross(arrival.position_km);
            let bound = plane_bound(dep, &arrival, normal, normal.length());
            Some((bound, k, arrival))
        })
        .collect();
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best = Best {
        k: usize::MAX,
        dv: f64::INFINITY,
    };
    for (bound, k, arrival) in &candidates {
        if *bound > best.dv {
            break;
        }
        best.offer(*k, grid_dv(dep, h, arrival, grid.tau(*k), None).0);
    }
    best.dv.is_finite().then_some((best.k, best.dv))
}
