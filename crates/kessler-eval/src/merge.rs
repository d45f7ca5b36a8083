//! [`merge_shards`]: the folders of one evaluation's shards ([`crate::Shard`]) joined into the
//! one an unsharded run writes.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use kessler_io::{Fingerprint, IoError, read_csv_rows, to_csv, write_atomic};
use serde_json::Value;

use crate::error::{EvalError, Result};
use crate::evaluate::{
    Evaluation, FAILURE_JOURNAL, FAILURES, FINGERPRINT, JOURNAL, NamedScenario, PLANNER_LABELS,
    RESULTS, SHARD, load_scenarios, remove_dir, scenario_entries, scenario_files, undisturbed,
};
use crate::rows::{FailureRow, ResultRow};
use crate::shard::Shard;

fn invalid(message: String) -> EvalError {
    EvalError::Invalid(message)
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
    /// The scenarios the rows were checked against (`--scenarios`, or those the shards
    /// sampled), for the report's 3D view.
    pub scenarios: Option<Vec<NamedScenario>>,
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
                "--out {o} is (inside) the input folder {}: an input is never written into; \
                 merge elsewhere",
                dir.display()
            )));
        }
        if input.starts_with(&out_abs) {
            return Err(invalid(format!(
                "--out {o} holds the input folder {}: it cannot be replaced; merge elsewhere",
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
            if let Some(name) = foreign_entry(out, &out_abs)? {
                return Err(invalid(format!(
                    "--out {o} holds {name}, which no evaluation writes: --force would delete \
                     it with the folder; merge elsewhere"
                )));
            }
        }
    }
    Ok(out_abs)
}

/// The first entry (by name) of the evaluation folder `out_abs` (given as `out`) that no
/// evaluation writes, if any.
fn foreign_entry(out: &Path, out_abs: &Path) -> Result<Option<String>> {
    let o = out.display();
    // --force replaces the whole folder: only what an evaluation writes may be in it
    // (its fingerprint, tables, summaries, figures, report and sampled scenarios);
    // anything else — scenario files, notes, folders of the user's — would be lost.
    let foreign = std::fs::read_dir(out_abs)
        .map_err(|e| invalid(format!("cannot read {o}: {e}")))?
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            let written = if is_dir {
                name == "scenarios"
            } else {
                name == FINGERPRINT
                    || [".csv", ".md", ".png", ".svg", ".html"]
                        .iter()
                        .any(|x| name.ends_with(x))
            };
            !written
        })
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .min();
    // And its scenarios/ holds only the scenario files an evaluation samples.
    let scenarios = out_abs.join("scenarios");
    let foreign = foreign.or_else(|| {
        let entries = std::fs::read_dir(&scenarios).ok()?;
        entries
            .filter_map(|e| e.ok())
            .filter(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                !(e.file_type().is_ok_and(|t| t.is_file())
                    && name.starts_with("scenario-")
                    && name.ends_with(".json"))
            })
            .map(|e| format!("scenarios/{}", e.file_name().to_string_lossy()))
            .min()
    });
    Ok(foreign)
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
    let mut inputs = dirs.to_vec();
    inputs.extend(options.scenarios.clone());
    let out_abs = check_out(out, &inputs, options.force)?;
    let parts = dirs
        .iter()
        .map(|d| read_part(d))
        .collect::<Result<Vec<_>>>()?;
    let parts = one_run(&parts)?;
    let grid = Grid::of(parts[0])?;
    // The scenarios, where they are at hand. Sampled scenarios are always checked (they are
    // copied); read once either way.
    let sampled = parts
        .iter()
        .map(|p| p.dir.join(SAMPLED))
        .find(|d| d.is_dir());
    let fingerprint = &parts[0].fingerprint;
    let sampled_scenarios = sampled
        .as_ref()
        .map(|d| verified_scenarios(d, fingerprint))
        .transpose()?;
    let checked_against = options.scenarios.clone().or_else(|| sampled.clone());
    let scenarios = match &options.scenarios {
        Some(d) => Some(verified_scenarios(d, fingerprint)?),
        None => sampled_scenarios,
    };
    let evaluation = grid.collect(&parts, scenarios.as_deref())?;
    let merged = Merged {
        evaluation,
        planners: grid.labels,
        disturb_mean_s: grid.disturb_mean_s,
        shards: parts.len(),
        checked_against,
        scenarios_copied: sampled.is_some(),
        scenarios,
        fingerprint: fingerprint.clone(),
    };
    write_merged(&merged, &out_abs, sampled.as_deref(), report)?;
    Ok(merged)
}

