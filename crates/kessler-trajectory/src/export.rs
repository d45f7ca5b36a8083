//! A plan's trajectory in the formats other tools read (`kessler export`): CCSDS OEM 2.0 (KVN)
//! for GMAT, STK, Orekit; CZML for Cesium; CSV of sampled states.
//!
//! Frames and times (docs/exports.md): OEM and CSV states are in TEME of date, the frame SGP4
//! gives, in km and km/s, with `REF_FRAME = TEME`; CZML positions are Earth-fixed (Cesium's
//! `FIXED`), rotated from TEME by GMST ([`kessler_orbits::frames`]), in metres. Every epoch is
//! UTC, as the TLEs' and the scenario's, and a plan holds no leap second.
//!
//! Each smooth piece of the path is its own OEM segment and CZML interval: the parking orbit,
//! each leg's arc, each stay with an object. The impulses sit on the boundaries, so no reader
//! interpolates across a burn.

use std::fmt::Write as _;

use chrono::{DateTime, Utc};
use kessler_orbits::frames::teme_to_pef;
use kessler_orbits::time::add_seconds;
use kessler_planners::{Dest, Problem};
use kessler_transfers::oracle::Origin;
use serde_json::{Value, json};

use crate::trajectory::{
    SampledSegment, Segment, SegmentKind, Trajectory, TrajectoryError, origin_name, state_of,
};

/// The formats of `kessler export --format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    Oem,
    Czml,
    Csv,
}

impl ExportFormat {
    pub const NAMES: [&'static str; 3] = ["oem", "czml", "csv"];

    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "oem" => Some(Self::Oem),
            "czml" => Some(Self::Czml),
            "csv" => Some(Self::Csv),
            _ => None,
        }
    }
}

/// The default and the limits of `--step-s`.
pub const DEFAULT_STEP_S: f64 = 60.0;
pub const MIN_STEP_S: f64 = 1.0;
pub const MAX_STEP_S: f64 = 86_400.0;
/// The OEM's interpolation degree (fewer where a segment has fewer states): Lagrange of degree
/// 7 over 60-s samples reproduces the states to well under a metre (the Python tests measure
/// it with the `oem` package).
pub const OEM_INTERPOLATION_DEGREE: usize = 7;
/// CZML's Lagrange degree (Cesium's usual choice for orbits).
const CZML_INTERPOLATION_DEGREE: usize = 5;

/// The most states one export writes (about 600 MB of OEM or CSV): a finer step is refused
/// before any work, with the step that fits.
pub const MAX_SAMPLES: f64 = 5e6;
/// CZML samples the visited objects at least this far apart (Cesium interpolates them).
const CZML_OBJECT_STEP_S: f64 = 60.0;

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    #[error("--step-s must be in [{MIN_STEP_S}, {MAX_STEP_S}] s (got {})", kessler_orbits::display::shown(*.0))]
    Step(f64),
    #[error(
        "--step-s {step_s} would write {samples:.0} states (more than {MAX_SAMPLES:.0}); give --step-s {fits} or more"
    )]
    TooLarge {
        step_s: f64,
        samples: f64,
        fits: f64,
    },
    #[error("{t_s} s after t0 is not a representable UTC instant")]
    Time { t_s: f64 },
}

/// What an export says of the plan besides its path.
#[derive(Debug, Clone)]
pub struct ExportMeta<'a> {
    /// The planner's label (the plan's `planner`), or a name for a scored sequence.
    pub planner: &'a str,
    /// Where the plan came from (a file name), for the OEM and CZML comments.
    pub source: &'a str,
}

/// One plan's path in `format`, sampled at most `step_s` apart.
pub fn export(
    format: ExportFormat,
    problem: &Problem,
    trajectory: &Trajectory,
    meta: &ExportMeta,
    step_s: f64,
) -> Result<String, ExportError> {
    check_step(step_s)?;
    let samples = estimated_samples(format, trajectory, step_s);
    if samples > MAX_SAMPLES {
        let fits = (step_s * samples / MAX_SAMPLES).ceil();
        return Err(ExportError::TooLarge {
            step_s,
            samples,
            fits,
        });
    }
    let sampled = trajectory.sample(step_s)?;
    let t0 = problem.t0();
    match format {
        ExportFormat::Oem => oem(problem, &sampled, &t0, meta),
        ExportFormat::Czml => czml(problem, trajectory, &sampled, &t0, meta, step_s),
        ExportFormat::Csv => csv(problem, &sampled, &t0),
    }
}

