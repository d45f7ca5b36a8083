//! Cluster scale: one evaluation split into `N` shards that run apart (a Slurm job array, a
//! Kubernetes Indexed Job, Ray tasks), each into its own folder, and [`merge_shards`], which
//! joins those folders into the one an unsharded run writes.
//!
//! The grid is scenario `i` of `S` (in [`crate::load_scenarios`] order) × planner `j` of `P`
//! (in the run's order). Cells are numbered planner-major, `c = j·S + i` ([`Shard::cell`]), and
//! shard `K/N` runs the cells with `c mod N == K` ([`Shard::contains`]): shard sizes differ by
//! at most one, and each planner's scenarios are dealt round-robin over all shards, so a slow
//! planner is spread over every shard whatever `P` and `N` are (numbering scenario-major,
//! `i·P + j`, would give shard `K` only planner `K` when `P == N`).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};

use kessler_io::{Fingerprint, IoError, read_csv_rows, to_csv, write_atomic};
use serde_json::Value;

use crate::error::{EvalError, Result};
use crate::evaluate::{
    Evaluation, FAILURE_JOURNAL, FAILURES, FINGERPRINT, JOURNAL, NamedScenario, PLANNER_LABELS,
    RESULTS, SHARD, load_scenarios, remove_dir, scenario_entries, scenario_files, undisturbed,
};
use crate::rows::{FailureRow, ResultRow};

/// One part of a sharded evaluation: shard `index` of `count` (0 ≤ index < count), written
/// and parsed as `K/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`; the message says what is wrong.
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 {
            return Err("N must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "K must be below N (K counts from 0: the shards of {count} are 0/{count} to {}/{count})",
                count - 1
            ));
        }
        Ok(Self { index, count })
    }

    /// Reads `K/N` (`0/4` is the first of four shards); the message says what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let Some((k, n)) = text.trim().split_once('/') else {
            return Err("expected K/N, e.g. 0/4 (the first of 4 shards: K counts from 0)".into());
        };
        let number = |what: &str, s: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| format!("{what} {s:?} is not a whole number (expected K/N, e.g. 0/4)"))
        };
        Self::new(number("K", k)?, number("N", n)?)
    }

    /// Whether grid cell `cell` ([`Shard::cell`]) is this shard's.
    pub fn contains(self, cell: usize) -> bool {
        cell % self.count == self.index
    }

    /// The number of scenario `scenario` × planner `planner` in a grid of `scenarios`
    /// scenarios: planner-major, `planner · scenarios + scenario`.
    pub fn cell(scenario: usize, planner: usize, scenarios: usize) -> usize {
        planner * scenarios + scenario
    }

    /// How many of a grid's `cells` cells this shard runs.
    pub fn size(self, cells: usize) -> usize {
        (cells + self.count - 1 - self.index) / self.count
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::parse(s)
    }
}

/// A shard and where it came from (`--shard`, or the environment variables that gave it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardChoice {
    pub shard: Shard,
    pub source: String,
}

/// Slurm job arrays: this task's index, the number of tasks, and the range's bounds and step.
const SLURM_ARRAY_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
const SLURM_ARRAY_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
const SLURM_ARRAY_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
const SLURM_ARRAY_TASK_MAX: &str = "SLURM_ARRAY_TASK_MAX";
const SLURM_ARRAY_TASK_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// Kubernetes Indexed Jobs: the pod's index (set by Kubernetes) and the number of completions
/// (not set by Kubernetes: the Job's manifest sets it).
const JOB_COMPLETION_INDEX: &str = "JOB_COMPLETION_INDEX";
const JOB_COMPLETION_COUNT: &str = "JOB_COMPLETION_COUNT";

fn invalid(message: String) -> EvalError {
    EvalError::Invalid(message)
}

/// The shard to run: `flag` (the text of `--shard`) when given, else [`shard_from_env`];
/// `None`: the whole grid.
pub fn resolve_shard(
    flag: Option<&str>,
    var: impl Fn(&str) -> Option<String>,
) -> Result<Option<ShardChoice>> {
    match flag {
        Some(text) => {
            let shard = Shard::parse(text).map_err(|e| invalid(format!("--shard {text}: {e}")))?;
            Ok(Some(ShardChoice {
                shard,
                source: "--shard".into(),
            }))
        }
        None => shard_from_env(var),
    }
}

