//! Transfer models (SPEC §4): how a leg from the chaser's state at its ready time to a target
//! is chosen. One trait; two models here and [`crate::phasing::PhasingModel`] (SPEC §10):
//! - [`PaperModel`]: immediate departure, single revolution, the Δv-optimal time of flight on a
//!   scan grid refined by golden-section search (the seed paper's setting).
//! - [`MinTimeModel`]: earliest arrival over a departure wait, time of flight and revolutions,
//!   subject to a Δv cap per leg (FIFO, so exact dynamic programming applies).

use glam::DVec3;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::propagate::propagate_two_body;
use kessler_orbits::{PropagationError, StateVector};
use serde::{Deserialize, Serialize};

use crate::lambert::{
    Branch, LambertArc, LambertBranches, solve_lambert, solve_lambert_single, two_impulse_dv,
};
use crate::minimise::golden_section;
use crate::paper_search::{self, TauGrid};
use crate::track::Track;

/// One rendezvous leg. Times are seconds after the scenario's `t0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Leg {
    /// When the chaser was ready to leave.
    pub ready_s: f64,
    /// First burn.
    pub depart_s: f64,
    /// Second burn: rendezvous with the target.
    pub arrive_s: f64,
    /// Time of flight τ = arrive − depart.
    pub tof_s: f64,
    /// Wait before the first burn, depart − ready.
    pub wait_s: f64,
    /// Complete revolutions of the transfer arc.
    pub revs: u32,
    pub branch: Branch,
    /// First impulse (arc velocity − chaser velocity at departure), km/s.
    pub dv_depart_km_s: DVec3,
    /// Second impulse (target velocity − arc velocity at arrival), km/s.
    pub dv_arrive_km_s: DVec3,
    /// |first impulse| + |second impulse|, km/s.
    pub dv_km_s: f64,
}

impl Leg {
    /// Leg time as the planners count it: arrive − ready (= wait + τ).
    pub fn duration_s(&self) -> f64 {
        self.arrive_s - self.ready_s
    }
}

/// Why a model returned no leg.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LegError {
    #[error("ready time {ready_s} s is not a finite number")]
    BadReadyTime { ready_s: f64 },
    #[error("no transfer within the model's window satisfies the Δv cap of {dv_cap_km_s} km/s")]
    Infeasible { dv_cap_km_s: f64 },
    #[error("no Lambert arc exists anywhere on the time-of-flight grid")]
    NoArc,
    #[error(
        "a chaser ready at {ready_s} s cannot arrive by the deadline of {deadline_s} s (the shortest time of flight does not fit)"
    )]
    PastDeadline { ready_s: f64, deadline_s: f64 },
    #[error("state unavailable: {0}")]
    Propagation(#[from] PropagationError),
    #[error(
        "the {model} model gives no leg for a ready time: its legs are chosen with their epochs by the planners of its objective"
    )]
    ChosenWithEpochs { model: &'static str },
}

