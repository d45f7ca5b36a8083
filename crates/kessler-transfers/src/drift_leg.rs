//! Long rendezvous legs in a J2 field that let the nodal drift turn the plane (GTOC9's
//! debris-to-debris transfers): a cheap estimate of their Δv to search with, and the leg
//! itself, flown by the J2 propagator, to fly and check.
//!
//! A leg from A to B, departing after the stay at A and arriving at B at a set epoch, has three
//! impulses:
//! 1. at departure from A, on the line where A's plane meets the drift plane, a burn into a
//!    *drift orbit*: a different semi-major axis and plane, so that J2 turns its node at a
//!    different rate than A's and brings it towards B's;
//! 2. a coast in the drift orbit, its semi-major axis trimmed so that the spacecraft arrives
//!    in step with B (same argument of latitude) at the start of the final arc;
//! 3. a final multi-revolution arc onto B, the Lambert arc shot under J2 ([`crate::j2_leg`]):
//!    a burn at its start (a deep-space manoeuvre) and the rendezvous burn at B.
//!
//! The estimate ([`estimate_transfer`]) is linear in the element differences, as in Shen and
//! Casalino's "Simple ΔV approximation for optimization of debris-to-debris transfers" (JSR 58(2),
//! 2021): the node difference at arrival, the semi-major axis and the inclination differences in
//! velocity units; a first burn changes a and i and with them the node rate; the second burn
//! makes up what the drift left. Here the two burns minimise the sum of their magnitudes (not of
//! their squares), and the eccentricity difference is a fourth, undriftable, component.

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DVec3};
use kessler_orbits::StateVector;
use kessler_orbits::elements::{KeplerElements, angle_about};
use kessler_orbits::j2::{J2Error, J2Model, SecularJ2Orbit};

use crate::j2_leg::{J2Leg, J2LegError, Shooting, best_j2_leg};
use crate::minimise::nelder_mead;
use crate::model::{
    Leg, LegError, ModelParamError, TransferModel, check, finite_non_negative, finite_pos,
};
use crate::track::Track;

const DAY_S: f64 = 86_400.0;

/// What [`estimate_transfer`] found: the Δv and how the first burn is split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftEstimate {
    pub dv_km_s: f64,
    /// The first burn's change of semi-major axis (km), inclination and node (rad).
    pub delta_a_km: f64,
    pub delta_i_rad: f64,
    pub delta_raan_rad: f64,
    /// The two burns' magnitudes: at departure (into the drift orbit) and at arrival, km/s.
    pub departure_km_s: f64,
    pub arrival_km_s: f64,
}

