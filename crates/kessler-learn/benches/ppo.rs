//! Training throughput (one PPO update: a 2,048-step rollout over 16 environments and its 10
//! epochs, for `seed-mlp` and for `pointer`), the time the shipped seed-mlp policy takes to
//! plan a 10-object scenario with its legs already computed (the policy's own cost) and from
//! scratch (legs included), and the shipped `pointer` policy's plan time per decode mode at
//! 10, 20 and 50 objects, from scratch (legs included), beside greedy's.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use kessler_learn::{
    DebrisEnv, Decode, EpisodeSource, PointerConfig, PolicyConfig, PpoConfig, PpoPlanner,
    TrainConfig, Trainer, shipped_policy, shipped_seed_policy,
};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Planner;
use kessler_planners::planners::GreedyPlanner;
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    let cat = Catalog::load(&path, LoadOptions::default()).unwrap();
    let split = split_objects(&cat, 2024);
    bench_training(c, &cat, &split.train);
    bench_pointer_plans(c, &cat, &split.eval);
    bench_seed_mlp_plans(c, &cat, &split.eval);
}

/// One PPO update of each policy on 16 environments of 10-object scenarios from `pool`.
fn bench_training(c: &mut Criterion, cat: &Catalog, pool: &[usize]) {
    let n_envs = 16;
    let make_envs = || -> Vec<DebrisEnv> {
        (0..n_envs)
            .map(|k| {
                DebrisEnv::new(
                    EpisodeSource::Sampled {
                        catalog: Box::new(cat.clone()),
                        pool: pool.to_vec(),
                        sizes: 10..=10,
                        model: ModelSpec::default(),
                    },
                    k as u64,
                )
            })
            .collect()
    };
    let config = TrainConfig {
        ppo: PpoConfig {
            n_steps: 2048 / n_envs,
            ..PpoConfig::default()
        },
        total_steps: u64::MAX,
        n_envs,
        seed: 0,
        policy: PolicyConfig::for_objects(10),
    };
    let mut pointer_trainer = Trainer::new(
        TrainConfig {
            ppo: config.ppo.clone(),
            total_steps: u64::MAX,
            n_envs,
            seed: 0,
            policy: PointerConfig::default(),
        },
        make_envs(),
    )
    .unwrap();
    let mut trainer = Trainer::new(config, make_envs()).unwrap();
    let mut g = c.benchmark_group("ppo training");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(2048));
    g.bench_function("update (2048 env steps, 16 envs)", |b| {
        b.iter(|| black_box(trainer.update().unwrap()))
    });
    g.bench_function("pointer update (2048 env steps, 16 envs)", |b| {
        b.iter(|| black_box(pointer_trainer.update().unwrap()))
    });
    g.finish();
}

/// The shipped pointer policy's plan per decode mode, beside greedy's, at 10, 20 and 50
/// objects of `pool`.
fn bench_pointer_plans(c: &mut Criterion, cat: &Catalog, pool: &[usize]) {
    let mut g = c.benchmark_group("pointer plan (legs included)");
    g.sample_size(10);
    let file = shipped_policy().unwrap();
    for n in [10usize, 20, 50] {
        let scenario = sample_scenarios(cat, pool, 1, n, &ModelSpec::default(), 1)
            .unwrap()
            .remove(0);
        let modes = [
            ("greedy", Decode::Greedy, false),
            ("sample16", Decode::Sample { samples: 16 }, false),
            ("beam8", Decode::Beam { width: 8 }, false),
            ("sample16+local", Decode::Sample { samples: 16 }, true),
        ];
        for (name, decode, polish) in modes {
            let mut p = PpoPlanner::new(&file).unwrap();
            p.decode = decode;
            p.polish = polish;
            g.bench_function(format!("{n} objects, {name}"), |b| {
                b.iter(|| {
                    let oracle = scenario.problem().unwrap();
                    black_box(p.plan(&oracle, 0).unwrap())
                })
            });
        }
        g.bench_function(format!("{n} objects, greedy planner"), |b| {
            b.iter(|| {
                let oracle = scenario.problem().unwrap();
                black_box(GreedyPlanner.plan(&oracle, 0).unwrap())
            })
        });
    }
    g.finish();
}

/// The shipped seed-mlp policy's plan of a 10-object scenario of `pool`, with its legs
/// cached and from scratch.
fn bench_seed_mlp_plans(c: &mut Criterion, cat: &Catalog, pool: &[usize]) {
    let planner = PpoPlanner::new(&shipped_seed_policy().unwrap()).unwrap();
    let scenario = sample_scenarios(cat, pool, 1, 10, &ModelSpec::default(), 1)
        .unwrap()
        .remove(0);
    let warm = scenario.problem().unwrap();
    planner.plan(&warm, 0).unwrap();
    let mut g = c.benchmark_group("seed-mlp plan");
    g.bench_function("policy only (legs cached)", |b| {
        b.iter(|| black_box(planner.plan(&warm, 0).unwrap()))
    });
    g.sample_size(20);
    g.bench_function("from scratch (legs included)", |b| {
        b.iter(|| {
            let oracle = scenario.problem().unwrap();
            black_box(planner.plan(&oracle, 0).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
