//! Planners: valid plans, exactness against brute force, determinism, infeasibility.

mod common;

use common::{assert_valid, brute_force, scenarios, ttr_range};
use kessler_planners::planners::{
    BeamPlanner, ExactMethod, ExactPlanner, FixedOrder, GaPlanner, GreedyPlanner, LocalOptions,
    LocalSearch, MctsPlanner, RandomPlanner, Rollout, Strategy,
};
use kessler_planners::scenario::ModelSpec;
use kessler_planners::{Objective, Plan, PlanError, Planner, PlannerRegistry, Problem};
use kessler_transfers::{LegOracle, MinTimeModel, Origin, PaperModel, fly};

/// A small GA budget for tests (the default 100 × 100 is for experiments).
fn small_ga() -> GaPlanner {
    GaPlanner {
        population: 30,
        generations: 20,
        ..GaPlanner::default()
    }
}

/// The heuristic planners, for "valid plan" and "exact is never worse" checks.
fn heuristics() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(RandomPlanner::default()),
        Box::new(GreedyPlanner),
        Box::new(small_ga()),
        Box::new(BeamPlanner::default()),
        Box::new(BeamPlanner {
            width: 1,
            merge: false,
        }),
        Box::new(LocalSearch::new(Box::new(GreedyPlanner))),
        Box::new(MctsPlanner {
            iterations: 30,
            ..MctsPlanner::default()
        }),
        Box::new(LocalSearch {
            start: Box::new(RandomPlanner::default()),
            options: LocalOptions {
                strategy: Strategy::BestImprovement,
                ..LocalOptions::default()
            },
        }),
    ]
}

/// Checks exact against brute force and every heuristic on one oracle; returns the optimum.
fn check_exact(oracle: &Problem, exact: &ExactPlanner, label: &str) -> f64 {
    let (best_order, best) = brute_force(oracle).expect("scenario has a feasible order");
    // Not a degenerate case where all orders tie.
    let (lo, hi, _) = ttr_range(oracle);
    assert_eq!(lo, best);
    assert!(hi > lo + 600.0, "{label}: TTR range {lo}..{hi}");
    let plan = exact.plan(oracle, 0).unwrap();
    assert_valid(oracle, &plan);
    assert_eq!(plan.proven_optimal, Some(true), "{label}");
    assert!(
        (plan.ttr_s() - best).abs() <= 1e-6,
        "{label}: exact {} ({:?}) vs brute force {best} ({best_order:?})",
        plan.ttr_s(),
        plan.order
    );
    for h in heuristics() {
        // A heuristic may dead-end where legs are infeasible; it must then say so.
        let p = match h.plan(oracle, 3) {
            Ok(p) => p,
            Err(PlanError::Infeasible { .. }) => continue,
            Err(e) => panic!("{label}: {}: {e}", h.name()),
        };
        assert_valid(oracle, &p);
        assert!(
            p.ttr_s() >= plan.ttr_s() - 1e-6,
            "{label}: {} found {} below exact {}",
            p.planner,
            p.ttr_s(),
            plan.ttr_s()
        );
    }
    best
}

#[test]
fn exact_matches_brute_force_paper() {
    // Three 6-object and one 7-object scenario; branch and bound with the model's leg bound.
    let model = ModelSpec::Paper(PaperModel::default());
    let mut cases = scenarios(model, 6, 3, 5);
    cases.extend(scenarios(model, 7, 1, 6));
    for (k, s) in cases.iter().enumerate() {
        let oracle = s.problem().unwrap();
        let exact = ExactPlanner {
            time_limit_s: None,
            ..ExactPlanner::default()
        };
        let best = check_exact(&oracle, &exact, &format!("paper scenario {k}"));
        // Without an incumbent and without a leg bound it still proves the same optimum.
        let bare = ExactPlanner {
            time_limit_s: None,
            incumbent_width: 0,
            min_leg_duration_s: Some(0.0),
            ..ExactPlanner::default()
        };
        let p = bare.plan(&oracle, 0).unwrap();
        assert_eq!(p.proven_optimal, Some(true));
        assert!((p.ttr_s() - best).abs() <= 1e-6);
    }
}

