//! `kessler_adr._rust`: the Rust side of the Python package. It wraps the kessler crates and
//! re-implements none of them; the pure-Python modules of `kessler_adr` give it its final
//! shape (numpy arrays, `Plan`, the Gymnasium environment).
//!
//! Conventions: every long computation runs with the GIL released (`Python::detach`); every
//! error of the Rust library becomes a `ValueError` carrying its message (a missing file a
//! `FileNotFoundError`); results with many fields cross as the CLI's JSON, so that Python and
//! the CLI see one shape.

mod fleet;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use glam::DVec3;
use kessler_eval::summary::write_evaluation_report;
use kessler_eval::{EvalOptions, NamedScenario, Progress};
use kessler_learn::{
    DebrisEnv, EpisodeSource, Opened, PointerConfig, TrainConfig, TrainRun, TrainSpec, WarmStart,
};
use kessler_orbits::time::{format_utc, parse_utc};
use kessler_orbits::{Catalog, LoadOptions, NoradId, read_catalog_bytes};
use kessler_planfile::{LegJson, PlanFrame, PlanJson};
use kessler_planners::Dest;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{
    ModelSpec, Scenario, SequenceError, SplitName, sample_scenarios, split_objects,
};
use kessler_transfers::Branch;
use kessler_transfers::lambert::solve_lambert_each;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `FileNotFoundError` for a path that does not exist, so that Python code can tell a typo in
/// a path from a bad file.
fn require_file(path: &Path) -> PyResult<()> {
    if path.exists() {
        Ok(())
    } else {
        Err(PyFileNotFoundError::new_err(format!(
            "{}: no such file or directory",
            path.display()
        )))
    }
}

fn to_json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(value_error)
}

/// `numpy.asarray(data, dtype)` reshaped to `shape`: arrays cross as Python lists and numpy
/// makes them arrays (no numpy C API, so the abi3 wheel works with any numpy).
fn ndarray<'py, T: IntoPyObject<'py>>(
    py: Python<'py>,
    data: T,
    dtype: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    np.call_method1("asarray", (data, dtype))?
        .call_method1("reshape", (PyTuple::new(py, shape)?,))
}

/// An instant given as an ISO 8601 string or a `datetime` (naive = UTC).
fn utc_text(at: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = at.extract::<String>() {
        return Ok(s);
    }
    if at.hasattr("isoformat")? && at.hasattr("astimezone")? {
        let py = at.py();
        let mut at = at.clone();
        if !at.getattr("tzinfo")?.is_none() {
            let utc = py.import("datetime")?.getattr("timezone")?.getattr("utc")?;
            let kwargs = pyo3::types::PyDict::new(py);
            kwargs.set_item("tzinfo", py.None())?;
            at =
                at.call_method1("astimezone", (utc,))?
                    .call_method("replace", (), Some(&kwargs))?;
        }
        let text: String = at.call_method0("isoformat")?.extract()?;
        return Ok(format!("{text}Z"));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "at_utc must be an ISO 8601 string or a datetime.datetime",
    ))
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

fn model_spec(name: &str) -> PyResult<ModelSpec> {
    ModelSpec::default_named(name).ok_or_else(|| {
        value_error(format!(
            "model {name:?}: known transfer models are paper, min-time and phasing"
        ))
    })
}

/// How a catalog was made, enough to make it again in another process (pickling).
#[derive(Clone)]
enum CatalogOrigin {
    Builtin,
    Bytes {
        bytes: Arc<Vec<u8>>,
        source: String,
        skip_bad: bool,
    },
}

/// A catalog of element sets (TLE, 3LE, OMM JSON or OMM CSV), every record checked.
#[pyclass(frozen, module = "kessler_adr._rust", name = "Catalog")]
struct PyCatalog {
    catalog: Arc<Catalog>,
    origin: CatalogOrigin,
}

impl PyCatalog {
    fn from_origin(origin: CatalogOrigin) -> PyResult<Self> {
        let catalog = match &origin {
            CatalogOrigin::Builtin => kessler_synth::default_catalog().map_err(value_error)?,
            CatalogOrigin::Bytes {
                bytes,
                source,
                skip_bad,
            } => Catalog::from_bytes(
                bytes,
                source,
                LoadOptions {
                    skip_bad: *skip_bad,
                    format: None,
                },
            )
            .map_err(value_error)?,
        };
        Ok(Self {
            catalog: Arc::new(catalog),
            origin,
        })
    }
}

/// A catalogue argument: a ``Catalog``, or the path of a catalogue file (``str`` or
/// ``os.PathLike``), loaded as ``Catalog.load`` loads it.
#[derive(FromPyObject)]
enum CatalogArg<'py> {
    Loaded(PyRef<'py, PyCatalog>),
    Path(PathBuf),
}

impl CatalogArg<'_> {
    fn catalog(&self, py: Python<'_>) -> PyResult<Arc<Catalog>> {
        match self {
            Self::Loaded(c) => Ok(c.catalog.clone()),
            Self::Path(path) => Ok(PyCatalog::load(py, path.clone(), false)?.catalog),
        }
    }
}

#[pymethods]
impl PyCatalog {
    /// Loads a catalog file. A bad record raises ``ValueError`` naming the file, line, object
    /// and problem; with ``skip_bad=True`` the good records load and the bad ones are listed
    /// in ``skipped``.
    #[staticmethod]
    #[pyo3(signature = (path, skip_bad = false))]
    fn load(py: Python<'_>, path: PathBuf, skip_bad: bool) -> PyResult<Self> {
        require_file(&path)?;
        let source = path.display().to_string();
        py.detach(|| {
            // Read as `Catalog::load` reads (bounded, refused early), and kept for pickling.
            let bytes = read_catalog_bytes(&path, &source, None).map_err(value_error)?;
            Self::from_origin(CatalogOrigin::Bytes {
                bytes: Arc::new(bytes),
                source,
                skip_bad,
            })
        })
    }

