//! `kessler train`: masked PPO on scenarios sampled from a split, with a progress bar, a
//! per-update log, a per-episode log, atomic checkpoints after every update, `--resume`, the
//! learning curve and the trained policy file.

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_learn::{
    DebrisEnv, Disturbance, EpisodeRow, EpisodeSource, PolicyConfig, PolicyFile, PpoConfig,
    TrainConfig, Trainer, TrainingInfo, UpdateRow,
};
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, SplitName, split_objects};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::catalog_source::{CatalogArgs, resolve_catalog};
use crate::model_args::ModelArgs;
use crate::output::{produce_atomic, write_atomic, write_atomic_str};
use crate::plot::{FONT, init_fonts};

#[derive(Args, Debug)]
pub struct TrainArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Split the training scenarios are drawn from: train, test or eval.
    #[arg(long, default_value = "train")]
    pub split: String,
    /// Seed of the 70/15/15 object split.
    #[arg(long, default_value_t = DEFAULT_SPLIT_SEED)]
    pub split_seed: u64,
    /// Objects per scenario (the policy's action count).
    #[arg(long, default_value_t = 10)]
    pub objects: usize,
    /// Environment steps in all (the seed: 2,000,000 = 200,000 episodes of 10).
    #[arg(long, default_value_t = 2_000_000)]
    pub steps: u64,
    /// Environments stepped in parallel (16 keeps both cores busy; see docs/ppo.md).
    #[arg(long, default_value_t = 16)]
    pub envs: usize,
    /// Steps per environment per rollout [default: 2048 / envs, so a rollout holds the seed's
    /// 2,048 transitions (it ran one environment with n_steps 2048)].
    #[arg(long)]
    pub n_steps: Option<usize>,
    /// Seed of everything random in the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Mean extra service time at each object (exponential), s: train under disturbances.
    #[arg(long, default_value_t = 0.0)]
    pub disturb: f64,
    /// Adam learning rate.
    #[arg(long, default_value_t = 3e-4)]
    pub learning_rate: f64,
    /// Minibatch size.
    #[arg(long, default_value_t = 64)]
    pub batch_size: usize,
    /// Optimisation epochs per rollout.
    #[arg(long, default_value_t = 10)]
    pub n_epochs: usize,
    #[arg(long, default_value_t = 0.99)]
    pub gamma: f64,
    #[arg(long, default_value_t = 0.95)]
    pub gae_lambda: f64,
    #[arg(long, default_value_t = 0.2)]
    pub clip_range: f64,
    #[arg(long, default_value_t = 0.5)]
    pub vf_coef: f64,
    #[arg(long, default_value_t = 0.0)]
    pub ent_coef: f64,
    #[arg(long, default_value_t = 0.5)]
    pub max_grad_norm: f64,
    #[arg(long, default_value_t = 1e-5)]
    pub adam_eps: f64,
    /// Hidden layer widths of each network, comma-separated.
    #[arg(long, default_value = "64,64")]
    pub hidden: String,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// What a run was started with (`run.json`); `--resume` must match it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct RunSpec {
    catalog: String,
    split: String,
    split_seed: u64,
    objects: usize,
    model: ModelSpec,
    disturb_mean_s: f64,
    config: TrainConfig,
}

const CHECKPOINT: &str = "checkpoint.bin";
const RUN: &str = "run.json";
const TRAIN_LOG: &str = "train_log.csv";
const EPISODES: &str = "episodes.csv";
pub const POLICY: &str = "policy.json";
pub const LEARNING_CURVE: &str = "learning_curve.png";

fn parse_hidden(s: &str) -> Result<Vec<usize>> {
    s.split(',')
        .map(|w| {
            w.trim()
                .parse::<usize>()
                .ok()
                .filter(|&w| w > 0)
                .ok_or_else(|| anyhow!("--hidden: {w:?} is not a positive layer width"))
        })
        .collect()
}

fn run_spec(args: &TrainArgs) -> Result<RunSpec> {
    if args.objects < 2 {
        bail!("--objects must be at least 2, got {}", args.objects);
    }
    if !(args.disturb.is_finite() && args.disturb >= 0.0) {
        bail!("--disturb must be a mean time ≥ 0 s, got {}", args.disturb);
    }
    let n_steps = match args.n_steps {
        Some(n) => n,
        None => (2048 / args.envs.max(1)).max(1),
    };
    let config = TrainConfig {
        ppo: PpoConfig {
            learning_rate: args.learning_rate,
            n_steps,
            batch_size: args.batch_size,
            n_epochs: args.n_epochs,
            gamma: args.gamma,
            gae_lambda: args.gae_lambda,
            clip_range: args.clip_range,
            vf_coef: args.vf_coef,
            ent_coef: args.ent_coef,
            max_grad_norm: args.max_grad_norm,
            adam_eps: args.adam_eps,
            normalize_advantage: true,
        },
        total_steps: args.steps,
        n_envs: args.envs,
        seed: args.seed,
        policy: PolicyConfig {
            hidden: parse_hidden(&args.hidden)?,
            ..PolicyConfig::for_objects(args.objects)
        },
    };
    config.validate()?;
    Ok(RunSpec {
        catalog: args
            .catalog
            .catalog
            .as_ref()
            .map_or_else(|| "built-in".to_string(), |p| p.display().to_string()),
        split: args.split.clone(),
        split_seed: args.split_seed,
        objects: args.objects,
        model: args.model.spec()?,
        disturb_mean_s: args.disturb,
        config,
    })
}

