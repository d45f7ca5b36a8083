//! `kessler scenario sample`, `plan`, `score` and `evaluate` end to end.

use std::path::Path;
use std::process::Output;

mod common;
use common::{kessler, testdata};

fn ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null)
}

fn sample(dir: &Path, count: &str, size: &str) {
    let out = kessler(&[
        "scenario",
        "sample",
        "--catalog",
        &testdata("data/iridium-33-debris-2021-10-02.tle"),
        "--split",
        "eval",
        "--count",
        count,
        "--objects",
        size,
        "--seed",
        "7",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn plan_json_is_a_permutation_and_score_agrees() {
    let dir = tempfile::tempdir().unwrap();
    sample(dir.path(), "1", "6");
    let sc = dir.path().join("scenario-000.json");
    let text = std::fs::read_to_string(&sc).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut ids: Vec<u64> = file["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["norad"].as_u64().unwrap())
        .collect();
    ids.sort();
    let v = ok(&kessler(&[
        "plan",
        "--scenario",
        sc.to_str().unwrap(),
        "--planner",
        "greedy,beam,random",
        "--json",
    ]));
    let plans = v["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 3);
    for p in plans {
        let mut seq: Vec<u64> = p["sequence"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        let order = seq
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" ");
        seq.sort();
        assert_eq!(seq, ids, "{}", p["planner"]);
        assert_eq!(p["legs"].as_array().unwrap().len(), 6);
        let s = ok(&kessler(&[
            "score",
            "--scenario",
            sc.to_str().unwrap(),
            "--sequence",
            &order,
            "--json",
        ]));
        let (a, b) = (s["ttr_s"].as_f64().unwrap(), p["ttr_s"].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6, "score {a} vs plan {b}");
        assert!(p["exec_s"].as_f64().unwrap() > 0.0);
    }
    let bad = kessler(&[
        "score",
        "--scenario",
        sc.to_str().unwrap(),
        "--sequence",
        "1 2 3",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let bad = kessler(&[
        "plan",
        "--scenario",
        sc.to_str().unwrap(),
        "--planner",
        "nonsense",
    ]);
    assert_eq!(bad.status.code(), Some(1));
}

#[test]
fn score_reproduces_reference_sequences() {
    // Build scenario files from the reference tours (explicit parking orbit, TLE lines of the
    // shared file) and score the reference order: TTR within 0.1 %.
    let tle = std::fs::read_to_string(testdata("data/iridium-33-debris-2021-10-02.tle")).unwrap();
    let lines: Vec<&str> = tle.lines().map(|l| l.trim_end()).collect();
    let find = |id: &str| -> (String, String) {
        let i = lines
            .iter()
            .position(|l| l.starts_with("1 ") && l[2..7].trim() == id)
            .unwrap();
        (lines[i].to_string(), lines[i + 1].to_string())
    };
    let dir = tempfile::tempdir().unwrap();
    let mut r = csv::Reader::from_path(testdata("reference/sequences-paper-model.csv")).unwrap();
    for (k, row) in r.records().enumerate() {
        let row = row.unwrap();
        let objects: Vec<serde_json::Value> = row[5]
            .split_whitespace()
            .map(|id| {
                let (l1, l2) = find(id);
                serde_json::json!({"norad": id.parse::<u64>().unwrap(), "tle": [l1, l2]})
            })
            .collect();
        let scenario = serde_json::json!({
            "version": 1, "t0": &row[0],
            "parking": {"alt_km": row[1].parse::<f64>().unwrap(), "inc_deg": row[2].parse::<f64>().unwrap(),
                        "raan_deg": row[3].parse::<f64>().unwrap(), "u_deg": row[4].parse::<f64>().unwrap()},
            "model": {"name": "paper"}, "objects": objects,
        });
        let path = dir.path().join(format!("ref-{k}.json"));
        std::fs::write(&path, serde_json::to_string_pretty(&scenario).unwrap()).unwrap();
        let s = ok(&kessler(&[
            "score",
            "--scenario",
            path.to_str().unwrap(),
            "--sequence",
            &row[5],
            "--json",
        ]));
        let ttr_ref: f64 = row[6].parse().unwrap();
        let ttr = s["ttr_s"].as_f64().unwrap();
        assert!((ttr - ttr_ref).abs() / ttr_ref < 1e-3, "{ttr} vs {ttr_ref}");
    }
}

#[test]
fn evaluate_writes_consistent_outputs_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    let out = dir.path().join("out");
    sample(&sc, "3", "5");
    let run = || {
        kessler(&[
            "evaluate",
            "--scenarios",
            sc.to_str().unwrap(),
            "--planners",
            "greedy,random",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let first = run();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let headers: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    // The columns first, in this order; later issues append theirs.
    assert_eq!(
        headers,
        [
            "scenario",
            "planner",
            "ttr_s",
            "total_dv_km_s",
            "exec_s",
            "sequence",
            "disturbed_ttr_s",
            "replanned",
            "proven",
            "oracle_s"
        ]
    );
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 6);
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for planner in ["greedy", "random"] {
        let ttr: Vec<f64> = rows
            .iter()
            .filter(|r| &r[1] == planner)
            .map(|r| r[2].parse().unwrap())
            .collect();
        let mean = ttr.iter().sum::<f64>() / ttr.len() as f64;
        assert!(
            summary.contains(&format!(
                "| {planner} | 3 | {:.4} | {mean:.4} |",
                ttr.iter().sum::<f64>()
            )),
            "{summary}"
        );
    }
    assert!(summary.contains("ANOVA"));
    for png in ["ttr_by_planner.png", "exec_time_by_planner.png"] {
        assert!(
            std::fs::read(out.join(png))
                .unwrap()
                .starts_with(b"\x89PNG")
        );
    }
    // A second run finds every result in the journal and does no work.
    let second = run();
    assert!(second.status.success());
    assert!(String::from_utf8_lossy(&second.stderr).contains("resuming: 6 of 6"));
    let again = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(again.lines().count(), 7);
}
