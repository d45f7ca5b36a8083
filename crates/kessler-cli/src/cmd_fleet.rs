//! `kessler fleet solve` and `kessler fleet check`: a fleet of spacecraft that removes every
//! target of a problem (GTOC9 built in), written as one mission file per spacecraft in GTOC9's
//! submission format, and the checker that re-flies such files under every rule.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use kessler_eval::fleet_check::{check_dir, mission_files, report_text};
use kessler_eval::fleet_files::mission_text;
use kessler_eval::fleet_published::{as_plans, parse_mtsdp};
use kessler_eval::fleet_report::write_fleet_report;
use kessler_io::Fingerprint;
use kessler_orbits::gtoc9::{builtin_debris, load_debris};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::planned::{PlannedCampaign, SearchOptions};
use kessler_planners::fleet::realize::{RealizeError, fly_mission, refine_epochs};
use kessler_planners::fleet::repair::mission_bounds;
use kessler_planners::fleet::search::{best_campaign, variants};
use kessler_transfers::drift_leg::DriftLegOptions;

use crate::output::{emit, write_atomic_str};

#[derive(Subcommand, Debug)]
pub enum FleetCommand {
    /// Plan and fly a campaign that removes every target: DIR/mission-NN.txt (GTOC9's
    /// submission format), DIR/check.txt and DIR/report.md. Resumes an interrupted run.
    Solve(SolveArgs),
    /// Re-fly mission files under every rule; the last line is `J = … MEUR`, and the exit
    /// status is non-zero on any broken rule.
    Check(CheckArgs),
    /// Fly a published campaign's debris order and epochs with kessler's J2 legs (MTS-DP's
    /// result741 block), write its mission files, check them and compare J.
    Refly(ReflyArgs),
}

#[derive(Args, Debug)]
pub struct ReflyArgs {
    /// MTS-DP's final block (testdata/gtoc9/mtsdp-result741-final.txt).
    #[arg(long, value_name = "FILE")]
    pub mtsdp: PathBuf,
    /// The folder of the mission files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Flown-leg evaluations spent polishing each leg's drift orbit.
    #[arg(long, default_value_t = 80)]
    pub polish: usize,
    /// Replace what DIR holds.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// The problem: `gtoc9` (built in), a GTOC9-format debris file, or a catalogue (TLE, 3LE,
    /// OMM; .tle, .3le, .txt with TLE lines, .json, .csv) whose objects move by SGP4.
    #[arg(long, default_value = "gtoc9")]
    pub problem: String,
    /// Only these targets (comma-separated ids; NORAD ids for a catalogue): a smaller instance.
    #[arg(long, value_name = "IDS")]
    pub debris: Option<String>,
    /// Only the N targets of lowest id (for a catalogue: the earliest catalogued pieces).
    #[arg(long, value_name = "N")]
    pub first: Option<usize>,
    /// A catalogue problem's window, days from the day after its newest element set.
    #[arg(long, default_value_t = 730.0)]
    pub window_days: f64,
    /// The folder of the mission files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A valid campaign fast (one search setting, a narrow beam, a light polish of the legs).
    #[arg(long)]
    pub quick: bool,
    /// Partial chains kept per length [default: 24 quick, 64 otherwise].
    #[arg(long)]
    pub beam: Option<usize>,
    /// Candidate missions tried at each step of the synthesis, each judged by a greedy
    /// completion of the campaign [default: 4 quick, 8 otherwise; 1: greedy].
    #[arg(long)]
    pub pilot: Option<usize>,
    /// Flown-leg evaluations spent polishing each leg's drift orbit [default: 20 quick, 80].
    #[arg(long)]
    pub polish: Option<usize>,
    /// The final refinement: each rendezvous epoch is tried this many days earlier and later
    /// (comma-separated), its two legs flown again [default: none quick, "-1,1" otherwise].
    #[arg(long, value_name = "DAYS")]
    pub refine_shifts: Option<String>,
    /// Start afresh, replacing what DIR holds.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The folder of mission-*.txt files.
    pub dir: PathBuf,
    /// The problem [default: DIR/problem.json's, else gtoc9].
    #[arg(long)]
    pub problem: Option<String>,
    /// Only these targets (comma-separated ids) [default: DIR/problem.json's, else all].
    #[arg(long, value_name = "IDS")]
    pub debris: Option<String>,
    /// Also write DIR/report.md, DIR/gantt.png and DIR/raan.png.
    #[arg(long)]
    pub report: bool,
    /// Replace an existing report.
    #[arg(long)]
    pub force: bool,
}

