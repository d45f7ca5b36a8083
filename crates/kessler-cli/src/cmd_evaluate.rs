//! `kessler evaluate`: every planner on every scenario of a directory (kessler-eval's
//! journaled, resumable, parallel evaluation), with a progress bar, then `summary.md` and its
//! figures. With `--shard K/N` (or a Slurm array's / Kubernetes Indexed Job's environment) only
//! a deterministic 1/N of the scenario × planner grid, and no report: `kessler merge` writes it.

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_eval::summary::write_evaluation_report;
use kessler_eval::{
    EvalOptions, Progress, eval_scenarios, evaluate, load_scenarios, place_scenarios, resolve_shard,
};
use kessler_planners::Objective;

use crate::catalog_source::{catalog_label, resolve_catalog};

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    /// Directory of scenario files (*.json). Without it, `--count` evaluation scenarios of
    /// `--objects` objects are sampled from `--catalog` (or the built-in cloud) into OUT/scenarios.
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
    #[command(flatten)]
    pub catalog: crate::catalog_source::CatalogArgs,
    /// Scenarios to sample when no --scenarios directory is given.
    #[arg(long, default_value_t = 100)]
    pub count: usize,
    /// Objects per sampled scenario.
    #[arg(long, visible_alias = "size", default_value_t = 10)]
    pub objects: usize,
    /// Planners, comma-separated, or `all`.
    #[arg(long, default_value = "greedy,ga")]
    pub planners: String,
    /// Output directory: results.csv, failures.csv, summary.md, PNG figures.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the randomised planners (the same for every scenario).
    #[arg(long, default_value_t = 0)]
    pub planner_seed: u64,
    /// Seed of the scenario draws when no --scenarios directory is given.
    #[arg(long, default_value_t = 1)]
    pub scenario_seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Ignore results journaled by an earlier, interrupted run and start afresh.
    #[arg(long)]
    pub restart: bool,
    /// Run scenarios one after another instead of in parallel: execution times then measure
    /// one planner with the whole machine (planners still use every core inside).
    #[arg(long)]
    pub sequential: bool,
    /// Also fly every scenario with an extra, random service time at each object
    /// (exponential with this mean, s; the same draws for every planner): online planners
    /// (greedy, beam, ppo) re-plan after each rendezvous, the others fly their plan as made.
    #[arg(long, value_name = "MEAN_S")]
    pub disturb: Option<f64>,
    /// Policy file of the `ppo` planner [default: the shipped policy]; `ppo[policy=FILE]` sets
    /// it for one planner.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Run only shard K of N (K from 0) of the scenario × planner grid into --out, to be joined
    /// by `kessler merge`. Default: from SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN and
    /// SLURM_ARRAY_TASK_COUNT, or JOB_COMPLETION_INDEX and JOB_COMPLETION_COUNT, when set
    /// (docs/cluster.md).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Evaluate the whole grid even where the environment names a shard.
    #[arg(long, conflicts_with = "shard")]
    pub no_shard: bool,
}

