//! The `pointer` architecture: masking, permutation invariance, any number of objects, the
//! greedy start, the policy file, bad input, and a short training that beats greedy.

use std::path::PathBuf;

use burn::tensor::Device;
use kessler_learn::features::{GLOBAL_FEATURES, LEG_FEATURES, Observation, observe};
use kessler_learn::policy::{PolicyInput, masked_probabilities, to_f32_vec};
use kessler_learn::{
    Architecture, DebrisEnv, Decode, EpisodeSource, PointerConfig, PointerPolicy, Policy,
    PolicyFile, PpoPlanner, TrainConfig, Trainer, TrainingInfo,
};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Planner;
use kessler_planners::planners::GreedyPlanner;
use kessler_planners::scenario::{ModelSpec, Scenario, sample_scenarios, split_objects};
use kessler_transfers::Origin;
use proptest::prelude::*;

fn catalog() -> Catalog {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    Catalog::load(&p, LoadOptions::default()).unwrap()
}

fn scenarios(count: usize, size: usize, seed: u64) -> Vec<Scenario> {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    sample_scenarios(&cat, &pool, count, size, &ModelSpec::default(), seed).unwrap()
}

fn untrained(seed: u64) -> PointerPolicy {
    PointerConfig::default().init_policy(seed, &Device::flex())
}

fn planner(policy: PointerPolicy, decode: Decode) -> PpoPlanner {
    let mut p = PpoPlanner::from_policy(Box::new(policy), Device::flex());
    p.decode = decode;
    p
}

fn training_info(objects: usize) -> TrainingInfo {
    TrainingInfo {
        steps: 0,
        updates: 0,
        episodes: 0,
        seed: 0,
        envs: 1,
        catalog: "test".into(),
        split: "train".into(),
        objects_per_episode: objects,
        max_objects_per_episode: None,
        model: ModelSpec::default(),
        disturbance_mean_s: 0.0,
        wall_time_s: 0.0,
        ppo: Default::default(),
    }
}

/// A trained-looking policy: the untrained one with its (zero) output layers and β perturbed,
/// so that its choices are not simply greedy's.
fn perturbed(seed: u64) -> PointerPolicy {
    let policy = untrained(seed);
    let mut w = policy.weights();
    let mut r = kessler_planners::rng::rng(seed, 9);
    for layer in w.actor.iter_mut() {
        for row in layer.weight.iter_mut() {
            for x in row.iter_mut() {
                *x += (kessler_planners::rng::unit(&mut r) as f32 - 0.5) * 0.6;
            }
        }
    }
    w.regret_weight = 0.7;
    let file = PolicyFile {
        network: serde_json::from_str(&serde_json::to_string(&w).unwrap()).unwrap(),
        ..PolicyFile::new(&policy, training_info(10))
    };
    file.build_as(&Device::flex()).unwrap()
}

#[test]
fn the_untrained_pointer_decodes_exactly_greedy() {
    for s in scenarios(6, 10, 5) {
        let oracle = s.problem().unwrap();
        let ppo = planner(untrained(1), Decode::Greedy)
            .plan(&oracle, 0)
            .unwrap();
        let greedy = GreedyPlanner.plan(&oracle, 0).unwrap();
        assert_eq!(ppo.order, greedy.order);
    }
}

#[test]
fn one_policy_plans_5_10_20_and_50_objects() {
    let policy = perturbed(3);
    let p = planner(policy, Decode::Greedy);
    for n in [5, 10, 20, 50] {
        let s = &scenarios(1, n, 40 + n as u64)[0];
        let oracle = s.problem().unwrap();
        let plan = p.plan(&oracle, 0).unwrap();
        let mut seen = plan.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>(), "{n} objects");
        assert!(plan.ttr_s().is_finite() && plan.ttr_s() > 0.0);
    }
}