/// The estimated Δv of a leg from `from` (departing at `depart_day`) to `to` (arriving at
/// `arrive_day`), both moving on secular J2 mean elements.
pub fn estimate_transfer(
    model: &J2Model,
    from: &SecularJ2Orbit,
    to: &SecularJ2Orbit,
    depart_day: f64,
    arrive_day: f64,
) -> DriftEstimate {
    let drift_s = ((arrive_day - depart_day) * DAY_S).max(0.0);
    let ea = from.elements_at(model, arrive_day);
    let eb = to.elements_at(model, arrive_day);
    let a = 0.5 * (from.a_km + to.a_km);
    let inc = 0.5 * (from.i_rad + to.i_rad);
    let v = (model.mu_km3_s2 / a).sqrt();
    let rate = 0.5
        * (model.secular_rates(from.a_km, from.e, from.i_rad).0
            + model.secular_rates(to.a_km, to.e, to.i_rad).0);
    let (s, c) = inc.sin_cos();
    // The differences at arrival, in velocity units: node (out of plane), semi-major axis
    // (in plane), inclination (out of plane).
    let target = DVec3::new(
        wrap_pi(eb.raan_rad - ea.raan_rad) * s * v,
        (to.a_km - from.a_km) / (2.0 * a) * v,
        (to.i_rad - from.i_rad) * v,
    );
    // A first burn (x1, y1, z1) changes the node rate by ∂Ω̇/∂a Δa + ∂Ω̇/∂i Δi: over the drift
    // the node moves by −(m y1 + n z1) in the same units.
    let m = 7.0 * rate * s * drift_s;
    let n = if c.abs() > 1e-6 {
        rate * s * s / c * drift_s
    } else {
        0.0
    };
    // What the second burn must supply is target − A u1.
    let a_mat = DMat3::from_cols(DVec3::X, DVec3::new(-m, 1.0, 0.0), DVec3::new(-n, 0.0, 1.0));
    let ecc = 0.5 * v * eccentricity_gap(&ea, &eb);
    // Least sum of magnitudes by reweighted least squares, from the least sum of squares.
    let (mut w1, mut w2) = (1.0, 1.0);
    let mut u1 = DVec3::ZERO;
    let mut e1 = 0.0;
    let ata = a_mat.transpose() * a_mat;
    for _ in 0..30 {
        let lhs = DMat3::from_diagonal(DVec3::splat(w1)) + ata * w2;
        if lhs.determinant().abs() < 1e-300 {
            break;
        }
        u1 = lhs.inverse() * (a_mat.transpose() * target * w2);
        e1 = w2 * ecc / (w1 + w2);
        let n1 = (u1.length_squared() + e1 * e1).sqrt();
        let u2 = target - a_mat * u1;
        let n2 = (u2.length_squared() + (ecc - e1).powi(2)).sqrt();
        w1 = 1.0 / n1.max(1e-9);
        w2 = 1.0 / n2.max(1e-9);
    }
    let u2 = target - a_mat * u1;
    let departure_km_s = (u1.length_squared() + e1 * e1).sqrt();
    let arrival_km_s = (u2.length_squared() + (ecc - e1).powi(2)).sqrt();
    let dv = departure_km_s + arrival_km_s;
    DriftEstimate {
        departure_km_s,
        arrival_km_s,
        dv_km_s: dv,
        delta_a_km: 2.0 * a * u1.y / v,
        delta_i_rad: u1.z / v,
        delta_raan_rad: if s.abs() > 1e-9 { u1.x / (v * s) } else { 0.0 },
    }
}

/// |e_B − e_A| of the eccentricity vectors, each in its own orbit's nodal frame.
fn eccentricity_gap(a: &KeplerElements, b: &KeplerElements) -> f64 {
    let (sa, ca) = a.arg_periapsis_rad.sin_cos();
    let (sb, cb) = b.arg_periapsis_rad.sin_cos();
    let dx = b.eccentricity * cb - a.eccentricity * ca;
    let dy = b.eccentricity * sb - a.eccentricity * sa;
    dx.hypot(dy)
}

pub(crate) fn wrap_pi(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(TAU) - PI;
    if y <= -PI { y + TAU } else { y }
}

/// One impulse of a leg: where and when, and the velocity change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impulse {
    pub epoch_day: f64,
    /// The spacecraft's state just before the impulse.
    pub state: StateVector,
    pub dv_km_s: DVec3,
}

impl Impulse {
    /// The spacecraft's state just after the impulse.
    pub fn after(&self) -> StateVector {
        StateVector::new(
            self.state.position_km,
            self.state.velocity_km_s + self.dv_km_s,
        )
    }
}

/// A flown leg: departure burn, two deep-space manoeuvres, rendezvous burn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftLeg {
    pub depart: Impulse,
    /// Half a revolution after departure: the end of the change of semi-major axis.
    pub raise: Impulse,
    /// The start of the final arc.
    pub dsm: Impulse,
    pub arrive: Impulse,
    pub dv_km_s: f64,
    /// The final arc's complete revolutions.
    pub final_revs: u32,
    /// The drift orbit's semi-major axis change from A's osculating one, km, after phasing.
    pub delta_a_km: f64,
}

/// How a leg is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftLegOptions {
    /// Complete revolutions of the final arc.
    pub final_revs: u32,
    /// Nelder–Mead evaluations of the flown leg spent on the drift orbit.
    pub polish_evaluations: usize,
    /// Flights of the leg spent optimising every impulse afterwards
    /// ([`crate::impulse_nlp::optimised_drift_leg`]); 0: none.
    pub impulse_evaluations: usize,
    /// The least osculating perigee radius after any impulse, km (GTOC9: 6600).
    pub min_perigee_km: f64,
    pub shooting: Shooting,
}

