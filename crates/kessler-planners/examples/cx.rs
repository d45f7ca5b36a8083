use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::scenario::{Mission, ModelSpec, sample_scenarios, split_objects};
use kessler_planners::{Objective, PlannerRegistry};
use kessler_transfers::PhasingModel;
use std::path::Path;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let size: usize = args.get(1).map_or(50, |s| s.parse().unwrap());
    let count: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let planners = args.get(3).cloned().unwrap_or("greedy,beam".into());
    let cat = Catalog::load(
        Path::new("testdata/data/iridium-33-debris-2021-10-02.tle"),
        LoadOptions::default(),
    )
    .unwrap();
    let split = split_objects(&cat, 2024);
    let sc = sample_scenarios(
        &cat,
        &split.eval,
        count,
        size,
        &ModelSpec::Phasing(PhasingModel::default()),
        7,
    )
    .unwrap();
    let reg = PlannerRegistry::builtin();
    let ps = reg.build_list(&planners, Objective::MaxVisits).unwrap();
    for (k, s) in sc.into_iter().enumerate() {
        let s = s.with_mission(Mission::default(), &[]).unwrap();
        for p in &ps {
            let c = s.problem().unwrap();
            let t = Instant::now();
            let plan = p.planner.plan(&c, 1).unwrap();
            println!(
                "sc{k} {:8} visits {:2} dv {:.3} end {:.2} d  {:.2}s legs {} new {} tours {} proven {:?} stop {:?}",
                p.label,
                plan.visits,
                plan.dv_km_s,
                plan.end_s / 86400.0,
                t.elapsed().as_secs_f64(),
                plan.stats.leg_queries,
                plan.stats.new_legs,
                plan.stats.tours_evaluated,
                plan.proven_optimal,
                plan.stats.stopped_by
            );
        }
    }
}
