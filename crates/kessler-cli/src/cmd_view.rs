//! `kessler view` and `kessler export`: a plan seen in 3D in a browser, or written in the
//! formats other tools read (OEM, CZML, CSV). Both take the JSON of `plan --json` (a tour's, a
//! campaign's or a fleet's) or a folder of fleet mission files (`fleet solve`'s); `view` can
//! also plan a scenario itself.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use kessler_planfile::file::{AnyPlanFile, PlanFile, read_any_plan_file};
use kessler_planners::fleet::realize::FlownMission;
use kessler_planners::scenario::{AnyScenario, ProblemSource};
use kessler_planners::{NamedPlanner, Plan, Problem};
use kessler_trajectory::export::{DEFAULT_STEP_S, ExportFormat, ExportMeta, export};
use kessler_trajectory::fleet_view::{FleetViewPlan, fleet_view_html};
use kessler_trajectory::trajectory::{MissionEvent, Trajectory, flown_events};
use kessler_trajectory::view::{ViewPlan, view_html};

use crate::cmd_plan::load_scenario;
use crate::output::write_atomic_str;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A plan file: the JSON of `kessler plan --json` (every plan in it can be shown), or a
    /// folder of fleet mission files (`kessler fleet solve`'s). Or give --scenario with
    /// --planner instead.
    pub plan: Option<PathBuf>,
    /// Scenario file: planned now with --planner; with PLAN.json, the scenario its plans were
    /// made on (for files without their scenario).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Planner(s) to run on --scenario, as `plan --planner` takes them (comma-separated; the
    /// page switches between them) [default: greedy; fleet-greedy for a fleet scenario].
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

/// The plans of a view or an export: read from a file or a folder, or made now.
// One value per command: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
enum Shown {
    Legs(PlanFile),
    Fleet {
        problem: Problem,
        /// Each plan's label and its missions' events.
        plans: Vec<(String, Vec<Vec<MissionEvent>>)>,
    },
}

impl Shown {
    fn planners(&self) -> Vec<&str> {
        match self {
            Self::Legs(f) => f.plans.iter().map(|p| p.planner.as_str()).collect(),
            Self::Fleet { plans, .. } => plans.iter().map(|p| p.0.as_str()).collect(),
        }
    }
}

/// The plans of `path`: a fleet folder, or a plan file of any kind (`scenario` replacing its
/// own).
fn read_shown(path: &Path, scenario: Option<&Path>) -> Result<Shown> {
    if path.is_dir() {
        if scenario.is_some() {
            bail!(
                "{}: a fleet folder holds its problem (problem.json); --scenario is for plan files",
                path.display()
            );
        }
        let folder = kessler_fleet::folder::read_fleet_folder(path)?;
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        return Ok(Shown::Fleet {
            problem: folder.problem,
            plans: vec![(name, folder.missions)],
        });
    }
    let scenario = scenario.map(AnyScenario::load).transpose()?;
    Ok(match read_any_plan_file(path, scenario)? {
        AnyPlanFile::Legs(file) => Shown::Legs(file),
        AnyPlanFile::Fleet(file) => {
            let plans = file
                .plans
                .iter()
                .map(|p| (p.planner.clone(), events_of(&file.problem, &p.missions)))
                .collect();
            Shown::Fleet {
                problem: file.problem,
                plans,
            }
        }
    })
}

/// Plans `scenario_path` now with every planner of `spec`.
fn planned_now(scenario_path: &Path, spec: Option<&str>, args: &ViewArgs) -> Result<Shown> {
    if let AnyScenario::Fleet(fleet) = AnyScenario::load(scenario_path)? {
        return fleet_planned_now(&fleet, spec.unwrap_or("fleet-greedy"), args);
    }
    let spec = spec.unwrap_or("greedy");
    let scenario = load_scenario(scenario_path)?;
    let planners =
        crate::planner_spec::build_list(spec, args.policy.as_deref(), scenario.objective())?;
    let problem = scenario.problem()?;
    let plans = each_planned(&scenario, &planners, args.seed, |label, plan| {
        let stops: Vec<_> = plan.stops.iter().map(|s| s.0).collect();
        let flight = problem.fly(&stops, true)?;
        Ok(kessler_planfile::file::FlownPlan {
            planner: label.to_string(),
            stops,
            flight,
        })
    })?;
    Ok(Shown::Legs(PlanFile {
        scenario,
        problem,
        plans,
    }))
}

