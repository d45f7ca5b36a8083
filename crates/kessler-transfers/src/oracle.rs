//! The leg oracle of one scenario: every object's track precomputed lazily on a grid, and legs
//! cached by (origin, target, ready time), so planners and the RL environment ask for legs
//! cheaply and from many threads at once.

use std::collections::HashMap;
use std::hash::{BuildHasher, Hash};
use std::sync::{Arc, Mutex};

use chrono::{DateTime, Utc};
use kessler_orbits::{CatalogObject, NoradId, ParkingOrbit, PropagationError};

use crate::model::{Leg, LegError, ModelParamError, TransferModel};
use crate::phasing::DriftingOrbit;
use crate::track::{Sgp4Track, TabulatedTrack, Track};

/// Where the chaser is when it is ready to leave (and, for [`LegOracle::leg_between`], where a
/// leg goes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Origin {
    /// In the parking orbit (only before the first leg).
    Parking,
    /// Co-orbiting object `i` of the oracle (index, not NORAD id).
    Object(usize),
    /// In the refuelling depot's orbit (campaigns with a depot, SPEC §10).
    Depot,
}

/// A circular orbit the chaser can wait in: two-body (SPEC §3) or drifting with J2 (SPEC §10),
/// as the transfer model says.
#[derive(Debug, Clone, Copy, PartialEq)]
enum CircleTrack {
    TwoBody(ParkingOrbit),
    Drifting(DriftingOrbit),
}

impl CircleTrack {
    fn new(orbit: ParkingOrbit, drifting: bool) -> Self {
        if drifting {
            Self::Drifting(DriftingOrbit(orbit))
        } else {
            Self::TwoBody(orbit)
        }
    }

    fn as_track(&self) -> &dyn Track {
        match self {
            Self::TwoBody(o) => o,
            Self::Drifting(o) => o,
        }
    }
}

/// An object of the scenario as the oracle sees it.
#[derive(Debug)]
pub struct OracleObject {
    pub norad: NoradId,
    pub name: Option<String>,
    pub track: TabulatedTrack,
}

#[derive(Debug, thiserror::Error)]
pub enum OracleError {
    #[error("object {norad}: {error}")]
    Propagation {
        norad: NoradId,
        error: PropagationError,
    },
    #[error("object index {index} out of range (the scenario has {len} objects)")]
    BadIndex { index: usize, len: usize },
    #[error("the scenario has no refuelling depot")]
    NoDepot,
    #[error("a leg cannot go to the parking orbit")]
    ToParking,
    #[error(transparent)]
    Model(#[from] ModelParamError),
}

const SHARDS: usize = 16;
type CacheKey = (Origin, Origin, u64);
type Shard = Mutex<HashMap<CacheKey, Result<Leg, LegError>>>;
type BoundShard = Mutex<HashMap<CacheKey, f64>>;

/// Legs of one scenario. `Sync`: share it by reference across rayon tasks.
pub struct LegOracle {
    t0: DateTime<Utc>,
    parking: ParkingOrbit,
    parking_track: CircleTrack,
    depot: Option<(ParkingOrbit, CircleTrack)>,
    objects: Vec<OracleObject>,
    model: Arc<dyn TransferModel>,
    cache: Box<[Shard]>,
    bounds: Box<[BoundShard]>,
    hasher: std::hash::RandomState,
}

impl std::fmt::Debug for LegOracle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LegOracle")
            .field("t0", &self.t0)
            .field("parking", &self.parking)
            .field("objects", &self.objects.len())
            .field("model", &self.model.name())
            .finish()
    }
}

impl LegOracle {
    pub fn new(
        t0: DateTime<Utc>,
        parking: ParkingOrbit,
        objects: &[&CatalogObject],
        model: Arc<dyn TransferModel>,
    ) -> Result<Self, OracleError> {
        // Every entry point builds an oracle, so a model with a bad parameter stops here.
        model.validate()?;
        let objects = objects
            .iter()
            .map(|o| {
                let direct = Sgp4Track::new(o.ephemeris.clone(), &t0).map_err(|error| {
                    OracleError::Propagation {
                        norad: o.norad,
                        error,
                    }
                })?;
                Ok(OracleObject {
                    norad: o.norad,
                    name: o.name.clone(),
                    track: TabulatedTrack::new(direct),
                })
            })
            .collect::<Result<Vec<_>, OracleError>>()?;
        Ok(Self::from_objects(t0, parking, objects, model))
    }

