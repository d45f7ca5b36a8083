//! A `plan --json` file read back (`kessler view`, `kessler export`): its scenario and its
//! plans, each re-flown on the scenario so that what is drawn or exported is what kessler
//! flies, and refused when the file's figures are not.
//!
//! A fleet's plan file (`plan --json` on a fleet scenario) is read the same way: its launches
//! and targets with each leg's rendezvous epoch and revolutions, re-flown into missions with
//! every impulse ([`read_any_plan_file`]).
//!
//! Accepted shapes: `plan --json`'s `{"plans": [...], "scenario": {...}}`; the same without
//! `scenario` (older files) with the scenario given apart; one plan object (`score --json`,
//! or one element of `plans`) with the scenario given apart.

use std::path::Path;

use kessler_planners::fleet::realize::FlownMission;
use kessler_planners::fleet::{FleetStop, flight_of};
use kessler_planners::scenario::{AnyScenario, FleetScenario, Scenario};
use kessler_planners::{Dest, Flight, Problem};
use serde::Deserialize;
use serde_json::Value;

/// Why a plan file cannot be shown or exported.
#[derive(Debug, thiserror::Error)]
pub enum PlanFileError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: not a plan file ({message})")]
    Shape { path: String, message: String },
    #[error(
        "{path} holds no scenario (a file from an older `plan --json`, or one plan): give the scenario with --scenario"
    )]
    NoScenario { path: String },
    #[error("{path}: its scenario: {message}")]
    Scenario { path: String, message: String },
    #[error("{path}: plan {index} ({planner}): {message}")]
    Plan {
        path: String,
        index: usize,
        planner: String,
        message: String,
    },
    #[error("{path} has no plans")]
    Empty { path: String },
}

/// One plan of the file, re-flown.
#[derive(Debug)]
pub struct FlownPlan {
    /// The planner as the file names it (`plan 1` when it names none).
    pub planner: String,
    pub stops: Vec<Dest>,
    pub flight: Flight,
}

/// A plan file: its scenario, the problem every plan was re-flown on, and the plans.
#[derive(Debug)]
pub struct PlanFile {
    pub scenario: Scenario,
    pub problem: Problem,
    pub plans: Vec<FlownPlan>,
}

#[derive(Deserialize)]
struct PlanEntry {
    sequence: Vec<Value>,
    #[serde(default)]
    total_dv_km_s: Option<f64>,
    #[serde(default)]
    end_s: Option<f64>,
    #[serde(default)]
    cost_meur: Option<f64>,
    /// A tour's TTR: its last arrival.
    #[serde(default)]
    ttr_s: Option<f64>,
    /// A tour's or a campaign's legs (a fleet's are read as [`FleetLegEntry`]).
    #[serde(default)]
    legs: Option<Vec<Value>>,
}

/// Figures of the file and of the re-flight agree to within this (the JSON's 17 digits hold
/// far more; a hand-edited or foreign file does not).
const AGREE: f64 = 1e-6;

/// The re-flight's figure `flown` agrees with the file's `given`, to [`AGREE`].
fn agree(flown: f64, given: f64) -> bool {
    (flown - given).abs() <= AGREE * (1.0 + given.abs())
}

/// A fleet plan of the file, re-flown: its missions with every impulse.
#[derive(Debug)]
pub struct FleetFlownPlan {
    pub planner: String,
    pub missions: Vec<FlownMission>,
    pub flight: Flight,
}

/// A fleet plan file: its scenario, the problem, the plans.
#[derive(Debug)]
pub struct FleetPlanFile {
    pub scenario: FleetScenario,
    pub problem: Problem,
    pub plans: Vec<FleetFlownPlan>,
}

/// A plan file of either kind.
#[derive(Debug)]
pub enum AnyPlanFile {
    Legs(PlanFile),
    Fleet(FleetPlanFile),
}

/// The file's plan entries and its embedded scenario, if any.
struct RawFile {
    shown: String,
    entries: Vec<Value>,
    embedded: Option<Value>,
}

