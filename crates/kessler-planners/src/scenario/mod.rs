//! Scenario files: one mission to plan, self-contained and versioned.
//!
//! A scenario holds everything that determines its legs, so a planner's result can be checked
//! anywhere from the file alone: the epoch `t0`, the parking orbit (or none, meaning SPEC §3's
//! default derived from the objects), the transfer model with its parameters, and every object
//! with its TLE lines (not a reference into some catalog that may change).
//!
//! ```json
//! {
//!   "version": 2,
//!   "t0": "2021-10-04T13:27:05Z",
//!   "parking": {"alt_km": 700.0, "inc_deg": 86.4, "raan_deg": 297.3, "u_deg": 0.0},
//!   "model": {"name": "paper"},
//!   "mission": {"objective": "min-dv"},
//!   "objects": [{"norad": 33858, "name": "IRIDIUM 33 DEB", "tle": ["1 33858U ...", "2 33858 ..."]}]
//! }
//! ```
//!
//! The `mission` block is optional: without it the scenario is the seed's tour of every object
//! in least time (`min-time`). [`Scenario::problem`] turns a scenario into the one problem
//! description every planner takes.
//!
//! [`sampling`] draws scenarios from a catalog as SPEC §5 prescribes.

pub mod fleet;
pub mod mission;
pub mod model_spec;
pub mod sampling;

use std::path::Path;

use chrono::{DateTime, SecondsFormat, Utc};
use kessler_orbits::parking::ParkingError;
use kessler_orbits::time::parse_utc;
use kessler_orbits::tle_writer::{TleElements, TleWriteError, format_tle_lines};
use kessler_orbits::{Catalog, CatalogError, CatalogObject, LoadOptions, NoradId, ParkingOrbit};
use kessler_transfers::LegOracle;
use kessler_transfers::oracle::OracleError;
use serde::{Deserialize, Serialize};
use serde_json::Value;

pub use fleet::{
    AnyScenario, FLEET_KIND, FleetScenario, ProblemSource, is_fleet_json, sample_fleets,
};
pub use mission::{Mission, Objective, Refuel};

use crate::problem::{Problem, Rules};
pub use model_spec::{ModelParamError, ModelSpec};
pub use sampling::{SampleError, Split, SplitName, median_epoch, sample_scenarios, split_objects};

/// The scenario file format this build writes. Version 2 added the objectives that visit
/// every object to the `mission` block (`min-time`, `min-dv`); every version-1 file means the
/// same as version 2 and is read as such ([`Scenario::migrated_from`]).
/// The largest weight an object may have, and ([`MIN_WEIGHT`]) the smallest other than 0. A
/// plan's total is at most 1e9 (a thousand objects), and summing it errs by at most 6e-5 (a
/// thousand roundings of half a double's 1.2e-7 resolution at 1e9): less than
/// [`crate::objective::WEIGHT_TIE`], the tolerance within which two totals are equal, which is
/// a quarter of the smallest weight. So the same set summed in two orders ties, and one visit
/// more always counts, where a weight of 1e16 beside weights of 1 would be rounded away.
pub const MAX_WEIGHT: f64 = 1e6;
/// The smallest weight other than 0 ([`MAX_WEIGHT`] says why).
pub const MIN_WEIGHT: f64 = 1e-3;
pub const SCENARIO_VERSION: u32 = 2;
/// The oldest format this build reads (and migrates on read).
pub const OLDEST_SCENARIO_VERSION: u32 = 1;

/// Source name used in messages for scenarios that did not come from a file.
const IN_MEMORY: &str = "<scenario>";

