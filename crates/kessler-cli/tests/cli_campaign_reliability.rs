//! The campaign, merge and train-campaign surfaces held to the tour surfaces' rules (issue 24):
//! an input is never an output, a bad option is an error naming it (never a panic), a journal
//! or shard row that was edited is refused (re-flown where its scenario is at hand), depot
//! stops are recorded as flown, and the messages say what is wrong.

mod common;

use std::path::Path;

use common::{IRIDIUM, fails_with, kessler, p, sample_with, stderr, succeeds, testdata};

/// Campaign scenarios: 12 Iridium 33 candidates, `phasing`, 1.5 km/s, 3 days.
fn campaigns(dir: &Path, count: &str) {
    sample_with(
        dir,
        &[
            "--split",
            "eval",
            "--count",
            count,
            "--objects",
            "12",
            "--seed",
            "3",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
            "--dv-budget-km-s",
            "1.5",
            "--horizon-days",
            "3",
        ],
    );
}

/// Tour scenarios: 6 objects, `paper`.
fn tours(dir: &Path) {
    sample_with(dir, &["--count", "2", "--objects", "6", "--seed", "5"]);
}

/// Edits column `column` of data row `row` (0-based) of a CSV file.
fn edit_csv(path: &Path, row: usize, column: &str, value: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    let mut fields: Vec<String> = lines[row + 1].split(',').map(String::from).collect();
    fields[k] = value.to_string();
    lines[row + 1] = fields.join(",");
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

fn column(path: &Path, row: usize, column: &str) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    lines
        .nth(row)
        .unwrap()
        .split(',')
        .nth(k)
        .unwrap()
        .to_string()
}

#[test]
fn inputs_are_never_outputs() {
    let dir = tempfile::tempdir().unwrap();
    // 1. train-campaign's catalogue, with --force.
    let cat = dir.path().join("c.tle");
    std::fs::copy(testdata(IRIDIUM), &cat).unwrap();
    let before = std::fs::read(&cat).unwrap();
    fails_with(
        &kessler(&[
            "train-campaign",
            "--catalog",
            p(&cat),
            "--out",
            p(&cat),
            "--force",
        ]),
        &["is also an input"],
    );
    assert_eq!(std::fs::read(&cat).unwrap(), before);
    // 2. A policy named in a planner option is an input of `plan --plot`.
    let sc = dir.path().join("sc");
    campaigns(&sc, "1");
    let scenario = sc.join("scenario-000.json");
    let policy = dir.path().join("pol.png");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../kessler-learn/policies/ppo-campaign.json"),
        &policy,
    )
    .unwrap();
    let before = std::fs::read(&policy).unwrap();
    let spec = format!("ppo[decode=greedy;policy={}]", policy.display());
    fails_with(
        &kessler(&[
            "plan",
            "--scenario",
            p(&scenario),
            "--planner",
            &spec,
            "--plot",
            p(&policy),
            "--force",
        ]),
        &["is also an input"],
    );
    assert_eq!(std::fs::read(&policy).unwrap(), before);
    // 4. evaluate never writes into its scenarios' folder, and merge --force never deletes
    // scenario files.
    fails_with(
        &kessler(&[
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "greedy",
            "--out",
            p(&sc),
        ]),
        &["is the --scenarios folder"],
    );
    let shards: Vec<_> = (0..2).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        succeeds(&kessler(&[
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "greedy,beam[width=2]",
            "--shard",
            &format!("{k}/2"),
            "--out",
            p(s),
        ]));
    }
    // A folder that looks like an evaluation but holds scenario files.
    let mixed = dir.path().join("mixed");
    std::fs::create_dir(&mixed).unwrap();
    std::fs::copy(&scenario, mixed.join("scenario-000.json")).unwrap();
    std::fs::write(mixed.join("fingerprint.json"), "{}").unwrap();
    fails_with(
        &kessler(&[
            "merge",
            p(&shards[0]),
            p(&shards[1]),
            "--out",
            p(&mixed),
            "--force",
        ]),
        &["scenario-000.json", "would delete"],
    );
    assert!(mixed.join("scenario-000.json").exists());
    // Nor a note or a folder of the user's beside a real evaluation's files.
    let real = dir.path().join("real");
    succeeds(&kessler(&[
        "merge",
        p(&shards[0]),
        p(&shards[1]),
        "--out",
        p(&real),
    ]));
    std::fs::write(real.join("notes.txt"), "keep").unwrap();
    fails_with(
        &kessler(&[
            "merge",
            p(&shards[0]),
            p(&shards[1]),
            "--out",
            p(&real),
            "--force",
        ]),
        &["notes.txt", "would delete"],
    );
    assert!(real.join("notes.txt").exists());
    std::fs::remove_file(real.join("notes.txt")).unwrap();
    // Nor inside its scenarios/ folder.
    std::fs::create_dir_all(real.join("scenarios")).unwrap();
    std::fs::write(real.join("scenarios/notes.txt"), "keep").unwrap();
    fails_with(
        &kessler(&[
            "merge",
            p(&shards[0]),
            p(&shards[1]),
            "--out",
            p(&real),
            "--force",
        ]),
        &["scenarios/notes.txt", "would delete"],
    );
    std::fs::remove_dir_all(real.join("scenarios")).unwrap();
    succeeds(&kessler(&[
        "merge",
        p(&shards[0]),
        p(&shards[1]),
        "--out",
        p(&real),
        "--force",
    ]));
    // Scenarios inside an evaluation's folder (other than its own scenarios/).
    let par = dir.path().join("par");
    let inner = par.join("camp");
    std::fs::create_dir_all(&inner).unwrap();
    std::fs::copy(&scenario, inner.join("scenario-000.json")).unwrap();
    fails_with(
        &kessler(&[
            "evaluate",
            "--scenarios",
            p(&inner),
            "--planners",
            "greedy",
            "--out",
            p(&par),
        ]),
        &["is inside --out"],
    );
}