#[test]
fn shuffling_the_objects_gives_the_same_tour() {
    let p = planner(perturbed(4), Decode::Greedy);
    let beam = planner(perturbed(4), Decode::Beam { width: 4 });
    for (k, s) in scenarios(3, 10, 77).into_iter().enumerate() {
        let objects = s.objects().to_vec();
        // A fixed derangement-like shuffle.
        let perm: Vec<usize> = (0..objects.len())
            .map(|i| (i * 7 + 3 + k) % objects.len())
            .collect();
        let shuffled = Scenario::new(
            s.t0(),
            Some(s.parking()),
            *s.model(),
            perm.iter().map(|&i| objects[i].clone()).collect(),
        )
        .unwrap();
        for planner in [&p, &beam] {
            let a = planner.plan(&s.problem().unwrap(), 0).unwrap();
            let b = planner.plan(&shuffled.problem().unwrap(), 0).unwrap();
            assert_eq!(a.norad, b.norad, "scenario {k}, {}", planner.name());
            assert!((a.ttr_s() - b.ttr_s()).abs() < 1e-6);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Whatever the partial tour, a masked object gets probability exactly 0 and is never
    /// chosen, by greedy decoding or by sampling.
    #[test]
    fn the_pointer_never_chooses_a_masked_object(
        visited_bits in proptest::collection::vec(any::<bool>(), 8),
        seed in 0u64..1000,
    ) {
        let s = &scenarios(1, 8, 11)[0];
        let oracle = s.problem().unwrap();
        let mut visited = visited_bits.clone();
        visited[seed as usize % 8] = false;
        let origin = visited
            .iter()
            .position(|&v| v)
            .map_or(Origin::Parking, Origin::Object);
        let valid: Vec<bool> = visited.iter().map(|&v| !v).collect();
        let obs = observe(Observation::Legs, &oracle, origin, 3_000.0, &visited, &valid, 8).unwrap();
        prop_assert_eq!(obs.len(), 8 * LEG_FEATURES + GLOBAL_FEATURES);
        let policy = perturbed(seed);
        let input = PolicyInput::new(obs, &valid, 1, &Device::flex());
        let logits = to_f32_vec(policy.logits(&input));
        let p = masked_probabilities(&logits, &valid).unwrap();
        for j in 0..8 {
            if !valid[j] {
                prop_assert_eq!(p[j], 0.0);
            }
        }
        let mut rng = kessler_planners::rng::rng(seed, 2);
        for _ in 0..20 {
            let a = kessler_learn::policy::sample_masked(&logits, &valid, &mut rng).unwrap();
            prop_assert!(valid[a]);
        }
        let a = kessler_learn::policy::argmax_masked(&logits, &valid).unwrap();
        prop_assert!(valid[a]);
    }
}

#[test]
fn a_pointer_file_round_trips_and_names_its_features() {
    let device = Device::flex();
    let policy = perturbed(8);
    let file = PolicyFile::new(&policy, training_info(10));
    assert_eq!(file.arch, "pointer");
    let text = file.to_json();
    let read = PolicyFile::from_json(&text, "p.json").unwrap();
    assert_eq!(read.to_json(), text);
    let back: PointerPolicy = read.build_as(&device).unwrap();
    let s = &scenarios(1, 10, 2)[0];
    let oracle = s.problem().unwrap();
    let a = planner(policy, Decode::Beam { width: 3 })
        .plan(&oracle, 0)
        .unwrap();
    let b = planner(back, Decode::Beam { width: 3 })
        .plan(&oracle, 0)
        .unwrap();
    assert_eq!(a.order, b.order);

    // Another feature version: a clear error naming both.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["policy"]["features"] = "legs-v0".into();
    let err = PolicyFile::from_json(&v.to_string(), "old.json")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("old.json") && err.contains("legs-v0") && err.contains("legs-v1"),
        "{err}"
    );
    // A pointer file read as seed-mlp (and the other way round) names both architectures.
    let err = read
        .build_as::<kessler_learn::ActorCritic>(&device)
        .unwrap_err();
    assert!(
        err.contains("\"pointer\"") && err.contains("\"seed-mlp\""),
        "{err}"
    );
    let seed = kessler_learn::shipped_seed_policy().unwrap();
    let err = seed.build_as::<PointerPolicy>(&device).unwrap_err();
    assert!(
        err.contains("\"pointer\"") && err.contains("\"seed-mlp\""),
        "{err}"
    );
}

#[test]
fn sampling_and_beam_are_never_worse_than_greedy_decoding() {
    let policy = || perturbed(12);
    for s in scenarios(4, 10, 31) {
        let oracle = s.problem().unwrap();
        let g = planner(policy(), Decode::Greedy).plan(&oracle, 0).unwrap();
        let sa = planner(policy(), Decode::Sample { samples: 8 })
            .plan(&oracle, 0)
            .unwrap();
        assert!(sa.ttr_s() <= g.ttr_s());
        let mut polished = planner(policy(), Decode::Greedy);
        polished.polish = true;
        let po = polished.plan(&oracle, 0).unwrap();
        assert!(po.ttr_s() <= g.ttr_s());
        // Same seed, same tour.
        let again = planner(policy(), Decode::Sample { samples: 8 })
            .plan(&oracle, 0)
            .unwrap();
        assert_eq!(sa.order, again.order);
    }
}

#[test]
fn mixed_size_environments_pad_their_observations() {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    let mut env = DebrisEnv::new(
        EpisodeSource::Sampled {
            catalog: Box::new(cat),
            pool,
            sizes: 3..=7,
            model: ModelSpec::default(),
        },
        5,
    )
    .with_observation(Observation::Legs);
    env.check().unwrap();
    let mut sizes = std::collections::BTreeSet::new();
    for _ in 0..30 {
        let obs = env.reset().unwrap();
        assert_eq!(obs.len(), 7 * LEG_FEATURES + GLOBAL_FEATURES);
        let mask = env.action_mask().unwrap();
        assert_eq!(mask.len(), 7);
        let real = env.oracle().unwrap().len();
        sizes.insert(real);
        assert!(mask[real..].iter().all(|&m| !m), "padding is never valid");
        // Padding slots are all zeros.
        assert!(
            obs[real * LEG_FEATURES..7 * LEG_FEATURES]
                .iter()
                .all(|&x| x == 0.0)
        );
    }
    assert_eq!(sizes.into_iter().collect::<Vec<_>>(), vec![3, 4, 5, 6, 7]);
    // The seed's observation cannot pad: a clear error, no panic.
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    let env = DebrisEnv::new(
        EpisodeSource::Sampled {
            catalog: Box::new(cat),
            pool,
            sizes: 3..=7,
            model: ModelSpec::default(),
        },
        5,
    );
    assert!(
        env.check()
            .unwrap_err()
            .to_string()
            .contains("leg features")
    );
}

/// PPO from the greedy start on one fixed 6-object scenario where greedy is not optimal: a
/// few updates find a better tour than greedy's.
#[test]
fn a_short_training_beats_greedy_on_a_fixed_scenario() {
    let (scenario, greedy_ttr) = scenarios(40, 6, 500)
        .into_iter()
        .map(|s| {
            let t = GreedyPlanner
                .plan(&s.problem().unwrap(), 0)
                .unwrap()
                .ttr_s();
            (s, t)
        })
        .find(|(s, t)| {
            let best = kessler_planners::planners::ExactPlanner::default()
                .plan(&s.problem().unwrap(), 0)
                .unwrap()
                .ttr_s();
            best < t - 500.0
        })
        .expect("a scenario where greedy is at least 500 s from optimal");
    let envs = (0..4)
        .map(|k| DebrisEnv::new(EpisodeSource::Fixed(Box::new(scenario.clone())), k))
        .collect();
    let config = TrainConfig {
        ppo: kessler_learn::PpoConfig {
            n_steps: 48,
            batch_size: 32,
            ..Default::default()
        },
        total_steps: 4 * 48 * 25,
        n_envs: 4,
        seed: 1,
        policy: PointerConfig {
            greedy_bias: 1.0,
            ..PointerConfig::default()
        },
    };
    let mut trainer = Trainer::new(config, envs).unwrap();
    while !trainer.finished() {
        trainer.update().unwrap();
    }
    let oracle = scenario.problem().unwrap();
    let trained = planner(trainer.policy(), Decode::Greedy)
        .plan(&oracle, 0)
        .unwrap();
    assert!(
        trained.ttr_s() < greedy_ttr - 1.0,
        "trained {:.0} s vs greedy {greedy_ttr:.0} s",
        trained.ttr_s()
    );
}

/// The seed-faithful path (`ppo[policy=seed-mlp]`) plans exactly what it planned before the
/// pointer policy existed (tours recorded in testdata/reference).
#[test]
fn seed_mlp_plans_as_before() {
    let cat = catalog();
    let eval = split_objects(&cat, 2024).eval;
    let scenarios = sample_scenarios(&cat, &eval, 100, 10, &ModelSpec::default(), 1).unwrap();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/reference/seed-mlp-plans-iridium-33-2021-10-02.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let planner = kessler_learn::registry(None)
        .build("ppo[policy=seed-mlp]", kessler_planners::Objective::MinTime)
        .unwrap();
    let mut checked = 0;
    for line in text.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let k: usize = cells[0].trim_start_matches("scenario-").parse().unwrap();
        let ttr: f64 = cells[2].parse().unwrap();
        let norad: Vec<u64> = cells[3].split(' ').map(|x| x.parse().unwrap()).collect();
        let plan = planner.plan(&scenarios[k].problem().unwrap(), 0).unwrap();
        let got: Vec<u64> = plan.norad.iter().map(|&n| u64::from(n)).collect();
        assert_eq!(got, norad, "scenario {k}");
        assert!((plan.ttr_s() - ttr).abs() < 1e-6, "scenario {k}");
        checked += 1;
    }
    assert_eq!(checked, 8);
}