/// The shard the environment gives (`var` looks a variable up), `None` when it gives none:
/// - a Slurm array task: `K = SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` (0 without `_MIN`, so
///   `--array=1-10` works as well as `--array=0-9`) and `N = SLURM_ARRAY_TASK_COUNT`; the
///   array must be one contiguous range (no step, no list);
/// - else a Kubernetes Indexed Job: `K = JOB_COMPLETION_INDEX`, `N = JOB_COMPLETION_COUNT`.
///
/// A variable that is set but not a whole number, or an index without its count, is an error
/// naming the variable.
pub fn shard_from_env(var: impl Fn(&str) -> Option<String>) -> Result<Option<ShardChoice>> {
    let number = |name: &str| -> Result<Option<usize>> {
        match var(name) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| {
                invalid(format!(
                    "{name}={v:?} is not a whole number (it picks the shard of `kessler evaluate`): \
                     fix it, or give --shard K/N or --no-shard"
                ))
            }),
        }
    };
    let chosen = |k: usize, n: usize, source: String| {
        Shard::new(k, n)
            .map(|shard| {
                Some(ShardChoice {
                    shard,
                    source: source.clone(),
                })
            })
            .map_err(|e| invalid(format!("shard {k}/{n} from {source}: {e}")))
    };
    if let Some(id) = number(SLURM_ARRAY_TASK_ID)? {
        let count = number(SLURM_ARRAY_TASK_COUNT)?.ok_or_else(|| {
            invalid(format!(
                "{SLURM_ARRAY_TASK_ID} is set but {SLURM_ARRAY_TASK_COUNT} is not: give --shard K/N"
            ))
        })?;
        let contiguous = "shards need one contiguous array (--array=0-9 or 1-10, no step or \
                          list); give --shard K/N";
        if let Some(step) = number(SLURM_ARRAY_TASK_STEP)?
            && step != 1
        {
            return Err(invalid(format!(
                "{SLURM_ARRAY_TASK_STEP}={step}: {contiguous}"
            )));
        }
        let min = number(SLURM_ARRAY_TASK_MIN)?;
        let base = min.unwrap_or(0);
        if let Some(max) = number(SLURM_ARRAY_TASK_MAX)?
            && (max < base || max - base + 1 != count)
        {
            return Err(invalid(format!(
                "{SLURM_ARRAY_TASK_MIN}={base} to {SLURM_ARRAY_TASK_MAX}={max} is not \
                 {SLURM_ARRAY_TASK_COUNT}={count} tasks: {contiguous}"
            )));
        }
        let Some(k) = id.checked_sub(base) else {
            return Err(invalid(format!(
                "{SLURM_ARRAY_TASK_ID}={id} is below {SLURM_ARRAY_TASK_MIN}={base}"
            )));
        };
        let source = match min {
            Some(m) if m != 0 => format!(
                "{SLURM_ARRAY_TASK_ID}={id} − {SLURM_ARRAY_TASK_MIN}={m}, \
                 {SLURM_ARRAY_TASK_COUNT}={count}"
            ),
            _ => format!("{SLURM_ARRAY_TASK_ID}={id}, {SLURM_ARRAY_TASK_COUNT}={count}"),
        };
        return chosen(k, count, source);
    }
    if let Some(index) = number(JOB_COMPLETION_INDEX)? {
        let count = number(JOB_COMPLETION_COUNT)?.ok_or_else(|| {
            invalid(format!(
                "{JOB_COMPLETION_INDEX} is set but {JOB_COMPLETION_COUNT} is not (Kubernetes sets \
                 only the index): set {JOB_COMPLETION_COUNT} in the Job's env to its completions, \
                 or give --shard K/N"
            ))
        })?;
        let source = format!("{JOB_COMPLETION_INDEX}={index}, {JOB_COMPLETION_COUNT}={count}");
        return chosen(index, count, source);
    }
    Ok(None)
}

