//! `kessler train` (logs, checkpoints, resume after a kill), the `ppo` planner with a trained
//! policy file, `plan --plot`, and `evaluate --disturb`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{kessler, testdata};

const TLE: &str = "data/iridium-33-debris-2021-10-02.tle";

fn train_args(out: &str, steps: &str) -> Vec<String> {
    [
        "train",
        "--catalog",
        &testdata(TLE),
        "--objects",
        "4",
        "--steps",
        steps,
        "--envs",
        "2",
        "--n-steps",
        "30",
        "--batch-size",
        "16",
        "--n-epochs",
        "2",
        "--seed",
        "3",
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(args: &[String]) -> std::process::Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    kessler(&a)
}

fn assert_ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// train_log.csv without its wall-clock columns.
fn log_without_timings(dir: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(dir.join("train_log.csv")).unwrap();
    let headers = r.headers().unwrap().clone();
    let skip: Vec<usize> = headers
        .iter()
        .enumerate()
        .filter(|(_, h)| ["steps_per_s", "elapsed_s", "rollout_s", "optimise_s"].contains(h))
        .map(|(i, _)| i)
        .collect();
    r.records()
        .map(|rec| {
            rec.unwrap()
                .iter()
                .enumerate()
                .filter(|(i, _)| !skip.contains(i))
                .map(|(_, v)| v.to_string())
                .collect()
        })
        .collect()
}

#[test]
fn train_writes_its_outputs_and_resumes_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    let full_s = full.to_str().unwrap();
    assert_ok(&run(&train_args(full_s, "240")));
    for f in [
        "train_log.csv",
        "episodes.csv",
        "policy.json",
        "learning_curve.png",
        "checkpoint.bin",
        "run.json",
    ] {
        assert!(full.join(f).exists(), "{f} missing");
    }
    let log = log_without_timings(&full);
    assert_eq!(log.len(), 4, "240 steps / (2 envs × 30) = 4 updates");

    // A second run into the same folder without --resume is refused.
    let again = run(&train_args(full_s, "240"));
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));

    // Stop after 2 updates, resume to 4: the same log as the uninterrupted run.
    let part = tmp.path().join("part");
    let part_s = part.to_str().unwrap();
    assert_ok(&run(&train_args(part_s, "120")));
    // A kill in the middle of an append leaves a partial last line: resuming drops it.
    for f in ["train_log.csv", "episodes.csv"] {
        use std::io::Write;
        let mut file = std::fs::OpenOptions::new()
            .append(true)
            .open(part.join(f))
            .unwrap();
        file.write_all(b"2,24").unwrap();
    }
    let mut resume = train_args(part_s, "240");
    resume.push("--resume".into());
    assert_ok(&run(&resume));
    assert_eq!(log_without_timings(&part), log);

    // Resuming with other settings is refused.
    let mut other = train_args(part_s, "300");
    other.extend(["--resume", "--gamma", "0.5"].map(String::from));
    let out = run(&other);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("other settings"));
}

