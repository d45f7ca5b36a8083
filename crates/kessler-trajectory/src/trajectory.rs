//! The chaser's path through a flown plan, at any time: what the viewer draws and the exports
//! (OEM, CZML, CSV) write.
//!
//! The chaser is never propagated by itself (SPEC §2): before its first burn it is in the
//! parking orbit; between an arrival and the next departure it co-orbits the object (or the
//! depot) it reached, so its state is that object's SGP4 state; on a leg it flies the
//! two-body arc that starts from the origin's state plus the first impulse. The arc is the
//! leg's Lambert arc, so it ends on the target (the tests check it to within a metre).
//!
//! A fleet ([`Trajectory::fleet`]) has one spacecraft per mission, each flying its mission's
//! events (a mission file's lines: rendezvous, departures, deep-space manoeuvres): with a
//! target from its rendezvous to its departure, and between two impulses under Kepler + J2
//! (the problem's [`kessler_orbits::j2::J2Model`], as the checker flies it). Between missions
//! no spacecraft flies.
//!
//! States are in SGP4's frame, TEME of date, in km and km/s; times are seconds after the
//! scenario's `t0` (UTC, with no leap second inside a plan).

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::propagate::propagate_two_body;
use kessler_planners::fleet::realize::FlownMission;
use kessler_planners::{Dest, Problem};
use kessler_transfers::Leg;
use kessler_transfers::drift_leg::Impulse;

const DAY_S: f64 = 86_400.0;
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
    /// Who flies it: 0 on a tour or a campaign, the mission (0-based) in a fleet.
    pub spacecraft: usize,
    motion: Motion,
}

/// How the spacecraft moves on a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// With the body it is at (`Segment::at`).
    WithBody,
    /// Two-body motion from this state (just after the segment's first burn).
    TwoBody(StateVector),
    /// Kepler + J2 from this state (just after an impulse).
    J2(StateVector),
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
    #[error("no spacecraft flies at {t_s} s: it is between two missions")]
    BetweenMissions { t_s: f64 },
    #[error("mission {mission}, event {event}: {message}")]
    BadEvent {
        mission: usize,
        event: usize,
        message: String,
    },
}

