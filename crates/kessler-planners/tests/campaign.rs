//! Campaign planners (SPEC §10) on real Iridium 33 debris under the `phasing` model: no plan
//! ever breaks its budget or horizon (checked leg by leg here, not by the planners' own code),
//! the window bound never rejects a leg that fits, exact is never beaten where it proves its
//! optimum, and a depot stop restores the budget.

mod common;

use common::scenarios;
use kessler_planners::campaign::{Campaign, CampaignPlan};
use kessler_planners::scenario::{Mission, ModelSpec, Objective, Refuel, Scenario};
use kessler_planners::{Dest, FlyError, PlannerRegistry, StopError};
use kessler_transfers::{Origin, PhasingModel};
use proptest::prelude::*;

fn campaign_scenario(size: usize, seed: u64, mission: Mission) -> Scenario {
    scenarios(ModelSpec::Phasing(PhasingModel::default()), size, 1, seed)
        .remove(0)
        .with_mission(mission, &[])
        .unwrap()
}

/// Every rule of SPEC §10, recomputed from the plan's legs alone.
fn assert_flies(c: &Campaign, plan: &CampaignPlan) {
    let m = c.rules();
    let (mut ready, mut since, mut total, mut end) = (0.0, 0.0, 0.0, 0.0);
    let mut seen = vec![false; c.len()];
    let mut last_depot = false;
    for (k, (d, leg)) in plan.stops.iter().enumerate() {
        assert_eq!(leg.ready_s, ready, "{}: stop {k} ready time", plan.planner);
        assert!(leg.depart_s >= leg.ready_s && leg.arrive_s > leg.depart_s);
        assert!(leg.dv_km_s.is_finite() && leg.dv_km_s >= 0.0);
        since += leg.dv_km_s;
        total += leg.dv_km_s;
        assert!(
            since <= m.dv_budget_km_s,
            "{}: stop {k}: {since} km/s spent since the last refuel, budget {}",
            plan.planner,
            m.dv_budget_km_s
        );
        assert!(
            leg.arrive_s <= m.horizon_s,
            "{}: stop {k} arrives after the horizon",
            plan.planner
        );
        end = leg.arrive_s;
        match d {
            Dest::Object(i) => {
                assert!(!seen[*i], "{}: object {i} visited twice", plan.planner);
                seen[*i] = true;
                ready = leg.arrive_s + m.service_s;
                last_depot = false;
            }
            Dest::Launch => panic!("{}: a campaign has no launches", plan.planner),
            Dest::Depot => {
                assert!(m.refuel.is_some() && !last_depot);
                since = 0.0;
                ready = leg.arrive_s + m.refuel.unwrap().refuel_s;
                last_depot = true;
            }
        }
    }
    assert_eq!(plan.visits, seen.iter().filter(|s| **s).count());
    assert!((plan.dv_km_s - total).abs() < 1e-9);
    assert_eq!(plan.end_s, end);
    // And the plan is what `score` says of its stops.
    let flown = c.fly(&plan.dests(), false).unwrap();
    assert_eq!(flown.stops, plan.stops);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    #[test]
    fn no_plan_ever_exceeds_its_budget_or_horizon(
        seed in 0u64..1000,
        budget in 0.3f64..3.0,
        horizon_days in 0.5f64..4.0,
        service_s in 0.0f64..7200.0,
        depot in any::<bool>(),
    ) {
        let mut mission = Mission {
            objective: Objective::MaxVisits,
            dv_budget_km_s: budget,
            horizon_s: horizon_days * 86_400.0,
            service_s,
            refuel: None,
        };
        let probe = campaign_scenario(10, seed, mission);
        if depot {
            // A depot in the parking orbit, near the objects' mean plane.
            mission.refuel = Some(Refuel { depot: probe.parking(), refuel_s: 1800.0 });
        }
        let scenario = campaign_scenario(10, seed, mission);
        let planners = PlannerRegistry::builtin()
            .build_list("greedy,beam[width=4],mcts[iterations=20],mcts[rollout=random;iterations=20],ga[population=6;generations=3],local[max_rounds=1],exact[time_limit_s=20]", Objective::MaxVisits)
            .unwrap();
        for p in &planners {
            let c = scenario.problem().unwrap();
            let plan = p.planner.plan(&c, seed).unwrap();
            assert_flies(&c, &plan);
        }
    }
}

