//! A flown drift leg's impulses optimised under the full J2 flight: every impulse's epoch and
//! the first two impulses' vectors are free, the final arc is shot onto the target from
//! wherever the drift leaves the spacecraft (so the rendezvous holds at every point the
//! optimiser tries), and the leg's Δv is minimised by L-BFGS (argmin) on finite-difference
//! gradients, warm-started from the leg [`crate::drift_leg::drift_leg`] built.
//!
//! The built leg has a fixed shape: the whole plane change at a node, the change of a half a
//! revolution later, the final arc's start on the line of the planes. The estimate's burns
//! combine their in-plane and out-of-plane parts in one impulse each; a free leg can share
//! them between its burns as the estimate assumes, and that is what the optimiser finds.

use std::cell::Cell;

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::linesearch::BacktrackingLineSearch;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::quasinewton::LBFGS;
use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::elements::angle_about;
use kessler_orbits::j2::J2Model;

use crate::drift_leg::{
    DriftLeg, DriftLegError, DriftLegOptions, Impulse, Target, check_perigees, drift_leg, wrap_pi,
};
use crate::j2_leg::{Shooting, shoot_from_guess};

const DAY_S: f64 = 86_400.0;
/// The optimiser's unit of time, s, and of velocity, km/s: both make the variables' effects
/// on the Δv (in m/s) of about one order.
const TIME_UNIT_S: f64 = 1.0;
const DV_UNIT_KM_S: f64 = 1e-3;
/// The finite-difference step, in the optimiser's units (1 mm/s, 1 ms).
const FD_STEP: f64 = 1e-3;
/// The shooting's tolerance while optimising, km: tight, so that the Δv's noise is far below
/// what a finite-difference step changes.
const NLP_SHOOT_TOL_KM: f64 = 1e-6;
/// The perigee rule as a penalty while optimising, m/s of Δv per km below the floor (the
/// result is checked against the rule itself).
const PERIGEE_PENALTY_M_S_PER_KM: f64 = 50.0;
/// The phasing's Newton iterations and tolerance (7 µm along the track).
const PHASE_ITERATIONS: usize = 8;
const PHASE_TOL_RAD: f64 = 1e-9;
/// Calls of the cost allowed per flight of the budget.
const CALLS_PER_FLIGHT: usize = 2;
/// L-BFGS's iterations at most (the budget of flights ends it first).
const MAX_ITERATIONS: u64 = 200;
/// How far the optimiser may move an impulse's epoch (revolutions) and the final arc's start
/// along the track (km) from the warm leg's: a local refinement, not another leg.
const MAX_SHIFT_REVS: f64 = 0.5;
const MAX_OFFSET_KM: f64 = 3000.0;
/// The least time between two impulses of the leg, s.
const MIN_GAP_S: f64 = 60.0;

/// How the impulses are optimised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpulseNlpOptions {
    /// The most flights of the leg (a gradient is 9, a line search's step one); 0 skips it.
    pub evaluations: usize,
    /// L-BFGS's memory of past steps.
    pub memory: usize,
    /// The least osculating perigee radius after any impulse, km.
    pub min_perigee_km: f64,
    /// The final shooting's tolerance (the rendezvous), as the built leg's.
    pub shooting: Shooting,
}

impl Default for ImpulseNlpOptions {
    fn default() -> Self {
        Self {
            evaluations: 300,
            memory: 7,
            min_perigee_km: 0.0,
            shooting: Shooting::default(),
        }
    }
}

/// The leg [`drift_leg`] builds, then (if `options.impulse_evaluations` > 0) its impulses
/// optimised: how every fleet leg is flown, so that a plan re-flown from its epochs is the
/// same leg.
pub fn optimised_drift_leg(
    model: &J2Model,
    from: &dyn Target,
    to: &dyn Target,
    earliest_depart_day: f64,
    arrive_day: f64,
    options: &DriftLegOptions,
) -> Result<DriftLeg, DriftLegError> {
    let warm = drift_leg(model, from, to, earliest_depart_day, arrive_day, options)?;
    let nlp = ImpulseNlpOptions {
        evaluations: options.impulse_evaluations,
        min_perigee_km: options.min_perigee_km,
        shooting: options.shooting,
        ..ImpulseNlpOptions::default()
    };
    Ok(optimise_impulses(
        model,
        from,
        to,
        earliest_depart_day,
        &warm,
        &nlp,
    ))
}

