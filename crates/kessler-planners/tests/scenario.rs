//! Scenario files (round trip, errors), the object split and scenario sampling, and the
//! reference tours of testdata/reference/sequences-paper-model.csv scored from scenarios.

mod common;

use std::collections::HashSet;

use chrono::{TimeDelta, Timelike};
use common::{SEQUENCES, catalog};
use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_planners::Planner;
use kessler_planners::planners::FixedOrder;
use kessler_planners::scenario::sampling::T0_WINDOW_S;
use kessler_planners::scenario::{
    ModelSpec, Scenario, ScenarioError, SplitName, median_epoch, sample_scenarios, split_objects,
};
use kessler_transfers::{MinTimeModel, PaperModel, fly};

fn two_objects() -> Scenario {
    let objects = vec![catalog().objects[5].clone(), catalog().objects[9].clone()];
    Scenario::new(
        parse_utc("2021-10-02T06:00:00Z").unwrap(),
        None,
        ModelSpec::default(),
        objects,
    )
    .unwrap()
}

#[test]
fn json_round_trip_is_exact() {
    let parking = ParkingOrbit::new(700.0, 86.4, 297.2968, 12.5).unwrap();
    let mt = ModelSpec::MinTime(MinTimeModel {
        dv_leg_max_km_s: f64::INFINITY,
        service_time_s: 120.0,
        ..MinTimeModel::default()
    });
    let objects: Vec<_> = catalog().objects[20..24].to_vec();
    let t0 = parse_utc("2021-10-02T06:07:08.123456789Z").unwrap();
    for (parking, model) in [(None, ModelSpec::default()), (Some(parking), mt)] {
        let s = Scenario::new(t0, parking, model, objects.clone()).unwrap();
        let text = s.to_json();
        let back = Scenario::from_json(&text, "mem.json").unwrap();
        assert_eq!(back.to_json(), text);
        assert_eq!(back.t0(), t0, "sub-second epoch survives");
        assert_eq!(back.model(), &model);
        assert_eq!(back.parking(), s.parking());
        assert_eq!(back.has_explicit_parking(), parking.is_some());
        let norads: Vec<_> = back.objects().iter().map(|o| o.norad).collect();
        let expected: Vec<_> = objects.iter().map(|o| o.norad).collect();
        assert_eq!(norads, expected);
        assert_eq!(back.objects()[0].tle_lines, objects[0].tle_lines);
        // The same legs from the file as from memory.
        let order = [2, 0, 3, 1];
        let a = fly(&s.problem().unwrap(), &order).unwrap();
        let b = fly(&back.problem().unwrap(), &order).unwrap();
        assert_eq!(a, b);
        // The default parking orbit is SPEC §3's and is not written out.
        if parking.is_none() {
            assert!(!text.contains("\"parking\""));
            let default = ParkingOrbit::default_for(&objects).unwrap();
            assert_eq!(s.parking(), default);
        } else {
            assert!(text.contains("\"u_deg\": 12.5"));
        }
    }
    // Infinity is written as a string JSON can hold.
    let s = Scenario::new(t0, None, mt, objects).unwrap();
    assert!(s.to_json().contains("\"dv_leg_max_km_s\": \"inf\""));
}

#[test]
fn save_and_load_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.json");
    let s = two_objects();
    s.save(&path).unwrap();
    let back = Scenario::load(&path).unwrap();
    assert_eq!(back.to_json(), s.to_json());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("{\n  \"version\": 2,"), "{text}");
    // A version-1 file (every file before the objectives that visit every object) reads the
    // same, and says it was migrated.
    let v1 = text.replacen("\"version\": 2", "\"version\": 1", 1);
    let old = Scenario::from_json(&v1, "v1.json").unwrap();
    assert_eq!((old.migrated_from(), back.migrated_from()), (Some(1), None));
    assert_eq!(old.to_json(), s.to_json());
    assert!(text.contains("\"t0\": \"2021-10-02T06:00:00Z\""), "{text}");
    // Only the file is left behind (no temporary).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    let e =
        Scenario::from_catalog(catalog(), &[1], s.t0(), None, ModelSpec::default()).unwrap_err();
    assert!(e.to_string().contains("no object with NORAD id 1"), "{e}");
    let missing = Scenario::load(&dir.path().join("nope.json")).unwrap_err();
    assert!(matches!(missing, ScenarioError::Io { .. }));
    assert!(
        missing.to_string().contains("nope.json: cannot read"),
        "{missing}"
    );
}

