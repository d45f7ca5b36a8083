//! A training run in a directory, as `kessler train` makes one (and `kessler reproduce` can
//! without a command line): [`TrainSpec`] says what to train, [`TrainRun::open`] checks it,
//! starts or resumes the run, and [`TrainRun::train`] trains to the step budget, reporting
//! each update to a callback.
//!
//! Files of a run directory:
//! - [`RUN`] (`run.json`): the [`TrainSpec`]. `resume` must give the same one (only the
//!   total steps may change), or it is refused naming what differs.
//! - [`CHECKPOINT`] (`checkpoint.bin`): the whole training state after the last update
//!   ([`Trainer::checkpoint`]), written atomically after every update.
//! - [`TRAIN_LOG`] (`train_log.csv`, an [`UpdateRow`] per update) and [`EPISODES`]
//!   (`episodes.csv`, an [`EpisodeRow`] per finished episode): [`CsvJournal`]s, appended
//!   before the checkpoint that covers them. Resuming cuts a torn last line (the journal's
//!   rule) and drops the rows of updates after the checkpoint, which are then done again —
//!   identically, as resuming is exact.
//! - [`POLICY`] (`policy.json`): the trained [`PolicyFile`], written when the budget is spent.
//!
//! Nothing is created before the spec, the catalogue's split and (when resuming) the stored
//! run and checkpoint have been checked: a run that fails to open leaves no file behind.

use std::path::{Path, PathBuf};

use kessler_io::{CsvJournal, write_atomic};
use kessler_orbits::Catalog;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, SplitName, split_objects};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::env::{DebrisEnv, Disturbance, EpisodeSource};
use crate::error::TrainError;
use crate::features::Observation;
use crate::imitation::{WarmProgress, WarmStart, WarmStartReport};
use crate::policy::{Architecture, Policy, PolicyConfig};
use crate::policy_file::{PolicyFile, TrainingInfo};
use crate::ppo::PpoConfig;
use crate::train::{EpisodeRow, TrainConfig, Trainer, UpdateRow};

/// The run's settings (`run.json`).
pub const RUN: &str = "run.json";
/// The training state after the last update.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// One row per update.
pub const TRAIN_LOG: &str = "train_log.csv";
/// One row per finished episode.
pub const EPISODES: &str = "episodes.csv";
/// The trained policy.
pub const POLICY: &str = "policy.json";
/// What the warm start did (runs with one).
pub const WARM_START: &str = "warm_start.json";

/// Transitions per rollout in the seed (one environment, n_steps 2048).
pub const SEED_ROLLOUT: usize = 2048;

/// Steps per environment per rollout so that a rollout of `n_envs` environments holds the
/// seed's [`SEED_ROLLOUT`] transitions (at least 1).
pub fn default_n_steps(n_envs: usize) -> usize {
    (SEED_ROLLOUT / n_envs.max(1)).max(1)
}

/// What a run trains: on which scenarios, and the PPO configuration (`A`: the policy's
/// architecture and shape, the seed's MLP by default). Written as `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainSpec<A = PolicyConfig> {
    /// The catalogue's name as recorded (its file, or `built-in`); the catalogue itself is
    /// given to [`TrainRun::open`].
    pub catalog: String,
    /// SHA-256 of the catalogue's objects ([`Catalog::content_digest`]), set by
    /// [`TrainRun::open`]: a run resumes only on the very catalogue it started on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub catalog_sha256: Option<String>,
    /// The split scenarios are drawn from: `train`, `test` or `eval`.
    pub split: String,
    /// Seed of the 70/15/15 object split.
    pub split_seed: u64,
    /// Objects per scenario (the fewest, with mixed sizes).
    pub objects: usize,
    /// With mixed sizes, the most objects per scenario: each episode's size is drawn
    /// uniformly from `objects..=max_objects` (a policy that reads leg features only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_objects: Option<usize>,
    pub model: ModelSpec,
    /// Behaviour cloning of an expert planner before PPO (none: PPO from the initial policy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<WarmStart>,
    /// Mean extra service time at each object (exponential), s; 0 = none.
    pub disturb_mean_s: f64,
    /// PPO, the step budget, environments, seed and the policy's shape.
    pub config: TrainConfig<A>,
}