/// One event of a fleet mission, as its mission file has it: the epoch, the spacecraft's state
/// just before it, the impulse just after it, and the target when it is a rendezvous or a
/// departure (`None`: a deep-space manoeuvre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionEvent {
    /// Seconds after `t0`.
    pub t_s: f64,
    pub state: StateVector,
    pub dv_km_s: DVec3,
    /// The target's index in the problem.
    pub object: Option<usize>,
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
                    spacecraft: 0,
                    motion: Motion::WithBody,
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
                spacecraft: 0,
                motion: Motion::TwoBody(depart),
            });
            at = dest.origin();
            since = leg.arrive_s;
        }
        Ok(Self { problem, segments })
    }

    /// The path of a fleet's missions on a fleet `problem` ([`Problem::fleet`]): each
    /// mission's events in order, its spacecraft with a target from a rendezvous to the
    /// departure, under Kepler + J2 between impulses, and with its last target for the stay.
    /// The first event of a mission is a rendezvous (where the launch put it).
    pub fn fleet(
        problem: &'a Problem,
        missions: &[Vec<MissionEvent>],
    ) -> Result<Self, TrajectoryError> {
        let stay_s = problem.rules().service_s;
        let mut segments = Vec::new();
        let mut legs = 0;
        let mut last_end = f64::NEG_INFINITY;
        for (k, events) in missions.iter().enumerate() {
            let mission = mission_segments(problem, k, events, stay_s, &mut legs)?;
            if let Some(first) = mission.first()
                && first.start_s < last_end
            {
                return Err(TrajectoryError::BadEvent {
                    mission: k + 1,
                    event: 1,
                    message: format!(
                        "it starts at {} s, before mission {k} ends ({last_end} s): missions fly one after another",
                        first.start_s
                    ),
                });
            }
            last_end = mission.last().map_or(last_end, |s| s.end_s);
            segments.extend(mission);
        }
        if segments.is_empty() {
            return Err(TrajectoryError::NoLegs);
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
        let k = k.saturating_sub(1);
        // A fleet's path has holes between its missions.
        if self.segments.get(k).is_some_and(|s| t_s > s.end_s) {
            return Err(TrajectoryError::BetweenMissions { t_s });
        }
        Ok(k)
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
        match seg.motion {
            Motion::TwoBody(depart) => {
                propagate_two_body(&depart, t_s - seg.start_s, MU_EARTH_KM3_S2).map_err(|e| {
                    TrajectoryError::NoState {
                        what: "the transfer arc".into(),
                        t_s,
                        reason: e.to_string(),
                    }
                })
            }
            Motion::J2(from) => self.j2_step(&from, seg.start_s, t_s),
            Motion::WithBody => state_of(self.problem, seg.at, t_s),
        }
    }

    /// Kepler + J2 from `from` at `from_s` to `t_s`, in the fleet's field.
    fn j2_step(
        &self,
        from: &StateVector,
        from_s: f64,
        t_s: f64,
    ) -> Result<StateVector, TrajectoryError> {
        let no_state = |reason: String| TrajectoryError::NoState {
            what: "the spacecraft".into(),
            t_s,
            reason,
        };
        let model = self
            .problem
            .fleet_problem()
            .map(|f| f.model)
            .ok_or_else(|| no_state("the problem has no J2 field (it is not a fleet)".into()))?;
        model
            .propagate(from, t_s - from_s)
            .map_err(|e| no_state(e.to_string()))
    }

    /// Each segment sampled evenly at most `step_s` apart, both ends included: what an OEM
    /// segment or a CZML interval holds. Even spacing keeps a Lagrange interpolation of the
    /// samples well conditioned.
    pub fn sample(&self, step_s: f64) -> Result<Vec<SampledSegment>, TrajectoryError> {
        self.segments
            .iter()
            .map(|seg| {
                Ok(SampledSegment {
                    segment: *seg,
                    states: self.sample_segment(seg, step_s)?,
                })
            })
            .collect()
    }

    /// One segment sampled evenly at most `step_s` apart, both ends included.
    pub fn sample_segment(
        &self,
        seg: &Segment,
        step_s: f64,
    ) -> Result<Vec<(f64, StateVector)>, TrajectoryError> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(TrajectoryError::BadStep(step_s));
        }
        let span = seg.end_s - seg.start_s;
        let n = ((span / step_s).ceil() as usize).max(1);
        let times = (0..=n).map(|i| {
            if i == n {
                seg.end_s
            } else {
                seg.start_s + span * i as f64 / n as f64
            }
        });
        let mut states: Vec<(f64, StateVector)> = Vec::with_capacity(n + 1);
        for t in times {
            let state = match (seg.motion, states.last()) {
                // A J2 arc is integrated sample to sample, not from its start each time.
                (Motion::J2(_), Some(&(t_prev, prev))) => self.j2_step(&prev, t_prev, t)?,
                _ => self.state_in(seg, t)?,
            };
            states.push((t, state));
        }
        Ok(states)
    }
}

impl Segment {
    /// A leg's state just after its first burn (`None` for a coast or the parking orbit).
    pub fn depart(&self) -> Option<StateVector> {
        match self.motion {
            Motion::TwoBody(s) | Motion::J2(s) => Some(s),
            Motion::WithBody => None,
        }
    }