/// The environments of a run: env k samples from the split with seed `seed + k`.
pub fn make_envs(
    catalog: &kessler_orbits::Catalog,
    pool: &[usize],
    objects: usize,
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
                    size: objects,
                    model,
                },
                seed.wrapping_add(k as u64),
            )
            .with_disturbance(Disturbance {
                mean_s: disturb_mean_s,
            })
        })
        .collect()
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let mut spec = run_spec(args)?;
    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let ckpt_path = out.join(CHECKPOINT);
    let resuming = args.resume && ckpt_path.exists();
    if !args.resume && ckpt_path.exists() {
        bail!(
            "{} already holds a training run: pass --resume to continue it, or another --out",
            out.display()
        );
    }
    if resuming {
        let text = std::fs::read_to_string(out.join(RUN))
            .with_context(|| format!("--resume: cannot read {}", out.join(RUN).display()))?;
        let stored: RunSpec = serde_json::from_str(&text)
            .with_context(|| format!("--resume: {} is not a run file", out.join(RUN).display()))?;
        let mut comparable = spec.clone();
        comparable.config.total_steps = stored.config.total_steps;
        if comparable != stored {
            bail!(
                "--resume: the run in {} was started with other settings (only --steps may change):\n  stored: {}\n  given:  {}",
                out.display(),
                serde_json::to_string(&stored)?,
                serde_json::to_string(&comparable)?
            );
        }
    }
    if args.resume && !resuming {
        eprintln!(
            "note: --resume: no checkpoint in {}, starting a new run",
            out.display()
        );
    }
    write_atomic_str(&out.join(RUN), &serde_json::to_string_pretty(&spec)?)?;

    let catalog = resolve_catalog(&args.catalog)?;
    let split: SplitName = spec.split.parse().map_err(|e: String| anyhow!(e))?;
    let pool = split_objects(&catalog, spec.split_seed).get(split).to_vec();
    if pool.len() < spec.objects {
        bail!(
            "the {} split has {} objects, fewer than --objects {}",
            spec.split,
            pool.len(),
            spec.objects
        );
    }
    let envs = make_envs(
        &catalog,
        &pool,
        spec.objects,
        spec.model,
        spec.disturb_mean_s,
        spec.config.n_envs,
        spec.config.seed,
    );
    let mut trainer = if resuming {
        let bytes = std::fs::read(&ckpt_path)
            .with_context(|| format!("cannot read {}", ckpt_path.display()))?;
        let mut t = Trainer::restore(&bytes, envs)
            .with_context(|| format!("cannot resume from {}", ckpt_path.display()))?;
        t.set_total_steps(spec.config.total_steps);
        truncate_logs(out, t.updates_done())?;
        eprintln!(
            "resuming at update {} ({} steps done)",
            t.updates_done(),
            t.global_step()
        );
        t
    } else {
        for f in [TRAIN_LOG, EPISODES] {
            let _ = std::fs::remove_file(out.join(f));
        }
        Trainer::new(spec.config.clone(), envs)?
    };
    spec.config.total_steps = trainer.config().total_steps;

    let bar = ProgressBar::new(spec.config.total_steps);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} steps, {per_sec}, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(trainer.global_step());
    let mut recent: std::collections::VecDeque<f64> = std::collections::VecDeque::new();
    while !trainer.finished() {
        let (row, episodes) = trainer.update()?;
        append_rows(&out.join(TRAIN_LOG), std::slice::from_ref(&row))?;
        append_rows(&out.join(EPISODES), &episodes)?;
        write_atomic(&ckpt_path, &trainer.checkpoint()?)?;
        for e in &episodes {
            recent.push_back(e.reward);
            if recent.len() > 500 {
                recent.pop_front();
            }
        }
        let mean = recent.iter().sum::<f64>() / recent.len().max(1) as f64;
        bar.set_position(trainer.global_step());
        bar.set_message(format!(
            "update {}, mean episode reward {mean:.3} (last {} episodes)",
            row.update + 1,
            recent.len()
        ));
    }
    bar.finish();

    let file = PolicyFile::new(
        &trainer.policy(),
        trainer.config().policy.clone(),
        TrainingInfo {
            steps: trainer.global_step(),
            updates: trainer.updates_done(),
            episodes: count_rows(&out.join(EPISODES))?,
            seed: spec.config.seed,
            envs: spec.config.n_envs,
            catalog: spec.catalog.clone(),
            split: spec.split.clone(),
            objects_per_episode: spec.objects,
            model: spec.model,
            disturbance_mean_s: spec.disturb_mean_s,
            wall_time_s: trainer.elapsed_s(),
            ppo: spec.config.ppo.clone(),
        },
    );
    write_atomic_str(&out.join(POLICY), &file.to_json())?;
    let episodes: Vec<EpisodeRow> = read_rows(&out.join(EPISODES))?;
    learning_curve(&out.join(LEARNING_CURVE), &episodes)?;
    eprintln!(
        "trained {} steps in {:.0} s ({:.0} steps/s); wrote {}, {}, {}, {}",
        trainer.global_step(),
        trainer.elapsed_s(),
        trainer.global_step() as f64 / trainer.elapsed_s().max(1e-9),
        out.join(POLICY).display(),
        out.join(TRAIN_LOG).display(),
        out.join(EPISODES).display(),
        out.join(LEARNING_CURVE).display()
    );
    Ok(())
}

