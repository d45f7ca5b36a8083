//! The Gymnasium environments' Rust side: the tour environment (`Env`), its batch (`VecEnv`)
//! and the campaign environment (`CampaignEnv`), observations and masks as bytes for numpy.

use std::sync::Mutex;

use kessler_learn::DebrisEnv;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use kessler_learn::EpisodeSource;
use kessler_orbits::NoradId;
use kessler_planfile::LegJson;
use kessler_planners::Dest;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{SplitName, split_objects};

use crate::{CatalogOrigin, PyCatalog, PyScenario, lock, model_spec, value_error};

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
pub(crate) struct PyEnv {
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
pub(crate) struct PyCampaignEnv {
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
pub(crate) struct PyVecEnv {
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
