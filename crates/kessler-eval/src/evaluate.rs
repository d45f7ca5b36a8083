//! Every planner on every scenario, in parallel across scenarios. Finished (scenario, planner)
//! results are appended to a journal as they complete, so an interrupted run resumes where it
//! stopped; progress is reported through a callback.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use kessler_io::{CsvJournal, Fingerprint, digest_hex, to_csv, write_atomic};
use kessler_planners::disturb::{Disturbance, DisturbedRun, fly_disturbed};
use kessler_planners::scenario::{AnyScenario, ProblemSource, Scenario};
use kessler_planners::{NamedPlanner, Plan, PlanError, Planner};
use rayon::prelude::*;

use kessler_planfile::Timing;

use crate::error::{EvalError, Result};
use crate::rows::{FailureRow, ResultRow};
use crate::shard::Shard;

/// The journal of finished results in an evaluation folder.
pub const JOURNAL: &str = "results.partial.csv";
/// The journal of runs without a plan.
pub const FAILURE_JOURNAL: &str = "failures.partial.csv";
/// The results, written when the evaluation ends.
pub const RESULTS: &str = "results.csv";
pub const FAILURES: &str = "failures.csv";

/// A scenario and the name its results are reported under (its file stem).
#[derive(Debug, Clone)]
pub struct NamedScenario {
    pub name: String,
    /// A tour's or campaign's scenario, or a fleet's.
    pub scenario: AnyScenario,
}

/// Appended to a planner's label in failures.csv when its plan could not be flown under the
/// disturbance (the plan itself is in results.csv, without `disturbed_ttr_s`).
pub const DISTURBED_SUFFIX: &str = " (disturbed)";

/// Longest mean extra service time of `--disturb`, s (one day: beyond it the tour outlasts
/// the elements' validity).
pub const MAX_DISTURB_MEAN_S: f64 = 86_400.0;

/// `mean_s` as the disturbance of an evaluation: a mean time in (0, [`MAX_DISTURB_MEAN_S`]]
/// s; the message reads after the option's name.
pub fn disturbance(mean_s: f64) -> Result<Disturbance, String> {
    if mean_s.is_finite() && mean_s > 0.0 && mean_s <= MAX_DISTURB_MEAN_S {
        Ok(Disturbance { mean_s })
    } else {
        Err(format!(
            "must be a mean time in (0, {MAX_DISTURB_MEAN_S}] s, got {mean_s}"
        ))
    }
}

/// The planner label of a failures.csv row, without [`DISTURBED_SUFFIX`].
pub(crate) fn undisturbed(label: &str) -> &str {
    label.strip_suffix(DISTURBED_SUFFIX).unwrap_or(label)
}

/// The fingerprint of the run whose results the journals hold.
pub const FINGERPRINT: &str = "fingerprint.json";
/// The fingerprint entry of a shard's run: `"K/N"` ([`Shard`]'s display).
pub const SHARD: &str = "shard";
/// The fingerprint entry of the planners' labels, in the run's order.
pub(crate) const PLANNER_LABELS: &str = "planner_labels";

/// How an evaluation runs.
#[derive(Debug, Clone, Default)]
pub struct EvalOptions {
    /// Seed of the randomised planners (the same for every scenario).
    pub seed: u64,
    /// Discard the journal of an earlier run.
    pub restart: bool,
    /// One scenario at a time (fair timings: each planner has the whole machine).
    pub sequential: bool,
    /// Also fly every scenario with random extra service times.
    pub disturb: Option<Disturbance>,
    /// Other inputs the results depend on, for the run's fingerprint (e.g. the catalogue the
    /// scenarios were sampled from, and how).
    pub provenance: Vec<(String, serde_json::Value)>,
    /// Run only this shard's part of the scenario × planner grid ([`Shard::cell`]); its
    /// fingerprint records the shard, and [`crate::merge_shards`] joins the parts.
    pub shard: Option<Shard>,
}

