//! Two-body (Keplerian) propagation with universal variables.
//!
//! The chaser in its parking orbit follows two-body motion (SPEC §2), and Lambert arcs are
//! checked by propagating their departure state; both need one propagator that works for
//! every conic. The universal-variable formulation (Vallado, *Fundamentals of Astrodynamics and
//! Applications*, Algorithm 8 "KEPLER", with Stumpff functions c2/c3) covers ellipses,
//! parabolas and hyperbolas with one equation, so there is no case split that can disagree at
//! e ≈ 1.
//!
//! Departures from the textbook algorithm, all for robustness:
//! - negative `dt` is handled by time reversal (propagate (r, −v) forward by |dt| and negate the
//!   final velocity), so the root finder only ever solves for a positive root;
//! - elliptic `dt` is reduced modulo the period, which bounds the root and keeps long
//!   propagations accurate;
//! - Newton's method on the universal Kepler equation is safeguarded by a bracket (the time of
//!   flight is strictly increasing in χ because dt/dχ = r/√μ > 0), falling back to bisection
//!   whenever a Newton step leaves it, so it cannot diverge;
//! - the Stumpff functions use series near ψ = 0 and cancellation-free closed forms elsewhere;
//! - every result is checked to be finite: a state that overflows (a hyperbola propagated for
//!   an absurd time) or hits the centre is an error, never NaN.

use std::f64::consts::TAU;

use glam::DVec3;

use crate::state::StateVector;

/// Why a state could not be propagated.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PropagateError {
    /// A position, velocity, `dt` or `mu` component is NaN or infinite.
    #[error("non-finite input: {what}")]
    NonFiniteInput { what: &'static str },
    /// The gravitational parameter must be strictly positive.
    #[error("gravitational parameter must be positive, got {mu_km3_s2} km^3/s^2")]
    NonPositiveMu { mu_km3_s2: f64 },
    /// The position is the attracting centre; the motion is undefined.
    #[error("position is at the centre of attraction (|r| = 0)")]
    ZeroRadius,
    /// The universal Kepler equation did not converge.
    #[error(
        "universal Kepler equation did not converge after {iterations} iterations (dt = {dt_s} s)"
    )]
    NoConvergence { iterations: u32, dt_s: f64 },
    /// The propagated state overflowed or passed through the centre (rectilinear impact).
    #[error(
        "propagated state is not finite (dt = {dt_s} s): overflow or collision with the centre"
    )]
    NonFiniteResult { dt_s: f64 },
}

/// Newton/bisection iteration cap. Bisection alone halves a bracket of at most ~2^1024 down to
/// the tolerance in well under 200 steps; safeguarded Newton normally needs fewer than 10.
const MAX_ITERATIONS: u32 = 200;

/// Relative tolerance on χ, in units of max(|χ|, √|r0|). A χ error δ is a time error
/// δ·r/√μ, so this is ~1e-14 of the orbit's natural time scale: at the round-off floor.
const CHI_RELATIVE_TOL: f64 = 1e-14;

/// |ψ| below which the Stumpff functions use their Taylor series (the closed forms lose
/// relative precision to cancellation as ψ → 0; the series converges fast for |ψ| ≤ 1).
const STUMPFF_SERIES_LIMIT: f64 = 1.0;

/// Stumpff functions c2(ψ) = (1 − cos√ψ)/ψ and c3(ψ) = (√ψ − sin√ψ)/√ψ³ (and their hyperbolic
/// continuations for ψ < 0), accurate to round-off for every ψ.
pub fn stumpff_c2_c3(psi: f64) -> (f64, f64) {
    if psi.abs() < STUMPFF_SERIES_LIMIT {
        // c2 = Σ (−ψ)^k/(2k+2)!, c3 = Σ (−ψ)^k/(2k+3)!; 14 terms reach 1e-25 at |ψ| = 1.
        let mut term2 = 0.5;
        let mut term3 = 1.0 / 6.0;
        let mut c2 = term2;
        let mut c3 = term3;
        for k in 1..14 {
            let kf = f64::from(k);
            term2 *= -psi / ((2.0 * kf + 1.0) * (2.0 * kf + 2.0));
            term3 *= -psi / ((2.0 * kf + 2.0) * (2.0 * kf + 3.0));
            c2 += term2;
            c3 += term3;
        }
        (c2, c3)
    } else if psi > 0.0 {
        let s = psi.sqrt();
        let half_sin = (0.5 * s).sin();
        // 1 − cos s = 2 sin²(s/2) avoids cancellation.
        (2.0 * half_sin * half_sin / psi, (s - s.sin()) / (psi * s))
    } else {
        let s = (-psi).sqrt();
        let half_sinh = (0.5 * s).sinh();
        (
            2.0 * half_sinh * half_sinh / (-psi),
            (s.sinh() - s) / (-psi * s),
        )
    }
}

