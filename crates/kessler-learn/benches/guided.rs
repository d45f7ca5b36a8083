//! The learned leg-time guide and the planners it steers: one estimate (features and network)
//! beside one exact `paper` leg, and the plan time of `ppo` (the fast mode) and `ppo-search`
//! beside greedy's and beam's on the same scenario, from scratch (legs included), at 10, 20
//! and 50 objects.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use kessler_learn::guide::{pair_features, shipped_guide};
use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Objective;
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};
use kessler_transfers::Origin;

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    let cat = Catalog::load(&path, LoadOptions::default()).unwrap();
    let pool = split_objects(&cat, 2024).eval;

    let mut g = c.benchmark_group("leg-time guide");
    let scenario = sample_scenarios(&cat, &pool, 1, 10, &ModelSpec::default(), 1)
        .unwrap()
        .remove(0);
    let oracle = scenario.oracle().unwrap();
    let (_, guide) = shipped_guide().unwrap();
    let (a, b) = (Origin::Object(0), Origin::Object(1));
    g.bench_function("estimate (states, features, network)", |bench| {
        let mut t = 0.0;
        bench.iter(|| {
            t += 17.0;
            let s = oracle.track(a).unwrap().state_at(t).unwrap();
            let d = oracle.track(b).unwrap().state_at(t).unwrap();
            black_box(guide.estimate(&pair_features(&s, &d)))
        })
    });
    // The model itself: the oracle would answer a repeated leg from its cache.
    let (from, to) = (oracle.track(a).unwrap(), oracle.track(b).unwrap());
    g.bench_function("exact paper leg (tabulated SGP4)", |bench| {
        let mut t = 0.0;
        bench.iter(|| {
            t += 17.0;
            black_box(oracle.model().leg(from, to, t).unwrap())
        })
    });
    g.finish();

    let mut g = c.benchmark_group("guided plans (legs included)");
    g.sample_size(10);
    let registry = kessler_learn::registry(None);
    for n in [10usize, 20, 50] {
        let scenario = sample_scenarios(&cat, &pool, 1, n, &ModelSpec::default(), 1)
            .unwrap()
            .remove(0);
        for spec in ["greedy", "ppo", "beam", "ppo-search"] {
            let planner = registry.build(spec, Objective::MinTime).unwrap();
            g.bench_function(format!("{n} objects, {spec}"), |bench| {
                bench.iter(|| {
                    let problem = scenario.problem().unwrap();
                    black_box(planner.plan(&problem, 0).unwrap())
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