    /// An oracle over objects with any track (GTOC9's debris, synthetic orbits); the model is
    /// validated as in [`LegOracle::new`].
    pub fn with_objects(
        t0: DateTime<Utc>,
        parking: ParkingOrbit,
        objects: Vec<OracleObject>,
        model: Arc<dyn TransferModel>,
    ) -> Result<Self, OracleError> {
        model.validate()?;
        Ok(Self::from_objects(t0, parking, objects, model))
    }

    fn from_objects(
        t0: DateTime<Utc>,
        parking: ParkingOrbit,
        objects: Vec<OracleObject>,
        model: Arc<dyn TransferModel>,
    ) -> Self {
        Self {
            t0,
            parking,
            parking_track: CircleTrack::new(parking, model.chaser_drifts()),
            depot: None,
            objects,
            model,
            cache: (0..SHARDS).map(|_| Mutex::new(HashMap::new())).collect(),
            bounds: (0..SHARDS).map(|_| Mutex::new(HashMap::new())).collect(),
            hasher: std::hash::RandomState::new(),
        }
    }

    /// The oracle with a refuelling depot in `orbit` ([`Origin::Depot`]); it drifts as the
    /// parking orbit does.
    pub fn with_depot(mut self, orbit: ParkingOrbit) -> Self {
        self.depot = Some((orbit, CircleTrack::new(orbit, self.model.chaser_drifts())));
        for shard in self.cache.iter() {
            lock(shard).clear();
        }
        for shard in self.bounds.iter() {
            lock(shard).clear();
        }
        self
    }

    /// The depot's orbit, if the scenario has one.
    pub fn depot(&self) -> Option<&ParkingOrbit> {
        self.depot.as_ref().map(|d| &d.0)
    }

    pub fn t0(&self) -> DateTime<Utc> {
        self.t0
    }

    pub fn parking(&self) -> &ParkingOrbit {
        &self.parking
    }

    pub fn model(&self) -> &dyn TransferModel {
        self.model.as_ref()
    }

