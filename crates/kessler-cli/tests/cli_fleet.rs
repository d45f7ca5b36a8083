//! `kessler fleet solve` and `kessler fleet check` as a user runs them: a small GTOC9 instance
//! (10 debris) solved into mission files, checked (last line `J = … MEUR`, exit 0), resumed,
//! refused when its inputs change, and a broken file rejected with a non-zero exit; and never
//! writing over, replacing or removing one of their inputs, even with `--force` (issue 36):
//! an input inside the folder a command writes is refused before anything is written.

use std::path::Path;
use std::process::{Command, Output};

const IDS: &str = "81,62,57,95,103,45,11,82,71,115";

fn kessler(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(args)
        .output()
        .unwrap()
}

/// `fleet solve --quick` of two GTOC9 debris into `out`.
fn solve_two_quickly(out: &Path) -> Output {
    let out = out.to_str().unwrap();
    kessler(&[
        "fleet", "solve", "--debris", "81,62", "--out", out, "--quick",
    ])
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn solve_check_resume_and_refuse() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    let out_s = out.to_str().unwrap();
    let o = kessler(&[
        "fleet",
        "solve",
        "--problem",
        "gtoc9",
        "--debris",
        IDS,
        "--out",
        out_s,
        "--quick",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("mission-") && n.ends_with(".txt"))
        .collect();
    assert!(!files.is_empty() && files.len() <= 3, "{files:?}");
    for f in [
        "report.md",
        "gantt.png",
        "raan.png",
        "check.txt",
        "problem.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = kessler(&["fleet", "check", out_s]);
    let t = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", text(&o));
    let last = t.trim_end().lines().last().unwrap();
    let j: f64 = last
        .strip_prefix("J = ")
        .and_then(|r| r.strip_suffix(" MEUR"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(j > 55.0 && j < 55.0 * 3.0 + 60.0, "{last}");
    assert!(
        t.contains("10 of 10 targets removed, every rule kept"),
        "{t}"
    );

    // The same command again resumes: nothing is flown again, the same J comes out.
    let o = kessler(&[
        "fleet",
        "solve",
        "--problem",
        "gtoc9",
        "--debris",
        IDS,
        "--out",
        out_s,
        "--quick",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("resuming"), "{}", text(&o));
    assert!(text(&o).contains(last), "{}", text(&o));
    // Other inputs: refused, saying what changed.
    let o = kessler(&[
        "fleet", "solve", "--debris", IDS, "--out", out_s, "--quick", "--polish", "5",
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("polish_evaluations") && text(&o).contains("--force"),
        "{}",
        text(&o)
    );

    // Checked against a problem with two targets more, the campaign is incomplete: not
    // valid, and said so; --partial checks the missions that are there.
    let more = format!("{IDS},1,2");
    let o = kessler(&["fleet", "check", out_s, "--debris", &more]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("INCOMPLETE: 2 target(s) no mission removes (1 2)")
            && text(&o).contains("10 of 12 targets removed (incomplete)"),
        "{}",
        text(&o)
    );
    let o = kessler(&["fleet", "check", out_s, "--debris", &more, "--partial"]);
    assert!(o.status.success(), "{}", text(&o));

    // A broken file: the check fails and names the rule.
    let m1 = out.join("mission-01.txt");
    let body = std::fs::read_to_string(&m1).unwrap();
    let broken: Vec<String> = body
        .lines()
        .map(|l| {
            if l.starts_with('#') {
                return l.to_string();
            }
            let mut p: Vec<String> = l.split_whitespace().map(String::from).collect();
            // Every impulse 1 m/s larger in x.
            let dvx: f64 = p[7].parse().unwrap();
            p[7] = format!("{}", dvx + 1.0);
            p.join(" ")
        })
        .collect();
    std::fs::write(&m1, broken.join("\n")).unwrap();
    let o = kessler(&["fleet", "check", out_s]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("BROKEN") && t.trim_end().lines().last().unwrap().starts_with("J = "),
        "{t}"
    );

    // Bad input: a clear error, no panic.
    for (flag, value, says) in [
        ("--beam", "0", "--beam 0"),
        ("--pilot", "0", "--pilot 0"),
        ("--calibration", "1e308", "--calibration 1e308"),
    ] {
        let o = kessler(&[
            "fleet", "solve", "--debris", IDS, "--out", out_s, "--quick", flag, value,
        ]);
        assert!(
            !o.status.success() && text(&o).contains(says),
            "{flag} {value}: {}",
            text(&o)
        );
    }
    let o = kessler(&["fleet", "solve", "--debris", "1,x", "--out", out_s]);
    assert!(
        !o.status.success() && text(&o).contains("`x` is not a debris id"),
        "{}",
        text(&o)
    );
    let o = kessler(&["fleet", "check", dir.path().to_str().unwrap()]);
    assert!(
        !o.status.success() && text(&o).contains("no mission-*.txt"),
        "{}",
        text(&o)
    );
}

/// The `--sequence` of a fleet plan (`launch`, then `ID@arrive_s/revs` per target).
fn fleet_sequence(plan: &serde_json::Value) -> String {
    plan["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            if l["to"] == "launch" {
                "launch".to_string()
            } else {
                format!("{}@{}/{}", l["to"], l["arrive_s"], l["revs"])
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A fleet is a scenario like any other: `fleet solve` writes its scenario.json; `plan` with
/// each fleet planner gives the plan JSON of tours and campaigns (launch stops, `cost_meur`,
/// `missions`), `score` re-flies each plan to its cost, and `fleet-pilot` (the search
/// `--quick` runs) gives the campaign and the J that `fleet check` reads from the mission
/// files. `scenario sample --problem gtoc9` writes fleet scenarios.
#[test]
fn fleet_scenarios_plan_and_score_to_the_checked_j() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    let out_s = out.to_str().unwrap();
    let o = kessler(&["fleet", "solve", "--debris", IDS, "--out", out_s, "--quick"]);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let last = stdout.trim_end().lines().last().unwrap();
    let checked_j: f64 = last
        .trim_start_matches("J = ")
        .trim_end_matches(" MEUR")
        .parse()
        .unwrap();
    let scenario = out.join("scenario.json");
    let scenario_s = scenario.to_str().unwrap();
    let o = kessler(&[
        "plan",
        "--scenario",
        scenario_s,
        "--planner",
        "fleet-greedy,fleet-beam,fleet-pilot",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let plans = json["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 3);
    assert_eq!(json["scenario"]["kind"], "fleet");
    for p in plans {
        assert_eq!(p["objective"], "min-cost");
        assert!(p["ttr_s"].is_null() && p["weight"].is_null());
        assert_eq!(p["visits"], 10);
        assert_eq!(p["sequence"][0], "launch");
        let cost = p["cost_meur"].as_f64().unwrap();
        let missions = p["missions"].as_array().unwrap();
        let launches = p["sequence"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| **s == "launch")
            .count();
        assert_eq!(missions.len(), launches);
        let seq = fleet_sequence(p);
        let o = kessler(&[
            "score",
            "--scenario",
            scenario_s,
            "--sequence",
            &seq,
            "--json",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let scored: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let flown = scored["cost_meur"].as_f64().unwrap();
        assert!(
            (flown - cost).abs() < 1e-6,
            "{}: {flown} vs {cost}",
            p["planner"]
        );
    }
    let pilot = plans[2]["cost_meur"].as_f64().unwrap();
    assert!(
        (pilot - checked_j).abs() < 1e-3,
        "fleet-pilot {pilot} vs fleet check {checked_j}"
    );
    view_and_export(&out, &o_plan_json(&json, dir.path()), &json, checked_j);
    // A stop list that breaks a rule is refused with the rule named.
    let o = kessler(&[
        "score",
        "--scenario",
        scenario_s,
        "--sequence",
        "launch 81@0 62@99999999",
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("days between rendezvous"), "{}", text(&o));
    // A tour planner is refused on a fleet.
    let o = kessler(&["plan", "--scenario", scenario_s, "--planner", "greedy"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("min-cost"), "{}", text(&o));

    let samples = dir.path().join("samples");
    let o = kessler(&[
        "scenario",
        "sample",
        "--problem",
        "gtoc9",
        "--objects",
        "6",
        "--count",
        "2",
        "--seed",
        "4",
        "--out",
        samples.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s0: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(samples.join("scenario-000.json")).unwrap())
            .unwrap();
    assert_eq!(s0["kind"], "fleet");
    assert_eq!(s0["targets"].as_array().unwrap().len(), 6);
    assert!(samples.join("scenario-001.json").exists());
}

/// The plan JSON written to a file.
fn o_plan_json(json: &serde_json::Value, dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("plan.json");
    std::fs::write(&path, serde_json::to_string(json).unwrap()).unwrap();
    path
}

/// The page's data block.
fn page_data(page: &std::path::Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).unwrap();
    let data = html
        .split("id=\"kessler-data\">")
        .nth(1)
        .and_then(|r| r.split("</script>").next())
        .unwrap();
    serde_json::from_str(data).unwrap()
}

/// `view` and `export` of a fleet: the folder `fleet solve` wrote and the plan file of its
/// scenario show every mission at the checked cost; the OEM has each spacecraft's segments,
/// the CZML one object per spacecraft; an edited plan file is refused.
fn view_and_export(
    folder: &std::path::Path,
    plan: &std::path::Path,
    json: &serde_json::Value,
    checked_j: f64,
) {
    let dir = plan.parent().unwrap();
    let page = dir.join("folder.html");
    let o = kessler(&[
        "view",
        folder.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let data = page_data(&page);
    assert_eq!(data["kind"], "fleet");
    let shown = &data["plans"][0];
    let cost = shown["cost_meur"].as_f64().unwrap();
    assert!((cost - checked_j).abs() < 1e-3, "{cost} vs {checked_j}");
    assert_eq!(shown["visits"], 10);
    let page = dir.join("plans.html");
    let o = kessler(&[
        "view",
        plan.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let data = page_data(&page);
    let plans = json["plans"].as_array().unwrap();
    assert_eq!(data["plans"].as_array().unwrap().len(), plans.len());
    for (shown, p) in data["plans"].as_array().unwrap().iter().zip(plans) {
        let (a, b) = (
            shown["cost_meur"].as_f64().unwrap(),
            p["cost_meur"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-3, "{}: {a} vs {b}", p["planner"]);
        assert_eq!(
            shown["missions"].as_array().unwrap().len(),
            p["missions"].as_array().unwrap().len()
        );
    }
    let oem = dir.join("pilot.oem");
    let o = kessler(&[
        "export",
        plan.to_str().unwrap(),
        "--format",
        "oem",
        "--planner",
        "fleet-pilot",
        "--step-s",
        "600",
        "--out",
        oem.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let text_oem = std::fs::read_to_string(&oem).unwrap();
    let mut ids: Vec<&str> = text_oem
        .lines()
        .filter_map(|l| l.strip_prefix("OBJECT_ID = "))
        .collect();
    ids.dedup();
    let missions = plans[2]["missions"].as_array().unwrap().len();
    assert_eq!(ids.len(), missions, "{ids:?}");
    assert!(ids.iter().all(|i| i.starts_with("KESSLER-SC-")), "{ids:?}");
    let czml = dir.join("folder.czml");
    let o = kessler(&[
        "export",
        folder.to_str().unwrap(),
        "--format",
        "czml",
        "--step-s",
        "600",
        "--out",
        czml.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let packets: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&czml).unwrap()).unwrap();
    let craft = packets
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["id"].as_str().unwrap().starts_with("spacecraft-"))
        .count();
    let targets = packets
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["id"].as_str().unwrap().starts_with("target-"))
        .count();
    assert_eq!(craft, data_missions(&page_data(&dir.join("folder.html"))));
    assert_eq!(targets, 10);
    // A plan whose cost was edited is not drawn.
    let mut edited = json.clone();
    edited["plans"][0]["cost_meur"] = serde_json::json!(1.0);
    let bad = dir.join("edited.json");
    std::fs::write(&bad, serde_json::to_string(&edited).unwrap()).unwrap();
    let o = kessler(&[
        "view",
        bad.to_str().unwrap(),
        "--out",
        dir.join("bad.html").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("cost_meur"), "{}", text(&o));
}

fn data_missions(data: &serde_json::Value) -> usize {
    data["plans"][0]["missions"].as_array().unwrap().len()
}

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// `args` fails, says why (naming `flag`), and leaves `input` as it was.
fn refused_and_intact(args: &[&str], input: &Path, flag: &str) {
    let before = std::fs::read(input).unwrap();
    let o = kessler(args);
    assert!(!o.status.success(), "{args:?} succeeded: {}", text(&o));
    assert!(text(&o).contains(flag), "{}", text(&o));
    assert_eq!(
        std::fs::read(input).unwrap(),
        before,
        "{args:?} changed its input"
    );
}

#[test]
fn solve_refuses_a_problem_file_inside_its_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    std::fs::create_dir_all(&out).unwrap();
    let out_s = out.to_str().unwrap();
    let debris = std::fs::read(repo("testdata/gtoc9/debris_data.txt")).unwrap();
    // Each a name solve writes or removes there: the report, the checker's verdict, a
    // mission file (removed by --force).
    for name in ["report.md", "check.txt", "mission-03.txt"] {
        let input = out.join(name);
        std::fs::write(&input, &debris).unwrap();
        let p = input.to_str().unwrap();
        for force in [false, true] {
            let mut args = vec!["fleet", "solve", "--problem", p, "--out", out_s, "--quick"];
            args.extend(["--debris", "81,62"]);
            if force {
                args.push("--force");
            }
            refused_and_intact(&args, &input, "--problem");
        }
        std::fs::remove_file(&input).unwrap();
    }
}

#[test]
fn refly_refuses_its_published_file_inside_its_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r741");
    std::fs::create_dir_all(&out).unwrap();
    let input = out.join("mission-05.txt");
    std::fs::copy(repo("testdata/gtoc9/mtsdp-result741-final.txt"), &input).unwrap();
    let args = [
        "fleet",
        "refly",
        "--mtsdp",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ];
    refused_and_intact(&args, &input, "--mtsdp");
}

#[test]
fn check_report_never_writes_over_its_problem_file() {
    let dir = tempfile::tempdir().unwrap();
    let best = repo("docs/gtoc9/best");
    std::fs::copy(
        best.join("mission-01.txt"),
        dir.path().join("mission-01.txt"),
    )
    .unwrap();
    let input = dir.path().join("report.md");
    std::fs::copy(repo("testdata/gtoc9/debris_data.txt"), &input).unwrap();
    let args = [
        "fleet",
        "check",
        dir.path().to_str().unwrap(),
        "--problem",
        input.to_str().unwrap(),
        "--report",
        "--force",
        "--partial",
    ];
    refused_and_intact(&args, &input, "input");
}

#[test]
fn a_catalogue_edited_in_place_is_another_problem_and_a_folder_is_checked_from_anywhere() {
    let dir = tempfile::tempdir().unwrap();
    let cat = dir.path().join("cat.tle");
    std::fs::copy(
        repo("testdata/data/cosmos-2251-debris-2021-10-02.tle"),
        &cat,
    )
    .unwrap();
    // Run where the catalogue is, with a relative path (problem.json records it as given).
    let solve = |extra: &[&str]| {
        let mut args = vec!["fleet", "solve", "--problem", "cat.tle", "--first", "3"];
        args.extend(["--window-days", "200", "--out", "fleet", "--quick"]);
        args.extend(extra);
        Command::new(env!("CARGO_BIN_EXE_kessler"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let o = solve(&[]);
    assert!(o.status.success(), "{}", text(&o));
    // From another directory: the recorded relative path is found beside the folder.
    let fleet = dir.path().join("fleet");
    let o = Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(["fleet", "check", fleet.to_str().unwrap()])
        .current_dir("/")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("J = "), "{}", text(&o));
    // The same file spelled otherwise is the same input: the resume goes on.
    let mut args = vec!["fleet", "solve", "--problem", "./cat.tle", "--first", "3"];
    args.extend(["--window-days", "200", "--out", "fleet", "--quick"]);
    let o = Command::new(env!("CARGO_BIN_EXE_kessler"))
        .args(&args)
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    // The same path, other content: a resume is refused, naming it.
    let mut bytes = std::fs::read(&cat).unwrap();
    bytes.extend_from_slice(b"\n");
    std::fs::write(&cat, &bytes).unwrap();
    let o = solve(&[]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("problem_sha256"), "{}", text(&o));
    assert!(
        text(&o).contains("--force") && !text(&o).contains("--restart"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_stray_mission_file_and_a_window_for_gtoc9_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::copy(
        repo("docs/gtoc9/best/mission-01.txt"),
        out.join("mission-07.txt"),
    )
    .unwrap();
    let o = solve_two_quickly(&out);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("mission-07.txt"), "{}", text(&o));
    assert!(!out.join(".fleet").exists());
    let o = kessler(&[
        "fleet",
        "solve",
        "--window-days",
        "100",
        "--out",
        dir.path().join("g").to_str().unwrap(),
        "--quick",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("--window-days"), "{}", text(&o));
    assert!(!dir.path().join("g").exists());
}

#[test]
fn a_tampered_plan_a_foreign_folder_and_endless_budgets_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fleet");
    let out_s = out.to_str().unwrap();
    let solve = |extra: &[&str]| {
        let mut args = vec!["fleet", "solve", "--debris", "81,62,57,95", "--out", out_s];
        args.push("--quick");
        args.extend(extra);
        kessler(&args)
    };
    let o = solve(&[]);
    assert!(o.status.success(), "{}", text(&o));
    let plan_path = out.join(".fleet").join("plan.json");
    let good = std::fs::read_to_string(&plan_path).unwrap();
    let plan: serde_json::Value = serde_json::from_str(&good).unwrap();
    // Each edit of the plan, and what the refusal names.
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 5] = [
        ("the problem has 4", |p| {
            p["missions"][0]["targets"][0] = 99.into()
        }),
        ("outside the window", |p| {
            p["missions"][0]["arrivals_day"][0] = 1e308.into()
        }),
        ("holds no missions", |p| {
            p["missions"] = serde_json::json!([])
        }),
        ("est_j_meur is -1e308", |p| {
            p["est_j_meur"] = (-1e308).into()
        }),
        ("beam_width is 0", |p| p["options"]["beam_width"] = 0.into()),
    ];
    for (says, edit) in edits {
        let mut p = plan.clone();
        edit(&mut p);
        std::fs::write(&plan_path, p.to_string()).unwrap();
        for f in std::fs::read_dir(&out).unwrap().filter_map(|e| e.ok()) {
            if f.file_name().to_string_lossy().starts_with("mission-") {
                std::fs::remove_file(f.path()).unwrap();
            }
        }
        let o = solve(&[]);
        assert!(
            o.status.code() == Some(1) && text(&o).contains(says) && text(&o).contains("plan.json"),
            "{says}: {}",
            text(&o)
        );
    }
    // problem.json's values are named as its own, not as flags.
    let recorded = out.join("problem.json");
    let source: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&recorded).unwrap()).unwrap();
    for (field, value, says) in [
        (
            "window_days",
            serde_json::json!(-5.0),
            "window_days: -5 is not",
        ),
        ("first", serde_json::json!(0), "first: 0"),
        ("problem", serde_json::json!(""), "problem: empty"),
        ("debirs", serde_json::json!([1]), "unknown field `debirs`"),
    ] {
        let mut p = source.clone();
        p[field] = value;
        std::fs::write(&recorded, p.to_string()).unwrap();
        let o = kessler(&["fleet", "check", out_s]);
        assert!(
            !o.status.success() && text(&o).contains(says) && text(&o).contains("problem.json"),
            "{field}: {}",
            text(&o)
        );
    }
    // A folder a solve did not make: its files of a solve's names are not written over.
    let foreign = dir.path().join("mine");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("report.md"), "my notes").unwrap();
    let o = solve_two_quickly(&foreign);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("report.md"), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(foreign.join("report.md")).unwrap(),
        "my notes"
    );
    assert!(!foreign.join(".fleet").exists());
    // Flight budgets are bounded before any work.
    for flag in ["--nlp", "--polish"] {
        let o = solve(&[flag, "18446744073709551615"]);
        assert!(
            !o.status.success() && text(&o).contains("at most"),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn an_export_named_like_a_mission_file_inside_the_folder_it_reads_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fleet = dir.path().join("best");
    std::fs::create_dir_all(&fleet).unwrap();
    for e in std::fs::read_dir(repo("docs/gtoc9/best")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), fleet.join(e.file_name())).unwrap();
    }
    let out = fleet.join("mission-15.txt");
    let o = kessler(&[
        "export",
        fleet.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("mission file's name"), "{}", text(&o));
    assert!(!out.exists());
}
