//! Izzo's Lambert solver (D. Izzo, "Revisiting Lambert's problem", Celest. Mech. Dyn. Astron.
//! 121, 2015), one branch at a time.
//!
//! The `lambert_izzo` crate implements the same algorithm, and is this module's test oracle.
//! The searches need what its one entry point cannot give: a single branch (it solves every
//! revolution count up to a budget together), a start from a neighbouring solution's x, a
//! geometry reused across times of flight and revolution counts, and no 5 KB result to copy
//! per call (its bounded multi-revolution arrays), which cost the `paper` leg as much as the
//! solves themselves.
//!
//! Notation follows the paper: λ from the chord and semi-perimeter, the non-dimensional time
//! of flight T = √(2μ/s³)·τ, and Lancaster's variable x (x < 1 ellipse, x > 1 hyperbola), with
//! y = √(1 − λ²(1 − x²)). The time-of-flight expressions and thresholds are the paper's and
//! pykep's: Battin's series within 0.01 of x = 1, Lagrange's within 0.2, Lancaster's beyond.

use std::f64::consts::PI;

use glam::DVec3;

/// Householder iterations stop when x moves by less than this (single revolution).
const TOL_SINGLE: f64 = 1e-5;
/// The same for multi-revolution branches (their T(x) is flatter).
const TOL_MULTI: f64 = 1e-8;
const MAX_ITERATIONS: u32 = 15;
/// Halley iterations for the minimum time of flight of a revolution count.
const T_MIN_TOL: f64 = 1e-13;
const T_MIN_MAX_ITERATIONS: u32 = 12;
const BATTIN_WITHIN: f64 = 0.01;
const LAGRANGE_WITHIN: f64 = 0.2;
const HYPERGEOMETRIC_TOL: f64 = 1e-11;
const HYPERGEOMETRIC_MAX_TERMS: u32 = 1_000;

/// Why a branch has no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BranchError {
    /// Householder's iteration did not converge (or met a zero denominator).
    NoConvergence,
}

/// The part of a Lambert problem that does not depend on the time of flight: positions, their
/// radial and tangential directions, and λ. Inputs must be valid (see `lambert::prepare`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    lambda: f64,
    /// √(2μ/s³): T per second of flight.
    t_per_s: f64,
    gamma: f64,
    rho: f64,
    sigma: f64,
    r1_km: f64,
    r2_km: f64,
    ir1: DVec3,
    ir2: DVec3,
    it1: DVec3,
    it2: DVec3,
}

/// One solution: the arc's velocities and the x it converged to (a start for a neighbour).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Solution {
    pub v1_km_s: DVec3,
    pub v2_km_s: DVec3,
    pub x: f64,
}

impl Geometry {
    /// `long_way`: the transfer angle exceeds π (the arc turns against r₁ × r₂).
    pub fn new(r1: DVec3, r2: DVec3, mu: f64, long_way: bool) -> Self {
        let r1_km = r1.length();
        let r2_km = r2.length();
        let c = (r2 - r1).length();
        let s = 0.5 * (r1_km + r2_km + c);
        let ir1 = r1 / r1_km;
        let ir2 = r2 / r2_km;
        let ih = ir1.cross(ir2).normalize();
        let mut lambda = (1.0 - c / s).max(0.0).sqrt();
        let (it1, it2) = if long_way {
            lambda = -lambda;
            (ir1.cross(ih), ir2.cross(ih))
        } else {
            (ih.cross(ir1), ih.cross(ir2))
        };
        let rho = (r1_km - r2_km) / c;
        Self {
            lambda,
            t_per_s: (2.0 * mu / (s * s * s)).sqrt(),
            gamma: (mu * s / 2.0).sqrt(),
            rho,
            sigma: (1.0 - rho * rho).max(0.0).sqrt(),
            r1_km,
            r2_km,
            ir1,
            ir2,
            it1: it1.normalize(),
            it2: it2.normalize(),
        }
    }

    /// Whether `revs` revolutions fit in `tof_s` (always for 0).
    pub fn fits(&self, tof_s: f64, revs: u32) -> bool {
        revs == 0 || self.feasible(self.t_per_s * tof_s, revs)
    }