/// A `min-time` model whose legs are cheap (about 1 ms: a 6000 s wait and flight window on a
/// 120 s grid, at most one revolution) and whose 8 km/s cap makes about a fifth of the legs of
/// these Iridium 33 scenarios infeasible.
fn capped_min_time() -> MinTimeModel {
    MinTimeModel {
        dv_leg_max_km_s: 8.0,
        wait_max_s: 6000.0,
        tau_max_s: 6000.0,
        grid_step_s: 120.0,
        max_revs: 1,
        ..MinTimeModel::default()
    }
}

fn infeasible_legs(oracle: &LegOracle) -> usize {
    let n = oracle.len();
    let mut bad = 0;
    for j in 0..n {
        bad += usize::from(oracle.leg(Origin::Parking, j, 0.0).unwrap().is_err());
        for i in (0..n).filter(|&i| i != j) {
            bad += usize::from(oracle.leg(Origin::Object(i), j, 3000.0).unwrap().is_err());
        }
    }
    bad
}

#[test]
fn exact_matches_brute_force_min_time_capped() {
    // 6-object scenarios with some infeasible legs but a feasible order: the DP (FIFO) and
    // branch and bound both find the brute-force optimum.
    let model = ModelSpec::MinTime(capped_min_time());
    let mut checked = 0;
    for s in scenarios(model, 6, 20, 21) {
        let oracle = s.problem().unwrap();
        if infeasible_legs(&oracle) == 0 || brute_force(&oracle).is_none() {
            continue;
        }
        let dp = ExactPlanner {
            time_limit_s: None,
            ..ExactPlanner::default()
        };
        let best = check_exact(&oracle, &dp, &format!("min-time capped {checked}"));
        let bnb = ExactPlanner {
            method: ExactMethod::BranchAndBound,
            time_limit_s: None,
            ..ExactPlanner::default()
        };
        let p = bnb.plan(&oracle, 0).unwrap();
        assert_eq!(p.proven_optimal, Some(true));
        assert!((p.ttr_s() - best).abs() <= 1e-6, "{} vs {best}", p.ttr_s());
        checked += 1;
        if checked == 3 {
            break;
        }
    }
    assert_eq!(
        checked, 3,
        "not enough feasible scenarios with infeasible legs"
    );
}

#[test]
fn exact_matches_brute_force_min_time_budgeted() {
    // (Uncapped min-time is no test of exactness: nearly every leg is the shortest flight, so
    // nearly all orders tie.)
    // With service time and a finite Δv budget (states then differ in Δv, so branch and bound
    // is used), set at the 10th percentile of all orders' Δv so that it binds.
    let serviced = MinTimeModel {
        dv_leg_max_km_s: 10.0,
        service_time_s: 300.0,
        ..capped_min_time()
    };
    let s = scenarios(ModelSpec::MinTime(serviced), 6, 2, 32).remove(1);
    let free = s.problem().unwrap();
    let mut dvs: Vec<f64> = Vec::new();
    let mut ttrs: Vec<f64> = Vec::new();
    let mut order: Vec<usize> = (0..6).collect();
    loop {
        if let Ok(t) = fly(&free, &order) {
            dvs.push(t.total_dv_km_s);
            ttrs.push(t.ttr_s);
        }
        if !common::next_permutation(&mut order) {
            break;
        }
    }
    assert!(dvs.len() > 100, "most orders fly");
    ttrs.sort_by(f64::total_cmp);
    assert!(
        ttrs[ttrs.len() - 1] > ttrs[0] + 3000.0,
        "TTR varies: {ttrs:?}"
    );
    dvs.sort_by(f64::total_cmp);
    let budget = dvs[dvs.len() / 10];
    let model = ModelSpec::MinTime(MinTimeModel {
        dv_budget_km_s: budget,
        ..serviced
    });
    let s = s.with_model(model).unwrap();
    let oracle = s.problem().unwrap();
    let (_, best) = brute_force(&oracle).unwrap();
    let p = ExactPlanner::default().plan(&oracle, 0).unwrap();
    assert_valid(&oracle, &p);
    assert_eq!(p.proven_optimal, Some(true));
    assert!((p.ttr_s() - best).abs() <= 1e-6, "{} vs {best}", p.ttr_s());
    assert!(p.dv_km_s <= budget);
    // The budget binds: the optimum without it spends more.
    let (free_order, free_best) = brute_force(&free).unwrap();
    assert!(fly(&free, &free_order).unwrap().total_dv_km_s > budget);
    assert!(p.ttr_s() > free_best);
    let heur = heuristics();
    for h in &heur {
        match h.plan(&oracle, 1) {
            Ok(plan) => {
                assert_valid(&oracle, &plan);
                assert!(plan.dv_km_s <= budget);
                assert!(plan.ttr_s() >= p.ttr_s() - 1e-6);
            }
            Err(PlanError::Infeasible { .. }) => {}
            Err(e) => panic!("{e}"),
        }
    }
}