/// What the progress callback hears.
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a> {
    /// Before any work: runs to do now, and runs found finished in the journal.
    Start { to_do: usize, resumed: usize },
    /// One (scenario, planner) run finished.
    Done { scenario: &'a str, planner: &'a str },
}

/// The finished evaluation, in (scenario, planner order) order.
#[derive(Debug, Clone, Default)]
pub struct Evaluation {
    pub rows: Vec<ResultRow>,
    pub failures: Vec<FailureRow>,
}

/// Scenario files (`*.json`) of a directory, sorted by name.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        EvalError::Invalid(format!(
            "cannot read scenario directory {}: {e}",
            dir.display()
        ))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(EvalError::Invalid(format!(
            "no scenario files (*.json) in {}",
            dir.display()
        )));
    }
    Ok(files)
}

/// Every scenario of a directory, named by file stem. A bad file stops here, before any work.
pub fn load_scenarios(dir: &Path) -> Result<Vec<NamedScenario>> {
    // An evaluation's own folder is a common mistake for its scenarios' folder.
    if dir.join(FINGERPRINT).exists() && (dir.join(RESULTS).exists() || dir.join(JOURNAL).exists())
    {
        let sub = dir.join("scenarios");
        let hint = if sub.is_dir() {
            format!(": its scenarios are in {}", sub.display())
        } else {
            String::new()
        };
        return Err(EvalError::Invalid(format!(
            "{} holds the outputs of an evaluation ({FINGERPRINT}, {RESULTS}), not scenario \
             files{hint}",
            dir.display()
        )));
    }
    scenario_files(dir)?
        .iter()
        .map(|f| {
            let scenario = AnyScenario::load(f)?;
            let name = f
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            Ok(NamedScenario { name, scenario })
        })
        .collect()
}

/// Writes scenarios as `scenario-000.json`, `scenario-001.json`, … into `dir`.
pub fn write_scenarios(dir: &Path, scenarios: &[Scenario]) -> Result<()> {
    for (k, s) in scenarios.iter().enumerate() {
        write_atomic(
            &dir.join(format!("scenario-{k:03}.json")),
            s.to_json().as_bytes(),
        )?;
    }
    Ok(())
}

/// Puts freshly sampled `scenarios` in `dir` for a run to read. An existing `dir` is kept
/// when it holds exactly these scenarios; when it holds others (sampled with other options),
/// it is an error unless `restart`, which replaces it. Returns whether files were written.
pub fn place_scenarios(dir: &Path, scenarios: &[Scenario], restart: bool) -> Result<bool> {
    if dir.exists() {
        let old = load_scenarios(dir);
        let change = match &old {
            Err(e) => Some(format!("its files do not read as scenarios: {e}")),
            Ok(old) => scenario_change(old, scenarios),
        };
        let Some(change) = change else {
            return Ok(false);
        };
        if !restart {
            return Err(EvalError::Invalid(format!(
                "{} holds other scenarios than these options sample ({change}); give --restart \
                 to replace them, or another output folder",
                dir.display()
            )));
        }
        remove_dir(dir)?;
    }
    write_scenarios(dir, scenarios)?;
    Ok(true)
}

/// What differs between the scenarios in a folder and those sampled now (`None`: nothing),
/// named as the options that decide it: count, size, objects (catalogue, split or seed), t0,
/// transfer model, mission.
fn scenario_change(old: &[NamedScenario], new: &[Scenario]) -> Option<String> {
    if old.len() != new.len() {
        return Some(format!("count: was {}, now {}", old.len(), new.len()));
    }
    for (a, b) in old.iter().map(|o| &o.scenario).zip(new) {
        if a.to_json() == b.to_json() {
            continue;
        }
        let Some(a) = a.as_legs() else {
            return Some("a fleet scenario where a tour's or campaign's is sampled".into());
        };
        let (na, nb) = (a.objects().len(), b.objects().len());
        let norads = |s: &Scenario| s.objects().iter().map(|o| o.norad).collect::<Vec<_>>();
        let change = if na != nb {
            format!("objects per scenario: was {na}, now {nb}")
        } else if norads(a) != norads(b) {
            "the objects drawn (another catalogue, split or seed)".to_string()
        } else if a.t0() != b.t0() {
            "t0 (another catalogue epoch)".to_string()
        } else if a.model().to_json_value() != b.model().to_json_value() {
            format!(
                "transfer model: was {}, now {}",
                a.model().name(),
                b.model().name()
            )
        } else if a.mission() != b.mission() {
            "the mission (objective, budget, horizon, service time or depot)".to_string()
        } else {
            "the scenario files' contents".to_string()
        };
        return Some(change);
    }
    None
}

