//! Regression tests of the reliability issue: every numbered defect, tried the way a careful
//! user or an adversary would, must give a clear error (or the right result), never a panic,
//! a silent wrong result or a clobbered file.

use std::path::Path;
use std::process::Output;

mod common;
use common::{IRIDIUM, fails_with, kessler, p, sample, stderr, succeeds, testdata};

fn evaluate(sc: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["evaluate", "--scenarios", p(sc), "--out", p(out)];
    args.extend_from_slice(extra);
    kessler(&args)
}

/// A TLE line with its checksum recomputed (column 69).
fn with_checksum(line: &str) -> String {
    let body = &line[..68];
    let sum: u32 = body
        .bytes()
        .map(|b| match b {
            b'0'..=b'9' => u32::from(b - b'0'),
            b'-' => 1,
            _ => 0,
        })
        .sum();
    format!("{body}{}", sum % 10)
}

const L1: &str = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
const L2: &str = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

// 1. Resume only with the same inputs; journal rows are validated.
#[test]
fn resume_refuses_other_inputs_and_bad_journal_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (sc, out) = (dir.path().join("sc"), dir.path().join("out"));
    sample(&sc, "2", "4", "7");
    succeeds(&evaluate(&sc, &out, &["--planners", "greedy,random"]));
    assert!(out.join("fingerprint.json").exists());
    let again = evaluate(&sc, &out, &["--planners", "greedy,random"]);
    succeeds(&again);
    assert!(
        stderr(&again).contains("resuming: 4 of 4"),
        "{}",
        stderr(&again)
    );

    // Other planners, seed or disturbance: refused, naming what changed.
    fails_with(
        &evaluate(&sc, &out, &["--planners", "greedy"]),
        &["other inputs", "planners", "--restart"],
    );
    fails_with(
        &evaluate(
            &sc,
            &out,
            &["--planners", "greedy,random", "--planner-seed", "3"],
        ),
        &["planner_seed: was 0, now 3"],
    );
    fails_with(
        &evaluate(
            &sc,
            &out,
            &["--planners", "greedy,random", "--disturb", "600"],
        ),
        &["disturb_mean_s"],
    );
    // Scenarios with other contents under the same names.
    let other = dir.path().join("other");
    sample(&other, "2", "4", "8");
    fails_with(
        &evaluate(&other, &out, &["--planners", "greedy,random"]),
        &["scenarios: entry 1 was"],
    );
    // A policy file's contents count, not its name.
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();

    // --restart discards the old run.
    succeeds(&evaluate(
        &other,
        &out,
        &["--planners", "greedy", "--restart"],
    ));
    let rows = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(rows.lines().count(), 3, "{rows}");
    assert_ne!(rows, results);

    // A journal row with NaN, unknown objects or a wrong column count is an error.
    let journal = out.join("results.partial.csv");
    let good = std::fs::read_to_string(&journal).unwrap();
    let header = good.lines().next().unwrap().to_string();
    for (row, needle) in [
        // The one results schema: 19 columns (the last nine empty in older rows).
        (
            "scenario-001,greedy,NaN,inf,0,1 2 3,,,,,,,,,,,,,",
            "ttr_s = NaN",
        ),
        (
            "scenario-001,greedy,100,1,0,1 2 3 4,,,,,,,,,,,,,",
            "not in scenario",
        ),
        ("scenario-001,greedy,100", "results.partial.csv:"),
        (
            "scenario-009,greedy,100,1,0,1,,,,,,,,,,,,,",
            "unknown scenario",
        ),
    ] {
        // scenario-001's good row replaced by the bad one.
        let lines: Vec<&str> = good
            .lines()
            .filter(|l| !l.starts_with("scenario-001,"))
            .collect();
        std::fs::write(&journal, format!("{}\n{row}\n", lines.join("\n"))).unwrap();
        let e = evaluate(&other, &out, &["--planners", "greedy"]);
        fails_with(&e, &[needle]);
        assert!(stderr(&e).contains("results.partial.csv"), "{}", stderr(&e));
    }
    assert!(header.starts_with("scenario,planner"));

    // Results without a fingerprint (an older kessler's) are not resumed.
    std::fs::write(&journal, &good).unwrap();
    std::fs::remove_file(out.join("fingerprint.json")).unwrap();
    fails_with(
        &evaluate(&other, &out, &["--planners", "greedy"]),
        &["without a fingerprint"],
    );
}

