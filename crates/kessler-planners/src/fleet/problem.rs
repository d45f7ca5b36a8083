//! A fleet problem: targets with an ephemeris, the spacecraft, the mission rules and the cost.
//! GTOC9 ("The Kessler Run") is the built-in instance; a TLE catalogue is another (its objects
//! move by SGP4, and the estimates use their mean elements).

use kessler_orbits::CatalogObject;
use kessler_orbits::StateVector;
use kessler_orbits::ephemeris::Ephemeris;
use kessler_orbits::gtoc9::Gtoc9Debris;
use kessler_orbits::j2::{GTOC9, J2Model, SecularJ2Orbit};
use kessler_transfers::drift_leg::{DriftLegOptions, Target};
use kessler_transfers::j2_leg::Shooting;

use super::mass::{CostModel, GTOC9_COST, GTOC9_SPACECRAFT, MassModel};

/// The mission rules (docs/gtoc9/rules.md §1 gives GTOC9's reading, rule by rule).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionRules {
    /// The least time at each target before leaving it (t_w).
    pub stay_days: f64,
    /// The most time from one rendezvous to the next within a mission (ΔtR).
    pub max_rendezvous_gap_days: f64,
    /// The least time from a mission's end (last rendezvous + stay) to the next one's first
    /// rendezvous (ΔtM).
    pub mission_gap_days: f64,
    /// Every mission's first rendezvous is at or after the start; its end at or before the end.
    pub window_start_day: f64,
    pub window_end_day: f64,
    /// The least osculating perigee radius after any impulse.
    pub min_perigee_km: f64,
    /// Rendezvous tolerances.
    pub position_tol_km: f64,
    pub velocity_tol_km_s: f64,
}

/// GTOC9's rules: t_w = 5 d, ΔtR = ΔtM = 30 d, r_pm = 6600 km, 100 m and 1 m/s; the window
/// [23467, 26419] MJD2000 is MTS-DP's reading (rules.md §1.6).
pub const GTOC9_RULES: MissionRules = MissionRules {
    stay_days: 5.0,
    max_rendezvous_gap_days: 30.0,
    mission_gap_days: 30.0,
    window_start_day: 23_467.0,
    window_end_day: 26_419.0,
    min_perigee_km: 6_600.0,
    position_tol_km: 0.1,
    velocity_tol_km_s: 1e-3,
};

/// The legs of a fleet problem unless it says otherwise: `fleet solve --quick`'s (one final
/// revolution, 20 flown-leg evaluations of polish, `Shooting::default()`; a test holds the two
/// equal).
pub const DEFAULT_FLIGHT: DriftLegOptions = DriftLegOptions {
    final_revs: 1,
    polish_evaluations: 20,
    impulse_evaluations: 0,
    min_perigee_km: 0.0,
    shooting: Shooting {
        tol_km: 1e-3,
        max_iterations: 25,
        fd_step_km_s: 1e-7,
    },
};

/// How a target moves.
#[derive(Debug, Clone)]
pub enum TargetMotion {
    /// Mean elements drifting at the secular J2 rates, turned into a Keplerian state (GTOC9).
    Secular,
    /// SGP4 (TEME) from a TLE; `epoch_day` is the TLE's epoch on the problem's day scale.
    Sgp4 {
        ephemeris: Box<Ephemeris>,
        epoch_day: f64,
        /// The element set (for writing the target back as TLE lines).
        elements: Box<sgp4::Elements>,
    },
}

/// One target.
#[derive(Debug, Clone)]
pub struct FleetTarget {
    /// The id written in mission files (GTOC9's debris id, or a NORAD id).
    pub id: u32,
    pub name: String,
    /// The mean elements the estimates use (and a secular target's motion).
    pub mean: SecularJ2Orbit,
    pub motion: TargetMotion,
}

impl FleetTarget {
    /// A catalogue object as a target: it moves by SGP4; its TLE's mean elements are the
    /// estimates'.
    pub fn of_catalog(o: &CatalogObject) -> Self {
        let mu = GTOC9.mu_km3_s2;
        let j2000 = chrono::NaiveDate::from_ymd_opt(2000, 1, 1)
            .and_then(|d| d.and_hms_opt(0, 0, 0))
            .unwrap_or_default();
        let el = &o.elements;
        let epoch_day = (el.datetime - j2000).num_milliseconds() as f64 / 86_400_000.0;
        let n = el.mean_motion * std::f64::consts::TAU / 86_400.0;
        Self {
            id: o.norad,
            name: o.label(),
            mean: SecularJ2Orbit {
                epoch_day,
                a_km: (mu / (n * n)).cbrt(),
                e: el.eccentricity,
                i_rad: el.inclination.to_radians(),
                raan_rad: el.right_ascension.to_radians(),
                argp_rad: el.argument_of_perigee.to_radians(),
                mean_anomaly_rad: el.mean_anomaly.to_radians(),
            },
            motion: TargetMotion::Sgp4 {
                ephemeris: Box::new(o.ephemeris.clone()),
                epoch_day,
                elements: Box::new(o.elements.clone()),
            },
        }
    }