impl TrainSpec {
    /// The seed's run (SPEC §6) on scenarios of `objects` objects from the train split of
    /// `catalog` (its name as recorded): 2,000,000 steps over 16 environments of
    /// [`default_n_steps`] steps per rollout, seed 0, paper model, no disturbance, the seed's
    /// PPO hyper-parameters and its 64-64 MLP. Change the fields to taste (the policy must
    /// stay one for `objects` objects); [`TrainSpec::validate`] and [`TrainRun::open`] check
    /// them.
    pub fn new(catalog: impl Into<String>, objects: usize) -> Self {
        let n_envs = 16;
        Self::with_policy(
            catalog,
            objects,
            TrainConfig {
                ppo: PpoConfig {
                    n_steps: default_n_steps(n_envs),
                    ..PpoConfig::default()
                },
                total_steps: 2_000_000,
                n_envs,
                seed: 0,
                policy: PolicyConfig::for_objects(objects),
            },
        )
    }
}

impl<A: Architecture> TrainSpec<A> {
    /// A run of `config` on scenarios of `objects` objects from the train split of `catalog`
    /// (paper model, default split seed, no disturbance).
    pub fn with_policy(catalog: impl Into<String>, objects: usize, config: TrainConfig<A>) -> Self {
        Self {
            catalog: catalog.into(),
            catalog_sha256: None,
            split: "train".into(),
            split_seed: DEFAULT_SPLIT_SEED,
            objects,
            max_objects: None,
            model: ModelSpec::default(),
            warm_start: None,
            disturb_mean_s: 0.0,
            config,
        }
    }

    /// Rejects settings a run cannot start with (no catalogue needed).
    pub fn validate(&self) -> Result<(), TrainError> {
        let bad = |m: String| Err(TrainError::Config(m));
        if self.objects < 2 {
            return bad(format!("objects must be at least 2, got {}", self.objects));
        }
        if !(self.disturb_mean_s.is_finite() && self.disturb_mean_s >= 0.0) {
            return bad(format!(
                "disturb_mean_s must be a mean time ≥ 0 s, got {}",
                self.disturb_mean_s
            ));
        }
        self.split_name()?;
        if let Some(w) = &self.warm_start {
            w.validate().map_err(TrainError::Config)?;
        }
        if let Err(e) = self.model.validate() {
            return bad(format!("model: {e}"));
        }
        if self.config.total_steps == 0 {
            return bad("total_steps must be at least 1".into());
        }
        self.config.validate()?;
        let objects = self.config.policy.objects();
        let largest = self.largest();
        if largest < self.objects {
            return bad(format!(
                "max_objects {largest} is below objects {}",
                self.objects
            ));
        }
        if largest > self.objects && !self.config.policy.observation().pads() {
            return bad(format!(
                "{} reads one slot per object: it cannot train on mixed sizes ({})",
                A::NAME,
                self.sizes_text()
            ));
        }
        if !objects.admits(self.objects) || !objects.admits(largest) {
            return bad(format!(
                "the policy is for scenarios of {objects} objects, not {}",
                self.sizes_text()
            ));
        }
        Ok(())
    }

    /// The most objects per scenario.
    pub fn largest(&self) -> usize {
        self.max_objects.unwrap_or(self.objects)
    }

    /// `10` or `5..20`.
    pub fn sizes_text(&self) -> String {
        match self.largest() {
            m if m == self.objects => m.to_string(),
            m => format!("{}..{m}", self.objects),
        }
    }

    fn split_name(&self) -> Result<SplitName, TrainError> {
        self.split.parse().map_err(TrainError::Config)
    }

    /// The objects of `catalog`'s split that scenarios are drawn from (refused when they are
    /// fewer than a scenario's).
    fn split_pool(&self, catalog: &Catalog) -> Result<Vec<usize>, TrainError> {
        let pool = split_objects(catalog, self.split_seed)
            .get(self.split_name()?)
            .to_vec();
        if pool.len() < self.largest() {
            return Err(TrainError::Config(format!(
                "the {} split has {} objects, fewer than the {} of a scenario",
                self.split,
                pool.len(),
                self.largest()
            )));
        }
        Ok(pool)
    }
}

/// How [`TrainRun::open`] found the directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Opened {
    /// A new run.
    New,
    /// Resuming was asked for but there was no checkpoint: a new run.
    NothingToResume,
    /// Resumed from the checkpoint, with these updates and steps already done.
    Resumed { updates: u64, steps: u64 },
}