impl Default for DriftLegOptions {
    fn default() -> Self {
        Self {
            final_revs: 1,
            polish_evaluations: 60,
            impulse_evaluations: 0,
            min_perigee_km: 0.0,
            shooting: Shooting::default(),
        }
    }
}

/// Why a leg could not be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriftLegError {
    #[error("the leg is too short: {days:.3} days leave no time for a drift and a final arc")]
    TooShort { days: f64 },
    #[error(transparent)]
    Propagation(#[from] J2Error),
    #[error(transparent)]
    FinalArc(#[from] J2LegError),
    #[error("no branch of the final arc converged")]
    NoFinalArc,
    #[error("the flown leg costs {dv_km_s:.3} km/s, more than the {max_km_s} km/s accepted")]
    TooDear { dv_km_s: f64, max_km_s: f64 },
    #[error("after an impulse the perigee radius is {perigee_km:.3} km, below {min_km} km")]
    LowPerigee { perigee_km: f64, min_km: f64 },
    #[error("the drift orbit is not an ellipse (Δa = {delta_a_km} km)")]
    BadDriftOrbit { delta_a_km: f64 },
}

/// Where a target is: its state at any day, and the mean elements the estimate uses.
pub trait Target {
    fn state_at(&self, model: &J2Model, day: f64) -> StateVector;
    fn mean_orbit(&self) -> &SecularJ2Orbit;
}

impl Target for SecularJ2Orbit {
    fn state_at(&self, model: &J2Model, day: f64) -> StateVector {
        SecularJ2Orbit::state_at(self, model, day)
    }
    fn mean_orbit(&self) -> &SecularJ2Orbit {
        self
    }
}

/// The leg from `from` (free to leave from `earliest_depart_day`) to `to` at `arrive_day`:
/// the estimate's drift orbit, then a Nelder–Mead polish of its a, i and node on the flown Δv.
pub fn drift_leg(
    model: &J2Model,
    from: &dyn Target,
    to: &dyn Target,
    earliest_depart_day: f64,
    arrive_day: f64,
    options: &DriftLegOptions,
) -> Result<DriftLeg, DriftLegError> {
    let est = estimate_transfer(
        model,
        from.mean_orbit(),
        to.mean_orbit(),
        earliest_depart_day,
        arrive_day,
    );
    // The drift orbit's a, i and Ω from the estimate, and no shaping of e at first.
    let start = [
        est.delta_a_km,
        est.delta_i_rad,
        est.delta_raan_rad,
        0.0,
        0.0,
    ];
    let fly_at = |p: &[f64; 5]| {
        fly(
            model,
            from,
            to,
            earliest_depart_day,
            arrive_day,
            *p,
            options,
        )
    };
    let mut best = fly_at(&start);
    if options.polish_evaluations > 0 {
        let cost = |p: &[f64; 5]| match fly_at(p) {
            Ok(leg) => leg.dv_km_s,
            Err(_) => f64::INFINITY,
        };
        let scale = [2.0, 5e-4, 5e-4, E_SHAPE_STEP_KM_S, E_SHAPE_STEP_KM_S];
        let (p, f) = nelder_mead(cost, start, scale, options.polish_evaluations);
        if f.is_finite() && best.as_ref().map_or(true, |b| f < b.dv_km_s) {
            best = fly_at(&p);
        }
    }
    best
}

/// The first simplex's step of the departure burn's shaping of e, km/s (measured on 40
/// pairs: 3–30 m/s all do about as well; docs/gtoc9/README.md).
const E_SHAPE_STEP_KM_S: f64 = 0.01;

/// The leg with drift-orbit parameters (Δa km, Δi rad, ΔΩ rad) relative to A's osculating
/// orbit at `earliest_depart_day`, and the departure burn's shaping of e: a tangential excess
/// (the raise takes it back out of a, so it moves e along the departure point's radius) and
/// a radial part (moving e across it), km/s. The final arc has to remove what the drift orbit
/// leaves of the eccentricity vectors' difference, at burns placed for the plane, not for e:
/// the departure is the cheaper place to change it.
pub fn fly(
    model: &J2Model,
    from: &dyn Target,
    to: &dyn Target,
    earliest_depart_day: f64,
    arrive_day: f64,
    params: [f64; 5],
    options: &DriftLegOptions,
) -> Result<DriftLeg, DriftLegError> {
    let delta_a_km = params[0];
    let mu = model.mu_km3_s2;
    let b_mean = to.mean_orbit();
    let period_b_s = TAU * (b_mean.a_km.powi(3) / mu).sqrt();
    let total_s = (arrive_day - earliest_depart_day) * DAY_S;
    if total_s < (options.final_revs as f64 + 3.0) * period_b_s {
        return Err(DriftLegError::TooShort {
            days: total_s / DAY_S,
        });
    }
    let dep = departure(model, from, earliest_depart_day, &params);
    let b_end = to.state_at(model, arrive_day);
    let drift = Drift {
        model,
        dep: &dep,
        b_end: &b_end,
        b_a_km: b_mean.a_km,
        arrive_day,
        total_s,
        final_revs: options.final_revs,
    };
    let (v_new, mid, v_mid, end, final_s, da) = drift.phase(delta_a_km, period_b_s)?;
    let dsm_day = arrive_day - final_s / DAY_S;
    let leg: J2Leg = best_j2_leg(
        model,
        &end,
        &b_end,
        final_s,
        options.final_revs + 1,
        &options.shooting,
    )?
    .ok_or(DriftLegError::NoFinalArc)?;
    let s = dep.state;
    check_perigees(
        mu,
        &[
            StateVector::new(s.position_km, v_new),
            StateVector::new(mid.position_km, v_mid),
            StateVector::new(end.position_km, leg.v_depart_km_s),
        ],
        options.min_perigee_km,
    )?;
    let dv1 = v_new - s.velocity_km_s;
    let dv_mid = v_mid - mid.velocity_km_s;
    let impulse = |epoch_day: f64, state: StateVector, dv_km_s: DVec3| Impulse {
        epoch_day,
        state,
        dv_km_s,
    };
    Ok(DriftLeg {
        depart: impulse(dep.day, s, dv1),
        raise: impulse(dep.mid_day, mid, dv_mid),
        dsm: impulse(dsm_day, end, leg.dv_depart_km_s),
        arrive: impulse(
            arrive_day,
            StateVector::new(b_end.position_km, b_end.velocity_km_s - leg.dv_arrive_km_s),
            leg.dv_arrive_km_s,
        ),
        dv_km_s: dv1.length() + dv_mid.length() + leg.dv_km_s,
        final_revs: leg.revs,
        delta_a_km: da,
    })
}

/// Where and how a leg leaves A: on the line where A's plane meets the drift plane.
struct Departure {
    day: f64,
    /// A's state there.
    state: StateVector,
    /// A's velocity turned into the drift plane.
    v_turned: DVec3,
    /// A's osculating semi-major axis there, km.
    a_osc: f64,
    /// Half a revolution, s: the second burn's delay.
    half_s: f64,
    mid_day: f64,
    /// The departure burn's tangential excess and radial part, km/s (its shaping of e).
    e_shape_km_s: (f64, f64),
}

/// The departure of a leg with `params` (see [`fly`]).
fn departure(
    model: &J2Model,
    from: &dyn Target,
    earliest_depart_day: f64,
    params: &[f64; 5],
) -> Departure {
    let [_, delta_i_rad, delta_raan_rad, along_km_s, radial_km_s] = *params;
    let mu = model.mu_km3_s2;
    // The drift plane, from A's plane at the earliest departure.
    let s0 = from.state_at(model, earliest_depart_day);
    let h_a = s0.angular_momentum().normalize();
    let inc = h_a.z.clamp(-1.0, 1.0).acos() + delta_i_rad;
    let raan = h_a.x.atan2(-h_a.y) + delta_raan_rad;
    let h_d = DVec3::new(raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos());
    // Leave where the two planes meet, so that one burn turns the plane.
    let axis = h_a.cross(h_d);
    let mut depart_day = earliest_depart_day;
    if axis.length() > 1e-10 {
        let k = axis.normalize();
        for _ in 0..3 {
            let s = from.state_at(model, depart_day);
            let h = s.angular_momentum();
            let r = s.position_km;
            let phi = angle_about(k, r, h);
            let ahead = PI - phi.rem_euclid(PI);
            let ahead = if ahead >= PI - 1e-12 { 0.0 } else { ahead };
            let rate = h.length() / r.length_squared();
            depart_day += ahead / rate / DAY_S;
        }
    }
    let s = from.state_at(model, depart_day);
    let r_hat = s.position_km.normalize();
    let h_now = s.angular_momentum().normalize();
    let theta = h_now.cross(h_d).dot(r_hat).atan2(h_now.dot(h_d));
    let v_turned = DMat3::from_axis_angle(r_hat, theta) * s.velocity_km_s;
    let r = s.position_km.length();
    let a_osc = 1.0 / (2.0 / r - s.velocity_km_s.length_squared() / mu);
    // Two burns half a revolution apart change a without making the orbit eccentric (a
    // Hohmann transfer): the first turns the plane and starts the change, the second ends it.
    let half_s = PI * (a_osc.powi(3) / mu).sqrt();
    Departure {
        day: depart_day,
        state: s,
        v_turned,
        a_osc,
        half_s,
        mid_day: depart_day + half_s / DAY_S,
        e_shape_km_s: (along_km_s, radial_km_s),
    }
}

/// The velocity at `pos` along `vel` of an orbit of semi-major axis `a_new`.
fn with_a(mu: f64, a_osc: f64, pos: DVec3, vel: DVec3, a_new: f64) -> Result<DVec3, DriftLegError> {
    let rn = pos.length();
    let v2 = mu * (2.0 / rn - 1.0 / a_new);
    if !(a_new > 0.0 && v2 > 0.0) {
        return Err(DriftLegError::BadDriftOrbit {
            delta_a_km: a_new - a_osc,
        });
    }
    Ok(vel * (v2.sqrt() / vel.length()))
}

/// The drift from the departure to the start of the final arc.
struct Drift<'a> {
    model: &'a J2Model,
    dep: &'a Departure,
    /// B at arrival.
    b_end: &'a StateVector,
    b_a_km: f64,
    arrive_day: f64,
    total_s: f64,
    final_revs: u32,
}

