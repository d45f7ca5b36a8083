//! Cluster scale (issue 14): `kessler evaluate --shard K/N` runs a deterministic 1/N of the
//! scenario × planner grid into its own folder (K/N from the flag or a Slurm array's /
//! Kubernetes Indexed Job's environment), and `kessler merge` joins the shard folders into
//! what one unsharded run writes, refusing folders that do not belong together.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{IRIDIUM, fails_with, p, sample_with, stderr, succeeds, testdata, without_wall_times};

const PLANNERS: &str = "greedy,beam[width=2],random";

/// The variables that pick a shard: removed from every child, so that a test run inside a
/// Slurm array or a Kubernetes Job is not sharded by its own environment.
const SHARD_VARS: [&str; 7] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
    "JOB_COMPLETION_COUNT",
];

/// Runs kessler with exactly the shard variables `env`.
fn kessler_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_kessler"));
    for v in SHARD_VARS {
        c.env_remove(v);
    }
    c.args(args)
        .envs(env.iter().copied())
        .output()
        .expect("run kessler")
}

fn kessler(args: &[&str]) -> Output {
    kessler_env(args, &[])
}

/// Four scenarios of four objects in `dir`.
fn sample(dir: &Path) {
    common::sample(dir, "4", "4", "7");
}

/// `kessler evaluate` of PLANNERS on the scenarios of `sc` into `out`.
fn evaluate_env(sc: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let mut args = vec![
        "evaluate",
        "--scenarios",
        p(sc),
        "--planners",
        PLANNERS,
        "--out",
        p(out),
    ];
    args.extend_from_slice(extra);
    kessler_env(&args, env)
}

fn evaluate(sc: &Path, out: &Path, extra: &[&str]) -> Output {
    evaluate_env(sc, out, extra, &[])
}

fn merge(dirs: &[&Path], out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(|d| p(d)));
    args.extend_from_slice(&["--out", p(out)]);
    args.extend_from_slice(extra);
    kessler(&args)
}

/// The `shard` entry of a folder's fingerprint ("" when it has none).
fn shard_of(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("fingerprint.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["inputs"]["shard"].as_str().unwrap_or("").to_string()
}

/// results.csv as rows of (column → value), without the timing columns.
fn rows_without_timing(path: &Path) -> Vec<Vec<(String, String)>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let headers = r.headers().unwrap().clone();
    assert!(headers.iter().any(|h| h == "exec_s"), "{headers:?}");
    r.records()
        .map(|rec| {
            headers
                .iter()
                .zip(rec.unwrap().iter())
                .filter(|(h, _)| *h != "exec_s" && *h != "oracle_s")
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

/// summary.md without what wall times decide: the execution-time table (Table II) and the
/// Findings (which rank the planners by plan time), up to the next table.
fn summary_without_timing(dir: &Path) -> Vec<String> {
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let mut in_timing = false;
    let mut in_findings = false;
    md.lines()
        .filter(|l| {
            if l.starts_with("## Findings") {
                in_findings = true;
            } else if l.starts_with("### ") {
                in_findings = false;
            }
            if l.starts_with("### ") {
                in_timing = l.contains("execution time");
            }
            !(in_findings || (in_timing && l.starts_with('|')))
        })
        .map(str::to_string)
        .collect()
}

/// Shard folders `base/shard-K` of K/N, run with `extra`.
fn shards(sc: &Path, base: &Path, n: usize, extra: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let dir = base.join(format!("shard-{k}"));
            let shard = format!("{k}/{n}");
            let mut args = vec!["--shard", shard.as_str()];
            args.extend_from_slice(extra);
            let e = succeeds(&evaluate(sc, &dir, &args));
            assert!(e.contains(&format!("shard {shard} (from --shard)")), "{e}");
            assert!(!dir.join("summary.md").exists(), "no report for a shard");
            dir
        })
        .collect()
}

// (a) Three shards merged are the unsharded run, timings aside; the merged folder resumes as it.
#[test]
fn merged_shards_are_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let (sc, full, merged) = (
        dir.path().join("sc"),
        dir.path().join("full"),
        dir.path().join("merged"),
    );
    sample(&sc);
    succeeds(&evaluate(&sc, &full, &[]));
    let parts = shards(&sc, dir.path(), 3, &[]);
    // Each shard holds its 4 of the 12 runs.
    for d in &parts {
        assert_eq!(rows_without_timing(&d.join("results.csv")).len(), 4);
    }
    let refs: Vec<&Path> = parts.iter().rev().map(PathBuf::as_path).collect();
    let e = succeeds(&merge(&refs, &merged, &["--scenarios", p(&sc)]));
    assert!(e.contains("merged 3 shards: 12 results"), "{e}");
    let want = rows_without_timing(&full.join("results.csv"));
    assert_eq!(want.len(), 12);
    assert_eq!(rows_without_timing(&merged.join("results.csv")), want);
    let (a, b) = (
        summary_without_timing(&full),
        summary_without_timing(&merged),
    );
    assert!(a.iter().any(|l| l.starts_with("| greedy | 4 |")), "{a:?}");
    assert_eq!(a, b);
    assert_eq!(
        std::fs::read(full.join("fingerprint.json")).unwrap(),
        std::fs::read(merged.join("fingerprint.json")).unwrap(),
        "the merged fingerprint is the unsharded run's"
    );
    for f in ["ttr_by_planner.png", "exec_time_by_planner.png"] {
        assert!(merged.join(f).exists(), "{f}");
    }
    // The merged folder resumes as the unsharded run: nothing left to do.
    let e = succeeds(&evaluate(&sc, &merged, &[]));
    assert!(e.contains("resuming: 12 of 12"), "{e}");
    assert_eq!(rows_without_timing(&merged.join("results.csv")), want);
    // An existing --out is replaced only with --force.
    fails_with(&merge(&refs, &merged, &[]), &["exists", "--force"]);
    succeeds(&merge(&refs, &merged, &["--force"]));
    assert_eq!(rows_without_timing(&merged.join("results.csv")), want);
}