/// Propagates `state` by `dt_s` seconds (negative = backwards) under two-body gravity with
/// gravitational parameter `mu_km3_s2` (km³/s²). Works for elliptic, parabolic, hyperbolic and
/// rectilinear (radial) motion.
///
/// # Errors
/// [`PropagateError`]: non-finite input, `mu <= 0`, zero radius, no convergence, or a result
/// that is not finite. The returned state is always finite.
pub fn propagate_two_body(
    state: &StateVector,
    dt_s: f64,
    mu_km3_s2: f64,
) -> Result<StateVector, PropagateError> {
    if !state.position_km.is_finite() {
        return Err(PropagateError::NonFiniteInput { what: "position" });
    }
    if !state.velocity_km_s.is_finite() {
        return Err(PropagateError::NonFiniteInput { what: "velocity" });
    }
    if !dt_s.is_finite() {
        return Err(PropagateError::NonFiniteInput { what: "dt" });
    }
    if !mu_km3_s2.is_finite() {
        return Err(PropagateError::NonFiniteInput { what: "mu" });
    }
    if mu_km3_s2 <= 0.0 {
        return Err(PropagateError::NonPositiveMu { mu_km3_s2 });
    }
    if state.position_km.length() == 0.0 {
        return Err(PropagateError::ZeroRadius);
    }
    if dt_s == 0.0 {
        return Ok(*state);
    }
    let out = if dt_s > 0.0 {
        propagate_forward(state.position_km, state.velocity_km_s, dt_s, mu_km3_s2)?
    } else {
        // Two-body motion is time-reversible: the past of (r, v) is the future of (r, −v) with
        // the velocity reversed.
        let s = propagate_forward(state.position_km, -state.velocity_km_s, -dt_s, mu_km3_s2)?;
        StateVector {
            position_km: s.position_km,
            velocity_km_s: -s.velocity_km_s,
        }
    };
    if out.is_finite() {
        Ok(out)
    } else {
        Err(PropagateError::NonFiniteResult { dt_s })
    }
}

/// Core of [`propagate_two_body`] for `dt_s > 0` (inputs already validated).
fn propagate_forward(
    r0_vec: DVec3,
    v0_vec: DVec3,
    dt_s: f64,
    mu: f64,
) -> Result<StateVector, PropagateError> {
    let sqrt_mu = mu.sqrt();
    let r0 = r0_vec.length();
    let v0_sq = v0_vec.length_squared();
    let sigma0 = r0_vec.dot(v0_vec) / sqrt_mu;
    // α = 1/a: positive for ellipses, zero for parabolas, negative for hyperbolas.
    let alpha = 2.0 / r0 - v0_sq / mu;

    // Elliptic motion is periodic: reducing dt keeps χ bounded and the iteration well scaled.
    let mut dt = dt_s;
    let mut chi_hi = f64::INFINITY;
    if alpha > 0.0 {
        let a = 1.0 / alpha;
        let period = TAU * (a * a * a / mu).sqrt();
        if period.is_finite() && dt >= period {
            dt %= period;
        }
        // ΔE = ΔM + e(sin E − sin E0) ≤ 2π + 2 for dt ≤ one period, and χ = √a·ΔE.
        chi_hi = (TAU + 2.0) * a.sqrt();
    }
    if dt == 0.0 {
        return Ok(StateVector {
            position_km: r0_vec,
            velocity_km_s: v0_vec,
        });
    }

    let kepler = UniversalKepler { r0, sigma0, alpha };
    let guess = initial_guess(r0_vec, v0_vec, r0, alpha, dt, mu);
    let chi = kepler.solve(sqrt_mu * dt, guess, chi_hi, dt_s)?;

    let (_, r, c2, c3) = kepler.eval(chi);
    let chi2 = chi * chi;
    let psi = chi2 * alpha;
    let f = 1.0 - chi2 / r0 * c2;
    let g = dt - chi2 * chi / sqrt_mu * c3;
    let g_dot = 1.0 - chi2 / r * c2;
    let f_dot = sqrt_mu / (r * r0) * chi * (psi * c3 - 1.0);
    Ok(StateVector {
        position_km: f * r0_vec + g * v0_vec,
        velocity_km_s: f_dot * r0_vec + g_dot * v0_vec,
    })
}

