//! The chaser's circular parking orbit (SPEC §3).

use std::f64::consts::TAU;
use std::fmt;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::catalog::CatalogObject;
use crate::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2};
use crate::state::StateVector;
use crate::summary::{circular_mean_deg, mean_altitude_km};

/// A circular orbit: altitude above [`EARTH_RADIUS_KM`], inclination, RAAN, and the argument of
/// latitude at `t0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParkingOrbit {
    pub alt_km: f64,
    pub inc_deg: f64,
    pub raan_deg: f64,
    pub u_deg: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParkingError {
    #[error("invalid parking orbit {input:?}: expected parking:ALT_KM:INC_DEG:RAAN_DEG:U_DEG")]
    Syntax { input: String },
    #[error("invalid parking orbit: {0}")]
    Value(String),
    #[error("cannot derive a parking orbit from an empty set of objects")]
    NoObjects,
}

/// Highest parking altitude accepted, km (above the geostationary belt and its graveyard).
pub const MAX_PARKING_ALTITUDE_KM: f64 = 50_000.0;

impl ParkingOrbit {
    /// Validated constructor: altitude in [100, [`MAX_PARKING_ALTITUDE_KM`]] km, inclination in
    /// [0, 180]°, RAAN and u within ±360°.
    pub fn new(alt_km: f64, inc_deg: f64, raan_deg: f64, u_deg: f64) -> Result<Self, ParkingError> {
        for (name, v) in [
            ("altitude", alt_km),
            ("inclination", inc_deg),
            ("RAAN", raan_deg),
            ("u", u_deg),
        ] {
            if !v.is_finite() {
                return Err(ParkingError::Value(format!(
                    "{name} is not a finite number"
                )));
            }
        }
        if alt_km < 100.0 {
            return Err(ParkingError::Value(format!(
                "altitude {alt_km} km is below 100 km"
            )));
        }
        if alt_km > MAX_PARKING_ALTITUDE_KM {
            return Err(ParkingError::Value(format!(
                "altitude {} km is above {MAX_PARKING_ALTITUDE_KM} km (beyond any orbit a \
                 debris-removal chaser would park in)",
                crate::catalog::short_number(alt_km)
            )));
        }
        for (name, v) in [("RAAN", raan_deg), ("u", u_deg)] {
            if v.abs() > 360.0 {
                return Err(ParkingError::Value(format!(
                    "{name} {}° outside [−360, 360]",
                    crate::catalog::short_number(v)
                )));
            }
        }
        if !(0.0..=180.0).contains(&inc_deg) {
            return Err(ParkingError::Value(format!(
                "inclination {inc_deg}° outside [0, 180]"
            )));
        }
        Ok(Self {
            alt_km,
            inc_deg,
            raan_deg,
            u_deg,
        })
    }

    /// Parses `parking:ALT_KM:INC_DEG:RAAN_DEG:U_DEG` (the `parking:` prefix is optional).
    pub fn parse(input: &str) -> Result<Self, ParkingError> {
        let body = input
            .trim()
            .strip_prefix("parking:")
            .unwrap_or(input.trim());
        let parts: Vec<&str> = body.split(':').collect();
        let syntax = || ParkingError::Syntax {
            input: input.to_string(),
        };
        if parts.len() != 4 {
            return Err(syntax());
        }
        let mut v = [0.0; 4];
        for (slot, p) in v.iter_mut().zip(&parts) {
            *slot = p.trim().parse().map_err(|_| syntax())?;
        }
        Self::new(v[0], v[1], v[2], v[3])
    }

