//! The `phasing` model's search against the legs its earlier search found on 2,000 stored
//! random real pairs (testdata/reference/phasing-leg-pairs.csv, written by
//! `examples/phasing_pairs.rs` with that search).

use std::collections::HashMap;
use std::path::PathBuf;

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{DriftingOrbit, PhasingModel, TransferModel};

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
    dv_km_s: f64,
}

fn rows() -> Vec<Row> {
    let path = testdata("reference/phasing-leg-pairs.csv");
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            Row {
                catalog: x[0].to_string(),
                from: x[1].to_string(),
                ready_s: x[2].parse().unwrap(),
                target: x[3].parse().unwrap(),
                dv_km_s: x[7].parse().unwrap(),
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
    Parking(DriftingOrbit),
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
        Chaser::Parking(DriftingOrbit(ParkingOrbit::parse(&row.from).unwrap()))
    } else {
        Chaser::Object(&tracks[&(row.catalog.clone(), row.from.parse().unwrap())])
    }
}

/// Issue 22's accuracy target: on the legs the earlier search kept under 3 km/s, Δv within
/// +5 m/s of it on at least 99 %, and no worse on average.
#[test]
fn the_search_keeps_the_earlier_searchs_legs_on_random_real_pairs() {
    let rows = rows();
    assert_eq!(rows.len(), 2_000);
    let tracks = tracks();
    let model = PhasingModel::default();
    let (mut kept, mut within, mut sum_diff) = (0, 0, 0.0);
    let mut worst: f64 = 0.0;
    for row in &rows {
        let c = chaser(&tracks, row);
        let target = &tracks[&(row.catalog.clone(), row.target)];
        let leg = model.leg(c.track(), target, row.ready_s).unwrap();
        if row.dv_km_s >= 3.0 {
            continue;
        }
        kept += 1;
        let diff = leg.dv_km_s - row.dv_km_s;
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