/// The universal Kepler equation of one initial state: |r0|, σ0 = r0·v0/√μ and α = 1/a.
struct UniversalKepler {
    r0: f64,
    sigma0: f64,
    alpha: f64,
}

impl UniversalKepler {
    /// √μ·t(χ), r(χ) = d(√μ·t)/dχ and the Stumpff functions c2, c3 at ψ = χ²α.
    fn eval(&self, chi: f64) -> (f64, f64, f64, f64) {
        let (r0, sigma0, alpha) = (self.r0, self.sigma0, self.alpha);
        let chi2 = chi * chi;
        let psi = chi2 * alpha;
        let (c2, c3) = stumpff_c2_c3(psi);
        let t = chi2 * chi * c3 + sigma0 * chi2 * c2 + r0 * chi * (1.0 - psi * c3);
        let r = chi2 * c2 + sigma0 * chi * (1.0 - psi * c3) + r0 * (1.0 - psi * c2);
        (t, r, c2, c3)
    }

    /// The χ with √μ·t(χ) = `target`, by Newton's method kept inside a bracket [0, `chi_hi`]
    /// (found by doubling when `chi_hi` is infinite); `dt_s` is for the errors only.
    fn solve(
        &self,
        target: f64,
        guess: f64,
        chi_hi: f64,
        dt_s: f64,
    ) -> Result<f64, PropagateError> {
        let scale = self.r0.sqrt();
        let (mut lo, mut hi) = if chi_hi.is_finite() {
            (0.0_f64, chi_hi)
        } else {
            self.open_orbit_bracket(target, guess, dt_s)?
        };
        let mut chi = guess;
        if !(chi.is_finite() && chi > lo && chi < hi) {
            chi = 0.5 * (lo + hi);
        }
        for _ in 0..MAX_ITERATIONS {
            let (t, r, _, _) = self.eval(chi);
            let residual = target - t;
            if residual == 0.0 {
                return Ok(chi);
            }
            if residual > 0.0 {
                lo = chi;
            } else {
                hi = chi;
            }
            let newton = chi + residual / r;
            let next = if newton.is_finite() && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - chi).abs();
            chi = next;
            let tol = CHI_RELATIVE_TOL * chi.abs().max(scale);
            if step <= tol || hi - lo <= tol {
                return Ok(chi);
            }
        }
        Err(PropagateError::NoConvergence {
            iterations: MAX_ITERATIONS,
            dt_s,
        })
    }

    /// A bracket [lo, hi] of the root for an open orbit, by doubling from the guess (t(χ)
    /// grows without bound, so only overflow stops it).
    fn open_orbit_bracket(
        &self,
        target: f64,
        guess: f64,
        dt_s: f64,
    ) -> Result<(f64, f64), PropagateError> {
        let mut lo = 0.0_f64;
        let mut hi = if guess.is_finite() && guess > 0.0 {
            guess
        } else {
            target / self.r0
        };
        for _ in 0..MAX_ITERATIONS {
            let (t, _, _, _) = self.eval(hi);
            if t.is_nan() {
                break;
            }
            if t >= target {
                return Ok((lo, hi));
            }
            lo = hi;
            hi *= 2.0;
        }
        Err(PropagateError::NonFiniteResult { dt_s })
    }
}