#[test]
fn sampled_scenarios_are_checked_against_the_options() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |count: &str| {
        kessler(&[
            "evaluate",
            "--catalog",
            &testdata(IRIDIUM),
            "--count",
            count,
            "--objects",
            "4",
            "--planners",
            "greedy",
            "--out",
            p(&out),
        ])
    };
    succeeds(&run("2"));
    succeeds(&run("2"));
    fails_with(&run("3"), &["holds other scenarios", "--restart"]);
}

// 2. States past decay are errors, and planners name the object.
#[test]
fn decayed_objects_are_reported_not_planned_through() {
    let at = "2022-10-04T04:33:46Z";
    let out = kessler(&[
        "catalog",
        "states",
        &testdata(IRIDIUM),
        "--at",
        at,
        "--json",
    ]);
    succeeds(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let obj = v["objects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["norad"] == 33858)
        .unwrap();
    assert!(obj["position_km"].is_null(), "{obj}");
    assert!(
        obj["error"]
            .as_str()
            .unwrap()
            .contains("decayed or invalid"),
        "{obj}"
    );
    // A scenario with that object at that epoch: no plan, and the object is named.
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("s.json");
    let tle = std::fs::read_to_string(testdata(IRIDIUM)).unwrap();
    let lines: Vec<&str> = tle.lines().collect();
    let i = lines.iter().position(|l| l.starts_with("1 33858")).unwrap();
    let j = lines
        .iter()
        .position(|l| l.starts_with("1 ") && !l.starts_with("1 33858"))
        .unwrap();
    let scenario = serde_json::json!({
        "version": 1,
        "t0": at,
        "model": {"name": "paper"},
        "objects": [
            {"norad": 33858, "tle": [lines[i], lines[i + 1]]},
            {"norad": lines[j][2..7].trim().parse::<u32>().unwrap(), "tle": [lines[j], lines[j + 1]]},
        ]
    });
    std::fs::write(&sc, scenario.to_string()).unwrap();
    let plan = kessler(&[
        "plan",
        "--scenario",
        p(&sc),
        "--planner",
        "greedy",
        "--json",
    ]);
    fails_with(&plan, &["33858", "decayed or invalid"]);
    assert!(stderr(&plan).contains("warning"), "stale elements warned");
    assert!(!String::from_utf8_lossy(&plan.stdout).contains("km_s\": 3"));
}

// 3. Absurd option values are errors at parse time, never panics.
#[test]
fn absurd_planner_options_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc, "1", "4", "7");
    let s = sc.join("scenario-000.json");
    for spec in [
        "exact[time_limit_s=1e19]",
        "local[time_limit_s=1e300]",
        "ga[time_limit_s=-1]",
        "beam[width=0]",
    ] {
        fails_with(
            &kessler(&["plan", "--scenario", p(&s), "--planner", spec]),
            &[spec.split('[').next().unwrap()],
        );
    }
}

// 4. Outputs are never clobbered without --force, inputs never.
#[test]
fn outputs_need_force_and_inputs_are_never_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(
        &input,
        "case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,r2_z_km,tof_s,prograde,max_revs\n\
         a,398600.4418,7000,0,0,0,7000,0,1500,1,0\n",
    )
    .unwrap();
    let before = std::fs::read(&input).unwrap();
    let lambert = |out: &Path, force: bool| {
        let mut a = vec!["lambert", "--input", p(&input), "--output", p(out)];
        if force {
            a.push("--force");
        }
        kessler(&a)
    };
    fails_with(&lambert(&input, true), &["is also an input"]);
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let out = dir.path().join("out.csv");
    succeeds(&lambert(&out, false));
    fails_with(&lambert(&out, false), &["exists", "--force"]);
    succeeds(&lambert(&out, true));

    let sc = dir.path().join("sc");
    sample(&sc, "1", "3", "7");
    let again = kessler(&[
        "scenario",
        "sample",
        "--catalog",
        &testdata(IRIDIUM),
        "--count",
        "1",
        "--objects",
        "3",
        "--out",
        p(&sc),
    ]);
    fails_with(&again, &["already holds", "--force"]);

    let s = sc.join("scenario-000.json");
    let plot = dir.path().join("plan.png");
    std::fs::write(&plot, b"keep").unwrap();
    fails_with(
        &kessler(&["plan", "--scenario", p(&s), "--plot", p(&plot)]),
        &["exists", "--force"],
    );
    assert_eq!(std::fs::read(&plot).unwrap(), b"keep");
    fails_with(
        &kessler(&["plan", "--scenario", p(&s), "--plot", p(&s), "--force"]),
        &["PNG", ".png"],
    );
    let chop = dir.path().join("chop.png");
    std::fs::write(&chop, b"keep").unwrap();
    let porkchop = kessler(&[
        "porkchop",
        "--catalog",
        &testdata(IRIDIUM),
        "--t0",
        "2021-10-02T12:00:00Z",
        "--from",
        "24946",
        "--to",
        "33773",
        "--out",
        p(&chop),
    ]);
    fails_with(&porkchop, &["exists", "--force"]);
    assert_eq!(std::fs::read(&chop).unwrap(), b"keep");
}