    /// The built-in synthetic Iridium 33 debris cloud (what the CLI uses without --catalog).
    #[staticmethod]
    fn builtin(py: Python<'_>) -> PyResult<Self> {
        py.detach(|| Self::from_origin(CatalogOrigin::Builtin))
    }

    #[staticmethod]
    fn _from_pickle(kind: &str, bytes: Vec<u8>, source: String, skip_bad: bool) -> PyResult<Self> {
        match kind {
            "builtin" => Self::from_origin(CatalogOrigin::Builtin),
            _ => Self::from_origin(CatalogOrigin::Bytes {
                bytes: Arc::new(bytes),
                source,
                skip_bad,
            }),
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let ctor = py.get_type::<Self>().getattr("_from_pickle")?;
        let args = match &this.origin {
            CatalogOrigin::Builtin => ("builtin", PyBytes::new(py, b""), String::new(), false),
            CatalogOrigin::Bytes {
                bytes,
                source,
                skip_bad,
            } => ("bytes", PyBytes::new(py, bytes), source.clone(), *skip_bad),
        };
        PyTuple::new(py, [ctor, args.into_pyobject(py)?.into_any()])
    }

    fn __len__(&self) -> usize {
        self.catalog.objects.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Catalog({:?}, {} objects, {} skipped)",
            self.catalog.source,
            self.catalog.objects.len(),
            self.catalog.skipped.len()
        )
    }

    /// Where the catalog came from (its path, or the built-in data's name).
    #[getter]
    fn source(&self) -> String {
        self.catalog.source.clone()
    }

    /// NORAD catalog numbers, in file order (int64 array).
    #[getter]
    fn norad<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let ids: Vec<NoradId> = self.catalog.objects.iter().map(|o| o.norad).collect();
        let n = ids.len();
        ndarray(py, ids, "int64", &[n])
    }

    /// Object names (``None`` where the record has none), in file order.
    #[getter]
    fn names(&self) -> Vec<Option<String>> {
        self.catalog
            .objects
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// The records skipped under ``skip_bad=True``, each as its error message.
    #[getter]
    fn skipped(&self) -> Vec<String> {
        self.catalog
            .skipped
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// SGP4 states of every object at ``at_utc`` (ISO 8601 text or a ``datetime``, naive =
    /// UTC): an ``(n, 6)`` array of TEME position (km) and velocity (km/s). An object whose
    /// state is impossible (decayed) raises ``ValueError`` naming it.
    fn states<'py>(
        &self,
        py: Python<'py>,
        at_utc: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = parse_utc(&utc_text(at_utc)?).map_err(value_error)?;
        let catalog = self.catalog.clone();
        let n = catalog.objects.len();
        let flat = py.detach(move || {
            let mut out = Vec::with_capacity(catalog.objects.len() * 6);
            for o in &catalog.objects {
                let s = o.ephemeris.state_at(&t).map_err(|e| {
                    value_error(format!("{} at {}: {e}", o.label(), format_utc(&t)))
                })?;
                out.extend(s.position_km.to_array());
                out.extend(s.velocity_km_s.to_array());
            }
            PyResult::Ok(out)
        })?;
        ndarray(py, flat, "float64", &[n, 6])
    }
}

/// One scenario: t0, the parking orbit, the transfer model and the objects to visit.
#[pyclass(frozen, module = "kessler_adr._rust", name = "Scenario")]
struct PyScenario {
    scenario: Arc<Scenario>,
}

