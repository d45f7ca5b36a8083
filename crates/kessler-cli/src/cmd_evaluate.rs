//! `kessler evaluate`: every planner on every scenario of a directory, in parallel across
//! scenarios, with a progress bar. Finished (scenario, planner) results are appended to a
//! journal as they complete, so an interrupted run resumes where it stopped.

use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::cmd_plan::{load_scenario, run_planner};
use kessler_planners::{NamedPlanner, Planner};
use crate::output::write_atomic_str;
use crate::report::{ResultRow, Table, per_scenario_plot, summary_markdown};
use kessler_planners::disturb::{Disturbance, DisturbedRun, fly_disturbed};

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    /// Directory of scenario files (*.json). Without it, `--count` evaluation scenarios of
    /// `--size` objects are sampled from `--catalog` (or the built-in cloud) into OUT/scenarios.
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
    #[command(flatten)]
    pub catalog: crate::catalog_source::CatalogArgs,
    /// Scenarios to sample when no --scenarios directory is given.
    #[arg(long, default_value_t = 100)]
    pub count: usize,
    /// Objects per sampled scenario.
    #[arg(long, default_value_t = 10)]
    pub size: usize,
    /// Planners, comma-separated, or `all`.
    #[arg(long, default_value = "greedy,ga")]
    pub planners: String,
    /// Output directory: results.csv, failures.csv, summary.md, PNG figures.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the randomised planners (the same for every scenario).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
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
}

const JOURNAL: &str = "results.partial.csv";
const FAILURE_JOURNAL: &str = "failures.partial.csv";

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct FailureRow {
    scenario: String,
    planner: String,
    error: String,
}

/// Scenario files of a directory, sorted by name.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read scenario directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no scenario files (*.json) in {}", dir.display());
    }
    Ok(files)
}

/// Reads a journal; a torn last line (interrupted mid-write) is dropped.
fn read_journal<T: serde::de::DeserializeOwned>(path: &Path) -> Vec<T> {
    let Ok(mut r) = csv::ReaderBuilder::new().has_headers(true).from_path(path) else {
        return Vec::new();
    };
    r.deserialize().filter_map(|x| x.ok()).collect()
}

/// Appends one record (with a header if the file is new) and flushes it to disk.
fn append<T: serde::Serialize>(path: &Path, lock: &Mutex<()>, row: &T) -> Result<()> {
    let _guard = lock
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let new = !path.exists()
        || std::fs::metadata(path)
            .map(|m| m.len() == 0)
            .unwrap_or(true);
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("cannot append to {}", path.display()))?;
    let mut w = csv::WriterBuilder::new().has_headers(new).from_writer(file);
    w.serialize(row)?;
    let mut file = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    file.flush()?;
    file.sync_data().ok();
    Ok(())
}

/// Rows as CSV text with a header.
pub fn to_csv<T: serde::Serialize>(rows: &[T]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(String::from_utf8(
        w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?,
    )?)
}

/// How an evaluation runs.
pub struct EvalOptions {
    pub seed: u64,
    /// Discard the journal of an earlier run.
    pub restart: bool,
    /// One scenario at a time (fair timings).
    pub sequential: bool,
    /// Also fly every scenario with random extra service times.
    pub disturb: Option<Disturbance>,
}

