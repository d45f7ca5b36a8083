//! `kessler train`: masked PPO on scenarios sampled from a split. The run itself (its logs,
//! atomic checkpoints after every update, `--resume`, the policy file) is
//! [`kessler_learn::TrainRun`]; this command turns its arguments into a
//! [`kessler_learn::TrainSpec`], shows a progress bar and draws the learning curve.

use std::collections::VecDeque;
use std::path::PathBuf;

use anyhow::{Result, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_learn::run::{default_n_steps, read_episodes};
use kessler_learn::{Opened, PolicyConfig, PpoConfig, TrainConfig, TrainRun, TrainSpec};
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;

use crate::catalog_source::{CatalogArgs, resolve_catalog};
use crate::model_args::ModelArgs;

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

pub use kessler_eval::plot::LEARNING_CURVE;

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

/// The run the arguments ask for (checked).
fn train_spec(args: &TrainArgs) -> Result<TrainSpec> {
    let config = TrainConfig {
        ppo: PpoConfig {
            learning_rate: args.learning_rate,
            n_steps: args.n_steps.unwrap_or_else(|| default_n_steps(args.envs)),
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
    let catalog = args
        .catalog
        .catalog
        .as_ref()
        .map_or_else(|| "built-in".to_string(), |p| p.display().to_string());
    let spec = TrainSpec {
        split: args.split.clone(),
        split_seed: args.split_seed,
        model: args.model.spec()?,
        disturb_mean_s: args.disturb,
        ..TrainSpec::with_policy(catalog, args.objects, config)
    };
    spec.validate()?;
    Ok(spec)
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let spec = train_spec(args)?;
    let catalog = resolve_catalog(&args.catalog)?;
    let out = &args.out;
    let mut run = TrainRun::open(out, spec, &catalog, args.resume)?;
    match run.opened() {
        Opened::New => {}
        Opened::NothingToResume => eprintln!(
            "note: --resume: no checkpoint in {}, starting a new run",
            out.display()
        ),
        Opened::Resumed { updates, steps } => {
            eprintln!("resuming at update {updates} ({steps} steps done)")
        }
    }

    let bar = ProgressBar::new(run.total_steps());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} steps, {per_sec}, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(run.global_step());
    let mut recent: VecDeque<f64> = VecDeque::new();
    let outcome = run.train(&mut |p| {
        for e in p.episodes {
            recent.push_back(e.reward);
            if recent.len() > 500 {
                recent.pop_front();
            }
        }
        let mean = recent.iter().sum::<f64>() / recent.len().max(1) as f64;
        bar.set_position(p.update.global_step);
        bar.set_message(format!(
            "update {}, mean episode reward {mean:.3} (last {} episodes)",
            p.update.update + 1,
            recent.len()
        ));
    })?;
    bar.finish();

    let curve = out.join(LEARNING_CURVE);
    kessler_eval::plot::learning_curve(&curve, &read_episodes(out)?)?;
    eprintln!(
        "trained {} steps in {:.0} s ({:.0} steps/s); wrote {}, {}, {}, {}",
        outcome.steps,
        outcome.wall_time_s,
        outcome.steps as f64 / outcome.wall_time_s.max(1e-9),
        outcome.policy.display(),
        outcome.train_log.display(),
        outcome.episodes_log.display(),
        curve.display()
    );
    Ok(())
}
