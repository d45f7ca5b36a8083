//! The leg estimate against flown J2 drift legs on a random sample of GTOC9 pairs and times
//! (issue 26, deliverable 3). Pairs whose estimate exceeds the search's cap are redrawn: the
//! estimate only has to rank what the search may choose. It also says where the flown legs
//! spend more than the estimate: the estimate's departure and arrival burns against the flown
//! leg's departure side (departure + raise) and arrival side (the final arc's two burns).
//!
//!     cargo run --release -p kessler-planners --example fleet_estimate_error -- 80 1

use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::planned::SearchOptions;
use kessler_planners::fleet::realize::fly_transfer;
use kessler_transfers::drift_leg::{DriftEstimate, DriftLegOptions, estimate_transfer};
use kessler_transfers::impulse_nlp::{ImpulseNlpOptions, optimise_impulses};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;

/// A drawn leg: from target, to target, arrival day at the first, days of the leg, and the
/// estimated Δv, km/s.
type Case = (usize, usize, f64, f64, DriftEstimate);

/// A leg that flew: its estimate, and its flown Δv, departure side and arrival side.
type Flown = (DriftEstimate, f64, f64, f64);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(80);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let Ok(debris) = builtin_debris() else {
        eprintln!("the built-in debris do not parse");
        std::process::exit(1);
    };
    let p = FleetProblem::gtoc9(&debris);
    let cases = draw_cases(&p, n, seed);
    let opts = DriftLegOptions::default();
    let nlp_evaluations: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
    let nlp = ImpulseNlpOptions {
        evaluations: nlp_evaluations,
        min_perigee_km: p.rules.min_perigee_km,
        ..ImpulseNlpOptions::default()
    };
    let flown: Vec<Flown> = cases
        .par_iter()
        .filter_map(|&(a, b, t, days, est)| {
            let l = fly_transfer(&p, a, b, t, t + days, &opts).ok()?;
            let (ta, tb) = (&p.targets[a], &p.targets[b]);
            let depart = t + p.rules.stay_days;
            let l = optimise_impulses(&p.model, ta, tb, depart, &l, &nlp);
            let departure = l.depart.dv_km_s.length() + l.raise.dv_km_s.length();
            let arrival = l.dsm.dv_km_s.length() + l.arrive.dv_km_s.length();
            Some((est, l.dv_km_s, departure, arrival))
        })
        .collect();
    let ok: Vec<(f64, f64)> = flown.iter().map(|f| (f.0.dv_km_s, f.1)).collect();
    print_report(n, seed, &ok);
    print_sides(&flown);
}

/// Prints the estimate's two burns against the flown leg's two sides, summed over the legs.
fn print_sides(flown: &[Flown]) {
    let sum = |f: &dyn Fn(&Flown) -> f64| flown.iter().map(f).sum::<f64>() * 1e3;
    let (ed, ea) = (sum(&|f| f.0.departure_km_s), sum(&|f| f.0.arrival_km_s));
    let (fd, fa) = (sum(&|f| f.2), sum(&|f| f.3));
    println!(
        "departure side (departure + raise): estimate {ed:.1} m/s, flown {fd:.1} m/s ({:.3}×)",
        fd / ed
    );
    println!(
        "arrival side (final arc's two burns): estimate {ea:.1} m/s, flown {fa:.1} m/s ({:.3}×)",
        fa / ea
    );
}

/// `n` random legs whose estimate is within the search's cap, drawn from `seed`.
fn draw_cases(p: &FleetProblem, n: usize, seed: u64) -> Vec<Case> {
    let cap = SearchOptions::default().max_transfer_km_s;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unit = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut cases = Vec::new();
    while cases.len() < n {
        let a = (unit() * 123.0) as usize % 123;
        let b = (unit() * 123.0) as usize % 123;
        let arrive_a = p.rules.window_start_day + unit() * 2_800.0;
        let days = 6.0 + unit() * 23.5;
        if a == b {
            continue;
        }
        let est = estimate_transfer(
            &p.model,
            &p.targets[a].mean,
            &p.targets[b].mean,
            arrive_a + 5.0,
            arrive_a + days,
        );
        if est.dv_km_s <= cap {
            cases.push((a, b, arrive_a, days, est));
        }
    }
    cases
}

/// Prints how the flown Δv of the legs that flew (estimate, flown) compares with the estimate.
fn print_report(n: usize, seed: u64, ok: &[(f64, f64)]) {
    let mut ratio: Vec<f64> = ok.iter().map(|(e, f)| f / e).collect();
    ratio.sort_by(f64::total_cmp);
    let q = |x: f64| ratio[((ratio.len() - 1) as f64 * x).round() as usize];
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (es, fs): (Vec<f64>, Vec<f64>) = ok.iter().copied().unzip();
    let (me, mf) = (mean(&es), mean(&fs));
    let cov: f64 = ok.iter().map(|(e, f)| (e - me) * (f - mf)).sum();
    let ve: f64 = es.iter().map(|e| (e - me).powi(2)).sum();
    let vf: f64 = fs.iter().map(|f| (f - mf).powi(2)).sum();
    let mae = ok.iter().map(|(e, f)| (f - e).abs()).sum::<f64>() / ok.len() as f64;
    println!(
        "pairs: {n} (seed {seed}), flown: {}, not flown: {}",
        ok.len(),
        n - ok.len()
    );
    println!(
        "estimate mean {:.1} m/s, flown mean {:.1} m/s, mean |flown − estimate| {:.1} m/s",
        me * 1e3,
        mf * 1e3,
        mae * 1e3
    );
    println!(
        "flown / estimate: mean {:.3}, p10 {:.3}, median {:.3}, p90 {:.3}",
        mean(&ratio),
        q(0.1),
        q(0.5),
        q(0.9)
    );
    println!(
        "correlation (Pearson) of estimate and flown: {:.3}",
        cov / (ve * vf).sqrt()
    );
}