/// The parts in shard order, checked to be every shard of one run: one `N`, each shard once,
/// fingerprints equal but for `shard`.
fn one_run(parts: &[Part]) -> Result<Vec<&Part>> {
    let first = &parts[0];
    let n = first.shard.count;
    let mut by_index: BTreeMap<usize, &Part> = BTreeMap::new();
    for p in parts {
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
    Ok(by_index.into_values().collect())
}

/// The run's grid, from a shard's fingerprint: scenario names × planner labels.
struct Grid {
    names: Vec<String>,
    labels: Vec<String>,
    scenario_index: HashMap<String, usize>,
    planner_index: HashMap<String, usize>,
    disturb_mean_s: Option<f64>,
}

impl Grid {
    fn of(part: &Part) -> Result<Self> {
        let fingerprint = &part.fingerprint;
        let fp_path = part.dir.join(FINGERPRINT);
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
        Ok(Self {
            scenario_index: index_of(&names, "scenario", &fp_path)?,
            planner_index: index_of(&labels, "planner", &fp_path)?,
            names,
            labels,
            disturb_mean_s,
        })
    }

    /// Scenario, planner and cell of a row of `part`'s file `path`, which must be a cell of
    /// its shard.
    fn locate(
        &self,
        part: &Part,
        (path, line): (&Path, u64),
        scenario: &str,
        planner: &str,
    ) -> Result<(usize, usize, usize)> {
        let bad = |message: String| bad_row(path, line, message);
        let i = *self
            .scenario_index
            .get(scenario)
            .ok_or_else(|| bad(format!("unknown scenario {scenario:?}")))?;
        let j = *self
            .planner_index
            .get(undisturbed(planner))
            .ok_or_else(|| bad(format!("unknown planner {planner:?}")))?;
        let c = Shard::cell(i, j, self.names.len());
        if !part.shard.contains(c) {
            return Err(bad(format!(
                "{scenario} / {planner} is not a cell of shard {}",
                part.shard
            )));
        }
        Ok((i, j, c))
    }

    /// Every part's rows, each its shard's cell, once, and a possible result (where the
    /// scenarios are at hand), covering the grid; in the unsharded order.
    fn collect(&self, parts: &[&Part], scenarios: Option<&[NamedScenario]>) -> Result<Evaluation> {
        let cells = self.names.len() * self.labels.len();
        let mut owner: Vec<Option<usize>> = vec![None; cells];
        let mut rows: Vec<((usize, usize), ResultRow)> = Vec::new();
        let mut failures: Vec<((usize, usize), FailureRow)> = Vec::new();
        let mut reflights = crate::row_checks::Reflights::default();
        let registry = kessler_learn::registry(None);
        type Built = Option<Box<dyn kessler_planners::Planner>>;
        let mut built: std::collections::HashMap<(String, String), Built> =
            std::collections::HashMap::new();
        for (k, part) in parts.iter().enumerate() {
            let path = part.dir.join(RESULTS);
            for (line, r) in read_csv_rows::<ResultRow>(&path)? {
                let (i, j, c) = self.locate(part, (&path, line), &r.scenario, &r.planner)?;
                let bad = |message: String| bad_row(&path, line, message);
                if undisturbed(&r.planner) != r.planner {
                    return Err(bad(format!("unknown planner {:?}", r.planner)));
                }
                if owner[c].is_some() {
                    return Err(bad(format!("{} / {} appears twice", r.scenario, r.planner)));
                }
                // What the planner can claim: a proof only from one that proves optima, a
                // disturbed flight only in a disturbed run (planners that no longer build,
                // a policy file moved away, are not judged).
                let key = (r.planner.clone(), r.objective.clone().unwrap_or_default());
                let planner = built.entry(key).or_insert_with(|| {
                    let objective =
                        kessler_planners::Objective::parse(r.objective.as_deref()?).ok()?;
                    registry.build(&r.planner, objective).ok()
                });
                if let Some(p) = planner
                    && let Some(m) = crate::row_checks::claims_error(
                        &r,
                        p.as_ref(),
                        self.disturb_mean_s.is_some(),
                    )
                {
                    return Err(bad(m));
                }
                match scenarios {
                    Some(s) => {
                        crate::row_checks::check_row(&r, &s[i].scenario).map_err(bad)?;
                        // Re-flown, as evaluate re-flies a journal it resumes.
                        reflights.check(&r, i, &s[i].scenario).map_err(bad)?;
                    }
                    None => r.check_alone().map_err(bad)?,
                }
                owner[c] = Some(k);
                rows.push(((i, j), r));
            }
            failures.extend(self.failures_of(part, k, &mut owner)?);
        }
        self.check_covered(parts, &owner)?;
        rows.sort_by_key(|r| r.0);
        let plain: Vec<ResultRow> = rows.iter().map(|r| r.1.clone()).collect();
        if let Some((i, m)) = crate::row_checks::beaten_proof(&plain, |name| {
            plain
                .iter()
                .find(|r| r.scenario == name)
                .and_then(|r| r.objective.as_deref())
                .and_then(|o| kessler_planners::Objective::parse(o).ok())
        }) {
            return Err(invalid(format!(
                "merged results, {} / {}: {m}",
                plain[i].scenario, plain[i].planner
            )));
        }
        failures.sort_by_key(|f| f.0);
        Ok(Evaluation {
            rows: rows.into_iter().map(|r| r.1).collect(),
            failures: failures.into_iter().map(|f| f.1).collect(),
        })
    }

    /// The failures of part `k`: a cell without a result, or the disturbed flight of one of
    /// its plans.
    fn failures_of(
        &self,
        part: &Part,
        k: usize,
        owner: &mut [Option<usize>],
    ) -> Result<Vec<((usize, usize), FailureRow)>> {
        let path = part.dir.join(FAILURES);
        let mut failures = Vec::new();
        if !path.exists() {
            return Ok(failures);
        }
        let mut disturbed = HashSet::new();
        for (line, f) in read_csv_rows::<FailureRow>(&path)? {
            let (i, j, c) = self.locate(part, (&path, line), &f.scenario, &f.planner)?;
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
        Ok(failures)
    }

    /// Every cell has a result or a failure; else the first shard that lacks one is named.
    fn check_covered(&self, parts: &[&Part], owner: &[Option<usize>]) -> Result<()> {
        let n = parts.len();
        let s_count = self.names.len();
        let uncovered: Vec<usize> = (0..owner.len()).filter(|&c| owner[c].is_none()).collect();
        let Some(&c) = uncovered.first() else {
            return Ok(());
        };
        let part = parts[c % n];
        let more = uncovered.iter().filter(|&&x| x % n == c % n).count() - 1;
        Err(invalid(format!(
            "{} (shard {}) holds no result for {} / {}{}: resume it (run its `kessler evaluate \
             … --shard {}` again), then merge",
            part.dir.display(),
            part.shard,
            self.names[c % s_count],
            self.labels[c / s_count],
            if more > 0 {
                format!(" and {more} more of its runs")
            } else {
                String::new()
            },
            part.shard
        )))
    }
}

/// Position of each entry of `list` (a fingerprint's `what`s: none twice, at least one).
fn index_of(list: &[String], what: &str, fp_path: &Path) -> Result<HashMap<String, usize>> {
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
}

/// Writes the merged folder beside `out_abs`, then moves it into place: the fingerprint, the
/// results (journals too, so `evaluate` resumes it with nothing left), the sampled scenarios,
/// and the report.
fn write_merged(
    merged: &Merged,
    out_abs: &Path,
    sampled: Option<&Path>,
    report: &dyn Fn(&Merged, &Path) -> Result<()>,
) -> Result<()> {
    let staging = sibling(out_abs, "merging");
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
        if let Some(src) = sampled {
            for file in scenario_files(src)? {
                let bytes = std::fs::read(&file).map_err(|source| IoError::Io {
                    path: file.display().to_string(),
                    source,
                })?;
                let name = file.file_name().unwrap_or_default();
                write_atomic(&staging.join(SAMPLED).join(name), &bytes)?;
            }
        }
        report(merged, &staging)
    };
    if let Err(e) = write() {
        let _ = remove_dir(&staging);
        return Err(e);
    }
    move_into_place(&staging, out_abs)
}

#[cfg(test)]
mod tests {
    use super::*;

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