/// A transfer model: picks the leg from `chaser` (its track gives the chaser's state, SPEC §2)
/// to `target` for a chaser ready at `ready_s`.
pub trait TransferModel: Send + Sync + std::fmt::Debug {
    /// `paper` or `min-time`.
    fn name(&self) -> &'static str;
    fn leg(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Result<Leg, LegError>;
    /// Longest leg the model can return (the RL reward's T_max, SPEC §6).
    fn max_leg_duration_s(&self) -> f64;
    /// Time spent at each object before the chaser is ready to leave again.
    fn service_time_s(&self) -> f64 {
        0.0
    }
    /// Total Δv the mission may spend (infinite when unlimited).
    fn dv_budget_km_s(&self) -> f64 {
        f64::INFINITY
    }
    /// Whether every leg exists by construction (no Δv cap or window that can exclude one), so
    /// a caller may skip computing legs just to learn which are feasible.
    fn legs_always_exist(&self) -> bool {
        false
    }
    /// FIFO: a later ready time never gives an earlier arrival at the same target. Exact
    /// earliest-arrival dynamic programming relies on it.
    fn is_fifo(&self) -> bool {
        false
    }
    /// A lower bound on the duration (arrive − ready) of every leg the model can return (its
    /// shortest time of flight; waits are ≥ 0). Exact planners use it as an admissible bound.
    fn min_leg_duration_s(&self) -> f64 {
        0.0
    }
    /// Whether the chaser drifts with J2 in a parking or depot orbit (SPEC §10's `phasing`);
    /// otherwise that orbit is a two-body circle (SPEC §3).
    fn chaser_drifts(&self) -> bool {
        false
    }
    /// A rigorous lower bound on the Δv of the leg [`TransferModel::leg`] would return for
    /// these tracks and ready time, cheaper than the leg itself (0 when the model has none).
    /// Planners with a budget skip a leg whose bound exceeds what is left.
    fn dv_lower_bound_km_s(&self, _chaser: &dyn Track, _target: &dyn Track, _ready_s: f64) -> f64 {
        0.0
    }
    /// Checks every parameter: finite where it must be, positive steps and tolerances, ordered
    /// ranges, and grids of a sane size (a bad value would otherwise hang or panic a leg).
    fn validate(&self) -> Result<(), ModelParamError>;
}

/// Most grid points a model may scan per leg (a guard against a typo such as a 0.001 s step
/// turning every leg into minutes of work).
pub const MAX_GRID_POINTS: f64 = 1e7;

/// A model parameter that is out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{model} model: {field} = {value}: {rule}")]
pub struct ModelParamError {
    pub model: &'static str,
    pub field: &'static str,
    pub value: f64,
    pub rule: &'static str,
}

/// `Ok` when `ok`, else the error naming the field and the rule it breaks.
pub(crate) fn check(
    model: &'static str,
    field: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), ModelParamError> {
    if ok {
        Ok(())
    } else {
        Err(ModelParamError {
            model,
            field,
            value,
            rule,
        })
    }
}

pub(crate) fn finite_pos(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

pub(crate) fn finite_non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

/// Both models scan times of flight in [tau_min_s, tau_max_s].
pub(crate) fn check_tof_window(
    model: &'static str,
    tau_min: f64,
    tau_max: f64,
) -> Result<(), ModelParamError> {
    check(
        model,
        "tau_min_s",
        tau_min,
        finite_pos(tau_min),
        "must be > 0",
    )?;
    check(
        model,
        "tau_max_s",
        tau_max,
        tau_max.is_finite() && tau_max >= tau_min,
        "must be finite and ≥ tau_min_s",
    )
}

/// The seed paper's model (SPEC §4 `paper`). Defaults are the SPEC's values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaperModel {
    /// First point of the τ scan, s.
    pub tau_min_s: f64,
    /// Last point of the τ scan and T_max, s.
    pub tau_max_s: f64,
    /// Scan spacing, s.
    pub tau_step_s: f64,
    /// Half-width of the golden-section refinement around the best grid point, s.
    pub refine_half_width_s: f64,
    /// Golden-section stops when the bracket is narrower than this, s.
    pub refine_tolerance_s: f64,
}

impl Default for PaperModel {
    fn default() -> Self {
        Self {
            tau_min_s: 300.0,
            tau_max_s: 12_000.0,
            tau_step_s: 30.0,
            refine_half_width_s: 30.0,
            refine_tolerance_s: 0.01,
        }
    }
}

/// Chaser state at departure and the direction the arc must turn in.
struct Departure {
    r_km: DVec3,
    v_km_s: DVec3,
    h: DVec3,
}

/// Δv of the single-revolution arc departing at `depart` and arriving after `tof_s`; `None`
/// when no arc exists (collinear geometry, solver failure) or the target has no state.
fn single_rev_dv(
    dep: &Departure,
    target: &dyn Track,
    depart_s: f64,
    tof_s: f64,
) -> Option<(f64, LambertArc, DVec3)> {
    let arrival = target.state_at(depart_s + tof_s).ok()?;
    let arc =
        solve_lambert_single(dep.r_km, arrival.position_km, tof_s, MU_EARTH_KM3_S2, dep.h).ok()?;
    let dv = two_impulse_dv(dep.v_km_s, &arc, arrival.velocity_km_s);
    dv.is_finite().then_some((dv, arc, arrival.velocity_km_s))
}

fn make_leg(
    ready_s: f64,
    depart_s: f64,
    tof_s: f64,
    dep_v: DVec3,
    arc: &LambertArc,
    target_v: DVec3,
) -> Leg {
    let dv_depart = arc.v1_km_s - dep_v;
    let dv_arrive = target_v - arc.v2_km_s;
    Leg {
        ready_s,
        depart_s,
        arrive_s: depart_s + tof_s,
        tof_s,
        wait_s: depart_s - ready_s,
        revs: arc.revs,
        branch: arc.branch,
        dv_depart_km_s: dv_depart,
        dv_arrive_km_s: dv_arrive,
        dv_km_s: dv_depart.length() + dv_arrive.length(),
    }
}

/// The single-revolution leg departing at `depart_s` with a given time of flight (no search):
/// what a fixed plan flies, and how a reference τ is checked.
pub fn fixed_single_rev_leg(
    chaser: &dyn Track,
    target: &dyn Track,
    depart_s: f64,
    tof_s: f64,
) -> Result<Leg, LegError> {
    let c = chaser.state_at(depart_s)?;
    let dep = Departure {
        r_km: c.position_km,
        v_km_s: c.velocity_km_s,
        h: c.angular_momentum(),
    };
    let (_, arc, target_v) = single_rev_dv(&dep, target, depart_s, tof_s).ok_or(LegError::NoArc)?;
    Ok(make_leg(
        depart_s, depart_s, tof_s, dep.v_km_s, &arc, target_v,
    ))
}

type GridSearch = fn(&StateVector, &dyn Track, f64, TauGrid) -> Option<(usize, f64)>;

impl PaperModel {
    /// The leg as the seed's exhaustive scan finds it: Lambert solved at every grid point,
    /// then the same refinement. [`TransferModel::leg`] gives the same leg on all but 2 of
    /// 20,000 stored random real pairs at a sixth of the solves; this is its test oracle.
    pub fn leg_full_scan(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        ready_s: f64,
    ) -> Result<Leg, LegError> {
        self.search(
            chaser,
            target,
            ready_s,
            paper_search::best_grid_point_full_scan,
        )
    }

