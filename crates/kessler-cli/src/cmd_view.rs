//! `kessler view` and `kessler export`: a plan seen in 3D in a browser, or written in the
//! formats other tools read (OEM, CZML, CSV). Both take the JSON of `plan --json`; `view` can
//! also plan a scenario itself.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use kessler_planfile::file::{PlanFile, read_plan_file};
use kessler_planners::NamedPlanner;
use kessler_trajectory::export::{DEFAULT_STEP_S, ExportFormat, ExportMeta, export};
use kessler_trajectory::trajectory::Trajectory;
use kessler_trajectory::view::{ViewPlan, view_html};

use crate::cmd_plan::load_scenario;
use crate::output::write_atomic_str;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A plan file: the JSON of `kessler plan --json` (every plan in it can be shown). Or
    /// give --scenario with --planner instead.
    pub plan: Option<PathBuf>,
    /// Scenario file: planned now with --planner; with PLAN.json, the scenario its plans were
    /// made on (for files without their scenario).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Planner(s) to run on --scenario, as `plan --planner` takes them (comma-separated; the
    /// page switches between them) [default: greedy].
    #[arg(long)]
    pub planner: Option<String>,
    /// Seed of the randomised planners.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Policy file of the `ppo` planner [default: the shipped policy].
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// The page to write (.html): one self-contained file, no network needed to open it.
    #[arg(long, value_name = "FILE.html")]
    pub out: PathBuf,
    /// The page's title [default: the scenario's file name].
    #[arg(long)]
    pub title: Option<String>,
    /// Replace --out if it exists (an input is never replaced).
    #[arg(long)]
    pub force: bool,
}

/// The plans of a view: read from a file, or made now.
struct Planned {
    file: PlanFile,
    source: String,
}

fn planned_now(scenario_path: &Path, spec: &str, args: &ViewArgs) -> Result<Planned> {
    let scenario = load_scenario(scenario_path)?;
    let planners =
        crate::planner_spec::build_list(spec, args.policy.as_deref(), scenario.objective())?;
    let problem = scenario.problem()?;
    let mut plans = Vec::new();
    for NamedPlanner { label, planner, .. } in &planners {
        match kessler_eval::run_planner(&scenario, planner.as_ref(), args.seed) {
            Ok((plan, _)) => {
                let stops: Vec<_> = plan.stops.iter().map(|s| s.0).collect();
                let flight = problem.fly(&stops, true)?;
                plans.push(kessler_planfile::file::FlownPlan {
                    planner: label.clone(),
                    stops,
                    flight,
                });
            }
            Err(e) => eprintln!("warning: {label}: {e:#} (left out of the page)"),
        }
    }
    if plans.is_empty() {
        bail!("no plan to show: every planner failed");
    }
    Ok(Planned {
        file: PlanFile {
            scenario,
            problem,
            plans,
        },
        source: scenario_path.display().to_string(),
    })
}