/// Runs one planner on a fresh oracle (so no planner profits from another's cached legs) and
/// times it.
pub fn run_planner<S: ProblemSource + ?Sized>(
    scenario: &S,
    planner: &dyn Planner,
    seed: u64,
) -> Result<(Plan, Timing), PlanError> {
    let start = Instant::now();
    let problem = scenario.problem().map_err(|e| PlanError::Other {
        planner: planner.name(),
        message: e.to_string(),
    })?;
    kessler_planners::check_supports(planner, &problem)?;
    let oracle_s = start.elapsed().as_secs_f64();
    let plan = planner.plan(&problem, seed)?;
    Ok((
        plan,
        Timing {
            exec_s: start.elapsed().as_secs_f64(),
            oracle_s,
        },
    ))
}

/// One planner on one scenario under disturbances (scenario index `i` keys the draws, so
/// every planner meets the same delays).
pub fn run_disturbed<S: ProblemSource + ?Sized>(
    scenario: &S,
    planner: &dyn Planner,
    seed: u64,
    disturb: Disturbance,
    i: usize,
) -> Result<DisturbedRun, PlanError> {
    let problem = scenario.problem().map_err(|e| PlanError::Other {
        planner: planner.name(),
        message: e.to_string(),
    })?;
    fly_disturbed(planner, &problem, seed, &|j| {
        disturb.draw_s(seed, i as u64, j)
    })
}

/// The row of a finished plan.
fn result_row(
    named: &NamedScenario,
    label: &str,
    plan: &Plan,
    timing: Timing,
    disturbed: Option<&DisturbedRun>,
) -> ResultRow {
    let objective = named.scenario.objective();
    let metrics = objective.metrics();
    let (frame, sequence) = match &named.scenario {
        AnyScenario::Legs(s) => {
            let frame = kessler_planfile::PlanFrame::of_scenario(s);
            let ids = kessler_planfile::stop_ids(&frame, &plan.stops);
            (
                frame,
                ids.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" "),
            )
        }
        AnyScenario::Fleet(f) => {
            let frame = kessler_planfile::PlanFrame::of_fleet(f);
            let sequence = crate::fleet_rows::fleet_sequence(&frame.norads, &plan.stops);
            (frame, sequence)
        }
    };
    ResultRow {
        scenario: named.name.clone(),
        planner: label.to_string(),
        ttr_s: metrics.ttr.then_some(plan.ttr_s()),
        total_dv_km_s: plan.dv_km_s,
        exec_s: timing.exec_s,
        // The stops as flown: a depot stop is part of what flies (a fleet's with its epochs).
        sequence,
        disturbed_ttr_s: disturbed.map(|r| r.ttr_s),
        replanned: disturbed.map(|r| r.online),
        proven: plan.proven_optimal,
        oracle_s: Some(timing.oracle_s),
        objective: Some(objective.name().to_string()),
        visits: Some(plan.visits),
        candidates: Some(frame.norads.len()),
        weight: metrics.weight.then_some(plan.weight),
        end_s: Some(plan.end_s),
        refuels: metrics.weight.then_some(plan.refuels),
        stopped_by: plan.stats.stopped_by.map(|l| l.name().to_string()),
        cost_meur: plan.cost_meur,
        missions: plan.missions.as_ref().map(Vec::len),
    }
}

/// A journaled row: which (scenario, planner) run it is.
pub(crate) trait RunRow: serde::Serialize + serde::de::DeserializeOwned {
    fn run(&self) -> (&str, &str);
}