    fn grid(&self) -> TauGrid {
        TauGrid {
            first_s: self.tau_min_s,
            step_s: self.tau_step_s,
            last: ((self.tau_max_s - self.tau_min_s) / self.tau_step_s + 1e-9).floor() as usize,
        }
    }

    /// The best grid point by `find`, then the golden-section refinement around it (SPEC §4).
    fn search(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        ready_s: f64,
        find: GridSearch,
    ) -> Result<Leg, LegError> {
        if !ready_s.is_finite() {
            return Err(LegError::BadReadyTime { ready_s });
        }
        let c = chaser.state_at(ready_s)?;
        let grid = self.grid();
        let (best_k, best_dv) = find(&c, target, ready_s, grid).ok_or(LegError::NoArc)?;
        let best_tau = grid.tau(best_k);
        let dep = Departure {
            r_km: c.position_km,
            v_km_s: c.velocity_km_s,
            h: c.angular_momentum(),
        };
        // Each evaluation starts Lambert's iteration from the previous one's solution: the
        // refinement moves τ by less than a grid step, so one or two iterations suffice.
        let start = std::cell::Cell::new(None);
        let solve = |tau: f64| -> Option<(f64, LambertArc, DVec3)> {
            let arrival = target.state_at(ready_s + tau).ok()?;
            let problem =
                LambertBranches::new(dep.r_km, arrival.position_km, tau, MU_EARTH_KM3_S2, dep.h)
                    .ok()?;
            // A start that fails (it may be far off after a jump of the bracket) falls back to
            // the paper's initial guess.
            let (arc, x) = problem
                .arc(0, Branch::Single, start.get())
                .or_else(|_| problem.arc(0, Branch::Single, None))
                .ok()?;
            start.set(Some(x));
            let dv = two_impulse_dv(dep.v_km_s, &arc, arrival.velocity_km_s);
            dv.is_finite().then_some((dv, arc, arrival.velocity_km_s))
        };
        let cost = |tau: f64| solve(tau).map_or(f64::INFINITY, |x| x.0);
        // The bracket [τk − w, τk + w], inside the scan range.
        let (lo, hi) = (
            (best_tau - self.refine_half_width_s).max(self.tau_min_s),
            (best_tau + self.refine_half_width_s).min(self.tau_max_s),
        );
        let bracket = golden_section(cost, lo, hi, self.refine_tolerance_s);
        let refined = 0.5 * (bracket.a + bracket.b);
        let tau = if cost(refined) < best_dv {
            refined
        } else {
            best_tau
        };
        // Solved from the refinement's last start: a point it scored is a point it can fly.
        let (_, arc, target_v) = solve(tau).ok_or(LegError::NoArc)?;
        Ok(make_leg(ready_s, ready_s, tau, dep.v_km_s, &arc, target_v))
    }
}

impl TransferModel for PaperModel {
    fn name(&self) -> &'static str {
        "paper"
    }