    /// SPEC §3 default: median mean altitude, mean inclination, circular-mean RAAN of the
    /// objects' element sets, argument of latitude 0.
    pub fn default_for<'a>(
        objects: impl IntoIterator<Item = &'a CatalogObject>,
    ) -> Result<Self, ParkingError> {
        let objects: Vec<&CatalogObject> = objects.into_iter().collect();
        if objects.is_empty() {
            return Err(ParkingError::NoObjects);
        }
        let mut alts: Vec<f64> = objects
            .iter()
            .map(|o| mean_altitude_km(&o.elements))
            .collect();
        alts.sort_by(f64::total_cmp);
        let n = alts.len();
        let median = if n % 2 == 1 {
            alts[n / 2]
        } else {
            0.5 * (alts[n / 2 - 1] + alts[n / 2])
        };
        let inc = objects.iter().map(|o| o.elements.inclination).sum::<f64>() / n as f64;
        let raans: Vec<f64> = objects.iter().map(|o| o.elements.right_ascension).collect();
        let raan = circular_mean_deg(&raans).unwrap_or(0.0);
        Self::new(median.max(100.0), inc.clamp(0.0, 180.0), raan, 0.0)
    }

    pub fn radius_km(&self) -> f64 {
        EARTH_RADIUS_KM + self.alt_km
    }

    /// Mean motion, rad/s.
    pub fn mean_motion_rad_s(&self) -> f64 {
        (MU_EARTH_KM3_S2 / self.radius_km().powi(3)).sqrt()
    }

    /// Period, s.
    pub fn period_s(&self) -> f64 {
        TAU / self.mean_motion_rad_s()
    }

    /// State `seconds` after `t0` (two-body: the argument of latitude advances uniformly).
    pub fn state_at(&self, seconds: f64) -> StateVector {
        let u = self.u_deg.to_radians() + self.mean_motion_rad_s() * seconds;
        self.state_at_arg_latitude(u)
    }

    /// The secular rates of this orbit under SGP4's zonal field, rad/s: (RAAN, argument of
    /// latitude). These are SGP4's own secular rates (Hoots & Roehrich 1980, as in Vallado's
    /// `sgp4init`: J2 to second order and J4, WGS-72) for a circular orbit whose Brouwer mean
    /// semi-major axis is this orbit's radius, so a chaser in this orbit drifts as a debris
    /// object in the same mean orbit does. To first order, with `k = 1.5 J2 (Rₑ/a)²`,
    /// `Ω̇ = −k n cos i` and `u̇ = n (1 + k (4 cos² i − 1))`; near 86° the RAAN drifts by about
    /// −0.42°/day and u runs 6.5°/day behind two-body motion.
    pub fn j2_secular_rates_rad_s(&self) -> (f64, f64) {
        let g = sgp4::WGS72;
        // Brouwer mean motion of a mean semi-major axis `a`, rad/s (SGP4 works in Earth radii
        // and minutes: n = ke / a^1.5).
        let a_er = self.radius_km() / g.ae;
        let n = g.ke / a_er.powf(1.5) / 60.0;
        let pinvsq = 1.0 / (a_er * a_er);
        let c = self.inc_deg.to_radians().cos();
        let (c2, c4) = (c * c, c * c * c * c);
        let temp1 = 1.5 * g.j2 * pinvsq * n;
        let temp2 = 0.5 * temp1 * g.j2 * pinvsq;
        let temp3 = -0.46875 * g.j4 * pinvsq * pinvsq * n;
        let mdot =
            n + 0.5 * temp1 * (3.0 * c2 - 1.0) + 0.0625 * temp2 * (13.0 - 78.0 * c2 + 137.0 * c4);
        let argpdot = -0.5 * temp1 * (1.0 - 5.0 * c2)
            + 0.0625 * temp2 * (7.0 - 114.0 * c2 + 395.0 * c4)
            + temp3 * (3.0 - 36.0 * c2 + 49.0 * c4);
        let nodedot =
            -temp1 * c + (0.5 * temp2 * (4.0 - 19.0 * c2) + 2.0 * temp3 * (3.0 - 7.0 * c2)) * c;
        (nodedot, argpdot + mdot)
    }

    /// State `seconds` after `t0` drifting with the secular rates of J2 and J4
    /// ([`ParkingOrbit::j2_secular_rates_rad_s`]): SPEC §3's circle with `Ω(t) = Ω₀ + Ω̇ t` and
    /// `u(t) = u₀ + u̇ t`, as a debris object's mean orbit drifts under SGP4 (SPEC §10). The
    /// velocity is the time derivative of that position, so that the chaser's path and its
    /// velocity agree (an impulse computed from it is the one the path needs).
    pub fn drifting_state_at(&self, seconds: f64) -> StateVector {
        let (raan_dot, u_dot) = self.j2_secular_rates_rad_s();
        let r = self.radius_km();
        let (si, ci) = self.inc_deg.to_radians().sin_cos();
        let (so, co) = (self.raan_deg.to_radians() + raan_dot * seconds).sin_cos();
        let (su, cu) = (self.u_deg.to_radians() + u_dot * seconds).sin_cos();
        let position = r * DVec3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si);
        let along_u = r * DVec3::new(-co * su - so * cu * ci, -so * su + co * cu * ci, cu * si);
        // ∂position/∂Ω is the rotation about z: ẑ × position.
        let along_raan = DVec3::new(-position.y, position.x, 0.0);
        StateVector {
            position_km: position,
            velocity_km_s: u_dot * along_u + raan_dot * along_raan,
        }
    }

    /// SPEC §3's formula at argument of latitude `u_rad`.
    pub fn state_at_arg_latitude(&self, u_rad: f64) -> StateVector {
        let r = self.radius_km();
        let (si, ci) = self.inc_deg.to_radians().sin_cos();
        let (so, co) = self.raan_deg.to_radians().sin_cos();
        let (su, cu) = u_rad.sin_cos();
        let v = (MU_EARTH_KM3_S2 / r).sqrt();
        StateVector {
            position_km: r * DVec3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si),
            velocity_km_s: v * DVec3::new(
                -co * su - so * cu * ci,
                -so * su + co * cu * ci,
                cu * si,
            ),
        }
    }
}

