//! `kessler reproduce`: the seed paper's study end to end (kessler-eval's [`reproduce`]), with
//! progress bars.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_eval::{DEFAULT_PLANNERS, PolicySource, Study, StudyProgress, reproduce};

use crate::catalog_source::{CatalogArgs, catalog_label, resolve_catalog};
use crate::cmd_evaluate::{evaluation_bar, show_progress};

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Output folder.
    #[arg(long, default_value = "reproduce")]
    pub out: PathBuf,
    /// Evaluation scenarios.
    #[arg(long, default_value_t = 100)]
    pub scenarios: usize,
    /// Objects per scenario (the shipped policy is for 10).
    #[arg(long, visible_alias = "size", default_value_t = 10)]
    pub objects: usize,
    /// Policy file for `ppo` [default: the shipped policy].
    #[arg(long, value_name = "FILE", conflicts_with = "train_steps")]
    pub policy: Option<PathBuf>,
    /// Train a policy here first, for this many steps, on the catalog's train split.
    #[arg(long)]
    pub train_steps: Option<u64>,
    /// Planners, comma-separated (options as NAME[key=value;…]).
    #[arg(long, default_value = DEFAULT_PLANNERS)]
    pub planners: String,
    /// Seed of the scenario draws.
    #[arg(long, default_value_t = 1)]
    pub scenario_seed: u64,
    /// Seed of the randomised planners and of training.
    #[arg(long, default_value_t = 0)]
    pub planner_seed: u64,
    /// Start over instead of resuming the run in --out.
    #[arg(long)]
    pub restart: bool,
    /// The campaign study instead (SPEC §10, docs/campaigns.md): --scenarios scenarios of
    /// --objects candidates (say 50), half from the real Iridium 33 and half from the Cosmos 2251
    /// debris file of 2021-10-02 (built in; --catalog FILE samples all from FILE), phasing
    /// model, the mission below; campaign planners [default greedy,beam,mcts,ga,local,ppo,ppo-search].
    #[arg(long)]
    pub campaign: bool,
    #[command(flatten)]
    pub mission: crate::mission_args::MissionArgs,
}

fn run_campaign(args: &ReproduceArgs) -> Result<()> {
    if args.train_steps.is_some() {
        anyhow::bail!(
            "--train-steps: a campaign policy is trained by `kessler train-campaign`; give it with --policy"
        );
    }
    let planners = if args.planners == DEFAULT_PLANNERS {
        kessler_eval::CAMPAIGN_PLANNERS.to_string()
    } else {
        args.planners.clone()
    };
    // Bad planner specs and a bad mission fail before any work.
    let mission = args.mission.mission_or_default()?;
    crate::planner_spec::build_list(&planners, args.policy.as_deref(), mission.objective)?;
    let catalogs = crate::catalog_source::campaign_catalogs(&args.catalog)?;
    let study = kessler_eval::CampaignStudy {
        out: args.out.clone(),
        scenarios: args.scenarios,
        objects: args.objects,
        scenario_seed: args.scenario_seed,
        planner_seed: args.planner_seed,
        planners,
        policy: args.policy.clone(),
        mission,
        restart: args.restart,
        command: std::iter::once("kessler".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
    };
    let bar = evaluation_bar();
    let done = kessler_eval::reproduce_campaign(&study, &catalogs, &|p| show_progress(&bar, p))?;
    bar.finish_with_message("done");
    eprintln!(
        "wrote {} results ({} runs without a plan) and summary.md to {}",
        done.rows.len(),
        done.failures.len(),
        args.out.display()
    );
    Ok(())
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    if args.campaign {
        return run_campaign(args);
    }
    if args.mission.any_given() {
        anyhow::bail!("--mission and its options apply to `reproduce --campaign` only");
    }
    // Bad planner specs fail before any work.
    crate::planner_spec::build_list(
        &args.planners,
        args.policy.as_deref(),
        kessler_planners::Objective::MinTime,
    )?;
    let catalog = resolve_catalog(&args.catalog)?;
    let study = Study {
        catalog_label: catalog_label(&args.catalog),
        out: args.out.clone(),
        scenarios: args.scenarios,
        objects: args.objects,
        scenario_seed: args.scenario_seed,
        planner_seed: args.planner_seed,
        planners: args.planners.clone(),
        policy: match (args.train_steps, &args.policy) {
            (Some(steps), _) => PolicySource::Train { steps },
            (None, Some(p)) => PolicySource::File(p.clone()),
            (None, None) => PolicySource::Shipped,
        },
        restart: args.restart,
        command: std::iter::once("kessler".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
    };
    let eval_bar = evaluation_bar();
    let train_bar = ProgressBar::hidden();
    train_bar.set_style(
        ProgressStyle::with_template("training {bar:32} {pos}/{len} steps, {per_sec}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let outcome = reproduce(&study, &catalog, &|p| match p {
        StudyProgress::Scenarios { count, sampled } => {
            let dir = args.out.join("scenarios");
            let line = if sampled {
                format!(
                    "sampled {count} evaluation scenarios into {}",
                    dir.display()
                )
            } else {
                format!(
                    "using the {count} scenarios sampled earlier in {}",
                    dir.display()
                )
            };
            // Not `println` on the bar: a hidden bar (no terminal) would swallow it.
            eval_bar.suspend(|| eprintln!("{line}"));
        }
        StudyProgress::Training { steps, total } => {
            if train_bar.is_hidden() {
                train_bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            }
            train_bar.set_length(total);
            train_bar.set_position(steps);
        }
        StudyProgress::Evaluation(e) => show_progress(&eval_bar, e),
    })?;
    train_bar.finish();
    eval_bar.finish_with_message("done");
    eprintln!(
        "wrote {} results ({} runs without a plan): {}, {}, {}",
        outcome.evaluation.rows.len(),
        outcome.evaluation.failures.len(),
        args.out.join(kessler_eval::RESULTS).display(),
        outcome.summary.display(),
        outcome.report.display()
    );
    Ok(())
}
