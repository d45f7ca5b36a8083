//! The seed paper's study end to end, as a library function: object split, evaluation
//! scenarios, the PPO policy (shipped, given, or trained here), every planner, the seed's tables
//! beside ours, statistics, optimality gaps, figures and a self-contained `report.html`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use kessler_orbits::Catalog;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, SplitName, sample_scenarios, split_objects};

use crate::error::{EvalError, Result};
use crate::evaluate::{
    EvalOptions, Evaluation, Progress, evaluate, load_scenarios, place_scenarios, remove_dir,
};
use crate::html::write_html;
use crate::plot::{LEARNING_CURVE, learning_curve};
use crate::summary::{ReportOptions, Table, write_report};
use kessler_learn::{TrainRun, TrainSpec};

/// The planners of the study. `exact` gets a per-scenario time limit so that the whole run
/// stays within minutes; it reports whether it proved its tour optimal.
pub const DEFAULT_PLANNERS: &str =
    "greedy,ga,ppo,ppo-search,ppo[policy=seed-mlp],beam,exact[time_limit_s=1],local";

/// The seed paper's Tables I and II (its own data, Python on an M1): planner, mean TTR [s],
/// mean execution time [s].
pub const SEED_NUMBERS: [(&str, f64, f64); 3] = [
    ("ppo", 49_186.0, 0.135),
    ("ga", 55_239.0, 546.6),
    ("greedy", 56_971.0, 0.326),
];

/// Where the `ppo` planners' policy comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum PolicySource {
    /// The policy shipped with kessler.
    Shipped,
    /// A policy file.
    File(PathBuf),
    /// Trained here first (in `OUT/training`, resumable) for this many steps on the catalog's
    /// train split, with the seed's hyper-parameters.
    Train { steps: u64 },
}

/// What the study runs on.
#[derive(Debug, Clone)]
pub struct Study {
    /// Names the catalogue in the summary (a file path, or the built-in data's description).
    pub catalog_label: String,
    pub out: PathBuf,
    /// Evaluation scenarios.
    pub scenarios: usize,
    /// Objects per scenario.
    pub objects: usize,
    /// Seed of the scenario draws.
    pub scenario_seed: u64,
    /// Seed of the randomised planners and of training.
    pub planner_seed: u64,
    /// Planner specs, comma-separated.
    pub planners: String,
    pub policy: PolicySource,
    /// Start over instead of resuming the run in `out`.
    pub restart: bool,
    /// The command line, quoted in the summary.
    pub command: String,
}

impl Study {
    /// The seed's study with its defaults, into `out`.
    pub fn new(catalog_label: impl Into<String>, out: impl Into<PathBuf>) -> Self {
        Self {
            catalog_label: catalog_label.into(),
            out: out.into(),
            scenarios: 100,
            objects: 10,
            scenario_seed: 1,
            planner_seed: 0,
            planners: DEFAULT_PLANNERS.into(),
            policy: PolicySource::Shipped,
            restart: false,
            command: String::new(),
        }
    }
}

/// What the study reports while it runs.
#[derive(Debug, Clone, Copy)]
pub enum StudyProgress<'a> {
    /// Scenarios sampled (`false`: found from an earlier run and reused).
    Scenarios {
        count: usize,
        sampled: bool,
    },
    /// One training update done: steps so far of the total.
    Training {
        steps: u64,
        total: u64,
    },
    Evaluation(Progress<'a>),
}

/// The finished study: its results and where the report is.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    pub evaluation: Evaluation,
    pub summary: PathBuf,
    pub report: PathBuf,
}

/// Evaluation scenarios of the reference split (70/15/15, split seed 2024) under the paper
/// model: `count` of `objects` objects from scenario seed `seed`.
pub fn eval_scenarios(
    catalog: &Catalog,
    count: usize,
    objects: usize,
    seed: u64,
) -> Result<Vec<kessler_planners::scenario::Scenario>> {
    let split = split_objects(catalog, DEFAULT_SPLIT_SEED);
    sample_scenarios(
        catalog,
        split.get(SplitName::Eval),
        count,
        objects,
        &ModelSpec::default(),
        seed,
    )
    .map_err(|e| EvalError::Invalid(e.to_string()))
}

