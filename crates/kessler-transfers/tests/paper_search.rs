//! The `paper` model's search against the exhaustive scan on 20,000 stored random real pairs
//! (testdata/reference/paper-leg-pairs.csv, written by `examples/paper_pairs.rs`).

use std::collections::HashMap;
use std::path::PathBuf;

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{PaperModel, TransferModel};

fn testdata(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
}

struct Row {
    catalog: String,
    from: String,
    ready_s: f64,
    target: u32,
    tau_s: f64,
    dv_km_s: f64,
}

fn rows() -> Vec<Row> {
    // KESSLER_PAPER_PAIRS checks another file of pairs (one written with another seed).
    let path = std::env::var_os("KESSLER_PAPER_PAIRS")
        .map_or_else(|| testdata("reference/paper-leg-pairs.csv"), PathBuf::from);
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            Row {
                catalog: x[0].to_string(),
                from: x[1].to_string(),
                ready_s: x[2].parse().unwrap(),
                target: x[3].parse().unwrap(),
                tau_s: x[4].parse().unwrap(),
                dv_km_s: x[5].parse().unwrap(),
            }
        })
        .collect()
}

/// Every object of the stored pairs' catalogues as the leg oracle tabulates it.
fn tracks() -> HashMap<(String, u32), TabulatedTrack> {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let mut out = HashMap::new();
    for file in [
        "iridium-33-debris-2021-10-02.tle",
        "cosmos-2251-debris-2021-10-02.tle",
    ] {
        let cat =
            Catalog::load(&testdata(&format!("data/{file}")), LoadOptions::default()).unwrap();
        for o in &cat.objects {
            if let Ok(t) = Sgp4Track::new(o.ephemeris.clone(), &t0) {
                out.insert((file.to_string(), o.norad), TabulatedTrack::new(t));
            }
        }
    }
    out
}

enum Chaser<'a> {
    Object(&'a TabulatedTrack),
    Parking(ParkingOrbit),
}

impl Chaser<'_> {
    fn track(&self) -> &dyn Track {
        match self {
            Self::Object(t) => *t,
            Self::Parking(p) => p,
        }
    }
}

fn chaser<'a>(tracks: &'a HashMap<(String, u32), TabulatedTrack>, row: &Row) -> Chaser<'a> {
    if row.from.starts_with("parking:") {
        Chaser::Parking(ParkingOrbit::parse(&row.from).unwrap())
    } else {
        Chaser::Object(&tracks[&(row.catalog.clone(), row.from.parse().unwrap())])
    }
}

#[test]
fn the_search_finds_the_full_scan_leg_on_random_real_pairs() {
    let rows = rows();
    assert_eq!(rows.len(), 20_000);
    let tracks = tracks();
    let model = PaperModel::default();
    let (mut same, mut lower, mut worse) = (0, 0, 0);
    let mut worst: f64 = 0.0;
    for row in &rows {
        let c = chaser(&tracks, row);
        let target = &tracks[&(row.catalog.clone(), row.target)];
        let leg = model.leg(c.track(), target, row.ready_s).unwrap();
        let rel = (leg.dv_km_s - row.dv_km_s) / row.dv_km_s;
        if (leg.tof_s - row.tau_s).abs() <= 0.05 && rel.abs() <= 1e-6 {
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
                row.tau_s,
                leg.dv_km_s,
                row.dv_km_s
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
    for row in rows().iter().step_by(40) {
        let c = chaser(&tracks, row);
        let target = &tracks[&(row.catalog.clone(), row.target)];
        let leg = model.leg_full_scan(c.track(), target, row.ready_s).unwrap();
        assert!(
            (leg.tof_s - row.tau_s).abs() < 1e-6,
            "{}: τ {} vs {}",
            row.from,
            leg.tof_s,
            row.tau_s
        );
        assert!(
            (leg.dv_km_s - row.dv_km_s).abs() < 1e-9 * row.dv_km_s,
            "{}: Δv {} vs {}",
            row.from,
            leg.dv_km_s,
            row.dv_km_s
        );
    }
}