#[test]
fn train_campaign_refuses_every_bad_option_before_the_expert_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pol.json");
    let cases: &[(&[&str], &str)] = &[
        (&["--batch-size", "0"], "batch size"),
        (&["--learning-rate", "NaN"], "learning rate"),
        (&["--learning-rate", "inf"], "learning rate"),
        (&["--learning-rate", "0"], "learning rate"),
        (&["--learning-rate", "1e300"], "got 1e300"),
        (&["--epochs", "0"], "epochs"),
        (&["--objects", "1"], "objects"),
        (&["--objects", "2"], "objects"),
        (&["--scenarios", "0"], "scenarios"),
        (&["--dv-budget-km-s", "1e300"], "1e300"),
        (&["--horizon-days", "1e300"], "1e300"),
        (&["--mission", "min-time"], "max-visits or max-weight"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["train-campaign", "--out", p(&out)];
        all.extend_from_slice(args);
        let o = kessler(&all);
        fails_with(&o, &[needle]);
        assert!(stderr(&o).len() < 400, "a short message: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote a policy");
    }
}

#[test]
fn edited_journal_rows_are_re_flown_and_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    campaigns(&sc, "2");
    let ev = dir.path().join("ev");
    let run = || {
        kessler(&[
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "greedy,beam[width=2]",
            "--out",
            p(&ev),
        ])
    };
    succeeds(&run());
    let journal = ev.join("results.partial.csv");
    let clean = std::fs::read_to_string(&journal).unwrap();
    // A greedy row of at least two visits (rows are journalled in the order they finish).
    let rows = clean.lines().count() - 1;
    let row = (0..rows)
        .find(|&r| {
            column(&journal, r, "planner") == "greedy"
                && column(&journal, r, "sequence").split_whitespace().count() >= 2
        })
        .expect("greedy visits two objects somewhere");
    let seq = column(&journal, row, "sequence");
    let mut permuted: Vec<&str> = seq.split_whitespace().collect();
    permuted.swap(0, 1);
    let edits: &[(usize, &str, String, &str)] = &[
        (row, "proven", "true".into(), "never proves"),
        (row, "sequence", permuted.join(" "), "fly"),
        (row, "total_dv_km_s", "0.01".into(), "total_dv_km_s = 0.01"),
        (row, "end_s", "1000".into(), "end_s = 1000"),
        (row, "disturbed_ttr_s", "5".into(), "no disturbance"),
        (row, "oracle_s", "1e9".into(), "more than any plan has"),
        (
            row,
            "sequence",
            format!(" {seq}"),
            "not as kessler writes it",
        ),
        (row, "stopped_by", "banana".into(), "none of the limits"),
    ];
    for (row, col, value, needle) in edits {
        std::fs::write(&journal, &clean).unwrap();
        edit_csv(&journal, *row, col, value);
        fails_with(&run(), &["results.partial.csv", needle]);
    }
    // A tour's TTR edited to 5 s.
    let tsc = dir.path().join("tours");
    tours(&tsc);
    let tev = dir.path().join("tev");
    let trun = || {
        kessler(&[
            "evaluate",
            "--scenarios",
            p(&tsc),
            "--planners",
            "greedy",
            "--out",
            p(&tev),
        ])
    };
    succeeds(&trun());
    let tj = tev.join("results.partial.csv");
    let tclean = std::fs::read_to_string(&tj).unwrap();
    edit_csv(&tj, 0, "ttr_s", "5");
    fails_with(&trun(), &["ttr_s = 5"]);
    // Huge numbers: refused, and short in the message (no 200 digits).
    std::fs::write(&tj, &tclean).unwrap();
    edit_csv(&tj, 0, "ttr_s", "1e200");
    edit_csv(&tj, 0, "end_s", "1e200");
    let o = trun();
    fails_with(&o, &["1e200", "more than any plan has"]);
    assert!(stderr(&o).len() < 400, "{}", stderr(&o));
}