pub fn run(c: &FleetCommand) -> Result<()> {
    match c {
        FleetCommand::Solve(a) => run_solve(a),
        FleetCommand::Check(a) => run_check(a),
        FleetCommand::Refly(a) => run_refly(a),
    }
}

/// What DIR/problem.json records, so that `check DIR` knows the problem.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct ProblemRef {
    problem: String,
    debris: Option<Vec<u32>>,
    #[serde(default)]
    first: Option<usize>,
    #[serde(default)]
    window_days: Option<f64>,
}

fn parse_ids(s: &str) -> Result<Vec<u32>> {
    s.split(',')
        .map(|t| t.trim())
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<u32>()
                .with_context(|| format!("--debris: `{t}` is not a debris id"))
        })
        .collect()
}

/// A catalogue by its name: TLE, 3LE or OMM (a GTOC9 debris file is none of these).
fn is_catalog(path: &str) -> bool {
    let lower = path.to_ascii_lowercase();
    [".tle", ".3le", ".json", ".csv"]
        .iter()
        .any(|e| lower.ends_with(e))
        || (lower.ends_with(".txt")
            && std::fs::read_to_string(path).is_ok_and(|t| t.lines().any(|l| l.starts_with("1 "))))
}

fn load_problem(r: &ProblemRef) -> Result<FleetProblem> {
    let mut problem = if r.problem == "gtoc9" {
        FleetProblem::gtoc9(&builtin_debris()?)
    } else if is_catalog(&r.problem) {
        let catalog = Catalog::load(Path::new(&r.problem), LoadOptions::default())?;
        FleetProblem::from_catalog(&r.problem, &catalog.objects, r.window_days.unwrap_or(730.0))
    } else {
        let mut p = FleetProblem::gtoc9(&load_debris(Path::new(&r.problem))?);
        p.name = r.problem.clone();
        p
    };
    if let Some(ids) = &r.debris {
        for id in ids {
            if problem.target_index(*id).is_none() {
                bail!("--debris: no debris {id} in {}", r.problem);
            }
        }
        problem.targets.retain(|t| ids.contains(&t.id));
    }
    if let Some(n) = r.first {
        problem.targets.sort_by_key(|t| t.id);
        problem.targets.truncate(n);
    }
    if problem.targets.is_empty() {
        bail!("{}: no targets", r.problem);
    }
    Ok(problem)
}