/// How [`merge_shards`] works.
#[derive(Debug, Clone, Default)]
pub struct MergeOptions {
    /// Replace an existing, non-empty output folder (an earlier evaluation's).
    pub force: bool,
    /// The scenario folder the shards evaluated (their `--scenarios`), to check every row
    /// against its scenario. Shards that sampled their scenarios carry them (`DIR/scenarios`).
    pub scenarios: Option<PathBuf>,
}

/// A finished merge.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The rows in the unsharded order (scenario, then planner).
    pub evaluation: Evaluation,
    /// The planners' labels in the run's order (for the report).
    pub planners: Vec<String>,
    /// The run's `--disturb` mean, s.
    pub disturb_mean_s: Option<f64>,
    /// The number of shards merged.
    pub shards: usize,
    /// The scenario folder the rows were checked against; `None`: against the grid only.
    pub checked_against: Option<PathBuf>,
    /// Whether the shards' sampled scenarios were copied to `OUT/scenarios`.
    pub scenarios_copied: bool,
    /// The merged folder's fingerprint: the shards' without `shard`.
    pub fingerprint: Fingerprint,
}

/// The folder of sampled scenarios in an evaluation folder (`kessler evaluate` without
/// `--scenarios`).
const SAMPLED: &str = "scenarios";

/// One shard's folder, read.
struct Part {
    dir: PathBuf,
    shard: Shard,
    /// Without `shard`.
    fingerprint: Fingerprint,
}

fn read_part(dir: &Path) -> Result<Part> {
    let d = dir.display();
    if !dir.is_dir() {
        return Err(invalid(format!("{d}: no such folder")));
    }
    let path = dir.join(FINGERPRINT);
    let Some(mut fingerprint) = Fingerprint::load(&path)? else {
        return Err(invalid(format!(
            "{d} has no {FINGERPRINT}: not an evaluation folder, or a shard that has not \
             started; run its `kessler evaluate … --shard K/N`"
        )));
    };
    let shard = match fingerprint.inputs.remove(SHARD) {
        None => {
            return Err(invalid(format!(
                "{d} is an unsharded evaluation (its {FINGERPRINT} names no shard): merge joins \
                 the folders of `kessler evaluate --shard K/N` runs"
            )));
        }
        Some(Value::String(s)) => Shard::parse(&s)
            .map_err(|e| invalid(format!("{}: shard {s:?}: {e}", path.display())))?,
        Some(v) => {
            return Err(invalid(format!(
                "{}: shard {v} is not \"K/N\"",
                path.display()
            )));
        }
    };
    if !dir.join(RESULTS).exists() {
        return Err(invalid(format!(
            "{d} (shard {shard}) is unfinished: it has no {RESULTS} yet; resume it (run its \
             `kessler evaluate … --shard {shard}` again), then merge"
        )));
    }
    Ok(Part {
        dir: dir.to_path_buf(),
        shard,
        fingerprint,
    })
}

/// "shard 2/5 is missing", "shards 2/5 and 4/5 are missing", "shards 1/5, 2/5 and 4/5 …".
fn missing_message(missing: &[usize], n: usize) -> String {
    let names: Vec<String> = missing.iter().map(|k| format!("{k}/{n}")).collect();
    match names.as_slice() {
        [one] => format!("shard {one} is missing"),
        [init @ .., last] => format!("shards {} and {last} are missing", init.join(", ")),
        [] => String::new(),
    }
}

/// The list of strings under `name` in a shard's fingerprint.
fn strings(fingerprint: &Fingerprint, name: &str, path: &Path) -> Result<Vec<String>> {
    let bad = |what: &str| invalid(format!("{}: {name} {what}", path.display()));
    match fingerprint.inputs.get(name) {
        None => Err(bad(
            "is missing (written by an older kessler?): run the shards again with this one",
        )),
        Some(Value::Array(a)) => a
            .iter()
            .map(|v| {
                v.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| bad("holds a non-string"))
            })
            .collect(),
        Some(_) => Err(bad("is not a list")),
    }
}