#[test]
fn merge_checks_every_row_and_re_flies_it_with_its_scenarios() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("tours");
    tours(&sc);
    let shards: Vec<_> = (0..2).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        succeeds(&kessler(&[
            "evaluate",
            "--scenarios",
            p(&sc),
            "--planners",
            "greedy,beam[width=2]",
            "--shard",
            &format!("{k}/2"),
            "--out",
            p(s),
        ]));
    }
    let results = shards[0].join("results.csv");
    let clean = std::fs::read_to_string(&results).unwrap();
    let merge = |with_scenarios: bool| {
        let out = dir.path().join("merged");
        let mut args = vec![
            "merge",
            p(&shards[0]),
            p(&shards[1]),
            "--out",
            p(&out),
            "--force",
        ];
        if with_scenarios {
            args.extend(["--scenarios", p(&sc)]);
        }
        kessler(&args)
    };
    // A proof claimed for a planner that never proves.
    std::fs::write(&results, &clean).unwrap();
    let greedy_row = (0..clean.lines().count() - 1)
        .find(|&r| column(&results, r, "planner") == "greedy")
        .unwrap();
    edit_csv(&results, greedy_row, "proven", "true");
    fails_with(&merge(false), &["never proves"]);
    // 5. Not a number, or too big a one: an error, not a panic in the statistics.
    for bad in ["NaN", "inf", "-5"] {
        std::fs::write(&results, &clean).unwrap();
        edit_csv(&results, 0, "ttr_s", bad);
        fails_with(
            &merge(false),
            &["ttr_s", "not a finite, non-negative number"],
        );
    }
    std::fs::write(&results, &clean).unwrap();
    edit_csv(&results, 0, "ttr_s", "1e308");
    edit_csv(&results, 0, "end_s", "1e308");
    fails_with(&merge(false), &["more than any plan has"]);
    // 9. A TTR that is not the flight's: caught by its own figures without the scenarios
    // (a tour's TTR is its last arrival), re-flown with them.
    std::fs::write(&results, &clean).unwrap();
    edit_csv(&results, 0, "ttr_s", "100");
    fails_with(&merge(false), &["ttr_s = 100"]);
    std::fs::write(&results, &clean).unwrap();
    let seq = column(&results, 0, "sequence");
    let mut ids: Vec<&str> = seq.split_whitespace().collect();
    ids.swap(0, 1);
    edit_csv(&results, 0, "sequence", &ids.join(" "));
    fails_with(&merge(true), &["flies to"]);
    let e = succeeds(&merge(false));
    assert!(e.contains("not re-flown"), "{e}");
    std::fs::write(&results, &clean).unwrap();
    succeeds(&merge(true));
}

