//! The learned campaign planner (SPEC §10): an untrained pointer over campaign features decodes
//! exactly as greedy (the regret column), the shipped policy plans feasible campaigns, and a
//! policy of one kind refuses the other kind of scenario.

use std::path::PathBuf;

use burn::tensor::Device;
use kessler_learn::campaign::{CAMPAIGN_FEATURES_VERSION, CampaignPolicyPlanner};
use kessler_learn::registry;
use kessler_learn::{Architecture, PointerConfig, Policy};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::scenario::{Mission, ModelSpec, Scenario, sample_scenarios, split_objects};
use kessler_planners::{Objective, Planner, PlannerRegistry};
use kessler_transfers::PhasingModel;

fn campaigns(count: usize, size: usize, seed: u64) -> Vec<Scenario> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    let cat = Catalog::load(&p, LoadOptions::default()).unwrap();
    let pool = split_objects(&cat, 2024).test;
    let model = ModelSpec::Phasing(PhasingModel::default());
    sample_scenarios(&cat, &pool, count, size, &model, seed)
        .unwrap()
        .into_iter()
        .map(|s| s.with_mission(Mission::default(), &[]).unwrap())
        .collect()
}

#[test]
fn an_untrained_campaign_pointer_is_greedy() {
    let shape = PointerConfig {
        features: CAMPAIGN_FEATURES_VERSION.into(),
        ..PointerConfig::default()
    };
    let device = Device::flex();
    let policy: Box<dyn Policy> = Box::new(shape.init_policy(3, &device));
    let planner = CampaignPolicyPlanner::from_policy(policy, device).unwrap();
    let greedy = PlannerRegistry::builtin()
        .build("greedy", Objective::MaxVisits)
        .unwrap();
    for s in campaigns(3, 20, 9) {
        let ours = planner.plan(&s.problem().unwrap(), 0).unwrap();
        let theirs = greedy.plan(&s.problem().unwrap(), 0).unwrap();
        assert_eq!(ours.order, theirs.order);
        assert_eq!(ours.dv_km_s, theirs.dv_km_s);
    }
}

#[test]
fn the_shipped_campaign_policy_plans_feasible_campaigns() {
    // The policy decoded greedily, and the default fast mode (the guided search).
    for spec in ["ppo[decode=greedy]", "ppo"] {
        let ppo = registry(None).build(spec, Objective::MaxVisits).unwrap();
        for s in campaigns(2, 20, 4) {
            let c = s.problem().unwrap();
            let plan = ppo.plan(&c, 0).unwrap();
            assert!(plan.dv_km_s <= c.budget_km_s() && plan.end_s <= c.horizon_s());
            // It flies as `score` flies it.
            assert_eq!(c.fly(&plan.dests(), false).unwrap().stops, plan.stops);
        }
    }
    // Decoded as a beam of width 2: still within the budget and the horizon.
    let wide = registry(None)
        .build("ppo[decode=beam;width=2]", Objective::MaxVisits)
        .unwrap();
    for s in campaigns(1, 20, 6) {
        let c = s.problem().unwrap();
        let plan = wide.plan(&c, 0).unwrap();
        assert!(plan.dv_km_s <= c.budget_km_s() && plan.end_s <= c.horizon_s());
        assert_eq!(c.fly(&plan.dests(), false).unwrap().stops, plan.stops);
    }
    for bad in ["ppo[width=0]", "ppo[decode=sample]", "ppo[expand=0]"] {
        assert!(
            registry(None).build(bad, Objective::MaxVisits).is_err(),
            "{bad}"
        );
    }
    // A missing policy file is named.
    let e = registry(None)
        .build("ppo[policy=/no/such/policy.json]", Objective::MaxVisits)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("/no/such/policy.json"), "{e}");
}

/// The campaign environment: every episode of random valid actions ends, its rewards are its
/// visits, the stops it flew are a plan the problem's one rule accepts with the same legs, and
/// a seed replays it. A tour scenario is refused.
#[test]
fn the_campaign_environment_flies_by_the_campaign_rules() {
    use kessler_learn::{CampaignEnv, CampaignSource};
    let s = campaigns(1, 12, 21).pop().unwrap();
    let run = |seed: u64| {
        let mut env = CampaignEnv::new(CampaignSource::Fixed(Box::new(s.clone())), 0).unwrap();
        let obs = env.reset().unwrap();
        assert_eq!(obs.len(), env.obs_dim());
        let mut r = seed;
        let (mut total, mut legs) = (0.0, Vec::new());
        loop {
            let mask = env.action_mask().unwrap();
            let valid: Vec<usize> = (0..mask.len()).filter(|&j| mask[j]).collect();
            if valid.is_empty() {
                break;
            }
            r = r
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let a = valid[(r >> 33) as usize % valid.len()];
            let step = env.step(a).unwrap();
            assert!(step.reward == 1.0 && step.observation.len() == env.obs_dim());
            total += step.reward;
            legs.extend(step.legs);
            if step.done {
                break;
            }
        }
        let stops = env.stops();
        let flown = env.problem().unwrap().fly(&stops, false).unwrap();
        assert_eq!(flown.stops, legs);
        assert_eq!(flown.visits as f64, total);
        assert!(flown.dv_km_s <= s.mission().dv_budget_km_s);
        // A masked action is refused.
        let mut again = CampaignEnv::new(CampaignSource::Fixed(Box::new(s.clone())), 0).unwrap();
        again.reset().unwrap();
        let mask = again.action_mask().unwrap();
        if let Some(j) = (0..mask.len()).find(|&j| !mask[j]) {
            assert!(again.step(j).is_err());
        }
        stops
    };
    let a = run(7);
    assert!(!a.is_empty());
    assert_eq!(run(7), a);
    let tour = s.with_mission(Mission::tour(), &[]).unwrap();
    assert!(CampaignEnv::new(CampaignSource::Fixed(Box::new(tour)), 0).is_err());
}

