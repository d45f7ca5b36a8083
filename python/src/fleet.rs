//! Fleets from Python (objective `min-cost`): fleet scenarios, planned and scored as tours and
//! campaigns are (`kessler_adr.plan`, `kessler_adr.score`), and a `fleet solve` folder
//! checked under every rule (`kessler_adr.fleet_check`).

use std::path::PathBuf;
use std::sync::Arc;

use kessler_fleet::check::check_dir;
use kessler_planfile::{PlanFrame, PlanJson};
use kessler_planners::fleet::{FleetSource, FleetStop};
use kessler_planners::scenario::{FleetScenario, sample_fleets};
use kessler_planners::{Dest, Objective};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::plans::{one_planner, registry};
use crate::{require_file, to_json, value_error};

/// One fleet scenario: targets, mission rules, spacecraft, cost and how legs are flown.
#[pyclass(frozen, module = "kessler_adr._rust", name = "FleetScenario")]
pub struct PyFleetScenario {
    pub scenario: Arc<FleetScenario>,
}

impl PyFleetScenario {
    fn new(scenario: FleetScenario) -> Self {
        Self {
            scenario: Arc::new(scenario),
        }
    }
}

#[pymethods]
impl PyFleetScenario {
    /// Loads a fleet scenario file (JSON, as ``kessler scenario sample --problem`` writes).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        require_file(&path)?;
        FleetScenario::load(&path)
            .map(Self::new)
            .map_err(value_error)
    }

    /// Parses a fleet scenario from its JSON text.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_json(text: &str, source: &str) -> PyResult<Self> {
        FleetScenario::from_json(text, source)
            .map(Self::new)
            .map_err(value_error)
    }

    /// Draws ``count`` fleet scenarios of ``objects`` targets of ``problem`` (``gtoc9``, a
    /// GTOC9 debris file or a catalogue), as ``kessler scenario sample --problem`` does.
    #[staticmethod]
    #[pyo3(signature = (problem = "gtoc9", count = 1, objects = 10, seed = 1, window_days = 730.0))]
    fn sample(
        problem: &str,
        count: usize,
        objects: usize,
        seed: u64,
        window_days: f64,
    ) -> PyResult<Vec<Self>> {
        let source = FleetSource::new(problem, window_days);
        let base = FleetScenario::new(source.load().map_err(value_error)?).map_err(value_error)?;
        sample_fleets(&base, count, objects, seed)
            .map(|v| v.into_iter().map(Self::new).collect())
            .map_err(value_error)
    }

    fn to_json(&self) -> String {
        self.scenario.to_json()
    }

    fn __len__(&self) -> usize {
        self.scenario.fleet().targets.len()
    }

    fn __repr__(&self) -> String {
        let f = self.scenario.fleet();
        format!(
            "FleetScenario({}, {} targets, window days {}–{})",
            f.name,
            f.targets.len(),
            f.rules.window_start_day,
            f.rules.window_end_day
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = py.get_type::<Self>().getattr("from_json")?;
        let args = (slf.get().scenario.to_json(), "<pickle>").into_pyobject(py)?;
        PyTuple::new(py, [ctor, args.into_any()])
    }

    /// The targets' ids, in the scenario's order.
    #[getter]
    fn ids(&self) -> Vec<u32> {
        self.scenario.fleet().targets.iter().map(|t| t.id).collect()
    }

    /// The objective (``min-cost``).
    #[getter]
    fn objective(&self) -> &'static str {
        Objective::MinCost.name()
    }
}

/// Plans a fleet scenario with one fleet planner; as ``kessler plan --json`` lists it.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "fleet-pilot", seed = 0))]
pub fn _plan_fleet(
    py: Python<'_>,
    scenario: &PyFleetScenario,
    planner: &str,
    seed: u64,
) -> PyResult<String> {
    let named = one_planner(&registry(None)?, planner, Objective::MinCost)?;
    let scenario = scenario.scenario.clone();
    py.detach(move || {
        let (plan, timing) =
            kessler_eval::run_planner(scenario.as_ref(), named.planner.as_ref(), seed)
                .map_err(value_error)?;
        to_json(&PlanJson::new(
            &named.label,
            &PlanFrame::of_fleet(&scenario),
            &plan,
            timing,
        ))
    })
}

/// Flies a fleet's stops — ``("launch",)`` before each mission, then ``(id, arrive_s,
/// revs)`` per target — under every mission rule; as ``kessler score --json``.
#[pyfunction]
#[pyo3(signature = (scenario, stops, partial = false))]
pub fn _score_fleet(
    py: Python<'_>,
    scenario: &PyFleetScenario,
    stops: Vec<(String, f64, u32)>,
    partial: bool,
) -> PyResult<String> {
    let scenario = scenario.scenario.clone();
    let f = scenario.fleet();
    let mut given = Vec::with_capacity(stops.len());
    for (what, arrive_s, revs) in stops {
        let dest = if what == "launch" {
            Dest::Launch
        } else {
            let id: u32 = what
                .parse()
                .map_err(|_| value_error(format!("stop {what:?} is neither launch nor an id")))?;
            Dest::Object(
                f.target_index(id)
                    .ok_or_else(|| value_error(format!("{id} is not a target of this fleet")))?,
            )
        };
        given.push(FleetStop {
            dest,
            arrive_s,
            revs,
        });
    }
    py.detach(move || {
        let problem = scenario.problem().map_err(value_error)?;
        let flight = problem.fly_fleet(&given, partial).map_err(|e| {
            value_error(format!("the stops do not fly under the fleet's rules: {e}"))
        })?;
        to_json(&PlanJson::scored(&PlanFrame::of_problem(&problem), &flight))
    })
}

/// Checks a folder of GTOC9 mission files (``kessler fleet solve``'s) under every rule, with
/// the problem its ``problem.json`` records (else GTOC9): the report as JSON.
#[pyfunction]
pub fn _fleet_check(py: Python<'_>, dir: PathBuf) -> PyResult<String> {
    require_file(&dir)?;
    py.detach(move || {
        let source = kessler_fleet::recorded_source(&dir).map_err(value_error)?;
        let problem = source.load().map_err(value_error)?;
        let report = check_dir(&problem, &dir).map_err(value_error)?;
        let missions: Vec<serde_json::Value> = report
            .missions
            .iter()
            .map(|m| {
                serde_json::json!({
                    "file": m.file,
                    "debris": m.targets,
                    "epochs_mjd2000": m.arrivals_day,
                    "dv_km_s": m.dv_km_s(),
                    "transfers_dv_km_s": m.transfers_dv_km_s,
                    "m0_kg": m.m0_kg,
                    "cost_meur": m.cost_meur,
                    "worst_miss_km": m.worst_miss_km,
                    "violations": m.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
                })
            })
            .collect();
        let out = serde_json::json!({
            "j_meur": report.j_meur,
            "valid": report.is_valid(),
            "removed": report.removed,
            "targets": report.targets,
            "missions": missions,
            "violations": report.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
            "text": kessler_fleet::check::report_text(&report),
        });
        to_json(&out)
    })
}