// 7. A failed multi-revolution branch is its own row; the 0-rev solution stays.
#[test]
fn lambert_keeps_the_branches_that_converge() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(
        &input,
        "case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,r2_z_km,tof_s,prograde,max_revs\n\
         457135,398600.4418,-6297.111896,671.537561,-4492.280870,-6343.783103,723.594776,-4626.465893,2887.927,1,1\n",
    )
    .unwrap();
    let out = dir.path().join("out.csv");
    succeeds(&kessler(&[
        "lambert",
        "--input",
        p(&input),
        "--output",
        p(&out),
    ]));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let zero_rev = rows
        .iter()
        .find(|r| r.starts_with("457135,0,"))
        .unwrap_or_else(|| panic!("the 0-rev solution is kept: {text}"));
    assert!(zero_rev.ends_with(','), "no error on it: {zero_rev}");
    for r in &rows {
        let fields: Vec<&str> = r.split(',').collect();
        assert_eq!(fields.len(), 9, "{r}");
        for x in &fields[2..8] {
            assert!(x.is_empty() || x.parse::<f64>().unwrap().is_finite(), "{r}");
        }
    }
}

// 8 and 13. score: a partial tour is an error unless --partial; repeats name the NORAD id.
#[test]
fn score_refuses_partial_tours_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    sample(&sc, "1", "4", "7");
    let s = sc.join("scenario-000.json");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    let ids: Vec<String> = file["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["norad"].to_string())
        .collect();
    let prefix = ids[..2].join(" ");
    fails_with(
        &kessler(&["score", "--scenario", p(&s), "--sequence", &prefix]),
        &["visits 2 of the scenario's 4", "--partial", &ids[3]],
    );
    let v = kessler(&[
        "score",
        "--scenario",
        p(&s),
        "--sequence",
        &prefix,
        "--partial",
        "--json",
    ]);
    succeeds(&v);
    let v: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert_eq!(v["complete"], false);
    assert_eq!(v["visited"], 2);
    assert_eq!(v["legs"].as_array().unwrap().len(), 2);
    let full = kessler(&[
        "score",
        "--scenario",
        p(&s),
        "--sequence",
        &ids.join(","),
        "--json",
    ]);
    succeeds(&full);
    let full: serde_json::Value = serde_json::from_slice(&full.stdout).unwrap();
    assert_eq!(full["complete"], true);
    let twice = format!("{} {} {}", ids[0], ids[1], ids[0]);
    fails_with(
        &kessler(&["score", "--scenario", p(&s), "--sequence", &twice]),
        &[&format!("object {} twice", ids[0])],
    );
}

// 9. No NaN in summary.md: undefined statistics say why.
#[test]
fn summary_has_no_nan() {
    let dir = tempfile::tempdir().unwrap();
    let (sc, out) = (dir.path().join("sc"), dir.path().join("out"));
    sample(&sc, "1", "4", "7");
    succeeds(&evaluate(
        &sc,
        &out,
        &["--planners", "greedy,beam[width=1]"],
    ));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(!md.contains("NaN") && !md.contains("inf"), "{md}");
    assert!(md.contains("one sample"), "{md}");
    sample(&sc.join("../sc2"), "2", "4", "7");
    let out2 = dir.path().join("out2");
    succeeds(&evaluate(
        &dir.path().join("sc2"),
        &out2,
        &["--planners", "greedy,beam[width=1]"],
    ));
    let md = std::fs::read_to_string(out2.join("summary.md")).unwrap();
    assert!(!md.contains("NaN"), "{md}");
    assert!(md.contains("every difference equal"), "{md}");
}