/// Vallado's starting values for χ (dt > 0). Only speed depends on them: the iteration is
/// bracketed, and a non-finite or out-of-bracket guess is replaced by bisection.
fn initial_guess(r0_vec: DVec3, v0_vec: DVec3, r0: f64, alpha: f64, dt: f64, mu: f64) -> f64 {
    let sqrt_mu = mu.sqrt();
    // Parabola-like band: |α|·r0 small means |a| ≫ r0.
    if (alpha * r0).abs() < 1e-6 {
        let h = r0_vec.cross(v0_vec).length();
        let p = h * h / mu;
        if p > 0.0 {
            // Barker's equation solution via the cubic's trigonometric form.
            let s = 0.5 * (1.0 / (3.0 * (mu / (p * p * p)).sqrt() * dt)).atan();
            let w = s.tan().cbrt().atan();
            return p.sqrt() * 2.0 / (2.0 * w).tan();
        }
        return sqrt_mu * dt / r0;
    }
    if alpha > 0.0 {
        return sqrt_mu * dt * alpha;
    }
    let a = 1.0 / alpha;
    let rv = r0_vec.dot(v0_vec);
    let arg = -2.0 * mu * alpha * dt / (rv + (-mu * a).sqrt() * (1.0 - r0 * alpha));
    (-a).sqrt() * arg.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::MU_EARTH_KM3_S2 as MU;
    use crate::elements::{KeplerElements, true_from_mean_anomaly};
    use proptest::prelude::*;

    fn energy(s: &StateVector) -> f64 {
        0.5 * s.velocity_km_s.length_squared() - MU / s.position_km.length()
    }

    fn circular(r_km: f64) -> StateVector {
        StateVector::new([r_km, 0.0, 0.0], [0.0, (MU / r_km).sqrt(), 0.0])
    }

    #[test]
    fn stumpff_series_and_closed_forms_agree_at_the_switch() {
        for psi in [1.0 - 1e-12, -(1.0 - 1e-12)] {
            let (a2, a3) = stumpff_c2_c3(psi);
            let (b2, b3) = stumpff_c2_c3(psi * (1.0 + 2e-12));
            assert!((a2 - b2).abs() < 1e-13 && (a3 - b3).abs() < 1e-13, "{psi}");
        }
        let (c2, c3) = stumpff_c2_c3(0.0);
        assert_eq!((c2, c3), (0.5, 1.0 / 6.0));
        // ψ = π²: c2 = 2/π², c3 = (π − 0)/π³.
        let pi = std::f64::consts::PI;
        let (c2, c3) = stumpff_c2_c3(pi * pi);
        assert!((c2 - 2.0 / (pi * pi)).abs() < 1e-15);
        assert!((c3 - 1.0 / (pi * pi)).abs() < 1e-15);
    }

    #[test]
    fn circular_orbit_quarter_half_and_full_period() {
        let r = 7000.0;
        let s = circular(r);
        let v = (MU / r).sqrt();
        let period = TAU * (r * r * r / MU).sqrt();
        let q = propagate_two_body(&s, 0.25 * period, MU).unwrap();
        assert!(
            (q.position_km - DVec3::new(0.0, r, 0.0)).length() < 1e-7,
            "{q:?}"
        );
        assert!((q.velocity_km_s - DVec3::new(-v, 0.0, 0.0)).length() < 1e-10);
        let h = propagate_two_body(&s, 0.5 * period, MU).unwrap();
        assert!(
            (h.position_km - DVec3::new(-r, 0.0, 0.0)).length() < 1e-7,
            "{h:?}"
        );
        // A full period, and the same with dt slightly off so the reduction is not exact.
        let f = propagate_two_body(&s, period, MU).unwrap();
        assert!((f.position_km - s.position_km).length() < 1e-7);
        let f = propagate_two_body(&s, period * (1.0 - 1e-12), MU).unwrap();
        assert!((f.position_km - s.position_km).length() < 1e-6);
        let back = propagate_two_body(&s, -0.25 * period, MU).unwrap();
        assert!(
            (back.position_km - DVec3::new(0.0, -r, 0.0)).length() < 1e-7,
            "{back:?}"
        );
    }

    #[test]
    fn tiny_and_zero_dt() {
        let s = circular(7000.0);
        assert_eq!(propagate_two_body(&s, 0.0, MU).unwrap(), s);
        let dt = 1e-3;
        let p = propagate_two_body(&s, dt, MU).unwrap();
        // Taylor expansion: r + v·dt − ½·μ/r³·r·dt² (the next term is ~1e-15 km).
        let r0 = s.position_km.length();
        let expected = s.position_km + s.velocity_km_s * dt
            - 0.5 * MU / (r0 * r0 * r0) * s.position_km * dt * dt;
        assert!(
            (p.position_km - expected).length() < 1e-12,
            "{p:?} vs {expected}"
        );
    }

    /// Vallado Example 2-4: r = (1131.340, −2282.343, 6672.423) km,
    /// v = (−5.64305, 4.30333, 2.42879) km/s, 40 min later r = (−4219.7527, 4363.0292,
    /// −3958.7666) km, v = (3.689866, −1.916735, −6.112511) km/s.
    #[test]
    fn vallado_example_2_4() {
        let s = StateVector::new(
            [1131.340, -2282.343, 6672.423],
            [-5.64305, 4.30333, 2.42879],
        );
        let p = propagate_two_body(&s, 40.0 * 60.0, MU).unwrap();
        let r_ref = DVec3::new(-4219.7527, 4363.0292, -3958.7666);
        let v_ref = DVec3::new(3.689866, -1.916735, -6.112511);
        assert!((p.position_km - r_ref).length() < 1e-3, "{p:?}");
        assert!((p.velocity_km_s - v_ref).length() < 1e-5, "{p:?}");
    }

    #[test]
    fn parabola_matches_barker() {
        // Periapsis q on the x axis, escape speed: t = √(2q³/μ)(D + D³/3), D = tan(ν/2).
        let q = 7000.0;
        let s = StateVector::new([q, 0.0, 0.0], [0.0, (2.0 * MU / q).sqrt(), 0.0]);
        for nu_deg in [10.0_f64, 90.0, 150.0, -120.0] {
            let d = (nu_deg.to_radians() / 2.0).tan();
            let t = (2.0 * q * q * q / MU).sqrt() * (d + d * d * d / 3.0);
            let p = propagate_two_body(&s, t, MU).unwrap();
            let r_expected = 2.0 * q / (1.0 + nu_deg.to_radians().cos());
            let nu = p.position_km.y.atan2(p.position_km.x);
            assert!(
                (nu - nu_deg.to_radians()).abs() < 1e-9,
                "ν {nu} vs {nu_deg}°"
            );
            assert!((p.position_km.length() - r_expected).abs() < 1e-6 * r_expected);
            assert!(energy(&p).abs() < 1e-9);
        }
    }

    /// Hyperbolic mean anomaly M = e sinh H − H advances by n·dt with n = √(μ/(−a)³).
    #[test]
    fn hyperbola_matches_hyperbolic_kepler_equation() {
        let (a, e) = (-20000.0_f64, 1.4_f64);
        let el = KeplerElements {
            semi_major_axis_km: a,
            eccentricity: e,
            inclination_rad: 0.6,
            raan_rad: 1.0,
            arg_periapsis_rad: 2.0,
            true_anomaly_rad: -0.5,
            mean_anomaly_rad: 0.0,
        };
        let s = el.to_state(MU);
        let nu_to_h = |nu: f64| 2.0 * (((e - 1.0) / (e + 1.0)).sqrt() * (nu / 2.0).tan()).atanh();
        let n = (MU / (-a).powi(3)).sqrt();
        for dt in [600.0, 7200.0, 86_400.0, -1000.0] {
            let m = e * nu_to_h(-0.5).sinh() - nu_to_h(-0.5) + n * dt;
            let mut h = m.signum() * (2.0 * m.abs() / e + 1.8).ln();
            for _ in 0..100 {
                h -= (e * h.sinh() - h - m) / (e * h.cosh() - 1.0);
            }
            let nu = 2.0 * (((e + 1.0) / (e - 1.0)).sqrt() * (h / 2.0).tanh()).atan();
            let expected = KeplerElements {
                true_anomaly_rad: nu,
                ..el
            }
            .to_state(MU);
            let p = propagate_two_body(&s, dt, MU).unwrap();
            let tol = 1e-9 * expected.position_km.length();
            assert!(
                (p.position_km - expected.position_km).length() < tol,
                "dt {dt}: {p:?} vs {expected:?}"
            );
        }
    }

    #[test]
    fn rejects_bad_input_and_never_returns_nan() {
        let s = circular(7000.0);
        let nan_r = StateVector::new([f64::NAN, 0.0, 0.0], [0.0, 7.5, 0.0]);
        assert!(matches!(
            propagate_two_body(&nan_r, 10.0, MU),
            Err(PropagateError::NonFiniteInput { what: "position" })
        ));
        let inf_v = StateVector::new([7000.0, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]);
        assert!(matches!(
            propagate_two_body(&inf_v, 10.0, MU),
            Err(PropagateError::NonFiniteInput { what: "velocity" })
        ));
        assert!(matches!(
            propagate_two_body(&s, f64::NAN, MU),
            Err(PropagateError::NonFiniteInput { what: "dt" })
        ));
        assert!(matches!(
            propagate_two_body(&s, 10.0, 0.0),
            Err(PropagateError::NonPositiveMu { .. })
        ));
        let origin = StateVector::new([0.0; 3], [1.0, 0.0, 0.0]);
        assert_eq!(
            propagate_two_body(&origin, 10.0, MU),
            Err(PropagateError::ZeroRadius)
        );
        // A fast hyperbola propagated for 10^300 s overflows: an error, not NaN.
        let fast = StateVector::new([7000.0, 0.0, 0.0], [0.0, 30.0, 0.0]);
        assert!(propagate_two_body(&fast, 1e300, MU).is_err());
        // Radial fall into the centre: an error or a finite state, never NaN.
        let falling = StateVector::new([7000.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        for dt in [100.0, 600.0, 1000.0, 5000.0] {
            if let Ok(p) = propagate_two_body(&falling, dt, MU) {
                assert!(p.is_finite());
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Elliptic orbits: agree with the mean-anomaly advance of the Keplerian elements, and
        /// conserve energy and angular momentum.
        #[test]
        fn elliptic_matches_mean_anomaly_advance(
            a in 6600.0f64..45000.0, e in 0.0f64..0.95, i in 0.0f64..3.1,
            raan in 0.0f64..TAU, argp in 0.0f64..TAU, nu in 0.0f64..TAU,
            dt in -200_000.0f64..200_000.0,
        ) {
            let el = KeplerElements { semi_major_axis_km: a, eccentricity: e, inclination_rad: i,
                raan_rad: raan, arg_periapsis_rad: argp, true_anomaly_rad: nu, mean_anomaly_rad: 0.0 };
            let s = el.to_state(MU);
            let el0 = KeplerElements::from_state(&s, MU).unwrap();
            let n = (MU / (a * a * a)).sqrt();
            let m1 = el0.mean_anomaly_rad + n * dt;
            let expected = KeplerElements {
                true_anomaly_rad: true_from_mean_anomaly(m1, el0.eccentricity), ..el0
            }.to_state(MU);
            let p = propagate_two_body(&s, dt, MU).unwrap();
            prop_assert!(p.is_finite());
            let rp = a * (1.0 - e);
            prop_assert!((p.position_km - expected.position_km).length() < 1e-7 * a,
                "{p:?} vs {expected:?}");
            prop_assert!((p.velocity_km_s - expected.velocity_km_s).length()
                < 1e-7 * (MU / rp).sqrt());
            prop_assert!(((energy(&p) - energy(&s)) / energy(&s)).abs() < 1e-10);
            let h0 = s.angular_momentum();
            prop_assert!((p.angular_momentum() - h0).length() < 1e-10 * h0.length());
        }

        /// Any conic: forward then back returns to the start; f·ġ − ḟ·g = 1 is implied by
        /// conservation of angular momentum, checked here too.
        #[test]
        fn round_trip_any_conic(
            r in 6500.0f64..50000.0, speed_factor in 0.2f64..2.5, flight_path in -1.4f64..1.4,
            dt in 1.0f64..50_000.0,
        ) {
            let v = speed_factor * (MU / r).sqrt();
            let s = StateVector::new([r, 0.0, 0.0],
                [v * flight_path.sin(), v * flight_path.cos() * 0.8, v * flight_path.cos() * 0.6]);
            let p = match propagate_two_body(&s, dt, MU) {
                Ok(p) => p,
                // Near-radial orbits may pass through the centre: an error is acceptable.
                Err(PropagateError::NonFiniteResult { .. }) => return Ok(()),
                Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
            };
            prop_assert!(p.is_finite());
            let scale_e = energy(&s).abs().max(MU / r);
            prop_assert!((energy(&p) - energy(&s)).abs() < 1e-9 * scale_e);
            let h0 = s.angular_momentum();
            prop_assert!((p.angular_momentum() - h0).length() < 1e-9 * h0.length());
            let back = propagate_two_body(&p, -dt, MU).unwrap();
            prop_assert!((back.position_km - s.position_km).length() < 1e-7 * r.max(p.position_km.length()),
                "{back:?} vs {s:?}");
        }
    }
}