impl RunRow for ResultRow {
    fn run(&self) -> (&str, &str) {
        (&self.scenario, &self.planner)
    }
}

impl RunRow for FailureRow {
    fn run(&self) -> (&str, &str) {
        (&self.scenario, &self.planner)
    }
}

/// Journals of an evaluation folder (results of type `R`, journaled in `journal` and written
/// finally to `table`; failures beside them), and the runs they already hold.
pub(crate) struct Journals<R = ResultRow> {
    pub(crate) results: CsvJournal<R>,
    pub(crate) failures: CsvJournal<FailureRow>,
    pub(crate) rows: Vec<R>,
    pub(crate) failed: Vec<FailureRow>,
}

impl Journals<ResultRow> {
    fn open(out: &Path, restart: bool, fingerprint: &Fingerprint) -> Result<Self> {
        Self::open_files(out, (JOURNAL, RESULTS), restart, fingerprint)
    }
}

impl<R: RunRow> Journals<R> {
    /// Opens (or, with `restart`, starts afresh: the final tables removed too) the journals
    /// of `out`, after checking the run's fingerprint against the one stored there.
    pub(crate) fn open_files(
        out: &Path,
        (journal, table): (&str, &str),
        restart: bool,
        fingerprint: &Fingerprint,
    ) -> Result<Self> {
        let (results, failures) = (out.join(journal), out.join(FAILURE_JOURNAL));
        let has_results = [&results, &failures, &out.join(table), &out.join(FAILURES)]
            .iter()
            .any(|p| p.exists());
        fingerprint.check_or_store(&out.join(FINGERPRINT), has_results, restart)?;
        if restart {
            for old in [table, FAILURES] {
                remove_file(&out.join(old))?;
            }
            return Ok(Self {
                results: CsvJournal::create(&results)?,
                failures: CsvJournal::create(&failures)?,
                rows: Vec::new(),
                failed: Vec::new(),
            });
        }
        let (results, rows) = CsvJournal::open(&results)?;
        let (failures, failed) = CsvJournal::open(&failures)?;
        Ok(Self {
            results,
            failures,
            rows,
            failed,
        })
    }
}

impl Journals<ResultRow> {
    /// Every journaled row must belong to this run and hold a complete, finite result: an
    /// edited or foreign journal is an error, never copied into the results.
    fn validate(
        &self,
        scenarios: &[NamedScenario],
        planners: &[NamedPlanner],
        shard: Option<Shard>,
        disturbed: bool,
    ) -> Result<()> {
        let bad = |path: &Path, i: usize, message: String| {
            EvalError::Io(kessler_io::IoError::BadRow {
                path: path.display().to_string(),
                // Row i is on line i + 2, after the header.
                line: i as u64 + 2,
                message,
            })
        };
        let scenario = |name: &str| scenarios.iter().position(|s| s.name == name);
        let planner = |label: &str| {
            let label = undisturbed(label);
            planners.iter().position(|p| p.label == label)
        };
        // A row of another shard's cell (the fingerprint names the shard, so only an edited
        // journal has one).
        let foreign = |i: usize, j: usize| {
            shard
                .filter(|k| !k.contains(Shard::cell(i, j, scenarios.len())))
                .map(|k| format!("this cell is not in shard {k}"))
        };
        let mut seen = HashSet::new();
        let mut reflights = crate::row_checks::Reflights::default();
        for (i, r) in self.rows.iter().enumerate() {
            let path = self.results.path();
            let Some(si) = scenario(&r.scenario) else {
                return Err(bad(path, i, format!("unknown scenario {:?}", r.scenario)));
            };
            let Some(pj) = planner(&r.planner) else {
                return Err(bad(path, i, format!("unknown planner {:?}", r.planner)));
            };
            if let Some(m) = foreign(si, pj) {
                return Err(bad(path, i, m));
            }
            if !seen.insert((&r.scenario, &r.planner)) {
                return Err(bad(
                    path,
                    i,
                    format!("{} / {} appears twice", r.scenario, r.planner),
                ));
            }
            crate::row_checks::check_row(r, &scenarios[si].scenario)
                .map_err(|m| bad(path, i, m))?;
            if let Some(m) =
                crate::row_checks::claims_error(r, planners[pj].planner.as_ref(), disturbed)
            {
                return Err(bad(path, i, m));
            }
            // Re-flown: a row reused on resume is the flight of its sequence, whatever was
            // edited.
            reflights
                .check(r, si, &scenarios[si].scenario)
                .map_err(|m| bad(path, i, m))?;
        }
        if let Some((i, m)) = crate::row_checks::beaten_proof(&self.rows, |name| {
            scenario(name).map(|si| scenarios[si].scenario.objective())
        }) {
            return Err(bad(self.results.path(), i, m));
        }
        for (i, r) in self.failed.iter().enumerate() {
            let path = self.failures.path();
            let Some(si) = scenario(&r.scenario) else {
                return Err(bad(path, i, format!("unknown scenario {:?}", r.scenario)));
            };
            let Some(pj) = planner(&r.planner) else {
                return Err(bad(path, i, format!("unknown planner {:?}", r.planner)));
            };
            if let Some(m) = foreign(si, pj) {
                return Err(bad(path, i, m));
            }
        }
        Ok(())
    }
}