    /// The τ scan keeps its best point whatever the Δv.
    fn legs_always_exist(&self) -> bool {
        true
    }

    fn min_leg_duration_s(&self) -> f64 {
        self.tau_min_s
    }

    fn validate(&self) -> Result<(), ModelParamError> {
        let m = self;
        let model = self.name();
        check_tof_window(model, m.tau_min_s, m.tau_max_s)?;
        check(
            model,
            "tau_step_s",
            m.tau_step_s,
            finite_pos(m.tau_step_s),
            "must be > 0",
        )?;
        check(
            model,
            "tau_step_s",
            m.tau_step_s,
            (m.tau_max_s - m.tau_min_s) / m.tau_step_s <= MAX_GRID_POINTS,
            "gives more than 1e7 scan points",
        )?;
        check(
            model,
            "refine_half_width_s",
            m.refine_half_width_s,
            finite_non_negative(m.refine_half_width_s),
            "must be finite and ≥ 0",
        )?;
        check(
            model,
            "refine_half_width_s",
            m.refine_half_width_s,
            m.refine_half_width_s <= m.tau_max_s - m.tau_min_s,
            "must not exceed the τ window (tau_max_s − tau_min_s)",
        )?;
        check(
            model,
            "refine_tolerance_s",
            m.refine_tolerance_s,
            finite_pos(m.refine_tolerance_s),
            "must be > 0",
        )
    }

