//! The stored random real pairs of testdata/reference (`paper-leg-pairs.csv`,
//! `phasing-leg-pairs.csv`, written by `examples/stored_pairs.rs`): the rows, the tracks of
//! their catalogues, and each row's chaser.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::DriftingOrbit;
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};

pub fn testdata(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
}

/// One stored pair: its catalogue, chaser (a NORAD id or `parking:…`), ready time and
/// target, and the rest of the row (the reference leg's fields, from column 4 on).
pub struct Row {
    pub catalog: String,
    pub from: String,
    pub ready_s: f64,
    pub target: u32,
    pub leg: Vec<f64>,
}

pub fn rows(path: &Path) -> Vec<Row> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            Row {
                catalog: x[0].to_string(),
                from: x[1].to_string(),
                ready_s: x[2].parse().unwrap(),
                target: x[3].parse().unwrap(),
                leg: x.iter().skip(4).map(|v| v.parse().unwrap()).collect(),
            }
        })
        .collect()
}

pub type Tracks = HashMap<(String, u32), TabulatedTrack>;

/// Every object of the stored pairs' catalogues as the leg oracle tabulates it.
pub fn tracks() -> Tracks {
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

/// A row's chaser: an object's track, or its parking orbit (drifting with J2 for `phasing`).
pub enum Chaser<'a> {
    Object(&'a TabulatedTrack),
    Parking(ParkingOrbit),
    Drifting(DriftingOrbit),
}

impl Chaser<'_> {
    pub fn track(&self) -> &dyn Track {
        match self {
            Self::Object(t) => *t,
            Self::Parking(p) => p,
            Self::Drifting(p) => p,
        }
    }
}

pub fn chaser<'a>(tracks: &'a Tracks, row: &Row, drifting: bool) -> Chaser<'a> {
    if row.from.starts_with("parking:") {
        let p = ParkingOrbit::parse(&row.from).unwrap();
        if drifting {
            Chaser::Drifting(DriftingOrbit(p))
        } else {
            Chaser::Parking(p)
        }
    } else {
        Chaser::Object(&tracks[&(row.catalog.clone(), row.from.parse().unwrap())])
    }
}

pub fn target<'a>(tracks: &'a Tracks, row: &Row) -> &'a TabulatedTrack {
    &tracks[&(row.catalog.clone(), row.target)]
}