impl<R: RunRow> Journals<R> {
    /// The (scenario, planner) runs already journaled, with a result or a failure.
    pub(crate) fn done(&self) -> HashSet<(String, String)> {
        let key = |(s, p): (&str, &str)| (s.to_string(), p.to_string());
        self.rows
            .iter()
            .map(|r| key(r.run()))
            .chain(self.failed.iter().map(|r| key(r.run())))
            .collect()
    }
}

/// Runs (or resumes) the evaluation of `planners` on `scenarios` into `out` (journals, then
/// `results.csv` and, if any run failed, `failures.csv`) and returns the finished rows. One
/// loop for every kind of problem: a row carries the metrics of its scenario's objective.
pub fn evaluate(
    scenarios: &[NamedScenario],
    planners: &[NamedPlanner],
    out: &Path,
    options: &EvalOptions,
    progress: &(dyn Fn(Progress<'_>) + Sync),
) -> Result<Evaluation> {
    check_inputs(scenarios, planners, options)?;
    std::fs::create_dir_all(out)
        .map_err(|e| EvalError::Invalid(format!("cannot create {}: {e}", out.display())))?;
    let journals = Journals::open(
        out,
        options.restart,
        &fingerprint(scenarios, planners, options),
    )?;
    journals.validate(
        scenarios,
        planners,
        options.shard,
        options.disturb.is_some(),
    )?;
    let done = journals.done();
    let in_shard = |i: usize, j: usize| {
        options
            .shard
            .is_none_or(|k| k.contains(Shard::cell(i, j, scenarios.len())))
    };
    // Scenarios run in parallel; one scenario's planners one after another, so that each
    // timing sees the same machine load.
    let to_run = runs_to_do(scenarios, planners, &done, &in_shard);
    progress(Progress::Start {
        to_do: to_run.iter().map(Vec::len).sum(),
        resumed: done.len(),
    });
    let runner = Runner {
        scenarios,
        options,
        journals: &journals,
        rows: Mutex::new(Vec::new()),
        failures: Mutex::new(Vec::new()),
        progress,
    };
    let run_scenario = |(i, todo): (usize, &Vec<&NamedPlanner>)| -> Result<()> {
        todo.iter().try_for_each(|p| runner.run(i, p))
    };
    if options.sequential {
        to_run.iter().enumerate().try_for_each(run_scenario)?;
    } else {
        to_run.par_iter().enumerate().try_for_each(run_scenario)?;
    }
    let (new_rows, new_failures) = (into_inner(runner.rows), into_inner(runner.failures));
    let Journals {
        mut rows,
        mut failed,
        ..
    } = journals;
    rows.extend(new_rows);
    failed.extend(new_failures);
    // Keep only what this run (this shard) asked for, in a stable order.
    let rank = |s: &str, p: &str| {
        let si = scenarios.iter().position(|x| x.name == s)?;
        let pi = planners.iter().position(|x| x.label == p)?;
        in_shard(si, pi).then_some((si, pi))
    };
    rows.retain(|r| rank(&r.scenario, &r.planner).is_some());
    rows.sort_by_key(|r| rank(&r.scenario, &r.planner));
    let failure_rank = |r: &FailureRow| rank(&r.scenario, undisturbed(&r.planner));
    failed.retain(|r| failure_rank(r).is_some());
    failed.sort_by_key(failure_rank);
    write_tables(out, &rows, &failed)?;
    Ok(Evaluation {
        rows,
        failures: failed,
    })
}

/// Per scenario, the planners (of this shard: `in_shard` of their indices) still to run.
fn runs_to_do<'p>(
    scenarios: &[NamedScenario],
    planners: &'p [NamedPlanner],
    done: &HashSet<(String, String)>,
    in_shard: &dyn Fn(usize, usize) -> bool,
) -> Vec<Vec<&'p NamedPlanner>> {
    scenarios
        .iter()
        .enumerate()
        .map(|(i, s)| {
            planners
                .iter()
                .enumerate()
                .filter(|&(j, p)| {
                    in_shard(i, j) && !done.contains(&(s.name.clone(), p.label.clone()))
                })
                .map(|(_, p)| p)
                .collect()
        })
        .collect()
}