#[test]
fn a_killed_training_resumes_without_losing_updates() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let dir_s = dir.to_str().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(train_args(dir_s, "100000"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    // Wait for at least two finished updates, then kill it hard.
    loop {
        let rows = std::fs::read_to_string(dir.join("train_log.csv"))
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if rows >= 3 && dir.join("checkpoint.bin").exists() {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "training made no progress"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = log_without_timings(&dir);
    let mut resume = train_args(dir_s, "480");
    resume.push("--resume".into());
    assert_ok(&run(&resume));
    let after = log_without_timings(&dir);
    assert_eq!(after.len(), 8, "480 steps = 8 updates");
    // Updates are numbered 0..8 exactly once, and those finished before the kill are kept.
    let updates: Vec<u64> = after.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(updates, (0..8).collect::<Vec<_>>());
    // Resuming is exact, so even a row written after the last checkpoint (and redone) agrees.
    assert!(before.len() >= 2 && before.len() <= after.len());
    assert_eq!(before[..], after[..before.len()]);
}

#[test]
fn ppo_plans_with_a_trained_policy_and_evaluate_disturbs() {
    let tmp = tempfile::tempdir().unwrap();
    let run_dir = tmp.path().join("run");
    assert_ok(&run(&train_args(run_dir.to_str().unwrap(), "120")));
    let policy = run_dir.join("policy.json");
    let scen = tmp.path().join("scen");
    assert_ok(&kessler(&[
        "scenario",
        "sample",
        "--catalog",
        &testdata(TLE),
        "--count",
        "2",
        "--objects",
        "4",
        "--out",
        scen.to_str().unwrap(),
    ]));
    let scenario = scen.join("scenario-000.json");
    let png = tmp.path().join("plan.png");
    let out = kessler(&[
        "plan",
        "--scenario",
        scenario.to_str().unwrap(),
        "--planner",
        "ppo,greedy",
        "--policy",
        policy.to_str().unwrap(),
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut seq: Vec<u64> = v["plans"][0]["sequence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    assert_eq!(v["plans"][0]["planner"], "ppo");
    seq.sort_unstable();
    seq.dedup();
    assert_eq!(seq.len(), 4);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);

    policy_files_are_checked(&scenario, tmp.path());
    evaluate_disturbs(&scen, &policy, tmp.path());
}

/// The shipped policies and a bad policy file, on a 4-object scenario.
fn policy_files_are_checked(scenario: &std::path::Path, tmp: &std::path::Path) {
    // The shipped seed-mlp policy is for 10 objects: a 4-object scenario is a clear error.
    let out = kessler(&[
        "plan",
        "--scenario",
        scenario.to_str().unwrap(),
        "--planner",
        "ppo[policy=seed-mlp]",
    ]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("seed-mlp policy plans scenarios of 10 objects"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The shipped default policy plans it.
    assert_ok(&kessler(&[
        "plan",
        "--scenario",
        scenario.to_str().unwrap(),
        "--planner",
        "ppo",
    ]));
    // A bad policy file names itself.
    let bad = tmp.join("bad.json");
    std::fs::write(&bad, "{\"format\": 3}").unwrap();
    let out = kessler(&[
        "plan",
        "--scenario",
        scenario.to_str().unwrap(),
        "--planner",
        "ppo",
        "--policy",
        bad.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.json"));
}

/// `evaluate --disturb` with a trained policy: every row has its disturbed TTR, and the online
/// planners re-plan.
fn evaluate_disturbs(scen: &std::path::Path, policy: &std::path::Path, tmp: &std::path::Path) {
    let eval = tmp.join("eval");
    assert_ok(&kessler(&[
        "evaluate",
        "--scenarios",
        scen.to_str().unwrap(),
        "--planners",
        "greedy,ppo,ga[population=10;generations=5]",
        "--policy",
        policy.to_str().unwrap(),
        "--disturb",
        "600",
        "--out",
        eval.to_str().unwrap(),
    ]));
    let mut r = csv::Reader::from_path(eval.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    let (ttr, dist, rep, planner) = (
        col("ttr_s"),
        col("disturbed_ttr_s"),
        col("replanned"),
        col("planner"),
    );
    let mut rows = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        let d: f64 = rec[dist].parse().unwrap();
        let t: f64 = rec[ttr].parse().unwrap();
        assert!(d.is_finite() && d > 0.0 && t > 0.0);
        if &rec[planner] != "greedy" && &rec[planner] != "ppo" {
            assert_eq!(&rec[rep], "false");
        } else {
            assert_eq!(&rec[rep], "true");
        }
        rows += 1;
    }
    assert_eq!(rows, 6);
    let summary = std::fs::read_to_string(eval.join("summary.md")).unwrap();
    assert!(summary.contains("longer than planned") && summary.contains("online re-planning"));
}

#[test]
fn train_takes_an_architecture_and_mixed_sizes() {
    let tmp = tempfile::tempdir().unwrap();
    let with = |extra: &[&str], out: &str| -> std::process::Output {
        let mut a = train_args(tmp.path().join(out).to_str().unwrap(), "60");
        a.retain(|s| s != "4");
        let i = a.iter().position(|s| s == "--objects").unwrap();
        a.remove(i);
        a.extend(extra.iter().map(|s| s.to_string()));
        run(&a)
    };
    // Mixed sizes with the pointer: one policy that then plans 3 and 6 objects.
    let out = with(&["--objects", "3..6"], "mixed");
    assert_ok(&out);
    let policy: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("mixed/policy.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(policy["arch"], "pointer");
    assert_eq!(policy["policy"]["features"], "legs-v1");
    assert_eq!(policy["training"]["objects_per_episode"], 3);
    assert_eq!(policy["training"]["max_objects_per_episode"], 6);
    // The seed's MLP: fixed slots, so mixed sizes are refused before anything is written.
    let out = with(&["--objects", "3..6", "--arch", "seed-mlp"], "seed-mixed");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("seed-mlp") && err.contains("3..6"), "{err}");
    assert!(!tmp.path().join("seed-mixed").exists());
    let out = with(&["--objects", "4", "--arch", "seed-mlp"], "seed");
    assert_ok(&out);
    let policy = std::fs::read_to_string(tmp.path().join("seed/policy.json")).unwrap();
    assert!(policy.contains("\"arch\":\"seed-mlp\""));
    // Unknown architectures and malformed sizes are clear errors.
    for (extra, needle) in [
        (
            &["--objects", "4", "--arch", "transformer"][..],
            "transformer",
        ),
        (&["--objects", "6..3"][..], "MIN is above MAX"),
        (&["--objects", "five"][..], "five"),
    ] {
        let out = with(extra, "bad");
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{err}");
    }
}

fn guide_args(out: &str, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "train-guide",
        "--catalog",
        &testdata(TLE),
        "--pairs",
        "200",
        "--pairs-per-scenario",
        "40",
        "--hidden",
        "8",
        "--epochs",
        "2",
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // A flag given in `extra` replaces the default one.
    for pair in extra.chunks(2) {
        if let Some(k) = args.iter().position(|a| a == pair[0]) {
            args.drain(k..k + 2);
        }
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

#[test]
fn train_guide_writes_a_guide_that_ppo_search_plans_with_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("guide");
    let o = run(&guide_args(out.to_str().unwrap(), &[]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let guide = out.join("guide.json");
    let text = std::fs::read_to_string(&guide).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "kessler-leg-guide");
    assert_eq!(v["features"], "pair-v1");
    assert_eq!(v["model"]["name"], "paper");
    assert!(
        v["training"]["command"]
            .as_str()
            .unwrap()
            .contains("train-guide")
    );
    // Not silently replaced; resumed to more epochs; refused with other settings.
    let again = run(&guide_args(out.to_str().unwrap(), &[]));
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let more = run(&guide_args(
        out.to_str().unwrap(),
        &["--epochs", "3", "--resume"],
    ));
    assert!(
        more.status.success(),
        "{}",
        String::from_utf8_lossy(&more.stderr)
    );
    assert!(String::from_utf8_lossy(&more.stderr).contains("(resumed)"));
    let other = run(&guide_args(
        out.to_str().unwrap(),
        &["--hidden", "4", "--resume"],
    ));
    assert!(!other.status.success());
    // What the folder's run had, then what this one asks (issue 36: they were swapped).
    let said = String::from_utf8_lossy(&other.stderr);
    assert!(said.contains("hidden: entry 1 was 8, now 4"), "{said}");
    // An edited journal row is named, file, line and field, not blamed on the training.
    let pairs = out.join("pairs.csv");
    let journal = std::fs::read_to_string(&pairs).unwrap();
    let mut lines: Vec<String> = journal.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let tau = header.iter().position(|h| *h == "tau_s").unwrap();
    let mut row: Vec<String> = lines[4].split(',').map(String::from).collect();
    row[tau] = "NaN".into();
    lines[4] = row.join(",");
    std::fs::write(&pairs, lines.join("\n") + "\n").unwrap();
    let edited = run(&guide_args(
        out.to_str().unwrap(),
        &["--epochs", "4", "--resume"],
    ));
    let said = String::from_utf8_lossy(&edited.stderr);
    assert!(
        !edited.status.success() && said.contains("pairs.csv, line 5: field tau_s is NaN"),
        "{said}"
    );
    std::fs::write(&pairs, &journal).unwrap();
    // The guide plans.
    let scen = tmp.path().join("scen");
    let s = kessler(&[
        "scenario",
        "sample",
        "--catalog",
        &testdata(TLE),
        "--count",
        "1",
        "--objects",
        "5",
        "--out",
        scen.to_str().unwrap(),
    ]);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let spec = format!("ppo-search[guide={}]", guide.display());
    let p = kessler(&[
        "plan",
        "--scenario",
        scen.join("scenario-000.json").to_str().unwrap(),
        "--planner",
        &spec,
        "--json",
    ]);
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    // Bad values are refused before any work, naming the flag.
    for (flag, value, word) in [
        ("--pairs", "0", "pairs"),
        ("--hidden", "0", "hidden"),
        ("--epochs", "0", "epochs"),
        ("--learning-rate", "NaN", "learning rate"),
        ("--horizon-s", "0", "horizon"),
    ] {
        let dir = tmp.path().join(format!("bad{word}"));
        let o = run(&guide_args(dir.to_str().unwrap(), &[flag, value]));
        assert!(!o.status.success(), "{flag} {value}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(word), "{flag} {value}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!dir.exists(), "{flag} {value} wrote {}", dir.display());
    }
}
