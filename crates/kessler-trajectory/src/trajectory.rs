//! The chaser's path through a flown plan, at any time: what the viewer draws and the exports
//! (OEM, CZML, CSV) write.
//!
//! The chaser is never propagated by itself (SPEC §2): before its first burn it is in the
//! parking orbit; between an arrival and the next departure it co-orbits the object (or the
//! depot) it reached, so its state is that object's SGP4 state; on a leg it flies the
//! two-body arc that starts from the origin's state plus the first impulse. The arc is the
//! leg's Lambert arc, so it ends on the target (the tests check it to within a metre).
//!
//! States are in SGP4's frame, TEME of date, in km and km/s; times are seconds after the
//! scenario's `t0` (UTC, with no leap second inside a plan).

use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::propagate::propagate_two_body;
use kessler_planners::{Dest, Problem};
use kessler_transfers::Leg;
use kessler_transfers::oracle::Origin;

/// What the chaser does during one [`Segment`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// In the parking orbit, before the first burn.
    Parking,
    /// With an object or the depot it reached: its service (or refuel) time, then the wait
    /// for the next departure.
    Coast,
    /// A transfer arc between two burns.
    Leg,
}

impl SegmentKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Parking => "parking",
            Self::Coast => "coast",
            Self::Leg => "leg",
        }
    }
}

/// One smooth piece of the chaser's path: no impulse inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    /// Seconds after `t0`.
    pub start_s: f64,
    pub end_s: f64,
    /// The orbit the chaser is in (a coast, the parking orbit), or a leg's origin.
    pub at: Origin,
    /// A leg's destination.
    pub to: Option<Dest>,
    /// The leg (0-based, in flight order) that a leg segment flies, or a coast follows.
    pub leg: Option<usize>,
    /// A leg's state just after its first burn.
    depart: Option<StateVector>,
}

/// Why a path could not be made or sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("the plan has no legs: there is no path to show or export")]
    NoLegs,
    #[error("time {t_s} s is outside the plan's path [0, {end_s}] s")]
    OutOfRange { t_s: f64, end_s: f64 },
    #[error("the step must be a positive number of seconds (got {0})")]
    BadStep(f64),
    #[error("{what} has no state at {t_s} s: {reason}")]
    NoState {
        what: String,
        t_s: f64,
        reason: String,
    },
}

/// The chaser's path through a list of flown stops (a [`kessler_planners::Flight`]'s or a
/// plan's), from `t0` to the last arrival.
#[derive(Debug)]
pub struct Trajectory<'a> {
    problem: &'a Problem,
    segments: Vec<Segment>,
}

