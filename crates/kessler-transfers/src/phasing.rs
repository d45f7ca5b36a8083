//! The `phasing` transfer model (SPEC §10): the least-Δv two-impulse leg within a departure
//! window, over long multi-revolution arcs, and a rigorous Δv lower bound over that window.
//!
//! Budgeted campaigns count Δv, not time, and what makes a leg between two debris of one cloud
//! cheap is patience: a wait for the right departure and an arc of many revolutions that
//! spreads the phasing over a day. The search is deterministic and documented step by step in
//! [`PhasingModel`]; it finds a good leg, not a proven minimum (`cargo bench -p
//! kessler-transfers --bench phasing` measures how close it comes to a finer grid).

use glam::DVec3;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::{ParkingOrbit, PropagationError, StateVector};
use serde::{Deserialize, Serialize};

use crate::lambert::{Branch, BranchStart, LambertArc, LambertBranches, MAX_REVS, two_impulse_dv};
use crate::model::{Leg, LegError, ModelParamError, TransferModel, arc_reaches};
use crate::track::Track;

/// Largest rate of change of an Earth satellite's specific angular momentum that the window
/// bound allows, km²/s². `|dh/dt| = |r × a_pert|`, and J2's acceleration is at most
/// `3 J2 μ Rₑ² / r⁴` (at the poles), so `|dh/dt| ≤ 3 J2 μ Rₑ² / r³ ≤ 3 J2 μ / Rₑ = 0.203`
/// for any orbit above the surface. Twice that covers J3, J4 and drag with a wide margin;
/// SGP4's own output stays below 0.52 of the J2 term (tested in `tests/dv_bound.rs`).
pub const ANGULAR_MOMENTUM_RATE_BOUND_KM2_S2: f64 = 0.41;

/// Added to the largest osculating apoapsis radius seen on the window's samples, km: the
/// osculating apoapsis of a LEO orbit oscillates by some 10–20 km under J2's short-period
/// terms between samples, so this bounds every radius the chaser or target reaches.
pub const APOAPSIS_MARGIN_KM: f64 = 50.0;

/// The `phasing` model. Defaults are SPEC §10's window and the search settings benchmarked in
/// docs/campaigns.md.
///
/// The search, for a chaser ready at `t` and a deadline `D` (the campaign's horizon):
/// 1. **Coarse grid.** Departures `t_d = t + k·depart_step_s` up to `t + window_s`, times of
///    flight `τ = tau_min_s + k·tau_step_s` up to `tau_max_s`, plus the longest τ that still
///    arrives by `D`; arrivals after `D` are not considered. Every cell solves Lambert for all
///    revolution counts up to `min(max_revs, ⌊τ / P⌋ + 1)` (P: the circular period at the
///    lower of the two radii; an arc with more revolutions would dip below both orbits) within
///    `revs_window` of the cell's natural count (the revolutions of a circular arc at the mean
///    radius sweeping the transfer angle in τ), both branches, and scores each arc by its Δv
///    (SPEC §4). The cheapest of those arcs are found without solving them all (see
///    `coarse_grid`).
/// 2. **Refinement.** The `refine_cells` cheapest arcs of the grid (multi-revolution arcs
///    checked by propagation to land on the target) are refined with their revolution count
///    and branch fixed: `refine_passes` rounds of a golden-section search in τ over
///    ±`tau_step_s`, then in `t_d` over ±`depart_step_s` (inside the window), to
///    `refine_tolerance_s`. A step is kept only if it lowers the Δv.
/// 3. **Choice.** The least Δv; ties go to the earliest arrival.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhasingModel {
    /// Longest wait before the first burn, W, s.
    pub window_s: f64,
    /// Shortest time of flight, s.
    pub tau_min_s: f64,
    /// Longest time of flight, s.
    pub tau_max_s: f64,
    /// Most complete revolutions of an arc (both branches of each count are tried).
    pub max_revs: u32,
    /// Spacing of the coarse departure grid, s.
    pub depart_step_s: f64,
    /// Spacing of the coarse time-of-flight grid, s.
    pub tau_step_s: f64,
    /// Revolution counts searched per grid cell: those within this many of the cell's natural
    /// count (`inf`: every count). An arc between two near-circular orbits that costs little
    /// is near-circular, so its count is the natural one, give or take one.
    pub revs_window: f64,
    /// Grid arcs refined.
    pub refine_cells: u32,
    /// Rounds of (τ, then departure) refinement per arc.
    pub refine_passes: u32,
    /// Golden-section searches stop at this bracket width, s.
    pub refine_tolerance_s: f64,
    /// Sample spacing of the window lower bound, s (its Lipschitz margin grows with it).
    pub bound_step_s: f64,
    /// No arrival after this time (s after t0): the campaign's horizon. Not a file field; a
    /// campaign sets it from its `mission` block.
    #[serde(skip)]
    pub deadline_s: f64,
}

