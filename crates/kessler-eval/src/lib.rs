//! Evaluation for kessler: planners over sets of scenarios and what is said about them.
//!
//! - [`evaluate()`]: every planner on every scenario, in parallel, journaled as it goes (an
//!   interrupted run resumes), progress through a callback; the execution-time rule
//!   ([`run_planner`]: a fresh oracle, legs included).
//! - [`stats`]: the seed's Table I/II moments, one-way ANOVA, paired t comparisons.
//! - [`summary`]: `summary.md` (tables, paired comparisons once per pair, optimality gaps,
//!   disturbed runs) and its figures; [`html`]: the self-contained `report.html`.
//! - [`plot`]: the figure frame and charts (box plots, distribution functions, the learning
//!   curve, one plan as a picture).
//! - [`reproduce()`]: the seed paper's whole study as one function.
//! - [`Shard`], [`merge_shards`]: one evaluation split over a cluster (`EvalOptions::shard`,
//!   from `--shard K/N` or a Slurm array / Kubernetes Indexed Job's environment,
//!   [`resolve_shard`]) and its parts merged into what one unsharded run writes.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use kessler_eval::{EvalOptions, evaluate, load_scenarios, summary};
//! let scenarios = load_scenarios("scenarios".as_ref())?;
//! let planners = kessler_learn::registry(None)
//!     .build_list("greedy,beam[width=16]", kessler_planners::Objective::MinTime)?;
//! let done = evaluate(&scenarios, &planners, "eval".as_ref(), &EvalOptions::default(), &|_| {})?;
//! let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
//! let table = summary::Table::new(&done.rows, &labels);
//! println!("{}", summary::summary_markdown(&table, "my evaluation", None));
//! # Ok(()) }
//! ```

pub mod campaign_eval;
mod campaign_plot;
mod error;
mod evaluate;
pub mod findings;
pub mod fleet_eval;
mod fleet_rows;
pub mod html;
mod merge;
pub mod plan_plot;
mod planes;
pub mod plot;
mod reproduce;
mod row_checks;
mod rows;
mod shard;
pub mod stats;
pub mod summary;

pub use campaign_eval::{
    CAMPAIGN_PLANNERS, CampaignStudy, campaign_catalogs, campaign_summary_markdown,
    reproduce_campaign,
};
pub use error::{EvalError, Result};
pub use evaluate::{
    DISTURBED_SUFFIX, EvalOptions, Evaluation, FAILURE_JOURNAL, FAILURES, FINGERPRINT, JOURNAL,
    MAX_DISTURB_MEAN_S, NamedScenario, Progress, RESULTS, SHARD, disturbance, evaluate,
    fingerprint, load_scenarios, one_objective, place_scenarios, run_disturbed, run_planner,
    scenario_files, write_scenarios,
};
pub use merge::{MergeOptions, Merged, merge_shards};
pub use reproduce::{
    DEFAULT_PLANNERS, PolicySource, SEED_NUMBERS, Study, StudyOutcome, StudyProgress,
    eval_scenarios, reproduce, seed_comparison, training_dir,
};
pub use rows::{FailureRow, ResultRow};
pub use shard::{Shard, ShardChoice, resolve_shard, shard_from_env};