/// Why a scenario could not be read, built or written.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{path}: cannot {action}: {error}")]
    Io {
        path: String,
        action: &'static str,
        error: std::io::Error,
    },
    #[error("{source_name}:{line}:{column}: {message}")]
    Json {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error(
        "{source_name}: unsupported scenario version {found} (this build reads versions {OLDEST_SCENARIO_VERSION} to {SCENARIO_VERSION})"
    )]
    Version { source_name: String, found: String },
    #[error("{source_name}: {field}: {message}")]
    Field {
        source_name: String,
        field: &'static str,
        message: String,
    },
    #[error("{source_name}: objects[{index}] ({label}): {message}")]
    Object {
        source_name: String,
        index: usize,
        label: String,
        message: String,
    },
    #[error("{source_name}: no object with NORAD id {norad}")]
    NotInCatalog { source_name: String, norad: NoradId },
    #[error("{source_name}: the scenario has no objects")]
    NoObjects { source_name: String },
    #[error("{source_name}: NORAD {norad} appears twice (objects[{first}] and objects[{second}])")]
    Duplicate {
        source_name: String,
        norad: NoradId,
        first: usize,
        second: usize,
    },
    #[error("{source_name}: parking orbit: {error}")]
    Parking {
        source_name: String,
        error: ParkingError,
    },
    #[error("cannot build the legs: {0}")]
    Oracle(#[from] OracleError),
}

/// Why a visiting order (NORAD ids) is not one of a scenario's ([`Scenario::order_of`]); the
/// message reads after "the sequence".
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SequenceError {
    #[error("is empty")]
    Empty,
    #[error("names objects that are not in the scenario: {}", join(.0))]
    Unknown(Vec<NoradId>),
    #[error("visits object {0} twice")]
    Twice(NoradId),
    #[error("visits {visited} of the scenario's {objects} objects (missing: {})", join(.missing))]
    Missing {
        visited: usize,
        objects: usize,
        missing: Vec<NoradId>,
    },
}

fn join(ids: &[NoradId]) -> String {
    ids.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}

/// One mission: epoch, parking orbit, transfer model and objects. Construct with
/// [`Scenario::new`] or load a file; the objects always carry TLE lines.
#[derive(Debug, Clone)]
pub struct Scenario {
    t0: DateTime<Utc>,
    /// The orbit the mission starts in (explicit, or SPEC §3's default of the objects).
    parking: ParkingOrbit,
    /// Whether the file gave the parking orbit (a default one is not written back).
    explicit_parking: bool,
    model: ModelSpec,
    objects: Vec<CatalogObject>,
    /// The objective and the limits ([`Mission::tour`] when the file has no `mission` block).
    mission: Mission,
    /// Per object (file order), its weight in a campaign: 1 unless the file says otherwise.
    weights: Vec<f64>,
    /// The format version of the file it was read from, when older than
    /// [`SCENARIO_VERSION`] (it was migrated on read).
    migrated_from: Option<u32>,
}

/// The on-disk form (checked field by field after the version).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    version: u32,
    t0: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    parking: Option<ParkingFile>,
    model: Value,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mission: Option<Value>,
    objects: Vec<ObjectFile>,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParkingFile {
    alt_km: f64,
    inc_deg: f64,
    raan_deg: f64,
    /// Argument of latitude at t0; SPEC §3's default 0 when left out.
    #[serde(default)]
    u_deg: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    norad: NoradId,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    tle: [String; 2],
    /// The object's weight in a campaign (SPEC §10; default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weight: Option<f64>,
}