/// What the progress callback of [`TrainRun::train`] gets after each update (its rows are
/// already in the logs and its checkpoint written).
#[derive(Debug, Clone, Copy)]
pub struct TrainProgress<'a> {
    pub update: &'a UpdateRow,
    /// The episodes finished during the update.
    pub episodes: &'a [EpisodeRow],
    /// The step budget (`update.global_step` of it are done).
    pub total_steps: u64,
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainOutcome {
    pub dir: PathBuf,
    /// The policy file written.
    pub policy: PathBuf,
    pub train_log: PathBuf,
    pub episodes_log: PathBuf,
    /// Environment steps, updates and episodes done, all sessions of a resumed run.
    pub steps: u64,
    pub updates: u64,
    pub episodes: u64,
    /// Training wall time, all sessions of a resumed run, s.
    pub wall_time_s: f64,
}

/// A training run opened in its directory.
pub struct TrainRun<A: Architecture = PolicyConfig> {
    /// A new run whose warm start has not been done yet.
    warm_pending: bool,
    warm_report: Option<WarmStartReport>,
    catalog: Catalog,
    pool: Vec<usize>,
    dir: PathBuf,
    spec: TrainSpec<A>,
    trainer: Trainer<A>,
    log: CsvJournal<UpdateRow>,
    episodes: CsvJournal<EpisodeRow>,
    opened: Opened,
}

