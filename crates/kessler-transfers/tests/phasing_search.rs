//! The `phasing` model's search against the legs its earlier search found on 2,000 stored
//! random real pairs (testdata/reference/phasing-leg-pairs.csv, written by
//! `examples/stored_pairs.rs phasing` with that search).

mod common;

use common::pairs::{chaser, rows, target, testdata, tracks};
use kessler_transfers::{PhasingModel, TransferModel};

/// Issue 22's accuracy target: on the legs the earlier search kept under 3 km/s, Δv within
/// +5 m/s of it on at least 99 %, and no worse on average.
#[test]
fn the_search_keeps_the_earlier_searchs_legs_on_random_real_pairs() {
    let rows = rows(&testdata("reference/phasing-leg-pairs.csv"));
    assert_eq!(rows.len(), 2_000);
    let tracks = tracks();
    let model = PhasingModel::default();
    let (mut kept, mut within, mut sum_diff) = (0, 0, 0.0);
    let mut worst: f64 = 0.0;
    for row in &rows {
        let c = chaser(&tracks, row, true);
        let target = target(&tracks, row);
        // depart_s, tau_s, revs, dv_km_s
        let stored_dv = row.leg[3];
        let leg = model.leg(c.track(), target, row.ready_s).unwrap();
        if stored_dv >= 3.0 {
            continue;
        }
        kept += 1;
        let diff = leg.dv_km_s - stored_dv;
        sum_diff += diff;
        worst = worst.max(diff);
        if diff <= 5e-3 {
            within += 1;
        }
    }
    let mean = sum_diff / f64::from(kept);
    eprintln!(
        "{kept} legs under 3 km/s: {within} within +5 m/s, mean difference {:+.2} m/s, worst {:+.1} m/s",
        mean * 1e3,
        worst * 1e3
    );
    assert!(kept > 300, "{kept}");
    assert!(
        f64::from(within) >= 0.99 * f64::from(kept),
        "{within} of {kept}"
    );
    // "No worse on average", to a micrometre per second of rounding.
    assert!(mean <= 1e-9, "mean {:+.6} m/s", mean * 1e3);
}
