//! Fleet scenario files: one fleet problem (objective `min-cost`), self-contained — every
//! target with its orbit, the mission rules, the spacecraft, the cost and how legs are flown —
//! so that a plan can be checked anywhere from the file alone.
//!
//! ```json
//! {
//!   "version": 2,
//!   "kind": "fleet",
//!   "name": "gtoc9",
//!   "rules": {"stay_days": 5.0, "max_rendezvous_gap_days": 30.0, "mission_gap_days": 30.0,
//!             "window_start_day": 23467.0, "window_end_day": 26419.0, "min_perigee_km": 6600.0,
//!             "position_tol_km": 0.1, "velocity_tol_km_s": 0.001},
//!   "spacecraft": {"dry_kg": 2000.0, "max_propellant_kg": 5000.0, "package_kg": 30.0,
//!                  "isp_s": 340.0, "g0_m_s2": 9.80665},
//!   "cost": {"base_meur": 55.0, "alpha_meur_per_kg2": 2e-6},
//!   "flight": {"final_revs": 1, "polish_evaluations": 20},
//!   "targets": [{"id": 0, "epoch_day": 23557.2, "a_km": 7172.1, "e": 0.018, "i_rad": 1.73,
//!                "raan_rad": 0.89, "argp_rad": 1.29, "mean_anomaly_rad": 0.43}]
//! }
//! ```
//!
//! A target with `tle` lines instead of elements moves by SGP4 (a catalogue problem); its mean
//! elements are the TLE's. Days are MJD2000 (days since 2000-01-01 00:00 UTC).

use std::path::Path;

use kessler_orbits::NoradId;
use kessler_orbits::j2::{GTOC9, SecularJ2Orbit};
use serde::{Deserialize, Serialize};

use super::{ScenarioError, parse_object, tle_lines_of};
use crate::fleet::mass::{CostModel, MassModel};
use crate::fleet::problem::{FleetProblem, FleetTarget, MissionRules, TargetMotion};
use crate::problem::Problem;

/// The `kind` of a fleet scenario file.
pub const FLEET_KIND: &str = "fleet";