impl PyScenario {
    fn new(scenario: Scenario) -> Self {
        Self {
            scenario: Arc::new(scenario),
        }
    }
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario file (JSON, as ``kessler scenario sample`` writes).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        require_file(&path)?;
        Scenario::load(&path).map(Self::new).map_err(value_error)
    }

    /// Parses a scenario from its JSON text.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_json(text: &str, source: &str) -> PyResult<Self> {
        Scenario::from_json(text, source)
            .map(Self::new)
            .map_err(value_error)
    }

    /// Draws ``count`` scenarios of ``objects`` objects from one split of ``catalog``
    /// (SPEC §5: a 70/15/15 split by ``split_seed``, t0 in the 4 days after the median
    /// epoch), exactly as ``kessler scenario sample`` does with the same seeds.
    #[staticmethod]
    #[pyo3(signature = (catalog, split = "eval", count = 1, objects = 10, seed = 1, model = "paper", split_seed = DEFAULT_SPLIT_SEED))]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments
    fn sample(
        py: Python<'_>,
        catalog: CatalogArg<'_>,
        split: &str,
        count: usize,
        objects: usize,
        seed: u64,
        model: &str,
        split_seed: u64,
    ) -> PyResult<Vec<Self>> {
        let split: SplitName = split.parse().map_err(value_error)?;
        let model = model_spec(model)?;
        let catalog = catalog.catalog(py)?;
        py.detach(move || {
            let sets = split_objects(&catalog, split_seed);
            sample_scenarios(&catalog, sets.get(split), count, objects, &model, seed)
                .map(|v| v.into_iter().map(Self::new).collect())
                .map_err(value_error)
        })
    }

    /// A scenario of ``catalog``'s objects ``norad`` (in this order) at ``t0_utc``, from the
    /// parking orbit ``(alt_km, inc_deg, raan_deg, u_deg)`` (default: SPEC §3's, derived from
    /// the objects) with the transfer model ``model``.
    #[staticmethod]
    #[pyo3(signature = (catalog, norad, t0_utc, parking = None, model = "paper"))]
    fn from_catalog(
        py: Python<'_>,
        catalog: CatalogArg<'_>,
        norad: Vec<i64>,
        t0_utc: &Bound<'_, PyAny>,
        parking: Option<(f64, f64, f64, f64)>,
        model: &str,
    ) -> PyResult<Self> {
        let t0 = parse_utc(&utc_text(t0_utc)?).map_err(value_error)?;
        let ids = norad_ids(norad)?;
        let parking = parking
            .map(|(a, i, r, u)| kessler_orbits::ParkingOrbit::new(a, i, r, u))
            .transpose()
            .map_err(value_error)?;
        let catalog = catalog.catalog(py)?;
        Scenario::from_catalog(&catalog, &ids, t0, parking, model_spec(model)?)
            .map(Self::new)
            .map_err(value_error)
    }

    /// The scenario as JSON (the file format).
    fn to_json(&self) -> String {
        self.scenario.to_json()
    }

    /// Writes the scenario file; an existing file is replaced only with ``force=True``.
    #[pyo3(signature = (path, force = false))]
    fn save(&self, path: PathBuf, force: bool) -> PyResult<()> {
        kessler_io::check_output(&path, force, &[]).map_err(value_error)?;
        self.scenario.save(&path).map_err(value_error)
    }

    fn __len__(&self) -> usize {
        self.scenario.objects().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(t0={}, {} objects, model={})",
            format_utc(&self.scenario.t0()),
            self.scenario.objects().len(),
            self.scenario.model().name()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = py.get_type::<Self>().getattr("from_json")?;
        let args = (slf.get().scenario.to_json(), "<pickle>").into_pyobject(py)?;
        PyTuple::new(py, [ctor, args.into_any()])
    }

    /// The objects' NORAD numbers, in the scenario's order (int64 array).
    #[getter]
    fn norad<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let ids: Vec<NoradId> = self.scenario.objects().iter().map(|o| o.norad).collect();
        let n = ids.len();
        ndarray(py, ids, "int64", &[n])
    }

    /// t0, UTC, ISO 8601.
    #[getter]
    fn t0_utc(&self) -> String {
        format_utc(&self.scenario.t0())
    }

    /// The transfer model's name (``paper`` or ``min-time``).
    #[getter]
    fn model(&self) -> &'static str {
        self.scenario.model().name()
    }

    /// The campaign block (SPEC §10) as a dict — ``objective``, ``dv_budget_km_s``,
    /// ``horizon_s``, ``service_s``, ``refuel`` — or ``None`` for the tour of every object.
    #[getter]
    fn mission<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let m = self.scenario.mission();
        if *m == kessler_planners::scenario::Mission::tour() {
            return Ok(None);
        }
        let text = m.to_json_value().to_string();
        Ok(Some(py.import("json")?.call_method1("loads", (text,))?))
    }

    /// Each object's weight in a campaign, in the scenario's order (float64 array; 1 unless a
    /// ``max-weight`` campaign says otherwise).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = self.scenario.weights().to_vec();
        let n = w.len();
        ndarray(py, w, "float64", &[n])
    }
}

/// One Lambert arc (``lambert_problem``-like): revolutions, branch, and the velocities at
/// both ends, km/s.
#[pyclass(frozen, module = "kessler_adr._rust", name = "LambertSolution")]
struct PyLambertSolution {
    #[pyo3(get)]
    revs: u32,
    /// ``single`` (0 revolutions), ``long-period`` or ``short-period``.
    #[pyo3(get)]
    branch: &'static str,
    v1_km_s: [f64; 3],
    v2_km_s: [f64; 3],
}