/// A progress bar fed by an evaluation's progress callback.
pub fn evaluation_bar() -> ProgressBar {
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Moves `bar` for one progress event.
pub fn show_progress(bar: &ProgressBar, p: Progress<'_>) {
    match p {
        Progress::Start { to_do, resumed } => {
            if resumed > 0 {
                // Not `bar.println`: a hidden bar (no terminal) would swallow it.
                bar.suspend(|| {
                    eprintln!(
                        "resuming: {resumed} of {} runs already done",
                        resumed + to_do
                    )
                });
            }
            bar.set_length(to_do as u64);
        }
        Progress::Done { scenario, planner } => {
            bar.set_message(format!("{scenario} {planner}"));
            bar.inc(1);
        }
    }
}

/// One note for the scenario files of an older format (migrated on read).
fn note_migrated(scenarios: &[kessler_eval::NamedScenario]) {
    let old: Vec<u32> = scenarios
        .iter()
        .filter_map(|s| s.scenario.migrated_from())
        .collect();
    if let Some(&v) = old.first() {
        let what = format!("{} of {} scenario files", old.len(), scenarios.len());
        eprintln!("{}", crate::cmd_plan::migration_note(&what, v));
    }
}

/// The folder of the scenarios to evaluate: `--scenarios`, or the evaluation scenarios sampled
/// into `OUT/scenarios` (then the catalogue goes into `provenance`).
fn scenario_dir(
    args: &EvaluateArgs,
    provenance: &mut Vec<(String, serde_json::Value)>,
) -> Result<PathBuf> {
    let dir = match &args.scenarios {
        Some(d) => {
            // The scenarios are an input: the run's files never go into their folder (a later
            // `merge --force` of that folder would delete them).
            if let (Ok(a), Ok(b)) = (d.canonicalize(), args.out.canonicalize()) {
                if a == b {
                    anyhow::bail!(
                        "--out {} is the --scenarios folder: an input folder is never written \
                         into; choose another --out",
                        args.out.display()
                    );
                }
                // Inside the output only as its own `scenarios/`, which an evaluation keeps.
                if a.starts_with(&b) && a != b.join("scenarios") {
                    anyhow::bail!(
                        "--scenarios {} is inside --out {}: a later `merge --force` of that \
                         folder would delete it; choose another --out",
                        d.display(),
                        args.out.display()
                    );
                }
            }
            d.clone()
        }
        None => {
            if args.count == 0 {
                anyhow::bail!("--count must be at least 1 (0 scenarios would evaluate nothing)");
            }
            // Sampled afresh every time (it is cheap and deterministic), so that a changed
            // option is noticed instead of an earlier run's scenarios being reused.
            let dir = args.out.join("scenarios");
            let catalog = resolve_catalog(&args.catalog)?;
            let scenarios = eval_scenarios(&catalog, args.count, args.objects, args.scenario_seed)?;
            if place_scenarios(&dir, &scenarios, args.restart)? {
                eprintln!(
                    "sampled {} evaluation scenarios of {} objects into {}",
                    scenarios.len(),
                    args.objects,
                    dir.display()
                );
            } else {
                eprintln!("using the scenarios sampled earlier in {}", dir.display());
            }
            provenance.push((
                "catalog".to_string(),
                serde_json::json!({
                    "label": catalog_label(&args.catalog),
                    "sha256": catalog.content_digest(),
                }),
            ));
            dir
        }
    };
    Ok(dir)
}

pub fn run(args: &EvaluateArgs) -> Result<()> {
    let disturb = args
        .disturb
        .map(|d| kessler_eval::disturbance(d).map_err(|e| anyhow!("--disturb {e}")))
        .transpose()?;
    if args.jobs == Some(0) {
        bail!("--jobs must be at least 1");
    }
    let objective = scenarios_objective(args)?;
    // A bad shard or bad planner specs fail before any work.
    let shard = if args.no_shard {
        None
    } else {
        resolve_shard(args.shard.as_deref(), |name| {
            std::env::var_os(name).map(|v| v.to_string_lossy().into_owned())
        })?
    };
    let planners =
        crate::planner_spec::build_list(&args.planners, args.policy.as_deref(), objective)?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    let mut provenance = Vec::new();
    let scenario_dir = scenario_dir(args, &mut provenance)?;
    let scenarios = load_scenarios(&scenario_dir)?;
    if let Some(c) = &shard {
        let cells = scenarios.len() * planners.len();
        eprintln!(
            "shard {} (from {}): {} of the {cells} runs ({} scenarios × {} planners)",
            c.shard,
            c.source,
            c.shard.size(cells),
            scenarios.len(),
            planners.len()
        );
    }
    let work = || -> Result<()> {
        let bar = evaluation_bar();
        let done = evaluate(
            &scenarios,
            &planners,
            &args.out,
            &EvalOptions {
                seed: args.planner_seed,
                restart: args.restart,
                sequential: args.sequential,
                disturb,
                provenance: provenance.clone(),
                shard: shard.as_ref().map(|c| c.shard),
            },
            &|p| show_progress(&bar, p),
        )?;
        bar.finish_with_message("done");
        match &shard {
            // A shard's part of the grid has few complete scenarios: its tables would mislead.
            Some(c) => eprintln!(
                "shard {}: no summary.md for a part of the grid; `kessler merge` of all {} \
                 shard folders writes the run's",
                c.shard, c.shard.count
            ),
            None => {
                write_evaluation_report(&done, &labels, &args.out, args.disturb, Some(&scenarios))?;
            }
        }
        eprintln!(
            "wrote {} results ({} runs without a plan) to {}",
            done.rows.len(),
            done.failures.len(),
            args.out.display()
        );
        Ok(())
    };
    with_jobs(args.jobs, work)
}

/// The objective the planners are built for: that of the given scenarios (one for all of
/// them), else a tour's (sampled scenarios are tours). Campaigns refuse `--disturb`.
fn scenarios_objective(args: &EvaluateArgs) -> Result<Objective> {
    let mut objective = Objective::MinTime;
    if let Some(dir) = &args.scenarios {
        let scenarios = load_scenarios(dir)?;
        note_migrated(&scenarios);
        objective = kessler_eval::one_objective(&scenarios)?;
        if !objective.visits_all() && args.disturb.is_some() {
            bail!(
                "--disturb applies to tours (every object visited, re-planned online); these \
                 scenarios are campaigns (objective {objective})"
            );
        }
    }
    Ok(objective)
}

/// Runs `work` on `jobs` worker threads (default: the global pool, all cores).
fn with_jobs(jobs: Option<usize>, work: impl FnOnce() -> Result<()> + Send) -> Result<()> {
    match jobs {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("cannot start worker threads")?
            .install(work),
        None => work(),
    }
}