#[test]
fn the_window_bound_rejects_only_legs_that_do_not_fit() {
    let scenario = campaign_scenario(12, 5, Mission::default());
    let c = scenario.problem().unwrap();
    let start = c.start();
    let (mut rejected, mut kept) = (0, 0);
    for j in 0..c.len() {
        let bound = c.dv_lower_bound_km_s(&start, Dest::Object(j)).unwrap();
        let leg = c
            .oracle()
            .leg_between(Origin::Parking, Origin::Object(j), 0.0)
            .unwrap()
            .unwrap();
        assert!(
            bound <= leg.dv_km_s,
            "object {j}: bound {bound} > leg {}",
            leg.dv_km_s
        );
        if bound > c.budget_km_s() {
            rejected += 1;
            assert!(matches!(
                c.try_step(&start, Dest::Object(j)).unwrap(),
                Err(StopError::OverBudget { .. })
            ));
        } else {
            kept += 1;
        }
    }
    // Real debris of a 12-year-old cloud: most planes are too far apart for 3 km/s.
    println!(
        "bound rejects {rejected} of {} legs from the parking orbit",
        rejected + kept
    );
    assert!(rejected > 0 && kept > 0);
}

#[test]
fn exact_is_never_beaten_where_it_proves_the_optimum() {
    let mut proven = 0;
    for seed in 0..4 {
        let scenario = campaign_scenario(12, 100 + seed, Mission::default());
        let exact = PlannerRegistry::builtin()
            .build("exact", Objective::MaxVisits)
            .unwrap();
        let best = exact.plan(&scenario.problem().unwrap(), 0).unwrap();
        if best.proven_optimal != Some(true) {
            continue;
        }
        proven += 1;
        let c = scenario.problem().unwrap();
        assert_flies(&c, &best);
        for spec in ["greedy", "beam[width=16]", "mcts", "ga", "local"] {
            let other = PlannerRegistry::builtin()
                .build(spec, Objective::MaxVisits)
                .unwrap()
                .plan(&scenario.problem().unwrap(), 7)
                .unwrap();
            assert!(
                !Objective::MaxVisits.beats(&other.outcome(), &best.outcome()),
                "seed {seed}: {spec} {:?} beats exact {:?}",
                other.outcome(),
                best.outcome()
            );
        }
    }
    assert!(proven >= 3, "exact proved only {proven} of 4");
}

#[test]
fn mcts_searched_to_the_end_finds_the_proven_optimum_and_never_loses_to_greedy() {
    let registry = PlannerRegistry::builtin();
    let build = |spec: &str| registry.build(spec, Objective::MaxVisits).unwrap();
    let mut proven = 0;
    for seed in 0..3 {
        let scenario = campaign_scenario(7, 300 + seed, Mission::default());
        let c = scenario.problem().unwrap();
        let exact = build("exact").plan(&c, 0).unwrap();
        let greedy = build("greedy")
            .plan(&scenario.problem().unwrap(), 0)
            .unwrap();
        for spec in [
            "mcts[iterations=20000]",
            "mcts[rollout=random;iterations=20000]",
        ] {
            let c = scenario.problem().unwrap();
            let plan = build(spec).plan(&c, 3).unwrap();
            assert_flies(&c, &plan);
            assert!(
                !Objective::MaxVisits.beats(&greedy.outcome(), &plan.outcome()),
                "seed {seed}: greedy {:?} beats {spec} {:?}",
                greedy.outcome(),
                plan.outcome()
            );
            // The same seed, the same campaign.
            let again = build(spec).plan(&scenario.problem().unwrap(), 3).unwrap();
            assert_eq!(again.stops, plan.stops, "{spec}");
            if plan.proven_optimal == Some(true) {
                proven += 1;
                assert_eq!(exact.proven_optimal, Some(true));
                assert_eq!(plan.visits, exact.visits, "seed {seed}: {spec}");
            }
        }
    }
    assert!(
        proven >= 4,
        "mcts searched only {proven} of 6 trees to the end"
    );
}

