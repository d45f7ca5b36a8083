//! What a policy sees: the observation layouts ([`Observation`]).
//!
//! - [`Observation::Elements`] is SPEC §6's (the seed's, for `seed-mlp`): absolute elements
//!   and positions of every object in a fixed slot order, length [`obs_dim`]`(n)` for `n`
//!   objects, every entry O(1):
//!   - per object, its osculating elements at the current time (from its SGP4 state):
//!     (a − R⊕) / 1000 km, 10·e, sin i, cos i, sin Ω, cos Ω, sin ω, cos ω, sin M, cos M
//!     (angles as sin/cos so that 359° and 1° are neighbours);
//!   - per object, its TEME position / 10,000 km;
//!   - the chaser's TEME position / 10,000 km;
//!   - per object, the visited flag (0 or 1).
//! - [`Observation::Legs`] (feature version [`LEG_FEATURES_VERSION`]) is relative to the
//!   chaser and built from the very legs greedy judges by. It is a row of
//!   [`LEG_FEATURES`] numbers per candidate slot, then [`GLOBAL_FEATURES`] numbers for the
//!   state, so its length is `slots × 14 + 3` for any number of slots. A slot that is not a
//!   valid action (visited, infeasible, over budget, or padding beyond the scenario's
//!   objects when training on mixed sizes) is all zeros.
//!
//! Per candidate `j`, with τ_j its leg time (wait + flight) from where the chaser is now and
//! Δv_j its leg's Δv, τ_min and Δv_min the smallest over the valid candidates:
//!
//! | # | feature | scale |
//! |---|---|---|
//! | 0 | (τ_j − τ_min) / 500 s: the regret against greedy's choice (the pointer's bias input) | |
//! | 1 | τ_j / T_max | |
//! | 2 | τ_j / τ_min − 1 | clamped to [0, 10] |
//! | 3 | Δv_j / (1 km/s) | clamped to [0, 20] |
//! | 4 | Δv_j / Δv_min − 1 | clamped to [0, 10] |
//! | 5, 6 | sin, cos of ΔΩ (candidate RAAN − chaser RAAN) | |
//! | 7, 8 | sin, cos of Δu: the candidate's phase ahead of the chaser in the chaser's plane | |
//! | 9 | Δa / 100 km | clamped to ±20 |
//! | 10 | Δi / 1° | clamped to ±20 |
//! | 11 | angle between the chaser's and the candidate's orbit planes, rad × 10 | |
//! | 12, 13 | smallest and mean plane angle from the candidate to the other valid candidates, rad × 10 (a cheap look-ahead: is it near the rest?) | |
//!
//! Global: fraction of the scenario's objects visited, objects left / 10, τ_min / T_max.

use kessler_orbits::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2};
use kessler_orbits::{KeplerElements, StateVector};
use kessler_transfers::{LegOracle, Origin};
use serde::{Deserialize, Serialize};

use crate::error::EnvError;

/// Numbers per candidate slot of [`Observation::Legs`].
pub const LEG_FEATURES: usize = 14;
/// Numbers for the whole state at the end of [`Observation::Legs`].
pub const GLOBAL_FEATURES: usize = 3;
/// The version of the [`Observation::Legs`] layout, recorded in the policy files that read it.
pub const LEG_FEATURES_VERSION: &str = "legs-v1";
/// Scale of the regret feature (feature 0), s.
pub const REGRET_SCALE_S: f64 = 500.0;
/// The version of the campaign feature layout ([`Observation::Campaign`], built by
/// [`crate::campaign::observe_campaign`]), recorded in the policy files that read it.
pub const CAMPAIGN_FEATURES_VERSION: &str = "campaign-v1";

/// Features per object from its elements.
const ELEMENT_FEATURES: usize = 10;
const POSITION_SCALE_KM: f64 = 10_000.0;
const ALTITUDE_SCALE_KM: f64 = 1_000.0;
const ECCENTRICITY_SCALE: f64 = 10.0;

/// [`Observation::Elements`] length for `n` objects.
pub fn obs_dim(n: usize) -> usize {
    n * ELEMENT_FEATURES + n * 3 + 3 + n
}

/// An observation layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Observation {
    /// SPEC §6: absolute elements and positions per fixed slot (the seed's).
    Elements,
    /// Per-candidate leg and relative features ([`LEG_FEATURES_VERSION`]).
    Legs,
    /// A campaign's per-candidate features with the budget and time left
    /// ([`CAMPAIGN_FEATURES_VERSION`]; same row widths as `Legs`).
    Campaign,
}

impl Observation {
    /// Row length for `slots` action slots.
    pub fn dim(self, slots: usize) -> usize {
        match self {
            Self::Elements => obs_dim(slots),
            Self::Legs | Self::Campaign => slots * LEG_FEATURES + GLOBAL_FEATURES,
        }
    }