// (a) with scenarios sampled by each shard: checked, and copied to OUT/scenarios.
#[test]
fn sampled_shards_carry_their_scenarios_into_the_merge() {
    let dir = tempfile::tempdir().unwrap();
    let catalog = testdata(IRIDIUM);
    let run = |out: &Path, shard: Option<&str>| {
        let mut args = vec![
            "evaluate",
            "--catalog",
            &catalog,
            "--count",
            "3",
            "--objects",
            "4",
            "--planners",
            "greedy,random",
            "--out",
            p(out),
        ];
        if let Some(s) = shard {
            args.extend_from_slice(&["--shard", s]);
        }
        succeeds(&kessler(&args));
    };
    let full = dir.path().join("full");
    run(&full, None);
    let parts: Vec<PathBuf> = (0..2).map(|k| dir.path().join(format!("s{k}"))).collect();
    run(&parts[0], Some("0/2"));
    run(&parts[1], Some("1/2"));
    let merged = dir.path().join("merged");
    let e = succeeds(&merge(&[&parts[0], &parts[1]], &merged, &[]));
    assert!(e.contains("sampled scenarios"), "{e}");
    assert!(
        !e.contains("not re-flown"),
        "checked against the scenarios: {e}"
    );
    assert_eq!(
        rows_without_timing(&merged.join("results.csv")),
        rows_without_timing(&full.join("results.csv"))
    );
    for k in 0..3 {
        let f = format!("scenarios/scenario-{k:03}.json");
        assert_eq!(
            std::fs::read(merged.join(&f)).unwrap(),
            std::fs::read(full.join(&f)).unwrap()
        );
    }
    // The sampled scenarios of a shard, edited: refused.
    let s = parts[1].join("scenarios/scenario-001.json");
    std::fs::copy(parts[1].join("scenarios/scenario-000.json"), &s).unwrap();
    std::fs::remove_dir_all(parts[0].join("scenarios")).unwrap();
    fails_with(
        &merge(&[&parts[0], &parts[1]], &dir.path().join("m2"), &[]),
        &[
            "does not hold the scenarios the shards evaluated",
            "entry 2",
        ],
    );
}