/// The scenarios of `dir`, which must be the ones the fingerprint names (names and contents).
fn verified_scenarios(dir: &Path, fingerprint: &Fingerprint) -> Result<Vec<NamedScenario>> {
    let scenarios = load_scenarios(dir)?;
    let here = Fingerprint::new().with("scenarios", scenario_entries(&scenarios));
    let there = Fingerprint::new().with("scenarios", fingerprint.inputs.get("scenarios").cloned());
    let changes = here.changes(&there);
    if !changes.is_empty() {
        return Err(invalid(format!(
            "{} does not hold the scenarios the shards evaluated ({}; was: the shards', now: \
             this folder's)",
            dir.display(),
            changes.join("; ")
        )));
    }
    Ok(scenarios)
}

fn bad_row(path: &Path, line: u64, message: String) -> EvalError {
    EvalError::Io(IoError::BadRow {
        path: path.display().to_string(),
        line,
        message,
    })
}

/// `path` made absolute with every existing part's links resolved (the rest need not exist).
fn resolved(path: &Path) -> Result<PathBuf> {
    let unusable = || {
        invalid(format!(
            "{}: not a folder path merge can use",
            path.display()
        ))
    };
    let absolute = std::path::absolute(path).map_err(|_| unusable())?;
    let mut existing = absolute.as_path();
    let mut rest = Vec::new();
    while !existing.exists() {
        rest.push(existing.file_name().ok_or_else(unusable)?);
        existing = existing.parent().ok_or_else(unusable)?;
    }
    let mut p = std::fs::canonicalize(existing).map_err(|_| unusable())?;
    for part in rest.iter().rev() {
        p.push(part);
    }
    Ok(p)
}

/// Refuses an output folder that is, holds or lies inside an input, and an existing non-empty
/// one without `force` (or, even with it, one that is not an evaluation folder). Returns the
/// resolved output path.
fn check_out(out: &Path, dirs: &[PathBuf], force: bool) -> Result<PathBuf> {
    let o = out.display();
    let out_abs = resolved(out)?;
    if out_abs.parent().is_none() || out_abs.file_name().is_none() {
        return Err(invalid(format!("--out {o}: not a folder merge can write")));
    }
    for dir in dirs {
        let Ok(input) = std::fs::canonicalize(dir) else {
            continue; // read_part names it
        };
        if out_abs.starts_with(&input) {
            return Err(invalid(format!(
                "--out {o} is (inside) the shard folder {}: an input is never written into; \
                 merge elsewhere",
                dir.display()
            )));
        }
        if input.starts_with(&out_abs) {
            return Err(invalid(format!(
                "--out {o} holds the shard folder {}: it cannot be replaced; merge elsewhere",
                dir.display()
            )));
        }
    }
    if out_abs.exists() {
        if !out_abs.is_dir() {
            return Err(invalid(format!("--out {o} exists and is not a folder")));
        }
        let empty = std::fs::read_dir(&out_abs)
            .map_err(|e| invalid(format!("cannot read {o}: {e}")))?
            .next()
            .is_none();
        if !empty {
            if !force {
                return Err(invalid(format!(
                    "--out {o} exists and is not empty; give --force to replace it"
                )));
            }
            if !(out_abs.join(FINGERPRINT).exists() || out_abs.join(RESULTS).exists()) {
                return Err(invalid(format!(
                    "--out {o} is not an evaluation folder (no {FINGERPRINT} or {RESULTS}): \
                     --force replaces only an earlier evaluation; merge elsewhere"
                )));
            }
        }
    }
    Ok(out_abs)
}

/// A hidden sibling of `out` (same folder, so a rename moves it into place).
fn sibling(out: &Path, tag: &str) -> PathBuf {
    let name = out
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    out.with_file_name(format!(".{tag}-{}-{name}", std::process::id()))
}

/// Replaces `out` by the finished `staging` folder: the old one is moved aside first and put
/// back if the move fails, so `out` is never half written.
fn move_into_place(staging: &Path, out: &Path) -> Result<()> {
    let old = if out.exists() {
        let old = sibling(out, "replaced");
        remove_dir(&old)?;
        std::fs::rename(out, &old)
            .map_err(|e| invalid(format!("cannot move {} aside: {e}", out.display())))?;
        Some(old)
    } else {
        None
    };
    if let Err(e) = std::fs::rename(staging, out) {
        if let Some(old) = &old {
            let _ = std::fs::rename(old, out);
        }
        let _ = remove_dir(staging);
        return Err(invalid(format!(
            "cannot move {} into place as {}: {e}",
            staging.display(),
            out.display()
        )));
    }
    if let Some(old) = old {
        remove_dir(&old)?;
    }
    Ok(())
}

