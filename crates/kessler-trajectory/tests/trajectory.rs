//! The chaser's path (`Trajectory`), the exports and the viewer's data, on real Iridium 33
//! debris: a campaign under `phasing` (waits, multi-revolution arcs, a depot) and a tour under
//! the paper model. The path is checked against what the legs say of it, independently of the
//! code that made it: every arc ends on its target, the burns are the legs' impulses, and the
//! chaser sits with each object it reached.

use std::path::Path;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::scenario::{
    Mission, ModelSpec, Refuel, Scenario, sample_scenarios, split_objects,
};
use kessler_planners::{Flight, PlannerRegistry, Problem};
use kessler_trajectory::export::{ExportFormat, ExportMeta, export};
use kessler_trajectory::trajectory::{SegmentKind, Trajectory, TrajectoryError, state_of};
use kessler_trajectory::view::{ViewPlan, view_data, view_html};
use kessler_transfers::{Origin, PhasingModel};

const IRIDIUM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../testdata/data/iridium-33-debris-2021-10-02.tle"
);

fn scenario(model: ModelSpec, size: usize, seed: u64) -> Scenario {
    let catalog = Catalog::load(Path::new(IRIDIUM), LoadOptions::default()).unwrap();
    let split = split_objects(&catalog, 2024);
    sample_scenarios(&catalog, &split.test, 1, size, &model, seed)
        .unwrap()
        .remove(0)
}

fn campaign() -> (Scenario, Problem) {
    let probe = scenario(ModelSpec::Phasing(PhasingModel::default()), 20, 5);
    let mission = Mission {
        dv_budget_km_s: 1.0,
        refuel: Some(Refuel {
            depot: probe.parking(),
            refuel_s: 3600.0,
        }),
        service_s: 1800.0,
        ..Mission::default()
    };
    let s = probe.with_mission(mission, &[]).unwrap();
    let p = s.problem().unwrap();
    (s, p)
}

fn plan(problem: &Problem, planner: &str) -> Flight {
    let plan = PlannerRegistry::builtin()
        .build(planner, problem.objective())
        .unwrap()
        .plan(problem, 0)
        .unwrap();
    let stops: Vec<_> = plan.stops.iter().map(|s| s.0).collect();
    problem.fly(&stops, true).unwrap()
}

/// Arcs end on their targets, burns are the legs' impulses, coasts are the bodies' states.
fn assert_path_is_the_plan(problem: &Problem, flight: &Flight) {
    let path = Trajectory::new(problem, &flight.stops).unwrap();
    assert_eq!(path.end_s(), flight.end_s);
    let mut legs = 0;
    for seg in path.segments() {
        assert!(seg.end_s > seg.start_s, "{seg:?}");
        let start = path.state_in(seg, seg.start_s).unwrap();
        let end = path.state_in(seg, seg.end_s).unwrap();
        match seg.kind {
            SegmentKind::Leg => {
                let (dest, leg) = &flight.stops[seg.leg.unwrap()];
                assert_eq!(seg.start_s, leg.depart_s);
                let before = state_of(problem, seg.at, leg.depart_s).unwrap();
                assert!((start.position_km - before.position_km).length() < 1e-9);
                let burn1 = start.velocity_km_s - before.velocity_km_s;
                assert!((burn1 - leg.dv_depart_km_s).length() < 1e-9);
                let target = state_of(problem, dest.origin(), leg.arrive_s).unwrap();
                let miss_km = (end.position_km - target.position_km).length();
                // The arc is flown from the first burn by Kepler's equation, not re-solved:
                // over 14 revolutions the solver's and the propagator's tolerances add up to
                // metres (7 m measured), far under a rendezvous sensor's reach.
                assert!(
                    miss_km < 0.02,
                    "leg {}: the arc misses its target by {miss_km} km",
                    legs + 1
                );
                let burn2 = target.velocity_km_s - end.velocity_km_s;
                let burn2_err = (burn2 - leg.dv_arrive_km_s).length();
                assert!(
                    burn2_err < 2e-5,
                    "leg {}: second burn off by {burn2_err} km/s",
                    legs + 1
                );
                legs += 1;
            }
            SegmentKind::Parking | SegmentKind::Coast => {
                for t in [seg.start_s, 0.5 * (seg.start_s + seg.end_s), seg.end_s] {
                    let body = state_of(problem, seg.at, t).unwrap();
                    let s = path.state_at(t).unwrap();
                    assert!((s.position_km - body.position_km).length() < 1e-9);
                }
            }
        }
    }
    assert_eq!(legs, flight.stops.len());
    // The path is continuous in position everywhere, burns included.
    for w in path.segments().windows(2) {
        let a = path.state_in(&w[0], w[0].end_s).unwrap();
        let b = path.state_in(&w[1], w[1].start_s).unwrap();
        assert!((a.position_km - b.position_km).length() < 0.02);
    }
    // At the last arrival the chaser has the target's velocity.
    let (dest, last) = flight.stops.last().unwrap();
    let s = path.state_at(last.arrive_s).unwrap();
    let target = state_of(problem, dest.origin(), last.arrive_s).unwrap();
    assert!((s.velocity_km_s - target.velocity_km_s).length() < 1e-12);
    assert!(matches!(
        path.state_at(last.arrive_s + 1.0),
        Err(TrajectoryError::OutOfRange { .. })
    ));
}

