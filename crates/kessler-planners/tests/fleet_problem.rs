//! A fleet as a `min-cost` problem: a small GTOC9 instance written as a fleet scenario, read
//! back to the bit, planned by every fleet planner of the registry, and each plan re-flown by
//! `Problem::fly_fleet` (what `kessler score` does) to the planner's own cost; the rules it
//! checks, one broken at a time.

use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::{DEFAULT_FLIGHT, FleetProblem, FleetStop, fleet_stops};
use kessler_planners::scenario::{FleetScenario, sample_fleets};
use kessler_planners::{Dest, FlyError, Objective, PlannerRegistry, Problem};
use kessler_transfers::drift_leg::DriftLegOptions;

const IDS: [u32; 10] = [81, 62, 57, 95, 103, 45, 11, 82, 71, 115];

fn scenario() -> FleetScenario {
    let mut p = FleetProblem::gtoc9(&builtin_debris().unwrap());
    p.targets.retain(|t| IDS.contains(&t.id));
    FleetScenario::new(p).unwrap()
}

#[test]
fn the_default_flight_is_fleet_solve_quicks() {
    let quick = DriftLegOptions {
        polish_evaluations: 20,
        ..DriftLegOptions::default()
    };
    assert_eq!(DEFAULT_FLIGHT, quick);
}

#[test]
fn a_fleet_scenario_round_trips_and_samples_subsets() {
    let s = scenario();
    let text = s.to_json();
    let back = FleetScenario::from_json(&text, "mem").unwrap();
    assert_eq!(back.to_json(), text);
    let (a, b) = (&s.fleet().targets, &back.fleet().targets);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!((x.id, x.mean), (y.id, y.mean));
    }
    let p = back.problem().unwrap();
    assert_eq!(p.objective(), Objective::MinCost);
    assert_eq!(p.len(), 10);
    assert_eq!(p.objects()[0].norad, a[0].id);
    // A target's track is its secular-J2 state, seconds after the window's start.
    let t = &a[3];
    let day = t.mean.epoch_day + 3.25;
    let s_after = (day - back.fleet().rules.window_start_day) * 86_400.0;
    let want = t.state_at_day(&back.fleet().model, day);
    let got = p
        .oracle()
        .track(kessler_transfers::Origin::Object(3))
        .unwrap()
        .state_at(s_after)
        .unwrap();
    assert!((got.position_km - want.position_km).length() < 1e-6);

    let base = FleetScenario::new(FleetProblem::gtoc9(&builtin_debris().unwrap())).unwrap();
    let drawn = sample_fleets(&base, 3, 12, 7).unwrap();
    assert_eq!(drawn.len(), 3);
    let again = sample_fleets(&base, 3, 12, 7).unwrap();
    for (x, y) in drawn.iter().zip(&again) {
        assert_eq!(x.fleet().targets.len(), 12);
        assert_eq!(x.to_json(), y.to_json());
        assert_eq!(x.fleet().rules, base.fleet().rules);
    }
    assert_ne!(drawn[0].to_json(), drawn[1].to_json());
    assert!(sample_fleets(&base, 1, 124, 7).is_err());

    let bad = text.replacen("\"stay_days\": 5.0", "\"stay_days\": -1.0", 1);
    let e = FleetScenario::from_json(&bad, "f.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("f.json") && e.contains("rules.stay_days"), "{e}");
}