/// A fleet scenario: a [`FleetProblem`] as a file.
#[derive(Debug, Clone)]
pub struct FleetScenario {
    problem: FleetProblem,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FleetFile {
    version: u32,
    kind: String,
    name: String,
    rules: RulesFile,
    spacecraft: SpacecraftFile,
    cost: CostFile,
    flight: FlightFile,
    targets: Vec<TargetFile>,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RulesFile {
    stay_days: f64,
    max_rendezvous_gap_days: f64,
    mission_gap_days: f64,
    window_start_day: f64,
    window_end_day: f64,
    min_perigee_km: f64,
    position_tol_km: f64,
    velocity_tol_km_s: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpacecraftFile {
    dry_kg: f64,
    max_propellant_kg: f64,
    package_kg: f64,
    isp_s: f64,
    g0_m_s2: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CostFile {
    base_meur: f64,
    alpha_meur_per_kg2: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FlightFile {
    final_revs: u32,
    polish_evaluations: usize,
    /// Absent from files written before the impulses were optimised: none.
    #[serde(default, skip_serializing_if = "is_zero")]
    impulse_evaluations: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetFile {
    id: NoradId,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tle: Option<[String; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    epoch_day: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a_km: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    i_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    raan_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    argp_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mean_anomaly_rad: Option<f64>,
}

/// Whether scenario JSON is a fleet's (its `kind` is `fleet`).
pub fn is_fleet_json(value: &serde_json::Value) -> bool {
    value.get("kind").and_then(|k| k.as_str()) == Some(FLEET_KIND)
}

impl FleetScenario {
    /// The scenario of a fleet problem.
    pub fn new(problem: FleetProblem) -> Result<Self, ScenarioError> {
        if problem.targets.is_empty() {
            return Err(ScenarioError::NoObjects {
                source_name: problem.name.clone(),
            });
        }
        Ok(Self { problem })
    }

    pub fn fleet(&self) -> &FleetProblem {
        &self.problem
    }

    /// The one problem description every planner takes (objective `min-cost`).
    pub fn problem(&self) -> Result<Problem, ScenarioError> {
        Ok(Problem::fleet(self.problem.clone())?)
    }

    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (text, name) = super::read_text(path)?;
        Self::from_json(&text, &name)
    }

    /// Parses a fleet scenario; `source_name` prefixes every message.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let file: FleetFile =
            serde_json::from_str(text).map_err(|e| super::json_error(e, source_name))?;
        let field = |field: &'static str, message: String| ScenarioError::Field {
            source_name: source_name.into(),
            field,
            message,
        };
        if file.version != super::SCENARIO_VERSION {
            return Err(ScenarioError::Version {
                source_name: source_name.into(),
                found: file.version.to_string(),
            });
        }
        if file.kind != FLEET_KIND {
            return Err(field("kind", format!("{:?} is not \"fleet\"", file.kind)));
        }
        let rules = check_rules(&file.rules).map_err(|(f, m)| field(f, m))?;
        let mass = check_spacecraft(&file.spacecraft).map_err(|(f, m)| field(f, m))?;
        let cost = check_cost(&file.cost).map_err(|(f, m)| field(f, m))?;
        let f = &file.flight;
        if f.polish_evaluations > 10_000 || f.impulse_evaluations > 10_000 || f.final_revs > 20 {
            return Err(field(
                "flight",
                "polish_evaluations and impulse_evaluations must be at most 10000 and final_revs at most 20".into(),
            ));
        }
        let targets = file
            .targets
            .iter()
            .enumerate()
            .map(|(k, t)| target_of(source_name, k, t))
            .collect::<Result<Vec<_>, _>>()?;
        check_ids(source_name, &targets)?;
        let problem = FleetProblem {
            name: file.name,
            model: GTOC9,
            targets,
            mass,
            cost,
            rules,
            flight: kessler_transfers::drift_leg::DriftLegOptions {
                final_revs: file.flight.final_revs,
                polish_evaluations: file.flight.polish_evaluations,
                impulse_evaluations: file.flight.impulse_evaluations,
                ..crate::fleet::problem::DEFAULT_FLIGHT
            },
        };
        Self::new(problem).map_err(|_| ScenarioError::NoObjects {
            source_name: source_name.into(),
        })
    }

    /// The file's text (pretty JSON; every number as it is, so a file read back is the same
    /// problem to the bit).
    pub fn to_json(&self) -> String {
        let p = &self.problem;
        let r = &p.rules;
        let file = FleetFile {
            version: super::SCENARIO_VERSION,
            kind: FLEET_KIND.into(),
            name: p.name.clone(),
            rules: RulesFile {
                stay_days: r.stay_days,
                max_rendezvous_gap_days: r.max_rendezvous_gap_days,
                mission_gap_days: r.mission_gap_days,
                window_start_day: r.window_start_day,
                window_end_day: r.window_end_day,
                min_perigee_km: r.min_perigee_km,
                position_tol_km: r.position_tol_km,
                velocity_tol_km_s: r.velocity_tol_km_s,
            },
            spacecraft: SpacecraftFile {
                dry_kg: p.mass.dry_kg,
                max_propellant_kg: p.mass.max_propellant_kg,
                package_kg: p.mass.package_kg,
                isp_s: p.mass.isp_s,
                g0_m_s2: p.mass.g0_m_s2,
            },
            cost: CostFile {
                base_meur: p.cost.base_meur,
                alpha_meur_per_kg2: p.cost.alpha_meur_per_kg2,
            },
            flight: FlightFile {
                final_revs: p.flight.final_revs,
                polish_evaluations: p.flight.polish_evaluations,
                impulse_evaluations: p.flight.impulse_evaluations,
            },
            targets: p.targets.iter().map(target_file).collect(),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default() + "\n"
    }

    /// The same problem on a subset of its targets (indices), in that order.
    pub fn subset(&self, indices: &[usize]) -> Result<Self, ScenarioError> {
        let mut problem = self.problem.clone();
        problem.targets = indices
            .iter()
            .filter_map(|&i| self.problem.targets.get(i).cloned())
            .collect();
        Self::new(problem)
    }
}

type FieldError = (&'static str, String);

fn check_number(
    name: &'static str,
    v: f64,
    ok: impl Fn(f64) -> bool,
    rule: &str,
) -> Result<f64, FieldError> {
    if v.is_finite() && ok(v) {
        Ok(v)
    } else {
        Err((name, format!("{v} {rule}")))
    }
}

fn check_rules(r: &RulesFile) -> Result<MissionRules, FieldError> {
    let non_negative = |v: f64| v >= 0.0;
    let positive = |v: f64| v > 0.0;
    let day = |v: f64| (-1e5..=1e5).contains(&v);
    let rules = MissionRules {
        stay_days: check_number("rules.stay_days", r.stay_days, non_negative, "must be ≥ 0")?,
        max_rendezvous_gap_days: check_number(
            "rules.max_rendezvous_gap_days",
            r.max_rendezvous_gap_days,
            |v| v > 0.0 && v <= 3650.0,
            "must be in (0, 3650]",
        )?,
        mission_gap_days: check_number(
            "rules.mission_gap_days",
            r.mission_gap_days,
            non_negative,
            "must be ≥ 0",
        )?,
        window_start_day: check_number(
            "rules.window_start_day",
            r.window_start_day,
            day,
            "must be a day (MJD2000) within ±100000",
        )?,
        window_end_day: check_number(
            "rules.window_end_day",
            r.window_end_day,
            |v| day(v) && v > r.window_start_day && v - r.window_start_day <= 36_525.0,
            "must be after window_start_day, by at most 100 years",
        )?,
        min_perigee_km: check_number(
            "rules.min_perigee_km",
            r.min_perigee_km,
            non_negative,
            "must be ≥ 0",
        )?,
        position_tol_km: check_number(
            "rules.position_tol_km",
            r.position_tol_km,
            positive,
            "must be > 0",
        )?,
        velocity_tol_km_s: check_number(
            "rules.velocity_tol_km_s",
            r.velocity_tol_km_s,
            positive,
            "must be > 0",
        )?,
    };
    Ok(rules)
}

fn check_spacecraft(s: &SpacecraftFile) -> Result<MassModel, FieldError> {
    let positive = |v: f64| v > 0.0;
    Ok(MassModel {
        dry_kg: check_number("spacecraft.dry_kg", s.dry_kg, positive, "must be > 0")?,
        max_propellant_kg: check_number(
            "spacecraft.max_propellant_kg",
            s.max_propellant_kg,
            positive,
            "must be > 0",
        )?,
        package_kg: check_number(
            "spacecraft.package_kg",
            s.package_kg,
            |v| v >= 0.0,
            "must be ≥ 0",
        )?,
        isp_s: check_number("spacecraft.isp_s", s.isp_s, positive, "must be > 0")?,
        g0_m_s2: check_number("spacecraft.g0_m_s2", s.g0_m_s2, positive, "must be > 0")?,
    })
}

fn check_cost(c: &CostFile) -> Result<CostModel, FieldError> {
    Ok(CostModel {
        base_meur: check_number("cost.base_meur", c.base_meur, |v| v >= 0.0, "must be ≥ 0")?,
        alpha_meur_per_kg2: check_number(
            "cost.alpha_meur_per_kg2",
            c.alpha_meur_per_kg2,
            |v| v >= 0.0,
            "must be ≥ 0",
        )?,
    })
}

fn target_of(
    source_name: &str,
    index: usize,
    t: &TargetFile,
) -> Result<FleetTarget, ScenarioError> {
    let fail = |message: String| ScenarioError::Object {
        source_name: source_name.into(),
        index,
        label: format!("target {}", t.id),
        message,
    };
    let name = t.name.clone().unwrap_or_else(|| format!("debris {}", t.id));
    if let Some(tle) = &t.tle {
        let object = parse_object(source_name, index, t.id, t.name.as_deref(), tle)?;
        return Ok(FleetTarget {
            name,
            ..FleetTarget::of_catalog(&object)
        });
    }
    let get = |field: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
        match v {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(fail(format!("{field} = {x} is not a finite number"))),
            None => Err(fail(format!("{field} is missing (or give \"tle\")"))),
        }
    };
    let orbit = SecularJ2Orbit {
        epoch_day: get("epoch_day", t.epoch_day)?,
        a_km: get("a_km", t.a_km)?,
        e: get("e", t.e)?,
        i_rad: get("i_rad", t.i_rad)?,
        raan_rad: get("raan_rad", t.raan_rad)?,
        argp_rad: get("argp_rad", t.argp_rad)?,
        mean_anomaly_rad: get("mean_anomaly_rad", t.mean_anomaly_rad)?,
    };
    if !(orbit.a_km * (1.0 - orbit.e) > 6_378.0 && (0.0..1.0).contains(&orbit.e)) {
        return Err(fail(format!(
            "a_km = {} and e = {} are not an orbit above the Earth",
            orbit.a_km, orbit.e
        )));
    }
    if !(0.0..=std::f64::consts::PI).contains(&orbit.i_rad) {
        return Err(fail(format!("i_rad = {} is not in [0, π]", orbit.i_rad)));
    }
    Ok(FleetTarget {
        id: t.id,
        name,
        mean: orbit,
        motion: TargetMotion::Secular,
    })
}

fn check_ids(source_name: &str, targets: &[FleetTarget]) -> Result<(), ScenarioError> {
    let mut seen = std::collections::HashMap::new();
    for (k, t) in targets.iter().enumerate() {
        if let Some(first) = seen.insert(t.id, k) {
            return Err(ScenarioError::Duplicate {
                source_name: source_name.into(),
                norad: t.id,
                first,
                second: k,
            });
        }
    }
    Ok(())
}

fn target_file(t: &FleetTarget) -> TargetFile {
    let name = Some(t.name.clone()).filter(|n| *n != format!("debris {}", t.id));
    match &t.motion {
        TargetMotion::Sgp4 { elements, .. } => TargetFile {
            id: t.id,
            name,
            tle: tle_lines_of(elements, t.id).ok(),
            ..empty_target(t.id)
        },
        TargetMotion::Secular => {
            let o = &t.mean;
            TargetFile {
                id: t.id,
                name,
                tle: None,
                epoch_day: Some(o.epoch_day),
                a_km: Some(o.a_km),
                e: Some(o.e),
                i_rad: Some(o.i_rad),
                raan_rad: Some(o.raan_rad),
                argp_rad: Some(o.argp_rad),
                mean_anomaly_rad: Some(o.mean_anomaly_rad),
            }
        }
    }
}

fn empty_target(id: NoradId) -> TargetFile {
    TargetFile {
        id,
        name: None,
        tle: None,
        epoch_day: None,
        a_km: None,
        e: None,
        i_rad: None,
        raan_rad: None,
        argp_rad: None,
        mean_anomaly_rad: None,
    }
}

/// `count` fleet scenarios of `size` distinct targets each drawn from `base` (scenario `k`
/// from its own stream of `seed`), the targets in index order, the rules unchanged.
pub fn sample_fleets(
    base: &FleetScenario,
    count: usize,
    size: usize,
    seed: u64,
) -> Result<Vec<FleetScenario>, super::SampleError> {
    let n = base.problem.targets.len();
    if size == 0 {
        return Err(super::SampleError::ZeroSize);
    }
    if size > n {
        return Err(super::SampleError::TooFewObjects { size, available: n });
    }
    (0..count)
        .map(|k| {
            let mut r = crate::rng::rng(seed, k as u64 + 1);
            let mut picked = crate::rng::permutation(&mut r, n);
            picked.truncate(size);
            picked.sort_unstable();
            let mut s = base
                .subset(&picked)
                .map_err(|_| super::SampleError::TooFewObjects { size, available: n })?;
            s.problem.name = format!("{}-{size}-{k:03}", base.problem.name);
            Ok(s)
        })
        .collect()
}

/// A scenario file of either kind: a tour's or campaign's ([`Scenario`]), or a fleet's.
#[derive(Debug, Clone)]
pub enum AnyScenario {
    Legs(super::Scenario),
    Fleet(FleetScenario),
}

impl AnyScenario {
    /// Reads a scenario file of either kind (a fleet's says `"kind": "fleet"`).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (text, name) = super::read_text(path)?;
        Self::from_json(&text, &name)
    }

    pub fn from_json(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| super::json_error(e, source_name))?;
        if is_fleet_json(&value) {
            FleetScenario::from_json(text, source_name).map(Self::Fleet)
        } else {
            super::Scenario::from_json(text, source_name).map(Self::Legs)
        }
    }

    pub fn objective(&self) -> crate::Objective {
        match self {
            Self::Legs(s) => s.objective(),
            Self::Fleet(_) => crate::Objective::MinCost,
        }
    }

    pub fn problem(&self) -> Result<Problem, ScenarioError> {
        match self {
            Self::Legs(s) => s.problem(),
            Self::Fleet(s) => s.problem(),
        }
    }

    pub fn to_json(&self) -> String {
        match self {
            Self::Legs(s) => s.to_json(),
            Self::Fleet(s) => s.to_json(),
        }
    }

    /// Its objects (a fleet's targets): how many.
    pub fn objects_len(&self) -> usize {
        match self {
            Self::Legs(s) => s.objects().len(),
            Self::Fleet(s) => s.fleet().targets.len(),
        }
    }

    /// A tour's or campaign's scenario (`None` for a fleet).
    pub fn as_legs(&self) -> Option<&super::Scenario> {
        match self {
            Self::Legs(s) => Some(s),
            Self::Fleet(_) => None,
        }
    }

    /// A fleet's scenario (`None` for a tour or a campaign).
    pub fn as_fleet(&self) -> Option<&FleetScenario> {
        match self {
            Self::Legs(_) => None,
            Self::Fleet(s) => Some(s),
        }
    }

    /// The format version of the file it was read from, when older (it was migrated).
    pub fn migrated_from(&self) -> Option<u32> {
        self.as_legs().and_then(super::Scenario::migrated_from)
    }
}

impl From<super::Scenario> for AnyScenario {
    fn from(s: super::Scenario) -> Self {
        Self::Legs(s)
    }
}

impl From<FleetScenario> for AnyScenario {
    fn from(s: FleetScenario) -> Self {
        Self::Fleet(s)
    }
}

/// What a problem is built from: a scenario of either kind.
pub trait ProblemSource: Sync {
    /// A fresh problem (a new leg cache).
    fn problem(&self) -> Result<Problem, ScenarioError>;
}

impl ProblemSource for super::Scenario {
    fn problem(&self) -> Result<Problem, ScenarioError> {
        super::Scenario::problem(self)
    }
}

impl ProblemSource for FleetScenario {
    fn problem(&self) -> Result<Problem, ScenarioError> {
        FleetScenario::problem(self)
    }
}

impl ProblemSource for AnyScenario {
    fn problem(&self) -> Result<Problem, ScenarioError> {
        AnyScenario::problem(self)
    }
}
