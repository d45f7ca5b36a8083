//! `kessler view` and `kessler export` from the command line: both spellings of `view`, every
//! format of `export`, and a clear error (never a panic, never a file) for each bad input: a
//! plan from another scenario, an edited plan, an old plan file without its scenario, a bad
//! step, an existing output without --force, an input as the output.

mod common;

use std::path::Path;

use common::{fails_with, kessler, p, sample, succeeds};

/// A tour scenario and its `plan --json` file (greedy and beam).
fn planned(dir: &Path) -> (String, String) {
    sample(&dir.join("s"), "2", "6", "5");
    let scenario = dir.join("s/scenario-000.json");
    let out = kessler(&[
        "plan",
        "--scenario",
        p(&scenario),
        "--planner",
        "greedy,beam",
        "--json",
    ]);
    succeeds(&out);
    let plan = dir.join("plan.json");
    std::fs::write(&plan, &out.stdout).unwrap();
    (p(&scenario).to_string(), p(&plan).to_string())
}

#[test]
fn view_and_export_write_what_they_say() {
    let dir = tempfile::tempdir().unwrap();
    let (scenario, plan) = planned(dir.path());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(
        json["scenario"]["version"], 2,
        "plan --json carries its scenario"
    );
    let page = dir.path().join("v.html");
    let e = succeeds(&kessler(&["view", &plan, "--out", p(&page)]));
    assert!(e.contains("2 plans"), "{e}");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!doctype html>") && html.contains("id=\"kessler-data\""));
    let page2 = dir.path().join("w.html");
    succeeds(&kessler(&[
        "view",
        "--scenario",
        &scenario,
        "--planner",
        "greedy,ga",
        "--out",
        p(&page2),
    ]));
    assert!(
        std::fs::read_to_string(&page2)
            .unwrap()
            .contains("\"planner\":\"ga\"")
    );
    for (format, first) in [
        ("oem", "CCSDS_OEM_VERS = 2.0"),
        ("czml", "[{\"clock\""),
        ("csv", "t_s,utc,segment"),
    ] {
        let out = dir.path().join(format!("x.{format}"));
        succeeds(&kessler(&[
            "export",
            &plan,
            "--format",
            format,
            "--planner",
            "beam",
            "--out",
            p(&out),
        ]));
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(
            text.starts_with(first),
            "{format}: {}",
            &text[..80.min(text.len())]
        );
    }
}

#[test]
fn bad_inputs_are_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let (scenario, plan) = planned(dir.path());
    let d = dir.path();
    let out = d.join("x.oem");
    let o = p(&out);
    // Options.
    fails_with(
        &kessler(&[
            "export", &plan, "--format", "oem", "--step-s", "0", "--out", o,
        ]),
        &["--step-s"],
    );
    fails_with(
        &kessler(&[
            "export", &plan, "--format", "oem", "--step-s", "nan", "--out", o,
        ]),
        &["--step-s"],
    );
    fails_with(
        &kessler(&[
            "export",
            &plan,
            "--format",
            "oem",
            "--planner",
            "mcts",
            "--out",
            o,
        ]),
        &["mcts", "greedy, beam"],
    );
    fails_with(
        &kessler(&["view", &plan, "--out", p(&d.join("x.png"))]),
        &[".html"],
    );
    fails_with(
        &kessler(&["view", "--out", p(&d.join("x.html"))]),
        &["nothing to show"],
    );
    fails_with(
        &kessler(&[
            "view",
            &plan,
            "--planner",
            "greedy",
            "--out",
            p(&d.join("x.html")),
        ]),
        &["not both"],
    );
    assert!(!out.exists());
    // Another scenario: its NORAD ids are not there, or its figures do not fly.
    let other = d.join("s/scenario-001.json");
    fails_with(
        &kessler(&[
            "export",
            &plan,
            "--scenario",
            p(&other),
            "--format",
            "csv",
            "--out",
            o,
        ]),
        &["plan 1 (greedy)"],
    );
    // An edited figure.
    let text = std::fs::read_to_string(&plan).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dv = json["plans"][0]["total_dv_km_s"].as_f64().unwrap();
    json["plans"][0]["total_dv_km_s"] = serde_json::json!(dv * 0.9);
    let edited = d.join("edited.json");
    std::fs::write(&edited, json.to_string()).unwrap();
    fails_with(
        &kessler(&["view", p(&edited), "--out", p(&d.join("e.html"))]),
        &["total_dv_km_s", "edited"],
    );
    // The TTR and a leg's Δv are figures too (issue 36: they were shown re-flown).
    json["plans"][0]["total_dv_km_s"] = serde_json::json!(dv);
    for (field, says) in [("ttr_s", "ttr_s"), ("legs", "leg 1: the file says dv_km_s")] {
        let mut e = json.clone();
        if field == "legs" {
            let v = e["plans"][0]["legs"][0]["dv_km_s"].as_f64().unwrap();
            e["plans"][0]["legs"][0]["dv_km_s"] = serde_json::json!(v * 0.5);
        } else {
            let v = e["plans"][0]["ttr_s"].as_f64().unwrap();
            e["plans"][0]["ttr_s"] = serde_json::json!(v - 60.0);
        }
        std::fs::write(&edited, e.to_string()).unwrap();
        fails_with(
            &kessler(&["export", p(&edited), "--format", "csv", "--out", o]),
            &[says, "edited"],
        );
    }
    // An older plan file without its scenario, and with it.
    json.as_object_mut().unwrap().remove("scenario");
    let old = d.join("old.json");
    std::fs::write(&old, json.to_string()).unwrap();
    fails_with(
        &kessler(&["export", p(&old), "--format", "csv", "--out", o]),
        &["--scenario"],
    );
    succeeds(&kessler(&[
        "export",
        p(&old),
        "--scenario",
        &scenario,
        "--format",
        "csv",
        "--out",
        o,
    ]));
    // Not a plan file, an unknown stop.
    let junk = d.join("junk.json");
    std::fs::write(&junk, "{\"a\": 1}").unwrap();
    fails_with(
        &kessler(&["view", p(&junk), "--out", p(&d.join("j.html"))]),
        &["not a plan file"],
    );
    std::fs::write(&junk, "{\"sequence\": [1, 2]}").unwrap();
    fails_with(
        &kessler(&[
            "view",
            p(&junk),
            "--scenario",
            &scenario,
            "--out",
            p(&d.join("j.html")),
        ]),
        &["sequence[0] = 1"],
    );
    std::fs::write(&junk, "{\"plans\": [").unwrap();
    fails_with(
        &kessler(&["view", p(&junk), "--out", p(&d.join("j.html"))]),
        &["line 1"],
    );
    // Outputs: never over an existing file without --force, never over an input.
    fails_with(
        &kessler(&["export", &plan, "--format", "csv", "--out", o]),
        &["--force"],
    );
    succeeds(&kessler(&[
        "export", &plan, "--format", "csv", "--out", o, "--force",
    ]));
    fails_with(
        &kessler(&[
            "export", &plan, "--format", "csv", "--out", &plan, "--force",
        ]),
        &["input"],
    );
    fails_with(
        &kessler(&["view", &plan, "--out", &scenario, "--force"]),
        &[],
    );
    assert!(
        std::fs::read_to_string(&scenario)
            .unwrap()
            .contains("\"version\"")
    );
}