    fn leg(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Result<Leg, LegError> {
        self.search(chaser, target, ready_s, paper_search::best_grid_point)
    }

    fn max_leg_duration_s(&self) -> f64 {
        self.tau_max_s
    }
}

/// The realistic extension (SPEC §4 `min-time`): earliest arrival over a departure wait w,
/// a time of flight τ and 0..=`max_revs` revolutions (both branches), with Δv ≤ the cap.
///
/// Departures are searched on a grid aligned to `t0` (multiples of `wait_step_s`) and arrivals
/// in increasing order, so the first feasible arrival found is the earliest on the grid; τ is
/// then refined by bisection between the last infeasible and the first feasible grid point.
/// Each departure's best τ depends only on the departure time, so the earliest arrival is an
/// exact minimum over a set of departures that shrinks as the ready time grows: arrival is
/// monotone in ready time (FIFO), which the exact DP planner relies on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MinTimeModel {
    /// Shortest time of flight considered, s.
    pub tau_min_s: f64,
    /// Longest time of flight considered, s.
    pub tau_max_s: f64,
    /// Longest wait before departing, s (no feasible departure within it: the leg is infeasible).
    pub wait_max_s: f64,
    /// Spacing of the departure grid (aligned to t0) and of the τ grid, s.
    pub grid_step_s: f64,
    /// Bisection of τ stops at this width, s.
    pub refine_tolerance_s: f64,
    /// Largest number of complete revolutions of an arc.
    pub max_revs: u32,
    /// Δv cap of one leg, km/s (`inf` removes it).
    pub dv_leg_max_km_s: f64,
    /// Total Δv budget of a mission, km/s (`inf`: unlimited). Applied by planners.
    pub dv_budget_km_s: f64,
    /// Service time spent at each object before the next departure, s. Applied by planners.
    pub service_time_s: f64,
}

impl Default for MinTimeModel {
    fn default() -> Self {
        Self {
            tau_min_s: 300.0,
            tau_max_s: 12_000.0,
            wait_max_s: 12_000.0,
            grid_step_s: 60.0,
            refine_tolerance_s: 0.5,
            max_revs: 2,
            dv_leg_max_km_s: 5.0,
            dv_budget_km_s: f64::INFINITY,
            service_time_s: 0.0,
        }
    }
}

impl MinTimeModel {
    /// Cheapest arc (over revolutions and branches) departing at `depart_s` after `tof_s` that
    /// satisfies the cap.
    fn best_arc(
        &self,
        chaser: &dyn Track,
        target: &dyn Track,
        depart_s: f64,
        tof_s: f64,
    ) -> Option<Leg> {
        let c = chaser.state_at(depart_s).ok()?;
        let t = target.state_at(depart_s + tof_s).ok()?;
        let arcs = solve_lambert(
            c.position_km,
            t.position_km,
            tof_s,
            MU_EARTH_KM3_S2,
            c.angular_momentum(),
            self.max_revs,
        )
        .ok()?;
        arcs.iter()
            .map(|arc| (two_impulse_dv(c.velocity_km_s, arc, t.velocity_km_s), arc))
            .filter(|(dv, _)| dv.is_finite() && *dv <= self.dv_leg_max_km_s)
            .filter(|(_, arc)| {
                arc.revs == 0 || arc_reaches(c.position_km, arc, tof_s, t.position_km)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, arc)| {
                make_leg(
                    depart_s,
                    depart_s,
                    tof_s,
                    c.velocity_km_s,
                    arc,
                    t.velocity_km_s,
                )
            })
    }
}

/// Whether flying `arc` from `r1` for `tof_s` lands on `r2` (relative 1e-6). Multi-revolution
/// arcs are checked because lambert_izzo's T_min search can fail to converge for transfer
/// angles near 180°, and then a branch may be returned that does not solve the problem.
pub(crate) fn arc_reaches(r1_km: DVec3, arc: &LambertArc, tof_s: f64, r2_km: DVec3) -> bool {
    let start = kessler_orbits::StateVector {
        position_km: r1_km,
        velocity_km_s: arc.v1_km_s,
    };
    propagate_two_body(&start, tof_s, MU_EARTH_KM3_S2)
        .is_ok_and(|end| (end.position_km - r2_km).length() <= 1e-6 * r2_km.length())
}

