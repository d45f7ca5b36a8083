//! `kessler_adr._rust`: the Rust side of the Python package. It wraps the kessler crates and
//! re-implements none of them; the pure-Python modules of `kessler_adr` give it its final
//! shape (numpy arrays, `Plan`, the Gymnasium environment).
//!
//! Conventions: every long computation runs with the GIL released (`Python::detach`); every
//! error of the Rust library becomes a `ValueError` carrying its message (a missing file a
//! `FileNotFoundError`); results with many fields cross as the CLI's JSON, so that Python and
//! the CLI see one shape.

mod envs;
mod fleet;
mod plans;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use glam::DVec3;
use kessler_eval::summary::write_evaluation_report;
use kessler_eval::{EvalOptions, NamedScenario, Progress};
use kessler_learn::{Opened, PointerConfig, TrainConfig, TrainRun, TrainSpec, WarmStart};
use kessler_orbits::time::{format_utc, parse_utc};
use kessler_orbits::{Catalog, LoadOptions, NoradId, read_catalog_bytes};
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, Scenario, SplitName, sample_scenarios, split_objects};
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

/// Every scenario file (``*.json``) of ``folder`` with its name (the file stem), in name order,
/// as ``kessler evaluate --scenarios`` reads them.
#[pyfunction]
fn _load_scenarios(folder: PathBuf) -> PyResult<Vec<(String, PyScenario)>> {
    let loaded = kessler_eval::load_scenarios(&folder).map_err(value_error)?;
    loaded
        .into_iter()
        .map(|s| match s.scenario {
            kessler_planners::scenario::AnyScenario::Legs(l) => Ok((s.name, PyScenario::new(l))),
            kessler_planners::scenario::AnyScenario::Fleet(_) => Err(value_error(format!(
                "{}: {} is a fleet scenario; evaluate fleets with `kessler evaluate`",
                folder.display(),
                s.name
            ))),
        })
        .collect()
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
            scenario: (*s.scenario).clone().into(),
        })
        .collect();
    let objective = kessler_eval::one_objective(&named).map_err(value_error)?;
    let planners = plans::registry(policy.as_deref())?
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

#[pymodule]
fn _rust(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_SPLIT_SEED", DEFAULT_SPLIT_SEED)?;
    m.add_class::<PyCatalog>()?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyLambertSolution>()?;
    m.add_class::<envs::PyEnv>()?;
    m.add_class::<envs::PyVecEnv>()?;
    m.add_class::<envs::PyCampaignEnv>()?;
    m.add_class::<fleet::PyFleetScenario>()?;
    m.add_function(wrap_pyfunction!(fleet::_plan_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::_score_fleet, m)?)?;
    m.add_function(wrap_pyfunction!(fleet::_fleet_check, m)?)?;
    m.add_function(wrap_pyfunction!(_lambert, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_planners, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_plan, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_score, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_campaign_planners, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_plan_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_score_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(plans::_chaser_states, m)?)?;
    m.add_function(wrap_pyfunction!(_load_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(_train, m)?)?;
    Ok(())
}
