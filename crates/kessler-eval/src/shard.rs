//! Cluster scale: one evaluation split into `N` shards that run apart (a Slurm job array, a
//! Kubernetes Indexed Job, Ray tasks), each into its own folder; [`crate::merge_shards`]
//! joins those folders into the one an unsharded run writes.
//!
//! The grid is scenario `i` of `S` (in [`crate::load_scenarios`] order) × planner `j` of `P`
//! (in the run's order). Cells are numbered planner-major, `c = j·S + i` ([`Shard::cell`]), and
//! shard `K/N` runs the cells with `c mod N == K` ([`Shard::contains`]): shard sizes differ by
//! at most one, and each planner's scenarios are dealt round-robin over all shards, so a slow
//! planner is spread over every shard whatever `P` and `N` are (numbering scenario-major,
//! `i·P + j`, would give shard `K` only planner `K` when `P == N`).

use std::fmt;

use crate::error::{EvalError, Result};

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
}