/// Appends rows to a CSV file (header when the file is new), flushed before the checkpoint
/// that covers them is written.
fn append_rows<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let exists = path.exists()
        && std::fs::metadata(path)
            .map(|m| m.len() > 0)
            .unwrap_or(false);
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let mut w = csv::WriterBuilder::new()
        .has_headers(!exists)
        .from_writer(file);
    for r in rows {
        w.serialize(r)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

fn read_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    r.deserialize()
        .enumerate()
        .map(|(i, row)| row.with_context(|| format!("{}: row {}", path.display(), i + 2)))
        .collect()
}

fn count_rows(path: &Path) -> Result<u64> {
    Ok(read_rows::<EpisodeRow>(path)?.len() as u64)
}

/// The rows of a log up to its first unreadable one: a kill in the middle of an append leaves
/// a partial last line, which the resumed run rewrites.
fn read_complete_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(r.deserialize().map_while(Result::ok).collect())
}

/// Drops log rows written after the checkpoint (an interruption between the two).
fn truncate_logs(out: &Path, updates_done: u64) -> Result<()> {
    let log: Vec<UpdateRow> = read_complete_rows(&out.join(TRAIN_LOG))?;
    let keep: Vec<UpdateRow> = log
        .into_iter()
        .filter(|r| r.update < updates_done)
        .collect();
    rewrite(&out.join(TRAIN_LOG), &keep)?;
    let eps: Vec<EpisodeRow> = read_complete_rows(&out.join(EPISODES))?;
    let keep: Vec<EpisodeRow> = eps
        .into_iter()
        .filter(|r| r.update < updates_done)
        .collect();
    rewrite(&out.join(EPISODES), &keep)
}

fn rewrite<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    write_atomic_str(path, &kessler_io::to_csv(rows)?)
}

/// The seed's Fig. 5: cumulative reward of every episode, with a running mean.
pub fn learning_curve(path: &Path, episodes: &[EpisodeRow]) -> Result<()> {
    if episodes.is_empty() {
        bail!("no finished episode to plot in {}", path.display());
    }
    let pts: Vec<(f64, f64)> = episodes
        .iter()
        .map(|e| (e.episode as f64, e.reward))
        .collect();
    let window = (episodes.len() / 100).clamp(1, 2000);
    let mut running = Vec::with_capacity(pts.len());
    let mut sum = 0.0;
    for (i, p) in pts.iter().enumerate() {
        sum += p.1;
        if i >= window {
            sum -= pts[i - window].1;
        }
        running.push((p.0, sum / (i + 1).min(window) as f64));
    }
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let pad = ((hi - lo) * 0.05).max(0.01);
    let x_max = pts.last().map_or(1.0, |p| p.0.max(1.0));
    let err = |e: String| anyhow!("cannot draw {}: {e}", path.display());
    produce_atomic(path, |tmp| {
        init_fonts();
        let root = BitMapBackend::new(tmp, (1100, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Learning curve: cumulative reward per episode", (FONT, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc("cumulative reward (1 − TTR / T_max)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        // Thin the cloud to at most ~20,000 points: the picture is the same.
        let stride = (pts.len() / 20_000).max(1);
        chart
            .draw_series(
                pts.iter()
                    .step_by(stride)
                    .map(|&p| Circle::new(p, 1, RGBColor(120, 150, 200).mix(0.35).filled())),
            )
            .map_err(|e| err(e.to_string()))?
            .label("episode")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(120, 150, 200).filled()));
        chart
            .draw_series(LineSeries::new(
                running.iter().step_by(stride).copied(),
                RGBColor(200, 60, 40).stroke_width(2),
            ))
            .map_err(|e| err(e.to_string()))?
            .label(format!("running mean ({window} episodes)"))
            .legend(|(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], RGBColor(200, 60, 40).stroke_width(2))
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
        Ok(())
    })
}