/// Runs (or resumes) the study on `catalog`.
pub fn reproduce(
    study: &Study,
    catalog: &Catalog,
    progress: &(dyn Fn(StudyProgress<'_>) + Sync),
) -> Result<StudyOutcome> {
    if study.scenarios == 0 {
        return Err(EvalError::Invalid("at least one scenario is needed".into()));
    }
    let out = &study.out;
    let scenario_dir = out.join("scenarios");
    let sampled = eval_scenarios(catalog, study.scenarios, study.objects, study.scenario_seed)?;
    let sample = place_scenarios(&scenario_dir, &sampled, study.restart)?;
    let scenarios = load_scenarios(&scenario_dir)?;
    progress(StudyProgress::Scenarios {
        count: scenarios.len(),
        sampled: sample,
    });

    let (policy_path, policy_name, curve) = study_policy(study, catalog, progress)?;
    let registry = kessler_learn::registry(policy_path.as_deref());
    let planners = registry.build_list(&study.planners, kessler_planners::Objective::MinTime)?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    let evaluation = evaluate(
        &scenarios,
        &planners,
        out,
        &EvalOptions {
            seed: study.planner_seed,
            restart: study.restart,
            sequential: false,
            disturb: None,
            provenance: study_provenance(study, catalog, &policy_name),
            shard: None,
        },
        &|p| progress(StudyProgress::Evaluation(p)),
    )?;

    let table = Table::new(&evaluation.rows, &labels);
    let description = format!(
        "Catalogue: {}. {} evaluation scenarios of {} objects from the evaluation split (70/15/15, split seed {DEFAULT_SPLIT_SEED}), scenario seed {}, paper transfer model. PPO policy: {policy_name}. Command: `{}`.",
        study.catalog_label, study.scenarios, study.objects, study.scenario_seed, study.command
    );
    let mut md = write_report(
        &evaluation.rows,
        &evaluation.failures,
        &labels,
        out,
        &ReportOptions {
            title: "kessler reproduce: the seed paper's experiment",
            description: Some(&description),
            seed_reference: Some(&seed_comparison(&table)),
            disturb_mean_s: None,
            gaps: true,
        },
    )?;
    if let Some(curve) = curve.filter(|c| c.exists()) {
        std::fs::copy(&curve, out.join("learning_curve.png"))
            .map_err(|e| EvalError::Invalid(format!("cannot copy {}: {e}", curve.display())))?;
        md += "\n## Training\n\n![Learning curve](learning_curve.png)\n";
        kessler_io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
    }
    let view = crate::summary::write_view_section(&evaluation.rows, &labels, &scenarios, out)?;
    if !view.is_empty() {
        md = crate::summary::with_view_near_the_top(&md, &view);
        kessler_io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
    }
    write_html(out, &md)?;
    Ok(StudyOutcome {
        evaluation,
        summary: out.join("summary.md"),
        report: out.join("report.html"),
    })
}

/// The study's policy: its file (none: the shipped one), how the summary names it, and the
/// learning curve of one trained here.
fn study_policy(
    study: &Study,
    catalog: &Catalog,
    progress: &(dyn Fn(StudyProgress<'_>) + Sync),
) -> Result<(Option<PathBuf>, String, Option<PathBuf>)> {
    Ok(match &study.policy {
        PolicySource::Shipped => (
            None,
            "`ppo` is the learned fast mode and `ppo-search` the learned guided search (the shipped leg-time guide steering a search, docs/guided-search.md); `ppo[policy=seed-mlp]` is the shipped seed-faithful MLP (docs/ppo.md)".to_string(),
            None,
        ),
        PolicySource::File(p) => (Some(p.clone()), p.display().to_string(), None),
        PolicySource::Train { steps } => {
            let (policy, curve) = train_policy(study, catalog, *steps, progress)?;
            (
                Some(policy),
                format!("trained here for {steps} steps"),
                Some(curve),
            )
        }
    })
}

/// The inputs besides the scenarios that the study's results depend on: the catalogue and
/// the policy.
fn study_provenance(
    study: &Study,
    catalog: &Catalog,
    policy_name: &str,
) -> Vec<(String, serde_json::Value)> {
    vec![
        (
            "catalog".into(),
            serde_json::json!({
                "label": study.catalog_label,
                "sha256": catalog.content_digest(),
            }),
        ),
        ("policy".into(), serde_json::json!(policy_name)),
    ]
}

/// Trains (or resumes, or reuses) the study's policy in `OUT/training`; returns the policy
/// file and the learning-curve figure.
fn train_policy(
    study: &Study,
    catalog: &Catalog,
    steps: u64,
    progress: &(dyn Fn(StudyProgress<'_>) + Sync),
) -> Result<(PathBuf, PathBuf)> {
    let dir = training_dir(&study.out);
    if study.restart {
        remove_dir(&dir)?;
    }
    let policy = dir.join(kessler_learn::run::POLICY);
    let curve = dir.join(LEARNING_CURVE);
    if policy.exists() {
        // Trained by an earlier, finished run of the study.
        return Ok((policy, curve));
    }
    // The seed's run (its hyper-parameters), for this study's scenario size and seed.
    let mut spec = TrainSpec::new(study.catalog_label.clone(), study.objects);
    spec.config.total_steps = steps;
    spec.config.seed = study.planner_seed;
    let mut run = TrainRun::open(&dir, spec, catalog, true)?;
    let outcome = run.train(&mut |p| {
        progress(StudyProgress::Training {
            steps: p.update.global_step,
            total: p.total_steps,
        })
    })?;
    learning_curve(&curve, &kessler_learn::run::read_episodes(&dir)?)?;
    Ok((outcome.policy, curve))
}

/// The seed's Table I/II numbers beside ours.
pub fn seed_comparison(table: &Table) -> String {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mut s = String::from(
        "### Beside the seed paper (its own data — 2023 objects, Python on an M1)\n\n\
         | planner | seed mean TTR [s] | kessler mean TTR [s] | seed mean execution [s] | kessler mean execution [s] |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for p in &table.planners {
        let base = p.split('[').next().unwrap_or(p);
        let seed = SEED_NUMBERS.iter().find(|(n, _, _)| *n == base);
        let _ = writeln!(
            s,
            "| {p} | {} | {:.0} | {} | {:.4} |",
            seed.map_or("—".into(), |x| format!("{:.0}", x.1)),
            mean(&table.ttr[p]),
            seed.map_or("—".into(), |x| format!("{}", x.2)),
            mean(&table.exec[p]),
        );
    }
    s += "\nThe seed's TTRs come from other objects and epochs, so compare planners within a \
          column; the seed claims PPO −13.7 % vs greedy and −11.0 % vs GA.\n";
    s
}

/// The folder of a study's training run.
pub fn training_dir(out: &Path) -> PathBuf {
    out.join("training")
}