/// `--step-s` within [[`MIN_STEP_S`], [`MAX_STEP_S`]] (NaN is not).
pub fn check_step(step_s: f64) -> Result<(), ExportError> {
    if (MIN_STEP_S..=MAX_STEP_S).contains(&step_s) {
        Ok(())
    } else {
        Err(ExportError::Step(step_s))
    }
}

/// The states an export of `trajectory` at `step_s` holds (CZML: the visited objects' too).
fn estimated_samples(format: ExportFormat, trajectory: &Trajectory, step_s: f64) -> f64 {
    let path: f64 = trajectory
        .segments()
        .iter()
        .map(|s| ((s.end_s - s.start_s) / step_s).ceil().max(1.0) + 1.0)
        .sum();
    match format {
        ExportFormat::Czml => {
            let spans = spacecraft_spans(trajectory);
            let objects: f64 = visited_objects(trajectory)
                .iter()
                .map(|&(_, k)| {
                    let (start, end) = spans.get(k).map_or((0.0, 0.0), |s| (s.1, s.2));
                    ((end - start) / step_s.max(CZML_OBJECT_STEP_S)).ceil()
                })
                .sum();
            path + objects
        }
        _ => path,
    }
}

/// The objects the plan visits, each with the spacecraft that visits it, in visiting order.
fn visited_objects(trajectory: &Trajectory) -> Vec<(usize, usize)> {
    let mut seen: Vec<(usize, usize)> = Vec::new();
    for seg in trajectory.segments() {
        // A fleet mission's first target is reached by its launch, not by a leg.
        let with = match (seg.kind, seg.at) {
            (SegmentKind::Coast, Origin::Object(i)) => Some(i),
            _ => None,
        };
        let to = match seg.to {
            Some(Dest::Object(i)) => Some(i),
            _ => None,
        };
        for i in [with, to].into_iter().flatten() {
            if !seen.iter().any(|s| s.0 == i) {
                seen.push((i, seg.spacecraft));
            }
        }
    }
    seen
}

/// Each spacecraft's (spacecraft, first, last) instant, s after t0: a tour's one chaser from
/// t0, a fleet's missions from their first rendezvous to the end of their last stay.
fn spacecraft_spans(trajectory: &Trajectory) -> Vec<(usize, f64, f64)> {
    let mut spans: Vec<(usize, f64, f64)> = Vec::new();
    for seg in trajectory.segments() {
        match spans.last_mut() {
            Some(last) if last.0 == seg.spacecraft => last.2 = seg.end_s,
            _ => spans.push((seg.spacecraft, seg.start_s, seg.end_s)),
        }
    }
    spans
}

/// What an export calls the spacecraft of a segment: a tour's chaser, a fleet's missions.
fn spacecraft_names(problem: &Problem, planner: &str, k: usize) -> (String, String) {
    if problem.fleet_problem().is_some() {
        (
            format!("KESSLER SPACECRAFT {} {}", k + 1, kvn_text(planner)),
            format!("KESSLER-SC-{:02}", k + 1),
        )
    } else {
        (
            format!("KESSLER CHASER {}", kvn_text(planner)),
            "KESSLER-CHASER".into(),
        )
    }
}

/// Text for an OEM header line: printable ASCII on one line, at most 60 characters (KVN
/// lines are ASCII and of bounded length; a newline would start a keyword of its own).
fn kvn_text(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_graphic() || c == ' ' {
                c
            } else {
                '?'
            }
        })
        .collect();
    if out.len() > 60 {
        out.truncate(57);
        out.push_str("...");
    }
    out
}

fn utc(t0: &DateTime<Utc>, t_s: f64) -> Result<DateTime<Utc>, ExportError> {
    add_seconds(t0, t_s).ok_or(ExportError::Time { t_s })
}

