//! Mission files in GTOC9's submission format (kelvins.esa.int/gtoc9-kessler-run,
//! "submission-format"; docs/gtoc9/rules.md §5): one file per mission, one line per event —
//! the epoch [MJD2000], the spacecraft's state just before the event (x y z [m], vx vy vz
//! [m/s]), the impulse delivered immediately after it (ΔVx ΔVy ΔVz [m/s]) and the event id
//! (−1 for a deep-space manoeuvre, otherwise the debris id, on both its arrival and its
//! departure line). Lines starting with `#` are comments.
//!
//! A mission reads: the arrival at its first debris (where the launch put it: no impulse),
//! then for each transfer the departure from the debris, the deep-space manoeuvres, the
//! arrival at the next debris.

use std::path::Path;

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::realize::FlownMission;
use kessler_transfers::drift_leg::Impulse;

/// Event id of a deep-space manoeuvre.
pub const DSM_ID: i64 = -1;

/// One line of a mission file, in the file's units converted to km, km/s and days.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionEvent {
    /// 1-based line in its file.
    pub line: usize,
    pub epoch_day: f64,
    pub state: StateVector,
    pub dv_km_s: DVec3,
    pub id: i64,
}

/// Why a mission file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MissionFileError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}, line {line}: {message}")]
    Line {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: no events")]
    Empty { path: String },
}

const FIELDS: [&str; 11] = [
    "epoch", "x", "y", "z", "vx", "vy", "vz", "dvx", "dvy", "dvz", "id",
];

/// The most a mission file may hold (a mission of every GTOC9 debris is about 60 kB).
const MAX_MISSION_FILE_BYTES: u64 = 16 << 20;

/// Reads a mission file.
pub fn read_mission_file(path: &Path) -> Result<Vec<MissionEvent>, MissionFileError> {
    let shown = path.display().to_string();
    let text = kessler_io::read_text_bounded(path, MAX_MISSION_FILE_BYTES).map_err(|e| {
        MissionFileError::Read {
            path: shown.clone(),
            message: e.reason(),
        }
    })?;
    parse_mission(&text, &shown)
}

/// Bounds far outside any mission, so that a mistyped number is named at its line rather than
/// printed with 300 digits: epochs (MJD2000 days, 1726–2273), positions (m) and velocities
/// and impulses (m/s).
const MAX_ABS_EPOCH_DAY: f64 = 100_000.0;
const MAX_RADIUS_M: f64 = 1e9;
const MAX_SPEED_M_S: f64 = 1e5;

/// What is impossible in a line's numbers (epoch, position, velocity, impulse), if anything.
fn impossible(v: &[f64; 10]) -> Option<String> {
    let norm = |a: f64, b: f64, c: f64| (a * a + b * b + c * c).sqrt();
    if v[0].abs() > MAX_ABS_EPOCH_DAY {
        return Some(format!(
            "field epoch {} is not an epoch of any mission (MJD2000 days within ±{MAX_ABS_EPOCH_DAY})",
            v[0]
        ));
    }
    let checks = [
        (
            "the position",
            norm(v[1], v[2], v[3]),
            MAX_RADIUS_M,
            "m from the Earth's centre",
        ),
        ("the velocity", norm(v[4], v[5], v[6]), MAX_SPEED_M_S, "m/s"),
        ("the impulse", norm(v[7], v[8], v[9]), MAX_SPEED_M_S, "m/s"),
    ];
    checks
        .iter()
        .find(|c| c.1 > c.2)
        .map(|(what, x, max, unit)| {
            format!("{what} is {x:e} {unit}, more than any orbit's ({max:e})")
        })
}

/// Parses a mission file's text; `source` names it in errors.
pub fn parse_mission(text: &str, source: &str) -> Result<Vec<MissionEvent>, MissionFileError> {
    let mut events = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let body = raw.trim();
        if body.is_empty() || body.starts_with('#') {
            continue;
        }
        let err = |message: String| MissionFileError::Line {
            path: source.to_string(),
            line,
            message,
        };
        let parts: Vec<&str> = body
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .collect();
        if parts.len() != FIELDS.len() {
            return Err(err(format!(
                "{} fields, expected {} ({})",
                parts.len(),
                FIELDS.len(),
                FIELDS.join(" ")
            )));
        }
        let mut v = [0.0; 10];
        for (i, slot) in v.iter_mut().enumerate() {
            *slot = parts[i]
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "field {} `{}` is not a finite number",
                        FIELDS[i], parts[i]
                    ))
                })?;
        }
        if let Some(why) = impossible(&v) {
            return Err(err(why));
        }
        let id: i64 = parts[10]
            .parse()
            .ok()
            .filter(|&i: &i64| i >= -1)
            .ok_or_else(|| err(format!("field id `{}` is not −1 or a debris id", parts[10])))?;
        events.push(MissionEvent {
            line,
            epoch_day: v[0],
            state: StateVector::new(
                DVec3::new(v[1], v[2], v[3]) / 1000.0,
                DVec3::new(v[4], v[5], v[6]) / 1000.0,
            ),
            dv_km_s: DVec3::new(v[7], v[8], v[9]) / 1000.0,
            id,
        });
    }
    if events.is_empty() {
        return Err(MissionFileError::Empty {
            path: source.to_string(),
        });
    }
    Ok(events)
}

fn event_line(epoch_day: f64, s: &StateVector, dv: DVec3, id: i64) -> String {
    let r = s.position_km * 1000.0;
    let v = s.velocity_km_s * 1000.0;
    let d = dv * 1000.0;
    format!(
        "{epoch_day:.12} {:.6} {:.6} {:.6} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9} {id}\n",
        r.x, r.y, r.z, v.x, v.y, v.z, d.x, d.y, d.z
    )
}

/// The text of a flown mission's file; `title` goes in its first comment line.
pub fn mission_text(problem: &FleetProblem, mission: &FlownMission, title: &str) -> String {
    let mut out = format!(
        "# {title}\n# problem {}: {} targets, Δv {:.3} m/s, m0 {:.3} kg, cost {:.3} MEUR\n\
         # epoch [MJD2000]  x y z [m]  vx vy vz [m/s] (state before the event)  dvx dvy dvz [m/s]  id (-1: deep-space manoeuvre)\n",
        problem.name,
        mission.targets.len(),
        mission.dv_km_s() * 1000.0,
        mission.m0_kg,
        mission.cost_meur
    );
    let id = |k: usize| problem.targets[mission.targets[k]].id as i64;
    let first = &problem.targets[mission.targets[0]];
    let t0 = mission.arrivals_day[0];
    out.push_str(&event_line(
        t0,
        &first.state_at_day(&problem.model, t0),
        DVec3::ZERO,
        id(0),
    ));
    for (k, leg) in mission.legs.iter().enumerate() {
        let line = |i: &Impulse, event: i64| event_line(i.epoch_day, &i.state, i.dv_km_s, event);
        out.push_str(&line(&leg.depart, id(k)));
        out.push_str(&line(&leg.raise, DSM_ID));
        out.push_str(&line(&leg.dsm, DSM_ID));
        out.push_str(&line(&leg.arrive, id(k + 1)));
    }
    out
}