/// The leg from `from` (free to leave from `earliest_depart_day`) to `to` at `arrive_day`
/// with its impulses optimised from `warm`: never dearer than `warm` (it is returned when the
/// optimiser finds nothing better, or what it finds breaks a rule).
pub fn optimise_impulses(
    model: &J2Model,
    from: &dyn Target,
    to: &dyn Target,
    earliest_depart_day: f64,
    warm: &DriftLeg,
    options: &ImpulseNlpOptions,
) -> DriftLeg {
    if options.evaluations == 0 {
        return *warm;
    }
    let arrive_day = warm.arrive.epoch_day;
    let problem = LegNlp {
        model,
        from,
        earliest_depart_day,
        arrive_day,
        warm,
        b_end: to.state_at(model, arrive_day),
        guess: Cell::new(warm.dsm.state.velocity_km_s + warm.dsm.dv_km_s),
        along: Cell::new(warm.raise.dv_km_s.dot(rtn(&warm.raise.state)[1])),
        last: Cell::new(None),
        best: Cell::new(None),
        evaluations: Cell::new(0),
        calls: Cell::new(0),
        budget: options.evaluations,
        min_perigee_km: options.min_perigee_km,
    };
    let x0 = problem.warm_point();
    let Ok(condition) = ArmijoCondition::new(1e-4) else {
        return *warm;
    };
    let Ok(line) = BacktrackingLineSearch::new(condition).rho(0.5) else {
        return *warm;
    };
    let solver = LBFGS::new(line, options.memory.max(1));
    // The run ends with an error when the budget is spent; the best point flown is kept
    // either way.
    let _ = Executor::new(&problem, solver)
        .configure(|s| s.param(x0).max_iters(MAX_ITERATIONS))
        .run();
    let Some((best, _)) = problem.best.get() else {
        return *warm;
    };
    match problem.leg_at(&best, &options.shooting) {
        Ok(leg) if leg.dv_km_s < warm.dv_km_s => leg,
        _ => *warm,
    }
}

/// The leg as a function of its free numbers (in the optimiser's units, s and m/s): the
/// departure's shift, the first impulse (radial, along-track, normal), the raise's shift, the
/// raise's radial and normal parts, the final arc's start (km along the track from the warm
/// leg's) and the shift of its duration.
struct LegNlp<'a> {
    model: &'a J2Model,
    from: &'a dyn Target,
    earliest_depart_day: f64,
    arrive_day: f64,
    warm: &'a DriftLeg,
    b_end: StateVector,
    /// The last final arc's departure velocity: the next shooting's first guess.
    guess: Cell<DVec3>,
    /// The last raise's along-track part, km/s: the next phasing's first guess.
    along: Cell<f64>,
    /// The last point costed and its cost, for the gradient's base.
    last: Cell<Option<([f64; 9], f64)>>,
    /// The cheapest point flown and its cost.
    best: Cell<Option<([f64; 9], f64)>>,
    /// Flights so far, and the most allowed.
    evaluations: Cell<usize>,
    /// Calls of the cost, cached ones included.
    calls: Cell<usize>,
    budget: usize,
    min_perigee_km: f64,
}

/// A leg's three coasts' states and its four impulses.
struct Flight {
    depart: Impulse,
    raise: Impulse,
    dsm: Impulse,
    arrive: Impulse,
}

impl Flight {
    fn burns(&self) -> [&Impulse; 4] {
        [&self.depart, &self.raise, &self.dsm, &self.arrive]
    }

    fn dv_km_s(&self) -> f64 {
        self.burns().iter().map(|b| b.dv_km_s.length()).sum()
    }
}

/// The local frame of a state: radial, along-track, normal.
fn rtn(s: &StateVector) -> [DVec3; 3] {
    let r = s.position_km.normalize();
    let n = s.angular_momentum().normalize();
    [r, n.cross(r), n]
}