fn bar(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}  {{elapsed_precise}} elapsed, ETA {{eta}}  {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn run_solve(a: &SolveArgs) -> Result<()> {
    let reference = ProblemRef {
        problem: a.problem.clone(),
        debris: a.debris.as_deref().map(parse_ids).transpose()?,
        first: a.first,
        window_days: is_catalog(&a.problem).then_some(a.window_days),
    };
    let problem = load_problem(&reference)?;
    let base = SearchOptions {
        beam_width: a.beam.unwrap_or(if a.quick { 24 } else { 64 }),
        pilot_candidates: a.pilot.unwrap_or(if a.quick { 4 } else { 8 }),
        ..SearchOptions::default()
    };
    let settings = if a.quick {
        vec![base]
    } else {
        variants(&base, &[11.0, 12.0], &[0.002, 0.004])
    };
    let leg_options = DriftLegOptions {
        polish_evaluations: a.polish.unwrap_or(if a.quick { 20 } else { 80 }),
        ..DriftLegOptions::default()
    };
    let shifts: Vec<f64> = match &a.refine_shifts {
        Some(t) => t
            .split(',')
            .map(|x| x.trim())
            .filter(|x| !x.is_empty())
            .map(|x| {
                x.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && v.abs() <= 10.0)
                    .with_context(|| {
                        format!("--refine-shifts: `{x}` is not a number of days within ±10")
                    })
            })
            .collect::<Result<_>>()?,
        None if a.quick => vec![],
        None => vec![-1.0, 1.0],
    };
    // Two stages, two fingerprints: the plan depends on the search's inputs, the mission
    // files also on the flight's. A plan is reused only with the same search inputs, mission
    // files only with the same flight inputs too.
    let search_fp = Fingerprint::new()
        .with("kessler_version", env!("CARGO_PKG_VERSION"))
        .with("problem", &reference)
        .with("settings", &settings);
    let flight_fp = search_fp
        .clone()
        .with("polish_evaluations", leg_options.polish_evaluations)
        .with("final_revs", leg_options.final_revs)
        .with("refine_shifts_days", &shifts);
    let out = &a.out;
    let state = out.join(".fleet");
    let fp_path = state.join("fingerprint.json");
    let flight_path = state.join("flight.json");
    let plan_path = state.join("plan.json");
    let existing = out.is_dir() && (!mission_files(out)?.is_empty() || plan_path.exists());
    if existing && a.force {
        for f in mission_files(out)? {
            std::fs::remove_file(&f).with_context(|| format!("removing {}", f.display()))?;
        }
        if plan_path.exists() {
            std::fs::remove_file(&plan_path)?;
        }
    }
    std::fs::create_dir_all(&state).with_context(|| format!("creating {}", state.display()))?;
    search_fp
        .check_or_store(&fp_path, plan_path.exists() && !a.force, false)
        .map_err(|e| anyhow::anyhow!("{e}; give --force to start afresh"))?;
    flight_fp
        .check_or_store(
            &flight_path,
            !mission_files(out)?.is_empty() && !a.force,
            false,
        )
        .map_err(|e| anyhow::anyhow!("{e}; give --force to start afresh"))?;
    write_atomic_str(
        &out.join("problem.json"),
        &serde_json::to_string_pretty(&reference)?,
    )?;

    // A flown mission may need more propellant than its estimate promised: then the campaign
    // is planned again with the estimates priced higher; a leg that cannot be flown is
    // banned and the campaign planned again (at most MAX_REPLANS times).
    let mut settings = settings;
    let mut replans = 0;
    loop {
        let plan = planned(&problem, &settings, &plan_path)?;
        match fly_all(&problem, &plan, &leg_options, &shifts, out)? {
            None => break,
            Some((why, ban)) if replans < MAX_REPLANS => {
                replans += 1;
                for s in &mut settings {
                    match ban {
                        Some(pair) => s.banned.push(pair),
                        None => s.dv_calibration *= 1.15,
                    }
                }
                eprintln!(
                    "{why}: planning again ({})",
                    match ban {
                        Some((a, b)) => format!("without the transfer {a} → {b}"),
                        None => format!("with the estimates × {:.3}", settings[0].dv_calibration),
                    }
                );
                for f in mission_files(out)? {
                    std::fs::remove_file(&f)?;
                }
                std::fs::remove_file(&plan_path)?;
            }
            Some((why, _)) => bail!("{why}, after {MAX_REPLANS} plans"),
        }
    }
    let report = check_dir(&problem, out)?;
    let text = report_text(&report);
    write_atomic_str(&out.join("check.txt"), &text)?;
    let command: Vec<String> = std::env::args().collect();
    write_fleet_report(&problem, &report, out, &command.join(" "))?;
    emit(&text)?;
    if !report.is_valid() {
        bail!(
            "the campaign breaks rules (above; {})",
            out.join("check.txt").display()
        );
    }
    Ok(())
}