#[test]
fn every_fleet_planner_plans_and_its_plan_flies_to_its_cost() {
    let s = scenario();
    let registry = PlannerRegistry::builtin();
    let names: Vec<&str> = registry
        .entries()
        .iter()
        .filter(|e| e.objectives.contains(&Objective::MinCost))
        .map(|e| e.name)
        .collect();
    assert_eq!(names, ["fleet-greedy", "fleet-beam", "fleet-pilot"]);
    // A bad option gets the registry's one error.
    let e = registry
        .build_list("fleet-beam[beam=0]", Objective::MinCost)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("fleet-beam") && e.contains("beam"), "{e}");
    // A tour planner is refused on a fleet, and a fleet planner on a tour.
    assert!(registry.build_list("greedy", Objective::MinCost).is_err());
    assert!(
        registry
            .build_list("fleet-beam", Objective::MinTime)
            .is_err()
    );

    let planners = registry
        .build_list("fleet-greedy,fleet-pilot", Objective::MinCost)
        .unwrap();
    for p in &planners {
        let problem = s.problem().unwrap();
        let plan = p.planner.plan(&problem, 0).unwrap();
        let cost = plan.cost_meur.unwrap();
        let missions = plan.missions.as_ref().unwrap();
        assert_eq!(plan.visits, 10, "{}", p.label);
        assert_eq!(
            plan.dests().iter().filter(|d| **d == Dest::Launch).count(),
            missions.len()
        );
        assert_eq!(plan.stops[0].0, Dest::Launch);
        let sum: f64 = missions.iter().map(|m| m.cost_meur).sum();
        assert!((sum - cost).abs() < 1e-9);
        // Every mission costs at least its base; a mission's m0 is above the dry mass.
        assert!(
            missions
                .iter()
                .all(|m| m.cost_meur >= 55.0 && m.m0_kg > 2_000.0)
        );
        let flown = problem.fly_fleet(&fleet_stops(&plan.stops), false).unwrap();
        assert!(
            (flown.cost_meur - cost).abs() < 1e-6,
            "{}: flown {} planned {cost}",
            p.label,
            flown.cost_meur
        );
        assert_eq!(flown.sequence(), plan.order);
    }
}

#[test]
fn a_fleet_stop_list_that_breaks_a_rule_is_refused() {
    let s = scenario();
    let problem = s.problem().unwrap();
    let stop = |dest, day: f64| FleetStop {
        dest,
        arrive_s: day * 86_400.0,
        revs: 1,
    };
    // No launch first.
    let e = problem
        .fly_fleet(&[stop(Dest::Object(0), 10.0)], true)
        .unwrap_err();
    assert!(e.to_string().contains("begins with a launch"), "{e}");
    // Too long between two rendezvous.
    let e = problem
        .fly_fleet(
            &[
                stop(Dest::Launch, 10.0),
                stop(Dest::Object(0), 10.0),
                stop(Dest::Object(1), 50.0),
            ],
            true,
        )
        .unwrap_err();
    assert!(e.to_string().contains("between rendezvous"), "{e}");
    // The same target twice.
    let e = problem
        .fly_fleet(
            &[
                stop(Dest::Launch, 10.0),
                stop(Dest::Object(0), 10.0),
                stop(Dest::Launch, 60.0),
                stop(Dest::Object(0), 60.0),
            ],
            true,
        )
        .unwrap_err();
    assert!(e.to_string().contains("twice"), "{e}");
    // A mission before the window.
    let e = problem
        .fly_fleet(
            &[stop(Dest::Launch, -1.0), stop(Dest::Object(0), -1.0)],
            true,
        )
        .unwrap_err();
    assert!(e.to_string().contains("window"), "{e}");
    // One mission alone is not every target.
    let e = problem
        .fly_fleet(
            &[stop(Dest::Launch, 1.0), stop(Dest::Object(0), 1.0)],
            false,
        )
        .unwrap_err();
    assert!(matches!(e, FlyError::Incomplete { visited: 1, .. }), "{e}");
    // The tour rule refuses a fleet's one-by-one steps.
    let tour = problem.fly(&[Dest::Launch], true).unwrap_err();
    assert!(tour.to_string().contains("epochs"), "{tour}");
    let _: &Problem = &problem;
}

#[test]
fn a_catalogue_fleet_scenario_round_trips_its_tle_targets() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/data/cosmos-2251-debris-2021-10-02.tle"
    );
    let source = kessler_planners::fleet::FleetSource {
        problem: path.into(),
        debris: None,
        first: Some(4),
        window_days: Some(2922.0),
    };
    let s = FleetScenario::new(source.load().unwrap()).unwrap();
    let text = s.to_json();
    assert_eq!(text.matches("\"tle\"").count(), 4);
    let back = FleetScenario::from_json(&text, "mem").unwrap();
    assert_eq!(back.to_json(), text);
    let (f, g) = (s.fleet(), back.fleet());
    assert_eq!(f.rules, g.rules);
    // The same SGP4 states a year into the window.
    let day = f.rules.window_start_day + 365.0;
    for (a, b) in f.targets.iter().zip(&g.targets) {
        let (x, y) = (a.state_at_day(&f.model, day), b.state_at_day(&g.model, day));
        assert!((x.position_km - y.position_km).length() < 1e-6, "{}", a.id);
    }
}