/// Merges the folders of one sharded evaluation (`kessler evaluate --shard K/N`, every `K`
/// once) into `out`, which then holds what one unsharded run writes: `fingerprint.json` (the
/// shards' without `shard`, so it resumes as that run), the journals, `results.csv` and
/// `failures.csv` in the unsharded order, a copy of the sampled scenarios (`scenarios/`) when
/// the shards sampled them, and whatever `report` writes (it is called on the folder before
/// it is moved into place).
///
/// Refused: a folder without a fingerprint or results (an unfinished shard), an unsharded
/// folder, shards of different `N`, a shard twice or missing, fingerprints that differ in
/// anything but `shard`, rows that are not their shard's cells or do not cover the grid once
/// (and, where the scenarios are at hand, rows that are not possible tours of them); an
/// output folder that is or holds an input, and an existing non-empty one without `force`.
pub fn merge_shards(
    dirs: &[PathBuf],
    out: &Path,
    options: &MergeOptions,
    report: &dyn Fn(&Merged, &Path) -> Result<()>,
) -> Result<Merged> {
    if dirs.is_empty() {
        return Err(invalid("merge needs the shard folders of one run".into()));
    }
    let out_abs = check_out(out, dirs, options.force)?;
    let parts = dirs
        .iter()
        .map(|d| read_part(d))
        .collect::<Result<Vec<_>>>()?;
    let first = &parts[0];
    let n = first.shard.count;
    let mut by_index: BTreeMap<usize, &Part> = BTreeMap::new();
    for p in &parts {
        if p.shard.count != n {
            return Err(invalid(format!(
                "{} is shard {} but {} is shard {}: the shards of one run have one N",
                first.dir.display(),
                first.shard,
                p.dir.display(),
                p.shard
            )));
        }
        if let Some(twin) = by_index.insert(p.shard.index, p) {
            return Err(invalid(format!(
                "shard {} is given twice: {} and {}",
                p.shard,
                twin.dir.display(),
                p.dir.display()
            )));
        }
        let changes = p.fingerprint.changes(&first.fingerprint);
        if !changes.is_empty() {
            return Err(invalid(format!(
                "{a} and {b} are shards of different runs (from {a} to {b}: {})",
                changes.join("; "),
                a = first.dir.display(),
                b = p.dir.display(),
            )));
        }
    }
    let missing: Vec<usize> = (0..n).filter(|k| !by_index.contains_key(k)).collect();
    if !missing.is_empty() {
        return Err(invalid(format!(
            "{} (give every shard folder of the run, e.g. `kessler merge runs/shard-* --out …`)",
            missing_message(&missing, n)
        )));
    }
    let parts: Vec<&Part> = by_index.into_values().collect();

    // The grid, from the fingerprint.
    let fingerprint = &parts[0].fingerprint;
    let fp_path = parts[0].dir.join(FINGERPRINT);
    let names = strings(fingerprint, "scenarios", &fp_path)?
        .into_iter()
        .map(|e| {
            e.rsplit_once(" sha256=")
                .map(|(name, _)| name.to_string())
                .ok_or_else(|| {
                    invalid(format!(
                        "{}: scenarios entry {e:?} is not \"NAME sha256=DIGEST\"",
                        fp_path.display()
                    ))
                })
        })
        .collect::<Result<Vec<_>>>()?;
    let labels = strings(fingerprint, PLANNER_LABELS, &fp_path)?;
    let disturb_mean_s = match fingerprint.inputs.get("disturb_mean_s") {
        None | Some(Value::Null) => None,
        Some(v) => Some(v.as_f64().ok_or_else(|| {
            invalid(format!(
                "{}: disturb_mean_s {v} is not a number",
                fp_path.display()
            ))
        })?),
    };
    let index_of = |list: &[String], what: &str| -> Result<HashMap<String, usize>> {
        let mut map = HashMap::new();
        for (i, x) in list.iter().enumerate() {
            if map.insert(x.clone(), i).is_some() {
                return Err(invalid(format!(
                    "{}: {what} {x:?} appears twice",
                    fp_path.display()
                )));
            }
        }
        if map.is_empty() {
            return Err(invalid(format!("{}: no {what}s", fp_path.display())));
        }
        Ok(map)
    };
    let scenario_index = index_of(&names, "scenario")?;
    let planner_index = index_of(&labels, "planner")?;
    let s_count = names.len();
    let cells = s_count * labels.len();

    // The scenarios, where they are at hand.
    let sampled = parts
        .iter()
        .map(|p| p.dir.join(SAMPLED))
        .find(|d| d.is_dir());
    // Sampled scenarios are always checked (they are copied); read once either way.
    let sampled_scenarios = sampled
        .as_ref()
        .map(|d| verified_scenarios(d, fingerprint))
        .transpose()?;
    let checked_against = options.scenarios.clone().or_else(|| sampled.clone());
    let scenarios = match &options.scenarios {
        Some(d) => Some(verified_scenarios(d, fingerprint)?),
        None => sampled_scenarios,
    };

    // Every row: its shard's cell, once, and a possible tour.
    let mut owner: Vec<Option<usize>> = vec![None; cells];
    let mut rows: Vec<((usize, usize), ResultRow)> = Vec::new();
    let mut failures: Vec<((usize, usize), FailureRow)> = Vec::new();
    for (k, part) in parts.iter().enumerate() {
        // Scenario, planner and cell of a row of `path`.
        let locate = |path: &Path, line: u64, scenario: &str, planner: &str| {
            let bad = |message: String| bad_row(path, line, message);
            let i = *scenario_index
                .get(scenario)
                .ok_or_else(|| bad(format!("unknown scenario {scenario:?}")))?;
            let j = *planner_index
                .get(undisturbed(planner))
                .ok_or_else(|| bad(format!("unknown planner {planner:?}")))?;
            let c = Shard::cell(i, j, s_count);
            if !part.shard.contains(c) {
                return Err(bad(format!(
                    "{scenario} / {planner} is not a cell of shard {}",
                    part.shard
                )));
            }
            Ok((i, j, c))
        };
        let path = part.dir.join(RESULTS);
        for (line, r) in read_csv_rows::<ResultRow>(&path)? {
            let (i, j, c) = locate(&path, line, &r.scenario, &r.planner)?;
            let bad = |message: String| bad_row(&path, line, message);
            if undisturbed(&r.planner) != r.planner {
                return Err(bad(format!("unknown planner {:?}", r.planner)));
            }
            if owner[c].is_some() {
                return Err(bad(format!("{} / {} appears twice", r.scenario, r.planner)));
            }
            if let Some(s) = &scenarios {
                r.check(&s[i].scenario).map_err(bad)?;
            }
            owner[c] = Some(k);
            rows.push(((i, j), r));
        }
        let path = part.dir.join(FAILURES);
        if path.exists() {
            let mut disturbed = HashSet::new();
            for (line, f) in read_csv_rows::<FailureRow>(&path)? {
                let (i, j, c) = locate(&path, line, &f.scenario, &f.planner)?;
                let bad = |message: String| bad_row(&path, line, message);
                if undisturbed(&f.planner) != f.planner {
                    // A plan that could not be flown under the disturbance: the plan is a row.
                    if owner[c] != Some(k) || !disturbed.insert(c) {
                        return Err(bad(format!(
                            "{} / {}: no plan of it in {RESULTS}, or given twice",
                            f.scenario, f.planner
                        )));
                    }
                } else if owner[c].is_some() {
                    return Err(bad(format!(
                        "{} / {} has a result already",
                        f.scenario, f.planner
                    )));
                } else {
                    owner[c] = Some(k);
                }
                failures.push(((i, j), f));
            }
        }
    }
    let uncovered: Vec<usize> = (0..cells).filter(|&c| owner[c].is_none()).collect();
    if let Some(&c) = uncovered.first() {
        let part = parts[c % n];
        let more = uncovered.iter().filter(|&&x| x % n == c % n).count() - 1;
        return Err(invalid(format!(
            "{} (shard {}) holds no result for {} / {}{}: resume it (run its `kessler evaluate \
             … --shard {}` again), then merge",
            part.dir.display(),
            part.shard,
            names[c % s_count],
            labels[c / s_count],
            if more > 0 {
                format!(" and {more} more of its runs")
            } else {
                String::new()
            },
            part.shard
        )));
    }
    rows.sort_by_key(|r| r.0);
    failures.sort_by_key(|f| f.0);
    let merged = Merged {
        evaluation: Evaluation {
            rows: rows.into_iter().map(|r| r.1).collect(),
            failures: failures.into_iter().map(|f| f.1).collect(),
        },
        planners: labels,
        disturb_mean_s,
        shards: n,
        checked_against,
        scenarios_copied: sampled.is_some(),
        fingerprint: fingerprint.clone(),
    };

    // Written beside `out`, then moved into place.
    let staging = sibling(&out_abs, "merging");
    remove_dir(&staging)?;
    let write = || -> Result<()> {
        std::fs::create_dir_all(&staging)
            .map_err(|e| invalid(format!("cannot create {}: {e}", staging.display())))?;
        merged.fingerprint.store(&staging.join(FINGERPRINT))?;
        let csv_err = |e: csv::Error| invalid(format!("cannot write CSV: {e}"));
        let results = to_csv(&merged.evaluation.rows).map_err(csv_err)?;
        write_atomic(&staging.join(JOURNAL), results.as_bytes())?;
        write_atomic(&staging.join(RESULTS), results.as_bytes())?;
        if !merged.evaluation.failures.is_empty() {
            let failed = to_csv(&merged.evaluation.failures).map_err(csv_err)?;
            write_atomic(&staging.join(FAILURE_JOURNAL), failed.as_bytes())?;
            write_atomic(&staging.join(FAILURES), failed.as_bytes())?;
        }
        if let Some(src) = &sampled {
            for file in scenario_files(src)? {
                let bytes = std::fs::read(&file).map_err(|source| IoError::Io {
                    path: file.display().to_string(),
                    source,
                })?;
                let name = file.file_name().unwrap_or_default();
                write_atomic(&staging.join(SAMPLED).join(name), &bytes)?;
            }
        }
        report(&merged, &staging)
    };
    if let Err(e) = write() {
        let _ = remove_dir(&staging);
        return Err(e);
    }
    move_into_place(&staging, &out_abs)?;
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    }

    fn chosen(vars: &[(&str, &str)]) -> Option<(String, String)> {
        shard_from_env(env(vars))
            .unwrap()
            .map(|c| (c.shard.to_string(), c.source))
    }

    fn error(vars: &[(&str, &str)]) -> String {
        shard_from_env(env(vars)).unwrap_err().to_string()
    }

    #[test]
    fn parse_and_display() {
        assert_eq!(Shard::parse("2/5"), Ok(Shard { index: 2, count: 5 }));
        assert_eq!(Shard::parse(" 0/1 ").unwrap().to_string(), "0/1");
        assert_eq!("1/3".parse::<Shard>().unwrap().to_string(), "1/3");
        for (text, needle) in [
            ("0/0", "N must be at least 1"),
            ("3/3", "K must be below N"),
            ("x/2", "K \"x\" is not a whole number"),
            ("1/y", "N \"y\" is not a whole number"),
            ("-1/2", "is not a whole number"),
            ("2", "expected K/N"),
            ("", "expected K/N"),
        ] {
            let e = Shard::parse(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
        }
        let e = resolve_shard(Some("3/3"), |_| None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--shard 3/3: K must be below N"), "{e}");
    }

    #[test]
    fn cells_are_dealt_round_robin_planner_major() {
        // 4 scenarios × 3 planners over 3 shards: every cell once, sizes 4/4/4.
        let (s, p, n) = (4, 3, 3);
        let mut seen = vec![0; s * p];
        for k in 0..n {
            let shard = Shard::new(k, n).unwrap();
            let mine: Vec<usize> = (0..s * p).filter(|&c| shard.contains(c)).collect();
            assert_eq!(mine.len(), shard.size(s * p));
            for c in mine {
                seen[c] += 1;
            }
        }
        assert!(seen.iter().all(|&x| x == 1));
        assert_eq!(Shard::cell(1, 2, 4), 9);
        // Two planners over ten shards: each shard gets both planners (scenario-major numbering
        // would give the even shards only the first planner).
        let s = 20;
        for k in 0..10 {
            let shard = Shard::new(k, 10).unwrap();
            for j in 0..2 {
                assert_eq!(
                    (0..s)
                        .filter(|&i| shard.contains(Shard::cell(i, j, s)))
                        .count(),
                    2
                );
            }
        }
        // Sizes differ by at most one; a shard can be empty.
        let sizes: Vec<usize> = (0..5).map(|k| Shard::new(k, 5).unwrap().size(12)).collect();
        assert_eq!(sizes, [3, 3, 2, 2, 2]);
        assert_eq!(Shard::new(12, 13).unwrap().size(12), 0);
    }

    #[test]
    fn the_environment_gives_the_shard() {
        assert_eq!(chosen(&[]), None);
        assert_eq!(
            chosen(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "10")
            ]),
            Some((
                "3/10".into(),
                "SLURM_ARRAY_TASK_ID=3, SLURM_ARRAY_TASK_COUNT=10".into()
            ))
        );
        // A Slurm array from 1 (--array=1-10).
        let one_based = [
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "10"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "10"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        let (shard, source) = chosen(&one_based).unwrap();
        assert_eq!(shard, "0/10");
        assert!(source.contains("SLURM_ARRAY_TASK_MIN=1"), "{source}");
        let mut last = one_based;
        last[0].1 = "10";
        assert_eq!(chosen(&last).unwrap().0, "9/10");
        // Kubernetes; Slurm wins when both are set.
        let k8s = [("JOB_COMPLETION_INDEX", "2"), ("JOB_COMPLETION_COUNT", "5")];
        assert_eq!(chosen(&k8s).unwrap().0, "2/5");
        let both = [k8s[0], k8s[1], one_based[0], one_based[1], one_based[2]];
        assert_eq!(chosen(&both).unwrap().0, "0/10");
        // An explicit --shard wins, and the environment is not even read.
        let broken = [("SLURM_ARRAY_TASK_ID", "x")];
        let c = resolve_shard(Some("1/4"), env(&broken)).unwrap().unwrap();
        assert_eq!(
            (c.shard.to_string(), c.source.as_str()),
            ("1/4".into(), "--shard")
        );
    }

    #[test]
    fn bad_environments_are_errors_naming_the_variable() {
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID=\"x\" is not a whole number"),
            "{e}"
        );
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "four"),
        ]);
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT=\"four\""), "{e}");
        let e = error(&[("SLURM_ARRAY_TASK_ID", "1")]);
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT is not"), "{e}");
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert!(e.contains("shard 4/4 from SLURM_ARRAY_TASK_ID=4"), "{e}");
        assert!(e.contains("K must be below N"), "{e}");
        // --array=0-20:2 and --array=1,3,5 are not one contiguous range.
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "11"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ]);
        assert!(
            e.contains("SLURM_ARRAY_TASK_STEP=2") && e.contains("contiguous"),
            "{e}"
        );
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "5"),
        ]);
        assert!(e.contains("contiguous"), "{e}");
        let e = error(&[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert!(e.contains("below SLURM_ARRAY_TASK_MIN=1"), "{e}");
        let e = error(&[("JOB_COMPLETION_INDEX", "0")]);
        assert!(e.contains("JOB_COMPLETION_COUNT is not"), "{e}");
        let e = error(&[("JOB_COMPLETION_INDEX", ""), ("JOB_COMPLETION_COUNT", "3")]);
        assert!(e.contains("JOB_COMPLETION_INDEX=\"\""), "{e}");
        let e = error(&[("JOB_COMPLETION_INDEX", "3"), ("JOB_COMPLETION_COUNT", "3")]);
        assert!(e.contains("K must be below N"), "{e}");
    }

    #[test]
    fn missing_shards_are_named() {
        assert_eq!(missing_message(&[2], 5), "shard 2/5 is missing");
        assert_eq!(
            missing_message(&[2, 4], 5),
            "shards 2/5 and 4/5 are missing"
        );
        assert_eq!(
            missing_message(&[1, 2, 4], 5),
            "shards 1/5, 2/5 and 4/5 are missing"
        );
    }
}