fn load_err(text: &str) -> String {
    Scenario::from_json(text, "bad.json")
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_files_say_what_is_wrong() {
    let good: serde_json::Value = serde_json::from_str(&two_objects().to_json()).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        v.to_string()
    };

    let e = load_err("{\"version\": 1,\n \"t0\": ");
    assert!(e.starts_with("bad.json:2:"), "{e}");
    let e = load_err(&with(&|v| v["version"] = 3.into()));
    assert!(e.contains("unsupported scenario version 3"), "{e}");
    assert!(e.contains("reads versions 1 to 2"), "{e}");
    // The objectives of version 2 in a version-1 file are refused.
    let e = load_err(&with(&|v| {
        v["version"] = 1.into();
        v["mission"] = serde_json::json!({"objective": "min-dv"});
    }));
    assert!(
        e.contains("min-time and min-dv need scenario version 2"),
        "{e}"
    );
    let e = load_err(&with(&|v| {
        v.as_object_mut().unwrap().remove("version");
    }));
    assert!(e.contains("version: missing"), "{e}");
    let e = load_err(&with(&|v| v["t0"] = "yesterday".into()));
    assert!(e.contains("t0: invalid UTC instant \"yesterday\""), "{e}");
    let e = load_err(&with(&|v| v["extra"] = 1.into()));
    assert!(e.contains("unknown field `extra`"), "{e}");
    let e = load_err(&with(&|v| v["model"] = serde_json::json!({"name": "warp"})));
    assert!(e.contains("model: unknown model \"warp\""), "{e}");
    let e = load_err(&with(&|v| {
        v["model"] = serde_json::json!({"name": "paper", "tau_step_s": -30})
    }));
    assert!(e.contains("model: paper model: tau_step_s = -30"), "{e}");
    let e = load_err(&with(&|v| {
        v["parking"] = serde_json::json!({"alt_km": 20, "inc_deg": 86, "raan_deg": 0})
    }));
    assert!(
        e.contains("parking: invalid parking orbit: altitude 20 km"),
        "{e}"
    );
    let e = load_err(&with(&|v| v["objects"] = serde_json::json!([])));
    assert!(e.contains("no objects"), "{e}");
    let e = load_err(&with(&|v| {
        let first = v["objects"][0].clone();
        v["objects"][1] = first;
    }));
    assert!(
        e.contains("appears twice (objects[0] and objects[1])"),
        "{e}"
    );

    // A bad TLE names the object: index, name and NORAD id, and what is wrong.
    let obj = &good["objects"][1];
    let (norad, name) = (
        obj["norad"].as_u64().unwrap(),
        obj["name"].as_str().unwrap(),
    );
    let e = load_err(&with(&|v| {
        let l2 = v["objects"][1]["tle"][1].as_str().unwrap().to_string();
        let digit = if &l2[10..11] == "9" { "8" } else { "9" };
        let bad = format!("{}{}{}", &l2[..10], digit, &l2[11..]);
        v["objects"][1]["tle"][1] = bad.into();
    }));
    assert!(
        e.contains(&format!(
            "bad.json: objects[1] ({name}, NORAD {norad}): TLE line 2 checksum"
        )),
        "{e}"
    );
    let e = load_err(&with(&|v| {
        let l1 = v["objects"][1]["tle"][0].as_str().unwrap().to_string();
        v["objects"][1]["tle"][0] = l1[..40].into();
    }));
    assert!(
        e.contains("objects[1]") && e.contains("TLE line 1 has 40 characters"),
        "{e}"
    );
    let e = load_err(&with(&|v| v["objects"][1]["norad"] = 12345.into()));
    assert!(
        e.contains(&format!(
            "\"norad\" is 12345 but the TLE lines are for {norad}"
        )),
        "{e}"
    );
    let e = load_err(&with(&|v| v["objects"][1]["tle"][0] = "hello".into()));
    assert!(e.contains("TLE line 1 must start with \"1 \""), "{e}");
}

#[test]
fn objects_from_omm_get_tle_lines() {
    // An OMM JSON catalog made from two TLE objects (OMM objects carry no TLE lines).
    let src: Vec<_> = catalog().objects[40..42].to_vec();
    let omm: Vec<&sgp4::Elements> = src.iter().map(|o| &o.elements).collect();
    let json = serde_json::to_string(&omm).unwrap();
    let cat = Catalog::from_text(&json, "omm.json", LoadOptions::default()).unwrap();
    assert!(cat.objects.iter().all(|o| o.tle_lines.is_none()));
    let t0 = parse_utc("2021-10-02T12:00:00Z").unwrap();
    let s = Scenario::new(t0, None, ModelSpec::default(), cat.objects.clone()).unwrap();
    for (o, orig) in s.objects().iter().zip(&src) {
        let lines = o.tle_lines.as_ref().unwrap();
        assert_eq!(lines[0].len(), 69);
        let a = o.ephemeris.state_at(&t0).unwrap();
        let b = orig.ephemeris.state_at(&t0).unwrap();
        let d = (a.position_km - b.position_km).length();
        assert!(d < 1e-3, "written TLE moves the object by {d} km");
    }
    let back = Scenario::from_json(&s.to_json(), "x").unwrap();
    assert_eq!(back.to_json(), s.to_json());
}