    /// Whether a row may have more slots than the scenario has objects (mixed sizes).
    pub fn pads(self) -> bool {
        matches!(self, Self::Legs | Self::Campaign)
    }
}

/// The observation of a chaser at `origin`, ready at `ready_s`, with `visited` done and
/// `valid` the action mask (both of the scenario's length), laid out as `kind` for `slots`
/// action slots (≥ the scenario's objects; only [`Observation::Legs`] pads).
pub fn observe(
    kind: Observation,
    oracle: &LegOracle,
    origin: Origin,
    ready_s: f64,
    visited: &[bool],
    valid: &[bool],
    slots: usize,
) -> Result<Vec<f32>, EnvError> {
    match kind {
        Observation::Elements => observe_elements(oracle, origin, ready_s, visited),
        Observation::Legs => observe_legs(oracle, origin, ready_s, visited, valid, slots),
        Observation::Campaign => Err(EnvError::State(
            "this policy plans campaigns (SPEC §10), not tours: use it on a campaign scenario"
                .into(),
        )),
    }
}

/// The SGP4 (or parking-orbit) state of `o` at `t`, as the observations read it.
pub(crate) fn state_at(oracle: &LegOracle, o: Origin, t: f64) -> Result<StateVector, EnvError> {
    oracle
        .direct_track(o)
        .map_err(|e| EnvError::State(e.to_string()))?
        .state_at(t)
        .map_err(|e| EnvError::State(e.to_string()))
}

/// What the features need of one orbit at the current time.
pub(crate) struct Orbit {
    normal: glam::DVec3,
    position: glam::DVec3,
    pub(crate) raan_rad: f64,
    a_km: f64,
    i_rad: f64,
}

impl Orbit {
    pub(crate) fn of(s: &StateVector) -> Result<Self, EnvError> {
        let el = KeplerElements::from_state(s, MU_EARTH_KM3_S2)
            .map_err(|e| EnvError::State(e.to_string()))?;
        Ok(Self {
            normal: s.angular_momentum().normalize(),
            position: s.position_km,
            raan_rad: el.raan_rad,
            a_km: el.semi_major_axis_km,
            i_rad: el.inclination_rad,
        })
    }

    /// The smallest and the mean plane angle from `self` (orbit `j` of `orbits`) to the other
    /// orbits present, rad (0, 0 when there are none): a cheap look-ahead.
    pub(crate) fn neighbours(&self, j: usize, orbits: &[Option<Orbit>]) -> (f64, f64) {
        let others: Vec<f64> = orbits
            .iter()
            .enumerate()
            .filter(|&(k, _)| k != j)
            .filter_map(|(_, p)| p.as_ref().map(|p| self.plane_angle(p)))
            .collect();
        if others.is_empty() {
            (0.0, 0.0)
        } else {
            (
                others.iter().copied().fold(f64::INFINITY, f64::min),
                others.iter().sum::<f64>() / others.len() as f64,
            )
        }
    }

    pub(crate) fn plane_angle(&self, other: &Orbit) -> f64 {
        self.normal.dot(other.normal).clamp(-1.0, 1.0).acos()
    }

    /// sin and cos of `other`'s phase ahead of `self` in `self`'s plane.
    pub(crate) fn phase(&self, other: &Orbit) -> (f64, f64) {
        let r = self.position.normalize();
        let along = self.normal.cross(r);
        let y = along.dot(other.position);
        let x = r.dot(other.position);
        let norm = x.hypot(y).max(1e-9);
        (y / norm, x / norm)
    }
}

/// The [`Observation::Elements`] observation of a chaser at `origin`, ready at `ready_s`, with
/// `visited` done (see the module docs for the layout and scaling).
pub fn observe_elements(
    oracle: &LegOracle,
    origin: Origin,
    ready_s: f64,
    visited: &[bool],
) -> Result<Vec<f32>, EnvError> {
    {
        let n = oracle.len();
        let t = ready_s;
        let state = |o: Origin| state_at(oracle, o, t);
        let mut obs = Vec::with_capacity(obs_dim(n));
        let mut positions = Vec::with_capacity(n);
        for j in 0..n {
            let s = state(Origin::Object(j))?;
            let el = KeplerElements::from_state(&s, MU_EARTH_KM3_S2)
                .map_err(|e| EnvError::State(e.to_string()))?;
            obs.extend([
                (el.semi_major_axis_km - EARTH_RADIUS_KM) / ALTITUDE_SCALE_KM,
                ECCENTRICITY_SCALE * el.eccentricity,
                el.inclination_rad.sin(),
                el.inclination_rad.cos(),
                el.raan_rad.sin(),
                el.raan_rad.cos(),
                el.arg_periapsis_rad.sin(),
                el.arg_periapsis_rad.cos(),
                el.mean_anomaly_rad.sin(),
                el.mean_anomaly_rad.cos(),
            ]);
            positions.push(s.position_km);
        }
        for p in &positions {
            obs.extend((*p / POSITION_SCALE_KM).to_array());
        }
        obs.extend((state(origin)?.position_km / POSITION_SCALE_KM).to_array());
        obs.extend(visited.iter().map(|&v| if v { 1.0 } else { 0.0 }));
        Ok(obs.into_iter().map(|x| x as f32).collect())
    }
}