/// ISO 8601 with microseconds and no zone letter: OEM's and CZML's epoch form.
fn epoch(t0: &DateTime<Utc>, t_s: f64) -> Result<String, ExportError> {
    Ok(utc(t0, t_s)?.format("%Y-%m-%dT%H:%M:%S%.6f").to_string())
}

fn dest_name(problem: &Problem, to: Option<Dest>) -> String {
    to.map_or_else(String::new, |d| origin_name(problem, d.origin()))
}

/// A human line for a segment: "leg 3: 24946 -> 25001", "coast with 24946 after leg 2"; a
/// fleet's say their mission.
fn describe(problem: &Problem, seg: &Segment) -> String {
    if problem.fleet_problem().is_some() {
        let what = match seg.kind {
            SegmentKind::Leg => format!(
                "transfer {}: {} -> {} (Kepler + J2 between two impulses)",
                seg.leg.map_or(0, |k| k + 1),
                origin_name(problem, seg.at),
                dest_name(problem, seg.to)
            ),
            _ => format!(
                "with {} (the stay, then the wait)",
                origin_name(problem, seg.at)
            ),
        };
        return format!("mission {}: {what}", seg.spacecraft + 1);
    }
    match seg.kind {
        SegmentKind::Parking => "in the parking orbit before the first burn".into(),
        SegmentKind::Coast => format!(
            "with {} after leg {} ({}, then the wait)",
            origin_name(problem, seg.at),
            seg.leg.map_or(0, |k| k + 1),
            if seg.at == Origin::Depot {
                "refuel"
            } else {
                "service"
            }
        ),
        SegmentKind::Leg => format!(
            "leg {}: {} -> {}",
            seg.leg.map_or(0, |k| k + 1),
            origin_name(problem, seg.at),
            dest_name(problem, seg.to)
        ),
    }
}

fn oem(
    problem: &Problem,
    sampled: &[SampledSegment],
    t0: &DateTime<Utc>,
    meta: &ExportMeta,
) -> Result<String, ExportError> {
    let mut out = String::new();
    let _ = writeln!(out, "CCSDS_OEM_VERS = 2.0");
    let _ = writeln!(
        out,
        "COMMENT The chaser of plan {} ({}), written by kessler {}.",
        kvn_text(meta.planner),
        kvn_text(meta.source),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        "COMMENT Impulsive burns sit on segment boundaries: do not interpolate across segments."
    );
    let _ = writeln!(
        out,
        "CREATION_DATE = {}",
        Utc::now().format("%Y-%m-%dT%H:%M:%S%.3f")
    );
    let _ = writeln!(out, "ORIGINATOR = KESSLER");
    for s in sampled {
        let (Some(first), Some(last)) = (s.states.first(), s.states.last()) else {
            continue;
        };
        let start = epoch(t0, first.0)?;
        let stop = epoch(t0, last.0)?;
        let degree = OEM_INTERPOLATION_DEGREE.min(s.states.len() - 1);
        let _ = writeln!(out);
        let _ = writeln!(out, "META_START");
        let _ = writeln!(out, "COMMENT {}", describe(problem, &s.segment));
        let (name, id) = spacecraft_names(problem, meta.planner, s.segment.spacecraft);
        let _ = writeln!(out, "OBJECT_NAME = {name}");
        let _ = writeln!(out, "OBJECT_ID = {id}");
        let _ = writeln!(out, "CENTER_NAME = EARTH");
        let _ = writeln!(out, "REF_FRAME = TEME");
        let _ = writeln!(out, "TIME_SYSTEM = UTC");
        let _ = writeln!(out, "START_TIME = {start}");
        let _ = writeln!(out, "USEABLE_START_TIME = {start}");
        let _ = writeln!(out, "USEABLE_STOP_TIME = {stop}");
        let _ = writeln!(out, "STOP_TIME = {stop}");
        let _ = writeln!(out, "INTERPOLATION = LAGRANGE");
        let _ = writeln!(out, "INTERPOLATION_DEGREE = {degree}");
        let _ = writeln!(out, "META_STOP");
        let _ = writeln!(out);
        for (t, st) in &s.states {
            let _ = writeln!(out, "{} {}", epoch(t0, *t)?, state_text(st, ' '));
        }
    }
    Ok(out)
}