#[test]
fn split_is_70_15_15_disjoint_and_seeded() {
    let cat = catalog();
    let n = cat.objects.len();
    assert_eq!(n, 332);
    let split = split_objects(cat, 2024);
    assert_eq!(
        (split.train.len(), split.test.len(), split.eval.len()),
        (232, 50, 50)
    );
    let all: HashSet<usize> = split
        .train
        .iter()
        .chain(&split.test)
        .chain(&split.eval)
        .copied()
        .collect();
    assert_eq!(all.len(), n);
    assert_eq!(split, split_objects(cat, 2024));
    assert_ne!(split.eval, split_objects(cat, 2025).eval);
    assert_eq!(split.get(SplitName::Eval), &split.eval[..]);
    assert_eq!("test".parse::<SplitName>().unwrap(), SplitName::Test);
    // The split depends on the objects, not on the record order of the file.
    let mut shuffled = cat.clone();
    shuffled.objects.reverse();
    let other = split_objects(&shuffled, 2024);
    let norads =
        |c: &Catalog, v: &[usize]| -> Vec<u32> { v.iter().map(|&i| c.objects[i].norad).collect() };
    assert_eq!(norads(cat, &split.eval), norads(&shuffled, &other.eval));
}

#[test]
fn sampled_scenarios_follow_spec_5() {
    let cat = catalog();
    let split = split_objects(cat, 2024);
    let median = median_epoch(cat).unwrap();
    let model = ModelSpec::default();
    let scenarios = sample_scenarios(cat, &split.eval, 20, 10, &model, 99).unwrap();
    assert_eq!(scenarios.len(), 20);
    let eval_norads: HashSet<u32> = split.eval.iter().map(|&i| cat.objects[i].norad).collect();
    let mut t0s = HashSet::new();
    for s in &scenarios {
        assert_eq!(s.objects().len(), 10);
        let ids: HashSet<u32> = s.objects().iter().map(|o| o.norad).collect();
        assert_eq!(ids.len(), 10, "distinct objects");
        assert!(ids.is_subset(&eval_norads));
        let t0 = s.t0();
        assert_eq!(t0.nanosecond(), 0, "whole seconds");
        assert!(t0 > median - TimeDelta::seconds(1));
        assert!(t0 < median + TimeDelta::seconds(T0_WINDOW_S));
        assert!(!s.has_explicit_parking());
        assert_eq!(s.model(), &model);
        t0s.insert(t0);
    }
    assert!(t0s.len() > 15, "t0 varies");
    // Seeded, and scenario k does not depend on the count.
    let again = sample_scenarios(cat, &split.eval, 5, 10, &model, 99).unwrap();
    for (a, b) in again.iter().zip(&scenarios) {
        assert_eq!(a.to_json(), b.to_json());
    }
    let other = sample_scenarios(cat, &split.eval, 1, 10, &model, 100).unwrap();
    assert_ne!(other[0].to_json(), scenarios[0].to_json());
    // Too large a scenario for the split is an error, not a panic.
    assert!(sample_scenarios(cat, &split.eval, 1, 51, &model, 1).is_err());
    assert!(sample_scenarios(cat, &split.eval, 1, 0, &model, 1).is_err());
}

/// The five reference tours (python-sgp4 + pykep), as scenarios with their explicit parking
/// orbit, scored by flying their order: TTR within 0.1 %.
#[test]
fn reference_sequences_score_to_their_ttr() {
    let text = std::fs::read_to_string(SEQUENCES).unwrap();
    let mut rows = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let t0 = parse_utc(f[0]).unwrap();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        let parking = ParkingOrbit::new(num(1), num(2), num(3), num(4)).unwrap();
        let ids: Vec<u32> = f[5]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let ttr_ref = num(6);
        let objects: Vec<_> = ids
            .iter()
            .map(|id| catalog().find(*id).unwrap().clone())
            .collect();
        let s = Scenario::new(
            t0,
            Some(parking),
            ModelSpec::Paper(PaperModel::default()),
            objects,
        )
        .unwrap();
        // Through the file format, so the file alone reproduces the score.
        let s = Scenario::from_json(&s.to_json(), "ref.json").unwrap();
        let oracle = s.problem().unwrap();
        let order = s.indices_of(&ids).unwrap();
        let plan = FixedOrder { order }.plan(&oracle, 0).unwrap();
        let rel = (plan.ttr_s() - ttr_ref).abs() / ttr_ref;
        assert!(rel < 1e-3, "TTR {} vs reference {ttr_ref}", plan.ttr_s());
        assert_eq!(plan.norad, ids);
        rows += 1;
    }
    assert_eq!(rows, 5);
}