    /// Whether the spacecraft flies this segment under Kepler + J2 (a fleet's).
    pub fn is_j2(&self) -> bool {
        matches!(self.motion, Motion::J2(_))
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

/// A mission's events are finite, in time order, at the problem's targets, and begin with a
/// rendezvous: its target, or the event (0-based) that is wrong and why.
fn check_events(problem: &Problem, events: &[MissionEvent]) -> Result<usize, (usize, String)> {
    let Some(first) = events.first() else {
        return Err((0, "the mission has no events".into()));
    };
    let Some(at) = first.object else {
        return Err((
            0,
            "a mission starts at a rendezvous, not a manoeuvre".into(),
        ));
    };
    for (j, e) in events.iter().enumerate() {
        if !(e.t_s.is_finite() && e.state.is_finite() && e.dv_km_s.is_finite()) {
            return Err((j, "its epoch, state or impulse is not finite".into()));
        }
        if e.object.is_some_and(|i| i >= problem.len()) {
            return Err((j, "its target is not one of the problem's".into()));
        }
        if j > 0 && e.t_s < events[j - 1].t_s {
            return Err((
                j,
                format!("its epoch {} s is before the event before it", e.t_s),
            ));
        }
    }
    Ok(at)
}

/// One fleet mission's segments (`spacecraft` `k`); `legs` counts the transfers before it.
fn mission_segments(
    problem: &Problem,
    k: usize,
    events: &[MissionEvent],
    stay_s: f64,
    legs: &mut usize,
) -> Result<Vec<Segment>, TrajectoryError> {
    let bad = |event: usize, message: String| TrajectoryError::BadEvent {
        mission: k + 1,
        event: event + 1,
        message,
    };
    let mut at = check_events(problem, events).map_err(|(j, m)| bad(j, m))?;
    let mut segments = Vec::with_capacity(2 * events.len());
    let mut to = None;
    // The transfer a coast follows: this mission's last, none at its first target.
    let first_leg = *legs;
    let before = |legs: usize| (legs > first_leg).then(|| legs - 1);
    for (j, pair) in events.windows(2).enumerate() {
        let (a, b) = (&pair[0], &pair[1]);
        let with = a.object.is_some() && a.object == b.object && to.is_none();
        if !with && to.is_none() {
            // A departure: the transfer goes to the next rendezvous with another target.
            let next = events[j + 1..]
                .iter()
                .find_map(|e| e.object.filter(|&i| i != at));
            to =
                Some(next.ok_or_else(|| bad(j, "a departure with no rendezvous after it".into()))?);
        }
        if b.t_s > a.t_s {
            segments.push(Segment {
                kind: if with {
                    SegmentKind::Coast
                } else {
                    SegmentKind::Leg
                },
                start_s: a.t_s,
                end_s: b.t_s,
                at: Origin::Object(at),
                to: to.filter(|_| !with).map(Dest::Object),
                leg: if with { before(*legs) } else { Some(*legs) },
                spacecraft: k,
                motion: if with {
                    Motion::WithBody
                } else {
                    Motion::J2(StateVector::new(
                        a.state.position_km,
                        a.state.velocity_km_s + a.dv_km_s,
                    ))
                },
            });
        }
        if let (Some(i), Some(dest)) = (b.object, to)
            && i == dest
        {
            at = dest;
            to = None;
            *legs += 1;
        }
    }
    let end = events[events.len() - 1].t_s;
    if stay_s > 0.0 {
        segments.push(Segment {
            kind: SegmentKind::Coast,
            start_s: end,
            end_s: end + stay_s,
            at: Origin::Object(at),
            to: None,
            leg: before(*legs),
            spacecraft: k,
            motion: Motion::WithBody,
        });
    }
    Ok(segments)
}

/// A flown fleet mission's events, as its mission file lists them: the first rendezvous (where
/// the launch put it: no impulse), then each transfer's departure, deep-space manoeuvres and
/// rendezvous.
pub fn flown_events(problem: &Problem, mission: &FlownMission) -> Vec<MissionEvent> {
    let Some(fleet) = problem.fleet_problem() else {
        return Vec::new();
    };
    let t0_day = fleet.rules.window_start_day;
    let at = |day: f64| (day - t0_day) * DAY_S;
    let mut events = Vec::with_capacity(1 + 4 * mission.legs.len());
    if let (Some(&first), Some(&day)) = (mission.targets.first(), mission.arrivals_day.first()) {
        events.push(MissionEvent {
            t_s: at(day),
            state: fleet.targets[first].state_at_day(&fleet.model, day),
            dv_km_s: DVec3::ZERO,
            object: Some(first),
        });
    }
    for (k, leg) in mission.legs.iter().enumerate() {
        let event = |i: &Impulse, object: Option<usize>| MissionEvent {
            t_s: at(i.epoch_day),
            state: i.state,
            dv_km_s: i.dv_km_s,
            object,
        };
        events.push(event(&leg.depart, mission.targets.get(k).copied()));
        events.push(event(&leg.raise, None));
        events.push(event(&leg.dsm, None));
        events.push(event(&leg.arrive, mission.targets.get(k + 1).copied()));
    }
    events
}