fn run_refly(a: &ReflyArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.mtsdp)
        .with_context(|| format!("reading {}", a.mtsdp.display()))?;
    let published = parse_mtsdp(&text, &a.mtsdp.display().to_string())?;
    let reference = ProblemRef {
        problem: "gtoc9".into(),
        debris: None,
        first: None,
        window_days: None,
    };
    let problem = load_problem(&reference)?;
    let missions = as_plans(&problem, &published).map_err(anyhow::Error::msg)?;
    let out = &a.out;
    if out.is_dir() && !mission_files(out)?.is_empty() {
        if !a.force {
            bail!(
                "{} holds mission files; give --force to replace them",
                out.display()
            );
        }
        for f in mission_files(out)? {
            std::fs::remove_file(&f)?;
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_atomic_str(
        &out.join("problem.json"),
        &serde_json::to_string_pretty(&reference)?,
    )?;
    let plan = PlannedCampaign {
        missions,
        est_j_meur: published.stated_j_meur,
        options: SearchOptions::default(),
    };
    let leg_options = DriftLegOptions {
        polish_evaluations: a.polish,
        ..DriftLegOptions::default()
    };
    // Flown as published even where a mission needs more propellant than the spacecraft
    // carries: the checker then says so, and J is still comparable.
    let mut uncapped = problem.clone();
    uncapped.mass.max_propellant_kg = f64::INFINITY;
    if let Some((why, _)) = fly_all(&uncapped, &plan, &leg_options, &[], out)? {
        bail!("{why}");
    }
    let report = check_dir(&problem, out)?;
    let text = report_text(&report);
    write_atomic_str(&out.join("check.txt"), &text)?;
    let command: Vec<String> = std::env::args().collect();
    write_fleet_report(&problem, &report, out, &command.join(" "))?;
    eprintln!(
        "MTS-DP states J = {:.3} MEUR on its analytic Δv; flown with kessler's J2 legs: J = {:.3} MEUR",
        published.stated_j_meur, report.j_meur
    );
    emit(&text)?;
    Ok(())
}

/// How often `solve` plans again when a flown mission cannot carry its propellant.
const MAX_REPLANS: usize = 6;

/// The campaign's plan: from `plan_path` when resuming, else searched and stored there.
fn planned(
    problem: &FleetProblem,
    settings: &[SearchOptions],
    plan_path: &Path,
) -> Result<PlannedCampaign> {
    let plan: PlannedCampaign = if plan_path.exists() {
        eprintln!(
            "resuming: the campaign's plan is in {}",
            plan_path.display()
        );
        serde_json::from_slice(&std::fs::read(plan_path)?)
            .with_context(|| format!("reading {}", plan_path.display()))?
    } else {
        let b = bar(settings.len(), "search settings");
        let plan = best_campaign(problem, settings, &|done, _| b.set_position(done as u64))?;
        b.finish_and_clear();
        write_atomic_str(plan_path, &serde_json::to_string_pretty(&plan)?)?;
        plan
    };
    eprintln!(
        "planned: {} missions, estimated J = {:.1} MEUR (beam {}, {} targets per mission, {} km/s per day, estimates × {:.3})",
        plan.missions.len(),
        plan.est_j_meur,
        plan.options.beam_width,
        plan.options.targets_per_mission,
        plan.options.day_price_km_s,
        plan.options.dv_calibration
    );
    Ok(plan)
}

/// Why a plan could not be flown, and the transfer (from id, to id) to ban if a leg failed.
type Unflown = (String, Option<(u32, u32)>);

/// Flies every mission not yet in `out` and writes its file. `Some((why, None))` when a
/// mission cannot carry its propellant, `Some((why, Some((from, to))))` when a leg cannot be
/// flown.
fn fly_all(
    problem: &FleetProblem,
    plan: &PlannedCampaign,
    leg_options: &DriftLegOptions,
    shifts: &[f64],
    out: &Path,
) -> Result<Option<Unflown>> {
    let legs: usize = plan.missions.iter().map(|m| m.targets.len() - 1).sum();
    let b = bar(legs, "legs flown");
    let done = AtomicUsize::new(0);
    for (k, m) in plan.missions.iter().enumerate() {
        let file = out.join(format!("mission-{:02}.txt", k + 1));
        if file.exists() {
            done.fetch_add(m.targets.len() - 1, Ordering::Relaxed);
            b.set_position(done.load(Ordering::Relaxed) as u64);
            continue;
        }
        b.set_message(format!("mission {}", k + 1));
        let flown = match fly_mission(problem, m, leg_options, &|| {
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            b.set_position(d as u64);
        }) {
            Ok(f) => f,
            Err(RealizeError::Mass(e)) => {
                b.finish_and_clear();
                return Ok(Some((format!("mission {}: {e}", k + 1), None)));
            }
            Err(e @ RealizeError::Leg { from, to, .. }) => {
                b.finish_and_clear();
                return Ok(Some((format!("mission {}: {e}", k + 1), Some((from, to)))));
            }
        };
        let flown = if shifts.is_empty() {
            flown
        } else {
            b.set_message(format!("mission {}: refining its epochs", k + 1));
            let (_, latest) = mission_bounds(problem, &plan.missions, k);
            match refine_epochs(problem, flown, latest, leg_options, shifts, &|| {}) {
                Ok(f) => f,
                Err(e) => return Err(e).with_context(|| format!("mission {}", k + 1)),
            }
        };
        let title = format!(
            "kessler fleet solve: mission {} of {}",
            k + 1,
            plan.missions.len()
        );
        write_atomic_str(&file, &mission_text(problem, &flown, &title))?;
    }
    b.finish_and_clear();
    Ok(None)
}

fn run_check(a: &CheckArgs) -> Result<()> {
    let recorded = a.dir.join("problem.json");
    let mut reference = if recorded.exists() {
        serde_json::from_slice(&std::fs::read(&recorded)?)
            .with_context(|| format!("reading {}", recorded.display()))?
    } else {
        ProblemRef {
            problem: "gtoc9".into(),
            debris: None,
            first: None,
            window_days: None,
        }
    };
    if let Some(p) = &a.problem {
        reference.problem = p.clone();
    }
    if let Some(ids) = &a.debris {
        reference.debris = Some(parse_ids(ids)?);
    }
    let problem = load_problem(&reference)?;
    let report = check_dir(&problem, &a.dir)?;
    if a.report {
        for name in ["report.md", "gantt.png", "raan.png"] {
            kessler_io::check_output(&a.dir.join(name), a.force, &[])?;
        }
        let command: Vec<String> = std::env::args().collect();
        write_fleet_report(&problem, &report, &a.dir, &command.join(" "))?;
    }
    emit(&report_text(&report))?;
    if !report.is_valid() {
        std::process::exit(1);
    }
    Ok(())
}
