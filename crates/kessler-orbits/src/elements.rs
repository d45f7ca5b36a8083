//! Osculating Keplerian elements.
//!
//! Conventions for the degenerate cases, so that no element is ever NaN:
//! - circular (e < [`CIRCULAR_ECCENTRICITY`]): ω = 0 and the anomalies are measured from the
//!   ascending node (they equal the argument of latitude u);
//! - equatorial (sin i < [`EQUATORIAL_SIN_I`]): Ω = 0 and ω is measured from the x axis
//!   (it is the longitude of periapsis);
//! - circular and equatorial: Ω = ω = 0 and the anomalies are the true longitude.

use std::f64::consts::TAU;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::state::StateVector;

/// Below this eccentricity the argument of periapsis is undefined and set to 0.
pub const CIRCULAR_ECCENTRICITY: f64 = 1e-9;
/// Below this |sin i| the ascending node is undefined and Ω is set to 0.
pub const EQUATORIAL_SIN_I: f64 = 1e-11;

/// Osculating elements. Angles in radians in [0, 2π) (inclination in [0, π]).
/// `semi_major_axis_km` is negative for hyperbolic states; both anomalies are then hyperbolic
/// (true anomaly still an angle, mean anomaly M = e sinh H − H, not wrapped).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeplerElements {
    pub semi_major_axis_km: f64,
    pub eccentricity: f64,
    pub inclination_rad: f64,
    pub raan_rad: f64,
    pub arg_periapsis_rad: f64,
    pub true_anomaly_rad: f64,
    pub mean_anomaly_rad: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ElementsError {
    #[error("state is not finite")]
    NonFinite,
    #[error("position is at the centre of the Earth")]
    ZeroRadius,
    #[error("angular momentum is zero (rectilinear motion): elements are undefined")]
    Rectilinear,
    #[error("parabolic orbit (e = 1): semi-major axis is undefined")]
    Parabolic,
}

fn wrap_2pi(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    // rem_euclid can return TAU itself for tiny negative inputs.
    if y >= TAU { 0.0 } else { y }
}

/// Angle between two vectors in [0, π], robust where acos of a dot product is not.
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Signed angle from `a` to `b` about the axis `n` (which need not be unit), in [0, 2π).
pub fn angle_about(a: DVec3, b: DVec3, n: DVec3) -> f64 {
    let s = a.cross(b).dot(n.normalize());
    wrap_2pi(s.atan2(a.dot(b)))
}

impl KeplerElements {
    /// Elements of `state` about a body with gravitational parameter `mu_km3_s2`.
    pub fn from_state(state: &StateVector, mu_km3_s2: f64) -> Result<Self, ElementsError> {
        if !state.is_finite() || !mu_km3_s2.is_finite() || mu_km3_s2 <= 0.0 {
            return Err(ElementsError::NonFinite);
        }
        let r = state.position_km;
        let v = state.velocity_km_s;
        let r_norm = r.length();
        if r_norm == 0.0 {
            return Err(ElementsError::ZeroRadius);
        }
        let h = r.cross(v);
        let h_norm = h.length();
        if h_norm <= 1e-12 * r_norm * v.length().max(1e-300) {
            return Err(ElementsError::Rectilinear);
        }
        let e_vec = v.cross(h) / mu_km3_s2 - r / r_norm;
        let e = e_vec.length();
        let energy = 0.5 * v.length_squared() - mu_km3_s2 / r_norm;
        if energy.abs() < 1e-14 * mu_km3_s2 / r_norm {
            return Err(ElementsError::Parabolic);
        }
        let a = -mu_km3_s2 / (2.0 * energy);

        let z = DVec3::Z;
        let x = DVec3::X;
        let inclination = angle_between(h, z);
        let node = z.cross(h); // points to the ascending node, |node| = h sin i
        let equatorial = node.length() < EQUATORIAL_SIN_I * h_norm;
        let circular = e < CIRCULAR_ECCENTRICITY;

        let raan = if equatorial {
            0.0
        } else {
            wrap_2pi(node.y.atan2(node.x))
        };
        // Reference direction in the orbit plane from which ω (or u, or the true longitude) is
        // measured: the node, or the x axis for equatorial orbits.
        let reference = if equatorial {
            // For a retrograde equatorial orbit the x axis is still in the plane.
            x
        } else {
            node
        };
        let (arg_periapsis, true_anomaly) = if circular {
            (0.0, angle_about(reference, r, h))
        } else {
            (angle_about(reference, e_vec, h), angle_about(e_vec, r, h))
        };

        let mean_anomaly = if e < 1.0 {
            let (s, c) = true_anomaly.sin_cos();
            let ecc_anomaly = ((1.0 - e * e).sqrt() * s).atan2(e + c);
            wrap_2pi(ecc_anomaly - e * ecc_anomaly.sin())
        } else {
            // tanh(H/2) = sqrt((e-1)/(e+1)) tan(ν/2)
            let nu = if true_anomaly > std::f64::consts::PI {
                true_anomaly - TAU
            } else {
                true_anomaly
            };
            let t = ((e - 1.0) / (e + 1.0)).sqrt() * (nu / 2.0).tan();
            let hyp_anomaly = 2.0 * t.clamp(-1.0 + 1e-16, 1.0 - 1e-16).atanh();
            e * hyp_anomaly.sinh() - hyp_anomaly
        };

        Ok(Self {
            semi_major_axis_km: a,
            eccentricity: e,
            inclination_rad: inclination,
            raan_rad: raan,
            arg_periapsis_rad: arg_periapsis,
            true_anomaly_rad: true_anomaly,
            mean_anomaly_rad: mean_anomaly,
        })
    }

