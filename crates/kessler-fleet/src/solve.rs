//! `kessler fleet solve` and `kessler fleet refly` as library calls: a campaign planned and
//! flown into a folder of mission files that an interrupted run resumes from.
//!
//! The folder holds `mission-NN.txt` (GTOC9's submission format), `problem.json` (where the
//! problem comes from, for `fleet check`), `scenario.json` (the same problem as a fleet
//! scenario, for `kessler plan` and `score`) and `.fleet/`: `plan.json` (the campaign as
//! planned) and two fingerprints — the plan's (its search inputs) and the flight's (the search
//! inputs and how legs are flown). A plan is reused only with the same search inputs, mission
//! files only with the same flight inputs too; anything else is refused, naming what changed.

use std::path::{Path, PathBuf};

use kessler_io::Fingerprint;
use kessler_planners::fleet::campaign::{
    CampaignError, CampaignEvent, CampaignStore, FlightOptions, fly_campaign, plan_and_fly,
};
use kessler_planners::fleet::planned::{PlannedCampaign, SearchOptions};
use kessler_planners::fleet::realize::FlownMission;
use kessler_planners::fleet::{FleetProblem, FleetSource};
use kessler_planners::scenario::FleetScenario;

use crate::check::mission_files;
use crate::files::{MissionFileError, mission_text};