    /// The target's state at `day`, km and km/s.
    pub fn state_at_day(&self, model: &J2Model, day: f64) -> StateVector {
        match &self.motion {
            TargetMotion::Secular => self.mean.state_at(model, day),
            TargetMotion::Sgp4 {
                ephemeris,
                epoch_day,
                ..
            } => match ephemeris.state_at_minutes((day - epoch_day) * 1_440.0) {
                Ok(s) => s,
                // Past decay SGP4 has no state; the mean orbit stands in, and the checker
                // rejects any rendezvous there by its tolerances.
                Err(_) => self.mean.state_at(model, day),
            },
        }
    }
}

impl Target for FleetTarget {
    fn state_at(&self, model: &J2Model, day: f64) -> StateVector {
        self.state_at_day(model, day)
    }
    fn mean_orbit(&self) -> &SecularJ2Orbit {
        &self.mean
    }
}

/// A fleet problem.
#[derive(Debug, Clone)]
pub struct FleetProblem {
    pub name: String,
    /// The spacecraft's dynamics between impulses.
    pub model: J2Model,
    pub targets: Vec<FleetTarget>,
    pub mass: MassModel,
    pub cost: CostModel,
    pub rules: MissionRules,
    /// How its legs are flown: the drift legs' final arcs and polish (the transfer model's
    /// parameters, as a tour scenario's model is its).
    pub flight: DriftLegOptions,
}

/// The UTC instant of a day on GTOC9's scale (MJD2000: days since 2000-01-01 00:00 UTC).
pub fn utc_of_day(day: f64) -> chrono::DateTime<chrono::Utc> {
    let ms = (day * 86_400_000.0).round();
    let ms = if ms.is_finite() { ms as i64 } else { 0 };
    chrono::DateTime::<chrono::Utc>::from_timestamp_millis(J2000_UNIX_MS.saturating_add(ms))
        .unwrap_or_default()
}

/// 2000-01-01 00:00 UTC in milliseconds since the Unix epoch.
const J2000_UNIX_MS: i64 = 946_684_800_000;

impl FleetProblem {
    /// GTOC9 with these debris (all 123, or a subset for a smaller instance).
    pub fn gtoc9(debris: &[Gtoc9Debris]) -> Self {
        Self {
            name: "gtoc9".into(),
            model: GTOC9,
            targets: debris
                .iter()
                .map(|d| FleetTarget {
                    id: d.id,
                    name: format!("debris {}", d.id),
                    mean: d.orbit,
                    motion: TargetMotion::Secular,
                })
                .collect(),
            mass: GTOC9_SPACECRAFT,
            cost: GTOC9_COST,
            rules: GTOC9_RULES,
            flight: DEFAULT_FLIGHT,
        }
    }

    /// A problem on catalogue objects (their SGP4 states; the estimates use their TLE mean
    /// elements), GTOC9's spacecraft, rules and cost, in a window of `window_days` from the
    /// day after the newest element set. Days are MJD2000 (days since 2000-01-01 00:00 UTC).
    pub fn from_catalog(name: &str, objects: &[CatalogObject], window_days: f64) -> Self {
        let targets: Vec<FleetTarget> = objects.iter().map(FleetTarget::of_catalog).collect();
        let start = targets
            .iter()
            .map(|t| t.mean.epoch_day)
            .fold(f64::NEG_INFINITY, f64::max)
            .floor()
            + 1.0;
        Self {
            name: name.to_string(),
            model: GTOC9,
            targets,
            mass: GTOC9_SPACECRAFT,
            cost: GTOC9_COST,
            rules: MissionRules {
                window_start_day: start,
                window_end_day: start + window_days,
                ..GTOC9_RULES
            },
            flight: DEFAULT_FLIGHT,
        }
    }

    /// The target with this file id.
    pub fn target_index(&self, id: u32) -> Option<usize> {
        self.targets.iter().position(|t| t.id == id)
    }
}