/// The guided campaign search (`ppo-search`) with each guide: never behind greedy (its
/// incumbent), every plan flies as `score` flies it, the same seed gives the same plan.
#[test]
fn the_guided_campaign_search_never_loses_to_greedy() {
    let reg = registry(None);
    let greedy = reg.build("greedy", Objective::MaxVisits).unwrap();
    let specs = [
        "ppo-search",
        "ppo-search[guide=plane]",
        "ppo-search[guide=bound]",
        "ppo-search[incumbent=false;width=2;expand=4]",
        "mcts[iterations=10]",
    ];
    let mut gained = 0;
    for s in campaigns(3, 30, 12) {
        let g = greedy.plan(&s.problem().unwrap(), 0).unwrap();
        for spec in specs {
            let planner = reg.build(spec, Objective::MaxVisits).unwrap();
            let c = s.problem().unwrap();
            let plan = planner.plan(&c, 0).unwrap();
            assert!(plan.dv_km_s <= c.budget_km_s() && plan.end_s <= c.horizon_s());
            assert_eq!(c.fly(&plan.dests(), false).unwrap().stops, plan.stops);
            if !spec.contains("incumbent=false") {
                assert!(
                    !Objective::MaxVisits.beats(&g.outcome(), &plan.outcome()),
                    "{spec}: greedy {:?} beats {:?}",
                    g.outcome(),
                    plan.outcome()
                );
            }
            if spec == "ppo-search" && plan.visits > g.visits {
                gained += 1;
            }
            let again = planner.plan(&s.problem().unwrap(), 0).unwrap();
            assert_eq!(again.stops, plan.stops, "{spec}");
        }
    }
    assert!(
        gained >= 1,
        "ppo-search visited more than greedy on none of 3"
    );
}

/// A guide of the wrong kind or model is refused, naming what is wrong.
#[test]
fn a_guide_of_the_wrong_kind_or_model_is_refused() {
    let policies = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("policies");
    let time = policies.join("guide-leg-time-iridium33.json");
    let dv = policies.join("guide-leg-dv-phasing.json");
    let reg = registry(None);
    let e = reg
        .build(
            &format!("ppo-search[guide={}]", time.display()),
            Objective::MaxVisits,
        )
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("leg-time") && e.contains("leg-dv"), "{e}");
    let e = reg
        .build(
            &format!("ppo-search[guide={}]", dv.display()),
            Objective::MinTime,
        )
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("leg-dv") && e.contains("leg-time"), "{e}");
    // The shipped leg-Δv guide knows `phasing` legs only.
    let s = campaigns(1, 10, 3).pop().unwrap();
    let paper = s
        .with_model(ModelSpec::default())
        .unwrap()
        .problem()
        .unwrap();
    let e = reg
        .build("ppo-search", Objective::MaxVisits)
        .unwrap()
        .plan(&paper, 0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("phasing") && e.contains("train-guide --estimates leg-dv"),
        "{e}"
    );
}

/// The shipped leg-Δv guide against exact `phasing` legs of objects it never saw (the test
/// split), on the legs a 3 km/s budget can fly: within 0.1 km/s on average, and no worse than
/// the hand-made plane-angle estimate (the Δv of the plane change alone).
#[test]
fn the_shipped_dv_guide_estimates_exact_phasing_legs_it_never_saw() {
    use kessler_learn::campaign_guided::shipped_dv_guide;
    use kessler_learn::guide::{pair_features, plane_angle_rad};
    use kessler_transfers::Origin;
    let (_, guide) = shipped_dv_guide().unwrap();
    assert_eq!(guide.model().name(), "phasing");
    let (mut learned, mut plane, mut n) = (0.0, 0.0, 0usize);
    for s in campaigns(4, 12, 5) {
        let oracle = s.oracle().unwrap();
        for i in 0..12 {
            for j in (0..12).filter(|&j| j != i && (i + j) % 3 == 0) {
                let t = 20_000.0 * (i + 2 * j) as f64;
                let state = |k: usize| {
                    oracle
                        .track(Origin::Object(k))
                        .unwrap()
                        .state_at(t)
                        .unwrap()
                };
                let (from, to) = (state(i), state(j));
                let Ok(exact) = oracle.leg(Origin::Object(i), j, t).unwrap() else {
                    continue;
                };
                let truth = exact.dv_km_s;
                // The legs a 3 km/s budget can fly: the ones a campaign's ranking is about.
                if truth > 3.0 {
                    continue;
                }
                learned += (guide.estimate(&pair_features(&from, &to)) - truth).abs();
                let v = from.velocity_km_s.length();
                let plane_dv = 2.0 * v * (0.5 * plane_angle_rad(&from, &to)).sin();
                plane += (plane_dv - truth).abs();
                n += 1;
            }
        }
    }
    assert!(n >= 30, "only {n} legs within 3 km/s");
    let (learned, plane) = (learned / n as f64, plane / n as f64);
    eprintln!("mean error over {n} legs: learned {learned:.3} km/s, plane angle {plane:.3} km/s");
    assert!(learned < 0.1, "mean error {learned} km/s over {n} legs");
    // The plane change is most of what a `phasing` leg costs (the day's window absorbs the
    // phasing): the hand-made formula is nearly exact too, and the network is about as close
    // (docs/campaigns.md: 0.044 against 0.048 km/s here).
    assert!(
        learned <= 1.2 * plane,
        "learned {learned} km/s against the plane angle's {plane}"
    );
}