/// Why a folder could not be solved into.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error("{0}")]
    Io(String),
    #[error(transparent)]
    Files(#[from] MissionFileError),
    #[error("{0}; give --force to start afresh")]
    Changed(String),
    #[error(transparent)]
    Campaign(#[from] CampaignError<String>),
}

fn io(what: &str, path: &Path, e: impl std::fmt::Display) -> SolveError {
    SolveError::Io(format!("{what} {}: {e}", path.display()))
}

/// The most `plan.json` or `problem.json` may hold (GTOC9's plan is about 40 kB).
const MAX_STATE_FILE_BYTES: u64 = 64 << 20;

/// A `fleet solve` folder as a [`CampaignStore`]: the plan in `.fleet/plan.json`, each flown
/// mission as its mission file.
#[derive(Debug)]
pub struct FolderStore {
    out: PathBuf,
    problem: FleetProblem,
    /// Written into each mission file's title.
    command: &'static str,
}

impl FolderStore {
    fn plan_path(&self) -> PathBuf {
        self.out.join(".fleet").join("plan.json")
    }

    fn mission_path(&self, k: usize) -> PathBuf {
        self.out.join(format!("mission-{:02}.txt", k + 1))
    }

    fn remove_missions(&self) -> Result<(), String> {
        let files = mission_files(&self.out).map_err(|e| e.to_string())?;
        for f in files {
            std::fs::remove_file(&f).map_err(|e| format!("removing {}: {e}", f.display()))?;
        }
        Ok(())
    }
}

impl CampaignStore for FolderStore {
    type Error = String;

    fn plan(&mut self) -> Result<Option<PlannedCampaign>, String> {
        let path = self.plan_path();
        if !path.exists() {
            return Ok(None);
        }
        let text = kessler_io::read_text_bounded(&path, MAX_STATE_FILE_BYTES)
            .map_err(|e| format!("reading {e}"))?;
        let plan: PlannedCampaign =
            serde_json::from_str(&text).map_err(|e| format!("reading {}: {e}", path.display()))?;
        plan.check(&self.problem).map_err(|e| {
            format!(
                "{}: {e}: not a plan `kessler fleet` wrote for this problem (--force starts afresh)",
                path.display()
            )
        })?;
        Ok(Some(plan))
    }

    fn keep_plan(&mut self, plan: &PlannedCampaign) -> Result<(), String> {
        let text = serde_json::to_string_pretty(plan).map_err(|e| e.to_string())?;
        kessler_io::write_atomic(&self.plan_path(), text.as_bytes()).map_err(|e| e.to_string())
    }

    fn has_mission(&self, k: usize) -> bool {
        self.mission_path(k).exists()
    }

    fn keep_mission(&mut self, k: usize, of: usize, m: &FlownMission) -> Result<(), String> {
        let title = format!("{}: mission {} of {of}", self.command, k + 1);
        let text = mission_text(&self.problem, m, &title);
        kessler_io::write_atomic(&self.mission_path(k), text.as_bytes()).map_err(|e| e.to_string())
    }

    fn discard(&mut self) -> Result<(), String> {
        self.remove_missions()?;
        let path = self.plan_path();
        std::fs::remove_file(&path).map_err(|e| format!("removing {}: {e}", path.display()))
    }
}

/// What `fleet solve` is asked.
#[derive(Debug, Clone)]
pub struct SolveSpec {
    pub source: FleetSource,
    /// The search settings tried (the campaign of least estimated J is kept).
    pub settings: Vec<SearchOptions>,
    pub flight: FlightOptions,
    pub out: PathBuf,
    /// Start afresh, replacing what the folder holds.
    pub force: bool,
}

/// Plans and flies `spec`'s campaign into its folder, resuming what an earlier run with the
/// same inputs left there. Returns the problem (for the check and the report).
pub fn solve(
    spec: &SolveSpec,
    events: &(dyn Fn(CampaignEvent) + Sync),
) -> Result<FleetProblem, SolveError> {
    // Before anything is read or written: a setting out of range is the first thing said.
    for settings in &spec.settings {
        settings
            .validate()
            .map_err(|e| SolveError::Io(e.to_string()))?;
    }
    refuse_input_in_output(Path::new(&spec.source.problem), &spec.out, "--problem")
        .map_err(SolveError::Io)?;
    let mut problem = spec
        .source
        .load()
        .map_err(|e| SolveError::Io(e.to_string()))?;
    problem.flight = spec.flight.legs;
    let out = &spec.out;
    let state = out.join(".fleet");
    let plan_path = state.join("plan.json");
    let existing = out.is_dir() && (!mission_files(out)?.is_empty() || plan_path.exists());
    let mut store = FolderStore {
        out: out.clone(),
        problem: problem.clone(),
        command: "kessler fleet solve",
    };
    if existing && spec.force {
        store.remove_missions().map_err(SolveError::Io)?;
        if plan_path.exists() {
            std::fs::remove_file(&plan_path).map_err(|e| io("removing", &plan_path, e))?;
        }
    }
    refuse_foreign_files(spec, out)?;
    std::fs::create_dir_all(&state).map_err(|e| io("creating", &state, e))?;
    check_fingerprints(spec, out)?;
    write_json(&out.join("problem.json"), &spec.source)?;
    let scenario =
        FleetScenario::new(problem.clone()).map_err(|e| SolveError::Io(e.to_string()))?;
    kessler_io::write_atomic(&out.join("scenario.json"), scenario.to_json().as_bytes())
        .map_err(|e| io("writing", &out.join("scenario.json"), e))?;
    plan_and_fly(&problem, &spec.settings, &spec.flight, &mut store, events)?;
    Ok(problem)
}

/// An input (`flag`'s file) inside the folder a fleet command writes, replaces and removes
/// files in is refused before anything is written: it could be one of them (a mission file
/// removed by `--force`, a report written over).
pub fn refuse_input_in_output(input: &Path, out: &Path, flag: &str) -> Result<(), String> {
    if input.is_file() && kessler_io::lies_under(input, out) {
        return Err(format!(
            "{flag} {} lies inside the output folder {}, where this command writes, replaces \
             and removes files (mission files, report.md, check.txt, …): move it out, or \
             write elsewhere",
            input.display(),
            out.display()
        ));
    }
    Ok(())
}

/// A refusal to resume, in `solve`'s words (its flag is `--force`, not `--restart`).
fn changed(e: kessler_io::IoError) -> SolveError {
    match e {
        kessler_io::IoError::Mismatch { path, changes } => SolveError::Changed(format!(
            "{path} holds a campaign of other inputs ({changes})"
        )),
        other => SolveError::Changed(other.to_string()),
    }
}

/// Two stages, two fingerprints: the plan depends on the search's inputs, the mission files
/// also on the flight's.
fn check_fingerprints(spec: &SolveSpec, out: &Path) -> Result<(), SolveError> {
    // The problem file by where it is, not how it was spelled (`./cat.tle`, or the same file
    // from another folder, is the same input).
    let mut source = spec.source.clone();
    if Path::new(&source.problem).is_file()
        && let Ok(p) = std::fs::canonicalize(&source.problem)
    {
        source.problem = p.display().to_string();
    }
    let search_fp = Fingerprint::new()
        .with("kessler_version", env!("CARGO_PKG_VERSION"))
        .with("problem", &source)
        .with("problem_sha256", problem_digest(&spec.source.problem)?)
        .with("settings", &spec.settings);
    let flight_fp = search_fp
        .clone()
        .with("polish_evaluations", spec.flight.legs.polish_evaluations)
        .with("impulse_evaluations", spec.flight.legs.impulse_evaluations)
        .with("final_revs", spec.flight.legs.final_revs)
        .with("refine_shifts_days", &spec.flight.refine_shifts_days);
    let state = out.join(".fleet");
    let plan_exists = state.join("plan.json").exists();
    let missions = mission_files(out)?;
    search_fp
        .check_or_store(
            &state.join("fingerprint.json"),
            plan_exists && !spec.force,
            false,
        )
        .map_err(changed)?;
    flight_fp
        .check_or_store(
            &state.join("flight.json"),
            !missions.is_empty() && !spec.force,
            false,
        )
        .map_err(changed)?;
    Ok(())
}

/// Files in `out` that no `fleet solve` of this folder wrote, refused (without `--force`)
/// before anything is created there: mission files with no `.fleet/flight.json` (they cannot
/// be resumed), and in a folder with no `.fleet/` at all, the files a solve writes
/// (problem.json, scenario.json, check.txt, report.md and its figures), which it would
/// replace.
fn refuse_foreign_files(spec: &SolveSpec, out: &Path) -> Result<(), SolveError> {
    if spec.force || !out.is_dir() {
        return Ok(());
    }
    let state = out.join(".fleet");
    let missions = mission_files(out)?;
    if !missions.is_empty() && !state.join("flight.json").exists() {
        let names: Vec<String> = missions
            .iter()
            .take(3)
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        return Err(SolveError::Changed(format!(
            "{} holds mission files ({}{}) that no `fleet solve` of this folder wrote (it has \
             no .fleet/flight.json), so they cannot be resumed",
            out.display(),
            names.join(", "),
            if missions.len() > 3 { ", …" } else { "" }
        )));
    }
    if state.exists() {
        return Ok(());
    }
    let found: Vec<&str> = ["problem.json", "scenario.json", "check.txt"]
        .into_iter()
        .chain(crate::report::REPORT_FILES)
        .filter(|n| out.join(n).exists())
        .collect();
    if found.is_empty() {
        return Ok(());
    }
    Err(SolveError::Changed(format!(
        "{} holds {} that no `fleet solve` wrote (it has no .fleet/), and a solve writes files \
         of those names: write elsewhere",
        out.display(),
        found.join(", ")
    )))
}

/// The problem a folder of mission files records in its `problem.json` (`fleet solve` and
/// `refly` write one), GTOC9 when it has none.
pub fn recorded_source(dir: &Path) -> Result<FleetSource, SolveError> {
    let recorded = dir.join("problem.json");
    if !recorded.exists() {
        return Ok(FleetSource::gtoc9());
    }
    let bytes = kessler_io::read_text_bounded(&recorded, MAX_STATE_FILE_BYTES)
        .map_err(|e| io("reading", &recorded, e.reason()))?;
    let mut source: FleetSource =
        serde_json::from_str(&bytes).map_err(|e| io("reading", &recorded, e))?;
    // Its values are the file's, not flags the user gave: said so.
    let bad = |field: &str, what: String| io("reading", &recorded, format!("{field}: {what}"));
    if source.problem.trim().is_empty() {
        return Err(bad("problem", "empty: it names `gtoc9` or a file".into()));
    }
    if source.first == Some(0) {
        return Err(bad("first", "0: a problem of no targets".into()));
    }
    if let Some(w) = source.window_days
        && !kessler_planners::fleet::source::window_days_in_range(w)
    {
        return Err(bad(
            "window_days",
            format!(
                "{} is not a number of days in (0, 36525]",
                kessler_orbits::display::shown(w)
            ),
        ));
    }
    source.problem = located(&source.problem, dir);
    Ok(source)
}

/// A recorded problem path as found: as written (from here), else relative to the folder or
/// to a folder above it (`solve` records the path it was given, relative to where it ran:
/// often the folder's parent, or the repository's root for a folder inside it).
fn located(problem: &str, dir: &Path) -> String {
    let given = Path::new(problem);
    if problem == "gtoc9" || given.is_absolute() || given.exists() {
        return problem.to_string();
    }
    let Ok(dir) = std::fs::canonicalize(dir) else {
        return problem.to_string();
    };
    dir.ancestors()
        .map(|d| d.join(given))
        .find(|p| p.is_file())
        .map_or_else(|| problem.to_string(), |p| p.display().to_string())
}

/// The content of a problem file, digested: a catalogue edited in place is another problem,
/// though its path is the same. Empty for the built-in problem.
fn problem_digest(problem: &str) -> Result<String, SolveError> {
    let path = Path::new(problem);
    if problem == "gtoc9" || !path.is_file() {
        return Ok(String::new());
    }
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_PROBLEM_FILE_BYTES).read_to_end(&mut bytes))
        .map_err(|e| io("reading", path, e))?;
    Ok(kessler_io::digest_hex(&bytes))
}