#[pymethods]
impl PyLambertSolution {
    /// Velocity at r1 on the arc, km/s (array of 3).
    #[getter]
    fn v1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ndarray(py, self.v1_km_s, "float64", &[3])
    }

    /// Velocity at r2 on the arc, km/s (array of 3).
    #[getter]
    fn v2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ndarray(py, self.v2_km_s, "float64", &[3])
    }

    /// Rebuilds a pickled solution.
    #[staticmethod]
    fn _from_pickle(revs: u32, branch: &str, v1: [f64; 3], v2: [f64; 3]) -> PyResult<Self> {
        let branch = [Branch::Single, Branch::LongPeriod, Branch::ShortPeriod]
            .into_iter()
            .map(branch_name)
            .find(|b| *b == branch)
            .ok_or_else(|| value_error(format!("unknown Lambert branch {branch:?}")))?;
        Ok(Self {
            revs,
            branch,
            v1_km_s: v1,
            v2_km_s: v2,
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let ctor = py.get_type::<Self>().getattr("_from_pickle")?;
        let args = (this.revs, this.branch, this.v1_km_s, this.v2_km_s).into_pyobject(py)?;
        PyTuple::new(py, [ctor, args.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "LambertSolution(revs={}, branch={:?}, v1={:?}, v2={:?})",
            self.revs, self.branch, self.v1_km_s, self.v2_km_s
        )
    }
}

fn branch_name(b: Branch) -> &'static str {
    match b {
        Branch::Single => "single",
        Branch::LongPeriod => "long-period",
        Branch::ShortPeriod => "short-period",
    }
}

/// Izzo's Lambert solver (the one `kessler lambert` runs): every arc from ``r1`` to ``r2`` in
/// ``tof_s`` with up to ``max_revs`` revolutions. Returns the solutions and, per branch that
/// did not converge, its message.
#[pyfunction]
#[pyo3(signature = (r1, r2, tof_s, mu_km3_s2 = 398_600.441_8, prograde = true, max_revs = 0))]
fn _lambert(
    r1: [f64; 3],
    r2: [f64; 3],
    tof_s: f64,
    mu_km3_s2: f64,
    prograde: bool,
    max_revs: u32,
) -> PyResult<(Vec<PyLambertSolution>, Vec<String>)> {
    let direction = if prograde { DVec3::Z } else { -DVec3::Z };
    let arcs = solve_lambert_each(
        DVec3::from_array(r1),
        DVec3::from_array(r2),
        tof_s,
        mu_km3_s2,
        direction,
        max_revs,
    )
    .map_err(value_error)?;
    let mut solutions = Vec::new();
    let mut failed = Vec::new();
    for arc in arcs {
        match arc {
            Ok(a) => solutions.push(PyLambertSolution {
                revs: a.revs,
                branch: branch_name(a.branch),
                v1_km_s: a.v1_km_s.to_array(),
                v2_km_s: a.v2_km_s.to_array(),
            }),
            Err(e) => failed.push(e.to_string()),
        }
    }
    Ok((solutions, failed))
}

fn norad_ids(ids: Vec<i64>) -> PyResult<Vec<NoradId>> {
    ids.into_iter()
        .map(|n| NoradId::try_from(n).map_err(|_| value_error(format!("{n} is not a NORAD id"))))
        .collect()
}

fn registry(policy: Option<&Path>) -> PyResult<kessler_planners::PlannerRegistry> {
    if let Some(p) = policy {
        require_file(p)?;
    }
    Ok(kessler_learn::registry(policy))
}

/// Every planner of the registry: ``[{"name", "options": {key: default}, "about"}]`` as
/// JSON (what ``kessler planners --json`` prints).
#[pyfunction]
fn _planners() -> PyResult<String> {
    let all: Vec<serde_json::Value> = kessler_learn::registry(None)
        .entries()
        .iter()
        .map(|e| e.describe())
        .collect();
    to_json(&all)
}

/// The one planner of `spec` (a list of several is an error: plan one at a time).
fn one_planner(
    registry: &kessler_planners::PlannerRegistry,
    spec: &str,
    objective: kessler_planners::Objective,
) -> PyResult<kessler_planners::registry::NamedPlanner> {
    let named = registry.build_list(spec, objective).map_err(value_error)?;
    <[_; 1]>::try_from(named)
        .map(|[one]| one)
        .map_err(|v: Vec<_>| {
            value_error(format!(
                "planner {spec:?} names {} planners: plan one at a time",
                v.len()
            ))
        })
}

/// Plans ``scenario`` with the planner spec ``planner`` (the CLI's, e.g. ``beam[width=32]``);
/// returns the plan as ``kessler plan --json`` lists it.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "greedy", seed = 0, policy = None))]
fn _plan(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    seed: u64,
    policy: Option<PathBuf>,
) -> PyResult<String> {
    let named = one_planner(
        &registry(policy.as_deref())?,
        planner,
        scenario.scenario.objective(),
    )?;
    let scenario = scenario.scenario.clone();
    py.detach(move || {
        let (plan, timing) =
            kessler_eval::run_planner(scenario.as_ref(), named.planner.as_ref(), seed)
                .map_err(value_error)?;
        to_json(&PlanJson::new(
            &named.label,
            &PlanFrame::of_scenario(&scenario),
            &plan,
            timing,
        ))
    })
}

/// Flies ``sequence`` (NORAD ids) on ``scenario``; as ``kessler score --json``.
#[pyfunction]
#[pyo3(signature = (scenario, sequence, partial = false))]
fn _score(
    py: Python<'_>,
    scenario: &PyScenario,
    sequence: Vec<i64>,
    partial: bool,
) -> PyResult<String> {
    let scenario = scenario.scenario.clone();
    let ids = norad_ids(sequence)?;
    // A campaign visits a subset by design (none at all, too); a tour only with `partial`.
    let partial = partial || !scenario.objective().visits_all();
    if ids.is_empty() && !scenario.objective().visits_all() {
        return py.detach(move || fly_json(&scenario, &[], true));
    }
    let order = scenario.order_of(&ids, partial).map_err(|e| match e {
        SequenceError::Missing { .. } => value_error(format!(
            "the sequence {e}; pass partial=True to score an incomplete tour"
        )),
        e => value_error(format!("the sequence {e}")),
    })?;
    let dests: Vec<Dest> = order.into_iter().map(Dest::Object).collect();
    py.detach(move || fly_json(&scenario, &dests, partial))
}

/// Flies `dests` under the scenario's rules; as `kessler score --json`.
fn fly_json(scenario: &Scenario, dests: &[Dest], partial: bool) -> PyResult<String> {
    let problem = scenario.problem().map_err(value_error)?;
    let flight = problem.fly(dests, partial).map_err(|e| {
        value_error(format!(
            "the stops do not fly under the scenario's rules ({}): {e}",
            scenario.objective()
        ))
    })?;
    to_json(&PlanJson::scored(
        &PlanFrame::of_scenario(scenario),
        &flight,
    ))
}

/// The campaign planners (SPEC §10) as ``kessler planners --json`` lists planners.
#[pyfunction]
fn _campaign_planners() -> PyResult<String> {
    let entries: Vec<serde_json::Value> = registry(None)?
        .entries()
        .iter()
        .filter(|e| !e.objectives.iter().any(|o| o.visits_all()))
        .map(|e| e.describe())
        .collect();
    to_json(&entries)
}

/// Plans the campaign ``scenario`` (one with a ``mission`` block) with one campaign planner;
/// returns the plan as ``kessler plan --json`` lists a campaign's.
#[pyfunction]
#[pyo3(signature = (scenario, planner = "greedy", seed = 0))]
fn _plan_campaign(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    seed: u64,
) -> PyResult<String> {
    let named = one_planner(&registry(None)?, planner, scenario.scenario.objective())?;
    let scenario = scenario.scenario.clone();
    py.detach(move || {
        let (plan, timing) =
            kessler_eval::run_planner(scenario.as_ref(), named.planner.as_ref(), seed)
                .map_err(value_error)?;
        to_json(&PlanJson::new(
            &named.label,
            &PlanFrame::of_scenario(&scenario),
            &plan,
            timing,
        ))
    })
}

/// Flies a campaign's stops (NORAD ids, or ``"depot"``), checking the budget and the horizon;
/// as ``kessler score --json`` of a campaign.
#[pyfunction]
fn _score_campaign(py: Python<'_>, scenario: &PyScenario, stops: Vec<String>) -> PyResult<String> {
    let scenario = scenario.scenario.clone();
    let dests = parse_stops(&scenario, &stops)?;
    py.detach(move || fly_json(&scenario, &dests, true))
}

/// Stops as NORAD ids (strings or numbers as text) or ``"depot"``.
fn parse_stops(scenario: &Scenario, stops: &[String]) -> PyResult<Vec<Dest>> {
    stops
        .iter()
        .map(|s| {
            if s.eq_ignore_ascii_case("depot") {
                return Ok(Dest::Depot);
            }
            let n: NoradId = s.trim().parse().map_err(|_| {
                value_error(format!("stop {s:?} is neither a NORAD id nor \"depot\""))
            })?;
            scenario
                .objects()
                .iter()
                .position(|o| o.norad == n)
                .map(Dest::Object)
                .ok_or_else(|| {
                    let what = if scenario.objective().visits_all() {
                        "an object of this scenario"
                    } else {
                        "a candidate of this campaign"
                    };
                    value_error(format!("NORAD {n} is not {what}"))
                })
        })
        .collect()
}

/// The chaser's TEME states (km, km/s) at ``times`` (s after t0) along the flown ``stops``:
/// what ``kessler export`` samples and ``kessler view`` draws.
#[pyfunction]
fn _chaser_states(
    py: Python<'_>,
    scenario: &PyScenario,
    stops: Vec<String>,
    times: Vec<f64>,
) -> PyResult<Vec<[f64; 6]>> {
    let scenario = scenario.scenario.clone();
    let dests = parse_stops(&scenario, &stops)?;
    py.detach(move || {
        let problem = scenario.problem().map_err(value_error)?;
        let flight = problem.fly(&dests, true).map_err(|e| {
            value_error(format!(
                "the stops do not fly under the scenario's rules ({}): {e}",
                scenario.objective()
            ))
        })?;
        let path = kessler_trajectory::trajectory::Trajectory::new(&problem, &flight.stops)
            .map_err(value_error)?;
        times
            .iter()
            .map(|&t| {
                let s = path.state_at(t).map_err(value_error)?;
                let (r, v) = (s.position_km, s.velocity_km_s);
                Ok([r.x, r.y, r.z, v.x, v.y, v.z])
            })
            .collect()
    })
}

/// Every scenario file (``*.json``) of ``folder`` with its name (the file stem), in name order,
/// as ``kessler evaluate --scenarios`` reads them.
#[pyfunction]
fn _load_scenarios(folder: PathBuf) -> PyResult<Vec<(String, PyScenario)>> {
    let loaded = kessler_eval::load_scenarios(&folder).map_err(value_error)?;
    Ok(loaded
        .into_iter()
        .map(|s| (s.name, PyScenario::new(s.scenario)))
        .collect())
}

/// Runs (or resumes) an evaluation into ``out`` — journals, results.csv, failures.csv,
/// summary.md and its figures, as ``kessler evaluate`` — and returns ``(rows, failures)`` as
/// JSON. ``progress(done, total)`` is called after every run.
#[pyfunction]
#[pyo3(signature = (scenarios, names, planners, out, seed = 0, restart = false, disturb_mean_s = None, policy = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn _evaluate(
    py: Python<'_>,
    scenarios: Vec<PyRef<'_, PyScenario>>,
    names: Vec<String>,
    planners: &str,
    out: PathBuf,
    seed: u64,
    restart: bool,
    disturb_mean_s: Option<f64>,
    policy: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, String)> {
    if names.len() != scenarios.len() {
        return Err(value_error("one name per scenario is needed"));
    }
    let disturb = disturb_mean_s
        .map(|d| {
            kessler_eval::disturbance(d).map_err(|e| value_error(format!("disturb_mean_s {e}")))
        })
        .transpose()?;
    let named: Vec<NamedScenario> = scenarios
        .iter()
        .zip(names)
        .map(|(s, name)| NamedScenario {
            name,
            scenario: (*s.scenario).clone(),
        })
        .collect();
    let objective = kessler_eval::one_objective(&named).map_err(value_error)?;
    let planners = registry(policy.as_deref())?
        .build_list(planners, objective)
        .map_err(value_error)?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    py.detach(move || {
        let total = std::sync::atomic::AtomicUsize::new(0);
        let done = std::sync::atomic::AtomicUsize::new(0);
        let report = |p: Progress<'_>| {
            use std::sync::atomic::Ordering::Relaxed;
            match p {
                Progress::Start { to_do, .. } => total.store(to_do, Relaxed),
                Progress::Done { .. } => {
                    let d = done.fetch_add(1, Relaxed) + 1;
                    if let Some(cb) = &progress {
                        Python::attach(|py| {
                            // A failing callback must not stop the evaluation.
                            if let Err(e) = cb.call1(py, (d, total.load(Relaxed))) {
                                e.print(py);
                            }
                        });
                    }
                }
            }
        };
        let done = kessler_eval::evaluate(
            &named,
            &planners,
            &out,
            &EvalOptions {
                seed,
                restart,
                disturb,
                ..EvalOptions::default()
            },
            &report,
        )
        .map_err(value_error)?;
        write_evaluation_report(&done, &labels, &out, disturb_mean_s, Some(&named))
            .map_err(value_error)?;
        Ok((to_json(&done.rows)?, to_json(&done.failures)?))
    })
}