/// The drift's burns and states: the first burn's velocity, the raise's state and velocity,
/// the state at the final arc's start, the final arc's duration and the drift's Δa.
type Phased = (DVec3, StateVector, DVec3, StateVector, f64, f64);

impl Drift<'_> {
    /// The final arc starts where the drift plane meets B's, so that its first burn turns the
    /// plane, and flies (revs + ψ/2π) of a transfer orbit to B: ψ near 180° makes it a
    /// Hohmann-like change of a and e. The drift's a is trimmed until the spacecraft is on
    /// that line when the arc must start.
    fn phase(&self, delta_a_km: f64, period_b_s: f64) -> Result<Phased, DriftLegError> {
        let (model, dep) = (self.model, self.dep);
        let mu = model.mu_km3_s2;
        let (s, a_osc) = (&dep.state, dep.a_osc);
        let h_b = self.b_end.angular_momentum().normalize();
        let mut da = delta_a_km;
        let mut final_s = (self.final_revs as f64 + 0.5) * period_b_s;
        let mut flown = None;
        for _ in 0..8 {
            let v_new = with_a(mu, a_osc, s.position_km, dep.v_turned, a_osc + 0.5 * da)?;
            let (along, radial) = dep.e_shape_km_s;
            let v_new = v_new + v_new.normalize() * along + s.position_km.normalize() * radial;
            let mid = model.propagate(&StateVector::new(s.position_km, v_new), dep.half_s)?;
            let v_mid = with_a(mu, a_osc, mid.position_km, mid.velocity_km_s, a_osc + da)?;
            let drift_s = (self.arrive_day - dep.mid_day) * DAY_S - final_s;
            if drift_s <= 0.0 {
                return Err(DriftLegError::TooShort {
                    days: self.total_s / DAY_S,
                });
            }
            let end = model.propagate(&StateVector::new(mid.position_km, v_mid), drift_s)?;
            let h_s = end.angular_momentum().normalize();
            let k = self.arc_line(&end, h_s, h_b);
            let psi = angle_about(k, self.b_end.position_km, h_b);
            let a_t = 0.5 * (a_osc + da + self.b_a_km);
            let n_t = (mu / a_t.powi(3)).sqrt();
            let want_s = (TAU * self.final_revs as f64 + psi) / n_t;
            let miss = wrap_pi(angle_about(k, end.position_km, h_s));
            flown = Some((v_new, mid, v_mid, end, final_s));
            let a_new = a_osc + da;
            let n = (mu / a_new.powi(3)).sqrt();
            if miss.abs() < 2e-4 && (want_s - final_s).abs() < 30.0 {
                break;
            }
            // Reaching the line `miss` late means the drift should be shorter or faster.
            da += (miss - n * (want_s - final_s)) * a_new / (1.5 * n * drift_s);
            final_s = want_s;
        }
        let Some((v_new, mid, v_mid, end, final_s)) = flown else {
            return Err(DriftLegError::NoFinalArc);
        };
        Ok((v_new, mid, v_mid, end, final_s, da))
    }

    /// The line where the drift plane (normal `h_s`) meets B's (`h_b`): of its two ends, the
    /// one that puts B (at arrival) nearest 180° further on, but not within a few degrees of
    /// it, where the arc's plane is undefined.
    fn arc_line(&self, end: &StateVector, h_s: DVec3, h_b: DVec3) -> DVec3 {
        let line = h_s.cross(h_b);
        let k = if line.length() > 1e-9 {
            line.normalize()
        } else {
            end.position_km.normalize()
        };
        let psi_of = |k: DVec3| angle_about(k, self.b_end.position_km, h_b);
        let score = |psi: f64| {
            let off = (psi - PI).abs();
            if off < 0.1 { 0.2 - off } else { off }
        };
        if score(psi_of(k)) <= score(psi_of(-k)) {
            k
        } else {
            -k
        }
    }
}