fn plan_with_threads(threads: usize, planner: &dyn Planner, oracle: &Problem) -> Plan {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| planner.plan(oracle, 42).unwrap())
}

#[test]
fn seeded_planners_are_deterministic_whatever_the_threads() {
    let model = ModelSpec::default();
    let s = &scenarios(model, 8, 1, 77)[0];
    let planners: Vec<Box<dyn Planner>> = vec![
        Box::new(RandomPlanner::default()),
        Box::new(small_ga()),
        Box::new(LocalSearch::new(Box::new(RandomPlanner::default()))),
        Box::new(BeamPlanner::default()),
    ];
    for p in &planners {
        // Fresh oracles: nothing is shared between the runs.
        let a = plan_with_threads(1, p.as_ref(), &s.problem().unwrap());
        let b = plan_with_threads(3, p.as_ref(), &s.problem().unwrap());
        assert_eq!(a.order, b.order, "{}", p.name());
        assert_eq!(a.stops, b.stops);
        assert_eq!(a.stats.tours_evaluated, b.stats.tours_evaluated);
        let oracle = s.problem().unwrap();
        assert_valid(&oracle, &a);
    }
    // Different seeds explore differently.
    let oracle = s.problem().unwrap();
    let r1 = RandomPlanner::default().plan(&oracle, 1).unwrap();
    let r2 = RandomPlanner::default().plan(&oracle, 2).unwrap();
    assert_ne!(r1.order, r2.order);
}

