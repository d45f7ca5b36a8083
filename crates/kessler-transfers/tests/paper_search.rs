//! The `paper` model's search against the exhaustive scan on 20,000 stored random real pairs
//! (testdata/reference/paper-leg-pairs.csv, written by `examples/stored_pairs.rs paper`).

mod common;

use std::path::PathBuf;

use common::pairs::{Row, chaser, rows, target, testdata, tracks};
use kessler_transfers::{PaperModel, TransferModel};

/// The stored pairs, or another file of them (one written with another seed) named by
/// KESSLER_PAPER_PAIRS.
fn paper_rows() -> Vec<Row> {
    let path = std::env::var_os("KESSLER_PAPER_PAIRS")
        .map_or_else(|| testdata("reference/paper-leg-pairs.csv"), PathBuf::from);
    rows(&path)
}

#[test]
fn the_search_finds_the_full_scan_leg_on_random_real_pairs() {
    let rows = paper_rows();
    assert_eq!(rows.len(), 20_000);
    let tracks = tracks();
    let model = PaperModel::default();
    let (mut same, mut lower, mut worse) = (0, 0, 0);
    let mut worst: f64 = 0.0;
    for row in &rows {
        let c = chaser(&tracks, row, false);
        let target = target(&tracks, row);
        let leg = model.leg(c.track(), target, row.ready_s).unwrap();
        let (tau_ref, dv_ref) = (row.leg[0], row.leg[1]);
        let rel = (leg.dv_km_s - dv_ref) / dv_ref;
        if (leg.tof_s - tau_ref).abs() <= 0.05 && rel.abs() <= 1e-6 {
            same += 1;
        } else if rel < 0.0 {
            lower += 1;
        } else {
            worse += 1;
            worst = worst.max(rel);
            eprintln!(
                "worse: {} {} -> {} at {} s: τ {} vs {}, Δv {} vs {} km/s",
                row.catalog,
                row.from,
                row.target,
                row.ready_s,
                leg.tof_s,
                tau_ref,
                leg.dv_km_s,
                dv_ref
            );
        }
    }
    eprintln!(
        "same {same}, lower {lower}, worse {worse} (worst +{:.3} %)",
        worst * 100.0
    );
    assert!(
        same + lower >= 19_980,
        "same {same}, lower {lower}, worse {worse}"
    );
    assert!(worst <= 1e-3, "worst +{:.3} %", worst * 100.0);
}

/// The stored legs are the exhaustive scan's (checked on every 40th row). The file was written
/// by the scan before issue 22 (Lambert solved by the `lambert_izzo` crate); the scan now uses
/// this crate's one-branch solver, which agrees with it to rounding.
#[test]
fn the_stored_pairs_are_the_full_scan() {
    let tracks = tracks();
    let model = PaperModel::default();
    for row in paper_rows().iter().step_by(40) {
        let c = chaser(&tracks, row, false);
        let target = target(&tracks, row);
        let leg = model.leg_full_scan(c.track(), target, row.ready_s).unwrap();
        assert!(
            (leg.tof_s - row.leg[0]).abs() < 1e-6,
            "{}: τ {} vs {}",
            row.from,
            leg.tof_s,
            row.leg[0]
        );
        assert!(
            (leg.dv_km_s - row.leg[1]).abs() < 1e-9 * row.leg[1],
            "{}: Δv {} vs {}",
            row.from,
            leg.dv_km_s,
            row.leg[1]
        );
    }
}
