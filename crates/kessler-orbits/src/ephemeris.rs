//! SGP4 states in TEME: WGS-72 constants, Vallado's "improved" mode (what python-sgp4 and
//! SPEC §2 use). The `sgp4` crate's `Constants::from_elements` uses WGS-84, so the constants
//! are built here explicitly.

use chrono::{DateTime, NaiveDateTime, Utc};

use crate::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2};
use crate::state::StateVector;

/// Largest radius and osculating semi-major axis of a plausible SGP4 state, km: beyond the
/// Moon's distance no catalogued Earth orbiter is (the most eccentric deep-space TLEs reach
/// about 400,000 km at apogee).
pub const MAX_STATE_RADIUS_KM: f64 = 500_000.0;

/// An object's SGP4 propagator, ready to give states at any time. Cheap to share across
/// threads (`Sync`, no interior mutability).
#[derive(Debug, Clone)]
pub struct Ephemeris {
    constants: sgp4::Constants,
    epoch: NaiveDateTime,
}

/// Why SGP4 could not give a state (python-sgp4's error codes 1, 4, 6 and friends).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PropagationError {
    #[error(
        "eccentricity {eccentricity} out of range [0, 1) at {minutes_since_epoch:.1} min from epoch"
    )]
    EccentricityOutOfRange {
        eccentricity: f64,
        minutes_since_epoch: f64,
    },
    #[error("semi-latus rectum negative at {minutes_since_epoch:.1} min from epoch")]
    NegativeSemiLatusRectum { minutes_since_epoch: f64 },
    #[error(
        "decayed: radius {radius_km:.1} km is below the Earth's surface at {minutes_since_epoch:.1} min from epoch"
    )]
    Decayed {
        radius_km: f64,
        minutes_since_epoch: f64,
    },
    /// A state SGP4 returns without an error code but that no Earth orbiter can be in: the
    /// elements are past their decay, or the time is far outside where they are valid.
    #[error(
        "decayed or invalid: SGP4 gives an impossible state (radius {radius_km:.0} km, semi-major axis {semi_major_axis_km:.0} km) at {minutes_since_epoch:.1} min from epoch"
    )]
    Implausible {
        radius_km: f64,
        /// Osculating; infinite for an unbound (escape) state.
        semi_major_axis_km: f64,
        minutes_since_epoch: f64,
    },
    #[error("SGP4 produced a non-finite state at {minutes_since_epoch:.1} min from epoch")]
    NonFinite { minutes_since_epoch: f64 },
    #[error("instant is too far from the element epoch to represent")]
    TimeOutOfRange,
}

/// Why elements could not be turned into a propagator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("elements rejected by SGP4 initialisation: {0}")]
pub struct EphemerisInitError(pub String);

impl Ephemeris {
    pub fn from_elements(elements: &sgp4::Elements) -> Result<Self, EphemerisInitError> {
        let values = [
            elements.inclination,
            elements.right_ascension,
            elements.eccentricity,
            elements.argument_of_perigee,
            elements.mean_anomaly,
            elements.mean_motion,
            elements.drag_term,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            return Err(EphemerisInitError("non-finite element".into()));
        }
        if elements.mean_motion <= 0.0 {
            return Err(EphemerisInitError(format!(
                "mean motion {} rev/day is not positive",
                elements.mean_motion
            )));
        }
        let deg = std::f64::consts::PI / 180.0;
        let orbit = sgp4::Orbit::from_kozai_elements(
            &sgp4::WGS72,
            elements.inclination * deg,
            elements.right_ascension * deg,
            elements.eccentricity,
            elements.argument_of_perigee * deg,
            elements.mean_anomaly * deg,
            elements.mean_motion * (std::f64::consts::PI / 720.0),
        )
        .map_err(|e| EphemerisInitError(e.to_string()))?;
        let constants = sgp4::Constants::new(
            sgp4::WGS72,
            sgp4::iau_epoch_to_sidereal_time,
            elements.epoch(),
            elements.drag_term,
            orbit,
        )
        .map_err(|e| EphemerisInitError(e.to_string()))?;
        Ok(Self {
            constants,
            epoch: elements.datetime,
        })
    }

    /// Element epoch (UTC).
    pub fn epoch(&self) -> DateTime<Utc> {
        self.epoch.and_utc()
    }

    /// Minutes from the element epoch to `t`.
    pub fn minutes_since_epoch(&self, t: &DateTime<Utc>) -> Result<f64, PropagationError> {
        (t.naive_utc() - self.epoch)
            .num_nanoseconds()
            .map(|n| n as f64 / 60e9)
            .ok_or(PropagationError::TimeOutOfRange)
    }

    /// TEME state at `t`.
    pub fn state_at(&self, t: &DateTime<Utc>) -> Result<StateVector, PropagationError> {
        self.state_at_minutes(self.minutes_since_epoch(t)?)
    }

    /// TEME state `minutes` after the element epoch (the hot path: no calendar arithmetic).
    pub fn state_at_minutes(&self, minutes: f64) -> Result<StateVector, PropagationError> {
        if !minutes.is_finite() {
            return Err(PropagationError::TimeOutOfRange);
        }
        let p = self
            .constants
            .propagate(sgp4::MinutesSinceEpoch(minutes))
            .map_err(|e| match e {
                sgp4::Error::OutOfRangeEccentricity { eccentricity, .. }
                | sgp4::Error::OutOfRangePerturbedEccentricity { eccentricity, .. } => {
                    PropagationError::EccentricityOutOfRange {
                        eccentricity,
                        minutes_since_epoch: minutes,
                    }
                }
                sgp4::Error::NegativeSemiLatusRectum { .. } => {
                    PropagationError::NegativeSemiLatusRectum {
                        minutes_since_epoch: minutes,
                    }
                }
            })?;
        let state = StateVector::new(p.position, p.velocity);
        if !state.is_finite() {
            return Err(PropagationError::NonFinite {
                minutes_since_epoch: minutes,
            });
        }
        let radius_km = state.position_km.length();
        if radius_km < EARTH_RADIUS_KM {
            return Err(PropagationError::Decayed {
                radius_km,
                minutes_since_epoch: minutes,
            });
        }
        // Vis-viva: a bound orbit has negative energy; SGP4 past an object's decay returns
        // states of 1e8 km and more with no error code.
        let energy = state.velocity_km_s.length_squared() / 2.0 - MU_EARTH_KM3_S2 / radius_km;
        let semi_major_axis_km = if energy < 0.0 {
            -MU_EARTH_KM3_S2 / (2.0 * energy)
        } else {
            f64::INFINITY
        };
        if radius_km > MAX_STATE_RADIUS_KM || semi_major_axis_km > MAX_STATE_RADIUS_KM {
            return Err(PropagationError::Implausible {
                radius_km,
                semi_major_axis_km,
                minutes_since_epoch: minutes,
            });
        }
        Ok(state)
    }
}
