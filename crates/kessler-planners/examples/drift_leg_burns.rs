//! Where a flown drift leg spends more than its estimate: for random GTOC9 pairs (as
//! `fleet_estimate_error` draws them), the estimate's departure and arrival burns against the
//! flown leg's departure side (departure + raise) and arrival side (final arc's two burns).
//!
//!     cargo run --release -p kessler-planners --example drift_leg_burns -- 40 1

use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::planned::SearchOptions;
use kessler_planners::fleet::realize::fly_transfer;
use kessler_transfers::drift_leg::{DriftLegOptions, estimate_transfer};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let Ok(debris) = builtin_debris() else {
        eprintln!("the built-in debris do not parse");
        std::process::exit(1);
    };
    let p = FleetProblem::gtoc9(&debris);
    let cap = SearchOptions::default().max_transfer_km_s;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unit = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut cases = Vec::new();
    while cases.len() < n {
        let a = (unit() * 123.0) as usize % 123;
        let b = (unit() * 123.0) as usize % 123;
        let t = p.rules.window_start_day + unit() * 2_800.0;
        let days = 6.0 + unit() * 23.5;
        if a == b {
            continue;
        }
        let est = estimate_transfer(
            &p.model,
            &p.targets[a].mean,
            &p.targets[b].mean,
            t + 5.0,
            t + days,
        );
        if est.dv_km_s <= cap {
            cases.push((a, b, t, days, est));
        }
    }
    let opts = DriftLegOptions::default();
    let rows: Vec<_> = cases
        .par_iter()
        .filter_map(|&(a, b, t, days, est)| {
            let leg = fly_transfer(&p, a, b, t, t + days, &opts).ok()?;
            let dep = leg.depart.dv_km_s.length() + leg.raise.dv_km_s.length();
            let arr = leg.dsm.dv_km_s.length() + leg.arrive.dv_km_s.length();
            Some((est, dep, arr, leg.dv_km_s))
        })
        .collect();
    println!("est_dep est_arr flown_dep flown_arr  (m/s)   ratio_dep ratio_arr ratio");
    let (mut sd, mut sa, mut fd, mut fa) = (0.0, 0.0, 0.0, 0.0);
    for (e, d, a, f) in &rows {
        println!(
            "{:7.1} {:7.1} {:9.1} {:9.1}          {:6.3} {:6.3} {:6.3}",
            e.departure_km_s * 1e3,
            e.arrival_km_s * 1e3,
            d * 1e3,
            a * 1e3,
            d / e.departure_km_s,
            a / e.arrival_km_s,
            f / e.dv_km_s
        );
        sd += e.departure_km_s;
        sa += e.arrival_km_s;
        fd += d;
        fa += a;
    }
    println!(
        "sums: estimate departure {:.1} arrival {:.1}; flown departure {:.1} ({:.3}×) arrival {:.1} ({:.3}×) m/s",
        sd * 1e3,
        sa * 1e3,
        fd * 1e3,
        fd / sd,
        fa * 1e3,
        fa / sa
    );
}
