//! A two-impulse rendezvous under Kepler plus J2 (GTOC9's dynamics): each multi-revolution
//! Lambert arc is the first guess, then Newton's method on the departure velocity (the
//! Jacobian by finite differences of the J2 propagator) moves the arrival onto the target.
//! The second impulse then matches the target's velocity exactly.

use glam::{DMat3, DVec3};
use kessler_orbits::StateVector;
use kessler_orbits::j2::{J2Error, J2Model};

use crate::lambert::{Branch, LambertSolveError, solve_lambert_each};

/// How the shooting is run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shooting {
    /// Arrival within this of the target's position, km (GTOC9 accepts 100 m).
    pub tol_km: f64,
    pub max_iterations: u32,
    /// Finite-difference step of the departure velocity, km/s.
    pub fd_step_km_s: f64,
}

impl Default for Shooting {
    fn default() -> Self {
        Self {
            tol_km: 1e-3,
            max_iterations: 25,
            fd_step_km_s: 1e-7,
        }
    }
}

/// One corrected leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct J2Leg {
    pub revs: u32,
    pub branch: Branch,
    /// The velocity just after the first impulse, km/s.
    pub v_depart_km_s: DVec3,
    pub dv_depart_km_s: DVec3,
    pub dv_arrive_km_s: DVec3,
    pub dv_km_s: f64,
    /// The Lambert (two-body) arc's Δv it started from, km/s.
    pub lambert_dv_km_s: f64,
    /// Distance from the target at arrival after the last iteration, km.
    pub miss_km: f64,
    pub iterations: u32,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum J2LegError {
    #[error(transparent)]
    Lambert(#[from] LambertSolveError),
    #[error(transparent)]
    Propagation(#[from] J2Error),
    #[error(
        "the shooting did not converge: {miss_km} km from the target after {iterations} iterations"
    )]
    NoConvergence { miss_km: f64, iterations: u32 },
    #[error("the shooting's Jacobian is singular")]
    Singular,
}

/// Every Lambert branch of up to `max_revs` revolutions from `from` to `to` in `tof_s`,
/// each corrected under `model` (an `Err` where it could not be).
pub fn j2_legs(
    model: &J2Model,
    from: &StateVector,
    to: &StateVector,
    tof_s: f64,
    max_revs: u32,
    shooting: &Shooting,
) -> Result<Vec<Result<J2Leg, J2LegError>>, J2LegError> {
    let direction = from.angular_momentum();
    let arcs = solve_lambert_each(
        from.position_km,
        to.position_km,
        tof_s,
        model.mu_km3_s2,
        direction,
        max_revs,
    )?;
    Ok(arcs
        .into_iter()
        .map(|arc| {
            let arc = arc?;
            let lambert_dv = (arc.v1_km_s - from.velocity_km_s).length()
                + (to.velocity_km_s - arc.v2_km_s).length();
            let shot = shoot_from_guess(model, from, to, tof_s, arc.v1_km_s, shooting)?;
            let (dv1, dv2) = (shot.dv_depart_km_s, shot.dv_arrive_km_s);
            Ok(J2Leg {
                revs: arc.revs,
                branch: arc.branch,
                v_depart_km_s: shot.v_depart_km_s,
                dv_depart_km_s: dv1,
                dv_arrive_km_s: dv2,
                dv_km_s: dv1.length() + dv2.length(),
                lambert_dv_km_s: lambert_dv,
                miss_km: shot.miss_km,
                iterations: shot.iterations,
            })
        })
        .collect())
}

/// The least-Δv corrected leg, if any branch converged.
pub fn best_j2_leg(
    model: &J2Model,
    from: &StateVector,
    to: &StateVector,
    tof_s: f64,
    max_revs: u32,
    shooting: &Shooting,
) -> Result<Option<J2Leg>, J2LegError> {
    Ok(j2_legs(model, from, to, tof_s, max_revs, shooting)?
        .into_iter()
        .flatten()
        .min_by(|a, b| a.dv_km_s.total_cmp(&b.dv_km_s)))
}

/// An arc shot from a guess: the velocity after its first impulse and its two impulses, km/s,
/// and how the shooting ended (its miss of the target, km, and its iterations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShotArc {
    pub v_depart_km_s: DVec3,
    pub dv_depart_km_s: DVec3,
    pub dv_arrive_km_s: DVec3,
    pub miss_km: f64,
    pub iterations: u32,
}

/// The arc from `from` to `to` in `tof_s` shot from a guessed departure velocity (a nearby
/// arc's): the continuation an optimiser of the arc's ends needs, where a fresh Lambert guess
/// could jump to another branch.
pub fn shoot_from_guess(
    model: &J2Model,
    from: &StateVector,
    to: &StateVector,
    tof_s: f64,
    guess_km_s: DVec3,
    shooting: &Shooting,
) -> Result<ShotArc, J2LegError> {
    let (v, miss_km, iterations) = shoot(model, from, to, tof_s, guess_km_s, shooting)?;
    let end = model.propagate(&StateVector::new(from.position_km, v), tof_s)?;
    Ok(ShotArc {
        v_depart_km_s: v,
        dv_depart_km_s: v - from.velocity_km_s,
        dv_arrive_km_s: to.velocity_km_s - end.velocity_km_s,
        miss_km,
        iterations,
    })
}

/// Newton on the departure velocity: (velocity, miss, iterations).
fn shoot(
    model: &J2Model,
    from: &StateVector,
    to: &StateVector,
    tof_s: f64,
    guess: DVec3,
    s: &Shooting,
) -> Result<(DVec3, f64, u32), J2LegError> {
    let arrive = |v: DVec3| -> Result<DVec3, J2Error> {
        Ok(model
            .propagate(&StateVector::new(from.position_km, v), tof_s)?
            .position_km)
    };
    let mut v = guess;
    let mut miss = DVec3::ZERO;
    for k in 0..=s.max_iterations {
        let r = arrive(v)?;
        miss = r - to.position_km;
        if miss.length() < s.tol_km {
            return Ok((v, miss.length(), k));
        }
        if k == s.max_iterations {
            break;
        }
        let h = s.fd_step_km_s;
        let cols = [DVec3::X, DVec3::Y, DVec3::Z].map(|e| arrive(v + e * h).map(|ri| (ri - r) / h));
        let [c0, c1, c2] = cols;
        let jac = DMat3::from_cols(c0?, c1?, c2?);
        if jac.determinant().abs() < 1e-30 {
            return Err(J2LegError::Singular);
        }
        v -= jac.inverse() * miss;
    }
    Err(J2LegError::NoConvergence {
        miss_km: miss.length(),
        iterations: s.max_iterations,
    })
}