    /// Cartesian state from the elements (uses the true anomaly; elliptic or hyperbolic).
    pub fn to_state(&self, mu_km3_s2: f64) -> StateVector {
        let e = self.eccentricity;
        let p = self.semi_major_axis_km * (1.0 - e * e);
        let nu = self.true_anomaly_rad;
        let r = p / (1.0 + e * nu.cos());
        let (sn, cn) = nu.sin_cos();
        let pos_pf = DVec3::new(r * cn, r * sn, 0.0);
        let k = (mu_km3_s2 / p).sqrt();
        let vel_pf = DVec3::new(-k * sn, k * (e + cn), 0.0);
        let rot =
            perifocal_to_inertial(self.raan_rad, self.inclination_rad, self.arg_periapsis_rad);
        StateVector::new(rot * pos_pf, rot * vel_pf)
    }

    /// Argument of latitude u = ω + ν, in [0, 2π).
    pub fn argument_of_latitude_rad(&self) -> f64 {
        wrap_2pi(self.arg_periapsis_rad + self.true_anomaly_rad)
    }
}

/// Rotation R3(−Ω) R1(−i) R3(−ω) from the perifocal frame to the inertial frame.
pub fn perifocal_to_inertial(raan_rad: f64, inc_rad: f64, argp_rad: f64) -> glam::DMat3 {
    glam::DMat3::from_rotation_z(raan_rad)
        * glam::DMat3::from_rotation_x(inc_rad)
        * glam::DMat3::from_rotation_z(argp_rad)
}

/// Eccentric anomaly E from mean anomaly M for an ellipse (Newton's method, robust start).
pub fn eccentric_from_mean_anomaly(mean_anomaly_rad: f64, e: f64) -> f64 {
    let m = wrap_2pi(mean_anomaly_rad);
    let mut ecc = if e < 0.8 { m } else { std::f64::consts::PI };
    for _ in 0..50 {
        let f = ecc - e * ecc.sin() - m;
        let step = f / (1.0 - e * ecc.cos());
        ecc -= step;
        if step.abs() < 1e-14 {
            break;
        }
    }
    ecc
}