/// Runs (or resumes) the evaluation and returns the finished rows.
pub fn evaluate(
    scenario_dir: &Path,
    planners: &[NamedPlanner],
    out: &Path,
    options: &EvalOptions,
) -> Result<(Vec<ResultRow>, Vec<String>)> {
    let EvalOptions {
        seed,
        restart,
        sequential,
        disturb,
    } = *options;
    let files = scenario_files(scenario_dir)?;
    // Load everything first: a bad scenario file stops the run before any work is done.
    let scenarios: Vec<(String, kessler_planners::scenario::Scenario)> = files
        .iter()
        .map(|f| {
            let name = f
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            load_scenario(f).map(|s| (name, s))
        })
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let journal = out.join(JOURNAL);
    let failure_journal = out.join(FAILURE_JOURNAL);
    if restart {
        let _ = std::fs::remove_file(&journal);
        let _ = std::fs::remove_file(&failure_journal);
    }
    let mut done_rows: Vec<ResultRow> = read_journal(&journal);
    let mut done_failures: Vec<FailureRow> = read_journal(&failure_journal);
    let done: HashSet<(String, String)> = done_rows
        .iter()
        .map(|r| (r.scenario.clone(), r.planner.clone()))
        .chain(
            done_failures
                .iter()
                .map(|r| (r.scenario.clone(), r.planner.clone())),
        )
        .collect();
    let tasks: Vec<(usize, &NamedPlanner)> = (0..scenarios.len())
        .flat_map(|i| planners.iter().map(move |p| (i, p)))
        .filter(|(i, p)| !done.contains(&(scenarios[*i].0.clone(), p.label.clone())))
        .collect();
    if !done.is_empty() {
        eprintln!(
            "resuming: {} of {} runs already in {}",
            done.len(),
            scenarios.len() * planners.len(),
            journal.display()
        );
    }
    let bar = ProgressBar::new(tasks.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let lock = Mutex::new(());
    let new_rows = Mutex::new(Vec::new());
    let new_failures = Mutex::new(Vec::new());
    // Parallel across scenarios; one scenario's planners run one after another so that each
    // timing sees the same machine load.
    let by_scenario: Vec<Vec<&NamedPlanner>> = (0..scenarios.len())
        .map(|i| {
            tasks
                .iter()
                .filter(|(j, _)| *j == i)
                .map(|(_, p)| *p)
                .collect()
        })
        .collect();
    let run_scenario = |(i, names): (usize, &Vec<&NamedPlanner>)| -> Result<()> {
        let (sname, scenario) = &scenarios[i];
        for NamedPlanner {
            label: name,
            planner,
        } in names.iter().copied()
        {
            match run_planner(scenario, planner.as_ref(), seed) {
                Ok((plan, exec_s)) => {
                    let disturbed =
                        disturb.map(|d| run_disturbed(scenario, planner.as_ref(), seed, d, i));
                    let row = ResultRow {
                        disturbed_ttr_s: disturbed
                            .as_ref()
                            .and_then(|r| r.as_ref().ok())
                            .map(|r| r.ttr_s),
                        replanned: disturbed
                            .as_ref()
                            .and_then(|r| r.as_ref().ok())
                            .map(|r| r.online),
                        proven: plan.proven_optimal,
                        scenario: sname.clone(),
                        planner: name.clone(),
                        ttr_s: plan.tour.ttr_s,
                        total_dv_km_s: plan.tour.total_dv_km_s,
                        exec_s,
                        sequence: plan
                            .norad
                            .iter()
                            .map(|n| n.to_string())
                            .collect::<Vec<_>>()
                            .join(" "),
                    };
                    append(&journal, &lock, &row)?;
                    new_rows
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                        .push(row);
                }
                Err(e) => {
                    let row = FailureRow {
                        scenario: sname.clone(),
                        planner: name.clone(),
                        error: format!("{e:#}"),
                    };
                    append(&failure_journal, &lock, &row)?;
                    new_failures
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                        .push(row);
                }
            }
            bar.set_message(format!("{sname} {name}"));
            bar.inc(1);
        }
        Ok(())
    };
    if sequential {
        by_scenario.iter().enumerate().try_for_each(run_scenario)?;
    } else {
        by_scenario
            .par_iter()
            .enumerate()
            .try_for_each(run_scenario)?;
    }
    bar.finish_with_message("done");
    done_rows.extend(
        new_rows
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    );
    done_failures.extend(
        new_failures
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    );
    // Keep only what this run asked for, in a stable order.
    let rank = |p: &str| planners.iter().position(|q| q.label == p);
    done_rows
        .retain(|r| rank(&r.planner).is_some() && scenarios.iter().any(|(n, _)| *n == r.scenario));
    done_rows.sort_by(|a, b| {
        (a.scenario.as_str(), rank(&a.planner)).cmp(&(b.scenario.as_str(), rank(&b.planner)))
    });
    done_failures.retain(|r| rank(&r.planner).is_some());
    done_failures.sort_by(|a, b| {
        (a.scenario.as_str(), rank(&a.planner)).cmp(&(b.scenario.as_str(), rank(&b.planner)))
    });
    write_atomic_str(&out.join("results.csv"), &to_csv(&done_rows)?)?;
    let failure_lines: Vec<String> = done_failures
        .iter()
        .map(|f| format!("{} / {}: {}", f.scenario, f.planner, f.error))
        .collect();
    if !done_failures.is_empty() {
        write_atomic_str(&out.join("failures.csv"), &to_csv(&done_failures)?)?;
    }
    Ok((done_rows, failure_lines))
}

/// One planner on one scenario under disturbances (scenario index `i` keys the draws).
fn run_disturbed(
    scenario: &kessler_planners::scenario::Scenario,
    planner: &dyn Planner,
    seed: u64,
    disturb: Disturbance,
    i: usize,
) -> Result<DisturbedRun> {
    let oracle = scenario.oracle()?;
    Ok(fly_disturbed(planner, seed, &|j| {
        disturb.draw_s(seed, i as u64, j)
    })?)
}

/// The summary section on disturbed runs (empty without them).
pub fn disturbance_markdown(
    rows: &[ResultRow],
    planners: &[String],
    mean_s: Option<f64>,
) -> String {
    let mut out = String::new();
    if rows.iter().all(|r| r.disturbed_ttr_s.is_none()) {
        return out;
    }
    out += "## Dynamic decision-making: removals that take longer than planned

";
    if let Some(m) = mean_s {
        out += &format!(
            "Each object's service time gets an extra exponential delay of mean {m:.0} s (the same draws for every planner). Online planners re-plan from where the chaser really is after each rendezvous; the others fly the plan they made beforehand, each leg leaving when the chaser is ready.

"
        );
    }
    out += "| planner | mode | scenarios | mean planned TTR (s) | mean disturbed TTR (s) | increase |\n|---|---|---:|---:|---:|---:|\n";
    for p in planners {
        let both: Vec<(f64, f64, bool)> = rows
            .iter()
            .filter(|r| &r.planner == p)
            .filter_map(|r| Some((r.ttr_s, r.disturbed_ttr_s?, r.replanned.unwrap_or(false))))
            .collect();
        if both.is_empty() {
            continue;
        }
        let n = both.len() as f64;
        let planned = both.iter().map(|b| b.0).sum::<f64>() / n;
        let disturbed = both.iter().map(|b| b.1).sum::<f64>() / n;
        out += &format!(
            "| {p} | {} | {} | {planned:.0} | {disturbed:.0} | {:+.1} % |\n",
            if both[0].2 {
                "online re-planning"
            } else {
                "fixed plan"
            },
            both.len(),
            100.0 * (disturbed / planned - 1.0)
        );
    }
    out.push('\n');
    out
}

/// Writes summary.md and the figures for finished rows; returns the markdown.
pub fn write_report(
    rows: &[ResultRow],
    failures: &[String],
    planners: &[String],
    out: &Path,
    title: &str,
    seed_reference: Option<&str>,
    disturb_mean_s: Option<f64>,
) -> Result<String> {
    let table = Table::new(rows, planners);
    let mut md = summary_markdown(&table, title, seed_reference);
    md += &disturbance_markdown(rows, planners, disturb_mean_s);
    if !failures.is_empty() {
        md += "### Runs without a plan\n\n";
        for f in failures {
            md += &format!("- {f}\n");
        }
        md.push('\n');
    }
    if !table.scenarios.is_empty() {
        per_scenario_plot(
            &out.join("ttr_per_scenario.png"),
            "Time to rendezvous per scenario",
            "TTR [s]",
            &table.ttr,
            &table.planners,
            false,
        )?;
        per_scenario_plot(
            &out.join("exec_time_per_scenario.png"),
            "Execution time per scenario",
            "execution time [s] (log scale)",
            &table.exec,
            &table.planners,
            true,
        )?;
        md += "![TTR per scenario](ttr_per_scenario.png)\n\n![Execution time per scenario](exec_time_per_scenario.png)\n";
    }
    write_atomic_str(&out.join("summary.md"), &md)?;
    Ok(md)
}

pub fn run(args: &EvaluateArgs) -> Result<()> {
    let planners = crate::planner_spec::build_list(&args.planners, args.policy.as_deref())?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    let scenario_dir = match &args.scenarios {
        Some(d) => d.clone(),
        None => {
            let dir = args.out.join("scenarios");
            if !dir.exists() || args.restart {
                crate::cmd_plan::sample_into(
                    &args.catalog,
                    "eval",
                    args.count,
                    args.size,
                    1,
                    &dir,
                )?;
            } else {
                eprintln!("using the scenarios sampled earlier in {}", dir.display());
            }
            dir
        }
    };
    let work = || -> Result<()> {
        if let Some(d) = args.disturb
            && !(d.is_finite() && d > 0.0)
        {
            bail!("--disturb must be a positive mean time in s, got {d}");
        }
        let (rows, failures) = evaluate(
            &scenario_dir,
            &planners,
            &args.out,
            &EvalOptions {
                seed: args.seed,
                restart: args.restart,
                sequential: args.sequential,
                disturb: args.disturb.map(|mean_s| Disturbance { mean_s }),
            },
        )?;
        write_report(
            &rows,
            &failures,
            &labels,
            &args.out,
            "kessler evaluation",
            None,
            args.disturb,
        )?;
        eprintln!(
            "wrote {} results ({} runs without a plan) to {}",
            rows.len(),
            failures.len(),
            args.out.display()
        );
        Ok(())
    };
    match args.jobs {
        Some(0) => bail!("--jobs must be at least 1"),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("cannot start worker threads")?
            .install(work),
        None => work(),
    }
}
