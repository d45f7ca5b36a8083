//! Training a leg-time guide ([`crate::guide`]) in a directory: exact legs of random pairs of
//! the training split as labels, then a regression fit, both resumable.
//!
//! 1. **Pairs.** Scenarios of [`PAIRS_SCENARIO_OBJECTS`] objects are drawn from each
//!    catalogue's train split in turn; in each, `pairs_per_scenario` random (chaser, target,
//!    time) triples — the chaser at an object or, with probability `parking_fraction`, on the
//!    parking orbit; the time uniform over `horizon_s` — and the exact leg of each (the very
//!    leg oracle the planners use). Scenarios are done in batches in parallel; each batch's
//!    rows go to `pairs.csv` and then its scenario numbers to `chunks.csv`, so an interrupted
//!    run keeps every finished batch and drops only rows of a batch it had not recorded.
//! 2. **Fit.** A tanh MLP of widths `hidden` to leg time / `scale_s` (`estimates = leg-time`)
//!    or to the leg's Δv, clamped to `max_dv_km_s`, / `scale_km_s` (`leg-dv`), mean squared error,
//!    Adam, seeded minibatches; the last `validation_fraction` of the scenarios are held out.
//!    After every epoch a checkpoint (weights and Adam's moments) and a row of
//!    `train_log.csv`; a resumed run continues from the last epoch exactly.
//! 3. **Output**: `guide.json`, a [`GuideFile`].
//!
//! Everything is seeded: the same spec gives the same guide, resumed or not.

use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use kessler_io::{CsvJournal, Fingerprint, write_atomic};
use kessler_orbits::Catalog;
use kessler_planners::scenario::sampling::{DEFAULT_SPLIT_SEED, SplitName};
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};
use kessler_transfers::Origin;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::TrainError;
use crate::guide::{Estimate, GuideFile, GuideTraining, LegGuide, PAIR_FEATURES, pair_features};
use crate::guide_checkpoint::{resume_from, save};
use crate::policy::{Mlp, to_f32_vec};

/// Objects of each scenario that pairs are drawn from.
pub const PAIRS_SCENARIO_OBJECTS: usize = 10;
/// Scenarios computed between two journal appends.
const BATCH_SCENARIOS: usize = 64;
const RUN: &str = "run.json";
const FINGERPRINT: &str = "fingerprint.json";
const PAIRS: &str = "pairs.csv";
const CHUNKS: &str = "chunks.csv";
const LOG: &str = "train_log.csv";
const CHECKPOINT: &str = "checkpoint.bin";
/// The guide file a finished run writes.
pub const GUIDE_FILE: &str = "guide.json";

/// Everything that decides a guide (recorded in `run.json`; a resumed run must match it, but
/// for `epochs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideSpec {
    /// The training catalogues, as given.
    pub catalogs: Vec<String>,
    /// SHA-256 of each (filled in when the run opens).
    pub catalog_sha256: Vec<String>,
    /// The split pairs are drawn from: `train`, `test` or `eval`.
    pub split: String,
    pub split_seed: u64,
    pub model: ModelSpec,
    /// Pairs to compute (rounded up to whole scenarios).
    pub pairs: usize,
    pub pairs_per_scenario: usize,
    /// Ready times are uniform in [0, horizon_s] after a scenario's start.
    pub horizon_s: f64,
    /// Share of pairs whose chaser is on the parking orbit (a tour's first leg).
    pub parking_fraction: f64,
    pub hidden: Vec<usize>,
    pub epochs: usize,
    pub batch_size: usize,
    pub learning_rate: f64,
    /// Share of the scenarios held out for validation.
    pub validation_fraction: f64,
    /// What the guide estimates: `leg-time` or `leg-dv`.
    pub estimates: String,
    /// The network's output unit of a leg-time guide, s.
    pub scale_s: f64,
    /// The network's output unit of a leg-dv guide, km/s.
    pub scale_km_s: f64,
    /// A leg-dv guide's labels are clamped to this, km/s: a search ranks legs within a
    /// budget, and the error on a 12 km/s leg would otherwise outweigh the legs that matter.
    pub max_dv_km_s: f64,
    pub seed: u64,
}