#[test]
fn depot_stops_are_recorded_as_flown() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("dep");
    sample_with(
        &sc,
        &[
            "--split",
            "eval",
            "--count",
            "3",
            "--objects",
            "12",
            "--seed",
            "3",
            "--model",
            "phasing",
            "--mission",
            "max-visits",
            "--dv-budget-km-s",
            "0.6",
            "--horizon-days",
            "3",
            "--refuel-depot",
            "709:86.35:305:0",
        ],
    );
    let scenario = sc.join("scenario-001.json");
    let out = kessler(&[
        "plan",
        "--scenario",
        p(&scenario),
        "--planner",
        "beam[width=2]",
        "--json",
    ]);
    succeeds(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let plan = &json["plans"][0];
    assert_eq!(plan["refuels"], 1, "{plan}");
    let seq: Vec<String> = plan["sequence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().map_or_else(|| v.to_string(), String::from))
        .collect();
    assert!(seq.contains(&"depot".to_string()), "{seq:?}");
    // `score` flies the recorded stops as they are.
    succeeds(&kessler(&[
        "score",
        "--scenario",
        p(&scenario),
        "--sequence",
        &seq.join(" "),
    ]));
    // And the evaluation records them so.
    let ev = dir.path().join("ev");
    succeeds(&kessler(&[
        "evaluate",
        "--scenarios",
        p(&sc),
        "--planners",
        "beam[width=2]",
        "--out",
        p(&ev),
    ]));
    let row = column(&ev.join("results.csv"), 1, "sequence");
    assert_eq!(row, seq.join(" "));
    // A rerun resumes from that journal (its rows re-fly).
    succeeds(&kessler(&[
        "evaluate",
        "--scenarios",
        p(&sc),
        "--planners",
        "beam[width=2]",
        "--out",
        p(&ev),
    ]));
}

#[test]
fn weights_that_would_round_away_a_visit_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("sc");
    campaigns(&sc, "1");
    let path = sc.join("scenario-000.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["mission"]["objective"] = "max-weight".into();
    v["objects"][0]["weight"] = 1e16.into();
    let edited = dir.path().join("w.json");
    std::fs::write(&edited, v.to_string()).unwrap();
    fails_with(
        &kessler(&["plan", "--scenario", p(&edited), "--planner", "greedy"]),
        &["weight", "1e16", "exact enough"],
    );
}

#[test]
fn messages_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let cat = testdata(IRIDIUM);
    // A decayed target: named as decayed, not as a missing Lambert arc.
    fails_with(
        &kessler(&[
            "leg",
            "--catalog",
            &cat,
            "--t0",
            "2021-11-15T00:00:00Z",
            "--from",
            "34898",
            "--to",
            "33858",
            "--model",
            "phasing",
        ]),
        &["33858", "decayed"],
    );
    // Huge numbers are short.
    let o = kessler(&[
        "leg",
        "--catalog",
        &cat,
        "--t0",
        "2021-10-02T00:00:00Z",
        "--from",
        "24946",
        "--to",
        "33773",
        "--ready",
        "1e300",
    ]);
    fails_with(&o, &["--ready", "1e300"]);
    assert!(stderr(&o).len() < 300, "{}", stderr(&o));
    // 14. A t0 far from the elements is warned about, as `plan` does.
    let o = kessler(&[
        "leg",
        "--catalog",
        &cat,
        "--t0",
        "2019-10-02T00:00:00Z",
        "--from",
        "24946",
        "--to",
        "33773",
    ]);
    assert!(
        stderr(&o).contains("days from the element epoch"),
        "{}",
        stderr(&o)
    );
    // --wait-max-s names itself.
    fails_with(
        &kessler(&[
            "leg",
            "--catalog",
            &cat,
            "--t0",
            "2021-10-02T00:00:00Z",
            "--from",
            "24946",
            "--to",
            "33773",
            "--model",
            "phasing",
            "--wait-max-s",
            "1e12",
        ]),
        &["--wait-max-s 1e12"],
    );
    // porkchop's ends are objects (a usage error: clap's exit code 2).
    let o = kessler(&[
        "porkchop",
        "--catalog",
        &cat,
        "--t0",
        "2021-10-02T00:00:00Z",
        "--from",
        "parking:780:86.4:0:0",
        "--to",
        "33773",
        "--out",
        p(&dir.path().join("x.png")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("between two objects"), "{}", stderr(&o));
    // An evaluation folder is not a scenario folder.
    let sc = dir.path().join("sc");
    campaigns(&sc, "1");
    let ev = dir.path().join("ev");
    succeeds(&kessler(&[
        "evaluate",
        "--scenarios",
        p(&sc),
        "--planners",
        "greedy",
        "--out",
        p(&ev),
    ]));
    fails_with(
        &kessler(&[
            "evaluate",
            "--scenarios",
            p(&ev),
            "--planners",
            "greedy",
            "--out",
            p(&dir.path().join("ev2")),
        ]),
        &["holds the outputs of an evaluation"],
    );
    // `local:START` on a campaign.
    let scenario = sc.join("scenario-000.json");
    fails_with(
        &kessler(&[
            "plan",
            "--scenario",
            p(&scenario),
            "--planner",
            "local:beam",
        ]),
        &["takes no start planner"],
    );
    // --plot's format is checked before planning.
    fails_with(
        &kessler(&[
            "plan",
            "--scenario",
            p(&scenario),
            "--planner",
            "greedy",
            "--plot",
            p(&dir.path().join("x.svg")),
        ]),
        &["PNG"],
    );
    // `train`'s learning rate has the same range as train-campaign's, checked before any file.
    let tq = dir.path().join("tq");
    fails_with(
        &kessler(&[
            "train",
            "--steps",
            "64",
            "--learning-rate",
            "10",
            "--out",
            p(&tq),
        ]),
        &["learning_rate must be in (0, 1]"],
    );
    assert!(!tq.exists(), "a refused train left {}", tq.display());
    // scenario sample: --count 0, a file as --out.
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    for (args, needle) in [
        (vec!["--count", "0"], "--count"),
        (vec!["--count", "1"], "is a file"),
    ] {
        let mut all = vec!["scenario", "sample", "--catalog", &cat];
        all.extend(args);
        all.extend(["--out", p(&file)]);
        let o = kessler(&all);
        fails_with(&o, &[needle]);
        assert_eq!(
            stderr(&o).matches("File exists").count(),
            0,
            "{}",
            stderr(&o)
        );
    }
}