impl fmt::Display for ParkingOrbit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parking:{}:{}:{}:{}",
            self.alt_km, self.inc_deg, self.raan_deg, self.u_deg
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::KeplerElements;

    #[test]
    fn state_matches_spec_geometry() {
        let p = ParkingOrbit::parse("parking:700:86.4:297.2968:0").unwrap();
        let s = p.state_at(0.0);
        assert!((s.position_km.length() - (EARTH_RADIUS_KM + 700.0)).abs() < 1e-9);
        assert!(s.position_km.dot(s.velocity_km_s).abs() < 1e-9);
        let el = KeplerElements::from_state(&s, MU_EARTH_KM3_S2).unwrap();
        assert!((el.inclination_rad.to_degrees() - 86.4).abs() < 1e-9);
        assert!((el.raan_rad.to_degrees() - 297.2968).abs() < 1e-9);
        assert!(
            el.argument_of_latitude_rad().abs() < 1e-9
                || (el.argument_of_latitude_rad() - TAU).abs() < 1e-9
        );
        // after a quarter period u = 90°
        let q = p.state_at(p.period_s() / 4.0);
        let el = KeplerElements::from_state(&q, MU_EARTH_KM3_S2).unwrap();
        assert!((el.argument_of_latitude_rad().to_degrees() - 90.0).abs() < 1e-7);
    }

    #[test]
    fn parse_errors() {
        assert!(ParkingOrbit::parse("parking:700:86.4:0").is_err());
        assert!(ParkingOrbit::parse("parking:700:86.4:0:x").is_err());
        assert!(ParkingOrbit::parse("parking:50:86.4:0:0").is_err());
        assert!(ParkingOrbit::parse("parking:700:200:0:0").is_err());
        assert!(ParkingOrbit::parse("parking:NaN:86:0:0").is_err());
    }
}