impl Scenario {
    /// A scenario from catalog objects. Every object is re-read from its TLE lines, so the
    /// scenario is exactly what its file will say; objects without lines (loaded from OMM) get
    /// lines written from their elements first (TLE fields hold fewer digits than OMM). Fails on
    /// no objects, a repeated NORAD id, an out-of-range model parameter or elements that cannot
    /// be written.
    pub fn new(
        t0: DateTime<Utc>,
        parking: Option<ParkingOrbit>,
        model: ModelSpec,
        objects: Vec<CatalogObject>,
    ) -> Result<Self, ScenarioError> {
        let source_name = IN_MEMORY;
        model.validate().map_err(|e| ScenarioError::Field {
            source_name: source_name.into(),
            field: "model",
            message: e.to_string(),
        })?;
        let objects = objects
            .into_iter()
            .enumerate()
            .map(|(index, o)| {
                let lines = match o.tle_lines {
                    Some(lines) => lines,
                    None => {
                        tle_lines_of(&o.elements, o.norad).map_err(|e| ScenarioError::Object {
                            source_name: source_name.into(),
                            index,
                            label: o.label(),
                            message: format!("cannot write its elements as TLE lines: {e}"),
                        })?
                    }
                };
                // Re-read from the lines: the scenario is then exactly what its file says.
                parse_object(source_name, index, o.norad, o.name.as_deref(), &lines)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::assemble(source_name, t0, parking, model, objects)
    }

    fn assemble(
        source_name: &str,
        t0: DateTime<Utc>,
        parking: Option<ParkingOrbit>,
        model: ModelSpec,
        objects: Vec<CatalogObject>,
    ) -> Result<Self, ScenarioError> {
        check_objects(source_name, &objects)?;
        let resolved = match parking {
            Some(p) => p,
            None => {
                ParkingOrbit::default_for(&objects).map_err(|error| ScenarioError::Parking {
                    source_name: source_name.into(),
                    error,
                })?
            }
        };
        let weights = vec![1.0; objects.len()];
        Ok(Self {
            t0,
            parking: resolved,
            explicit_parking: parking.is_some(),
            model,
            objects,
            mission: Mission::tour(),
            weights,
            migrated_from: None,
        })
    }

    /// A scenario of the catalog's objects with these NORAD ids, in this order.
    pub fn from_catalog(
        catalog: &Catalog,
        norads: &[NoradId],
        t0: DateTime<Utc>,
        parking: Option<ParkingOrbit>,
        model: ModelSpec,
    ) -> Result<Self, ScenarioError> {
        let objects = norads
            .iter()
            .map(|&norad| {
                catalog
                    .find(norad)
                    .cloned()
                    .ok_or_else(|| ScenarioError::NotInCatalog {
                        source_name: catalog.source.clone(),
                        norad,
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(t0, parking, model, objects)
    }

    /// Reads a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (text, name) = read_text(path)?;
        Self::from_json(&text, &name)
    }

    /// Parses scenario JSON; `source_name` (a path) prefixes every message.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let json_err = |e: serde_json::Error| json_error(e, source_name);
        let field = |field: &'static str, message: String| ScenarioError::Field {
            source_name: source_name.into(),
            field,
            message,
        };
        // The version first, so that a newer file says so instead of failing on a new field.
        let value: Value = serde_json::from_str(text).map_err(json_err)?;
        let known = u64::from(OLDEST_SCENARIO_VERSION)..=u64::from(SCENARIO_VERSION);
        let version = match value.get("version") {
            Some(v) if v.as_u64().is_some_and(|v| known.contains(&v)) => v
                .as_u64()
                .and_then(|v| u32::try_from(v).ok())
                .unwrap_or(SCENARIO_VERSION),
            Some(v) => {
                return Err(ScenarioError::Version {
                    source_name: source_name.into(),
                    found: v.to_string(),
                });
            }
            None if value.is_object() => {
                return Err(field(
                    "version",
                    format!("missing (expected \"version\": {SCENARIO_VERSION})"),
                ));
            }
            None => return Err(field("(top level)", "must be a JSON object".into())),
        };
        // Parsed again from the text so that type errors carry a line and column.
        let file: ScenarioFile = serde_json::from_str(text).map_err(json_err)?;
        let t0 = parse_utc(&file.t0).map_err(|e| field("t0", e.to_string()))?;
        let parking = file
            .parking
            .map(|p| ParkingOrbit::new(p.alt_km, p.inc_deg, p.raan_deg, p.u_deg))
            .transpose()
            .map_err(|e| field("parking", e.to_string()))?;
        let model = ModelSpec::from_json_value(&file.model).map_err(|m| field("model", m))?;
        let objects = file
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| parse_object(source_name, i, o.norad, o.name.as_deref(), &o.tle))
            .collect::<Result<Vec<_>, _>>()?;
        let mission = file
            .mission
            .as_ref()
            .map(Mission::from_json_value)
            .transpose()
            .map_err(|m| field("mission", m))?;
        if version < 2 && mission.is_some_and(|m| m.objective.visits_all()) {
            return Err(field(
                "mission",
                "objective: min-time and min-dv need scenario version 2".into(),
            ));
        }
        let weights: Vec<Option<f64>> = file.objects.iter().map(|o| o.weight).collect();
        let mut scenario = Self::assemble(source_name, t0, parking, model, objects)?;
        scenario.migrated_from = (version < SCENARIO_VERSION).then_some(version);
        scenario.set_mission(source_name, mission.unwrap_or_else(Mission::tour), &weights)
    }

    /// The format version of the file this scenario was read from when it was older than
    /// [`SCENARIO_VERSION`] and migrated on read (every older file means the same in the new
    /// format; saving writes the new one).
    pub fn migrated_from(&self) -> Option<u32> {
        self.migrated_from
    }

    /// The same scenario as a campaign (SPEC §10) with these per-object weights (`None`: 1).
    /// Weights must be 0 or in [[`MIN_WEIGHT`], [`MAX_WEIGHT`]], and other than 1 only for the
    /// `max-weight` objective.
    pub fn with_mission(
        self,
        mission: Mission,
        weights: &[Option<f64>],
    ) -> Result<Self, ScenarioError> {
        if !weights.is_empty() && weights.len() != self.objects.len() {
            return Err(ScenarioError::Field {
                source_name: IN_MEMORY.into(),
                field: "objects",
                message: format!(
                    "{} weights for {} objects",
                    weights.len(),
                    self.objects.len()
                ),
            });
        }
        mission.validate().map_err(|message| ScenarioError::Field {
            source_name: IN_MEMORY.into(),
            field: "mission",
            message,
        })?;
        self.set_mission(IN_MEMORY, mission, weights)
    }

    /// Sets the (already checked) mission and checks and sets the weights.
    fn set_mission(
        mut self,
        source_name: &str,
        mission: Mission,
        weights: &[Option<f64>],
    ) -> Result<Self, ScenarioError> {
        self.weights = vec![1.0; self.objects.len()];
        for (index, w) in weights.iter().enumerate() {
            let Some(w) = *w else { continue };
            let fail = |message: String| ScenarioError::Object {
                source_name: source_name.into(),
                index,
                label: self.objects[index].label(),
                message,
            };
            let m = &mission;
            if m.objective.visits_all() {
                return Err(fail(
                    "weight: only a campaign has weights (add a \"mission\" block, SPEC §10)"
                        .into(),
                ));
            }
            if !(w == 0.0 || (w.is_finite() && (MIN_WEIGHT..=MAX_WEIGHT).contains(&w))) {
                return Err(fail(format!(
                    "weight: must be 0 or in [{MIN_WEIGHT:e}, {MAX_WEIGHT:e}] (so that sums of \
                     weights are exact enough to compare), got {}",
                    kessler_orbits::display::shown(w)
                )));
            }
            if !m.objective.weighted() && w != 1.0 {
                return Err(fail(format!(
                    "weight: {w}, but the objective max-visits counts every object as 1 (use \
                     \"objective\": \"max-weight\")"
                )));
            }
            self.weights[index] = w;
        }
        self.mission = mission;
        Ok(self)
    }

    /// Pretty-printed JSON (the file's content, ending in a newline).
    pub fn to_json(&self) -> String {
        let file = ScenarioFile {
            version: SCENARIO_VERSION,
            t0: format_t0(&self.t0),
            parking: self
                .explicit_parking
                .then_some(self.parking)
                .map(|p| ParkingFile {
                    alt_km: p.alt_km,
                    inc_deg: p.inc_deg,
                    raan_deg: p.raan_deg,
                    u_deg: p.u_deg,
                }),
            model: self.model.to_json_value(),
            mission: (self.mission != Mission::tour()).then(|| self.mission.to_json_value()),
            objects: self
                .objects
                .iter()
                .zip(&self.weights)
                .map(|(o, &w)| ObjectFile {
                    norad: o.norad,
                    name: o.name.clone(),
                    // Always present: `new` and the loader guarantee it.
                    tle: o.tle_lines.clone().unwrap_or_default(),
                    weight: self.mission.objective.weighted().then_some(w),
                })
                .collect(),
        };
        // Serialising plain strings and finite numbers cannot fail; the fallback keeps the
        // signature infallible without a panic path.
        let mut s = serde_json::to_string_pretty(&file).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Writes the scenario file (through a temporary file and a rename, so a reader never sees
    /// a half-written scenario).
    pub fn save(&self, path: &Path) -> Result<(), ScenarioError> {
        let io = |action, error| ScenarioError::Io {
            path: path.display().to_string(),
            action,
            error,
        };
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(format!(".tmp{}", std::process::id()));
        let tmp = std::path::PathBuf::from(tmp);
        std::fs::write(&tmp, self.to_json()).map_err(|e| io("write", e))?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io("replace", e)
        })
    }

    pub fn t0(&self) -> DateTime<Utc> {
        self.t0
    }

    /// The parking orbit the mission starts in: the explicit one, else SPEC §3's default.
    pub fn parking(&self) -> ParkingOrbit {
        self.parking
    }

    /// Whether the scenario gives its parking orbit explicitly (else it is SPEC §3's default,
    /// and the file leaves it out).
    pub fn has_explicit_parking(&self) -> bool {
        self.explicit_parking
    }

    pub fn model(&self) -> &ModelSpec {
        &self.model
    }

    /// The same objects, epoch and parking orbit scored with another model.
    pub fn with_model(mut self, model: ModelSpec) -> Result<Self, ScenarioError> {
        model.validate().map_err(|e| ScenarioError::Field {
            source_name: IN_MEMORY.into(),
            field: "model",
            message: e.to_string(),
        })?;
        self.model = model;
        Ok(self)
    }

    /// The objective and the limits ([`Mission::tour`] without a `mission` block).
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn objective(&self) -> Objective {
        self.mission.objective
    }

    /// Each object's weight (file order): 1 unless a `max-weight` campaign says otherwise.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The objects, in file order (planner indices refer to this order).
    pub fn objects(&self) -> &[CatalogObject] {
        &self.objects
    }

    /// The objects whose element epoch is more than `max_days` from `t0`, with the distance
    /// in days: SGP4's accuracy degrades over weeks, so their legs are less trustworthy.
    pub fn stale_objects(&self, max_days: f64) -> Vec<(NoradId, f64)> {
        self.objects
            .iter()
            .filter_map(|o| {
                let days = (self.t0 - o.ephemeris.epoch()).num_seconds() as f64 / 86_400.0;
                (days.abs() > max_days).then_some((o.norad, days))
            })
            .collect()
    }

    /// The object indices of a visiting order given by NORAD id, checked: not empty, every id
    /// one of the scenario's and visited once, and (unless `partial`) every object visited.
    pub fn order_of(&self, ids: &[NoradId], partial: bool) -> Result<Vec<usize>, SequenceError> {
        if ids.is_empty() {
            return Err(SequenceError::Empty);
        }
        let unknown: Vec<NoradId> = ids
            .iter()
            .copied()
            .filter(|id| self.objects.iter().all(|o| o.norad != *id))
            .collect();
        if !unknown.is_empty() {
            return Err(SequenceError::Unknown(unknown));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(&twice) = ids.iter().find(|n| !seen.insert(**n)) {
            return Err(SequenceError::Twice(twice));
        }
        if !partial && ids.len() < self.objects.len() {
            return Err(SequenceError::Missing {
                visited: ids.len(),
                objects: self.objects.len(),
                missing: self
                    .objects
                    .iter()
                    .map(|o| o.norad)
                    .filter(|n| !ids.contains(n))
                    .collect(),
            });
        }
        Ok(self.indices_of(ids).unwrap_or_default())
    }

    /// Indices of these NORAD ids, for a visiting order given by id.
    pub fn indices_of(&self, norads: &[NoradId]) -> Option<Vec<usize>> {
        norads
            .iter()
            .map(|n| self.objects.iter().position(|o| o.norad == *n))
            .collect()
    }

    /// The problem of this scenario with a fresh leg oracle: its model's arrivals end at the
    /// horizon (`phasing`), and the oracle has the depot when refuelling is on.
    pub fn problem(&self) -> Result<Problem, ScenarioError> {
        let mission = self.mission;
        let objects: Vec<&CatalogObject> = self.objects.iter().collect();
        let model: std::sync::Arc<dyn kessler_transfers::TransferModel> = match self.model {
            ModelSpec::Phasing(m) if mission.horizon_s.is_finite() => {
                std::sync::Arc::new(m.with_deadline(mission.horizon_s))
            }
            other => other.build(),
        };
        let mut oracle = LegOracle::new(self.t0, self.parking, &objects, model)?;
        if let Some(r) = &mission.refuel {
            oracle = oracle.with_depot(r.depot);
        }
        Ok(Problem::new(oracle, self.rules(), self.weights.clone()))
    }

    /// The rules a plan of this scenario is held to: its mission's, with the transfer model's
    /// own budget and service time (a `min-time` tour's).
    pub fn rules(&self) -> Rules {
        let model = self.model.build();
        Rules::new(
            &self.mission,
            model.dv_budget_km_s(),
            model.service_time_s(),
        )
    }

    /// The leg oracle of this scenario's objects, parking orbit and model (a fresh cache):
    /// legs without the mission's rules (`kessler leg`, porkchops).
    pub fn oracle(&self) -> Result<LegOracle, ScenarioError> {
        Ok(self.problem()?.into_oracle())
    }
}

/// The most a scenario file may hold (GTOC9's 123 debris as a fleet scenario: 60 kB).
const MAX_SCENARIO_FILE_BYTES: u64 = 256 << 20;

/// A scenario file's text and its name for messages (the path as given).
pub(crate) fn read_text(path: &Path) -> Result<(String, String), ScenarioError> {
    let name = path.display().to_string();
    let text = kessler_io::read_text_bounded(path, MAX_SCENARIO_FILE_BYTES).map_err(|e| {
        ScenarioError::Io {
            path: name.clone(),
            action: "read",
            error: match e {
                kessler_io::IoError::Io { source, .. } => source,
                other => std::io::Error::other(other.reason()),
            },
        }
    })?;
    Ok((text, name))
}

/// A JSON error at its line and column of `source_name`.
pub(crate) fn json_error(e: serde_json::Error, source_name: &str) -> ScenarioError {
    // serde_json appends the position, which the message already leads with.
    let text = e.to_string();
    let position = format!(" at line {} column {}", e.line(), e.column());
    ScenarioError::Json {
        source_name: source_name.into(),
        line: e.line(),
        column: e.column(),
        message: text.strip_suffix(&position).unwrap_or(&text).to_string(),
    }
}

fn format_t0(t: &DateTime<Utc>) -> String {
    t.to_rfc3339_opts(SecondsFormat::AutoSi, true)
}

fn label(norad: NoradId, name: Option<&str>) -> String {
    match name {
        Some(n) if !n.trim().is_empty() => format!("{}, NORAD {norad}", n.trim()),
        _ => format!("NORAD {norad}"),
    }
}

/// One object from its TLE lines, with every check the catalog loader makes (length, ASCII,
/// checksums, catalog numbers, SGP4 initialisation) and the declared NORAD id.
pub(crate) fn parse_object(
    source_name: &str,
    index: usize,
    norad: NoradId,
    name: Option<&str>,
    tle: &[String; 2],
) -> Result<CatalogObject, ScenarioError> {
    let fail = |message: String| ScenarioError::Object {
        source_name: source_name.into(),
        index,
        label: label(norad, name),
        message,
    };
    if name.is_some_and(|n| n.contains(['\n', '\r'])) {
        return Err(fail("the name contains a line break".into()));
    }
    for (k, line) in tle.iter().enumerate() {
        if line.contains(['\n', '\r']) {
            return Err(fail(format!("TLE line {} contains a line break", k + 1)));
        }
        let expected = if k == 0 { "1 " } else { "2 " };
        if !line.starts_with(expected) {
            return Err(fail(format!(
                "TLE line {} must start with {expected:?}, got {:?}",
                k + 1,
                line.get(..line.len().min(12)).unwrap_or(line)
            )));
        }
    }
    let text = format!("{}\n{}\n", tle[0].trim_end(), tle[1].trim_end());
    let mut object = match Catalog::from_text(&text, source_name, LoadOptions::default()) {
        Ok(mut c) if c.objects.len() == 1 => c.objects.swap_remove(0),
        Ok(c) => {
            return Err(fail(format!(
                "the TLE lines hold {} element sets, expected one",
                c.objects.len()
            )));
        }
        Err(CatalogError::Record(e)) => return Err(fail(e.problem.to_string())),
        Err(e) => return Err(fail(e.to_string())),
    };
    if object.norad != norad {
        return Err(fail(format!(
            "\"norad\" is {norad} but the TLE lines are for {}",
            object.norad
        )));
    }
    object.name = name.map(str::to_string).filter(|n| !n.trim().is_empty());
    object.elements.object_name = object.name.clone();
    object.line = 0;
    Ok(object)
}

fn check_objects(source_name: &str, objects: &[CatalogObject]) -> Result<(), ScenarioError> {
    if objects.is_empty() {
        return Err(ScenarioError::NoObjects {
            source_name: source_name.into(),
        });
    }
    let mut seen = std::collections::HashMap::new();
    for (i, o) in objects.iter().enumerate() {
        if let Some(first) = seen.insert(o.norad, i) {
            return Err(ScenarioError::Duplicate {
                source_name: source_name.into(),
                norad: o.norad,
                first,
                second: i,
            });
        }
    }
    Ok(())
}

/// TLE lines for elements that came without them (OMM), via the project's TLE writer.
pub(crate) fn tle_lines_of(
    el: &sgp4::Elements,
    norad: NoradId,
) -> Result<[String; 2], TleWriteError> {
    let classification = match el.classification {
        sgp4::Classification::Unclassified => 'U',
        sgp4::Classification::Classified => 'C',
        sgp4::Classification::Secret => 'S',
    };
    let intl = el.international_designator.clone().unwrap_or_default();
    let mut tle = TleElements {
        name: None,
        norad,
        classification,
        intl_designator: intl,
        epoch: el.datetime.and_utc(),
        mean_motion_dot_rev_day2: el.mean_motion_dot,
        mean_motion_ddot_rev_day3: el.mean_motion_ddot,
        bstar_per_earth_radius: el.drag_term,
        element_set_number: u16::try_from(el.element_set_number % 10_000).unwrap_or(0),
        inclination_deg: el.inclination,
        raan_deg: el.right_ascension,
        eccentricity: el.eccentricity,
        arg_perigee_deg: el.argument_of_perigee,
        mean_anomaly_deg: el.mean_anomaly,
        mean_motion_rev_day: el.mean_motion,
        revolution_number: u32::try_from(el.revolution_number % 100_000).unwrap_or(0),
    };
    match format_tle_lines(&tle) {
        // An unusual designator must not make a scenario unwritable: it does not affect SGP4.
        Err(TleWriteError::IntlDesignator(_)) => {
            tle.intl_designator.clear();
            format_tle_lines(&tle)
        }
        other => other,
    }
}
