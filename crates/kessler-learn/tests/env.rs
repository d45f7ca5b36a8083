//! The environment against the tour scorer: rewards sum to 1 − TTR/T_max, masks, errors.

use std::path::PathBuf;

use kessler_learn::{DebrisEnv, EnvError, EpisodeSource, VecEnv, obs_dim};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};
use kessler_transfers::fly;
use proptest::prelude::*;

fn catalog() -> Catalog {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    Catalog::load(&p, LoadOptions::default()).unwrap()
}

fn sampled(seed: u64) -> DebrisEnv {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    DebrisEnv::new(
        EpisodeSource::Sampled {
            catalog: Box::new(cat),
            pool,
            sizes: 5..=5,
            model: ModelSpec::default(),
        },
        seed,
    )
}

#[test]
fn an_episode_returns_one_minus_ttr_over_tmax() {
    let mut env = sampled(3);
    let obs = env.reset().unwrap();
    assert_eq!(obs.len(), obs_dim(5));
    assert!(obs.iter().all(|x| x.is_finite() && x.abs() < 20.0));
    let mut total = 0.0;
    let mut order = Vec::new();
    for k in 0..5 {
        let mask = env.action_mask().unwrap();
        assert_eq!(mask.iter().filter(|m| **m).count(), 5 - k);
        let a = mask.iter().position(|m| *m).unwrap();
        let step = env.step(a).unwrap();
        order.push(a);
        total += step.reward;
        assert_eq!(step.done, k == 4);
        // The last n entries are the visited flags.
        let flags = &step.observation[step.observation.len() - 5..];
        for (j, f) in flags.iter().enumerate() {
            assert_eq!(*f, if order.contains(&j) { 1.0 } else { 0.0 });
        }
        assert!(matches!(
            env.step(a),
            Err(EnvError::MaskedAction { .. }) | Err(EnvError::Done)
        ));
    }
    let oracle = env.oracle().unwrap();
    let tour = fly(oracle, &order).unwrap();
    let t_max = oracle.model().max_leg_duration_s();
    assert!(
        (total - (1.0 - tour.ttr_s / t_max)).abs() < 1e-9,
        "{total} vs {}",
        1.0 - tour.ttr_s / t_max
    );
    assert!(matches!(env.step(0), Err(EnvError::Done)));
}

#[test]
fn same_seed_same_episodes() {
    let mut a = sampled(11);
    let mut b = sampled(11);
    for _ in 0..2 {
        assert_eq!(a.reset().unwrap(), b.reset().unwrap());
        assert_eq!(a.step(2).unwrap(), b.step(2).unwrap());
    }
    let mut c = sampled(12);
    assert_ne!(c.reset().unwrap(), sampled(11).reset().unwrap());
}

#[test]
fn fixed_scenarios_in_parallel() {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    let s = sample_scenarios(&cat, &pool, 1, 4, &ModelSpec::default(), 5)
        .unwrap()
        .remove(0);
    let mut venv = VecEnv {
        envs: (0..3)
            .map(|k| DebrisEnv::new(EpisodeSource::Fixed(Box::new(s.clone())), k))
            .collect(),
    };
    let obs: Vec<_> = venv.reset_all().into_iter().map(|o| o.unwrap()).collect();
    assert!(obs.windows(2).all(|w| w[0] == w[1]));
    let steps = venv.step_all(&[0, 1, 2]);
    assert!(steps.iter().all(|s| s.is_ok()));
    assert!(matches!(
        venv.envs[0].step(9),
        Err(EnvError::BadAction { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]
    /// Any order of unmasked actions completes the episode; masked ones are refused.
    #[test]
    fn random_unmasked_actions_complete_episodes(seed in 0u64..1000, picks in proptest::collection::vec(0usize..100, 5)) {
        let mut env = sampled(seed);
        env.reset().unwrap();
        for (k, p) in picks.iter().enumerate() {
            let mask = env.action_mask().unwrap();
            let allowed: Vec<usize> = (0..5).filter(|&j| mask[j]).collect();
            let masked: Vec<usize> = (0..5).filter(|&j| !mask[j]).collect();
            if let Some(&m) = masked.first() {
                prop_assert!(env.step(m).is_err());
            }
            let a = allowed[p % allowed.len()];
            let step = env.step(a).unwrap();
            prop_assert_eq!(step.done, k == 4);
        }
    }
}