/// Every state after an impulse keeps its perigee at or above `min_km`.
pub(crate) fn check_perigees(
    mu: f64,
    after: &[StateVector],
    min_km: f64,
) -> Result<(), DriftLegError> {
    for s in after {
        let perigee_km = match KeplerElements::from_state(s, mu) {
            Ok(e) if e.eccentricity < 1.0 => e.semi_major_axis_km * (1.0 - e.eccentricity),
            _ => 0.0,
        };
        if perigee_km < min_km {
            return Err(DriftLegError::LowPerigee { perigee_km, min_km });
        }
    }
    Ok(())
}

/// The transfer model of a fleet problem (GTOC9's long legs, this module): a leg's
/// epochs are decisions of the plan, not consequences of a ready time, and its cost is the
/// mission's launch mass, so the fleet planners choose legs and epochs together and fly them
/// with [`drift_leg`]. Asked for a leg by ready time it says so
/// ([`LegError::ChosenWithEpochs`]); its other figures are the fleet rules'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftModel {
    /// The most time from one rendezvous to the next, s (GTOC9's ΔtR).
    pub max_leg_s: f64,
    /// The least time at each target, s (GTOC9's t_w).
    pub stay_s: f64,
}

impl TransferModel for DriftModel {
    fn name(&self) -> &'static str {
        "drift"
    }
    fn leg(
        &self,
        _chaser: &dyn Track,
        _target: &dyn Track,
        _ready_s: f64,
    ) -> Result<Leg, LegError> {
        Err(LegError::ChosenWithEpochs { model: self.name() })
    }
    fn max_leg_duration_s(&self) -> f64 {
        self.max_leg_s
    }
    fn service_time_s(&self) -> f64 {
        self.stay_s
    }
    fn validate(&self) -> Result<(), ModelParamError> {
        check(
            "drift",
            "max_leg_s",
            self.max_leg_s,
            finite_pos(self.max_leg_s),
            "must be a finite number > 0",
        )?;
        check(
            "drift",
            "stay_s",
            self.stay_s,
            finite_non_negative(self.stay_s),
            "must be a finite number ≥ 0",
        )
    }
}