impl Default for GuideSpec {
    fn default() -> Self {
        Self {
            catalogs: Vec::new(),
            catalog_sha256: Vec::new(),
            split: "train".into(),
            split_seed: DEFAULT_SPLIT_SEED,
            model: ModelSpec::default(),
            pairs: 200_000,
            pairs_per_scenario: 100,
            horizon_s: 86_400.0,
            parking_fraction: 0.1,
            hidden: vec![32, 32],
            epochs: 20,
            batch_size: 256,
            learning_rate: 1e-3,
            validation_fraction: 0.1,
            estimates: "leg-time".into(),
            scale_s: 3000.0,
            scale_km_s: 1.0,
            max_dv_km_s: 5.0,
            seed: 0,
        }
    }
}

/// Largest number of pairs accepted (a bigger one is a typo: 10⁸ pairs take days).
pub const MAX_GUIDE_PAIRS: usize = 100_000_000;

impl GuideSpec {
    pub fn validate(&self) -> Result<(), TrainError> {
        let bad = |m: String| Err(TrainError::Config(m));
        if self.catalogs.is_empty() {
            return bad("at least one catalogue is needed".into());
        }
        self.split_name()?;
        if !(1..=MAX_GUIDE_PAIRS).contains(&self.pairs) {
            return bad(format!(
                "pairs must be in 1..={MAX_GUIDE_PAIRS}, got {}",
                self.pairs
            ));
        }
        if !(1..=100_000).contains(&self.pairs_per_scenario) {
            return bad(format!(
                "pairs per scenario must be in 1..=100000, got {}",
                self.pairs_per_scenario
            ));
        }
        if !(self.horizon_s.is_finite() && self.horizon_s > 0.0 && self.horizon_s <= 3.2e7) {
            return bad(format!(
                "horizon must be in (0, 3.2e7] s (a year), got {}",
                self.horizon_s
            ));
        }
        if !(0.0..=1.0).contains(&self.parking_fraction) {
            return bad(format!(
                "parking fraction must be in [0, 1], got {}",
                self.parking_fraction
            ));
        }
        crate::policy::check_fit_settings(
            &self.hidden,
            self.epochs,
            self.batch_size,
            self.learning_rate,
        )?;
        if !(self.validation_fraction.is_finite() && (0.0..1.0).contains(&self.validation_fraction))
        {
            return bad(format!(
                "validation fraction must be in [0, 1), got {}",
                self.validation_fraction
            ));
        }
        // A held-out share of one scenario would be the training scenario itself.
        if self.validation_fraction > 0.0 && self.scenarios() < 2 {
            return bad(format!(
                "a validation fraction above 0 needs at least 2 scenarios to hold one out; {} \
                 pairs at {} per scenario make {}: draw more pairs, or give a validation \
                 fraction of 0 (the error is then the training error)",
                self.pairs,
                self.pairs_per_scenario,
                self.scenarios()
            ));
        }
        self.estimate()?;
        if !(self.scale_s.is_finite() && self.scale_s > 0.0) {
            return bad(format!(
                "scale must be a positive number of s, got {}",
                self.scale_s
            ));
        }
        if !(self.scale_km_s.is_finite() && self.scale_km_s > 0.0 && self.scale_km_s <= 50.0) {
            return bad(format!(
                "the Δv scale must be in (0, 50] km/s, got {}",
                self.scale_km_s
            ));
        }
        if !(self.max_dv_km_s.is_finite() && self.max_dv_km_s > 0.0 && self.max_dv_km_s <= 100.0) {
            return bad(format!(
                "the largest Δv label must be in (0, 100] km/s, got {}",
                self.max_dv_km_s
            ));
        }
        self.model
            .validate()
            .map_err(|e| TrainError::Config(format!("model: {e}")))?;
        Ok(())
    }

    /// What the guide estimates.
    pub fn estimate(&self) -> Result<Estimate, TrainError> {
        Estimate::parse(&self.estimates).map_err(|e| {
            TrainError::Config(format!(
                "estimates: {}",
                e.replace("it estimates", "").trim_start()
            ))
        })
    }

    /// The network's output unit, in the unit of what it estimates.
    fn scale(&self) -> f64 {
        match self.estimate() {
            Ok(Estimate::LegDv) => self.scale_km_s,
            _ => self.scale_s,
        }
    }