// 10. Reads are bounded: a device or a garbage file fails at once.
#[test]
fn reads_stop_at_the_first_sign_of_garbage() {
    if Path::new("/dev/zero").exists() {
        fails_with(&kessler(&["catalog", "info", "/dev/zero"]), &["NUL byte"]);
    }
    let dir = tempfile::tempdir().unwrap();
    let long = dir.path().join("long.tle");
    std::fs::write(&long, vec![b'a'; 100_000]).unwrap();
    fails_with(
        &kessler(&["catalog", "info", p(&long)]),
        &["line 1 is longer than 4096 bytes"],
    );
    let garbage = dir.path().join("garbage.tle");
    std::fs::write(&garbage, "garbage line\n".repeat(400_000)).unwrap();
    fails_with(
        &kessler(&["catalog", "info", p(&garbage)]),
        &["garbage.tle:1"],
    );
}

// 11. Impossible inputs are rejected field by field.
#[test]
fn impossible_elements_and_values_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    // TLE inclination 999.9999 (checksum fixed so that only the value is wrong).
    let l2 = with_checksum(&L2.replace(" 51.6416", "999.9999"));
    let f = file("incl.tle", &format!("{L1}\n{l2}\n"));
    fails_with(
        &kessler(&["catalog", "info", p(&f)]),
        &["inclination 999.9999 outside"],
    );
    // Day of year 400.
    let l1 = with_checksum(&L1.replace("08264.51782528", "08400.51782528"));
    let f = file("doy.tle", &format!("{l1}\n{L2}\n"));
    fails_with(&kessler(&["catalog", "info", p(&f)]), &["day of year 400"]);
    // A catalog number twice.
    let f = file("dup.tle", &format!("{L1}\n{L2}\n{L1}\n{L2}\n"));
    fails_with(
        &kessler(&["catalog", "info", p(&f)]),
        &["25544 appears again (first at line 1)"],
    );
    let omm = |fields: &str| {
        format!(
            r#"[{{"OBJECT_NAME":"X","NORAD_CAT_ID":1,"EPOCH":"2021-10-02T00:00:00","MEAN_MOTION":15.0,"ECCENTRICITY":0.001,"INCLINATION":86.4,"RA_OF_ASC_NODE":10,"ARG_OF_PERICENTER":20,"MEAN_ANOMALY":30,"BSTAR":0.0001{fields}}}]"#
        )
    };
    for (name, patch, needle) in [
        (
            "incl.json",
            r#","INCLINATION":1e300"#,
            "inclination 1e300 outside",
        ),
        ("mm.json", r#","MEAN_MOTION":1e308"#, "inside the Earth"),
        (
            "epoch.json",
            r#","EPOCH":"1800-01-01T00:00:00""#,
            "outside the years 1957",
        ),
        (
            "type.json",
            r#","INCLINATION":true"#,
            "expected a number, found a boolean",
        ),
    ] {
        // A later key replaces the earlier one in a JSON object.
        let f = file(name, &omm(patch));
        let out = kessler(&["catalog", "info", p(&f)]);
        fails_with(&out, &[needle]);
        assert!(stderr(&out).len() < 600, "short message: {}", stderr(&out));
    }
    // A parking orbit at 1e9 km, a model parameter beyond its window.
    fails_with(
        &kessler(&[
            "leg",
            "--catalog",
            &testdata(IRIDIUM),
            "--t0",
            "2021-10-02T12:00:00Z",
            "--from",
            "parking:1e9:86.4:10:0",
            "--to",
            "24946",
        ]),
        &["altitude 1e9 km is above 50000 km"],
    );
    let sc = dir.path().join("sc");
    sample(&sc, "1", "3", "7");
    let s0 = sc.join("scenario-000.json");
    let text = std::fs::read_to_string(&s0).unwrap().replace(
        "\"refine_half_width_s\": 30.0",
        "\"refine_half_width_s\": 1e9",
    );
    let s1 = file("wide.json", &text);
    fails_with(
        &kessler(&["plan", "--scenario", p(&s1)]),
        &["refine_half_width_s", "must not exceed the τ window"],
    );
    // Lambert r1 = 1e300 is out of range, not "collinear".
    let input = file(
        "l.csv",
        "case_id,mu_km3_s2,r1_x_km,r1_y_km,r1_z_km,r2_x_km,r2_y_km,r2_z_km,tof_s,prograde,max_revs\n\
         big,398600.4418,1e300,0,0,0,7000,0,1500,1,0\n",
    );
    let out = dir.path().join("l-out.csv");
    succeeds(&kessler(&[
        "lambert",
        "--input",
        p(&input),
        "--output",
        p(&out),
    ]));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("out of range") && !text.contains("collinear"),
        "{text}"
    );
}