impl<A: Architecture> TrainRun<A> {
    /// Starts the run of `spec` in `dir` on `catalog` (the catalogue `spec.catalog` names),
    /// or with `resume` continues the one there from its checkpoint (a new run when there is
    /// none). Refused: a directory with a checkpoint without `resume`; resuming a run of other
    /// settings (only `config.total_steps` may change; the message names what differs).
    /// Everything is checked before the first file is written.
    pub fn open(
        dir: &Path,
        mut spec: TrainSpec<A>,
        catalog: &Catalog,
        resume: bool,
    ) -> Result<Self, TrainError> {
        spec.validate()?;
        spec.catalog_sha256 = Some(catalog.content_digest());
        let pool = spec.split_pool(catalog)?;
        let checkpoint = dir.join(CHECKPOINT);
        let has_checkpoint = checkpoint.exists();
        if has_checkpoint && !resume {
            return Err(TrainError::Exists {
                dir: dir.display().to_string(),
            });
        }
        let envs = make_envs(
            catalog,
            &pool,
            spec.objects..=spec.largest(),
            spec.config.policy.observation(),
            spec.model,
            spec.disturb_mean_s,
            spec.config.n_envs,
            spec.config.seed,
        );
        let (trainer, opened) = if has_checkpoint {
            let trainer = resume_trainer(dir, &spec, envs)?;
            let opened = Opened::Resumed {
                updates: trainer.updates_done(),
                steps: trainer.global_step(),
            };
            (trainer, opened)
        } else {
            let opened = if resume {
                Opened::NothingToResume
            } else {
                Opened::New
            };
            (Trainer::new(spec.config.clone(), envs)?, opened)
        };

        // Checked: now the files.
        let (log, episodes) = open_journals(dir, opened)?;
        let json = serde_json::to_string_pretty(&spec)
            .map_err(|e| TrainError::Config(format!("cannot write the run file: {e}")))?;
        write_atomic(&dir.join(RUN), json.as_bytes())?;
        let warm_pending = spec.warm_start.is_some() && !matches!(opened, Opened::Resumed { .. });
        Ok(Self {
            warm_pending,
            warm_report: None,
            catalog: catalog.clone(),
            pool,
            dir: dir.to_path_buf(),
            spec,
            trainer,
            log,
            episodes,
            opened,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn spec(&self) -> &TrainSpec<A> {
        &self.spec
    }

    /// Whether the run is new or resumed.
    pub fn opened(&self) -> Opened {
        self.opened
    }

    /// Whether a warm start is still to be done (a new run with `warm_start`;
    /// [`TrainRun::train`] does it first if [`TrainRun::warm_start`] was not called).
    pub fn warm_start_pending(&self) -> bool {
        self.warm_pending
    }

    /// The warm start of a new run with `warm_start` ([`crate::imitation`]), reporting to
    /// `progress`; written to [`WARM_START`]. Nothing to do (None) for a resumed run, whose
    /// checkpoint holds the weights, or when it is done already. An interrupted warm start
    /// leaves no checkpoint, so resuming starts it again (it is deterministic).
    pub fn warm_start(
        &mut self,
        progress: &(dyn Fn(WarmProgress) + Sync),
    ) -> Result<Option<WarmStartReport>, TrainError> {
        let Some(warm) = self.spec.warm_start.clone().filter(|_| self.warm_pending) else {
            return Ok(None);
        };
        let r = self.trainer.warm_start(
            &self.catalog,
            &self.pool,
            self.spec.objects..=self.spec.largest(),
            &self.spec.model,
            &warm,
            progress,
        )?;
        let text = format!(
            "{{\"demonstrations\": {}, \"expert_mean_ttr_s\": {:.3}, \"agreement\": {:.4}, \"wall_time_s\": {:.1}}}\n",
            r.demonstrations, r.expert_mean_ttr_s, r.agreement, r.wall_time_s
        );
        write_atomic(&self.dir.join(WARM_START), text.as_bytes())?;
        self.warm_pending = false;
        self.warm_report = Some(r);
        Ok(Some(r))
    }

    /// What the warm start did, once [`TrainRun::warm_start`] has run in this process.
    pub fn warm_report(&self) -> Option<WarmStartReport> {
        self.warm_report
    }

    pub fn trainer(&self) -> &Trainer<A> {
        &self.trainer
    }

    /// Environment steps done (before the first update: those of a resumed run).
    pub fn global_step(&self) -> u64 {
        self.trainer.global_step()
    }

    /// The step budget.
    pub fn total_steps(&self) -> u64 {
        self.trainer.config().total_steps
    }

    /// Trains until the step budget is spent: after each update its rows are appended to
    /// the logs, the checkpoint is written, and `progress` is told. Then writes the policy
    /// file.
    pub fn train(
        &mut self,
        progress: &mut dyn FnMut(TrainProgress<'_>),
    ) -> Result<TrainOutcome, TrainError> {
        self.warm_start(&|_| {})?;
        let checkpoint = self.dir.join(CHECKPOINT);
        while !self.trainer.finished() {
            let (row, episodes) = self.trainer.update()?;
            self.log.append(std::slice::from_ref(&row))?;
            self.episodes.append(&episodes)?;
            write_atomic(&checkpoint, &self.trainer.checkpoint()?)?;
            progress(TrainProgress {
                update: &row,
                episodes: &episodes,
                total_steps: self.total_steps(),
            });
        }

        let t = &self.trainer;
        let spec = &self.spec;
        let policy = t.policy();
        let file = PolicyFile::new(
            &policy as &dyn Policy,
            TrainingInfo {
                steps: t.global_step(),
                updates: t.updates_done(),
                episodes: t.episodes_done(),
                seed: spec.config.seed,
                envs: spec.config.n_envs,
                catalog: spec.catalog.clone(),
                split: spec.split.clone(),
                objects_per_episode: spec.objects,
                max_objects_per_episode: spec.max_objects.filter(|&m| m > spec.objects),
                model: spec.model,
                disturbance_mean_s: spec.disturb_mean_s,
                wall_time_s: t.elapsed_s(),
                ppo: spec.config.ppo.clone(),
            },
        );
        let path = self.dir.join(POLICY);
        write_atomic(&path, file.to_json().as_bytes())?;
        Ok(TrainOutcome {
            dir: self.dir.clone(),
            policy: path,
            train_log: self.log.path().to_path_buf(),
            episodes_log: self.episodes.path().to_path_buf(),
            steps: t.global_step(),
            updates: t.updates_done(),
            episodes: t.episodes_done(),
            wall_time_s: t.elapsed_s(),
        })
    }
}

/// The rows of `episodes.csv` of the run in `dir` (none if it has none).
pub fn read_episodes(dir: &Path) -> Result<Vec<EpisodeRow>, TrainError> {
    Ok(CsvJournal::open(&dir.join(EPISODES))?.1)
}

/// The rows of `train_log.csv` of the run in `dir` (none if it has none).
pub fn read_train_log(dir: &Path) -> Result<Vec<UpdateRow>, TrainError> {
    Ok(CsvJournal::open(&dir.join(TRAIN_LOG))?.1)
}

/// The environments of a run: environment `k` samples scenarios of `objects` objects from
/// `pool` with seed `seed + k`.
#[allow(clippy::too_many_arguments)]
pub fn make_envs(
    catalog: &Catalog,
    pool: &[usize],
    objects: std::ops::RangeInclusive<usize>,
    observation: Observation,
    model: ModelSpec,
    disturb_mean_s: f64,
    n_envs: usize,
    seed: u64,
) -> Vec<DebrisEnv> {
    (0..n_envs)
        .map(|k| {
            DebrisEnv::new(
                EpisodeSource::Sampled {
                    catalog: Box::new(catalog.clone()),
                    pool: pool.to_vec(),
                    sizes: objects.clone(),
                    model,
                },
                seed.wrapping_add(k as u64),
            )
            .with_observation(observation)
            .with_disturbance(Disturbance {
                mean_s: disturb_mean_s,
            })
        })
        .collect()
}

/// The trainer of the run in `dir`, restored from its checkpoint over `envs` once the run's
/// settings are found to be `spec`'s; it trains to `spec`'s total steps.
fn resume_trainer<A: Architecture>(
    dir: &Path,
    spec: &TrainSpec<A>,
    envs: Vec<DebrisEnv>,
) -> Result<Trainer<A>, TrainError> {
    check_same_run(dir, spec)?;
    let checkpoint = dir.join(CHECKPOINT);
    let bytes = std::fs::read(&checkpoint)
        .map_err(|e| TrainError::Resume(format!("cannot read {}: {e}", checkpoint.display())))?;
    let mut trainer = Trainer::restore(&bytes, envs).map_err(|e| {
        TrainError::Resume(format!("cannot resume from {}: {e}", checkpoint.display()))
    })?;
    trainer.set_total_steps(spec.config.total_steps);
    Ok(trainer)
}

/// Creates `dir` and the journals of a new run in it, or reopens those of a resumed one
/// (without the rows of updates after its checkpoint).
fn open_journals(
    dir: &Path,
    opened: Opened,
) -> Result<(CsvJournal<UpdateRow>, CsvJournal<EpisodeRow>), TrainError> {
    std::fs::create_dir_all(dir).map_err(|e| kessler_io::IoError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    Ok(match opened {
        Opened::Resumed { updates, .. } => (
            reopen(&dir.join(TRAIN_LOG), |r: &UpdateRow| r.update < updates)?,
            reopen(&dir.join(EPISODES), |r: &EpisodeRow| r.update < updates)?,
        ),
        Opened::New | Opened::NothingToResume => (
            CsvJournal::create(&dir.join(TRAIN_LOG))?,
            CsvJournal::create(&dir.join(EPISODES))?,
        ),
    })
}

/// Opens a journal of a resumed run, keeping the rows `keep` accepts (those of the updates
/// the checkpoint covers).
fn reopen<T: Serialize + serde::de::DeserializeOwned>(
    path: &Path,
    keep: impl Fn(&T) -> bool,
) -> Result<CsvJournal<T>, TrainError> {
    let (journal, rows) = CsvJournal::open(path)?;
    let n = rows.len();
    let kept: Vec<T> = rows.into_iter().filter(|r| keep(r)).collect();
    if kept.len() < n {
        journal.rewrite(&kept)?;
    }
    Ok(journal)
}

/// Refuses to resume the run in `dir` with settings other than those it was started with
/// (the total steps aside), naming each setting that differs.
fn check_same_run<A: Architecture>(dir: &Path, spec: &TrainSpec<A>) -> Result<(), TrainError> {
    let path = dir.join(RUN);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| TrainError::Resume(format!("cannot read {}: {e}", path.display())))?;
    let stored: TrainSpec<A> = serde_json::from_str(&text).map_err(|e| {
        TrainError::Resume(format!(
            "{} is not the run file of a {} run: {e}",
            path.display(),
            A::NAME
        ))
    })?;
    let mut given = spec.clone();
    given.config.total_steps = stored.config.total_steps;
    if given == stored {
        return Ok(());
    }
    let mut diffs = Vec::new();
    match (serde_json::to_value(&stored), serde_json::to_value(&given)) {
        (Ok(a), Ok(b)) => differences(&a, &b, "", &mut diffs),
        _ => diffs.push("(the settings cannot be compared)".into()),
    }
    Err(TrainError::Resume(format!(
        "the run in {} was started with other settings (only the total steps may change): {}",
        dir.display(),
        diffs.join("; ")
    )))
}

/// `path: stored → given` for every leaf where the two settings differ.
fn differences(stored: &Value, given: &Value, path: &str, out: &mut Vec<String>) {
    match (stored, given) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let sub = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                differences(
                    a.get(k).unwrap_or(&Value::Null),
                    b.get(k).unwrap_or(&Value::Null),
                    &sub,
                    out,
                );
            }
        }
        (a, b) if a != b => out.push(format!(
            "{path}: the run has {}, {} given",
            shown(a),
            shown(b)
        )),
        _ => {}
    }
}

fn shown(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        v => v.to_string(),
    }
}