#[test]
fn evaluate_writes_a_report_that_opens_with_its_findings_and_links_a_view() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("s");
    sample(&sc, "3", "6", "9");
    let out = dir.path().join("eval");
    succeeds(&kessler(&[
        "evaluate",
        "--scenarios",
        p(&sc),
        "--planners",
        "greedy,beam,random",
        "--out",
        p(&out),
    ]));
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let findings = md.find("## Findings").expect("findings");
    assert!(
        findings < md.find("Table I").unwrap(),
        "the findings come first"
    );
    assert!(
        md.contains("**Fastest**") && md.contains("](pareto.png)"),
        "{md}"
    );
    assert!(out.join("pareto.png").exists());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Findings</h2>") && html.contains("href=\"view-scenario-000.html\""));
    let view = std::fs::read_to_string(out.join("view-scenario-000.html")).unwrap();
    for planner in ["greedy", "beam", "random"] {
        assert!(
            view.contains(&format!("\"planner\":\"{planner}\"")),
            "{planner}"
        );
    }
}

/// What an adversarial probe of both commands found, held fixed.
#[test]
fn hostile_names_and_odd_outputs_are_handled() {
    let dir = tempfile::tempdir().unwrap();
    let (_, plan) = planned(dir.path());
    let d = dir.path();
    // `<!--<script>` in any text must not reach the page's script blocks unescaped.
    let page = d.join("t.html");
    succeeds(&kessler(&[
        "view",
        &plan,
        "--title",
        "<!--<script>",
        "--out",
        p(&page),
    ]));
    let html = std::fs::read_to_string(&page).unwrap();
    let data = html.split("id=\"kessler-data\">").nth(1).unwrap();
    let data = &data[..data.find("</script>").unwrap()];
    assert!(!data.contains('<'), "a `<` in the data block");
    assert!(!html.contains("<!--<script>"));
    // A planner name with newlines cannot add OEM keywords.
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    json["plans"][0]["planner"] = serde_json::json!("greedy\nCENTER_NAME = MARS\nMETA_STOP");
    let odd = d.join("odd.json");
    std::fs::write(&odd, json.to_string()).unwrap();
    let oem = d.join("o.oem");
    succeeds(&kessler(&[
        "export",
        p(&odd),
        "--format",
        "oem",
        "--out",
        p(&oem),
    ]));
    let text = std::fs::read_to_string(&oem).unwrap();
    assert!(!text.lines().any(|l| l.starts_with("CENTER_NAME = MARS")));
    // A byte-order mark is not an error.
    let bom = d.join("bom.json");
    std::fs::write(
        &bom,
        format!("\u{feff}{}", std::fs::read_to_string(&plan).unwrap()),
    )
    .unwrap();
    succeeds(&kessler(&[
        "export",
        p(&bom),
        "--format",
        "csv",
        "--out",
        p(&d.join("b.csv")),
    ]));
    // A plan named like another's position is ambiguous.
    json["plans"][0]["planner"] = serde_json::json!("2");
    std::fs::write(&odd, json.to_string()).unwrap();
    fails_with(
        &kessler(&[
            "export",
            p(&odd),
            "--format",
            "csv",
            "--planner",
            "2",
            "--out",
            p(&d.join("a.csv")),
        ]),
        &["ambiguous"],
    );
    // A pipe is not replaced by a file, even with --force.
    let fifo = d.join("fifo");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        fails_with(
            &kessler(&[
                "export",
                &plan,
                "--format",
                "csv",
                "--out",
                p(&fifo),
                "--force",
            ]),
            &["not a regular file"],
        );
        assert!(!fifo.is_file());
    }
    // A huge number is shown as a number, and the step is checked first.
    let out = kessler(&[
        "export",
        &plan,
        "--format",
        "oem",
        "--step-s",
        "1e300",
        "--out",
        p(&d.join("z.oem")),
    ]);
    fails_with(&out, &["got 1e300"]);
    assert!(!common::stderr(&out).contains("holds 2 plans"));
}