// 12. --disturb is bounded.
#[test]
fn disturbance_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let (sc, out) = (dir.path().join("sc"), dir.path().join("out"));
    sample(&sc, "1", "3", "7");
    fails_with(
        &evaluate(&sc, &out, &["--planners", "greedy", "--disturb", "3e7"]),
        &["--disturb must be a mean time in (0, 86400] s"],
    );
}

/// The plan keys that are `null` where they do not apply (an unlimited budget or horizon, a
/// tour's weight and refuels, `score`'s planner and times, no optimality claim, a tour's or
/// campaign's fleet cost and missions).
const NULLABLE: [&str; 11] = [
    "cost_meur",
    "missions",
    "dv_budget_km_s",
    "horizon_s",
    "weight",
    "refuels",
    "planner",
    "exec_s",
    "oracle_s",
    "proven",
    "stopped_by",
];

/// Every number of a JSON value is finite (serde_json writes NaN and ±inf as `null`, so a
/// `null` is as bad as a non-finite number, except at the keys that are `null` by design),
/// and no leg is impossible.
fn assert_finite_json(v: &serde_json::Value, path: &str) {
    match v {
        serde_json::Value::Null
            if NULLABLE.iter().any(|k| path.ends_with(&format!(".{k}")))
                && !path.contains(".legs[") => {}
        serde_json::Value::Null => panic!("null (a NaN or inf?) at {path}"),
        serde_json::Value::Number(n) => {
            let x = n.as_f64().unwrap();
            assert!(x.is_finite(), "{x} at {path}");
            if path.ends_with("dv_km_s") {
                assert!((0.0..100.0).contains(&x), "impossible Δv {x} at {path}");
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                assert_finite_json(x, &format!("{path}[{i}]"));
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                assert_finite_json(x, &format!("{path}.{k}"));
            }
        }
        _ => {}
    }
}

/// Every field of a CSV file that is not plain text reads as a finite number.
fn assert_finite_csv(path: &Path) {
    let mut r = csv::Reader::from_path(path).unwrap();
    for row in r.records() {
        let row = row.unwrap();
        for field in row.iter() {
            let lower = field.to_ascii_lowercase();
            assert!(
                !(lower == "nan" || lower.contains("inf")),
                "{field} in {}",
                path.display()
            );
            if let Ok(x) = field.parse::<f64>() {
                assert!(x.is_finite(), "{field} in {}", path.display());
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(6))]

    #[test]
    fn every_number_in_plan_json_and_results_csv_is_finite(
        seed in 1u64..100_000,
        objects in 2usize..6,
        min_time in proptest::bool::ANY,
    ) {
        let dir = tempfile::tempdir().unwrap();
        let sc = dir.path().join("sc");
        let model = if min_time { "min-time" } else { "paper" };
        succeeds(&kessler(&[
            "scenario", "sample", "--catalog", &testdata(IRIDIUM), "--count", "1",
            "--objects", &objects.to_string(), "--seed", &seed.to_string(),
            "--model", model, "--out", p(&sc),
        ]));
        let s = sc.join("scenario-000.json");
        let out = kessler(&[
            "plan", "--scenario", p(&s), "--json", "--planner",
            "greedy,beam,ga[generations=3],exact[time_limit_s=0.5],local,random",
        ]);
        assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_finite_json(&v, "plan");
        let eval = dir.path().join("eval");
        let e = evaluate(&sc, &eval, &["--planners", "greedy,random", "--disturb", "600"]);
        assert!(!stderr(&e).contains("panicked"), "{}", stderr(&e));
        if eval.join("results.csv").exists() {
            assert_finite_csv(&eval.join("results.csv"));
        }
    }
}

// 5. A refused run leaves no files behind.
#[test]
fn a_refused_training_creates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    fails_with(
        &kessler(&["train", "--steps", "0", "--out", p(&out)]),
        &["total_steps must be at least 1"],
    );
    assert!(!out.exists(), "nothing written for a refused run");
}