    /// The arc of `revs` complete revolutions taking `tof_s`, for a count that
    /// [`Self::fits`]: of the two roots of a count above 0, the longer-period one if
    /// `long_period`. Householder's iteration starts from `start_x` if given (else the paper's
    /// guess).
    pub fn solve(
        &self,
        tof_s: f64,
        revs: u32,
        long_period: bool,
        start_x: Option<f64>,
    ) -> Result<Solution, BranchError> {
        let t = self.t_per_s * tof_s;
        let x0 = start_x.unwrap_or_else(|| self.initial_guess(t, revs, long_period));
        let x = self.householder(t, x0, revs)?;
        let (v1_km_s, v2_km_s) = self.velocities(x);
        Ok(Solution {
            v1_km_s,
            v2_km_s,
            x,
        })
    }

    fn y(&self, x: f64) -> f64 {
        (1.0 - self.lambda * self.lambda * (1.0 - x * x))
            .max(0.0)
            .sqrt()
    }

    /// T(x = 0) for zero revolutions.
    fn t00(&self) -> f64 {
        let l = self.lambda;
        l.acos() + l * (1.0 - l * l).sqrt()
    }

    /// Whether `revs` revolutions fit in T: T ≥ T_min(M), the minimum of T(x) on the branch.
    fn feasible(&self, t: f64, revs: u32) -> bool {
        let m_pi = f64::from(revs) * PI;
        if t < m_pi {
            return false;
        }
        if t >= self.t00() + m_pi {
            return true;
        }
        // Halley's iteration on dT/dx = 0 from x = 0.
        let mut x = 0.0;
        let mut t_min = self.tof(x, revs);
        for _ in 0..T_MIN_MAX_ITERATIONS {
            let (dt, ddt, dddt) = self.derivatives(x, t_min);
            if dt == 0.0 {
                break;
            }
            let next = x - dt * ddt / (ddt * ddt - dt * dddt / 2.0);
            let step = (next - x).abs();
            x = next;
            t_min = self.tof(x, revs);
            if step < T_MIN_TOL {
                break;
            }
        }
        t_min <= t
    }

    /// The paper's starting x (eq. 30 for one revolution, eq. 31 for more).
    fn initial_guess(&self, t: f64, revs: u32, long_period: bool) -> f64 {
        let l = self.lambda;
        if revs == 0 {
            let t00 = self.t00();
            let t1 = 2.0 / 3.0 * (1.0 - l * l * l);
            if t >= t00 {
                (t00 / t).powf(2.0 / 3.0) - 1.0
            } else if t <= t1 {
                2.5 * t1 * (t1 - t) / (t * (1.0 - l.powi(5))) + 1.0
            } else {
                (t00 / t).powf(std::f64::consts::LN_2 / (t00 / t1).ln()) - 1.0
            }
        } else {
            let m_pi = f64::from(revs) * PI;
            // The larger x is the longer period (a = a_min / (1 − x²)).
            let k = if long_period {
                ((8.0 * t) / m_pi).powf(2.0 / 3.0)
            } else {
                ((m_pi + PI) / (8.0 * t)).powf(2.0 / 3.0)
            };
            (k - 1.0) / (k + 1.0)
        }
    }

    fn householder(&self, t: f64, mut x: f64, revs: u32) -> Result<f64, BranchError> {
        let tol = if revs == 0 { TOL_SINGLE } else { TOL_MULTI };
        for _ in 0..MAX_ITERATIONS {
            let tof = self.tof(x, revs);
            let (dt, ddt, dddt) = self.derivatives(x, tof);
            let f = tof - t;
            let dt2 = dt * dt;
            let denominator = dt * (dt2 - f * ddt) + dddt * f * f / 6.0;
            if denominator == 0.0 || !denominator.is_finite() {
                return Err(BranchError::NoConvergence);
            }
            let next = x - f * (dt2 - f * ddt / 2.0) / denominator;
            let step = (next - x).abs();
            x = next;
            if !x.is_finite() {
                return Err(BranchError::NoConvergence);
            }
            if step < tol {
                return Ok(x);
            }
        }
        Err(BranchError::NoConvergence)
    }