/// The one objective of a set of scenarios (`min-time` for none): an evaluation compares
/// planners on one kind of problem, so scenarios that mix objectives are refused, naming two
/// that differ.
pub fn one_objective(scenarios: &[NamedScenario]) -> Result<kessler_planners::Objective> {
    let Some(first) = scenarios.first() else {
        return Ok(kessler_planners::Objective::MinTime);
    };
    let objective = first.scenario.objective();
    match scenarios
        .iter()
        .find(|s| s.scenario.objective() != objective)
    {
        Some(other) => Err(EvalError::Invalid(format!(
            "the scenarios mix objectives: {} is {objective} but {} is {}; evaluate each kind \
             in its own folder",
            first.name,
            other.name,
            other.scenario.objective()
        ))),
        None => Ok(objective),
    }
}

/// Something to evaluate, one kind of problem, and disturbed flights only of tours (they re-plan a tour of every
/// object).
fn check_inputs(
    scenarios: &[NamedScenario],
    planners: &[NamedPlanner],
    options: &EvalOptions,
) -> Result<()> {
    if scenarios.is_empty() || planners.is_empty() {
        return Err(EvalError::Invalid(
            "an evaluation needs at least one scenario and one planner".into(),
        ));
    }
    one_objective(scenarios)?;
    if options.disturb.is_some()
        && let Some(s) = scenarios
            .iter()
            .find(|s| !s.scenario.objective().visits_all() || s.scenario.as_fleet().is_some())
    {
        return Err(EvalError::Invalid(format!(
            "disturbed flights re-plan a tour of every object; scenario {} is not a tour \
             (objective {})",
            s.name,
            s.scenario.objective()
        )));
    }
    Ok(())
}

/// `results.csv` and, when a run failed, `failures.csv`.
fn write_tables(out: &Path, rows: &[ResultRow], failed: &[FailureRow]) -> Result<()> {
    let csv_err = |e: csv::Error| EvalError::Invalid(format!("cannot write CSV: {e}"));
    write_atomic(
        &out.join(RESULTS),
        to_csv(rows).map_err(csv_err)?.as_bytes(),
    )?;
    if !failed.is_empty() {
        write_atomic(
            &out.join(FAILURES),
            to_csv(failed).map_err(csv_err)?.as_bytes(),
        )?;
    }
    Ok(())
}

/// What the runs of one evaluation share: each run journals its row as it finishes.
struct Runner<'a> {
    scenarios: &'a [NamedScenario],
    options: &'a EvalOptions,
    journals: &'a Journals<ResultRow>,
    rows: Mutex<Vec<ResultRow>>,
    failures: Mutex<Vec<FailureRow>>,
    progress: &'a (dyn Fn(Progress<'_>) + Sync),
}