impl TransferModel for MinTimeModel {
    fn name(&self) -> &'static str {
        "min-time"
    }

    fn leg(&self, chaser: &dyn Track, target: &dyn Track, ready_s: f64) -> Result<Leg, LegError> {
        if !ready_s.is_finite() {
            return Err(LegError::BadReadyTime { ready_s });
        }
        let step = self.grid_step_s;
        // Departure grid index range: first aligned slot at or after ready, last within the wait.
        let d_first = (ready_s / step - 1e-9).ceil() as i64;
        let d_last = ((ready_s + self.wait_max_s) / step + 1e-9).floor() as i64;
        let tau_first = (self.tau_min_s / step - 1e-9).ceil() as i64;
        let tau_last = (self.tau_max_s / step + 1e-9).floor() as i64;
        if d_first > d_last || tau_first > tau_last {
            return Err(LegError::Infeasible {
                dv_cap_km_s: self.dv_leg_max_km_s,
            });
        }
        // Sweep arrival slots A = d + τ (in grid units) upward; all (d, τ) pairs of one slot are
        // checked before the next, so the first slot with a feasible pair is the earliest.
        for a in (d_first + tau_first)..=(d_last + tau_last) {
            let mut best: Option<Leg> = None;
            let d_hi = d_last.min(a - tau_first);
            let d_lo = d_first.max(a - tau_last);
            for d in d_lo..=d_hi {
                let depart = d as f64 * step;
                let tau = (a - d) as f64 * step;
                let Some(found) = self.best_arc(chaser, target, depart, tau) else {
                    continue;
                };
                // Refine τ downwards between the previous (infeasible) grid point and this one.
                let mut lo = (tau - step).max(self.tau_min_s);
                let mut hi = tau;
                let mut leg = found;
                if lo < hi && self.best_arc(chaser, target, depart, lo).is_none() {
                    while hi - lo > self.refine_tolerance_s {
                        let mid = 0.5 * (lo + hi);
                        match self.best_arc(chaser, target, depart, mid) {
                            Some(l) => {
                                hi = mid;
                                leg = l;
                            }
                            None => lo = mid,
                        }
                    }
                } else if lo < hi {
                    // Feasible at the lower end too (only at τ_min): the bracket start is best.
                    if let Some(l) = self.best_arc(chaser, target, depart, lo) {
                        leg = l;
                    }
                }
                if best.is_none_or(|b| leg.arrive_s < b.arrive_s) {
                    best = Some(leg);
                }
            }
            if let Some(mut leg) = best {
                leg.ready_s = ready_s;
                leg.wait_s = leg.depart_s - ready_s;
                return Ok(leg);
            }
        }
        Err(LegError::Infeasible {
            dv_cap_km_s: self.dv_leg_max_km_s,
        })
    }

    fn max_leg_duration_s(&self) -> f64 {
        self.wait_max_s + self.grid_step_s + self.tau_max_s
    }

    fn service_time_s(&self) -> f64 {
        self.service_time_s
    }

    fn dv_budget_km_s(&self) -> f64 {
        self.dv_budget_km_s
    }

    /// Each departure's best τ depends only on the departure time, and the set of departures
    /// shrinks as the ready time grows (see the type's documentation).
    fn is_fifo(&self) -> bool {
        true
    }

    fn min_leg_duration_s(&self) -> f64 {
        self.tau_min_s
    }

    fn validate(&self) -> Result<(), ModelParamError> {
        let m = self;
        let model = self.name();
        let pos_or_inf = |x: f64| x > 0.0 && !x.is_nan();
        check_tof_window(model, m.tau_min_s, m.tau_max_s)?;
        check(
            model,
            "wait_max_s",
            m.wait_max_s,
            finite_non_negative(m.wait_max_s),
            "must be finite and ≥ 0",
        )?;
        check(
            model,
            "grid_step_s",
            m.grid_step_s,
            finite_pos(m.grid_step_s),
            "must be > 0",
        )?;
        let cells = (m.wait_max_s / m.grid_step_s + 1.0) * (m.tau_max_s / m.grid_step_s + 1.0);
        check(
            model,
            "grid_step_s",
            m.grid_step_s,
            cells <= MAX_GRID_POINTS,
            "gives more than 1e7 (departure, flight) grid cells",
        )?;
        check(
            model,
            "refine_tolerance_s",
            m.refine_tolerance_s,
            finite_pos(m.refine_tolerance_s),
            "must be > 0",
        )?;
        check(
            model,
            "max_revs",
            f64::from(m.max_revs),
            m.max_revs <= 20,
            "must be at most 20",
        )?;
        check(
            model,
            "dv_leg_max_km_s",
            m.dv_leg_max_km_s,
            pos_or_inf(m.dv_leg_max_km_s),
            "must be > 0 (or \"inf\")",
        )?;
        check(
            model,
            "dv_budget_km_s",
            m.dv_budget_km_s,
            pos_or_inf(m.dv_budget_km_s),
            "must be > 0 (or \"inf\")",
        )?;
        check(
            model,
            "service_time_s",
            m.service_time_s,
            finite_non_negative(m.service_time_s),
            "must be finite and ≥ 0",
        )
    }
}

