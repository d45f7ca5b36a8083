//! The `phasing` model (SPEC §10) on real Iridium 33 debris: legs per second, the share of
//! pairs its window bound rejects without a Lambert solve, and how close its search comes to a
//! ten-times finer grid. A plain report, not a criterion run (each number is one measurement
//! over many pairs): `cargo bench -p kessler-transfers --bench phasing`.

use std::path::PathBuf;
use std::time::Instant;

use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions};
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{PhasingModel, TransferModel, solve_lambert, two_impulse_dv};

/// Least Δv over a grid of departures × times of flight, every arc up to the model's revs.
fn grid_minimum(a: &dyn Track, b: &dyn Track, ready: f64, step_s: f64, m: &PhasingModel) -> f64 {
    let mut best = f64::INFINITY;
    let mut d = 0.0;
    while d <= m.window_s {
        let c = a.state_at(ready + d).unwrap();
        let mut tof = m.tau_min_s;
        while tof <= m.tau_max_s {
            let t = b.state_at(ready + d + tof).unwrap();
            if let Ok(arcs) = solve_lambert(
                c.position_km,
                t.position_km,
                tof,
                MU_EARTH_KM3_S2,
                c.angular_momentum(),
                m.max_revs,
            ) {
                for arc in &arcs {
                    best = best.min(two_impulse_dv(c.velocity_km_s, arc, t.velocity_km_s));
                }
            }
            tof += step_s;
        }
        d += step_s;
    }
    best
}

/// A chaser index, a target index and the time the chaser is ready, s after t0.
type Pair = (usize, usize, f64);

fn main() {
    // `cargo bench` passes --bench; a filter argument selects nothing here.
    let tracks = load_tracks();
    let model = PhasingModel::default();
    let pairs = random_pairs(tracks.len());
    let bounds = report_window_bound(&model, &tracks, &pairs);
    let (kept, legs) = report_legs(&model, &tracks, &pairs, &bounds);
    report_accuracy(&model, &tracks, &kept, &legs);
}

/// The tabulated tracks of the real Iridium 33 debris from 2021-10-02.
fn load_tracks() -> Vec<TabulatedTrack> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    let cat = Catalog::load(&path, LoadOptions::default()).unwrap();
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    cat.objects
        .iter()
        .map(|o| TabulatedTrack::new(Sgp4Track::new(o.ephemeris.clone(), &t0).unwrap()))
        .collect()
}

/// Distinct pseudo-random pairs of `n` objects (splitmix64 of the index), ready within the
/// first day.
fn random_pairs(n: usize) -> Vec<Pair> {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let mut seen = std::collections::HashSet::new();
    (0u64..)
        .map(|k| {
            let z = mix(k);
            let i = (z % n as u64) as usize;
            let j = ((z >> 20) % n as u64) as usize;
            (i, j, ((z >> 40) % 24) as f64 * 3_600.0)
        })
        .filter(|&(i, j, _)| i != j && seen.insert((i, j)))
        .take(2000)
        .collect()
}

/// Times the window bound over `pairs` and reports how many it rejects; returns the bounds.
fn report_window_bound(
    model: &PhasingModel,
    tracks: &[TabulatedTrack],
    pairs: &[Pair],
) -> Vec<f64> {
    let t = Instant::now();
    let bounds: Vec<f64> = pairs
        .iter()
        .map(|&(i, j, r)| model.window_lower_bound_km_s(&tracks[i], &tracks[j], r))
        .collect();
    let bound_s = t.elapsed().as_secs_f64() / pairs.len() as f64;
    println!(
        "window bound: {:.1} µs per pair (tables warm after the first pairs)",
        bound_s * 1e6
    );
    for budget in [3.0, 1.0, 0.5] {
        let rejected = bounds.iter().filter(|b| **b > budget).count();
        println!(
            "  rejects {rejected} of {} random pairs ({:.1} %) at a remaining budget of {budget} km/s",
            pairs.len(),
            100.0 * rejected as f64 / pairs.len() as f64
        );
    }
    bounds
}

/// Legs/s over pairs a 3 km/s budget keeps (the ones a campaign computes), and a check that
/// no leg beats the window bound; returns the kept pairs and their legs' Δv.
fn report_legs<'p>(
    model: &PhasingModel,
    tracks: &[TabulatedTrack],
    pairs: &'p [Pair],
    bounds: &[f64],
) -> (Vec<&'p Pair>, Vec<f64>) {
    let kept: Vec<&(usize, usize, f64)> = pairs
        .iter()
        .zip(bounds)
        .filter(|(_, b)| **b <= 3.0)
        .map(|(p, _)| p)
        .take(200)
        .collect();
    let t = Instant::now();
    let legs: Vec<f64> = kept
        .iter()
        .map(|&&(i, j, r)| {
            model
                .leg(&tracks[i], &tracks[j], r)
                .map_or(f64::NAN, |l| l.dv_km_s)
        })
        .collect();
    let per_leg = t.elapsed().as_secs_f64() / kept.len() as f64;
    println!(
        "phasing legs: {:.2} ms each, {:.0} legs/s on one core ({} pairs the bound keeps at 3 km/s)",
        per_leg * 1e3,
        1.0 / per_leg,
        kept.len()
    );
    let slack: Vec<f64> = legs
        .iter()
        .zip(kept.iter())
        .map(|(dv, &&(i, j, r))| dv - model.window_lower_bound_km_s(&tracks[i], &tracks[j], r))
        .collect();
    let min_slack = slack.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "  leg Δv − window bound: least {min_slack:.4} km/s (never negative: the bound is sound)"
    );
    assert!(min_slack >= 0.0);
    (kept, legs)
}

/// Accuracy: against a grid ten times finer than the search's coarse one (360 s in both
/// departure and time of flight), on the cheapest pairs (where phasing decides).
fn report_accuracy(model: &PhasingModel, tracks: &[TabulatedTrack], kept: &[&Pair], legs: &[f64]) {
    let mut close: Vec<(&(usize, usize, f64), f64)> =
        kept.iter().copied().zip(legs.iter().copied()).collect();
    close.sort_by(|a, b| a.1.total_cmp(&b.1));
    let fine_step = model.depart_step_s / 10.0;
    let mut gaps = Vec::new();
    let t = Instant::now();
    for &(&(i, j, r), dv) in close.iter().take(12) {
        let fine = grid_minimum(&tracks[i], &tracks[j], r, fine_step, model);
        gaps.push(dv - fine);
        println!(
            "  pair {i:>3} → {j:>3}: search {dv:.4} km/s, fine grid {fine:.4} km/s, search − fine {:+.4}",
            dv - fine
        );
    }
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let worst = gaps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let better = gaps.iter().filter(|g| **g < 0.0).count();
    println!(
        "accuracy vs a {fine_step} s × {fine_step} s grid ({:.2} s per pair): mean search − fine {mean:+.4} km/s, worst {worst:+.4} km/s, search better on {better} of {}",
        t.elapsed().as_secs_f64() / gaps.len() as f64,
        gaps.len()
    );
}