impl Default for PhasingModel {
    fn default() -> Self {
        Self {
            window_s: 86_400.0,
            tau_min_s: 600.0,
            tau_max_s: 86_400.0,
            max_revs: 16,
            depart_step_s: 3_600.0,
            tau_step_s: 3_600.0,
            revs_window: 1.5,
            refine_cells: 4,
            refine_passes: 2,
            refine_tolerance_s: 1.0,
            bound_step_s: 900.0,
            deadline_s: f64::INFINITY,
        }
    }
}

/// A cell of the coarse grid: departure, time of flight and the two states.
#[derive(Debug, Clone, Copy)]
struct Cell {
    depart_s: f64,
    tof_s: f64,
    c: StateVector,
    t: StateVector,
}

/// One arc of the search: enough to rebuild its leg.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    dv_km_s: f64,
    depart_s: f64,
    tof_s: f64,
    revs: u32,
    branch: Branch,
}

impl PhasingModel {
    /// The model with arrivals limited to `deadline_s` (s after t0).
    pub fn with_deadline(self, deadline_s: f64) -> Self {
        Self { deadline_s, ..self }
    }

    /// The last departure of the window for a chaser ready at `ready_s`.
    fn last_departure(&self, ready_s: f64) -> f64 {
        (ready_s + self.window_s).min(self.deadline_s - self.tau_min_s)
    }

    /// Revolution counts worth solving for a time of flight: an arc of more revolutions than
    /// ⌊τ/P⌋ + 1 has a period shorter than a circle at the lower endpoint, so it dips below
    /// both orbits and costs more than the arcs kept.
    fn revs_cap(&self, r_low_km: f64, tof_s: f64) -> u32 {
        let period = std::f64::consts::TAU * (r_low_km.powi(3) / MU_EARTH_KM3_S2).sqrt();
        let fit = (tof_s / period).floor() as u32 + 1;
        fit.min(self.max_revs)
    }

    /// The arc `arc` names (its departure, time of flight, revolutions and branch; its Δv is
    /// ignored): (Δv, the chaser's state, the arc, the target's state), and where Lambert's
    /// iteration converged; started from `start` if given. None where there is no arc, it
    /// misses the target, or it arrives after the deadline.
    fn arc_leg(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        arc: &Candidate,
        start: Option<BranchStart>,
    ) -> Option<((f64, StateVector, LambertArc, StateVector), BranchStart)> {
        let Candidate {
            depart_s,
            tof_s,
            revs,
            branch,
            ..
        } = *arc;
        if depart_s + tof_s > self.deadline_s || tof_s < self.tau_min_s || tof_s > self.tau_max_s {
            return None;
        }
        let c = chaser.state_at(depart_s).ok()?;
        let t = target.state_at(depart_s + tof_s).ok()?;
        let problem = LambertBranches::new(
            c.position_km,
            t.position_km,
            tof_s,
            MU_EARTH_KM3_S2,
            c.angular_momentum(),
        )
        .ok()?;
        let (arc, x) = problem.arc(revs, branch, start).ok()?;
        if revs > 0 && !arc_reaches(c.position_km, &arc, tof_s, t.position_km) {
            return None;
        }
        let dv = two_impulse_dv(c.velocity_km_s, &arc, t.velocity_km_s);
        dv.is_finite().then_some(((dv, c, arc, t), x))
    }