/// A fleet scenario planned now: each plan's missions flown with every impulse.
fn fleet_planned_now(
    fleet: &kessler_planners::scenario::FleetScenario,
    spec: &str,
    args: &ViewArgs,
) -> Result<Shown> {
    let planners = crate::planner_spec::build_list(
        spec,
        args.policy.as_deref(),
        kessler_planners::Objective::MinCost,
    )?;
    let problem = fleet.problem()?;
    let plans = each_planned(fleet, &planners, args.seed, |label, plan| {
        let stops = kessler_planners::fleet::fleet_stops(&plan.stops);
        let missions = problem.fly_fleet_missions(&stops)?;
        Ok((label.to_string(), events_of(&problem, &missions)))
    })?;
    Ok(Shown::Fleet { problem, plans })
}

/// Each planner run on `scenario`, its plan made into what the page shows by `show`; a planner
/// that fails is left out with a warning, and none left is an error.
fn each_planned<S: ProblemSource + ?Sized, T>(
    scenario: &S,
    planners: &[NamedPlanner],
    seed: u64,
    mut show: impl FnMut(&str, Plan) -> Result<T>,
) -> Result<Vec<T>> {
    let mut shown = Vec::new();
    for NamedPlanner { label, planner, .. } in planners {
        match kessler_eval::run_planner(scenario, planner.as_ref(), seed) {
            Ok((plan, _)) => shown.push(show(label, plan)?),
            Err(e) => eprintln!("warning: {label}: {e:#} (left out of the page)"),
        }
    }
    if shown.is_empty() {
        bail!("no plan to show: every planner failed");
    }
    Ok(shown)
}

/// A fleet plan's missions as the events the page and the exports draw.
fn events_of(problem: &Problem, missions: &[FlownMission]) -> Vec<Vec<MissionEvent>> {
    missions.iter().map(|m| flown_events(problem, m)).collect()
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
    refuse_mission_file_in_folder(&args.out, &inputs)?;
    let (shown, source) = match (&args.plan, &args.scenario, &args.planner) {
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
            (
                read_shown(plan, scenario.as_deref())?,
                plan.display().to_string(),
            )
        }
        (None, Some(scenario), planner) => (
            planned_now(scenario, planner.as_deref(), args)?,
            scenario.display().to_string(),
        ),
        (None, None, _) => bail!(
            "nothing to show: give a plan file (kessler view PLAN.json --out F.html), a fleet folder (kessler view DIR --out F.html) or a scenario (kessler view --scenario F --planner P --out F.html)"
        ),
    };
    let title = args.title.clone().unwrap_or_else(|| {
        let name = Path::new(&source)
            .file_name()
            .map_or_else(|| source.clone(), |n| n.to_string_lossy().into_owned());
        format!("kessler view — {name}")
    });
    let (html, count) = match &shown {
        Shown::Legs(file) => legs_page(file, &source, &title)?,
        Shown::Fleet { problem, plans } => {
            let plans: Vec<FleetViewPlan> = plans
                .iter()
                .map(|(planner, missions)| FleetViewPlan { planner, missions })
                .collect();
            let html = fleet_view_html(problem, &plans, &title)
                .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
            (html, plans.len())
        }
    };
    write_atomic_str(&args.out, &html)?;
    eprintln!(
        "wrote {} ({count} plan{}, {:.0} kB): open it in a browser",
        args.out.display(),
        if count == 1 { "" } else { "s" },
        html.len() as f64 / 1000.0
    );
    Ok(())
}