    /// The training label of a row, in the unit of what the guide estimates.
    fn label(&self, row: &PairRow) -> f64 {
        match self.estimate() {
            Ok(Estimate::LegDv) => row.dv_km_s.min(self.max_dv_km_s),
            _ => row.tau_s,
        }
    }

    fn split_name(&self) -> Result<SplitName, TrainError> {
        self.split.parse().map_err(TrainError::Config)
    }

    /// Scenarios to draw: the pairs rounded up to whole scenarios.
    pub fn scenarios(&self) -> usize {
        self.pairs.div_ceil(self.pairs_per_scenario)
    }

    /// The first held-out scenario: scenarios from it on are the validation set.
    fn first_validation(&self) -> usize {
        let n = self.scenarios();
        let held = (self.validation_fraction * n as f64).ceil() as usize;
        n - held.min(n.saturating_sub(1))
    }
}

/// One labelled pair (`pairs.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairRow {
    pub scenario: usize,
    pub f0: f32,
    pub f1: f32,
    pub f2: f32,
    pub f3: f32,
    pub f4: f32,
    pub f5: f32,
    pub f6: f32,
    pub f7: f32,
    pub f8: f32,
    pub f9: f32,
    pub f10: f32,
    pub f11: f32,
    pub f12: f32,
    /// The exact leg's time, s.
    pub tau_s: f64,
    /// The exact leg's Δv, km/s.
    pub dv_km_s: f64,
}

impl PairRow {
    fn new(scenario: usize, f: [f32; PAIR_FEATURES], tau_s: f64, dv_km_s: f64) -> Self {
        let [f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12] = f;
        Self {
            scenario,
            f0,
            f1,
            f2,
            f3,
            f4,
            f5,
            f6,
            f7,
            f8,
            f9,
            f10,
            f11,
            f12,
            tau_s,
            dv_km_s,
        }
    }

    /// What is wrong with a row read back from the journal, if anything: every value finite,
    /// the time and the Δv not negative (as computed rows are).
    fn flaw(&self) -> Option<String> {
        if let Some(k) = self.features().iter().position(|f| !f.is_finite()) {
            return Some(format!("field f{k} is {}", self.features()[k]));
        }
        for (field, v) in [("tau_s", self.tau_s), ("dv_km_s", self.dv_km_s)] {
            if !(v.is_finite() && v >= 0.0) {
                return Some(format!(
                    "field {field} is {}: not a leg's figure",
                    kessler_orbits::display::shown(v)
                ));
            }
        }
        None
    }

    fn features(&self) -> [f32; PAIR_FEATURES] {
        [
            self.f0, self.f1, self.f2, self.f3, self.f4, self.f5, self.f6, self.f7, self.f8,
            self.f9, self.f10, self.f11, self.f12,
        ]
    }
}

/// A scenario whose pairs are all in `pairs.csv` (`chunks.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChunkRow {
    pub scenario: usize,
    pub pairs: usize,
}

/// One epoch of the fit (`train_log.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpochRow {
    pub epoch: usize,
    /// Mean squared error on the training pairs, in units of the output scale, squared.
    pub train_mse: f64,
    pub validation_mae: f64,
    pub validation_rmse: f64,
    /// Wall time of the run so far, all sessions, s.
    pub elapsed_s: f64,
}