/// Trains the pointer policy with masked PPO (``kessler train --arch pointer``) into
/// ``out``; returns the outcome as JSON.
#[pyfunction]
#[pyo3(signature = (out, catalog = None, objects = 10, max_objects = None, steps = 2_000_000, envs = 16, seed = 0, model = "paper", split = "train", warm_start = None, resume = false))]
#[allow(clippy::too_many_arguments)]
fn _train(
    py: Python<'_>,
    out: PathBuf,
    catalog: Option<CatalogArg<'_>>,
    objects: usize,
    max_objects: Option<usize>,
    steps: u64,
    envs: usize,
    seed: u64,
    model: &str,
    split: &str,
    warm_start: Option<String>,
    resume: bool,
) -> PyResult<String> {
    let catalog = match catalog {
        Some(c) => c.catalog(py)?,
        None => PyCatalog::from_origin(CatalogOrigin::Builtin)?.catalog,
    };
    let config = TrainConfig {
        ppo: kessler_learn::PpoConfig {
            n_steps: kessler_learn::run::default_n_steps(envs.max(1)),
            ..kessler_learn::PpoConfig::default()
        },
        total_steps: steps,
        n_envs: envs,
        seed,
        policy: PointerConfig::default(),
    };
    let spec = TrainSpec {
        split: split.to_string(),
        model: model_spec(model)?,
        max_objects: max_objects.filter(|&m| m > objects),
        warm_start: warm_start.map(|expert| WarmStart {
            expert,
            ..WarmStart::default()
        }),
        ..TrainSpec::with_policy(catalog.source.clone(), objects, config)
    };
    spec.validate().map_err(value_error)?;
    py.detach(move || {
        let mut run = TrainRun::open(&out, spec, &catalog, resume).map_err(value_error)?;
        if run.warm_start_pending() {
            run.warm_start(&|_| {}).map_err(value_error)?;
        }
        let resumed = matches!(run.opened(), Opened::Resumed { .. });
        let outcome = run.train(&mut |_| {}).map_err(value_error)?;
        to_json(&serde_json::json!({
            "dir": outcome.dir,
            "policy": outcome.policy,
            "train_log": outcome.train_log,
            "episodes_log": outcome.episodes_log,
            "steps": outcome.steps,
            "updates": outcome.updates,
            "episodes": outcome.episodes,
            "wall_time_s": outcome.wall_time_s,
            "resumed": resumed,
        }))
    })
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn leg_json(env: &DebrisEnv, step: &kessler_learn::Step, from: Option<usize>, to: usize) -> String {
    let Some(oracle) = env.oracle() else {
        return String::from("null");
    };
    let norad = |i: usize| oracle.objects().get(i).map_or(0, |o| o.norad);
    let from = match from {
        None => kessler_planfile::LegFrom::Parking("parking".into()),
        Some(i) => kessler_planfile::LegFrom::Object(norad(i)),
    };
    let leg = LegJson::new(from, norad(to), &oracle.t0(), &step.leg);
    serde_json::to_string(&leg).unwrap_or_else(|_| String::from("null"))
}

/// What the Python environments share: episodes that reset from a seed, NORAD ids, masks.
trait Episodes: Send {
    fn reseed(&mut self, seed: u64);
    fn reset_episode(&mut self) -> Result<Vec<f32>, kessler_learn::EnvError>;
    fn norads(&self) -> Vec<NoradId>;
    fn mask(&self) -> Result<Vec<bool>, kessler_learn::EnvError>;
}

impl Episodes for DebrisEnv {
    fn reseed(&mut self, seed: u64) {
        DebrisEnv::reseed(self, seed);
    }
    fn reset_episode(&mut self) -> Result<Vec<f32>, kessler_learn::EnvError> {
        self.reset()
    }
    fn norads(&self) -> Vec<NoradId> {
        self.oracle()
            .map(|o| o.objects().iter().map(|x| x.norad).collect())
            .unwrap_or_default()
    }
    fn mask(&self) -> Result<Vec<bool>, kessler_learn::EnvError> {
        self.action_mask()
    }
}

impl Episodes for kessler_learn::CampaignEnv {
    fn reseed(&mut self, seed: u64) {
        kessler_learn::CampaignEnv::reseed(self, seed);
    }
    fn reset_episode(&mut self) -> Result<Vec<f32>, kessler_learn::EnvError> {
        self.reset()
    }
    fn norads(&self) -> Vec<NoradId> {
        self.problem()
            .map(|p| p.objects().iter().map(|x| x.norad).collect())
            .unwrap_or_default()
    }
    fn mask(&self) -> Result<Vec<bool>, kessler_learn::EnvError> {
        self.action_mask()
    }
}

/// Starts an episode of `env` (with `seed`, episodes are counted afresh from it): the
/// observation as little-endian f32 bytes and the episode's NORAD ids.
fn reset_env<'py, E: Episodes>(
    py: Python<'py>,
    env: &Mutex<E>,
    seed: Option<u64>,
) -> PyResult<(Bound<'py, PyBytes>, Vec<NoradId>)> {
    let (obs, ids) = py.detach(|| {
        let mut env = lock(env);
        if let Some(s) = seed {
            env.reseed(s);
        }
        let obs = env.reset_episode().map_err(value_error)?;
        PyResult::Ok((f32_bytes(&obs), env.norads()))
    })?;
    Ok((PyBytes::new(py, &obs), ids))
}

