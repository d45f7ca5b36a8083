//! `kessler planners` and the one planner registry: every command reads planner specs the
//! same way and rejects a bad one with the same message, before any work.

mod common;

use common::kessler;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn planners_lists_every_planner_with_its_options() {
    let out = kessler(&["planners", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut names: Vec<&str> = Vec::new();
    for p in v.as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if !names.contains(&name) {
            names.push(name);
        }
    }
    assert_eq!(
        names,
        [
            "random",
            "greedy",
            "ga",
            "beam",
            "mcts",
            "exact",
            "local",
            "fleet-greedy",
            "fleet-beam",
            "fleet-pilot",
            "ppo",
            "ppo-search"
        ]
    );
    // One name, one entry per kind of problem, for disjoint objectives.
    let objectives = |name: &str| -> Vec<Vec<String>> {
        v.as_array()
            .unwrap()
            .iter()
            .filter(|p| p["name"] == name)
            .map(|p| {
                p["objectives"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|o| o.as_str().unwrap().to_string())
                    .collect()
            })
            .collect()
    };
    assert_eq!(
        objectives("beam"),
        [vec!["min-time"], vec!["max-visits", "max-weight"]]
    );
    assert_eq!(objectives("random"), [vec!["min-time", "min-dv"]]);
    assert_eq!(objectives("fleet-pilot"), [vec!["min-cost"]]);
    let get = |name: &str| {
        v.as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap()
    };
    assert_eq!(get("beam")["options"]["width"], 8);
    assert_eq!(get("ga")["options"]["population"], 100);
    assert_eq!(get("ga")["options"]["generations"], 100);
    assert_eq!(get("exact")["options"]["time_limit_s"], 60.0);
    assert_eq!(get("local")["options"]["start"], "greedy");
    assert_eq!(get("ppo")["options"]["policy"], "default");
    // Plain `ppo` is the guided fast mode; `ppo-search` the guided search.
    assert_eq!(get("ppo")["options"]["decode"], "auto");
    assert_eq!(get("ppo")["options"]["guide"], "default");
    assert_eq!(get("ppo-search")["options"]["guide"], "default");
    assert!(get("greedy")["options"].as_object().unwrap().is_empty());
    for p in v.as_array().unwrap() {
        assert!(!p["about"].as_str().unwrap().is_empty());
    }
    let text = kessler(&["planners"]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("width = 8"));
}

#[test]
fn plan_and_evaluate_reject_a_bad_spec_with_the_same_message() {
    let tmp = tempfile::tempdir().unwrap();
    let scen = tmp.path().join("scen");
    let out = kessler(&[
        "scenario",
        "sample",
        "--count",
        "1",
        "--objects",
        "4",
        "--out",
        scen.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let scenario = scen.join("scenario-000.json");
    for (bad, says) in [
        ("ga[population=0]", "population: must be at least 2"),
        ("ga[populaton=20]", "unknown option \"populaton\""),
        ("exact[time_limit_s=1e19]", "time_limit_s"),
        ("beam[width=2", "must end with ']'"),
        ("annealing", "unknown planner \"annealing\""),
    ] {
        let list = format!("greedy,{bad}");
        let plan = kessler(&[
            "plan",
            "--scenario",
            scenario.to_str().unwrap(),
            "--planner",
            &list,
        ]);
        let eval_dir = tmp.path().join("eval");
        let eval = kessler(&[
            "evaluate",
            "--scenarios",
            scen.to_str().unwrap(),
            "--planners",
            &list,
            "--out",
            eval_dir.to_str().unwrap(),
        ]);
        for o in [&plan, &eval] {
            assert!(!o.status.success(), "{bad} accepted");
            assert!(stderr(o).contains(says), "{bad}: {}", stderr(o));
        }
        assert_eq!(stderr(&plan), stderr(&eval), "{bad}");
        assert!(
            !eval_dir.join("results.csv").exists(),
            "{bad}: evaluate did work before rejecting the spec"
        );
    }
}
