//! Where a body is at any time of a scenario, in seconds after the scenario's `t0`.
//!
//! The chaser is never propagated by itself (SPEC §2): in the parking orbit it follows the
//! circular two-body motion of [`ParkingOrbit`]; after a rendezvous it co-orbits the object, so
//! its track *is* the object's SGP4 track.

use std::sync::OnceLock;

use chrono::{DateTime, Utc};
use glam::DVec3;
use kessler_orbits::{Ephemeris, ParkingOrbit, PropagationError, StateVector};

/// A state source over scenario time (seconds after `t0`).
pub trait Track: Send + Sync {
    fn state_at(&self, t_s: f64) -> Result<StateVector, PropagationError>;
}

impl Track for ParkingOrbit {
    fn state_at(&self, t_s: f64) -> Result<StateVector, PropagationError> {
        if !t_s.is_finite() {
            return Err(PropagationError::TimeOutOfRange);
        }
        Ok(ParkingOrbit::state_at(self, t_s))
    }
}

/// An object's SGP4 ephemeris seen from a scenario epoch `t0`: every call runs SGP4.
#[derive(Debug, Clone)]
pub struct Sgp4Track {
    ephemeris: Ephemeris,
    /// Minutes from the element epoch to `t0`.
    t0_minutes: f64,
}

impl Sgp4Track {
    pub fn new(ephemeris: Ephemeris, t0: &DateTime<Utc>) -> Result<Self, PropagationError> {
        let t0_minutes = ephemeris.minutes_since_epoch(t0)?;
        Ok(Self {
            ephemeris,
            t0_minutes,
        })
    }
}

impl Track for Sgp4Track {
    fn state_at(&self, t_s: f64) -> Result<StateVector, PropagationError> {
        self.ephemeris
            .state_at_minutes(self.t0_minutes + t_s / 60.0)
    }
}

/// Sample spacing of [`TabulatedTrack`], s. Six-point Lagrange interpolation of SGP4 LEO
/// states at this spacing agrees with SGP4 to a few cm and < 0.1 mm/s (measured in the tests;
/// a leg's Δv moves by far less than 1 mm/s). The spacing trades that against SGP4 calls:
/// building the tables is most of a cold greedy plan.
/// Position and velocity are interpolated separately: SGP4's velocity is not exactly the
/// derivative of its position (short-period terms), so a Hermite scheme that treats it as one
/// is off by ~0.1 m/s.
pub const TABLE_STEP_S: f64 = 90.0;
/// Grid intervals per lazily built chunk (one hour).
const CHUNK_SAMPLES: usize = 40;
const CHUNK_S: f64 = TABLE_STEP_S * CHUNK_SAMPLES as f64;
/// Extra samples kept before and after each chunk so that every interval has its six nodes.
const PAD_BEFORE: usize = 2;
const PAD_AFTER: usize = 3;
/// Span covered by tables after `t0`; beyond it (or before `t0`) SGP4 is called directly.
pub const TABLE_SPAN_S: f64 = 30.0 * 86_400.0;

type Chunk = Result<Box<[StateVector]>, PropagationError>;

/// An SGP4 track with states precomputed on a uniform grid and interpolated. Chunks of one hour
/// are computed on first use, so a track costs nothing where a scenario never looks.
/// Thread-safe: chunks are `OnceLock`s.
pub struct TabulatedTrack {
    direct: Box<dyn Track>,
    chunks: Box<[OnceLock<Chunk>]>,
}

impl std::fmt::Debug for TabulatedTrack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TabulatedTrack").finish_non_exhaustive()
    }
}

impl TabulatedTrack {
    pub fn new(direct: Sgp4Track) -> Self {
        Self::of(Box::new(direct))
    }

    /// The table of any track: an SGP4 ephemeris, a GTOC9 debris's secular-J2 motion (a
    /// fleet's targets, `kessler_planners::fleet`), a synthetic orbit.
    pub fn of(direct: Box<dyn Track>) -> Self {
        let n = (TABLE_SPAN_S / CHUNK_S).ceil() as usize;
        Self {
            direct,
            chunks: (0..n).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The track the table samples (SGP4 itself for a catalog object): cheaper for a few
    /// scattered times than building table chunks.
    pub fn direct(&self) -> &dyn Track {
        self.direct.as_ref()
    }

    fn chunk(&self, index: usize) -> &Chunk {
        self.chunks[index].get_or_init(|| {
            let start = index as f64 * CHUNK_S;
            (0..PAD_BEFORE + CHUNK_SAMPLES + PAD_AFTER + 1)
                .map(|k| {
                    self.direct
                        .state_at(start + (k as f64 - PAD_BEFORE as f64) * TABLE_STEP_S)
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Vec::into_boxed_slice)
        })
    }
}

/// Six-point Lagrange weights for nodes at −2..=3 (in grid units) evaluated at `s` ∈ [0, 1).
/// w_j = Π_{m≠j} d_m / Π_{m≠j} (x_j − x_m), the products from prefix and suffix products (no
/// division: every state of every leg goes through here).
fn lagrange6(s: f64) -> [f64; 6] {
    let d = [s + 2.0, s + 1.0, s, s - 1.0, s - 2.0, s - 3.0];
    /// 1 / Π_{m≠j} (x_j − x_m).
    const INVERSE_DENOM: [f64; 6] = [
        -1.0 / 120.0,
        1.0 / 24.0,
        -1.0 / 12.0,
        1.0 / 12.0,
        -1.0 / 24.0,
        1.0 / 120.0,
    ];
    let mut prefix = [1.0; 6];
    for j in 1..6 {
        prefix[j] = prefix[j - 1] * d[j - 1];
    }
    let mut w = [0.0; 6];
    let mut suffix = 1.0;
    for j in (0..6).rev() {
        w[j] = prefix[j] * suffix * INVERSE_DENOM[j];
        suffix *= d[j];
    }
    w
}

impl Track for TabulatedTrack {
    fn state_at(&self, t_s: f64) -> Result<StateVector, PropagationError> {
        if !(0.0..TABLE_SPAN_S).contains(&t_s) {
            return self.direct.state_at(t_s);
        }
        let index = (t_s / CHUNK_S) as usize;
        let samples = match self.chunk(index) {
            Ok(s) => s,
            // A chunk with a failing sample (e.g. decay inside the hour): ask SGP4 directly so
            // the error (or a good state before it) is exact.
            Err(_) => return self.direct.state_at(t_s),
        };
        let local = t_s - index as f64 * CHUNK_S;
        let k = ((local / TABLE_STEP_S) as usize).min(CHUNK_SAMPLES - 1);
        let s = (local - k as f64 * TABLE_STEP_S) / TABLE_STEP_S;
        let w = lagrange6(s);
        // Node j of interval k is sample k + j of the padded chunk (j = 0 ↔ grid offset −2).
        let nodes = &samples[k..k + 6];
        let mut state = StateVector {
            position_km: DVec3::ZERO,
            velocity_km_s: DVec3::ZERO,
        };
        for (wj, n) in w.iter().zip(nodes) {
            state.position_km += *wj * n.position_km;
            state.velocity_km_s += *wj * n.velocity_km_s;
        }
        Ok(state)
    }
}