/// The allowed actions of `env` now, one byte (0 or 1) per slot.
fn mask_bytes<'py, E: Episodes>(py: Python<'py>, env: &Mutex<E>) -> PyResult<Bound<'py, PyBytes>> {
    let mask = lock(env).mask().map_err(value_error)?;
    let bytes: Vec<u8> = mask.iter().map(|&m| u8::from(m)).collect();
    Ok(PyBytes::new(py, &bytes))
}

/// The SPEC §6 environment (the one `kessler train` learns on), stepped in Rust.
#[pyclass(frozen, module = "kessler_adr._rust", name = "Env")]
struct PyEnv {
    env: Mutex<DebrisEnv>,
}

/// Where a Python environment's episodes come from: ``scenario`` every episode, or draws of
/// ``objects`` objects from the ``split`` of ``catalog`` (default: the built-in cloud).
fn episode_source(
    catalog: Option<&PyCatalog>,
    split: &str,
    objects: usize,
    model: &str,
    scenario: Option<&PyScenario>,
) -> PyResult<EpisodeSource> {
    if let Some(s) = scenario {
        return Ok(EpisodeSource::Fixed(Box::new((*s.scenario).clone())));
    }
    if objects == 0 {
        return Err(value_error("objects must be at least 1"));
    }
    let split_name: SplitName = split.parse().map_err(value_error)?;
    let catalog = match catalog {
        Some(c) => c.catalog.clone(),
        None => PyCatalog::from_origin(CatalogOrigin::Builtin)?.catalog,
    };
    let pool = split_objects(&catalog, DEFAULT_SPLIT_SEED)
        .get(split_name)
        .to_vec();
    if pool.len() < objects {
        return Err(value_error(format!(
            "the {split} split of {} has {} objects, fewer than objects={objects}",
            catalog.source,
            pool.len()
        )));
    }
    Ok(EpisodeSource::Sampled {
        catalog: Box::new((*catalog).clone()),
        pool,
        sizes: objects..=objects,
        model: model_spec(model)?,
    })
}