// (b) A shard of another run (another --planner-seed) is refused, naming the field.
#[test]
fn merge_refuses_shards_of_different_runs() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc);
    let mut parts = shards(&sc, dir.path(), 3, &[]);
    let other = dir.path().join("other-seed");
    succeeds(&evaluate(
        &sc,
        &other,
        &["--shard", "1/3", "--planner-seed", "5"],
    ));
    parts[1] = other;
    let refs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    let out = dir.path().join("merged");
    fails_with(
        &merge(&refs, &out, &[]),
        &[
            "shards of different runs",
            "planner_seed: was 0, now 5",
            "other-seed",
        ],
    );
    assert!(!out.exists(), "nothing written for a refused merge");
    // Shards of another N.
    let four = dir.path().join("four");
    succeeds(&evaluate(&sc, &four, &["--shard", "3/4"]));
    fails_with(
        &merge(&[refs[0], &four], &out, &[]),
        &["is shard 0/3", "is shard 3/4", "one N"],
    );
}

// (c) Missing and duplicate shards, an unsharded folder, an unfinished shard, edited rows, and
// outputs inside the inputs are refused.
#[test]
fn merge_refuses_incomplete_or_mixed_sets() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc);
    let parts = shards(&sc, dir.path(), 5, &[]);
    let [s0, s1, s2, s3, s4] = [0, 1, 2, 3, 4].map(|k| parts[k].as_path());
    let out = dir.path().join("merged");
    fails_with(
        &merge(&[s0, s1, s3], &out, &[]),
        &["shards 2/5 and 4/5 are missing"],
    );
    fails_with(
        &merge(&[s0, s1, s2, s3, s4, s2], &out, &[]),
        &["shard 2/5 is given twice"],
    );
    let full = dir.path().join("full");
    succeeds(&evaluate(&sc, &full, &[]));
    fails_with(
        &merge(&[s0, s1, s2, s3, s4, &full], &out, &[]),
        &["full is an unsharded evaluation"],
    );
    fails_with(
        &merge(&[s0, s1, s2, s3, &sc], &out, &[]),
        &["has no fingerprint.json"],
    );
    // Interrupted before results.csv: unfinished, resume it.
    std::fs::rename(s4.join("results.csv"), s4.join("kept.csv")).unwrap();
    fails_with(
        &merge(&[s0, s1, s2, s3, s4], &out, &[]),
        &["shard-4 (shard 4/5) is unfinished", "resume it"],
    );
    std::fs::rename(s4.join("kept.csv"), s4.join("results.csv")).unwrap();
    // A row moved to another shard's folder, a row dropped, a tour that is not the scenario's.
    let rows = std::fs::read_to_string(s1.join("results.csv")).unwrap();
    let (header, body) = rows.split_once('\n').unwrap();
    let first = body.lines().next().unwrap();
    let s0_rows = std::fs::read_to_string(s0.join("results.csv")).unwrap();
    std::fs::write(s0.join("results.csv"), format!("{s0_rows}{first}\n")).unwrap();
    fails_with(
        &merge(
            &parts.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
            &out,
            &[],
        ),
        &["results.csv:", "is not a cell of shard 0/5"],
    );
    std::fs::write(s0.join("results.csv"), &s0_rows).unwrap();
    let rest: Vec<&str> = body.lines().skip(1).collect();
    std::fs::write(
        s1.join("results.csv"),
        format!("{header}\n{}\n", rest.join("\n")),
    )
    .unwrap();
    fails_with(
        &merge(
            &parts.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
            &out,
            &[],
        ),
        &["(shard 1/5) holds no result for", "resume it"],
    );
    let fields: Vec<&str> = first.split(',').collect();
    let mut seq: Vec<&str> = fields[5].split(' ').collect();
    seq.pop();
    let short = seq.join(" ");
    let mut bad = fields.clone();
    bad[5] = &short;
    std::fs::write(
        s1.join("results.csv"),
        format!("{header}\n{}\n{}\n", bad.join(","), rest.join("\n")),
    )
    .unwrap();
    fails_with(
        &merge(
            &parts.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
            &out,
            &["--scenarios", p(&sc)],
        ),
        &[
            "shard-1/results.csv:2",
            "sequence visits 3 of the scenario's 4 objects",
        ],
    );
    std::fs::write(s1.join("results.csv"), &rows).unwrap();
    // Never into an input, nor over a folder that holds one.
    let all: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    fails_with(
        &merge(&all, &s2.join("merged"), &["--force"]),
        &["inside) the input folder", "never written into"],
    );
    fails_with(
        &merge(&all, dir.path(), &["--force"]),
        &["holds the input folder"],
    );
    assert!(!out.exists());
    succeeds(&merge(&all, &out, &[]));
}

