//! Masked PPO against independent computations: masking, GAE by hand, the loss and its
//! gradient recomputed in f64 from the weights, determinism, exact resume, and learning.

use std::path::PathBuf;

use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use kessler_learn::policy::{
    DenseLayer, PolicyConfig, PolicyInput, SeedMlpWeights, argmax_masked, masked_probabilities,
    sample_masked,
};
use kessler_learn::ppo::{
    Minibatch, PpoConfig, Rollout, clip_grad_norm, compute_gae, normalise_advantages, ppo_loss,
};
use kessler_learn::{
    ActorCritic, DebrisEnv, EpisodeSource, Policy, PolicyFile, PpoPlanner, TrainConfig, Trainer,
    TrainingInfo, UpdateRow,
};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Planner;
use kessler_planners::scenario::{ModelSpec, Scenario, sample_scenarios, split_objects};
use kessler_transfers::fly;
use proptest::prelude::*;

fn catalog() -> Catalog {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    Catalog::load(&p, LoadOptions::default()).unwrap()
}

fn fixed_scenario(size: usize, seed: u64) -> Scenario {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    sample_scenarios(&cat, &pool, 1, size, &ModelSpec::default(), seed)
        .unwrap()
        .remove(0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// Sampling and argmax never pick a masked action, whatever the logits (huge ones too).
    #[test]
    fn a_masked_action_is_never_chosen(
        logits in proptest::collection::vec(-1e6f32..1e6, 1..12),
        bits in proptest::collection::vec(any::<bool>(), 12),
        seed in any::<u64>(),
    ) {
        let valid = &bits[..logits.len()];
        let mut rng = kessler_planners::rng::rng(seed, 0);
        let any_valid = valid.iter().any(|&v| v);
        for _ in 0..5 {
            match sample_masked(&logits, valid, &mut rng) {
                Some(a) => prop_assert!(valid[a]),
                None => prop_assert!(!any_valid),
            }
        }
        match argmax_masked(&logits, valid) {
            Some(a) => {
                prop_assert!(valid[a]);
                prop_assert!(logits.iter().zip(valid).all(|(&l, &v)| !v || l <= logits[a]));
            }
            None => prop_assert!(!any_valid),
        }
        if let Some(p) = masked_probabilities(&logits, valid) {
            prop_assert!(p.iter().zip(valid).all(|(&pj, &v)| v || pj == 0.0));
            prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn masked_log_probs_give_masked_actions_zero_probability_in_burn() {
    let device = Device::flex();
    let logits = Tensor::<2>::from_floats([[5.0, 1.0, 30.0], [0.0, 0.0, 0.0]], &device);
    let invalid =
        kessler_learn::policy::invalid_tensor(&[true, true, false, false, true, true], 3, &device);
    let lp = kessler_learn::policy::masked_log_probs(logits, invalid);
    let p: Vec<f32> = kessler_learn::policy::to_f32_vec(lp.exp());
    assert_eq!(p[2], 0.0);
    assert_eq!(p[3], 0.0);
    assert!((p[0] - 1.0 / (1.0 + (-4.0f32).exp())).abs() < 1e-6);
    assert!((p[4] - 0.5).abs() < 1e-6 && (p[5] - 0.5).abs() < 1e-6);
}

#[test]
fn gae_matches_a_hand_computed_trajectory() {
    // One env, four steps; an episode ends after step 1 (step 2 starts a new one).
    let r = Rollout {
        n_envs: 1,
        obs_dim: 0,
        n_actions: 0,
        obs: vec![],
        masks: vec![],
        actions: vec![0; 4],
        log_probs: vec![0.0; 4],
        values: vec![0.5, 0.4, 0.3, 0.2],
        rewards: vec![-0.1, 0.9, -0.2, -0.3],
        episode_starts: vec![true, false, true, false],
    };
    let (g, l) = (0.9, 0.8);
    let last_value = 0.7;
    let (adv, ret) = compute_gae(&r, &[last_value], &[false], g, l);
    // Backwards by hand: t=3 bootstraps from the last value; t=1 is terminal (t=2 starts).
    let d3 = -0.3 + g * last_value - 0.2;
    let a3 = d3;
    let d2 = -0.2 + g * 0.2 - 0.3;
    let a2 = d2 + g * l * a3;
    let d1 = 0.9 - 0.4; // next is a new episode: no bootstrap
    let a1 = d1;
    let d0 = -0.1 + g * 0.4 - 0.5;
    let a0 = d0 + g * l * a1;
    for (x, y) in adv.iter().zip([a0, a1, a2, a3]) {
        assert!((x - y).abs() < 1e-12, "{adv:?}");
    }
    for (k, (rv, a)) in ret.iter().zip(&adv).enumerate() {
        assert!((rv - (a + r.values[k])).abs() < 1e-12);
    }
    // A done after the last step cuts the bootstrap.
    let (adv_done, _) = compute_gae(&r, &[last_value], &[true], g, l);
    assert!((adv_done[3] - (-0.3 - 0.2)).abs() < 1e-12);
}

fn test_training(objects: usize) -> TrainingInfo {
    TrainingInfo {
        steps: 0,
        updates: 0,
        episodes: 0,
        seed: 7,
        envs: 1,
        catalog: "test".into(),
        split: "train".into(),
        objects_per_episode: objects,
        max_objects_per_episode: None,
        model: ModelSpec::default(),
        disturbance_mean_s: 0.0,
        wall_time_s: 0.0,
        ppo: PpoConfig::default(),
    }
}

/// The policy file of seed-mlp weights.
fn policy_file(weights: &SeedMlpWeights) -> PolicyFile {
    let model = weights.build(&Device::flex()).unwrap();
    PolicyFile::new(&model, test_training(weights.policy.n_actions))
}

/// A tiny policy with known weights.
fn tiny_policy() -> (SeedMlpWeights, PolicyConfig) {
    let config = PolicyConfig {
        obs_dim: kessler_learn::obs_dim(2),
        n_actions: 2,
        hidden: vec![3],
    };
    let mut file = config.init(7, &Device::flex()).weights();
    // The orthogonal init's 0.01 output gain makes every actor gradient tiny; a trained
    // policy's output layer is larger, and so are the gradients worth checking.
    for row in &mut file.actor[1].weight {
        row.iter_mut().for_each(|w| *w *= 300.0);
    }
    (file, config)
}

fn forward_f64(layers: &[DenseLayer], x: &[f64]) -> Vec<f64> {
    let mut h = x.to_vec();
    for (k, l) in layers.iter().enumerate() {
        let mut y: Vec<f64> = l.bias.iter().map(|&b| f64::from(b)).collect();
        for (i, hi) in h.iter().enumerate() {
            for (j, yj) in y.iter_mut().enumerate() {
                *yj += hi * f64::from(l.weight[i][j]);
            }
        }
        if k + 1 < layers.len() {
            y.iter_mut().for_each(|v| *v = v.tanh());
        }
        h = y;
    }
    h
}

struct TinyBatch {
    obs: Vec<Vec<f64>>,
    valid: Vec<Vec<bool>>,
    actions: Vec<usize>,
    old_lp: Vec<f64>,
    adv: Vec<f64>,
    ret: Vec<f64>,
}

/// The PPO loss written out directly in f64 (SB3's formulas).
fn direct_loss(file: &SeedMlpWeights, b: &TinyBatch, cfg: &PpoConfig) -> f64 {
    let adv = normalise_advantages(&b.adv);
    let n = b.obs.len() as f64;
    let (mut pg, mut vf, mut ent) = (0.0, 0.0, 0.0);
    for (i, obs) in b.obs.iter().enumerate() {
        let logits = forward_f64(&file.actor, obs);
        let max = logits
            .iter()
            .zip(&b.valid[i])
            .filter(|(_, v)| **v)
            .map(|(l, _)| *l)
            .fold(f64::NEG_INFINITY, f64::max);
        let z: f64 = logits
            .iter()
            .zip(&b.valid[i])
            .filter(|(_, v)| **v)
            .map(|(l, _)| (l - max).exp())
            .sum();
        let lp = |j: usize| logits[j] - max - z.ln();
        let ratio = (lp(b.actions[i]) - b.old_lp[i]).exp();
        let clipped = ratio.clamp(1.0 - cfg.clip_range, 1.0 + cfg.clip_range);
        pg += -(adv[i] * ratio).min(adv[i] * clipped);
        let v = forward_f64(&file.critic, obs)[0];
        vf += (b.ret[i] - v).powi(2);
        ent += -(0..logits.len())
            .filter(|&j| b.valid[i][j])
            .map(|j| lp(j).exp() * lp(j))
            .sum::<f64>();
    }
    pg / n + cfg.vf_coef * vf / n - cfg.ent_coef * ent / n
}

fn tiny_batch(obs_dim: usize) -> TinyBatch {
    let mut r = kessler_planners::rng::rng(99, 0);
    let mut u = || kessler_planners::rng::unit(&mut r) * 2.0 - 1.0;
    let obs: Vec<Vec<f64>> = (0..4)
        .map(|_| (0..obs_dim).map(|_| u()).collect())
        .collect();
    TinyBatch {
        obs,
        valid: vec![
            vec![true, true],
            vec![true, false],
            vec![false, true],
            vec![true, true],
        ],
        actions: vec![1, 0, 1, 0],
        // Far enough from the current log-probs that some ratios are clipped.
        old_lp: vec![-0.2, -0.05, 0.0, -1.6],
        adv: vec![0.3, -1.2, 0.8, 2.0],
        ret: vec![0.1, -0.4, 0.9, 0.3],
    }
}

fn to_minibatch(b: &TinyBatch, device: &Device) -> Minibatch {
    let rollout = Rollout {
        n_envs: 1,
        obs_dim: b.obs[0].len(),
        n_actions: 2,
        obs: b.obs.iter().flatten().map(|&x| x as f32).collect(),
        masks: b.valid.concat(),
        actions: b.actions.clone(),
        log_probs: b.old_lp.iter().map(|&x| x as f32).collect(),
        values: vec![0.0; 4],
        rewards: vec![0.0; 4],
        episode_starts: vec![false; 4],
    };
    Minibatch::gather(&rollout, &b.adv, &b.ret, &[0, 1, 2, 3], true, device)
}

#[test]
fn ppo_loss_and_gradient_match_a_direct_computation() {
    let cfg = PpoConfig {
        ent_coef: 0.01,
        ..PpoConfig::default()
    };
    let (file, config) = tiny_policy();
    let batch = tiny_batch(config.obs_dim);
    let device = Device::flex().autodiff();
    let model = file.build(&device).unwrap();
    let loss = ppo_loss(&model, &to_minibatch(&batch, &device), &cfg);
    let burn_loss: f32 = loss.total.clone().into_scalar();
    let direct = direct_loss(&file, &batch, &cfg);
    assert!(
        (f64::from(burn_loss) - direct).abs() < 1e-5 * (1.0 + direct.abs()),
        "burn {burn_loss} vs direct {direct}"
    );

    // Gradient of a few weights of both networks against central differences in f64.
    let grads = loss.total.backward();
    let actor_w0 = model.actor.layers[0].weight.val().grad(&grads).unwrap();
    let critic_w1 = model.critic.layers[1].weight.val().grad(&grads).unwrap();
    let actor_w0 = kessler_learn::policy::to_f32_vec(actor_w0);
    let critic_w1 = kessler_learn::policy::to_f32_vec(critic_w1);
    let h = 1e-4;
    let fd = |edit: &dyn Fn(&mut SeedMlpWeights, f32)| -> f64 {
        let mut plus = file.clone();
        edit(&mut plus, h as f32);
        let mut minus = file.clone();
        edit(&mut minus, -h as f32);
        (direct_loss(&plus, &batch, &cfg) - direct_loss(&minus, &batch, &cfg)) / (2.0 * h)
    };
    let cols = config.hidden[0];
    for (i, j) in [(0, 0), (3, 1), (17, 2), (30, 0)] {
        let g = fd(&|f: &mut SeedMlpWeights, d| f.actor[0].weight[i][j] += d);
        let b = f64::from(actor_w0[i * cols + j]);
        assert!(
            (g - b).abs() < 2e-3 * (1.0 + g.abs()),
            "actor w0[{i}][{j}]: {g} vs {b}"
        );
    }
    for (i, &b) in critic_w1.iter().enumerate() {
        let g = fd(&|f: &mut SeedMlpWeights, d| f.critic[1].weight[i][0] += d);
        let b = f64::from(b);
        assert!(
            (g - b).abs() < 2e-3 * (1.0 + g.abs()),
            "critic w1[{i}]: {g} vs {b}"
        );
    }
    assert!(actor_w0.iter().any(|g| g.abs() > 1e-3), "{actor_w0:?}");
}

#[test]
fn global_gradient_clipping_scales_to_the_limit() {
    let (file, config) = tiny_policy();
    let batch = tiny_batch(config.obs_dim);
    let device = Device::flex().autodiff();
    let model = file.build(&device).unwrap();
    let cfg = PpoConfig::default();
    let loss = ppo_loss(&model, &to_minibatch(&batch, &device), &cfg);
    let mut grads = GradientsParams::from_grads(loss.total.backward(), &model);
    let before = clip_grad_norm(&model, &mut grads, 1e9);
    assert!(before > 0.0);
    let limit = before / 4.0;
    clip_grad_norm(&model, &mut grads, limit);
    let after = clip_grad_norm(&model, &mut grads, 1e9);
    assert!((after - limit).abs() < 1e-3 * limit, "{after} vs {limit}");
}

fn tiny_trainer_config(total_steps: u64, n: usize) -> TrainConfig {
    TrainConfig {
        ppo: PpoConfig {
            n_steps: 9,
            batch_size: 16,
            n_epochs: 3,
            ..PpoConfig::default()
        },
        total_steps,
        n_envs: 2,
        seed: 5,
        policy: PolicyConfig::for_objects(n),
    }
}

fn sampled_envs(n_envs: usize, size: usize, seed: u64) -> Vec<DebrisEnv> {
    let cat = catalog();
    let pool = split_objects(&cat, 2024).train;
    (0..n_envs)
        .map(|k| {
            DebrisEnv::new(
                EpisodeSource::Sampled {
                    catalog: Box::new(cat.clone()),
                    pool: pool.clone(),
                    sizes: size..=size,
                    model: ModelSpec::default(),
                },
                seed + k as u64,
            )
        })
        .collect()
}

/// Rows without the wall-clock columns.
fn strip(rows: &[UpdateRow]) -> Vec<UpdateRow> {
    rows.iter()
        .map(|r| UpdateRow {
            steps_per_s: 0.0,
            elapsed_s: 0.0,
            rollout_s: 0.0,
            optimise_s: 0.0,
            ..r.clone()
        })
        .collect()
}

#[test]
fn same_seed_same_log_and_resume_is_exact() {
    let cfg = tiny_trainer_config(72, 4);
    let run = |updates: usize| {
        let mut t = Trainer::new(cfg.clone(), sampled_envs(2, 4, 5)).unwrap();
        (0..updates)
            .map(|_| t.update().unwrap())
            .collect::<Vec<_>>()
    };
    let a = run(4);
    let b = run(4);
    let rows = |x: &[(UpdateRow, Vec<kessler_learn::EpisodeRow>)]| {
        strip(&x.iter().map(|(r, _)| r.clone()).collect::<Vec<_>>())
    };
    assert_eq!(rows(&a), rows(&b));
    assert_eq!(
        a.iter().map(|(_, e)| e.clone()).collect::<Vec<_>>(),
        b.iter().map(|(_, e)| e.clone()).collect::<Vec<_>>()
    );
    assert!(a.iter().any(|(_, e)| !e.is_empty()), "no episode finished");

    // Interrupt after 2 updates — 18 steps per env, in the middle of a 4-object episode —
    // rebuild from the checkpoint and finish: the log is the uninterrupted one.
    let mut t = Trainer::new(cfg.clone(), sampled_envs(2, 4, 5)).unwrap();
    let mut resumed: Vec<_> = (0..2).map(|_| t.update().unwrap()).collect();
    let bytes = t.checkpoint().unwrap();
    drop(t);
    let mut t: Trainer = Trainer::restore(&bytes, sampled_envs(2, 4, 5)).unwrap();
    resumed.extend((0..2).map(|_| t.update().unwrap()));
    assert_eq!(rows(&a), rows(&resumed));
    assert!(t.finished());

    // Corrupt checkpoints are errors, not panics.
    let restore = |bytes: &[u8], envs| Trainer::<PolicyConfig>::restore(bytes, envs);
    assert!(restore(&bytes[..bytes.len() / 2], sampled_envs(2, 4, 5)).is_err());
    assert!(restore(b"garbage", sampled_envs(2, 4, 5)).is_err());
    assert!(restore(&bytes, sampled_envs(3, 4, 5)).is_err());
}

#[test]
fn short_training_beats_the_random_planner_on_a_fixed_scenario() {
    let n = 5;
    let scenario = fixed_scenario(n, 21);
    let envs: Vec<DebrisEnv> = (0..4)
        .map(|k| DebrisEnv::new(EpisodeSource::Fixed(Box::new(scenario.clone())), k))
        .collect();
    let cfg = TrainConfig {
        ppo: PpoConfig {
            n_steps: 64,
            ..PpoConfig::default()
        },
        total_steps: 12_000,
        n_envs: 4,
        seed: 3,
        policy: PolicyConfig::for_objects(n),
    };
    let mut trainer = Trainer::new(cfg.clone(), envs).unwrap();
    while !trainer.finished() {
        trainer.update().unwrap();
    }
    let file = PolicyFile::new(
        &trainer.policy(),
        TrainingInfo {
            steps: trainer.global_step(),
            updates: trainer.updates_done(),
            episodes: 0,
            seed: 3,
            envs: 4,
            catalog: "test".into(),
            split: "train".into(),
            objects_per_episode: n,
            max_objects_per_episode: None,
            model: ModelSpec::default(),
            disturbance_mean_s: 0.0,
            wall_time_s: 0.0,
            ppo: cfg.ppo.clone(),
        },
    );
    // Round trip through the file format, as `kessler plan --model` reads it.
    let file = PolicyFile::from_json(&file.to_json(), "test").unwrap();
    let oracle = scenario.problem().unwrap();
    let plan = PpoPlanner::new(&file).unwrap().plan(&oracle, 0).unwrap();
    assert_eq!(plan.ttr_s(), fly(&oracle, &plan.order).unwrap().ttr_s);
    // Every one of the 120 orders: the policy must beat their mean clearly.
    let mut all = Vec::new();
    let mut order: Vec<usize> = (0..n).collect();
    permutations(&mut order, 0, &mut |o| {
        all.push(fly(&oracle, o).unwrap().ttr_s)
    });
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    let better = all.iter().filter(|&&t| t < plan.ttr_s()).count();
    assert!(
        plan.ttr_s() < 0.9 * mean && better < all.len() / 4,
        "ppo {:.0} s vs random mean {mean:.0} s ({better} of {} orders better)",
        plan.ttr_s(),
        all.len()
    );
}

fn permutations(v: &mut Vec<usize>, k: usize, f: &mut dyn FnMut(&[usize])) {
    if k == v.len() {
        f(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permutations(v, k + 1, f);
        v.swap(k, i);
    }
}

#[test]
fn policy_files_are_checked() {
    let (weights, _) = tiny_policy();
    let file = policy_file(&weights);
    let json = file.to_json();
    assert!(PolicyFile::from_json(&json, "ok").is_ok());
    let err = PolicyFile::from_json("{", "bad.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.json") && err.contains("line"), "{err}");
    let mut wrong = weights.clone();
    wrong.actor[0].weight.pop();
    let mut wrong_file = file.clone();
    wrong_file.network = wrong.to_network();
    let err = PolicyFile::from_json(&wrong_file.to_json(), "w.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("actor"), "{err}");
    let mut nan = weights.clone();
    nan.critic[0].bias[0] = f32::NAN;
    let mut nan_file = file.clone();
    nan_file.network = nan.to_network();
    assert!(PolicyFile::from_json(&nan_file.to_json(), "n.json").is_err());
    // The planner refuses scenarios of another size.
    let scenario = fixed_scenario(3, 1);
    let oracle = scenario.problem().unwrap();
    let p = PpoPlanner::new(&file).unwrap();
    assert!(p.plan(&oracle, 0).is_err());
    assert!(kessler_learn::shipped_seed_policy().is_ok());
}

/// A batch of `rows` observations of `n`-object scenarios, some actions masked.
fn random_input(n: usize, rows: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut r = kessler_planners::rng::rng(seed, 1);
    let obs = (0..rows * kessler_learn::obs_dim(n))
        .map(|_| (kessler_planners::rng::unit(&mut r) * 2.0 - 1.0) as f32)
        .collect();
    let valid = (0..rows * n).map(|i| i % 3 != 1).collect();
    (obs, valid)
}

#[test]
fn a_policy_file_round_trips_through_the_policy_trait() {
    let device = Device::flex();
    let n = 4;
    let model = PolicyConfig {
        hidden: vec![16, 8],
        ..PolicyConfig::for_objects(n)
    }
    .init(11, &device);
    let policy: &dyn Policy = &model;
    assert_eq!(policy.arch(), "seed-mlp");
    assert_eq!(policy.objects(), kessler_learn::Objects::Exactly(n));
    assert_eq!(policy.obs_dim(n), kessler_learn::obs_dim(n));

    let file = PolicyFile::new(policy, test_training(n));
    assert_eq!(file.arch, "seed-mlp");
    let text = file.to_json();
    let read = PolicyFile::from_json(&text, "round-trip.json").unwrap();
    assert_eq!(read, file);
    assert_eq!(read.to_json(), text);
    let loaded = read.build(&device).unwrap();
    assert_eq!(loaded.arch(), "seed-mlp");
    let (obs, valid) = random_input(n, 5, 3);
    let input = PolicyInput::new(obs, &valid, 5, &device);
    let bits = |t: burn::tensor::Tensor<2>| -> Vec<u32> {
        kessler_learn::policy::to_f32_vec(t)
            .iter()
            .map(|x| x.to_bits())
            .collect()
    };
    let value_bits = |t: burn::tensor::Tensor<1>| -> Vec<u32> {
        kessler_learn::policy::to_f32_vec(t)
            .iter()
            .map(|x| x.to_bits())
            .collect()
    };
    assert_eq!(bits(loaded.logits(&input)), bits(policy.logits(&input)));
    assert_eq!(
        value_bits(loaded.values(&input)),
        value_bits(policy.values(&input))
    );
    // As the concrete type too, and saved again it is the same file.
    let typed: ActorCritic = read.build_as(&device).unwrap();
    assert_eq!(bits(typed.logits(&input)), bits(policy.logits(&input)));
    assert_eq!(PolicyFile::new(&typed, test_training(n)).to_json(), text);

    // A file without "arch" (every file written before there was a choice) is seed-mlp.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("arch");
    let old = PolicyFile::from_json(&v.to_string(), "old.json").unwrap();
    assert_eq!(old.arch, "seed-mlp");
    assert_eq!(
        bits(old.build(&device).unwrap().logits(&input)),
        bits(policy.logits(&input))
    );
    // The shipped policy (no "arch") is seed-mlp, and its weights come back exactly.
    let shipped = kessler_learn::shipped_seed_policy().unwrap();
    assert_eq!(shipped.arch, "seed-mlp");
    let net: ActorCritic = shipped.build_as(&device).unwrap();
    assert_eq!(
        net.weights(),
        SeedMlpWeights::from_network(&shipped.network).unwrap()
    );
    // Fields of no architecture are refused, not ignored.
    v.as_object_mut()
        .unwrap()
        .insert("temperature".into(), 2.into());
    let err = PolicyFile::from_json(&v.to_string(), "extra.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("temperature"), "{err}");
}

#[test]
fn a_policy_file_of_an_unknown_architecture_is_a_clear_error() {
    let (weights, _) = tiny_policy();
    let mut v: serde_json::Value = serde_json::from_str(&policy_file(&weights).to_json()).unwrap();
    v["arch"] = "nope".into();
    let err = PolicyFile::from_json(&v.to_string(), "nope.json")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("nope.json") && err.contains("\"nope\"") && err.contains("seed-mlp"),
        "{err}"
    );
    // Through the planner registry, as `plan --model` loads it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nope.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let err = kessler_learn::registry(Some(&path))
        .build("ppo", kessler_planners::Objective::MinTime)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("nope") && err.contains("seed-mlp"), "{err}");
    // And as a concrete type.
    let file = policy_file(&weights);
    let mut other = file.clone();
    other.arch = "nope".into();
    let err = other.build_as::<ActorCritic>(&Device::flex()).unwrap_err();
    assert!(err.contains("nope") && err.contains("seed-mlp"), "{err}");
}