impl LegNlp<'_> {
    fn warm_point(&self) -> Vec<f64> {
        let w = self.warm;
        let [r1, t1, n1] = rtn(&w.depart.state);
        let [r2, _, n2] = rtn(&w.raise.state);
        let (d1, d2) = (
            w.depart.dv_km_s / DV_UNIT_KM_S,
            w.raise.dv_km_s / DV_UNIT_KM_S,
        );
        vec![
            0.0,
            d1.dot(r1),
            d1.dot(t1),
            d1.dot(n1),
            0.0,
            d2.dot(r2),
            d2.dot(n2),
            0.0,
            0.0,
        ]
    }

    /// The leg at `x`, its final arc shot to `shooting`'s tolerance. The raise's along-track
    /// part is not free: it is solved (Newton) so that the spacecraft is `x[7]` km along the
    /// track from the warm leg's final-arc start when that arc begins. Left free, it would
    /// move that point by tens of degrees per m/s over a drift of weeks, and no optimiser's
    /// step could follow.
    fn fly(&self, x: &[f64], shooting: &Shooting) -> Result<Flight, DriftLegError> {
        let w = self.warm;
        let model = self.model;
        let period_s = std::f64::consts::TAU
            * (w.dsm.state.position_km.length().powi(3) / model.mu_km3_s2).sqrt();
        let shifts = [x[0], x[4], x[8]].map(|t| t * TIME_UNIT_S);
        if shifts.iter().any(|t| t.abs() > MAX_SHIFT_REVS * period_s) || x[7].abs() > MAX_OFFSET_KM
        {
            return Err(DriftLegError::TooShort {
                days: self.arrive_day - w.depart.epoch_day,
            });
        }
        let after_earliest_s = (w.depart.epoch_day - self.earliest_depart_day) * DAY_S;
        let t1 = self.earliest_depart_day + (after_earliest_s + x[0] * TIME_UNIT_S).abs() / DAY_S;
        let gap12_s = (w.raise.epoch_day - w.depart.epoch_day) * DAY_S + x[4] * TIME_UNIT_S;
        let tof_s = (self.arrive_day - w.dsm.epoch_day) * DAY_S + x[8] * TIME_UNIT_S;
        let t2 = t1 + gap12_s / DAY_S;
        let drift_s = (self.arrive_day - t2) * DAY_S - tof_s;
        if gap12_s < MIN_GAP_S || tof_s < MIN_GAP_S || drift_s < MIN_GAP_S {
            return Err(DriftLegError::TooShort {
                days: (self.arrive_day - t1).max(0.0),
            });
        }
        let a1 = self.from.state_at(model, t1);
        let [r1, u1, n1] = rtn(&a1);
        let dv1 = (r1 * x[1] + u1 * x[2] + n1 * x[3]) * DV_UNIT_KM_S;
        let s2 = model.propagate(
            &StateVector::new(a1.position_km, a1.velocity_km_s + dv1),
            gap12_s,
        )?;
        let [r2, u2, n2] = rtn(&s2);
        let fixed2 = (r2 * x[5] + n2 * x[6]) * DV_UNIT_KM_S;
        let (dv2, s3) = self.phased_raise(&s2, fixed2, u2, drift_s, x[7])?;
        let arc = shoot_from_guess(model, &s3, &self.b_end, tof_s, self.guess.get(), shooting)?;
        self.guess.set(arc.v_depart_km_s);
        let impulse = |epoch_day: f64, state: StateVector, dv_km_s: DVec3| Impulse {
            epoch_day,
            state,
            dv_km_s,
        };
        let b = self.b_end;
        Ok(Flight {
            depart: impulse(t1, a1, dv1),
            raise: impulse(t2, s2, dv2),
            dsm: impulse(self.arrive_day - tof_s / DAY_S, s3, arc.dv_depart_km_s),
            arrive: impulse(
                self.arrive_day,
                StateVector::new(b.position_km, b.velocity_km_s - arc.dv_arrive_km_s),
                arc.dv_arrive_km_s,
            ),
        })
    }

    /// The raise (`fixed` plus an along-track part on `along`) that puts the spacecraft
    /// `offset_km` along the track from the warm final-arc start after `drift_s`, and the
    /// state there.
    fn phased_raise(
        &self,
        s2: &StateVector,
        fixed: DVec3,
        along: DVec3,
        drift_s: f64,
        offset_km: f64,
    ) -> Result<(DVec3, StateVector), DriftLegError> {
        let mu = self.model.mu_km3_s2;
        let reference = self.warm.dsm.state.position_km;
        let want = offset_km / reference.length();
        let r = s2.position_km.length();
        let v = s2.velocity_km_s.length();
        let n = (mu / r.powi(3)).sqrt();
        // A tangential Δv changes a by 2aΔv/v and the mean motion by −1.5 n Δa/a: the phase
        // after the drift moves by −3 n drift Δv / v.
        let slope = -3.0 * n * drift_s / v;
        let mut t = self.along.get();
        for _ in 0..PHASE_ITERATIONS {
            let dv = fixed + along * t;
            let s3 = self.model.propagate(
                &StateVector::new(s2.position_km, s2.velocity_km_s + dv),
                drift_s,
            )?;
            let h = s3.angular_momentum();
            let miss = wrap_pi(angle_about(reference, s3.position_km, h) - want);
            if miss.abs() < PHASE_TOL_RAD {
                self.along.set(t);
                return Ok((dv, s3));
            }
            t -= miss / slope;
        }
        Err(DriftLegError::NoFinalArc)
    }

    /// One flight of the budget (an error once it is spent, which ends the run): the cost at
    /// `x`, the cheapest point that keeps the perigee rule remembered.
    fn objective(&self, x: &[f64]) -> Result<f64, Error> {
        let k = self.evaluations.get();
        if k >= self.budget {
            return Err(Error::msg("the leg's budget of flights is spent"));
        }
        self.evaluations.set(k + 1);
        let (f, feasible) = self.flown_objective(x);
        if let (true, Ok(p)) = (feasible, <[f64; 9]>::try_from(x))
            && self.best.get().is_none_or(|b| f < b.1)
        {
            self.best.set(Some((p, f)));
        }
        Ok(f)
    }

    /// The Δv at `x`, m/s, plus the perigee penalty, and whether the rule holds there; a leg
    /// that cannot be flown there costs far more than the warm start.
    fn flown_objective(&self, x: &[f64]) -> (f64, bool) {
        let shooting = Shooting {
            tol_km: NLP_SHOOT_TOL_KM,
            max_iterations: 10,
            ..Shooting::default()
        };
        let Ok(f) = self.fly(x, &shooting) else {
            return (10.0 * self.warm.dv_km_s / DV_UNIT_KM_S + 1e3, false);
        };
        let mut penalty = 0.0;
        for b in &f.burns()[..3] {
            if let Err(DriftLegError::LowPerigee { perigee_km, min_km }) =
                check_perigees(self.model.mu_km3_s2, &[b.after()], self.min_perigee_km)
            {
                penalty += (min_km - perigee_km) * PERIGEE_PENALTY_M_S_PER_KM;
            }
        }
        (f.dv_km_s() / DV_UNIT_KM_S + penalty, penalty == 0.0)
    }

    /// The leg at `x` as a [`DriftLeg`], shot to `shooting` and held to the perigee rule.
    fn leg_at(&self, x: &[f64], shooting: &Shooting) -> Result<DriftLeg, DriftLegError> {
        let f = self.fly(x, shooting)?;
        check_perigees(
            self.model.mu_km3_s2,
            &[f.depart.after(), f.raise.after(), f.dsm.after()],
            self.min_perigee_km,
        )?;
        let mu = self.model.mu_km3_s2;
        let osc_a = |s: &StateVector| {
            1.0 / (2.0 / s.position_km.length() - s.velocity_km_s.length_squared() / mu)
        };
        Ok(DriftLeg {
            dv_km_s: f.dv_km_s(),
            final_revs: self.warm.final_revs,
            delta_a_km: osc_a(&f.raise.after()) - osc_a(&f.depart.state),
            depart: f.depart,
            raise: f.raise,
            dsm: f.dsm,
            arrive: f.arrive,
        })
    }

    fn cached_objective(&self, x: &[f64]) -> Result<f64, Error> {
        // Every call counts, cached or not: a line search whose steps shrink to nothing (a
        // direction that is not one of descent) would otherwise never end.
        let k = self.calls.get();
        if k >= CALLS_PER_FLIGHT * self.budget || x.iter().any(|v| !v.is_finite()) {
            return Err(Error::msg("the optimiser's steps went nowhere"));
        }
        self.calls.set(k + 1);
        if let Some((p, f)) = self.last.get()
            && p.as_slice() == x
        {
            return Ok(f);
        }
        let f = self.objective(x)?;
        if let Ok(p) = <[f64; 9]>::try_from(x) {
            self.last.set(Some((p, f)));
        }
        Ok(f)
    }
}

impl CostFunction for &LegNlp<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, Error> {
        self.cached_objective(x)
    }
}

impl Gradient for &LegNlp<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    /// Forward differences: the flight is smooth in every variable, and one-sided steps
    /// halve the flights.
    fn gradient(&self, x: &Self::Param) -> Result<Vec<f64>, Error> {
        let f0 = self.cached_objective(x)?;
        let mut g = vec![0.0; x.len()];
        let mut xi = x.clone();
        for i in 0..x.len() {
            xi[i] = x[i] + FD_STEP;
            g[i] = (self.objective(&xi)? - f0) / FD_STEP;
            xi[i] = x[i];
        }
        Ok(g)
    }
}