/// A state as OEM and CSV print it: km to the millimetre, km/s to the µm/s.
fn state_text(st: &kessler_orbits::StateVector, sep: char) -> String {
    let (r, v) = (st.position_km, st.velocity_km_s);
    format!(
        "{:.6}{sep}{:.6}{sep}{:.6}{sep}{:.9}{sep}{:.9}{sep}{:.9}",
        r.x, r.y, r.z, v.x, v.y, v.z
    )
}

fn csv(
    problem: &Problem,
    sampled: &[SampledSegment],
    t0: &DateTime<Utc>,
) -> Result<String, ExportError> {
    let mut out = String::from(
        "t_s,utc,segment,kind,leg,from,to,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,spacecraft\n",
    );
    for (k, s) in sampled.iter().enumerate() {
        let seg = &s.segment;
        let leg = seg.leg.map_or_else(String::new, |l| (l + 1).to_string());
        let (from, to) = match seg.kind {
            SegmentKind::Leg => (origin_name(problem, seg.at), dest_name(problem, seg.to)),
            _ => (origin_name(problem, seg.at), String::new()),
        };
        for (t, st) in &s.states {
            let _ = writeln!(
                out,
                "{t:.6},{}Z,{},{},{leg},{from},{to},{},{}",
                epoch(t0, *t)?,
                k + 1,
                seg.kind.name(),
                state_text(st, ','),
                seg.spacecraft + 1
            );
        }
    }
    Ok(out)
}