#[test]
fn a_campaigns_path_is_its_legs_waits_and_refuels() {
    let (_, problem) = campaign();
    let flight = plan(&problem, "beam");
    assert!(flight.visits >= 3, "{} visits", flight.visits);
    assert!(
        flight.stops.iter().any(|(_, l)| l.wait_s > 0.0),
        "no wait to check"
    );
    assert_path_is_the_plan(&problem, &flight);
}

#[test]
fn a_tours_path_is_its_legs() {
    let s = scenario(ModelSpec::default(), 8, 3);
    let problem = s.problem().unwrap();
    let flight = plan(&problem, "greedy");
    assert_path_is_the_plan(&problem, &flight);
}

#[test]
fn exports_hold_the_path_and_name_their_frame() {
    let (_, problem) = campaign();
    let flight = plan(&problem, "greedy");
    let path = Trajectory::new(&problem, &flight.stops).unwrap();
    let meta = ExportMeta {
        planner: "greedy",
        source: "test",
    };
    let oem = export(ExportFormat::Oem, &problem, &path, &meta, 60.0).unwrap();
    assert!(oem.starts_with("CCSDS_OEM_VERS = 2.0\n"));
    assert_eq!(oem.matches("META_START").count(), path.segments().len());
    assert_eq!(
        oem.matches("REF_FRAME = TEME").count(),
        path.segments().len()
    );
    assert_eq!(
        oem.matches("TIME_SYSTEM = UTC").count(),
        path.segments().len()
    );
    // CSV rows are the path's states at their times.
    let csv = export(ExportFormat::Csv, &problem, &path, &meta, 60.0).unwrap();
    let mut rows = csv.lines();
    assert_eq!(
        rows.next().unwrap(),
        "t_s,utc,segment,kind,leg,from,to,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,spacecraft"
    );
    let mut n = 0;
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        let t: f64 = f[0].parse().unwrap();
        let seg = &path.segments()[f[2].parse::<usize>().unwrap() - 1];
        let s = path.state_in(seg, t).unwrap();
        let x: f64 = f[7].parse().unwrap();
        assert!((x - s.position_km.x).abs() < 1e-5, "{row}");
        n += 1;
    }
    let span = path.end_s();
    assert!(n as f64 >= span / 60.0, "{n} rows over {span} s");
    // CZML: Earth-fixed, metres; its chaser has one interval per segment.
    let czml: serde_json::Value =
        serde_json::from_str(&export(ExportFormat::Czml, &problem, &path, &meta, 60.0).unwrap())
            .unwrap();
    let chaser = czml
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["id"] == "chaser")
        .unwrap();
    let intervals = chaser["position"].as_array().unwrap();
    assert_eq!(intervals.len(), path.segments().len());
    assert!(intervals.iter().all(|i| i["referenceFrame"] == "FIXED"));
    let r = &intervals[0]["cartesian"];
    let r_m = (r[1].as_f64().unwrap().powi(2)
        + r[2].as_f64().unwrap().powi(2)
        + r[3].as_f64().unwrap().powi(2))
    .sqrt();
    let want = path.state_at(0.0).unwrap().position_km.length() * 1000.0;
    assert!((r_m - want).abs() < 1.0, "{r_m} m vs {want} m");
    // Bad steps are refused, not sampled.
    for step in [0.0, -5.0, f64::NAN, 1e9] {
        assert!(export(ExportFormat::Csv, &problem, &path, &meta, step).is_err());
    }
}

#[test]
fn the_view_is_one_page_with_its_data_and_no_network() {
    let (s, problem) = campaign();
    let a = plan(&problem, "greedy");
    let b = plan(&problem, "beam");
    let plans = [
        ViewPlan {
            planner: "greedy",
            flight: &a,
        },
        ViewPlan {
            planner: "beam",
            flight: &b,
        },
    ];
    let data = view_data(&s, &problem, &plans, "t").unwrap();
    assert_eq!(data["plans"].as_array().unwrap().len(), 2);
    // Every candidate, the parking orbit and the depot have a track.
    assert_eq!(
        data["tracks"].as_array().unwrap().len(),
        s.objects().len() + 2
    );
    let step = data["step_s"].as_f64().unwrap();
    let samples = data["samples"].as_u64().unwrap() as usize;
    assert!(step * (samples - 1) as f64 >= data["span_s"].as_f64().unwrap());
    // A track's samples are its body's states.
    let k = 3;
    let track = &data["tracks"][2];
    let st: Vec<f64> = track["states"].as_array().unwrap()[6 * k..6 * k + 3]
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let want = state_of(&problem, Origin::Object(0), k as f64 * step)
        .unwrap()
        .position_km;
    assert!((glam::DVec3::new(st[0], st[1], st[2]) - want).length() < 1e-3);
    let html = view_html(&s, &problem, &plans, "a <title>").unwrap();
    assert!(html.contains("a &lt;title&gt;"));
    assert!(!html.contains("{{"), "a placeholder was left");
    for remote in ["src=\"http", "href=\"http", "import(", "fetch("] {
        assert!(!html.contains(remote), "the page must not load {remote}");
    }
    assert!(
        html.contains("The MIT License"),
        "three.js's licence must ride along"
    );
}
