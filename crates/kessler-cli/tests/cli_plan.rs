//! `kessler scenario sample`, `plan`, `score` and `evaluate` end to end.

use std::path::Path;
use std::process::Output;

mod common;
use common::{kessler, sample_with, testdata, without_wall_times};

fn ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null)
}

fn sample(dir: &Path, count: &str, size: &str) {
    sample_with(
        dir,
        &[
            "--split",
            "eval",
            "--count",
            count,
            "--objects",
            size,
            "--seed",
            "7",
        ],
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
            "oracle_s",
            // The one results schema (tours and campaigns alike).
            "objective",
            "visits",
            "candidates",
            "weight",
            "end_s",
            "refuels",
            "stopped_by",
            // A fleet's (empty for a tour).
            "cost_meur",
            "missions"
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

// SPEC §10: `scenario sample --mission …` writes campaign scenarios, bad limits are errors that
// name the flag, and a campaign is not planned as the tour of every object.
#[test]
fn sample_writes_campaign_scenarios() {
    let dir = tempfile::tempdir().unwrap();
    let catalog = testdata("data/iridium-33-debris-2021-10-02.tle");
    let base = |out: &str| {
        vec![
            "scenario".to_string(),
            "sample".into(),
            "--catalog".into(),
            catalog.clone(),
            "--count".into(),
            "2".into(),
            "--objects".into(),
            "12".into(),
            "--seed".into(),
            "3".into(),
            "--out".into(),
            dir.path().join(out).to_str().unwrap().into(),
        ]
    };
    let run = |out: &str, extra: &[&str]| {
        let mut args = base(out);
        args.extend(extra.iter().map(|s| s.to_string()));
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        kessler(&refs)
    };
    ok(&run(
        "c",
        &[
            "--mission",
            "max-visits",
            "--dv-budget-km-s",
            "2",
            "--horizon-days",
            "5",
            "--refuel-depot",
            "780:86.4:120:0",
        ],
    ));
    let sc = dir.path().join("c/scenario-001.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sc).unwrap()).unwrap();
    let m = &v["mission"];
    assert_eq!(m["objective"], "max-visits");
    assert_eq!(m["dv_budget_km_s"], 2.0);
    assert_eq!(m["horizon_s"], 432_000.0);
    assert_eq!(m["service_s"], 0.0);
    assert_eq!(m["refuel"]["refuel_s"], 3_600.0);
    assert_eq!(m["refuel"]["depot"]["inc_deg"], 86.4);
    assert_eq!(v["objects"].as_array().unwrap().len(), 12);
    // The same draws as without the block: only the mission is added.
    ok(&run("plain", &[]));
    let plain: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("plain/scenario-001.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(plain["objects"], v["objects"]);
    assert!(plain.get("mission").is_none());
    // A campaign is planned as one (which debris), never as the tour of every object.
    let out = kessler(&["plan", "--scenario", sc.to_str().unwrap(), "--json"]);
    let v = ok(&out);
    assert!(v["plans"][0]["visits"].is_u64(), "{v}");
    assert!(v["plans"][0]["ttr_s"].is_null());
    for (extra, needle) in [
        (
            &["--dv-budget-km-s", "2"][..],
            "--dv-budget-km-s applies to campaigns only",
        ),
        (
            &["--mission", "most"][..],
            "--mission: unknown objective \"most\"",
        ),
        (
            &["--mission", "max-visits", "--dv-budget-km-s", "3000"][..],
            "--dv-budget-km-s: must be above 0 and at most 50 km/s, got 3000",
        ),
        (
            &["--mission", "max-visits", "--horizon-days", "0"][..],
            "--horizon-days: must be above 0 and at most 365 days, got 0",
        ),
        (
            &["--mission", "max-visits", "--refuel-depot", "780:86.4"][..],
            "--refuel-depot: invalid parking orbit",
        ),
        (
            &["--mission", "max-visits", "--refuel-s", "60"][..],
            "--refuel-s needs --refuel-depot",
        ),
    ] {
        let out = run("bad", extra);
        assert_eq!(out.status.code(), Some(1), "{extra:?}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(needle), "{extra:?}: {e}");
        assert!(!dir.path().join("bad").exists());
    }
}

/// One campaign of 20 candidates, 1.5 km/s, 3 days, 600 s service, in `dir/c`.
fn sample_campaign(dir: &Path) -> std::path::PathBuf {
    let out_dir = dir.join("c");
    sample_with(
        &out_dir,
        &[
            "--split",
            "eval",
            "--count",
            "1",
            "--objects",
            "20",
            "--seed",
            "5",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
            "--dv-budget-km-s",
            "1.5",
            "--horizon-days",
            "3",
            "--service-s",
            "600",
        ],
    );
    out_dir.join("scenario-000.json")
}

#[test]
fn campaigns_plan_score_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let sc = sample_campaign(dir.path());
    let sc = sc.to_str().unwrap();
    let png = dir.path().join("campaign.png");
    let v = ok(&kessler(&[
        "plan",
        "--scenario",
        sc,
        "--planner",
        "greedy,beam,exact",
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]));
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // Every planner's plan is drawn, not only the first's (issue 36).
    for other in ["campaign-beam.png", "campaign-exact.png"] {
        let p = dir.path().join(other);
        assert!(
            std::fs::metadata(&p).is_ok_and(|m| m.len() > 10_000),
            "{other}"
        );
    }
    let plans = v["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 3);
    for p in plans {
        assert_eq!(p["objective"], "max-visits");
        assert_eq!(p["candidates"], 20);
        assert_eq!(p["dv_budget_km_s"], 1.5);
        assert!(p["total_dv_km_s"].as_f64().unwrap() <= 1.5);
        assert!(p["end_s"].as_f64().unwrap() <= 3.0 * 86_400.0);
        let legs = p["legs"].as_array().unwrap();
        assert_eq!(legs.len() as u64, p["visits"].as_u64().unwrap());
        // What an independent check needs, on every leg.
        for l in legs {
            for key in ["depart_utc", "tof_s", "revs", "branch", "dv_km_s"] {
                assert!(!l[key].is_null(), "{key} missing: {l}");
            }
        }
    }
    assert_eq!(plans[2]["planner"], "exact");
    assert_eq!(plans[2]["proven"], true);
    let best = plans[2]["visits"].as_u64().unwrap();
    assert!(plans.iter().all(|p| p["visits"].as_u64().unwrap() <= best));
    // `score` of the exact plan's sequence says the same.
    let seq: Vec<String> = plans[2]["sequence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.to_string())
        .collect();
    if !seq.is_empty() {
        let scored = ok(&kessler(&[
            "score",
            "--scenario",
            sc,
            "--sequence",
            &seq.join(","),
            "--json",
        ]));
        assert_eq!(scored["visits"], plans[2]["visits"]);
        assert_eq!(scored["total_dv_km_s"], plans[2]["total_dv_km_s"]);
        assert_eq!(scored["legs"], plans[2]["legs"]);
    }
    score_errors_name_the_stop(sc);
}

/// A sequence that breaks the budget or names no candidate: a clear error, exit 1.
fn score_errors_name_the_stop(sc: &str) {
    let ids: Vec<String> = serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(sc).unwrap(),
    )
    .unwrap()["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["norad"].to_string())
        .collect();
    let out = kessler(&["score", "--scenario", sc, "--sequence", &ids.join(",")]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("does not fly under the scenario's rules (max-visits): stop "),
        "{e}"
    );
    for (seq, needle) in [
        ("99999", "NORAD 99999 is not a candidate"),
        ("depot", "no refuelling depot"),
        ("x1", "neither a NORAD id nor `depot`"),
    ] {
        let out = kessler(&["score", "--scenario", sc, "--sequence", seq]);
        assert_eq!(out.status.code(), Some(1));
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(needle) && !e.contains("panicked"), "{seq}: {e}");
    }
}

#[test]
fn campaign_evaluations_resume_restart_and_refuse_changed_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample_with(
        &sc,
        &[
            "--split",
            "eval",
            "--count",
            "2",
            "--objects",
            "10",
            "--seed",
            "8",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
        ],
    );
    let out = dir.path().join("eval");
    let run = |planners: &str, extra: &[&str]| {
        let mut args = vec![
            "evaluate",
            "--scenarios",
            sc.to_str().unwrap(),
            "--planners",
            planners,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        kessler(&args)
    };
    ok(&run("greedy,beam", &[]));
    let table = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 4, "{table}");
    // One results schema for every problem: a campaign's row has no TTR, but visits and weight.
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    assert_eq!(
        &header[..6],
        [
            "scenario",
            "planner",
            "ttr_s",
            "total_dv_km_s",
            "exec_s",
            "sequence"
        ]
    );
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!((col("ttr_s"), col("objective")), ("", "max-visits"));
    assert_eq!(col("candidates"), "10");
    assert_eq!(
        col("visits").parse::<usize>().unwrap(),
        col("sequence").split_whitespace().count()
    );
    assert!(
        std::fs::read_to_string(out.join("summary.md"))
            .unwrap()
            .contains("Against greedy")
    );
    // Run again: everything is journaled, nothing is redone, the rows are the same.
    let again = run("greedy,beam", &[]);
    ok(&again);
    assert!(String::from_utf8_lossy(&again.stderr).contains("4 of 4 runs already done"));
    // exec_s and oracle_s are wall times; everything else must match.
    let resumed = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(without_wall_times(&resumed), without_wall_times(&table));
    // Other planners: a different run, refused with what changed, unless --restart.
    let refused = run("greedy", &[]);
    assert_eq!(refused.status.code(), Some(1));
    let e = String::from_utf8_lossy(&refused.stderr);
    assert!(e.contains("planners") && !e.contains("panicked"), "{e}");
    ok(&run("greedy", &["--restart"]));
    let fresh = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(fresh.lines().count(), 1 + 2, "{fresh}");
    // A campaign row that its rules could not give is refused on resume, naming the figure.
    let journal = out.join("results.partial.csv");
    let good = std::fs::read_to_string(&journal).unwrap();
    let header: Vec<&str> = good.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (name, value, needle) in [
        ("weight", "99", "weight = 99 for"),
        ("end_s", "1e9", "after the horizon"),
        ("refuels", "3", "no depot"),
        ("total_dv_km_s", "99.5", "refuel(s) of a 3 km/s budget"),
        ("ttr_s", "5", "has no time to visit every object"),
        ("visits", "", "visits is empty"),
    ] {
        let mut lines: Vec<String> = good.lines().map(String::from).collect();
        let mut f: Vec<String> = lines[1].split(',').map(String::from).collect();
        f[col(name)] = value.to_string();
        lines[1] = f.join(",");
        std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
        let e = run("greedy", &[]);
        assert_eq!(e.status.code(), Some(1), "{name}");
        let msg = String::from_utf8_lossy(&e.stderr);
        assert!(
            msg.contains(needle) && msg.contains("results.partial.csv"),
            "{name}: {msg}"
        );
    }
}

/// One plan shape: `plan --json` of a tour and of a campaign have the same keys, plan and leg
/// alike, and the metrics that do not apply are `null`; `score --json` gives the same shape.
#[test]
fn tours_and_campaigns_print_one_plan_shape() {
    let dir = tempfile::tempdir().unwrap();
    sample(dir.path(), "1", "5");
    let tour = dir.path().join("scenario-000.json");
    let campaigns = dir.path().join("c");
    sample_with(
        &campaigns,
        &[
            "--count",
            "1",
            "--objects",
            "6",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
            "--horizon-days",
            "1",
        ],
    );
    let campaign = campaigns.join("scenario-000.json");
    let plan = |sc: &Path| {
        let v = ok(&kessler(&[
            "plan",
            "--scenario",
            sc.to_str().unwrap(),
            "--planner",
            "greedy",
            "--json",
        ]));
        v["plans"][0].clone()
    };
    let (t, c) = (plan(&tour), plan(&campaign));
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&t), keys(&c));
    assert_eq!(keys(&t["legs"][0]), keys(&c["legs"][0]));
    assert_eq!(t["objective"], "min-time");
    assert_eq!(c["objective"], "max-visits");
    assert!(t["ttr_s"].is_number() && t["weight"].is_null() && t["horizon_s"].is_null());
    assert!(c["ttr_s"].is_null() && c["weight"].is_number() && c["horizon_s"] == 86400.0);
    assert_eq!(t["visits"], 5);
    // score of the tour's own sequence: the same shape, the same figures.
    let seq: Vec<String> = t["sequence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let s = ok(&kessler(&[
        "score",
        "--scenario",
        tour.to_str().unwrap(),
        "--sequence",
        &seq.join(","),
        "--json",
    ]));
    assert_eq!(keys(&s), keys(&t));
    assert_eq!(s["ttr_s"], t["ttr_s"]);
    assert!(s["planner"].is_null() && s["exec_s"].is_null());
    // One evaluation compares planners on one kind of problem: a folder that mixes is refused.
    std::fs::copy(&campaign, dir.path().join("scenario-009.json")).unwrap();
    let out = kessler(&[
        "evaluate",
        "--scenarios",
        dir.path().to_str().unwrap(),
        "--planners",
        "greedy",
        "--out",
        dir.path().join("mixed").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains(
            "the scenarios mix objectives: scenario-000 is min-time but scenario-009 is max-visits"
        ),
        "{e}"
    );
}
