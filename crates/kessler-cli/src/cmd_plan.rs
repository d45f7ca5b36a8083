//! `kessler scenario sample`, `kessler plan` and `kessler score`.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::{Args, Subcommand};
use kessler_orbits::NoradId;
use kessler_orbits::time::format_utc;
use kessler_planfile::{PlanFrame, PlanJson};
use kessler_planners::scenario::{
    AnyScenario, FleetScenario, Mission, ModelSpec, Scenario, SequenceError, SplitName,
    sample_scenarios, sampling::DEFAULT_SPLIT_SEED, split_objects,
};
use kessler_planners::{Dest, NamedPlanner};
use serde::Serialize;

use crate::catalog_source::{CatalogArgs, resolve_catalog};
use crate::mission_args::MissionArgs;
use crate::model_args::ModelArgs;
use crate::output::{emit, emit_json};
use crate::plan_print::{emit_plans_json_text, legs_table, report_failures};

#[derive(Subcommand, Debug)]
pub enum ScenarioCommand {
    /// Draw scenarios from one split of a catalog (SPEC §5: 70/15/15 split, t0 in the 4 days
    /// after the median epoch) and write them as JSON files.
    Sample(SampleArgs),
}

#[derive(Args, Debug)]
pub struct SampleArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Which split to draw objects from: train, test or eval.
    #[arg(long, default_value = "eval")]
    pub split: String,
    /// Number of scenarios.
    #[arg(long, default_value_t = 100)]
    pub count: usize,
    /// Objects per scenario.
    #[arg(long, visible_alias = "size", default_value_t = 10)]
    pub objects: usize,
    /// Seed of the scenario draws.
    #[arg(long, visible_alias = "seed", default_value_t = 1)]
    pub scenario_seed: u64,
    /// Seed of the 70/15/15 object split (the reference experiment's by default).
    #[arg(long, default_value_t = DEFAULT_SPLIT_SEED)]
    pub split_seed: u64,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Fleet scenarios instead (objective min-cost): subsets of --objects targets of a fleet
    /// problem — `gtoc9` (built in), a GTOC9-format debris file, or a catalogue (TLE, 3LE,
    /// OMM) whose objects move by SGP4 — with its rules, spacecraft and cost.
    #[arg(long, value_name = "PROBLEM", conflicts_with = "catalog")]
    pub problem: Option<String>,
    /// A catalogue fleet problem's window, days from the day after its newest element set.
    #[arg(long, default_value_t = 730.0, requires = "problem")]
    pub window_days: f64,
    /// Output directory (scenario-000.json, scenario-001.json, …).
    #[arg(long)]
    pub out: PathBuf,
    /// Write into an output directory that already holds scenario files (they are replaced).
    #[arg(long)]
    pub force: bool,
}

pub fn run_scenario(command: &ScenarioCommand) -> Result<()> {
    match command {
        ScenarioCommand::Sample(a) => sample(a),
    }
}

fn sample(args: &SampleArgs) -> Result<()> {
    if args.count == 0 {
        bail!("--count must be at least 1 (0 scenarios would write nothing)");
    }
    if args.out.exists() && !args.out.is_dir() {
        bail!(
            "--out {} is a file: scenario sample writes a folder of scenario files; choose a \
             folder",
            args.out.display()
        );
    }
    let model = args.model.spec()?;
    let mission = args.mission.mission()?;
    if !args.force
        && let Ok(files) = kessler_eval::scenario_files(&args.out)
    {
        bail!(
            "{} already holds {} scenario file(s); give --force to replace them, or another --out",
            args.out.display(),
            files.len()
        );
    }
    if args.force {
        // Earlier scenario files beyond this run's count would otherwise stay and mix in.
        for f in kessler_eval::scenario_files(&args.out).unwrap_or_default() {
            let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if stem.starts_with("scenario-") {
                std::fs::remove_file(&f)
                    .map_err(|e| anyhow!("cannot remove {}: {e}", f.display()))?;
            }
        }
    }
    if let Some(problem) = &args.problem {
        let source = kessler_planners::fleet::FleetSource::new(problem, args.window_days);
        return crate::cmd_plan_fleet::sample(
            &source,
            (args.count, args.objects),
            args.scenario_seed,
            &args.out,
        );
    }
    write_samples(
        &args.catalog,
        &args.split,
        (args.count, args.objects),
        (args.scenario_seed, args.split_seed),
        &model,
        mission,
        &args.out,
    )
}