/// What the progress callback gets.
#[derive(Debug, Clone, Copy)]
pub enum GuideProgress {
    /// Scenarios of pairs done of the total.
    Pairs { done: usize, total: usize },
    /// Epochs done of the total, with the last one's row.
    Epoch {
        done: usize,
        total: usize,
        row: Option<EpochRow>,
    },
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct GuideOutcome {
    pub guide: PathBuf,
    pub pairs: usize,
    pub validation_mae: f64,
    pub validation_rmse: f64,
    pub wall_time_s: f64,
    /// Whether it continued an earlier run.
    pub resumed: bool,
}

/// Trains the guide of `spec` in `dir` (created if missing) on `catalogs` (loaded from
/// `spec.catalogs`, in that order). Refused: a directory holding a run without `resume`, and
/// resuming a run of other settings (the message says what changed; only `epochs` may).
/// `command` is recorded in the guide file.
pub fn train_guide(
    dir: &Path,
    mut spec: GuideSpec,
    catalogs: &[Catalog],
    resume: bool,
    command: &str,
    progress: &(dyn Fn(GuideProgress) + Sync),
) -> Result<GuideOutcome, TrainError> {
    spec.validate()?;
    if catalogs.len() != spec.catalogs.len() {
        return Err(TrainError::Config(format!(
            "{} catalogues named, {} given",
            spec.catalogs.len(),
            catalogs.len()
        )));
    }
    spec.catalog_sha256 = catalogs.iter().map(Catalog::content_digest).collect();
    let split = spec.split_name()?;
    let pools: Vec<Vec<usize>> = catalogs
        .iter()
        .zip(&spec.catalogs)
        .map(|(c, name)| {
            let pool = split_objects(c, spec.split_seed).get(split).to_vec();
            if pool.len() < PAIRS_SCENARIO_OBJECTS {
                Err(TrainError::Config(format!(
                    "{name}: the {} split has {} objects, fewer than the {PAIRS_SCENARIO_OBJECTS} of a scenario",
                    spec.split,
                    pool.len()
                )))
            } else {
                Ok(pool)
            }
        })
        .collect::<Result<_, _>>()?;

    let has_run = open_run(dir, &spec, resume)?;
    let session = Instant::now();
    let rows = compute_pairs(dir, &spec, catalogs, &pools, progress)?;
    let (guide, layers, last) = fit(dir, &spec, &rows, &session, progress)?;

    let mut file = GuideFile::new(layers, spec.hidden.clone(), &guide);
    let wall_time_s = last.elapsed_s;
    file.training = GuideTraining {
        command: command.into(),
        catalog_sha256: spec.catalog_sha256.clone(),
        pairs: rows.len(),
        epochs: spec.epochs,
        validation_mae: last.validation_mae,
        validation_rmse: last.validation_rmse,
        max_dv_km_s: (spec.estimate()? == Estimate::LegDv).then_some(spec.max_dv_km_s),
        wall_time_s,
    };
    let out = dir.join(GUIDE_FILE);
    write_atomic(&out, file.to_json().as_bytes())?;
    Ok(GuideOutcome {
        guide: out,
        pairs: rows.len(),
        validation_mae: last.validation_mae,
        validation_rmse: last.validation_rmse,
        wall_time_s,
        resumed: has_run,
    })
}

/// Opens the run in `dir`, refusing what [`train_guide`] refuses, and records its settings.
/// Whether a run was there.
fn open_run(dir: &Path, spec: &GuideSpec, resume: bool) -> Result<bool, TrainError> {
    let has_run = dir.join(RUN).exists();
    if has_run && !resume {
        return Err(TrainError::Exists {
            dir: dir.display().to_string(),
        });
    }
    // Files of a run without its settings cannot be trusted, resumed or not.
    if !has_run {
        for name in [FINGERPRINT, PAIRS, CHUNKS, LOG, CHECKPOINT] {
            if dir.join(name).exists() {
                return Err(TrainError::Resume(format!(
                    "{} holds {name} but no {RUN}: files of another or broken run; choose another \
                     output directory",
                    dir.display()
                )));
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| kessler_io::IoError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    // Everything but the epochs decides the pairs and the fit.
    // One entry per setting, so that a refusal names what changed.
    let mut fingerprint = Fingerprint::new();
    if let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(spec) {
        for (name, value) in fields {
            if name != "epochs" && name != "catalogs" {
                fingerprint = fingerprint.with(&name, value);
            }
        }
    }
    if has_run {
        match Fingerprint::load(&dir.join(FINGERPRINT))? {
            Some(earlier) => {
                let changes = fingerprint.changes(&earlier);
                if !changes.is_empty() {
                    return Err(TrainError::Resume(format!(
                        "{} holds a guide run of other settings ({}); only the epochs may change",
                        dir.display(),
                        changes.join(", ")
                    )));
                }
            }
            None => {
                return Err(TrainError::Resume(format!(
                    "{} has no {FINGERPRINT}: not a guide run",
                    dir.display()
                )));
            }
        }
    }
    fingerprint.store(&dir.join(FINGERPRINT))?;
    let json = serde_json::to_string_pretty(spec)
        .map_err(|e| TrainError::Config(format!("cannot write the run file: {e}")))?;
    write_atomic(&dir.join(RUN), json.as_bytes())?;
    Ok(has_run)
}

/// The journal's rows as computed ones are (finite, not negative), or the first that is not,
/// named by its file and line.
fn check_rows(path: &Path, rows: &[PairRow]) -> Result<(), TrainError> {
    match rows
        .iter()
        .enumerate()
        .find_map(|(k, r)| r.flaw().map(|w| (k, w)))
    {
        Some((k, what)) => Err(TrainError::Resume(format!(
            "{}, line {}: {what}: the journal was edited; start another output directory",
            path.display(),
            k + 2
        ))),
        None => Ok(()),
    }
}

/// The labelled pairs of every scenario, computing those not yet journalled.
fn compute_pairs(
    dir: &Path,
    spec: &GuideSpec,
    catalogs: &[Catalog],
    pools: &[Vec<usize>],
    progress: &(dyn Fn(GuideProgress) + Sync),
) -> Result<Vec<PairRow>, TrainError> {
    let (chunks, done_rows) = CsvJournal::<ChunkRow>::open(&dir.join(CHUNKS))?;
    let (pairs, pair_rows) = CsvJournal::<PairRow>::open(&dir.join(PAIRS))?;
    check_rows(pairs.path(), &pair_rows)?;
    let total = spec.scenarios();
    let done = done_scenarios(chunks.path(), &done_rows, total)?;
    // Rows of a batch whose scenarios were never recorded (a kill between the two appends)
    // are dropped from the journal: that batch is redone.
    let journalled = pair_rows.len();
    let mut rows: Vec<PairRow> = pair_rows
        .into_iter()
        .filter(|r| done.get(r.scenario).copied().unwrap_or(false))
        .collect();
    let recorded: usize = done_rows.iter().map(|c| c.pairs).sum();
    if rows.len() != recorded {
        return Err(TrainError::Resume(format!(
            "{} holds {} pairs of finished scenarios, {} recorded in {CHUNKS}: the files were \
             edited or mixed; start another output directory",
            pairs.path().display(),
            rows.len(),
            recorded
        )));
    }
    if rows.len() != journalled {
        pairs.rewrite(&rows)?;
    }
    // Scenario k of the run is scenario k / catalogues of catalogue k mod catalogues.
    let per_catalog = total.div_ceil(catalogs.len());
    let scenarios = catalogs
        .iter()
        .zip(pools)
        .map(|(c, pool)| {
            sample_scenarios(
                c,
                pool,
                per_catalog,
                PAIRS_SCENARIO_OBJECTS,
                &spec.model,
                spec.seed,
            )
            .map_err(|e| TrainError::Config(e.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let todo: Vec<usize> = (0..total).filter(|&k| !done[k]).collect();
    let mut finished = total - todo.len();
    let report = |done| progress(GuideProgress::Pairs { done, total });
    report(finished);
    for batch in todo.chunks(BATCH_SCENARIOS) {
        let computed = batch
            .par_iter()
            .map(|&k| {
                let scenario = &scenarios[k % catalogs.len()][k / catalogs.len()];
                pairs_of(scenario, k, spec)
            })
            .collect::<Result<Vec<_>, TrainError>>()?;
        let new_rows: Vec<PairRow> = computed.iter().flatten().cloned().collect();
        pairs.append(&new_rows)?;
        let chunk_rows: Vec<ChunkRow> = batch
            .iter()
            .zip(&computed)
            .map(|(&scenario, r)| ChunkRow {
                scenario,
                pairs: r.len(),
            })
            .collect();
        chunks.append(&chunk_rows)?;
        rows.extend(new_rows);
        finished += batch.len();
        report(finished);
    }
    // Scenario order, whatever order the batches ran in.
    rows.sort_by_key(|r| r.scenario);
    Ok(rows)
}

/// Which of the run's `n` scenarios `chunks.csv` (at `path`) records as done.
fn done_scenarios(path: &Path, rows: &[ChunkRow], n: usize) -> Result<Vec<bool>, TrainError> {
    let mut done = vec![false; n];
    for c in rows {
        if c.scenario >= n {
            return Err(TrainError::Resume(format!(
                "{}: scenario {} is beyond the run's {n}",
                path.display(),
                c.scenario
            )));
        }
        if done[c.scenario] {
            return Err(TrainError::Resume(format!(
                "{}: scenario {} is recorded twice",
                path.display(),
                c.scenario
            )));
        }
        done[c.scenario] = true;
    }
    Ok(done)
}

/// The labelled pairs of scenario `k`.
fn pairs_of(
    scenario: &kessler_planners::scenario::Scenario,
    k: usize,
    spec: &GuideSpec,
) -> Result<Vec<PairRow>, TrainError> {
    let oracle = scenario
        .oracle()
        .map_err(|e| TrainError::Config(format!("pairs of scenario {k}: {e}")))?;
    let n = oracle.len();
    let mut rng = kessler_planners::rng::rng(spec.seed, 0x6A1D_0000 + k as u64);
    let mut rows = Vec::with_capacity(spec.pairs_per_scenario);
    for _ in 0..spec.pairs_per_scenario {
        let parking = kessler_planners::rng::unit(&mut rng) < spec.parking_fraction;
        let from = kessler_planners::rng::below(&mut rng, n);
        let mut to = kessler_planners::rng::below(&mut rng, n);
        let origin = if parking {
            Origin::Parking
        } else {
            if to == from {
                to = (to + 1) % n;
            }
            Origin::Object(from)
        };
        let t = kessler_planners::rng::unit(&mut rng) * spec.horizon_s;
        let (Ok(chaser), Ok(target)) = (oracle.track(origin), oracle.track(Origin::Object(to)))
        else {
            continue;
        };
        let (Ok(c), Ok(s)) = (chaser.state_at(t), target.state_at(t)) else {
            continue;
        };
        let Ok(Ok(leg)) = oracle.leg(origin, to, t) else {
            continue;
        };
        let tau = leg.duration_s();
        if tau.is_finite() && leg.dv_km_s.is_finite() {
            rows.push(PairRow::new(k, pair_features(&c, &s), tau, leg.dv_km_s));
        }
    }
    Ok(rows)
}

/// The features and targets of `rows` as tensors.
fn tensors(rows: &[&PairRow], spec: &GuideSpec, device: &Device) -> (Tensor<2>, Tensor<2>) {
    let b = rows.len();
    let scale = spec.scale();
    let x: Vec<f32> = rows.iter().flat_map(|r| r.features()).collect();
    let y: Vec<f32> = rows
        .iter()
        .map(|r| (spec.label(r) / scale) as f32)
        .collect();
    (
        Tensor::from_data(TensorData::new(x, [b, PAIR_FEATURES]), device),
        Tensor::from_data(TensorData::new(y, [b, 1]), device),
    )
}

/// Mean absolute and root-mean-square error of `model` on `rows`, in the unit of what it
/// estimates.
fn errors(model: &Mlp, rows: &[&PairRow], spec: &GuideSpec, device: &Device) -> (f64, f64) {
    if rows.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (mut abs, mut sq) = (0.0, 0.0);
    for chunk in rows.chunks(4096) {
        let (x, _) = tensors(chunk, spec, device);
        let out = to_f32_vec(model.forward(x));
        for (r, &o) in chunk.iter().zip(&out) {
            let e = f64::from(o) * spec.scale() - spec.label(r);
            abs += e.abs();
            sq += e * e;
        }
    }
    let n = rows.len() as f64;
    (abs / n, (sq / n).sqrt())
}

/// Fits the network, resuming from the checkpoint when there is one.
fn fit(
    dir: &Path,
    spec: &GuideSpec,
    rows: &[PairRow],
    session: &Instant,
    progress: &(dyn Fn(GuideProgress) + Sync),
) -> Result<(LegGuide, Vec<crate::policy::DenseLayer>, EpochRow), TrainError> {
    let first_val = spec.first_validation();
    let (train, val): (Vec<&PairRow>, Vec<&PairRow>) =
        rows.iter().partition(|r| r.scenario < first_val);
    if train.is_empty() {
        return Err(TrainError::Config(
            "no training pairs: every leg failed, or every scenario is held out".into(),
        ));
    }
    let device = Device::flex().autodiff();
    let mut init_rng = kessler_planners::rng::rng(spec.seed, 0x06A1_DF17);
    let model = Mlp::orthogonal(PAIR_FEATURES, &spec.hidden, 1, 1.0, &mut init_rng, &device);
    let optim: ModuleOptimizer = AdamConfig::new().init();
    let (log, logged) = CsvJournal::<EpochRow>::open(&dir.join(LOG))?;
    let checkpoint = dir.join(CHECKPOINT);
    let (mut epoch, mut model, mut optim) = resume_from(&checkpoint, spec.epochs, model, optim)?;
    // The wall time of earlier sessions: the last log row's (0 when none).
    let base_s = logged.last().map_or(0.0, |r| r.elapsed_s);
    // The log keeps the epochs the checkpoint holds, no more (a kill between the two).
    let logged: Vec<EpochRow> = logged.into_iter().filter(|r| r.epoch <= epoch).collect();
    log.rewrite(&logged)?;
    let mut last = logged.last().copied();
    let plain_device = device.clone().inner();
    let mut rng = kessler_planners::rng::rng(spec.seed, 0x6A1D_5EED + epoch as u64);
    progress(GuideProgress::Epoch {
        done: epoch,
        total: spec.epochs,
        row: last,
    });
    while epoch < spec.epochs {
        // Each epoch's order depends on its number only, so a resumed run draws the same.
        let (trained, train_mse) = train_epoch(spec, &train, &mut rng, &device, model, &mut optim)?;
        model = trained;
        epoch += 1;
        let plain = model.valid();
        let check: &[&PairRow] = if val.is_empty() { &train } else { &val };
        let (mae, rmse) = errors(&plain, check, spec, &plain_device);
        let row = EpochRow {
            epoch,
            train_mse,
            validation_mae: mae,
            validation_rmse: rmse,
            elapsed_s: base_s + session.elapsed().as_secs_f64(),
        };
        if !(mae.is_finite() && rmse.is_finite()) {
            return Err(TrainError::NonFinite("guide validation error"));
        }
        // The log row first: a kill before the checkpoint leaves the log one epoch ahead,
        // which the resume cuts back to the checkpoint's epochs.
        log.append(&[row])?;
        write_atomic(&checkpoint, &save(epoch, &model, &optim)?)?;
        last = Some(row);
        // The next epoch's shuffle depends only on the seed and the epoch (resume-exact).
        rng = kessler_planners::rng::rng(spec.seed, 0x6A1D_5EED + epoch as u64);
        progress(GuideProgress::Epoch {
            done: epoch,
            total: spec.epochs,
            row: last,
        });
    }
    let plain = model.valid();
    let layers = plain.to_dense();
    let guide = LegGuide::new(&layers, spec.estimate()?, spec.scale(), spec.model)
        .map_err(|e| TrainError::Checkpoint(format!("the fitted network: {e}")))?;
    let last = last.ok_or_else(|| TrainError::Checkpoint("no epoch was logged".into()))?;
    Ok((guide, layers, last))
}

/// One epoch's minibatches, in the order `rng` shuffles: the updated network and mean loss.
fn train_epoch(
    spec: &GuideSpec,
    train: &[&PairRow],
    rng: &mut rand_chacha::ChaCha8Rng,
    device: &Device,
    mut model: Mlp,
    optim: &mut ModuleOptimizer,
) -> Result<(Mlp, f64), TrainError> {
    let mut order: Vec<usize> = (0..train.len()).collect();
    kessler_planners::rng::shuffle(rng, &mut order);
    let (mut sum, mut count) = (0.0, 0usize);
    for chunk in order.chunks(spec.batch_size) {
        let batch: Vec<&PairRow> = chunk.iter().map(|&i| train[i]).collect();
        let (x, y) = tensors(&batch, spec, device);
        let loss = (model.forward(x) - y).square().mean();
        let scalar = f64::from(loss.clone().into_scalar::<f32>());
        if !scalar.is_finite() {
            return Err(TrainError::NonFinite("guide loss"));
        }
        sum += scalar * batch.len() as f64;
        count += batch.len();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(spec.learning_rate, model, grads);
    }
    Ok((model, sum / count.max(1) as f64))
}
