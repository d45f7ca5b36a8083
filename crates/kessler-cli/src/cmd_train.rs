//! `kessler train`: masked PPO on scenarios sampled from a split. The run itself (its logs,
//! atomic checkpoints after every update, `--resume`, the policy file) is
//! [`kessler_learn::TrainRun`]; this command turns its arguments into a
//! [`kessler_learn::TrainSpec`], shows a progress bar and draws the learning curve.

use std::collections::VecDeque;
use std::path::PathBuf;

use anyhow::{Result, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_learn::run::{TrainOutcome, default_n_steps, read_episodes};
use kessler_learn::{
    Architecture, Opened, POINTER, PointerConfig, PolicyConfig, PpoConfig, SEED_MLP, TrainConfig,
    TrainRun, TrainSpec, WarmProgress, WarmStart,
};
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
    /// Policy architecture: `pointer` (a shared per-candidate scorer over leg features, any
    /// number of objects) or `seed-mlp` (SPEC §6's 64-64 MLP over fixed slots).
    #[arg(long, default_value = "pointer")]
    pub arch: String,
    /// Objects per scenario: `N`, or `MIN..MAX` for mixed sizes (each episode's size drawn
    /// uniformly; `pointer` only).
    #[arg(long, default_value = "10")]
    pub objects: String,
    /// `pointer`: initial weight β of the regret bias (−β · (τ_j − τ_min) / 500 s on each
    /// logit), so that the untrained policy decodes greedily; 0 starts uniform.
    #[arg(long, default_value_t = 5.0)]
    pub greedy_bias: f64,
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
    /// Warm start: behaviour cloning of this expert planner's tours before PPO (a planner
    /// spec, e.g. `beam[width=32]` or `exact[time_limit_s=2]`; `none`: PPO from the initial
    /// policy).
    #[arg(long, default_value = "none")]
    pub warm_start: String,
    /// Warm start: scenarios the expert plans (drawn from the same split and sizes).
    #[arg(long, default_value_t = WarmStart::default().scenarios)]
    pub warm_start_scenarios: usize,
    /// Warm start: passes over the demonstrations.
    #[arg(long, default_value_t = WarmStart::default().epochs)]
    pub warm_start_epochs: usize,
    #[command(flatten)]
    pub model: ModelArgs,
}

pub use kessler_eval::plot::LEARNING_CURVE;

pub(crate) fn parse_hidden(s: &str) -> Result<Vec<usize>> {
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

/// `N` or `MIN..MAX` (also `MIN..=MAX`).
pub fn parse_objects(s: &str) -> Result<(usize, usize)> {
    let number = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| anyhow!("--objects: {t:?} is not a number of objects (N or MIN..MAX)"))
    };
    let (lo, hi) = match s.split_once("..") {
        Some((a, b)) => (number(a)?, number(b.trim_start_matches('='))?),
        None => {
            let n = number(s)?;
            (n, n)
        }
    };
    if lo > hi {
        return Err(anyhow!("--objects {s}: MIN is above MAX"));
    }
    Ok((lo, hi))
}

/// The run the arguments ask for (checked), for a policy of shape `policy`.
fn train_spec<A: Architecture>(args: &TrainArgs, policy: A) -> Result<TrainSpec<A>> {
    let (objects, max_objects) = parse_objects(&args.objects)?;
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
        policy,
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
        max_objects: (max_objects > objects).then_some(max_objects),
        warm_start: match args.warm_start.as_str() {
            "none" => None,
            expert => Some(WarmStart {
                expert: expert.to_string(),
                scenarios: args.warm_start_scenarios,
                epochs: args.warm_start_epochs,
                ..WarmStart::default()
            }),
        },
        ..TrainSpec::with_policy(catalog, objects, config)
    };
    spec.validate()?;
    Ok(spec)
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let hidden = parse_hidden(&args.hidden)?;
    match args.arch.as_str() {
        POINTER => run_arch(
            args,
            PointerConfig {
                hidden,
                greedy_bias: args.greedy_bias,
                ..PointerConfig::default()
            },
        ),
        SEED_MLP => {
            let (objects, _) = parse_objects(&args.objects)?;
            run_arch(
                args,
                PolicyConfig {
                    hidden,
                    ..PolicyConfig::for_objects(objects)
                },
            )
        }
        other => Err(anyhow!(
            "--arch {other:?}: known architectures are {POINTER} and {SEED_MLP}"
        )),
    }
}

fn run_arch<A: Architecture>(args: &TrainArgs, policy: A) -> Result<()> {
    let spec = train_spec(args, policy)?;
    let catalog = resolve_catalog(&args.catalog)?;
    let out = &args.out;
    let mut run = TrainRun::open(out, spec, &catalog, args.resume)?;
    warm_start(&mut run)?;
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

    let outcome = train_with_progress(&mut run)?;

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

/// The run's warm start, with a progress bar, when it asks for one not done yet.
fn warm_start<A: Architecture>(run: &mut TrainRun<A>) -> Result<()> {
    let Some(w) = run
        .spec()
        .warm_start
        .clone()
        .filter(|_| run.warm_start_pending())
    else {
        return Ok(());
    };
    let bar = ProgressBar::new(w.scenarios as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(format!("warm start: scenarios planned by {}", w.expert));
    let report = run.warm_start(&|p| match p {
        WarmProgress::Expert { done, .. } => bar.set_position(done as u64),
        WarmProgress::Epoch { done, total } => {
            if done == 0 {
                bar.set_length(total as u64);
                bar.set_message("warm start: behaviour-cloning epochs");
            }
            bar.set_position(done as u64);
        }
    })?;
    bar.finish_and_clear();
    if let Some(r) = report {
        eprintln!(
            "warm start: {} stops imitated (expert mean TTR {:.0} s), agreement {:.1} %, {:.0} s",
            r.demonstrations,
            r.expert_mean_ttr_s,
            100.0 * r.agreement,
            r.wall_time_s
        );
    }
    Ok(())
}

/// PPO to the run's total steps, with a progress bar of the mean reward of the last 500
/// episodes.
fn train_with_progress<A: Architecture>(run: &mut TrainRun<A>) -> Result<TrainOutcome> {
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
    Ok(outcome)
}