fn build_env(source: EpisodeSource, seed: u64) -> PyResult<DebrisEnv> {
    let env = DebrisEnv::new(source, seed);
    env.check().map_err(value_error)?;
    Ok(env)
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (catalog = None, split = "train", objects = 10, model = "paper", seed = 0, scenario = None))]
    fn new(
        catalog: Option<PyRef<'_, PyCatalog>>,
        split: &str,
        objects: usize,
        model: &str,
        seed: u64,
        scenario: Option<PyRef<'_, PyScenario>>,
    ) -> PyResult<Self> {
        let source = episode_source(
            catalog.as_deref(),
            split,
            objects,
            model,
            scenario.as_deref(),
        )?;
        let env = build_env(source, seed)?;
        Ok(Self {
            env: Mutex::new(env),
        })
    }

    /// Action slots (objects per episode).
    #[getter]
    fn n_objects(&self) -> usize {
        lock(&self.env).n_objects()
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        lock(&self.env).obs_dim()
    }

    /// Starts an episode; with ``seed``, episodes are counted afresh from that seed. Returns
    /// the observation (little-endian f32 bytes) and the episode's NORAD ids.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyBytes>, Vec<NoradId>)> {
        reset_env(py, &self.env, seed)
    }

    /// Allowed actions now, one byte (0 or 1) per slot.
    fn action_mask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        mask_bytes(py, &self.env)
    }

    /// Takes ``action``: ``(observation bytes, reward, done, stuck, leg JSON)``.
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: usize,
    ) -> PyResult<(Bound<'py, PyBytes>, f64, bool, bool, String)> {
        let (obs, reward, done, stuck, leg) = py.detach(|| {
            let mut env = lock(&self.env);
            let from = env.snapshot().actions.last().copied();
            let step = env.step(action).map_err(value_error)?;
            let leg = leg_json(&env, &step, from, action);
            PyResult::Ok((
                f32_bytes(&step.observation),
                step.reward,
                step.done,
                step.stuck,
                leg,
            ))
        })?;
        Ok((PyBytes::new(py, &obs), reward, done, stuck, leg))
    }
}

/// The campaign environment (SPEC §10) of ``kessler_learn::CampaignEnv``, stepped in Rust:
/// pick the next debris within the budget and the horizon until nothing is reachable.
#[pyclass(frozen, module = "kessler_adr._rust", name = "CampaignEnv")]
struct PyCampaignEnv {
    env: Mutex<kessler_learn::CampaignEnv>,
}

#[pymethods]
impl PyCampaignEnv {
    #[new]
    #[pyo3(signature = (catalog = None, split = "train", objects = 50, dv_budget_km_s = 3.0, horizon_s = 604_800.0, seed = 0, scenario = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        catalog: Option<PyRef<'_, PyCatalog>>,
        split: &str,
        objects: usize,
        dv_budget_km_s: f64,
        horizon_s: f64,
        seed: u64,
        scenario: Option<PyRef<'_, PyScenario>>,
    ) -> PyResult<Self> {
        use kessler_learn::CampaignSource;
        let source = match scenario {
            Some(s) => CampaignSource::Fixed(Box::new((*s.scenario).clone())),
            None => {
                let mission = kessler_planners::scenario::Mission {
                    dv_budget_km_s,
                    horizon_s,
                    ..kessler_planners::scenario::Mission::default()
                };
                mission
                    .validate()
                    .map_err(|e| value_error(format!("mission: {e}")))?;
                let EpisodeSource::Sampled { catalog, pool, .. } =
                    episode_source(catalog.as_deref(), split, objects, "phasing", None)?
                else {
                    return Err(value_error("no catalogue to sample from"));
                };
                CampaignSource::Sampled {
                    catalog,
                    pool,
                    objects,
                    mission,
                    model: Box::new(model_spec("phasing")?),
                }
            }
        };
        let env = kessler_learn::CampaignEnv::new(source, seed).map_err(value_error)?;
        Ok(Self {
            env: Mutex::new(env),
        })
    }

    /// Action slots (candidates per episode).
    #[getter]
    fn n_objects(&self) -> usize {
        lock(&self.env).n_objects()
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        lock(&self.env).obs_dim()
    }

    /// Starts an episode (with ``seed``, episodes are counted afresh from it): the observation
    /// (little-endian f32 bytes) and the candidates' NORAD ids.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyBytes>, Vec<NoradId>)> {
        reset_env(py, &self.env, seed)
    }

    /// Allowed actions now, one byte (0 or 1) per slot.
    fn action_mask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        mask_bytes(py, &self.env)
    }

    /// The stops flown so far (NORAD ids as strings, ``"depot"`` for a refuel): what
    /// ``score_campaign`` takes.
    fn stops(&self) -> Vec<String> {
        let env = lock(&self.env);
        let Some(problem) = env.problem() else {
            return Vec::new();
        };
        env.stops()
            .iter()
            .map(|d| match d {
                Dest::Object(i) => problem.objects()[*i].norad.to_string(),
                Dest::Depot => "depot".to_string(),
                Dest::Launch => "launch".to_string(),
            })
            .collect()
    }

    /// Visits ``action``: ``(observation bytes, reward, done, legs JSON)``.
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: usize,
    ) -> PyResult<(Bound<'py, PyBytes>, f64, bool, String)> {
        let (obs, reward, done, legs) = py.detach(|| {
            let mut env = lock(&self.env);
            let step = env.step(action).map_err(value_error)?;
            // The episode's legs as the CLI names them (each from the stop before); this
            // step's are the last.
            let legs = match env.problem() {
                Some(p) => {
                    let all = kessler_planfile::json::legs_json_of(p, env.flown());
                    let new = &all[all.len().saturating_sub(step.legs.len())..];
                    serde_json::to_string(new).unwrap_or_else(|_| "[]".into())
                }
                None => "[]".into(),
            };
            PyResult::Ok((f32_bytes(&step.observation), step.reward, step.done, legs))
        })?;
        Ok((PyBytes::new(py, &obs), reward, done, legs))
    }
}

