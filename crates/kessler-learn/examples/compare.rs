//! Planners of the whole registry (the `ppo` family included) on the same `paper` scenarios of
//! a catalogue's evaluation split, one after another on a fresh oracle each: mean TTR, mean
//! gap to the best of them, mean paired difference to the first, mean wall time a plan.
//!
//! `cargo run --release -p kessler-learn --example compare -- CATALOG COUNT OBJECTS SPEC...`
use std::path::Path;
use std::time::Instant;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Objective;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cat = &args[0];
    let count: usize = args[1].parse()?;
    let size: usize = args[2].parse()?;
    let specs = &args[3..];
    let catalog = Catalog::load(Path::new(cat), LoadOptions::default())?;
    let split = split_objects(&catalog, DEFAULT_SPLIT_SEED);
    let scenarios = sample_scenarios(&catalog, &split.eval, count, size, &ModelSpec::default(), 1)?;
    let reg = kessler_learn::registry(None);
    let planners: Vec<_> = specs
        .iter()
        .map(|s| reg.build(s, Objective::MinTime))
        .collect::<Result<_, _>>()?;
    let mut ttr = vec![vec![0.0; count]; specs.len()];
    let mut time = vec![0.0; specs.len()];
    for (k, s) in scenarios.iter().enumerate() {
        for (p, planner) in planners.iter().enumerate() {
            let problem = s.problem()?;
            let t = Instant::now();
            let plan = planner.plan(&problem, 7)?;
            time[p] += t.elapsed().as_secs_f64();
            ttr[p][k] = plan.ttr_s();
        }
    }
    let best: Vec<f64> = (0..count)
        .map(|k| {
            (0..specs.len())
                .map(|p| ttr[p][k])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let g = 0;
    for p in 0..specs.len() {
        let gap: f64 = (0..count).map(|k| ttr[p][k] / best[k] - 1.0).sum::<f64>() / count as f64;
        let mean: f64 = ttr[p].iter().sum::<f64>() / count as f64;
        let vs: f64 = (0..count).map(|k| ttr[p][k] - ttr[g][k]).sum::<f64>()
            / count as f64
            / (ttr[g].iter().sum::<f64>() / count as f64);
        println!(
            "{:40} mean {:9.0}  gap {:6.2} %  vs first {:+6.2} %  time {:8.2} ms",
            specs[p],
            mean,
            100.0 * gap,
            100.0 * vs,
            1000.0 * time[p] / count as f64
        );
    }
    Ok(())
}