fn write_samples(
    catalog_args: &CatalogArgs,
    split: &str,
    (count, size): (usize, usize),
    (seed, split_seed): (u64, u64),
    model: &ModelSpec,
    mission: Option<Mission>,
    out: &Path,
) -> Result<()> {
    let split_name: SplitName = split.parse().map_err(|e: String| anyhow!(e))?;
    let catalog = resolve_catalog(catalog_args)?;
    let split_sets = split_objects(&catalog, split_seed);
    let pool = split_sets.get(split_name);
    let mut scenarios = sample_scenarios(&catalog, pool, count, size, model, seed)?;
    if let Some(m) = mission {
        scenarios = scenarios
            .into_iter()
            .map(|s| s.with_mission(m, &[]))
            .collect::<Result<_, _>>()?;
    }
    kessler_eval::write_scenarios(out, &scenarios)?;
    eprintln!(
        "wrote {} scenarios of {size} objects from the {split} split ({} of {} objects: train {}, test {}, eval {}) to {}",
        scenarios.len(),
        pool.len(),
        catalog.objects.len(),
        split_sets.train.len(),
        split_sets.test.len(),
        split_sets.eval.len(),
        out.display()
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct PlanArgs {
    /// Scenario file (JSON, see `kessler scenario sample`).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Planner(s), comma-separated, or `all`: random, greedy, ga, beam, exact, local, local:NAME;
    /// options as NAME[key=value;…], e.g. ga[population=50;generations=200], beam[width=32],
    /// exact[time_limit_s=10].
    #[arg(long, default_value = "greedy")]
    pub planner: String,
    /// Seed of the randomised planners.
    #[arg(long, visible_alias = "planner-seed", default_value_t = 0)]
    pub seed: u64,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Policy file of the `ppo` planner (`kessler train` writes one) [default: the shipped
    /// policy]; `ppo[policy=FILE]` sets it for one planner.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Draw each plan as a PNG: its timeline and the objects' orbital planes with the visiting
    /// order. The first planner's at FILE.png, the others' beside it (FILE-beam.png, …).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Replace the --plot image if it exists (the scenario is never replaced).
    #[arg(long)]
    pub force: bool,
}

/// Days between t0 and an object's element epoch beyond which a plan warns: SGP4 errors
/// grow to kilometres within a couple of weeks for LEO debris.
pub const STALE_EPOCH_DAYS: f64 = 14.0;

/// Loads a scenario, warning on stderr about objects whose elements are far from its t0.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let scenario = Scenario::load(path)?;
    if let Some(v) = scenario.migrated_from() {
        eprintln!("{}", migration_note(&path.display().to_string(), v));
    }
    let stale = scenario.stale_objects(STALE_EPOCH_DAYS);
    if !stale.is_empty() {
        let list: Vec<String> = stale
            .iter()
            .map(|(n, d)| format!("{n} ({d:+.0} d)"))
            .collect();
        eprintln!(
            "warning: {}: t0 is more than {STALE_EPOCH_DAYS} days from the element epoch of {} \
             object(s), where SGP4 is no longer accurate: {}",
            path.display(),
            stale.len(),
            list.join(", ")
        );
    }
    Ok(scenario)
}

/// The note of a scenario file read from an older format (migrated on read).
pub(crate) fn migration_note(what: &str, version: u32) -> String {
    format!(
        "note: {what}: scenario format version {version}, read as version {} (same meaning; \
         a file written now says version {})",
        kessler_planners::scenario::SCENARIO_VERSION,
        kessler_planners::scenario::SCENARIO_VERSION
    )
}

/// `plan --json`: `{"plans": [...], "errors": [...], "scenario": {...}}` (no `errors` when
/// every planner planned).
/// The scenario rides along, so that `kessler view` and `kessler export` can re-fly the plans
/// from this file alone.
pub(crate) fn emit_plans_json<T: Serialize>(
    plans: &[T],
    errors: &[String],
    scenario: &Scenario,
) -> Result<()> {
    emit_plans_json_text(plans, errors, &scenario.to_json())
}

/// The scenario's header line: objects, epoch, objective and limits, model.
fn header(path: &Path, scenario: &Scenario) -> String {
    // The rules the plans are held to (a tour's model's budget and service time included).
    let m = scenario.rules();
    let parking = scenario.parking();
    let mut limits = String::new();
    if m.dv_budget_km_s.is_finite() {
        limits += &format!(", budget {} km/s", m.dv_budget_km_s);
    }
    if m.horizon_s.is_finite() {
        limits += &format!(", horizon {:.2} d", m.horizon_s / 86_400.0);
    }
    if m.service_s > 0.0 {
        limits += &format!(", service {} s", m.service_s);
    }
    if let Some(r) = m.refuel {
        limits += &format!(", depot {} (refuel {} s)", r.depot, r.refuel_s);
    }
    format!(
        "scenario {} — {} objects, t0 {}, {}{limits}, model {}, parking {:.1} km, i {:.2}°, Ω {:.2}°, u {:.2}°\n",
        path.display(),
        scenario.objects().len(),
        format_utc(&scenario.t0()),
        m.objective,
        scenario.model().name(),
        parking.alt_km,
        parking.inc_deg,
        parking.raan_deg,
        parking.u_deg
    )
}

/// The plans as a table whose columns are the objective's metrics, then every plan's legs.
fn plans_table(plans: &[PlanJson], scenario: &Scenario) -> String {
    let metrics = scenario.objective().metrics();
    let mut text = format!("{:<16} {:>6}", "planner", "visits");
    if metrics.ttr {
        text += &format!(" {:>12}", "TTR_s");
    }
    if metrics.weight {
        text += &format!(" {:>8} {:>8} {:>7}", "weight", "end_d", "refuels");
    }
    text += &format!(
        " {:>14} {:>10} {:>7}  sequence (NORAD)\n",
        "total_dv_km_s", "exec_s", "proven"
    );
    for p in plans {
        let seq: Vec<String> = p.sequence.iter().map(|n| n.to_string()).collect();
        text += &format!(
            "{:<16} {:>6}",
            p.planner.as_deref().unwrap_or("-"),
            p.visits
        );
        if let Some(ttr) = p.ttr_s {
            text += &format!(" {ttr:>12.1}");
        }
        if let Some(w) = p.weight {
            let refuels = p.refuels.unwrap_or(0);
            text += &format!(" {w:>8.3} {:>8.3} {refuels:>7}", p.end_s / 86_400.0);
        }
        let proven = match (p.proven, p.stopped_by) {
            (Some(true), _) => "yes",
            (Some(false), _) | (None, Some(_)) => "no",
            (None, None) => "-",
        };
        text += &format!(
            " {:>14.3} {:>10.4} {proven:>7}  {}\n",
            p.total_dv_km_s,
            p.exec_s.unwrap_or(0.0),
            seq.join(" ")
        );
    }
    for p in plans {
        text += &format!(
            "\n{} legs:\n{}",
            p.planner.as_deref().unwrap_or("-"),
            legs_table(&p.legs)
        );
    }
    text
}

/// The picture of another planner beside `first`: `plan.png` → `plan-beam_width_32_.png`.
fn plot_beside(first: &Path, label: &str) -> PathBuf {
    let stem = first
        .file_stem()
        .map_or_else(|| "plan".into(), |s| s.to_string_lossy().into_owned());
    let name: String = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    first.with_file_name(format!("{stem}-{name}.png"))
}

/// A picture `plot` may be written: a PNG name, not an input (the scenario, a policy or an
/// option's file), not an existing file unless `--force`. Checked before any planning: the
/// pictures are drawn last.
fn check_plot_output(args: &PlanArgs, plot: &Path) -> Result<()> {
    let png = plot
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        bail!(
            "--plot {}: kessler draws PNG images; give a file name ending in .png",
            plot.display()
        );
    }
    let named = crate::planner_spec::option_files(&args.planner);
    let mut inputs: Vec<&Path> = vec![&args.scenario];
    inputs.extend(args.policy.as_deref());
    inputs.extend(named.iter().map(PathBuf::as_path));
    kessler_io::check_output(plot, args.force, &inputs)?;
    Ok(())
}

/// One picture per planner: the first at `--plot` (checked already), the others beside it,
/// each checked as the first was. None without `--plot`.
fn plot_paths<P: ?Sized>(args: &PlanArgs, planners: &[NamedPlanner<P>]) -> Result<Vec<PathBuf>> {
    let Some(first) = &args.plot else {
        return Ok(Vec::new());
    };
    let mut paths = vec![first.clone()];
    for p in planners.iter().skip(1) {
        let path = plot_beside(first, &p.label);
        check_plot_output(args, &path)?;
        paths.push(path);
    }
    Ok(paths)
}

pub fn run_plan(args: &PlanArgs) -> Result<()> {
    if let Some(plot) = &args.plot {
        check_plot_output(args, plot)?;
    }
    if let Some(fleet) = fleet_scenario(&args.scenario)? {
        let ask = crate::cmd_plan_fleet::PlanAsk {
            path: &args.scenario,
            planner: &args.planner,
            policy: args.policy.as_deref(),
            seed: args.seed,
            json: args.json,
            plot: args.plot.is_some(),
        };
        return crate::cmd_plan_fleet::run_plan(&ask, &fleet);
    }
    let scenario = load_scenario(&args.scenario)?;
    let planners = crate::planner_spec::build_list(
        &args.planner,
        args.policy.as_deref(),
        scenario.objective(),
    )?;
    let plots = plot_paths(args, &planners)?;
    let mut outs = Vec::new();
    let mut failures = Vec::new();
    let mut drawn = Vec::new();
    for (
        k,
        NamedPlanner {
            label: name,
            planner,
            ..
        },
    ) in planners.iter().enumerate()
    {
        match kessler_eval::run_planner(&scenario, planner.as_ref(), args.seed) {
            Ok((mut plan, timing)) => {
                outs.push(PlanJson::new(
                    name,
                    &PlanFrame::of_scenario(&scenario),
                    &plan,
                    timing,
                ));
                if let Some(path) = plots.get(k) {
                    plan.planner = name.clone();
                    drawn.push((path.clone(), plan));
                }
            }
            Err(e) => failures.push(format!("{name}: {e:#}")),
        }
    }
    if args.plot.is_some() && drawn.is_empty() {
        bail!("no plan to draw: every planner failed");
    }
    for (path, plan) in &drawn {
        kessler_eval::plan_plot::plot_plan(path, &scenario, plan)?;
        eprintln!("wrote {} ({})", path.display(), plan.planner);
    }
    if args.json {
        emit_plans_json(&outs, &failures, &scenario)?;
    } else {
        let text = header(&args.scenario, &scenario) + "\n" + &plans_table(&outs, &scenario);
        emit(&text)?;
    }
    report_failures(&failures, planners.len())
}

#[derive(Args, Debug)]
pub struct ScoreArgs {
    /// Scenario file (JSON).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Visiting order as NORAD ids separated by spaces or commas (a campaign's may name
    /// `depot` for a refuelling stop).
    #[arg(long)]
    pub sequence: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Score a sequence that visits only some of the objects (a tour's prefix); without it,
    /// a sequence must visit every object of the scenario when its objective does.
    #[arg(long)]
    pub partial: bool,
}

/// The stops of `--sequence`: NORAD ids of the scenario's objects and, in a campaign, `depot`.
/// Ids that are not the scenario's are named all at once.
fn parse_stops(text: &str, scenario: &Scenario, path: &Path) -> Result<Vec<Dest>> {
    let mut stops = Vec::new();
    let mut unknown = Vec::new();
    for s in text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
    {
        if s.eq_ignore_ascii_case("depot") {
            stops.push(Dest::Depot);
            continue;
        }
        let n: NoradId = s
            .parse()
            .map_err(|_| anyhow!("--sequence: {s:?} is neither a NORAD id nor `depot`"))?;
        match scenario.objects().iter().position(|o| o.norad == n) {
            Some(i) => stops.push(Dest::Object(i)),
            None => unknown.push(n),
        }
    }
    match unknown.first() {
        None => Ok(stops),
        Some(n) if !scenario.objective().visits_all() => {
            bail!("--sequence: NORAD {n} is not a candidate of this campaign")
        }
        Some(_) => bail!(
            "--sequence {} ({})",
            SequenceError::Unknown(unknown),
            path.display()
        ),
    }
}

/// The fleet scenario at `path`, if the file is one (`"kind": "fleet"`).
pub(crate) fn fleet_scenario(path: &Path) -> Result<Option<FleetScenario>> {
    match AnyScenario::load(path)? {
        AnyScenario::Fleet(f) => Ok(Some(f)),
        AnyScenario::Legs(_) => Ok(None),
    }
}

pub fn run_score(args: &ScoreArgs) -> Result<()> {
    if let Some(fleet) = fleet_scenario(&args.scenario)? {
        return crate::cmd_plan_fleet::run_score(
            &args.scenario,
            (&args.sequence, args.partial, args.json),
            &fleet,
        );
    }
    let scenario = load_scenario(&args.scenario)?;
    let stops = parse_stops(&args.sequence, &scenario, &args.scenario)?;
    // A visiting order is checked as a whole first, so that its message names every problem.
    let ids: Vec<NoradId> = stops
        .iter()
        .filter_map(|d| match d {
            Dest::Object(i) => Some(scenario.objects()[*i].norad),
            Dest::Depot | Dest::Launch => None,
        })
        .collect();
    let partial = args.partial || !scenario.objective().visits_all();
    if ids.is_empty() && scenario.objective().visits_all() {
        bail!("--sequence {}", SequenceError::Empty);
    }
    if !ids.is_empty() {
        scenario.order_of(&ids, partial).map_err(|e| match e {
            SequenceError::Missing { .. } => {
                anyhow!("--sequence {e}; give --partial to score an incomplete tour")
            }
            e => anyhow!("--sequence {e} ({})", args.scenario.display()),
        })?;
    }
    let problem = scenario.problem()?;
    let flight = problem.fly(&stops, partial).map_err(|e| {
        anyhow!(
            "--sequence does not fly under the scenario's rules ({}): {e}",
            scenario.objective()
        )
    })?;
    let out = PlanJson::scored(&PlanFrame::of_scenario(&scenario), &flight);
    if args.json {
        return emit_json(&out);
    }
    let mut text = header(&args.scenario, &scenario);
    text += &format!(
        "{} of {} objects visited, Δv {:.4} km/s, last arrival {:.3} s ({:.3} d)",
        out.visits,
        out.objects,
        out.total_dv_km_s,
        out.end_s,
        out.end_s / 86_400.0
    );
    if let Some(ttr) = out.ttr_s {
        text += &format!(", TTR {ttr:.3} s");
    }
    if let Some(w) = out.weight {
        text += &format!(", weight {w:.3}, {} refuel(s)", out.refuels.unwrap_or(0));
    }
    text += "\n";
    text += &legs_table(&out.legs);
    emit(&text)
}