    /// Step 1: the `refine_cells` cheapest arcs of the coarse grid (each multi-revolution arc
    /// checked by propagation to land on the target), cheapest first.
    ///
    /// Only the arcs that can still be among them are solved, one revolution count at a time
    /// and best first: every (cell, revolution count) gets a lower bound on its arcs' Δv, the
    /// larger of the cell's angular-momentum bound ([`crate::dv_lower_bound_km_s`]) and the
    /// count's energy bound ([`revolution_energy_bound_km_s`]); they are solved in increasing
    /// order of it until it reaches the `refine_cells`-th best Δv found. The arcs kept are
    /// the ones a solve of every branch would keep.
    fn coarse_grid(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Vec<Candidate> {
        let cells = self.grid_cells(chaser, target, ready_s);
        let mut order: Vec<(f64, u32, u32)> = Vec::new();
        for (i, cell) in cells.iter().enumerate() {
            let plane = crate::bound::dv_lower_bound_km_s(&cell.c, &cell.t);
            let r_low = cell.c.position_km.length().min(cell.t.position_km.length());
            let natural = natural_revs(&cell.c, &cell.t, cell.tof_s);
            for revs in 0..=self.revs_cap(r_low, cell.tof_s) {
                if (f64::from(revs) - natural).abs() > self.revs_window {
                    continue;
                }
                let energy = revolution_energy_bound_km_s(&cell.c, &cell.t, cell.tof_s, revs);
                order.push((energy.max(plane), i as u32, revs));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let keep = self.refine_cells as usize;
        let mut top: Vec<Candidate> = Vec::with_capacity(keep + 1);
        let threshold = |top: &Vec<Candidate>| {
            if top.len() < keep {
                f64::INFINITY
            } else {
                top[keep - 1].dv_km_s
            }
        };
        for (bound, i, revs) in order {
            if bound >= threshold(&top) {
                break;
            }
            let cell = &cells[i as usize];
            let (c, t) = (&cell.c, &cell.t);
            let Ok(problem) = LambertBranches::new(
                c.position_km,
                t.position_km,
                cell.tof_s,
                MU_EARTH_KM3_S2,
                c.angular_momentum(),
            ) else {
                continue;
            };
            for arc in problem.arcs_of(revs) {
                let dv_km_s = two_impulse_dv(c.velocity_km_s, &arc, t.velocity_km_s);
                // A NaN Δv never enters.
                if dv_km_s.is_nan()
                    || dv_km_s >= threshold(&top)
                    || (revs > 0 && !arc_reaches(c.position_km, &arc, cell.tof_s, t.position_km))
                {
                    continue;
                }
                let candidate = Candidate {
                    dv_km_s,
                    depart_s: cell.depart_s,
                    tof_s: cell.tof_s,
                    revs,
                    branch: arc.branch,
                };
                let at = top.partition_point(|x: &Candidate| cheaper(x, &candidate));
                top.insert(at, candidate);
                top.truncate(keep);
            }
        }
        top
    }

    /// The coarse grid's cells with both states.
    fn grid_cells(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Vec<Cell> {
        let last_departure = self.last_departure(ready_s);
        let mut cells = Vec::new();
        let mut k = 0u32;
        loop {
            let depart_s = ready_s + f64::from(k) * self.depart_step_s;
            k += 1;
            if depart_s > last_departure {
                break;
            }
            let Ok(c) = chaser.state_at(depart_s) else {
                continue;
            };
            let tau_last = self.tau_max_s.min(self.deadline_s - depart_s);
            let mut taus: Vec<f64> = (0..)
                .map(|j| self.tau_min_s + f64::from(j) * self.tau_step_s)
                .take_while(|&tau| tau <= tau_last)
                .collect();
            if taus.last().is_some_and(|&t| t < tau_last) {
                taus.push(tau_last);
            }
            for tof_s in taus {
                if let Ok(t) = target.state_at(depart_s + tof_s) {
                    cells.push(Cell {
                        depart_s,
                        tof_s,
                        c,
                        t,
                    });
                }
            }
        }
        cells
    }

    /// Step 2 for one grid arc.
    fn refine(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        ready_s: f64,
        mut c: Candidate,
    ) -> Candidate {
        let last_departure = self.last_departure(ready_s);
        // Each evaluation starts from the previous one's solution (the arc changes little).
        let start = std::cell::Cell::new(None);
        for _ in 0..self.refine_passes {
            let lo = (c.tof_s - self.tau_step_s).max(self.tau_min_s);
            let hi = (c.tof_s + self.tau_step_s)
                .min(self.tau_max_s)
                .min(self.deadline_s - c.depart_s);
            if lo < hi {
                let (tof_s, dv) = golden_section(
                    |tof_s| self.warm_dv(&start, chaser, target, &Candidate { tof_s, ..c }),
                    lo,
                    hi,
                    self.refine_tolerance_s,
                );
                if dv < c.dv_km_s {
                    c.tof_s = tof_s;
                    c.dv_km_s = dv;
                }
            }
            let lo = (c.depart_s - self.depart_step_s).max(ready_s);
            let hi = (c.depart_s + self.depart_step_s)
                .min(last_departure)
                .min(self.deadline_s - c.tof_s);
            if lo < hi {
                let (depart_s, dv) = golden_section(
                    |depart_s| self.warm_dv(&start, chaser, target, &Candidate { depart_s, ..c }),
                    lo,
                    hi,
                    self.refine_tolerance_s,
                );
                if dv < c.dv_km_s {
                    c.depart_s = depart_s;
                    c.dv_km_s = dv;
                }
            }
        }
        c
    }

    /// The Δv of the arc `c` names, solved from the solution in `start`, which it then
    /// replaces (∞ where there is none).
    fn warm_dv(
        &self,
        start: &std::cell::Cell<Option<BranchStart>>,
        chaser: &dyn Track,
        target: &dyn Track,
        c: &Candidate,
    ) -> f64 {
        // A multi-revolution start may converge to the count's other root when τ moves far:
        // only single-revolution solves start from a neighbour.
        let from = if c.revs == 0 { start.get() } else { None };
        match self.arc_leg(chaser, target, c, from) {
            Some(((dv, ..), x)) => {
                start.set(Some(x));
                dv
            }
            None => f64::INFINITY,
        }
    }

    /// A rigorous lower bound on the Δv of every leg this model can return for a chaser ready
    /// at `ready_s` (departures in the window, arrivals by the deadline), without a Lambert
    /// solve; `f64::INFINITY` when the window is empty.
    ///
    /// Any two-impulse arc satisfies Δv ≥ |h₂(t_a) − h₁(t_d)| / max(r₁, r₂)
    /// ([`crate::dv_lower_bound_km_s`]). Both angular momenta are sampled every
    /// `bound_step_s` over the departure and arrival ranges; between samples each changes by
    /// at most [`ANGULAR_MOMENTUM_RATE_BOUND_KM2_S2`] × half a step, so the least sampled
    /// difference less one step's worth of that rate bounds every pair. The radius is bounded
    /// by the largest osculating apoapsis on the samples plus [`APOAPSIS_MARGIN_KM`].
    pub fn window_lower_bound_km_s(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        ready_s: f64,
    ) -> f64 {
        let last_departure = self.last_departure(ready_s);
        if !ready_s.is_finite() || last_departure < ready_s {
            return f64::INFINITY;
        }
        let arrive_first = ready_s + self.tau_min_s;
        let arrive_last = (last_departure + self.tau_max_s).min(self.deadline_s);
        span_lower_bound_km_s(
            chaser,
            target,
            (ready_s, last_departure),
            (arrive_first, arrive_last),
            self.bound_step_s,
        )
    }
}

/// A rigorous lower bound on the Δv of every two-impulse leg from `chaser` departing in
/// `depart_s` = [from, to] to `target` arriving in `arrive_s` = [from, to], whatever the
/// transfer model (see [`PhasingModel::window_lower_bound_km_s`] for the argument);
/// `f64::INFINITY` for an empty range, 0 where a state is unavailable (nothing is claimed).
pub fn span_lower_bound_km_s(
    chaser: &dyn Track,
    target: &dyn Track,
    depart_s: (f64, f64),
    arrive_s: (f64, f64),
    step_s: f64,
) -> f64 {
    let ordered = depart_s.0 <= depart_s.1 && arrive_s.0 <= arrive_s.1;
    if !ordered {
        return f64::INFINITY;
    }
    if step_s.is_nan() || step_s <= 0.0 {
        // No sampling to argue from: claim nothing.
        return 0.0;
    }
    let samples = |track: &dyn Track, (from, to): (f64, f64)| -> Option<Vec<(DVec3, f64)>> {
        let n = ((to - from) / step_s).ceil().max(0.0) as usize;
        (0..=n)
            .map(|k| {
                let t = (from + k as f64 * step_s).min(to);
                track
                    .state_at(t)
                    .ok()
                    .map(|s| (s.angular_momentum(), apoapsis_km(&s)))
            })
            .collect()
    };
    // A failing state (decay) makes the bound unknown there: claim nothing.
    let (Some(h1), Some(h2)) = (samples(chaser, depart_s), samples(target, arrive_s)) else {
        return 0.0;
    };
    let r_max = h1.iter().chain(&h2).map(|s| s.1).fold(0.0_f64, f64::max) + APOAPSIS_MARGIN_KM;
    let mut least = f64::INFINITY;
    for (a, _) in &h1 {
        for (b, _) in &h2 {
            least = least.min((*b - *a).length_squared());
        }
    }
    // Each sampled h is within rate × step / 2 of the true h anywhere its sample stands for.
    let margin = ANGULAR_MOMENTUM_RATE_BOUND_KM2_S2 * step_s;
    let bound = (least.sqrt() - margin).max(0.0) / r_max;
    if bound.is_finite() { bound } else { 0.0 }
}

/// Revolutions of a circular arc at the mean radius that sweeps the transfer angle in `tof_s`.
fn natural_revs(c: &StateVector, t: &StateVector, tof_s: f64) -> f64 {
    use std::f64::consts::TAU;
    let r = 0.5 * (c.position_km.length() + t.position_km.length());
    let period = TAU * (r.powi(3) / MU_EARTH_KM3_S2).sqrt();
    let normal = c.position_km.cross(t.position_km);
    let angle = normal.length().atan2(c.position_km.dot(t.position_km));
    let theta = if normal.dot(c.angular_momentum()) > 0.0 {
        angle
    } else {
        TAU - angle
    };
    tof_s / period - theta / TAU
}

/// Ties of the grid's order: less Δv first, then the earlier arrival.
fn cheaper(a: &Candidate, b: &Candidate) -> bool {
    a.dv_km_s
        .total_cmp(&b.dv_km_s)
        .then((a.depart_s + a.tof_s).total_cmp(&(b.depart_s + b.tof_s)))
        .is_le()
}

/// A lower bound on the Δv of every arc of `revs` complete revolutions from `c` to `t` in
/// `tof_s` (km/s), from energy alone. Such an arc flies `revs` whole periods and less than one
/// more, so its period lies in (τ/(revs + 1), τ/revs) (above τ for 0 revolutions, or it is
/// open), which bounds its semi-major axis and, by the vis-viva equation, its speed at each
/// end. Each burn is at least the gap between the body's speed and that range.
pub(crate) fn revolution_energy_bound_km_s(
    c: &StateVector,
    t: &StateVector,
    tof_s: f64,
    revs: u32,
) -> f64 {
    let mu = MU_EARTH_KM3_S2;
    // Semi-major axis of the orbit of period p.
    let axis = |p: f64| (mu * (p / std::f64::consts::TAU).powi(2)).cbrt();
    let a_low = axis(tof_s / f64::from(revs + 1));
    let a_high = if revs == 0 {
        f64::INFINITY
    } else {
        axis(tof_s / f64::from(revs))
    };
    let gap = |s: &StateVector| {
        let r = s.position_km.length();
        let speed = |a: f64| (mu * (2.0 / r - 1.0 / a)).max(0.0).sqrt();
        let (low, v) = (speed(a_low), s.velocity_km_s.length());
        // An open arc (0 revolutions) has no upper speed.
        let high = if a_high.is_finite() {
            speed(a_high)
        } else {
            f64::INFINITY
        };
        (low - v).max(v - high).max(0.0)
    };
    gap(c) + gap(t)
}

/// Osculating apoapsis radius of a state (∞ for an escape orbit: no bound on the radius).
fn apoapsis_km(s: &StateVector) -> f64 {
    let r = s.position_km.length();
    let v2 = s.velocity_km_s.length_squared();
    let energy = v2 / 2.0 - MU_EARTH_KM3_S2 / r;
    if energy >= 0.0 {
        return f64::INFINITY;
    }
    let a = -MU_EARTH_KM3_S2 / (2.0 * energy);
    let h2 = s.angular_momentum().length_squared();
    let e = (1.0 - h2 / (MU_EARTH_KM3_S2 * a)).max(0.0).sqrt();
    (a * (1.0 + e)).max(r)
}

/// Golden-section minimum of `f` on [a, b] to width `tol`: (argument, value). (Brent's method
/// was tried here: no faster, and 8 % of the legs under 3 km/s came out more than 5 m/s worse;
/// the refinement is not where the time goes.)
fn golden_section(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    crate::minimise::golden_section(f, a, b, tol).best()
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), ModelParamError> {
    crate::model::check("phasing", field, value, ok, rule)
}

impl TransferModel for PhasingModel {
    fn name(&self) -> &'static str {
        "phasing"
    }

    fn leg(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Result<Leg, LegError> {
        if !ready_s.is_finite() {
            return Err(LegError::BadReadyTime { ready_s });
        }
        if self.last_departure(ready_s) < ready_s {
            return Err(LegError::PastDeadline {
                ready_s,
                deadline_s: self.deadline_s,
            });
        }
        // The chaser's state at the ready time must exist (a decayed origin is an error, not
        // an empty search).
        chaser.state_at(ready_s)?;
        let grid = self.coarse_grid(chaser, target, ready_s);
        let mut best: Option<Candidate> = None;
        // The grid's arcs come checked, at most `refine_cells` of them.
        for cell in grid {
            let c = self.refine(chaser, target, ready_s, cell);
            let better = best.is_none_or(|b| {
                c.dv_km_s < b.dv_km_s
                    || (c.dv_km_s == b.dv_km_s && c.depart_s + c.tof_s < b.depart_s + b.tof_s)
            });
            if better {
                best = Some(c);
            }
        }
        let best = best.ok_or(LegError::NoArc)?;
        let (_, c, arc, t) = self
            .arc_leg(chaser, target, &best, None)
            .map(|(leg, _)| leg)
            .ok_or(LegError::NoArc)?;
        let dv_depart = arc.v1_km_s - c.velocity_km_s;
        let dv_arrive = t.velocity_km_s - arc.v2_km_s;
        Ok(Leg {
            ready_s,
            depart_s: best.depart_s,
            arrive_s: best.depart_s + best.tof_s,
            tof_s: best.tof_s,
            wait_s: best.depart_s - ready_s,
            revs: arc.revs,
            branch: arc.branch,
            dv_depart_km_s: dv_depart,
            dv_arrive_km_s: dv_arrive,
            dv_km_s: dv_depart.length() + dv_arrive.length(),
        })
    }

    fn max_leg_duration_s(&self) -> f64 {
        self.window_s + self.tau_max_s
    }

    fn min_leg_duration_s(&self) -> f64 {
        self.tau_min_s
    }

    fn chaser_drifts(&self) -> bool {
        true
    }

    fn dv_lower_bound_km_s(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> f64 {
        self.window_lower_bound_km_s(chaser, target, ready_s)
    }

    fn validate(&self) -> Result<(), ModelParamError> {
        let m = self;
        let pos = |x: f64| x.is_finite() && x > 0.0;
        check(
            "window_s",
            m.window_s,
            m.window_s.is_finite() && m.window_s >= 0.0,
            "must be finite and ≥ 0",
        )?;
        crate::model::check_tof_window(self.name(), m.tau_min_s, m.tau_max_s)?;
        check(
            "max_revs",
            f64::from(m.max_revs),
            m.max_revs <= MAX_REVS,
            "must be at most the Lambert solver's limit (32)",
        )?;
        for (field, v) in [
            ("depart_step_s", m.depart_step_s),
            ("tau_step_s", m.tau_step_s),
            ("refine_tolerance_s", m.refine_tolerance_s),
            ("bound_step_s", m.bound_step_s),
        ] {
            check(field, v, pos(v), "must be > 0")?;
        }
        let cells = (m.window_s / m.depart_step_s + 1.0)
            * ((m.tau_max_s - m.tau_min_s) / m.tau_step_s + 2.0);
        check(
            "tau_step_s",
            m.tau_step_s,
            cells <= 1e6,
            "gives more than 1e6 (departure, flight) grid cells per leg",
        )?;
        let pairs = (m.window_s / m.bound_step_s + 1.0)
            * ((m.window_s + m.tau_max_s) / m.bound_step_s + 1.0);
        check(
            "bound_step_s",
            m.bound_step_s,
            pairs <= 1e7,
            "gives more than 1e7 sample pairs for the window bound",
        )?;
        check(
            "revs_window",
            m.revs_window,
            m.revs_window >= 0.5,
            "must be at least 0.5 (one revolution count), or inf",
        )?;
        check(
            "refine_cells",
            f64::from(m.refine_cells),
            m.refine_cells >= 1 && m.refine_cells <= 1000,
            "must be in 1..=1000",
        )?;
        check(
            "refine_passes",
            f64::from(m.refine_passes),
            m.refine_passes <= 100,
            "must be at most 100",
        )?;
        check(
            "deadline_s",
            m.deadline_s,
            !m.deadline_s.is_nan(),
            "must be a number",
        )
    }
}

/// The chaser in a parking or depot orbit when the model makes it drift: SPEC §10's circle
/// whose RAAN and argument of latitude advance at SGP4's J2 secular rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftingOrbit(pub ParkingOrbit);

impl Track for DriftingOrbit {
    fn state_at(&self, t_s: f64) -> Result<StateVector, PropagationError> {
        if !t_s.is_finite() {
            return Err(PropagationError::TimeOutOfRange);
        }
        Ok(self.0.drifting_state_at(t_s))
    }
}