/// Many environments stepped together in Rust, across cores, resetting each one as its
/// episode ends (the observation returned for it is then the new episode's).
#[pyclass(frozen, module = "kessler_adr._rust", name = "VecEnv")]
struct PyVecEnv {
    envs: Mutex<kessler_learn::VecEnv>,
    n_objects: usize,
    obs_dim: usize,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (num_envs, catalog = None, split = "train", objects = 10, model = "paper", seed = 0))]
    fn new(
        num_envs: usize,
        catalog: Option<PyRef<'_, PyCatalog>>,
        split: &str,
        objects: usize,
        model: &str,
        seed: u64,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(value_error("num_envs must be at least 1"));
        }
        // One source for all: the catalogue is read and split once, not per environment.
        let source = episode_source(catalog.as_deref(), split, objects, model, None)?;
        let envs = (0..num_envs as u64)
            .map(|k| build_env(source.clone(), seed.wrapping_add(k)))
            .collect::<PyResult<Vec<_>>>()?;
        let (n_objects, obs_dim) = (envs[0].n_objects(), envs[0].obs_dim());
        Ok(Self {
            envs: Mutex::new(kessler_learn::VecEnv { envs }),
            n_objects,
            obs_dim,
        })
    }

    #[getter]
    fn n_objects(&self) -> usize {
        self.n_objects
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Resets every environment (env k from ``seed + k`` when a seed is given): the
    /// observations (f32 bytes, env-major) and the masks (bytes).
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
        let (obs, masks) = py.detach(|| {
            let mut v = lock(&self.envs);
            if let Some(s) = seed {
                for (k, e) in v.envs.iter_mut().enumerate() {
                    e.reseed(s.wrapping_add(k as u64));
                }
            }
            let mut obs = Vec::new();
            for r in v.reset_all() {
                obs.extend(f32_bytes(&r.map_err(value_error)?));
            }
            let masks = masks_of(&v.envs)?;
            PyResult::Ok((obs, masks))
        })?;
        Ok((PyBytes::new(py, &obs), PyBytes::new(py, &masks)))
    }

    /// Steps env k with ``actions[k]``: observations, rewards, dones, masks (bytes) and, per
    /// finished env, its final observation.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: Vec<usize>,
    ) -> PyResult<(
        Bound<'py, PyBytes>,
        Vec<f64>,
        Vec<bool>,
        Bound<'py, PyBytes>,
        Vec<Option<Bound<'py, PyBytes>>>,
    )> {
        let (obs, rewards, dones, masks, finals) = py.detach(|| {
            let mut v = lock(&self.envs);
            if actions.len() != v.envs.len() {
                return Err(value_error(format!(
                    "{} actions for {} environments",
                    actions.len(),
                    v.envs.len()
                )));
            }
            let steps = v.step_all(&actions);
            let mut obs = Vec::new();
            let (mut rewards, mut dones, mut finals) = (Vec::new(), Vec::new(), Vec::new());
            for (k, s) in steps.into_iter().enumerate() {
                let s = s.map_err(|e| value_error(format!("environment {k}: {e}")))?;
                rewards.push(s.reward);
                dones.push(s.done);
                if s.done {
                    finals.push(Some(f32_bytes(&s.observation)));
                    let o = v.envs[k].reset().map_err(value_error)?;
                    obs.extend(f32_bytes(&o));
                } else {
                    finals.push(None);
                    obs.extend(f32_bytes(&s.observation));
                }
            }
            let masks = masks_of(&v.envs)?;
            Ok((obs, rewards, dones, masks, finals))
        })?;
        let finals = finals
            .into_iter()
            .map(|f| f.map(|b| PyBytes::new(py, &b)))
            .collect();
        Ok((
            PyBytes::new(py, &obs),
            rewards,
            dones,
            PyBytes::new(py, &masks),
            finals,
        ))
    }
}

fn masks_of(envs: &[DebrisEnv]) -> PyResult<Vec<u8>> {
    let mut out = Vec::new();
    for e in envs {
        out.extend(
            e.action_mask()
                .map_err(value_error)?
                .iter()
                .map(|&m| u8::from(m)),
        );
    }
    Ok(out)
}

#[pymodule]
fn _rust(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_SPLIT_SEED", DEFAULT_SPLIT_SEED)?;
    m.add_class::<PyCatalog>()?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyLambertSolution>()?;
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_class::<PyCampaignEnv>()?;
    m.add_class::<fleet::PyFleetScenario>()?;
    m.add_function(wrap_pyfunction!(fleet::_plan_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::_score_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::_fleet_check, m)?)?;
    m.add_function(wrap_pyfunction!(_lambert, m)?)?;
    m.add_function(wrap_pyfunction!(_planners, m)?)?;
    m.add_function(wrap_pyfunction!(_plan, m)?)?;
    m.add_function(wrap_pyfunction!(_score, m)?)?;
    m.add_function(wrap_pyfunction!(_campaign_planners, m)?)?;
    m.add_function(wrap_pyfunction!(_plan_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(_score_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(_chaser_states, m)?)?;
    m.add_function(wrap_pyfunction!(_load_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(_train, m)?)?;
    Ok(())
}