/// The page of a tour's or a campaign's plans: those with legs.
fn legs_page(file: &PlanFile, source: &str, title: &str) -> Result<(String, usize)> {
    for p in file.plans.iter().filter(|p| p.flight.stops.is_empty()) {
        eprintln!("note: plan {} has no legs: left out of the page", p.planner);
    }
    let plans: Vec<ViewPlan> = file
        .plans
        .iter()
        .filter(|p| !p.flight.stops.is_empty())
        .map(|p| ViewPlan {
            planner: &p.planner,
            flight: &p.flight,
        })
        .collect();
    if plans.is_empty() {
        bail!("{source}: no plan has a leg: there is nothing to draw");
    }
    let html = view_html(&file.scenario, &file.problem, &plans, title)
        .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    Ok((html, plans.len()))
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
    /// A plan file: the JSON of `kessler plan --json`, or a folder of fleet mission files
    /// (`kessler fleet solve`'s: one OEM segment list and one CZML object per spacecraft).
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

/// An output named like a mission file (`mission-NN.txt`) inside a fleet folder that is read
/// is refused: the folder would then hold a "mission" that `fleet check` cannot read.
fn refuse_mission_file_in_folder(out: &Path, inputs: &[&Path]) -> Result<()> {
    let mission_like = kessler_fleet::check::is_mission_file(out);
    if let Some(dir) = inputs
        .iter()
        .find(|i| mission_like && i.is_dir() && kessler_io::lies_under(out, i))
    {
        anyhow::bail!(
            "--out {}: a mission file's name inside the fleet folder {} that is read; write \
             elsewhere, or under another name",
            out.display(),
            dir.display()
        );
    }
    Ok(())
}

pub fn run_export(args: &ExportArgs) -> Result<()> {
    // Before any reading: a bad step is the first thing said.
    kessler_trajectory::export::check_step(args.step_s)?;
    let mut inputs: Vec<&Path> = vec![&args.plan];
    inputs.extend(args.scenario.as_deref());
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    refuse_mission_file_in_folder(&args.out, &inputs)?;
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
    let shown = read_shown(&args.plan, args.scenario.as_deref())?;
    let index = choose_plan(&shown.planners(), args.planner.as_deref(), &args.plan)?;
    let planner = shown.planners()[index].to_string();
    let at =
        |e: &dyn std::fmt::Display| anyhow::anyhow!("{} ({planner}): {e}", args.plan.display());
    let (problem, trajectory) = match &shown {
        Shown::Legs(file) => (
            &file.problem,
            Trajectory::new(&file.problem, &file.plans[index].flight.stops).map_err(|e| at(&e))?,
        ),
        Shown::Fleet { problem, plans } => (
            problem,
            Trajectory::fleet(problem, &plans[index].1).map_err(|e| at(&e))?,
        ),
    };
    let source = args.plan.display().to_string();
    let meta = ExportMeta {
        planner: &planner,
        source: &source,
    };
    let text = export(format, problem, &trajectory, &meta, args.step_s).map_err(|e| at(&e))?;
    write_atomic_str(&args.out, &text)?;
    eprintln!(
        "wrote {} ({} of {planner}, {} segments, {:.0} kB)",
        args.out.display(),
        format!("{:?}", args.format).to_lowercase(),
        trajectory.segments().len(),
        text.len() as f64 / 1000.0
    );
    Ok(())
}

/// Which plan of `path` `--planner` names: by label, or by 1-based position; the first when
/// it names none.
fn choose_plan(names: &[&str], want: Option<&str>, path: &Path) -> Result<usize> {
    let Some(want) = want else {
        if names.len() > 1 {
            eprintln!(
                "note: {} holds {} plans ({}); exporting the first, {} (choose with --planner)",
                path.display(),
                names.len(),
                names.join(", "),
                names[0]
            );
        }
        return Ok(0);
    };
    let named: Vec<usize> = (0..names.len()).filter(|&i| names[i] == want).collect();
    let numbered = want
        .parse::<usize>()
        .ok()
        .filter(|k| (1..=names.len()).contains(k));
    match (named.as_slice(), numbered) {
        ([i], None) => Ok(*i),
        ([], Some(k)) => Ok(k - 1),
        ([i], Some(k)) if *i == k - 1 => Ok(*i),
        ([_], Some(k)) => bail!(
            "--planner {want}: ambiguous in {}: a plan is named {want:?} and another is plan {k}",
            path.display()
        ),
        ([_, ..], _) => bail!(
            "--planner {want}: {} holds {} plans of that name; choose one by its position (1 to {})",
            path.display(),
            named.len(),
            names.len()
        ),
        ([], None) => bail!(
            "--planner {want}: {} holds no such plan; it holds {} (or give a position, 1 to {})",
            path.display(),
            names.join(", "),
            names.len()
        ),
    }
}