fn observe_legs(
    oracle: &LegOracle,
    origin: Origin,
    ready_s: f64,
    visited: &[bool],
    valid: &[bool],
    slots: usize,
) -> Result<Vec<f32>, EnvError> {
    let n = visited.len();
    let t_max = oracle.model().max_leg_duration_s();
    let legs = candidate_legs(oracle, origin, ready_s, valid, n);
    let tau_min = smallest(legs.iter().flatten().map(|l| l.0));
    let dv_min = smallest(legs.iter().flatten().map(|l| l.1));
    let chaser = Orbit::of(&state_at(oracle, origin, ready_s)?)?;
    let orbits = candidate_orbits(oracle, ready_s, &legs)?;

    let mut obs = vec![0f32; Observation::Legs.dim(slots)];
    for j in 0..n {
        let (Some((tau, dv)), Some(o)) = (legs[j], orbits[j].as_ref()) else {
            continue;
        };
        let (near, mean) = o.neighbours(j, &orbits);
        let d_raan = o.raan_rad - chaser.raan_rad;
        let (sin_u, cos_u) = chaser.phase(o);
        let row = [
            (tau - tau_min) / REGRET_SCALE_S,
            tau / t_max,
            (tau / tau_min.max(1e-9) - 1.0).clamp(0.0, 10.0),
            dv.clamp(0.0, 20.0),
            (dv / dv_min.max(1e-9) - 1.0).clamp(0.0, 10.0),
            d_raan.sin(),
            d_raan.cos(),
            sin_u,
            cos_u,
            ((o.a_km - chaser.a_km) / 100.0).clamp(-20.0, 20.0),
            (o.i_rad - chaser.i_rad).to_degrees().clamp(-20.0, 20.0),
            10.0 * chaser.plane_angle(o),
            10.0 * near,
            10.0 * mean,
        ];
        put_row(&mut obs, j, row);
    }
    let done = visited.iter().filter(|&&v| v).count();
    let global = [
        done as f64 / n.max(1) as f64,
        (n - done) as f64 / 10.0,
        if tau_min.is_finite() {
            tau_min / t_max
        } else {
            0.0
        },
    ];
    put_global(&mut obs, slots, global);
    Ok(obs)
}

/// The leg time and Δv from `origin` to each of the first `n` candidates that `valid`
/// allows (None for the others, and where the model has no leg).
fn candidate_legs(
    oracle: &LegOracle,
    origin: Origin,
    ready_s: f64,
    valid: &[bool],
    n: usize,
) -> Vec<Option<(f64, f64)>> {
    let mut legs = vec![None; n];
    for j in (0..n).filter(|&j| valid[j]) {
        if let Ok(Ok(leg)) = oracle.leg(origin, j, ready_s) {
            legs[j] = Some((leg.duration_s(), leg.dv_km_s));
        }
    }
    legs
}

/// The orbit at `ready_s` of each candidate that has a leg (None for the others).
fn candidate_orbits(
    oracle: &LegOracle,
    ready_s: f64,
    legs: &[Option<(f64, f64)>],
) -> Result<Vec<Option<Orbit>>, EnvError> {
    (0..legs.len())
        .map(|j| match legs[j] {
            Some(_) => Orbit::of(&state_at(oracle, Origin::Object(j), ready_s)?).map(Some),
            None => Ok(None),
        })
        .collect()
}

/// The smallest of `values` (infinity when there are none).
fn smallest(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::INFINITY, f64::min)
}

/// Writes candidate `j`'s row of a per-candidate layout ([`Observation::Legs`],
/// [`Observation::Campaign`]) into `obs`.
pub(crate) fn put_row(obs: &mut [f32], j: usize, row: [f64; LEG_FEATURES]) {
    for (slot, x) in obs[j * LEG_FEATURES..(j + 1) * LEG_FEATURES]
        .iter_mut()
        .zip(row)
    {
        // A non-finite feature (a degenerate orbit) must not poison the network.
        *slot = if x.is_finite() { x as f32 } else { 0.0 };
    }
}

/// Writes the global features of a per-candidate layout after its `slots` rows.
pub(crate) fn put_global(obs: &mut [f32], slots: usize, global: [f64; GLOBAL_FEATURES]) {
    let g0 = slots * LEG_FEATURES;
    for (k, x) in global.into_iter().enumerate() {
        obs[g0 + k] = x as f32;
    }
}