pub fn run_view(args: &ViewArgs) -> Result<()> {
    let html_ext = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"));
    if !html_ext {
        bail!(
            "--out {}: kessler view writes an HTML page; give a file name ending in .html",
            args.out.display()
        );
    }
    let named = args
        .planner
        .as_deref()
        .map(crate::planner_spec::option_files)
        .unwrap_or_default();
    let mut inputs: Vec<&Path> = Vec::new();
    inputs.extend(args.plan.as_deref());
    inputs.extend(args.scenario.as_deref());
    inputs.extend(args.policy.as_deref());
    inputs.extend(named.iter().map(PathBuf::as_path));
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    let planned = match (&args.plan, &args.scenario, &args.planner) {
        (Some(_), _, Some(_)) => bail!(
            "give either PLAN.json or --scenario with --planner, not both: --planner plans the scenario now"
        ),
        (Some(plan), scenario, None) => {
            if args.seed != 0 || args.policy.is_some() {
                eprintln!(
                    "note: --seed and --policy apply only with --scenario and --planner; the plans of {} are shown as they are",
                    plan.display()
                );
            }
            let scenario = scenario.as_deref().map(load_scenario).transpose()?;
            Planned {
                file: read_plan_file(plan, scenario)?,
                source: plan.display().to_string(),
            }
        }
        (None, Some(scenario), planner) => {
            planned_now(scenario, planner.as_deref().unwrap_or("greedy"), args)?
        }
        (None, None, _) => bail!(
            "nothing to show: give a plan file (kessler view PLAN.json --out F.html) or a scenario (kessler view --scenario F --planner P --out F.html)"
        ),
    };
    for p in planned
        .file
        .plans
        .iter()
        .filter(|p| p.flight.stops.is_empty())
    {
        eprintln!("note: plan {} has no legs: left out of the page", p.planner);
    }
    let plans: Vec<ViewPlan> = planned
        .file
        .plans
        .iter()
        .filter(|p| !p.flight.stops.is_empty())
        .map(|p| ViewPlan {
            planner: &p.planner,
            flight: &p.flight,
        })
        .collect();
    if plans.is_empty() {
        bail!(
            "{}: no plan has a leg: there is nothing to draw",
            planned.source
        );
    }
    let title = args.title.clone().unwrap_or_else(|| {
        let name = Path::new(&planned.source).file_name().map_or_else(
            || planned.source.clone(),
            |n| n.to_string_lossy().into_owned(),
        );
        format!("kessler view — {name}")
    });
    let html = view_html(
        &planned.file.scenario,
        &planned.file.problem,
        &plans,
        &title,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", planned.source))?;
    write_atomic_str(&args.out, &html)?;
    eprintln!(
        "wrote {} ({} plan{}, {:.0} kB): open it in a browser",
        args.out.display(),
        plans.len(),
        if plans.len() == 1 { "" } else { "s" },
        html.len() as f64 / 1000.0
    );
    Ok(())
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FormatArg {
    /// CCSDS OEM 2.0 (KVN): TEME, UTC, one segment per leg or coast.
    Oem,
    /// CZML for Cesium: Earth-fixed positions (TEME rotated by GMST).
    Czml,
    /// CSV of sampled TEME states.
    Csv,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A plan file: the JSON of `kessler plan --json`.
    pub plan: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    pub format: FormatArg,
    /// Largest spacing of the samples, s (each segment is sampled evenly, both ends included).
    #[arg(long, default_value_t = DEFAULT_STEP_S)]
    pub step_s: f64,
    /// The file to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The scenario the plans were made on, for plan files without their scenario.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Which plan of the file: its planner as the file names it, or its 1-based position
    /// [default: the first].
    #[arg(long)]
    pub planner: Option<String>,
    /// Replace --out if it exists (an input is never replaced).
    #[arg(long)]
    pub force: bool,
}

pub fn run_export(args: &ExportArgs) -> Result<()> {
    // Before any reading: a bad step is the first thing said.
    kessler_trajectory::export::check_step(args.step_s)?;
    let mut inputs: Vec<&Path> = vec![&args.plan];
    inputs.extend(args.scenario.as_deref());
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    let (format, extensions) = match args.format {
        FormatArg::Oem => (ExportFormat::Oem, &["oem", "txt", "kvn"][..]),
        FormatArg::Czml => (ExportFormat::Czml, &["czml", "json"][..]),
        FormatArg::Csv => (ExportFormat::Csv, &["csv"][..]),
    };
    let ext = args
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !ext.as_deref().is_some_and(|e| extensions.contains(&e)) {
        eprintln!(
            "warning: --out {} for --format {}: such files usually end in .{}",
            args.out.display(),
            format!("{:?}", args.format).to_lowercase(),
            extensions[0]
        );
    }
    let scenario = args.scenario.as_deref().map(load_scenario).transpose()?;
    let file = read_plan_file(&args.plan, scenario)?;
    let names: Vec<&str> = file.plans.iter().map(|p| p.planner.as_str()).collect();
    let index = match &args.planner {
        None => {
            if names.len() > 1 {
                eprintln!(
                    "note: {} holds {} plans ({}); exporting the first, {} (choose with --planner)",
                    args.plan.display(),
                    names.len(),
                    names.join(", "),
                    names[0]
                );
            }
            0
        }
        Some(want) => {
            let named: Vec<usize> = (0..names.len()).filter(|&i| names[i] == want).collect();
            let numbered = want
                .parse::<usize>()
                .ok()
                .filter(|k| (1..=names.len()).contains(k));
            match (named.as_slice(), numbered) {
                ([i], None) => *i,
                ([], Some(k)) => k - 1,
                ([i], Some(k)) if *i == k - 1 => *i,
                ([_], Some(k)) => bail!(
                    "--planner {want}: ambiguous in {}: a plan is named {want:?} and another is plan {k}",
                    args.plan.display()
                ),
                ([_, ..], _) => bail!(
                    "--planner {want}: {} holds {} plans of that name; choose one by its position (1 to {})",
                    args.plan.display(),
                    named.len(),
                    names.len()
                ),
                ([], None) => bail!(
                    "--planner {want}: {} holds no such plan; it holds {} (or give a position, 1 to {})",
                    args.plan.display(),
                    names.join(", "),
                    names.len()
                ),
            }
        }
    };
    let plan = &file.plans[index];
    let trajectory = Trajectory::new(&file.problem, &plan.flight.stops)
        .map_err(|e| anyhow::anyhow!("{} ({}): {e}", args.plan.display(), plan.planner))?;
    let source = args.plan.display().to_string();
    let meta = ExportMeta {
        planner: &plan.planner,
        source: &source,
    };
    let text = export(format, &file.problem, &trajectory, &meta, args.step_s)
        .map_err(|e| anyhow::anyhow!("{} ({}): {e}", args.plan.display(), plan.planner))?;
    write_atomic_str(&args.out, &text)?;
    eprintln!(
        "wrote {} ({} of {}, {} segments, {:.0} kB)",
        args.out.display(),
        format!("{:?}", args.format).to_lowercase(),
        plan.planner,
        trajectory.segments().len(),
        text.len() as f64 / 1000.0
    );
    Ok(())
}