// (d) The environment picks the shard: Slurm (0- or 1-based arrays), Kubernetes; --shard wins.
#[test]
fn the_environment_gives_the_default_shard() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc);
    let case = |name: &str, extra: &[&str], env: &[(&str, &str)], want: &str, from: &str| {
        let out = dir.path().join(name);
        let e = succeeds(&evaluate_env(&sc, &out, extra, env));
        assert_eq!(shard_of(&out), want, "{name}: {e}");
        if want.is_empty() {
            assert!(!e.contains("shard "), "{name}: {e}");
            assert!(out.join("summary.md").exists());
        } else {
            assert!(
                e.contains(&format!("shard {want} (from {from}")),
                "{name}: {e}"
            );
        }
    };
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ];
    case("slurm", &[], &slurm, "2/3", "SLURM_ARRAY_TASK_ID=2");
    case(
        "slurm-1-based",
        &[],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
        ],
        "1/3",
        "SLURM_ARRAY_TASK_ID=2 − SLURM_ARRAY_TASK_MIN=1",
    );
    let k8s = [("JOB_COMPLETION_INDEX", "0"), ("JOB_COMPLETION_COUNT", "3")];
    case("k8s", &[], &k8s, "0/3", "JOB_COMPLETION_INDEX=0");
    case("flag-wins", &["--shard", "1/3"], &slurm, "1/3", "--shard");
    case("no-shard", &["--no-shard"], &k8s, "", "");
    case("no-env", &[], &[], "", "");
    // A set variable that is not a number is an error naming it; so is an index without count.
    let out = dir.path().join("bad-env");
    fails_with(
        &evaluate_env(
            &sc,
            &out,
            &[],
            &[
                ("SLURM_ARRAY_TASK_ID", "abc"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        ),
        &["SLURM_ARRAY_TASK_ID=\"abc\" is not a whole number"],
    );
    fails_with(
        &evaluate_env(&sc, &out, &[], &[("JOB_COMPLETION_INDEX", "1")]),
        &[
            "JOB_COMPLETION_COUNT is not",
            "Kubernetes sets only the index",
        ],
    );
    fails_with(
        &evaluate_env(
            &sc,
            &out,
            &[],
            &[("JOB_COMPLETION_INDEX", "3"), ("JOB_COMPLETION_COUNT", "3")],
        ),
        &["shard 3/3 from JOB_COMPLETION_INDEX=3", "K must be below N"],
    );
    assert!(!out.exists(), "nothing written for a refused run");
    // A shard folder resumes only as the same shard.
    fails_with(
        &evaluate(&sc, &dir.path().join("slurm"), &["--shard", "0/3"]),
        &["shard: was \"2/3\", now \"0/3\"", "--restart"],
    );
    let e = succeeds(&evaluate_env(&sc, &dir.path().join("slurm"), &[], &slurm));
    assert!(e.contains("resuming: 4 of 4"), "{e}");
}

// (e) Bad --shard values are clear errors before any work.
#[test]
fn bad_shard_values_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc);
    let out = dir.path().join("out");
    for (value, needle) in [
        ("0/0", "--shard 0/0: N must be at least 1"),
        ("3/3", "--shard 3/3: K must be below N"),
        ("x/2", "--shard x/2: K \"x\" is not a whole number"),
        ("2", "--shard 2: expected K/N"),
        ("1/-3", "N \"-3\" is not a whole number"),
    ] {
        fails_with(&evaluate(&sc, &out, &["--shard", value]), &[needle]);
    }
    assert!(!out.exists(), "nothing written for a refused run");
    // --shard and --no-shard together: a usage error.
    let both = evaluate(&sc, &out, &["--shard", "0/2", "--no-shard"]);
    assert!(!both.status.success());
    assert!(
        stderr(&both).contains("cannot be used with"),
        "{}",
        stderr(&both)
    );
}