#[test]
fn a_depot_stop_restores_the_budget() {
    // The depot in the parking orbit, near the objects' mean plane; first with an ample budget
    // to see what the legs cost.
    let probe = campaign_scenario(10, 11, Mission::default());
    let refuel = Some(Refuel {
        depot: probe.parking(),
        refuel_s: 3600.0,
    });
    let ample = Mission {
        dv_budget_km_s: 50.0,
        refuel,
        ..Mission::default()
    };
    let c = campaign_scenario(10, 11, ample).problem().unwrap();
    let plan = PlannerRegistry::builtin()
        .build("greedy", Objective::MaxVisits)
        .unwrap()
        .plan(&c, 0)
        .unwrap();
    let a = plan.order[0];
    let first = plan.stops[0].1.dv_km_s;
    let after_a = c.fly(&[Dest::Object(a)], false).unwrap();
    let to_depot = c
        .fly(&[Dest::Object(a), Dest::Depot], false)
        .unwrap()
        .dv_km_s
        - first;
    // An object whose leg from `a` costs more than the leg to the depot.
    let b = (0..c.len())
        .filter(|&j| j != a)
        .find(|&j| {
            c.try_step(&after_a, Dest::Object(j))
                .unwrap()
                .is_ok_and(|s| s.dv_km_s - first > to_depot * 1.01)
        })
        .expect("some leg from the first object costs more than the one to the depot");
    // A budget that the first leg and the depot leg just fit.
    let tight = Mission {
        dv_budget_km_s: (first + to_depot) * 1.001,
        refuel,
        ..Mission::default()
    };
    let c = campaign_scenario(10, 11, tight).problem().unwrap();
    // Without a refuel the second visit is over budget ...
    let e = c
        .fly(&[Dest::Object(a), Dest::Object(b)], false)
        .unwrap_err();
    assert!(
        matches!(
            e,
            FlyError::Stop {
                stop: 2,
                error: StopError::OverBudget { .. },
                ..
            }
        ),
        "{e}"
    );
    // ... after one the budget is whole again.
    let depot = c.fly(&[Dest::Object(a), Dest::Depot], false).unwrap();
    assert_eq!(depot.dv_since_refuel_km_s, 0.0);
    assert_eq!(depot.refuels, 1);
    assert_eq!(c.budget_left_km_s(&depot), c.budget_km_s());
    assert_eq!(depot.ready_s, depot.end_s + 3600.0);
    match c.fly(&[Dest::Object(a), Dest::Depot, Dest::Object(b)], false) {
        Ok(s) => assert!(s.dv_since_refuel_km_s <= c.budget_km_s() && s.visits == 2),
        // The leg from the depot may itself cost more than the whole budget: then the error
        // says so, at stop 3 — never a silent over-budget plan.
        Err(FlyError::Stop { stop: 3, .. }) => {}
        Err(e) => panic!("{e}"),
    }
    // Two depot stops in a row, a revisit and a depot that does not exist are refused.
    assert!(matches!(
        c.fly(&[Dest::Object(a), Dest::Depot, Dest::Depot], false),
        Err(FlyError::Stop {
            stop: 3,
            error: StopError::DepotTwice,
            ..
        })
    ));
    assert!(matches!(
        c.fly(&[Dest::Object(a), Dest::Object(a)], false),
        Err(FlyError::Stop {
            stop: 2,
            error: StopError::Revisit { .. },
            ..
        })
    ));
    let no_depot = campaign_scenario(10, 11, Mission::default())
        .problem()
        .unwrap();
    assert!(matches!(
        no_depot.fly(&[Dest::Depot], false),
        Err(FlyError::Stop {
            error: StopError::NoDepot,
            ..
        })
    ));
}

#[test]
fn exact_out_of_time_is_unproven_and_ties_are_not_rounding() {
    let scenario = campaign_scenario(12, 100, Mission::default());
    let rushed = PlannerRegistry::builtin()
        .build("exact[time_limit_s=0]", Objective::MaxVisits)
        .unwrap()
        .plan(&scenario.problem().unwrap(), 0)
        .unwrap();
    let greedy = PlannerRegistry::builtin()
        .build("greedy", Objective::MaxVisits)
        .unwrap()
        .plan(&scenario.problem().unwrap(), 0)
        .unwrap();
    assert_eq!(rushed.proven_optimal, Some(false));
    assert!(rushed.stats.stopped_by.is_some());
    // The limit is kept even inside greedy's start: what it has is a prefix of greedy's plan.
    assert!(greedy.order.starts_with(&rushed.order));

    // The same weights summed in two orders differ in the last bit; the tie goes to Δv.
    use kessler_planners::Outcome;
    let a = Outcome {
        weight: 0.1 + 0.2 + 0.3,
        dv_km_s: 2.0,
        end_s: 1.0,
        cost_meur: 0.0,
    };
    let b = Outcome {
        weight: 0.3 + 0.2 + 0.1,
        dv_km_s: 1.0,
        end_s: 1.0,
        cost_meur: 0.0,
    };
    assert_ne!(a.weight, b.weight);
    let o = Objective::MaxWeight;
    assert!(o.beats(&b, &a) && !o.beats(&a, &b));
}

/// Every campaign search keeps its time limit (within 10 % + 0.2 s, as the tour searches do),
/// however wide: a depth of a wide beam alone takes seconds (issue 24: `beam[width=256]` with
/// a 1 s limit took 3.7 s).
#[test]
fn campaign_searches_keep_their_time_limits() {
    let mission = Mission {
        dv_budget_km_s: 3.0,
        horizon_s: 7.0 * 86_400.0,
        ..Mission::default()
    };
    let scenario = campaign_scenario(40, 77, mission);
    for (spec, limit) in [
        ("beam[width=256;time_limit_s=0.5]", 0.5),
        ("mcts[iterations=1000000;time_limit_s=0.5]", 0.5),
        ("ga[generations=100000;time_limit_s=0.5]", 0.5),
        ("local[max_rounds=1000;time_limit_s=0.5]", 0.5),
    ] {
        let c = scenario.problem().unwrap();
        let plan = PlannerRegistry::builtin()
            .build(spec, Objective::MaxVisits)
            .unwrap()
            .plan(&c, 0)
            .unwrap();
        assert!(
            plan.stats.elapsed_s < limit * 1.1 + 0.2,
            "{spec}: {} s",
            plan.stats.elapsed_s
        );
        assert_flies(&c, &plan);
    }
}
