//! Release timings of the planners on 10-object `paper` scenarios of the evaluation split of
//! the Iridium 33 debris file (SPEC §5). Each planner gets a fresh oracle (no shared legs).
//!
//! `cargo run --release -p kessler-planners --example timings -- [SCENARIOS] [PLANNER...]`

use std::path::Path;
use std::time::Instant;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::PlannerRegistry;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
use kessler_planners::scenario::{ModelSpec, sample_scenarios, split_objects};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/data/iridium-33-debris-2021-10-02.tle"
    );
    let catalog = Catalog::load(Path::new(path), LoadOptions::default())?;
    let split = split_objects(&catalog, DEFAULT_SPLIT_SEED);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let count: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(3);
    let names: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        vec!["greedy".into(), "ga".into()]
    };
    let model = ModelSpec::default();
    let scenarios = sample_scenarios(&catalog, &split.eval, count, 10, &model, 1)?;
    let mut walls: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut ttrs: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (k, s) in scenarios.iter().enumerate() {
        for (p, name) in names.iter().enumerate() {
            let planner =
                PlannerRegistry::builtin().build(name, kessler_planners::Objective::MinTime)?;
            let oracle = s.problem()?;
            let t = Instant::now();
            let plan = planner.plan(&oracle, 7)?;
            let wall = t.elapsed().as_secs_f64();
            walls[p].push(wall);
            ttrs[p].push(plan.ttr_s());
            println!(
                "scenario {k} t0 {} {:>14}: TTR {:>9.1} s  wall {:>8.4} s  legs {:>6} new {:>6} tours {:>6} proven {:?}",
                s.t0(),
                plan.planner,
                plan.ttr_s(),
                wall,
                plan.stats.leg_queries,
                plan.stats.new_legs,
                plan.stats.tours_evaluated,
                plan.proven_optimal
            );
        }
    }
    println!("planner         mean TTR s   wall median s   wall mean s   wall max s");
    for (p, name) in names.iter().enumerate() {
        let w = &mut walls[p];
        w.sort_by(f64::total_cmp);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        println!(
            "{name:<14} {:>11.1} {:>15.4} {:>13.4} {:>12.4}",
            mean(&ttrs[p]),
            w[w.len() / 2],
            mean(w),
            w[w.len() - 1]
        );
    }
    Ok(())
}