#[test]
fn ga_improves_on_random_and_counts_its_work() {
    let model = ModelSpec::default();
    let s = &scenarios(model, 8, 1, 78)[0];
    let oracle = s.problem().unwrap();
    let ga = GaPlanner {
        population: 40,
        generations: 30,
        ..GaPlanner::default()
    }
    .plan(&oracle, 5)
    .unwrap();
    assert_valid(&oracle, &ga);
    let random_best = (0..20)
        .map(|seed| {
            RandomPlanner::default()
                .plan(&oracle, seed)
                .unwrap()
                .ttr_s()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(ga.ttr_s() <= random_best, "{} vs {random_best}", ga.ttr_s());
    assert!(ga.stats.tours_evaluated >= 40);
    assert!(ga.stats.leg_queries >= 8 * ga.stats.tours_evaluated / 2);
    // A leg budget stops it early, deterministically.
    let budget = GaPlanner {
        max_new_legs: Some(1),
        ..GaPlanner::default()
    };
    let fresh = s.problem().unwrap();
    let p = budget.plan(&fresh, 5).unwrap();
    assert_eq!(p.stats.stopped_by, Some(kessler_planners::Limit::LegBudget));
    assert_eq!(p.stats.tours_evaluated, 100, "only the initial population");
    // Bad options are reported, not panics.
    let bad = GaPlanner {
        crossover_prob: 1.5,
        ..GaPlanner::default()
    };
    assert!(matches!(
        bad.plan(&oracle, 0),
        Err(PlanError::BadOption {
            option: "crossover_prob",
            ..
        })
    ));
}

#[test]
fn greedy_takes_the_shortest_leg_each_step() {
    let s = &scenarios(ModelSpec::default(), 6, 1, 80)[0];
    let oracle = s.problem().unwrap();
    let plan = GreedyPlanner.plan(&oracle, 0).unwrap();
    assert_valid(&oracle, &plan);
    assert_eq!(plan.stats.leg_queries, 6 + 5 + 4 + 3 + 2 + 1);
    let mut origin = Origin::Parking;
    let mut ready = 0.0;
    for (k, &chosen) in plan.order.iter().enumerate() {
        let leg = plan.stops[k].1;
        for j in plan.order[k..].iter().copied() {
            let other = oracle.leg(origin, j, ready).unwrap().unwrap();
            assert!(leg.duration_s() <= other.duration_s());
        }
        origin = Origin::Object(chosen);
        ready = leg.arrive_s;
    }
    // Beam of width 1 without merging is the same greedy-by-arrival walk.
    let beam1 = BeamPlanner {
        width: 1,
        merge: false,
    }
    .plan(&oracle, 0)
    .unwrap();
    assert_eq!(beam1.order, plan.order);
}

#[test]
fn local_search_never_worsens_its_start() {
    let s = &scenarios(ModelSpec::default(), 8, 1, 81)[0];
    let oracle = s.problem().unwrap();
    for seed in 0..3 {
        let start = RandomPlanner::default().plan(&oracle, seed).unwrap();
        let local = LocalSearch::new(Box::new(RandomPlanner::default()))
            .plan(&oracle, seed)
            .unwrap();
        assert_valid(&oracle, &local);
        assert!(
            local.ttr_s() < start.ttr_s(),
            "{} vs {}",
            local.ttr_s(),
            start.ttr_s()
        );
        assert_eq!(local.planner, "local(random)");
    }
}

#[test]
fn no_feasible_tour_is_a_clear_error() {
    // A 10 m/s cap with no waiting and flights up to 600 s: every leg is infeasible.
    let model = ModelSpec::MinTime(MinTimeModel {
        dv_leg_max_km_s: 0.01,
        wait_max_s: 0.0,
        tau_max_s: 600.0,
        ..MinTimeModel::default()
    });
    let s = &scenarios(model, 4, 1, 90)[0];
    let oracle = s.problem().unwrap();
    let mut all: Vec<Box<dyn Planner>> = heuristics();
    all.push(Box::new(ExactPlanner::default()));
    all.push(Box::new(ExactPlanner {
        method: ExactMethod::BranchAndBound,
        ..ExactPlanner::default()
    }));
    all.push(Box::new(FixedOrder {
        order: vec![0, 1, 2, 3],
    }));
    for p in &all {
        match p.plan(&oracle, 0) {
            Err(e @ PlanError::Infeasible { .. }) => {
                assert!(e.to_string().contains("no feasible tour found"), "{e}");
            }
            other => panic!("{}: expected Infeasible, got {other:?}", p.name()),
        }
    }
}

#[test]
fn exact_time_limit_returns_the_incumbent_unproven() {
    let model = ModelSpec::default();
    // The limit is kept: with no time even for the incumbent there is no tour, and the error
    // says why.
    let s = &scenarios(model, 9, 1, 95)[0];
    let oracle = s.problem().unwrap();
    match (ExactPlanner {
        time_limit_s: Some(0.0),
        ..ExactPlanner::default()
    })
    .plan(&oracle, 0)
    {
        Err(e @ PlanError::TimeLimit { .. }) => {
            assert!(e.to_string().contains("time limit of 0.00 s"), "{e}");
        }
        other => panic!("expected a time-limit error, got {other:?}"),
    }
    // Time for the incumbent (a few hundred legs) but not for the proof (12 objects of the
    // non-FIFO paper model): the incumbent or better comes back, unproven.
    let s = &scenarios(model, 12, 1, 95)[0];
    let oracle = s.problem().unwrap();
    let p = ExactPlanner {
        time_limit_s: Some(2.0),
        ..ExactPlanner::default()
    }
    .plan(&oracle, 0)
    .unwrap();
    assert_valid(&oracle, &p);
    assert_eq!(p.proven_optimal, Some(false));
    assert_eq!(p.stats.stopped_by, Some(kessler_planners::Limit::TimeLimit));
    let beam = BeamPlanner::default().plan(&oracle, 0).unwrap();
    assert!(p.ttr_s() <= beam.ttr_s() + 1e-9);
    // DP forced on the non-FIFO paper model does not claim optimality.
    let s6 = &scenarios(model, 5, 1, 96)[0];
    let o6 = s6.problem().unwrap();
    let dp = ExactPlanner {
        method: ExactMethod::Dp,
        ..ExactPlanner::default()
    }
    .plan(&o6, 0)
    .unwrap();
    assert_valid(&o6, &dp);
    assert_eq!(dp.proven_optimal, Some(false));
    // A leg bound that is not a lower bound (legs are ~1-2 h, not 6 h) is detected: no claim.
    let wrong = ExactPlanner {
        min_leg_duration_s: Some(6.0 * 3600.0),
        time_limit_s: None,
        ..ExactPlanner::default()
    }
    .plan(&o6, 0)
    .unwrap();
    assert_valid(&o6, &wrong);
    assert_eq!(wrong.proven_optimal, Some(false));
    let right = ExactPlanner::default().plan(&o6, 0).unwrap();
    assert_eq!(right.proven_optimal, Some(true));
    assert!(right.ttr_s() <= wrong.ttr_s());
}

#[test]
fn planners_by_name_and_fixed_orders() {
    let model = ModelSpec::default();
    let registry = PlannerRegistry::builtin();
    for name in [
        "random",
        "greedy",
        "ga",
        "beam",
        "exact",
        "local",
        "local:beam",
    ] {
        assert!(registry.build(name, Objective::MinTime).is_ok(), "{name}");
    }
    assert_eq!(
        registry
            .build("local:beam", Objective::MinTime)
            .unwrap()
            .name(),
        "local(beam)"
    );
    assert!(matches!(
        registry.build("annealing", Objective::MinTime),
        Err(PlanError::UnknownPlanner { .. })
    ));
    assert!(registry.build("local:", Objective::MinTime).is_err());

    // Options read from JSON: missing fields take their documented defaults.
    let ga: GaPlanner =
        serde_json::from_str(r#"{"population": 50, "max_new_legs": 2000}"#).unwrap();
    assert_eq!(
        ga,
        GaPlanner {
            population: 50,
            max_new_legs: Some(2000),
            ..GaPlanner::default()
        }
    );
    assert!(serde_json::from_str::<GaPlanner>(r#"{"popsize": 50}"#).is_err());
    let exact: ExactPlanner = serde_json::from_str(r#"{"method": "branch-and-bound"}"#).unwrap();
    assert_eq!(exact.method, ExactMethod::BranchAndBound);
    assert_eq!(exact.time_limit_s, ExactPlanner::default().time_limit_s);
    let local: LocalOptions = serde_json::from_str(r#"{"strategy": "best-improvement"}"#).unwrap();
    assert_eq!(local.strategy, Strategy::BestImprovement);

    let s = &scenarios(model, 3, 1, 97)[0];
    let oracle = s.problem().unwrap();
    let p = FixedOrder {
        order: vec![2, 0, 1],
    }
    .plan(&oracle, 0)
    .unwrap();
    assert_valid(&oracle, &p);
    for bad in [vec![0, 1], vec![0, 1, 1], vec![0, 1, 5]] {
        assert!(matches!(
            FixedOrder { order: bad }.plan(&oracle, 0),
            Err(PlanError::BadOption { .. })
        ));
    }
}

/// The objective `min-dv` (visit every object, least total Δv) is the problem description plus
/// the planners that declare it: greedy takes the cheapest leg at every step, and a planner
/// that assumes least time is refused, naming both.
#[test]
fn min_dv_is_planned_by_the_planners_that_declare_it() {
    let s = &scenarios(ModelSpec::Paper(PaperModel::default()), 6, 1, 31)[0];
    let mission = kessler_planners::scenario::Mission {
        objective: Objective::MinDv,
        ..kessler_planners::scenario::Mission::tour()
    };
    let s = s.clone().with_mission(mission, &[]).unwrap();
    // The file says so, and reads back the same.
    let back = kessler_planners::scenario::Scenario::from_json(&s.to_json(), "m.json").unwrap();
    assert_eq!(back.objective(), Objective::MinDv);
    let problem = s.problem().unwrap();
    let registry = PlannerRegistry::builtin();
    let greedy = registry.build("greedy", Objective::MinDv).unwrap();
    let plan = greedy.plan(&problem, 0).unwrap();
    assert_valid(&problem, &plan);
    // Every step was the cheapest leg from where the chaser was, among the objects left.
    let mut origin = Origin::Parking;
    for (k, (_, leg)) in plan.stops.iter().enumerate() {
        let cheapest = (0..problem.len())
            .filter(|j| !plan.order[..k].contains(j))
            .filter_map(|j| problem.leg(origin, j, leg.ready_s).unwrap().ok())
            .map(|l| l.dv_km_s)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(leg.dv_km_s, cheapest, "step {k}");
        origin = Origin::Object(plan.order[k]);
    }
    // Least time's greedy is another plan, and never cheaper at its first leg.
    let fastest = registry
        .build("greedy", Objective::MinTime)
        .unwrap()
        .plan(
            &s.clone()
                .with_mission(kessler_planners::scenario::Mission::tour(), &[])
                .unwrap()
                .problem()
                .unwrap(),
            0,
        )
        .unwrap();
    assert!(fastest.stops[0].1.dv_km_s >= plan.stops[0].1.dv_km_s);
    let e = registry
        .build("beam", Objective::MinDv)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("planner beam does not plan for the objective min-dv"),
        "{e}"
    );
    // A planner built for least time refuses the min-dv problem when called on it directly.
    let beam = registry.build("beam", Objective::MinTime).unwrap();
    let e = kessler_planners::check_supports(beam.as_ref(), &problem).unwrap_err();
    assert!(e.to_string().contains("(it plans for: min-time)"), "{e}");
}

#[test]
fn mcts_finds_the_optimum_of_small_tours_and_never_loses_to_greedy() {
    for (k, s) in scenarios(ModelSpec::default(), 6, 3, 5)
        .into_iter()
        .enumerate()
    {
        let problem = s.problem().unwrap();
        let (_, best) = brute_force(problem.oracle()).unwrap();
        let greedy = GreedyPlanner.plan(&s.problem().unwrap(), 0).unwrap();
        for rollout in [Rollout::Greedy, Rollout::Random] {
            let mcts = MctsPlanner {
                iterations: 3000,
                rollout,
                ..MctsPlanner::default()
            };
            let plan = mcts.plan(&s.problem().unwrap(), 7).unwrap();
            assert_valid(problem.oracle(), &plan);
            assert!(plan.ttr_s() <= greedy.ttr_s(), "scenario {k} {rollout:?}");
            // 3,000 iterations over 720 orders: the tree finds the optimum.
            assert!(
                (plan.ttr_s() - best).abs() <= 1e-9 * best,
                "scenario {k} {rollout:?}: {} s, optimum {best} s",
                plan.ttr_s()
            );
            // Seeded: the same seed, the same plan.
            let again = mcts.plan(&s.problem().unwrap(), 7).unwrap();
            assert_eq!(again.order, plan.order);
        }
    }
}

#[test]
fn mcts_that_searches_the_whole_tree_proves_its_tour() {
    let s = &scenarios(ModelSpec::default(), 5, 1, 9)[0];
    let problem = s.problem().unwrap();
    let (_, best) = brute_force(problem.oracle()).unwrap();
    let plan = MctsPlanner {
        iterations: 100_000,
        ..MctsPlanner::default()
    }
    .plan(&s.problem().unwrap(), 0)
    .unwrap();
    assert_eq!(plan.proven_optimal, Some(true));
    assert!((plan.ttr_s() - best).abs() <= 1e-9 * best);
    // 325 nodes in the tree of 5 objects: it stopped long before its 100,000 iterations.
    assert!(
        plan.stats.tours_evaluated < 2_000,
        "{}",
        plan.stats.tours_evaluated
    );
    // Fewer iterations than nodes: no proof claimed.
    let short = MctsPlanner {
        iterations: 50,
        ..MctsPlanner::default()
    }
    .plan(&s.problem().unwrap(), 0)
    .unwrap();
    assert_eq!(short.proven_optimal, None);
}

#[test]
fn mcts_keeps_its_time_limit_and_refuses_bad_options() {
    let s = &scenarios(ModelSpec::default(), 10, 1, 3)[0];
    let mcts = MctsPlanner {
        iterations: 1_000_000,
        time_limit_s: Some(0.3),
        ..MctsPlanner::default()
    };
    let plan = mcts.plan(&s.problem().unwrap(), 0).unwrap();
    assert_eq!(
        plan.stats.stopped_by,
        Some(kessler_planners::Limit::TimeLimit)
    );
    assert!(
        plan.stats.elapsed_s < 0.3 * 1.1 + 0.2,
        "{} s",
        plan.stats.elapsed_s
    );
    let reg = PlannerRegistry::builtin();
    for bad in [
        "mcts[iterations=0]",
        "mcts[exploration=-1]",
        "mcts[rollout=smart]",
        "mcts[time_limit_s=-2]",
        "mcts[iteration=5]",
    ] {
        assert!(reg.build(bad, Objective::MinTime).is_err(), "{bad}");
    }
    assert_eq!(
        reg.build("mcts[rollout=random]", Objective::MinTime)
            .unwrap()
            .name(),
        "mcts-random"
    );
    // On a campaign the campaign search of the same name, with its own options.
    assert_eq!(
        reg.build("mcts[rollout=random]", Objective::MaxVisits)
            .unwrap()
            .name(),
        "mcts-random"
    );
    assert!(reg.build("mcts[width=3]", Objective::MaxVisits).is_err());
}