/// How much of a problem file the digest reads (a catalogue is refused long before).
const MAX_PROBLEM_FILE_BYTES: u64 = 1 << 30;

fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), SolveError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| io("writing", path, e))?;
    kessler_io::write_atomic(path, text.as_bytes()).map_err(|e| io("writing", path, e))
}

/// Flies a published campaign's plan (its debris order and epochs) into `out` as mission
/// files: every mission flown even where it needs more propellant than the spacecraft
/// carries (the checker then says so, and J stays comparable). `Err` names a leg that could
/// not be flown.
pub fn refly(
    problem: &FleetProblem,
    plan: &PlannedCampaign,
    flight: &FlightOptions,
    out: &Path,
    force: bool,
    events: &(dyn Fn(CampaignEvent) + Sync),
) -> Result<(), SolveError> {
    let mut uncapped = problem.clone();
    uncapped.mass.max_propellant_kg = f64::INFINITY;
    uncapped.flight = flight.legs;
    let mut store = FolderStore {
        out: out.to_path_buf(),
        problem: uncapped.clone(),
        // The title `fleet solve` has always written, refly included: the files stay the same.
        command: "kessler fleet solve",
    };
    if out.is_dir() && !mission_files(out)?.is_empty() {
        if !force {
            return Err(SolveError::Io(format!(
                "{} holds mission files; give --force to replace them",
                out.display()
            )));
        }
        store.remove_missions().map_err(SolveError::Io)?;
    }
    std::fs::create_dir_all(out).map_err(|e| io("creating", out, e))?;
    write_json(&out.join("problem.json"), &FleetSource::gtoc9())?;
    match fly_campaign(&uncapped, plan, flight, &mut store, events)? {
        None => Ok(()),
        Some(why) => Err(SolveError::Io(why.to_string())),
    }
}