    /// T(x) for `revs` revolutions.
    fn tof(&self, x: f64, revs: u32) -> f64 {
        let l = self.lambda;
        let m = f64::from(revs);
        let distance = (x - 1.0).abs();
        if distance > BATTIN_WITHIN && distance < LAGRANGE_WITHIN {
            return self.tof_lagrange(x, revs);
        }
        let e = x * x - 1.0;
        let rho = e.abs();
        let z = (1.0 + l * l * e).sqrt();
        if distance <= BATTIN_WITHIN {
            let eta = z - l * x;
            let s1 = 0.5 * (1.0 - l - x * eta);
            let q = 4.0 / 3.0 * hypergeometric_2f1(s1);
            (eta * eta * eta * q + 4.0 * l * eta) / 2.0 + m * PI / rho.powf(1.5)
        } else {
            let y = rho.sqrt();
            let g = x * z - l * e;
            let d = if e < 0.0 {
                m * PI + g.clamp(-1.0, 1.0).acos()
            } else {
                (y * (z - l * x) + g).ln()
            };
            (x - l * z - d / y) / e
        }
    }

    fn tof_lagrange(&self, x: f64, revs: u32) -> f64 {
        let l = self.lambda;
        let a = 1.0 / (1.0 - x * x);
        if a > 0.0 {
            let alpha = 2.0 * x.acos();
            let beta = (2.0 * (l * l / a).sqrt().asin()).copysign(l);
            a * a.sqrt()
                * ((alpha - alpha.sin()) - (beta - beta.sin()) + 2.0 * PI * f64::from(revs))
                / 2.0
        } else {
            let alpha = 2.0 * x.acosh();
            let beta = (2.0 * (-l * l / a).sqrt().asinh()).copysign(l);
            -a * (-a).sqrt() * ((beta - beta.sinh()) - (alpha - alpha.sinh())) / 2.0
        }
    }

    /// dT/dx, d²T/dx², d³T/dx³ at x, where T(x) = `tof` (the paper's eq. 22).
    fn derivatives(&self, x: f64, tof: f64) -> (f64, f64, f64) {
        let l = self.lambda;
        let l2 = l * l;
        let l3 = l2 * l;
        let one_minus_x2 = 1.0 - x * x;
        let y = self.y(x);
        let y3 = y * y * y;
        let dt = (3.0 * tof * x - 2.0 + 2.0 * l3 * x / y) / one_minus_x2;
        let ddt = (3.0 * tof + 5.0 * x * dt + 2.0 * (1.0 - l2) * l3 / y3) / one_minus_x2;
        let dddt = (7.0 * x * ddt + 8.0 * dt - 6.0 * (1.0 - l2) * l2 * l3 * x / (y3 * y * y))
            / one_minus_x2;
        (dt, ddt, dddt)
    }

    /// The arc's velocities at r₁ and r₂ for a converged x (the paper's Algorithm 1).
    fn velocities(&self, x: f64) -> (DVec3, DVec3) {
        let l = self.lambda;
        let y = self.y(x);
        let (minus, plus) = (l * y - x, l * y + x);
        let vr1 = self.gamma * (minus - self.rho * plus) / self.r1_km;
        let vr2 = -self.gamma * (minus + self.rho * plus) / self.r2_km;
        let vt = self.gamma * self.sigma * (y + l * x);
        (
            vr1 * self.ir1 + (vt / self.r1_km) * self.it1,
            vr2 * self.ir2 + (vt / self.r2_km) * self.it2,
        )
    }
}

/// The hypergeometric ₂F₁(3, 1; 5/2; z) of Battin's series, summed to a term below 1e-11.
fn hypergeometric_2f1(z: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    for j in 0..HYPERGEOMETRIC_MAX_TERMS {
        let j = f64::from(j);
        term *= (3.0 + j) * (1.0 + j) / (2.5 + j) * z / (j + 1.0);
        sum += term;
        if term.abs() < HYPERGEOMETRIC_TOL {
            break;
        }
    }
    sum
}