/// Campaigns go through the one evaluation loop too: their shards merge into what one
/// unsharded run writes (the rows but for wall times, and the campaign summary).
#[test]
fn campaign_shards_merge_into_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample_with(
        &sc,
        &[
            "--count",
            "2",
            "--objects",
            "6",
            "--seed",
            "3",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
            "--horizon-days",
            "1",
        ],
    );
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "greedy,beam[width=2]",
        ];
        args.extend_from_slice(&["--out", p(out)]);
        args.extend_from_slice(extra);
        succeeds(&kessler(&args));
    };
    let whole = dir.path().join("whole");
    run(&whole, &[]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run(&a, &["--shard", "0/2"]);
    run(&b, &["--shard", "1/2"]);
    let merged = dir.path().join("merged");
    succeeds(&merge(&[&a, &b], &merged, &["--scenarios", p(&sc)]));
    // The rows but for the wall times.
    let rows =
        |d: &Path| without_wall_times(&std::fs::read_to_string(d.join("results.csv")).unwrap());
    assert_eq!(rows(&merged), rows(&whole));
    assert_eq!(rows(&whole).len(), 1 + 4);
    let summary = std::fs::read_to_string(merged.join("summary.md")).unwrap();
    assert!(
        summary.contains("Campaign evaluation: 2 scenarios"),
        "{summary}"
    );
}

// Fleet scenarios evaluate like any other: results.csv with the contract's columns (a fleet's
// sequence carries its epochs, cost_meur and missions after the rest), a fleet summary with
// paired intervals, and two shards merged into the unsharded run.
#[test]
fn fleet_shards_merge_into_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    succeeds(&kessler(&[
        "scenario",
        "sample",
        "--problem",
        "gtoc9",
        "--objects",
        "6",
        "--count",
        "3",
        "--seed",
        "5",
        "--out",
        p(&sc),
    ]));
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "fleet-greedy,fleet-pilot[beam=8;pilot=2]",
        ];
        args.extend_from_slice(&["--out", p(out)]);
        args.extend_from_slice(extra);
        succeeds(&kessler(&args));
    };
    let whole = dir.path().join("whole");
    run(&whole, &[]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run(&a, &["--shard", "0/2"]);
    run(&b, &["--shard", "1/2"]);
    let merged = dir.path().join("merged");
    succeeds(&merge(&[&a, &b], &merged, &["--scenarios", p(&sc)]));
    let text = std::fs::read_to_string(whole.join("results.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("scenario,planner,ttr_s,total_dv_km_s,exec_s,sequence,")
            && header.ends_with(",cost_meur,missions"),
        "{header}"
    );
    let rows =
        |d: &Path| without_wall_times(&std::fs::read_to_string(d.join("results.csv")).unwrap());
    assert_eq!(rows(&merged), rows(&whole));
    assert_eq!(rows(&whole).len(), 1 + 6);
    let first = text.lines().nth(1).unwrap();
    assert!(
        first.contains(",launch ") && first.contains(",min-cost,"),
        "{first}"
    );
    let summary = std::fs::read_to_string(merged.join("summary.md")).unwrap();
    assert!(
        summary.contains("Fleet evaluation: 3 scenarios"),
        "{summary}"
    );
    assert!(summary.contains("Against fleet-greedy"), "{summary}");
    assert!(merged.join("report.html").exists());
    // A resumed run re-flies each row: an edited cost is refused, naming it.
    let journal = whole.join("results.partial.csv");
    let edited = std::fs::read_to_string(&journal).unwrap();
    let line = edited.lines().nth(1).unwrap().to_string();
    let mut fields: Vec<String> = line.split(',').map(String::from).collect();
    let n = fields.len();
    let cost: f64 = fields[n - 2].parse().unwrap();
    fields[n - 2] = format!("{}", cost + 1.0);
    std::fs::write(&journal, edited.replacen(&line, &fields.join(","), 1)).unwrap();
    std::fs::remove_file(whole.join("results.csv")).unwrap();
    let mut args = vec!["evaluate", "--scenarios", p(&sc), "--planners"];
    args.extend_from_slice(&[
        "fleet-greedy,fleet-pilot[beam=8;pilot=2]",
        "--out",
        p(&whole),
    ]);
    let o = kessler(&args);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cost_meur"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