/// Δv of fixed single-revolution legs over a grid of departure times × times of flight (a
/// porkchop plot's data), computed in parallel.
#[derive(Debug, Clone, PartialEq)]
pub struct PorkchopGrid {
    /// Departure times, s after t0.
    pub departures_s: Vec<f64>,
    /// Times of flight, s.
    pub tofs_s: Vec<f64>,
    /// `dv_km_s[d * tofs_s.len() + t]`: the leg's Δv, NaN where no arc exists.
    pub dv_km_s: Vec<f64>,
}

impl PorkchopGrid {
    pub fn compute(
        chaser: &dyn Track,
        target: &dyn Track,
        departures_s: Vec<f64>,
        tofs_s: Vec<f64>,
    ) -> Self {
        Self::compute_multi_rev(chaser, target, departures_s, tofs_s, 0)
    }

    /// As [`PorkchopGrid::compute`], each cell the least Δv over every arc of up to
    /// `max_revs` complete revolutions (both branches), as the `phasing` model scores them.
    pub fn compute_multi_rev(
        chaser: &dyn Track,
        target: &dyn Track,
        departures_s: Vec<f64>,
        tofs_s: Vec<f64>,
        max_revs: u32,
    ) -> Self {
        use rayon::prelude::*;
        let nt = tofs_s.len();
        let cell = |depart_s: f64, tof_s: f64| -> f64 {
            if max_revs == 0 {
                return fixed_single_rev_leg(chaser, target, depart_s, tof_s)
                    .map_or(f64::NAN, |l| l.dv_km_s);
            }
            let (Ok(c), Ok(t)) = (chaser.state_at(depart_s), target.state_at(depart_s + tof_s))
            else {
                return f64::NAN;
            };
            solve_lambert(
                c.position_km,
                t.position_km,
                tof_s,
                MU_EARTH_KM3_S2,
                c.angular_momentum(),
                max_revs,
            )
            .ok()
            .and_then(|arcs| {
                arcs.iter()
                    .filter(|a| a.revs == 0 || arc_reaches(c.position_km, a, tof_s, t.position_km))
                    .map(|a| two_impulse_dv(c.velocity_km_s, a, t.velocity_km_s))
                    .filter(|dv| dv.is_finite())
                    .min_by(f64::total_cmp)
            })
            .unwrap_or(f64::NAN)
        };
        let dv_km_s = (0..departures_s.len() * nt)
            .into_par_iter()
            .map(|k| cell(departures_s[k / nt], tofs_s[k % nt]))
            .collect();
        Self {
            departures_s,
            tofs_s,
            dv_km_s,
        }
    }

    /// The cheapest grid point: (departure s, time of flight s, Δv km/s); `None` when no arc
    /// exists anywhere.
    pub fn minimum(&self) -> Option<(f64, f64, f64)> {
        let nt = self.tofs_s.len();
        self.dv_km_s
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, v)| (self.departures_s[k / nt], self.tofs_s[k % nt], *v))
    }
}