    pub fn objects(&self) -> &[OracleObject] {
        &self.objects
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The objects without a valid SGP4 state `t_s` after `t0` (decayed, or their elements
    /// invalid there), with why: no leg can reach them then.
    pub fn unavailable_at(&self, t_s: f64) -> Vec<(NoradId, PropagationError)> {
        self.objects
            .iter()
            .filter_map(|o| o.track.direct().state_at(t_s).err().map(|e| (o.norad, e)))
            .collect()
    }

    /// Index of the object with this NORAD id.
    pub fn index_of(&self, norad: NoradId) -> Option<usize> {
        self.objects.iter().position(|o| o.norad == norad)
    }

    /// The untabulated track at an origin (SGP4 itself for an object): for a few scattered
    /// times, such as observations, where building table chunks would cost more.
    pub fn direct_track(&self, origin: Origin) -> Result<&dyn Track, OracleError> {
        match origin {
            Origin::Parking => Ok(self.parking_track.as_track()),
            Origin::Depot => self.depot_track(),
            Origin::Object(i) => {
                self.objects
                    .get(i)
                    .map(|o| o.track.direct())
                    .ok_or(OracleError::BadIndex {
                        index: i,
                        len: self.objects.len(),
                    })
            }
        }
    }

    /// The chaser's track at an origin.
    pub fn track(&self, origin: Origin) -> Result<&dyn Track, OracleError> {
        match origin {
            Origin::Parking => Ok(self.parking_track.as_track()),
            Origin::Depot => self.depot_track(),
            Origin::Object(i) => {
                self.objects
                    .get(i)
                    .map(|o| &o.track as &dyn Track)
                    .ok_or(OracleError::BadIndex {
                        index: i,
                        len: self.objects.len(),
                    })
            }
        }
    }

    fn depot_track(&self) -> Result<&dyn Track, OracleError> {
        self.depot
            .as_ref()
            .map(|d| d.1.as_track())
            .ok_or(OracleError::NoDepot)
    }

    /// The model's leg from `origin` to object `to` for a chaser ready at `ready_s` (cached).
    pub fn leg(
        &self,
        origin: Origin,
        to: usize,
        ready_s: f64,
    ) -> Result<Result<Leg, LegError>, OracleError> {
        self.leg_between(origin, Origin::Object(to), ready_s)
    }

    /// The model's lower bound on the Δv of the leg from `origin` to `to` (an object or the
    /// depot) for a chaser ready at `ready_s`: [`TransferModel::dv_lower_bound_km_s`], cached.
    pub fn dv_lower_bound_km_s(
        &self,
        origin: Origin,
        to: Origin,
        ready_s: f64,
    ) -> Result<f64, OracleError> {
        if to == Origin::Parking {
            return Err(OracleError::ToParking);
        }
        // SGP4 itself, not the tables: the bound samples a track every quarter hour over two
        // days, which would build every hour's table chunk (46 SGP4 calls each) for pairs it
        // then rejects.
        let target = self.direct_track(to)?;
        let chaser = self.direct_track(origin)?;
        let key = (origin, to, ready_s.to_bits());
        let shard = &self.bounds[(self.hasher.hash_one(key) as usize) % SHARDS];
        if let Some(hit) = lock(shard).get(&key) {
            return Ok(*hit);
        }
        let bound = self.model.dv_lower_bound_km_s(chaser, target, ready_s);
        lock(shard).insert(key, bound);
        Ok(bound)
    }

    /// The model's leg from `origin` to `to` (an object or the depot) for a chaser ready at
    /// `ready_s` (cached).
    pub fn leg_between(
        &self,
        origin: Origin,
        to: Origin,
        ready_s: f64,
    ) -> Result<Result<Leg, LegError>, OracleError> {
        if to == Origin::Parking {
            return Err(OracleError::ToParking);
        }
        let target = self.track(to)?;
        let chaser = self.track(origin)?;
        let key = (origin, to, ready_s.to_bits());
        let shard = &self.cache[(self.hasher.hash_one(key) as usize) % SHARDS];
        if let Some(hit) = lock(shard).get(&key) {
            return Ok(*hit);
        }
        // Computed outside the lock: two threads may race to the same leg, both get the same
        // answer (the model is a pure function), one insert wins.
        let leg = self.model.leg(chaser, target, ready_s);
        lock(shard).insert(key, leg);
        Ok(leg)
    }

    /// Number of cached legs (for diagnostics and tests).
    pub fn cached_legs(&self) -> usize {
        self.cache.iter().map(|s| lock(s).len()).sum()
    }
}

fn lock<K: Hash + Eq, V>(m: &Mutex<HashMap<K, V>>) -> std::sync::MutexGuard<'_, HashMap<K, V>> {
    // A panic while holding the lock cannot leave the map inconsistent (insert is atomic from
    // our side), so a poisoned lock is still usable.
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{MinTimeModel, PaperModel};

    #[test]
    fn models_describe_themselves_and_the_oracle_validates_them() {
        let paper = PaperModel::default();
        let min_time = MinTimeModel::default();
        assert!(!paper.is_fifo() && min_time.is_fifo());
        assert_eq!(paper.min_leg_duration_s(), paper.tau_min_s);
        assert_eq!(min_time.min_leg_duration_s(), min_time.tau_min_s);
        assert!(paper.validate().is_ok() && min_time.validate().is_ok());

        let parking = ParkingOrbit::new(700.0, 86.4, 0.0, 0.0).unwrap();
        let t0 = DateTime::<Utc>::UNIX_EPOCH;
        let bad = PaperModel {
            tau_step_s: 0.0,
            ..PaperModel::default()
        };
        let e = LegOracle::new(t0, parking, &[], Arc::new(bad)).unwrap_err();
        assert!(
            matches!(e, OracleError::Model(ref m) if m.field == "tau_step_s"),
            "{e}"
        );
        let bad = MinTimeModel {
            refine_tolerance_s: f64::NAN,
            ..MinTimeModel::default()
        };
        let e = LegOracle::new(t0, parking, &[], Arc::new(bad)).unwrap_err();
        assert!(e.to_string().contains("refine_tolerance_s"), "{e}");
        assert!(LegOracle::new(t0, parking, &[], Arc::new(paper)).is_ok());
    }
}