/// CZML positions of one interval: `[dt, x, y, z, …]` in metres, Earth-fixed.
fn fixed_samples(
    t0: &DateTime<Utc>,
    start_s: f64,
    states: impl IntoIterator<Item = (f64, glam::DVec3)>,
) -> Result<Vec<Value>, ExportError> {
    let mut cart = Vec::new();
    for (t, r_teme) in states {
        let r = teme_to_pef(r_teme, &utc(t0, t)?) * 1000.0;
        cart.extend([
            json!(round(t - start_s, 3)),
            json!(round(r.x, 3)),
            json!(round(r.y, 3)),
            json!(round(r.z, 3)),
        ]);
    }
    Ok(cart)
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

fn czml(
    problem: &Problem,
    trajectory: &Trajectory,
    sampled: &[SampledSegment],
    t0: &DateTime<Utc>,
    meta: &ExportMeta,
    step_s: f64,
) -> Result<String, ExportError> {
    let end_s = trajectory.end_s();
    let iso = |t: f64| epoch(t0, t).map(|e| format!("{e}Z"));
    let whole = format!("{}/{}", iso(0.0)?, iso(end_s)?);
    let fleet = problem.fleet_problem().is_some();
    let mut packets = vec![json!({
        "id": "document",
        "name": format!("kessler plan {} ({})", meta.planner, meta.source),
        "version": "1.0",
        "clock": {
            "interval": whole,
            "currentTime": iso(0.0)?,
            "multiplier": if fleet { 3600 } else { 60 },
            "range": "LOOP_STOP",
            "step": "SYSTEM_CLOCK_MULTIPLIER"
        }
    })];
    let spans = spacecraft_spans(trajectory);
    for &(k, start, end) in &spans {
        let mine: Vec<&SampledSegment> = sampled
            .iter()
            .filter(|s| s.segment.spacecraft == k)
            .collect();
        packets.push(spacecraft_packet(
            t0,
            meta,
            fleet,
            (k, start, end),
            &mine,
            step_s,
        )?);
    }
    // The objects the plan visits, sampled while their spacecraft flies (until one decays:
    // SGP4 has no state for it after that).
    for (i, k) in visited_objects(trajectory) {
        let (start, end) = spans
            .iter()
            .find(|s| s.0 == k)
            .map_or((0.0, end_s), |s| (s.1, s.2));
        packets.push(object_packet(problem, t0, i, (start, end), step_s)?);
    }
    let mut text = serde_json::to_string(&packets).unwrap_or_default();
    text.push('\n');
    Ok(text)
}

/// One spacecraft's packet: its segments as position intervals, available while it flies (a
/// tour's chaser from t0).
fn spacecraft_packet(
    t0: &DateTime<Utc>,
    meta: &ExportMeta,
    fleet: bool,
    (k, start, end): (usize, f64, f64),
    sampled: &[&SampledSegment],
    step_s: f64,
) -> Result<Value, ExportError> {
    let iso = |t: f64| epoch(t0, t).map(|e| format!("{e}Z"));
    let mut positions = Vec::new();
    for s in sampled {
        let seg = &s.segment;
        positions.push(json!({
            "interval": format!("{}/{}", iso(seg.start_s)?, iso(seg.end_s)?),
            "epoch": iso(seg.start_s)?,
            "referenceFrame": "FIXED",
            "interpolationAlgorithm": "LAGRANGE",
            "interpolationDegree": CZML_INTERPOLATION_DEGREE.min(s.states.len() - 1),
            "cartesian": fixed_samples(
                t0,
                seg.start_s,
                s.states.iter().map(|(t, st)| (*t, st.position_km)),
            )?,
        }));
    }
    let (id, name, label) = if fleet {
        let n = format!("spacecraft {}", k + 1);
        (
            format!("spacecraft-{:02}", k + 1),
            format!("{n} ({})", meta.planner),
            n,
        )
    } else {
        (
            "chaser".into(),
            format!("chaser ({})", meta.planner),
            "chaser".into(),
        )
    };
    Ok(json!({
        "id": id,
        "name": name,
        "description": if fleet {
            "One mission's spacecraft: TEME states from kessler (Kepler + J2 between impulses), rotated to Earth-fixed by GMST."
        } else {
            "The chaser's path: TEME states from kessler, rotated to Earth-fixed by GMST."
        },
        "availability": format!("{}/{}", iso(start)?, iso(end)?),
        "position": positions,
        "point": {"pixelSize": 9, "color": {"rgba": [255, 120, 0, 255]}},
        "label": {"text": label, "font": "12pt sans-serif", "pixelOffset": {"cartesian2": [12, 0]}},
        "path": {
            "material": {"solidColor": {"color": {"rgba": [255, 170, 0, 255]}}},
            "width": 2,
            "leadTime": 0,
            "trailTime": 6000,
            "resolution": step_s
        }
    }))
}

/// A visited object's packet, sampled over `[start, end]`.
fn object_packet(
    problem: &Problem,
    t0: &DateTime<Utc>,
    i: usize,
    (start, end): (f64, f64),
    step_s: f64,
) -> Result<Value, ExportError> {
    let iso = |t: f64| epoch(t0, t).map(|e| format!("{e}Z"));
    let span = end - start;
    let n = ((span / step_s.max(CZML_OBJECT_STEP_S)).ceil() as usize).max(1);
    let mut states = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = if k == n {
            end
        } else {
            start + span * k as f64 / n as f64
        };
        match state_of(problem, Origin::Object(i), t) {
            Ok(s) => states.push((t, s.position_km)),
            Err(_) if states.len() >= 2 => break,
            Err(e) => return Err(e.into()),
        }
    }
    let until = states.last().map_or(end, |s| s.0);
    let n = states.len() - 1;
    let name = origin_name(problem, Origin::Object(i));
    let (id, title) = if problem.fleet_problem().is_some() {
        (format!("target-{name}"), format!("target {name}"))
    } else {
        (format!("NORAD-{name}"), format!("NORAD {name}"))
    };
    Ok(json!({
        "id": id,
        "name": title,
        "availability": format!("{}/{}", iso(start)?, iso(until)?),
        "position": {
            "epoch": iso(start)?,
            "referenceFrame": "FIXED",
            "interpolationAlgorithm": "LAGRANGE",
            "interpolationDegree": CZML_INTERPOLATION_DEGREE.min(n),
            "cartesian": fixed_samples(t0, start, states)?,
        },
        "point": {"pixelSize": 5, "color": {"rgba": [120, 200, 255, 255]}},
        "label": {"text": name, "font": "10pt sans-serif", "pixelOffset": {"cartesian2": [8, 0]}}
    }))
}