impl<'a> Trajectory<'a> {
    /// The path of `stops` on `problem`. Zero-length pieces (a departure at `t0`, a departure
    /// at the arrival) are left out.
    pub fn new(problem: &'a Problem, stops: &[(Dest, Leg)]) -> Result<Self, TrajectoryError> {
        if stops.is_empty() {
            return Err(TrajectoryError::NoLegs);
        }
        let mut segments = Vec::with_capacity(2 * stops.len() + 1);
        let mut at = Origin::Parking;
        let mut since = 0.0;
        for (k, (dest, leg)) in stops.iter().enumerate() {
            if leg.depart_s > since {
                segments.push(Segment {
                    kind: if k == 0 {
                        SegmentKind::Parking
                    } else {
                        SegmentKind::Coast
                    },
                    start_s: since,
                    end_s: leg.depart_s,
                    at,
                    to: None,
                    leg: k.checked_sub(1),
                    depart: None,
                });
            }
            let mut depart = state_of(problem, at, leg.depart_s)?;
            depart.velocity_km_s += leg.dv_depart_km_s;
            segments.push(Segment {
                kind: SegmentKind::Leg,
                start_s: leg.depart_s,
                end_s: leg.arrive_s,
                at,
                to: Some(*dest),
                leg: Some(k),
                depart: Some(depart),
            });
            at = dest.origin();
            since = leg.arrive_s;
        }
        Ok(Self { problem, segments })
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The last arrival, s after `t0`: where the path ends.
    pub fn end_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.end_s)
    }

    /// The segment the chaser is in at `t_s`: at a burn, the one that starts there.
    pub fn segment_at(&self, t_s: f64) -> Result<usize, TrajectoryError> {
        let end_s = self.end_s();
        if !(0.0..=end_s).contains(&t_s) {
            return Err(TrajectoryError::OutOfRange { t_s, end_s });
        }
        let k = self.segments.partition_point(|s| s.start_s <= t_s);
        Ok(k.saturating_sub(1))
    }

    /// The chaser's state at `t_s` (at a burn, just after it; at the last arrival, the
    /// target's).
    pub fn state_at(&self, t_s: f64) -> Result<StateVector, TrajectoryError> {
        let k = self.segment_at(t_s)?;
        let seg = &self.segments[k];
        if t_s == seg.end_s && seg.kind == SegmentKind::Leg && k + 1 == self.segments.len() {
            // The path ends at the rendezvous: the chaser has the target's velocity.
            if let Some(to) = seg.to {
                return state_of(self.problem, to.origin(), t_s);
            }
        }
        self.state_in(seg, t_s)
    }

    /// The state at `t_s` on one segment (its end included: a leg's end is the arc's state
    /// before the second burn).
    pub fn state_in(&self, seg: &Segment, t_s: f64) -> Result<StateVector, TrajectoryError> {
        match seg.depart {
            Some(depart) => propagate_two_body(&depart, t_s - seg.start_s, MU_EARTH_KM3_S2)
                .map_err(|e| TrajectoryError::NoState {
                    what: "the transfer arc".into(),
                    t_s,
                    reason: e.to_string(),
                }),
            None => state_of(self.problem, seg.at, t_s),
        }
    }

    /// Each segment sampled evenly at most `step_s` apart, both ends included: what an OEM
    /// segment or a CZML interval holds. Even spacing keeps a Lagrange interpolation of the
    /// samples well conditioned.
    pub fn sample(&self, step_s: f64) -> Result<Vec<SampledSegment>, TrajectoryError> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(TrajectoryError::BadStep(step_s));
        }
        self.segments
            .iter()
            .map(|seg| {
                let span = seg.end_s - seg.start_s;
                let n = ((span / step_s).ceil() as usize).max(1);
                let states = (0..=n)
                    .map(|i| {
                        let t = if i == n {
                            seg.end_s
                        } else {
                            seg.start_s + span * i as f64 / n as f64
                        };
                        self.state_in(seg, t).map(|s| (t, s))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(SampledSegment {
                    segment: *seg,
                    states,
                })
            })
            .collect()
    }
}

impl Segment {
    /// A leg's state just after its first burn (`None` for a coast or the parking orbit).
    pub fn depart(&self) -> Option<StateVector> {
        self.depart
    }
}

/// How exports and the viewer name a body: `parking`, `depot`, or the object's NORAD id.
pub fn origin_name(problem: &Problem, at: Origin) -> String {
    match at {
        Origin::Parking => "parking".into(),
        Origin::Depot => "depot".into(),
        Origin::Object(i) => problem
            .objects()
            .get(i)
            .map_or_else(|| format!("object {i}"), |o| o.norad.to_string()),
    }
}

/// A segment and its samples: (s after `t0`, state).
#[derive(Debug, Clone)]
pub struct SampledSegment {
    pub segment: Segment,
    pub states: Vec<(f64, StateVector)>,
}

/// Where a body of the problem is at `t_s`: an object's SGP4 state, the parking or depot
/// orbit's.
pub fn state_of(problem: &Problem, at: Origin, t_s: f64) -> Result<StateVector, TrajectoryError> {
    let what = || match at {
        Origin::Parking => "the parking orbit".to_string(),
        Origin::Depot => "the depot".to_string(),
        Origin::Object(i) => problem
            .objects()
            .get(i)
            .map_or_else(|| format!("object {i}"), |o| format!("NORAD {}", o.norad)),
    };
    let track = problem
        .direct_track(at)
        .map_err(|e| TrajectoryError::NoState {
            what: what(),
            t_s,
            reason: e.to_string(),
        })?;
    track.state_at(t_s).map_err(|e| TrajectoryError::NoState {
        what: what(),
        t_s,
        reason: e.to_string(),
    })
}