// SPEC §10: the `mission` block and per-object weights, written and read back exactly, checked
// field by field; a campaign is never planned as the tour of every object.
#[test]
fn campaign_scenarios_round_trip_and_are_checked() {
    use kessler_planners::scenario::{Mission, Objective, Refuel};
    let depot = ParkingOrbit::new(780.0, 86.4, 120.0, 0.0).unwrap();
    let mission = Mission {
        objective: Objective::MaxWeight,
        dv_budget_km_s: 2.5,
        horizon_s: 3.0 * 86_400.0,
        service_s: 600.0,
        refuel: Some(Refuel {
            depot,
            refuel_s: 1_800.0,
        }),
    };
    let s = two_objects()
        .with_mission(mission, &[Some(2.0), None])
        .unwrap();
    assert_eq!(s.weights(), &[2.0, 1.0]);
    let text = s.to_json();
    let back = Scenario::from_json(&text, "c.json").unwrap();
    assert_eq!(back.mission(), &mission);
    assert_eq!(back.weights(), &[2.0, 1.0]);
    assert_eq!(back.to_json(), text);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["mission"]["objective"], "max-weight");
    assert_eq!(v["mission"]["refuel"]["depot"]["alt_km"], 780.0);
    assert_eq!(v["objects"][0]["weight"], 2.0);
    // Without a block: no mission, no weights, the file unchanged.
    let plain = two_objects();
    assert!(*plain.mission() == Mission::tour() && plain.weights() == [1.0, 1.0]);
    assert!(!plain.to_json().contains("mission") && !plain.to_json().contains("weight"));
    // One problem for both: the tour's rules are its model's, the campaign's its block's.
    let tour = plain.problem().unwrap();
    assert_eq!(tour.objective(), Objective::MinTime);
    assert_eq!(tour.budget_km_s(), f64::INFINITY);
    let campaign = back.problem().unwrap();
    assert_eq!(campaign.objective(), Objective::MaxWeight);
    assert_eq!(campaign.budget_km_s(), mission.dv_budget_km_s);
    assert!(campaign.refuels());

    let good: serde_json::Value = serde_json::from_str(&text).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        v.to_string()
    };
    let e = load_err(&with(&|v| v["mission"]["dv_budget_km_s"] = (-1.0).into()));
    assert!(
        e.starts_with("bad.json: mission: dv_budget_km_s: must be above 0"),
        "{e}"
    );
    let e = load_err(&with(&|v| v["mission"]["fuel"] = 1.into()));
    assert!(e.contains("mission: unknown field `fuel`"), "{e}");
    let e = load_err(&with(&|v| v["mission"]["objective"] = "max-visits".into()));
    assert!(
        e.contains("objects[0]") && e.contains("weight: 2, but the objective max-visits"),
        "{e}"
    );
    let e = load_err(&with(&|v| v["objects"][1]["weight"] = (-3.0).into()));
    assert!(
        e.contains("objects[1]") && e.contains("weight: must be 0 or in [1e-3, 1e6]"),
        "{e}"
    );
    // Weights whose sums would lose a visit to rounding (issue 24: 1e16 beside 1, 1.7e308).
    for w in [1e16, 1.7e308, 1e-4] {
        let e = load_err(&with(&|v| v["objects"][1]["weight"] = w.into()));
        assert!(
            e.contains("objects[1]") && e.contains("exact enough"),
            "{w}: {e}"
        );
    }
    let e = load_err(&with(&|v| {
        v.as_object_mut().unwrap().remove("mission");
    }));
    assert!(
        e.contains("objects[0]") && e.contains("only a campaign has weights"),
        "{e}"
    );
    let e = load_err(&with(&|v| {
        v["mission"]["refuel"]["depot"]["inc_deg"] = 200.0.into()
    }));
    assert!(
        e.contains("mission: refuel.depot: invalid parking orbit"),
        "{e}"
    );
    // `"refuel": null` is no depot; an empty block is SPEC §10's defaults.
    let s = Scenario::from_json(
        &with(&|v| {
            v["mission"] = serde_json::json!({"refuel": null});
            for o in v["objects"].as_array_mut().unwrap() {
                o.as_object_mut().unwrap().remove("weight");
            }
        }),
        "d.json",
    )
    .unwrap();
    assert_eq!(s.mission(), &Mission::default());
    assert_eq!(
        two_objects()
            .with_mission(Mission::default(), &[Some(1.0)])
            .unwrap_err()
            .to_string(),
        "<scenario>: objects: 1 weights for 2 objects"
    );
}