/// True anomaly from mean anomaly for an ellipse.
pub fn true_from_mean_anomaly(mean_anomaly_rad: f64, e: f64) -> f64 {
    let ecc = eccentric_from_mean_anomaly(mean_anomaly_rad, e);
    let (s, c) = ecc.sin_cos();
    wrap_2pi(((1.0 - e * e).sqrt() * s).atan2(c - e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::MU_EARTH_KM3_S2 as MU;
    use proptest::prelude::*;

    fn close_angle(a: f64, b: f64, tol: f64) -> bool {
        let d = (a - b).rem_euclid(TAU);
        d.min(TAU - d) < tol
    }

    #[test]
    fn circular_equatorial_has_no_nan() {
        let r = 7000.0;
        let v = (MU / r).sqrt();
        let s = StateVector::new([0.0, r, 0.0], [-v, 0.0, 0.0]);
        let el = KeplerElements::from_state(&s, MU).unwrap();
        assert!((el.semi_major_axis_km - r).abs() < 1e-6);
        assert!(el.eccentricity < 1e-12);
        assert_eq!(el.raan_rad, 0.0);
        assert_eq!(el.arg_periapsis_rad, 0.0);
        assert!(close_angle(
            el.true_anomaly_rad,
            std::f64::consts::FRAC_PI_2,
            1e-12
        ));
        assert!(close_angle(
            el.mean_anomaly_rad,
            std::f64::consts::FRAC_PI_2,
            1e-12
        ));
    }

    #[test]
    fn retrograde_equatorial_and_polar() {
        let r = 7000.0;
        let v = (MU / r).sqrt();
        let retro = StateVector::new([r, 0.0, 0.0], [0.0, -v, 0.0]);
        let el = KeplerElements::from_state(&retro, MU).unwrap();
        assert!((el.inclination_rad - std::f64::consts::PI).abs() < 1e-12);
        let polar = StateVector::new([r, 0.0, 0.0], [0.0, 0.0, v * 1.01]);
        let el = KeplerElements::from_state(&polar, MU).unwrap();
        assert!((el.inclination_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(el.eccentricity > 0.0);
    }

    #[test]
    fn known_elliptic_case() {
        // Vallado, Example 2-5 (rv2coe): r = (6524.834, 6862.875, 6448.296) km,
        // v = (4.901327, 5.533756, -1.976341) km/s.
        let s = StateVector::new(
            [6524.834, 6862.875, 6448.296],
            [4.901327, 5.533756, -1.976341],
        );
        let el = KeplerElements::from_state(&s, 398_600.441_8).unwrap();
        assert!((el.semi_major_axis_km - 36127.343).abs() < 0.1, "{el:?}");
        assert!((el.eccentricity - 0.832853).abs() < 1e-5);
        assert!((el.inclination_rad.to_degrees() - 87.870).abs() < 1e-3);
        assert!((el.raan_rad.to_degrees() - 227.898).abs() < 1e-3);
        assert!((el.arg_periapsis_rad.to_degrees() - 53.38).abs() < 1e-2);
        assert!((el.true_anomaly_rad.to_degrees() - 92.335).abs() < 1e-3);
    }

    #[test]
    fn rejects_degenerate() {
        assert!(
            KeplerElements::from_state(&StateVector::new([0.0; 3], [1.0, 0.0, 0.0]), MU).is_err()
        );
        assert!(
            KeplerElements::from_state(&StateVector::new([7000.0, 0.0, 0.0], [1.0, 0.0, 0.0]), MU)
                .is_err()
        );
        assert!(
            KeplerElements::from_state(
                &StateVector::new([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]),
                MU
            )
            .is_err()
        );
    }

    proptest! {
        #[test]
        fn round_trip(a in 6600.0f64..45000.0, e in 0.0f64..0.9, i in 0.0f64..std::f64::consts::PI,
                      raan in 0.0f64..TAU, argp in 0.0f64..TAU, nu in 0.0f64..TAU) {
            let el = KeplerElements { semi_major_axis_km: a, eccentricity: e, inclination_rad: i,
                raan_rad: raan, arg_periapsis_rad: argp, true_anomaly_rad: nu, mean_anomaly_rad: 0.0 };
            let s = el.to_state(MU);
            let back = KeplerElements::from_state(&s, MU).unwrap();
            prop_assert!(((back.semi_major_axis_km - a) / a).abs() < 1e-9);
            prop_assert!((back.eccentricity - e).abs() < 1e-9);
            prop_assert!((back.inclination_rad - i).abs() < 1e-9);
            for x in [back.raan_rad, back.arg_periapsis_rad, back.true_anomaly_rad, back.mean_anomaly_rad] {
                prop_assert!(x.is_finite());
            }
            // Position is reproduced whatever the degenerate-angle conventions chose.
            let again = back.to_state(MU);
            prop_assert!((again.position_km - s.position_km).length() < 1e-6 * a);
            if e > 1e-6 && i.sin() > 1e-6 {
                prop_assert!(close_angle(back.raan_rad, raan, 1e-7));
                prop_assert!(close_angle(back.arg_periapsis_rad, argp, 1e-5));
                prop_assert!(close_angle(back.true_anomaly_rad, nu, 1e-5));
                let m = back.mean_anomaly_rad;
                prop_assert!(close_angle(true_from_mean_anomaly(m, e), back.true_anomaly_rad, 1e-8));
            }
        }
    }
}