impl Runner<'_> {
    /// Planner `p` on scenario `i`: its row (and, with a disturbance, its disturbed flight),
    /// or its failure.
    fn run(&self, i: usize, p: &NamedPlanner) -> Result<()> {
        let named = &self.scenarios[i];
        let seed = self.options.seed;
        match run_planner(&named.scenario, p.planner.as_ref(), seed) {
            Ok((plan, timing)) => {
                let disturbed = match self.options.disturb {
                    None => None,
                    Some(d) => match run_disturbed(&named.scenario, p.planner.as_ref(), seed, d, i)
                    {
                        Ok(r) => Some(r),
                        // The plan stands; why its disturbed flight is missing goes to
                        // failures.csv.
                        Err(e) => {
                            let label = format!("{}{DISTURBED_SUFFIX}", p.label);
                            self.fail(named, label, e.to_string())?;
                            None
                        }
                    },
                };
                let row = result_row(named, &p.label, &plan, timing, disturbed.as_ref());
                self.journals.results.append(std::slice::from_ref(&row))?;
                lock(&self.rows).push(row);
            }
            Err(e) => self.fail(named, p.label.clone(), e.to_string())?,
        }
        (self.progress)(Progress::Done {
            scenario: &named.name,
            planner: &p.label,
        });
        Ok(())
    }

    fn fail(&self, named: &NamedScenario, planner: String, error: String) -> Result<()> {
        let row = FailureRow {
            scenario: named.name.clone(),
            planner,
            error,
        };
        self.journals.failures.append(std::slice::from_ref(&row))?;
        lock(&self.failures).push(row);
        Ok(())
    }
}

/// The fingerprint's `scenarios` entries: `NAME sha256=DIGEST` of each scenario's contents.
pub(crate) fn scenario_entries(scenarios: &[NamedScenario]) -> Vec<String> {
    scenarios
        .iter()
        .map(|s| {
            format!(
                "{} sha256={}",
                s.name,
                digest_hex(s.scenario.to_json().as_bytes())
            )
        })
        .collect()
}

/// What an evaluation's results depend on: the program, each scenario's contents, each
/// planner's complete options and anything else that decides its plans (a policy's weights),
/// the seed, the disturbance, and the caller's provenance; the planners' labels in order (what
/// a merge of shards reports them as); a shard's run also its `shard` ("K/N").
pub fn fingerprint(
    scenarios: &[NamedScenario],
    planners: &[NamedPlanner],
    options: &EvalOptions,
) -> Fingerprint {
    let scenarios = scenario_entries(scenarios);
    let labels: Vec<&str> = planners.iter().map(|p| p.label.as_str()).collect();
    let planners: Vec<String> = planners
        .iter()
        .map(|p| {
            format!(
                "{} = {} ({})",
                p.label,
                p.resolved,
                digest_hex(p.planner.fingerprint().as_bytes())
            )
        })
        .collect();
    let mut f = Fingerprint::new()
        .with("kessler_version", env!("CARGO_PKG_VERSION"))
        .with("scenarios", scenarios)
        .with("planners", planners)
        .with(PLANNER_LABELS, labels)
        .with("planner_seed", options.seed)
        .with("disturb_mean_s", options.disturb.map(|d| d.mean_s));
    for (name, value) in &options.provenance {
        f = f.with(name, value);
    }
    if let Some(k) = options.shard {
        f = f.with(SHARD, k.to_string());
    }
    f
}

fn remove_file(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(EvalError::Invalid(format!(
            "cannot remove {}: {e}",
            path.display()
        ))),
    }
}

/// Removes a folder of an earlier run (`--restart`); a missing one is fine.
pub(crate) fn remove_dir(dir: &Path) -> Result<()> {
    match std::fs::remove_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(EvalError::Invalid(format!(
            "cannot remove {}: {e}",
            dir.display()
        ))),
    }
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

pub(crate) fn into_inner<T>(m: Mutex<T>) -> T {
    m.into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}