fn read_raw(path: &Path) -> Result<RawFile, PlanFileError> {
    let shown = path.display().to_string();
    // A byte-order mark (some editors write one) is not JSON: the reader drops it.
    let text = kessler_io::read_text_bounded(path, MAX_PLAN_FILE_BYTES).map_err(|e| {
        PlanFileError::Read {
            path: shown.clone(),
            message: e.reason(),
        }
    })?;
    let value: Value = serde_json::from_str(&text).map_err(|e| PlanFileError::Shape {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    let shape = |message: &str| PlanFileError::Shape {
        path: shown.clone(),
        message: message.into(),
    };
    let (entries, embedded) = match &value {
        Value::Object(map) if map.contains_key("plans") => {
            let plans = map
                .get("plans")
                .and_then(Value::as_array)
                .ok_or_else(|| shape("`plans` must be a list"))?;
            (plans.clone(), map.get("scenario").cloned())
        }
        Value::Object(map) if map.contains_key("sequence") => (vec![value.clone()], None),
        _ => {
            return Err(shape(
                "expected the output of `kessler plan --json` (an object with `plans`) or one plan (an object with `sequence`)",
            ));
        }
    };
    if entries.is_empty() {
        return Err(PlanFileError::Empty { path: shown });
    }
    Ok(RawFile {
        shown,
        entries,
        embedded,
    })
}

/// The most a plan file may hold: far above any plan (a 123-target fleet's is about 200 kB).
const MAX_PLAN_FILE_BYTES: u64 = 256 << 20;

/// Reads `path`, a tour's, a campaign's or a fleet's plan file; `scenario` (from
/// `--scenario`) replaces the file's own.
pub fn read_any_plan_file(
    path: &Path,
    scenario: Option<AnyScenario>,
) -> Result<AnyPlanFile, PlanFileError> {
    let raw = read_raw(path)?;
    let scenario = match (scenario, &raw.embedded) {
        (Some(s), _) => s,
        (None, Some(v)) => {
            AnyScenario::from_json(&v.to_string(), &format!("{} (scenario)", raw.shown)).map_err(
                |e| PlanFileError::Scenario {
                    path: raw.shown.clone(),
                    message: e.to_string(),
                },
            )?
        }
        (None, None) => return Err(PlanFileError::NoScenario { path: raw.shown }),
    };
    match scenario {
        AnyScenario::Legs(s) => legs_file(raw, s).map(AnyPlanFile::Legs),
        AnyScenario::Fleet(f) => fleet_file(raw, f).map(AnyPlanFile::Fleet),
    }
}

/// Reads `path`, a tour's or a campaign's plan file; `scenario` (from `--scenario`) replaces
/// the file's own.
pub fn read_plan_file(path: &Path, scenario: Option<Scenario>) -> Result<PlanFile, PlanFileError> {
    match read_any_plan_file(path, scenario.map(AnyScenario::from))? {
        AnyPlanFile::Legs(file) => Ok(file),
        AnyPlanFile::Fleet(_) => Err(PlanFileError::Scenario {
            path: path.display().to_string(),
            message: "a fleet's plans (min-cost): read them as a fleet plan file".into(),
        }),
    }
}

/// The plan's label: its `planner`, or `plan N`.
fn planner_of(raw: &Value, index: usize) -> String {
    raw.get("planner")
        .and_then(Value::as_str)
        .map_or_else(|| format!("plan {index}"), str::to_string)
}

/// Each plan entry of `raw` through `read` (its label and the entry; an `Err` is said with
/// the file, the plan's position and label).
fn each_plan<T>(
    raw: RawFile,
    mut read: impl FnMut(String, Value) -> Result<T, String>,
) -> Result<Vec<T>, PlanFileError> {
    let shown = raw.shown;
    raw.entries
        .into_iter()
        .enumerate()
        .map(|(k, entry)| {
            let planner = planner_of(&entry, k + 1);
            read(planner.clone(), entry).map_err(|message| PlanFileError::Plan {
                path: shown.clone(),
                index: k + 1,
                planner,
                message,
            })
        })
        .collect()
}

/// The scenario's problem, or why it has none.
fn problem_of(
    raw: &RawFile,
    problem: Result<Problem, impl std::fmt::Display>,
) -> Result<Problem, PlanFileError> {
    problem.map_err(|e| PlanFileError::Scenario {
        path: raw.shown.clone(),
        message: e.to_string(),
    })
}

fn legs_file(raw: RawFile, scenario: Scenario) -> Result<PlanFile, PlanFileError> {
    let problem = problem_of(&raw, scenario.problem())?;
    let plans = each_plan(raw, |planner, entry| {
        let entry: PlanEntry = serde_json::from_value(entry).map_err(|e| e.to_string())?;
        let stops = parse_sequence(&entry.sequence, &scenario)?;
        let flight = problem
            .fly(&stops, true)
            .map_err(|e| format!("does not fly on this scenario: {e}"))?;
        check_figures(&entry, &flight)?;
        Ok(FlownPlan {
            planner,
            stops,
            flight,
        })
    })?;
    Ok(PlanFile {
        scenario,
        problem,
        plans,
    })
}

/// The file's figures against the re-flight's.
fn check_figures(entry: &PlanEntry, flight: &Flight) -> Result<(), String> {
    if let Some(dv) = entry.total_dv_km_s
        && !agree(flight.dv_km_s, dv)
    {
        return Err(format!(
            "the file says total_dv_km_s {dv} but its sequence flies {} km/s on this scenario: the plan was made on another scenario or edited",
            flight.dv_km_s
        ));
    }
    if let Some(end) = entry.end_s
        && !agree(flight.end_s, end)
    {
        return Err(format!(
            "the file says end_s {end} but its sequence ends at {} s on this scenario: the plan was made on another scenario or edited",
            flight.end_s
        ));
    }
    if let Some(ttr) = entry.ttr_s
        && !agree(flight.end_s, ttr)
    {
        return Err(format!(
            "the file says ttr_s {ttr} but its sequence's last arrival is {} s on this scenario: the plan was made on another scenario or edited",
            flight.end_s
        ));
    }
    check_leg_figures(entry, flight)?;
    if let Some(cost) = entry.cost_meur
        && !agree(flight.cost_meur, cost)
    {
        return Err(format!(
            "the file says cost_meur {cost} but its plan costs {} MEUR on this scenario: the plan was made on another scenario or edited",
            flight.cost_meur
        ));
    }
    Ok(())
}

/// Each leg's Δv and arrival in the file against the re-flight's (where the file gives them):
/// a view or an export shows the flight, so a file that says otherwise is refused.
fn check_leg_figures(entry: &PlanEntry, flight: &Flight) -> Result<(), String> {
    let Some(legs) = &entry.legs else {
        return Ok(());
    };
    if legs.len() != flight.stops.len() {
        return Err(format!(
            "the file has {} legs but its sequence flies {}: the plan was edited",
            legs.len(),
            flight.stops.len()
        ));
    }
    for (k, (given, (_, leg))) in legs.iter().zip(&flight.stops).enumerate() {
        for (field, flown) in [("dv_km_s", leg.dv_km_s), ("arrive_s", leg.arrive_s)] {
            if let Some(v) = given.get(field).and_then(Value::as_f64)
                && !agree(flown, v)
            {
                return Err(format!(
                    "leg {}: the file says {field} {v} but the leg flies {flown} on this scenario: the plan was made on another scenario or edited",
                    k + 1
                ));
            }
        }
    }
    Ok(())
}

/// A fleet plan's legs: each stop's rendezvous epoch and final-arc revolutions.
#[derive(Deserialize)]
struct FleetLegEntry {
    arrive_s: f64,
    #[serde(default)]
    revs: u32,
}

fn fleet_file(raw: RawFile, scenario: FleetScenario) -> Result<FleetPlanFile, PlanFileError> {
    let problem = problem_of(&raw, scenario.problem())?;
    let plans = each_plan(raw, |planner, entry| {
        let legs: Vec<FleetLegEntry> = entry
            .get("legs")
            .cloned()
            .map(serde_json::from_value)
            .transpose()
            .map_err(|e| format!("its legs: {e}"))?
            .ok_or("a fleet plan needs its legs (each stop's arrive_s and revs)")?;
        let entry: PlanEntry = serde_json::from_value(entry).map_err(|e| e.to_string())?;
        let stops = fleet_sequence(&entry.sequence, &legs, &problem)?;
        let missions = problem
            .fly_fleet_missions(&stops)
            .map_err(|e| format!("does not fly on this scenario: {e}"))?;
        let flight = flight_of(&problem, &missions);
        check_figures(&entry, &flight)?;
        Ok(FleetFlownPlan {
            planner,
            missions,
            flight,
        })
    })?;
    Ok(FleetPlanFile {
        scenario,
        problem,
        plans,
    })
}

/// A fleet plan's `sequence` (`"launch"` and target ids) with its legs' epochs and revolutions.
fn fleet_sequence(
    sequence: &[Value],
    legs: &[FleetLegEntry],
    problem: &Problem,
) -> Result<Vec<FleetStop>, String> {
    if legs.len() != sequence.len() {
        return Err(format!(
            "{} stops in its sequence but {} legs: each stop needs its leg",
            sequence.len(),
            legs.len()
        ));
    }
    sequence
        .iter()
        .zip(legs)
        .enumerate()
        .map(|(k, (v, leg))| {
            let dest = match v {
                Value::String(s) if s.eq_ignore_ascii_case("launch") => Dest::Launch,
                Value::Number(n) => n
                    .as_u64()
                    .and_then(|n| {
                        problem
                            .objects()
                            .iter()
                            .position(|o| u64::from(o.norad) == n)
                    })
                    .map(Dest::Object)
                    .ok_or_else(|| {
                        format!("sequence[{k}] = {n} is not a target of the scenario")
                    })?,
                other => {
                    return Err(format!(
                        "sequence[{k}] = {other} is neither a target id nor \"launch\""
                    ));
                }
            };
            Ok(FleetStop {
                dest,
                arrive_s: leg.arrive_s,
                revs: leg.revs,
            })
        })
        .collect()
}

/// A plan's `sequence`: NORAD ids of the scenario and `"depot"`.
fn parse_sequence(sequence: &[Value], scenario: &Scenario) -> Result<Vec<Dest>, String> {
    sequence
        .iter()
        .enumerate()
        .map(|(k, v)| match v {
            Value::String(s) if s.eq_ignore_ascii_case("depot") => Ok(Dest::Depot),
            Value::Number(n) => n
                .as_u64()
                .and_then(|n| {
                    scenario
                        .objects()
                        .iter()
                        .position(|o| u64::from(o.norad) == n)
                })
                .map(Dest::Object)
                .ok_or_else(|| format!("sequence[{k}] = {n} is not a NORAD id of the scenario")),
            other => Err(format!(
                "sequence[{k}] = {other} is neither a NORAD id nor \"depot\""
            )),
        })
        .collect()
}
