//! Writes the stored random real pairs that `tests/paper_search.rs` and
//! `tests/phasing_search.rs` check the models' searches against:
//! - `paper`: for each pair, the leg of the exhaustive scan (`PaperModel::leg_full_scan`);
//! - `phasing`: the `phasing` model's leg (the stored file was written by its search before
//!   issue 22, at commit 8ed9a3b, which solved every revolution count of every grid cell).
//!
//! `cargo run --release -p kessler-transfers --example stored_pairs -- paper|phasing OUT.csv
//! [PAIRS [SEED]]` (the stored files: 20,000 `paper` and 2,000 `phasing` pairs, the default
//! seeds).
//!
//! Pairs are drawn (seeded, so a file is reproducible) within one catalogue at a time, from
//! the Iridium 33 and Cosmos 2251 debris files of 2021-10-02 in testdata/data; one pair in ten
//! starts from a random circular parking orbit near the cloud (drifting with J2 for
//! `phasing`, SPEC §10). Ready times are uniform in [0, 200,000 s) after 2021-10-02T00:00:00Z.

use std::io::Write;
use std::path::PathBuf;

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, NoradId, ParkingOrbit};
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{DriftingOrbit, Leg, LegError, PaperModel, PhasingModel, TransferModel};

const FILES: [&str; 2] = [
    "iridium-33-debris-2021-10-02.tle",
    "cosmos-2251-debris-2021-10-02.tle",
];

/// One catalogue's objects with a state over the whole span of ready times and legs, and the
/// inclination of its default parking orbit.
struct Cloud {
    file: &'static str,
    objects: Vec<(NoradId, TabulatedTrack)>,
    inc_deg: f64,
}

fn clouds(span_s: f64) -> Result<Vec<Cloud>, Box<dyn std::error::Error>> {
    let t0 = parse_utc("2021-10-02T00:00:00Z")?;
    let mut out = Vec::new();
    for file in FILES {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../testdata/data")
            .join(file);
        let cat = Catalog::load(&path, LoadOptions::default())?;
        let samples = (span_s / 5_000.0) as usize;
        let objects = cat
            .objects
            .iter()
            .filter_map(|o| {
                let track = Sgp4Track::new(o.ephemeris.clone(), &t0).ok()?;
                let ok = (0..=samples).all(|k| track.state_at(k as f64 * 5_000.0).is_ok());
                ok.then(|| (o.norad, TabulatedTrack::new(track)))
            })
            .collect();
        let inc_deg = ParkingOrbit::default_for(&cat.objects)?.inc_deg;
        out.push(Cloud {
            file,
            objects,
            inc_deg,
        });
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: stored_pairs paper|phasing OUT.csv [PAIRS [SEED]]";
    let kind = args.next().ok_or(usage)?;
    let phasing = match kind.as_str() {
        "paper" => false,
        "phasing" => true,
        _ => return Err(usage.into()),
    };
    let out = args.next().ok_or(usage)?;
    let pairs: usize = args
        .next()
        .map_or(Ok(if phasing { 2_000 } else { 20_000 }), |s| s.parse())?;
    let default_seed = if phasing { 0x9a5e_2022 } else { 0x5eed_2022 };
    let mut seed: u64 = args.next().map_or(Ok(default_seed), |s| s.parse())?;
    let clouds = clouds(if phasing { 400_000.0 } else { 250_000.0 })?;
    let (paper, phasing_model) = (PaperModel::default(), PhasingModel::default());
    let leg = |chaser: &dyn Track, target: &dyn Track, ready_s: f64| -> Result<Leg, LegError> {
        if phasing {
            phasing_model.leg(chaser, target, ready_s)
        } else {
            paper.leg_full_scan(chaser, target, ready_s)
        }
    };
    let mut next = move || {
        // xorshift64: a fixed, dependency-free sequence.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut w = std::io::BufWriter::new(std::fs::File::create(&out)?);
    write_header(&mut w, phasing)?;
    for _ in 0..pairs {
        let cloud = &clouds[(next() % 2) as usize];
        let n = cloud.objects.len() as u64;
        let j = (next() % n) as usize;
        let ready_s = (next() % 200_000_000) as f64 / 1_000.0;
        let target = &cloud.objects[j].1;
        let (from, leg) = if next() % 10 == 0 {
            let alt = 600.0 + (next() % 300) as f64;
            let raan = (next() % 36_000) as f64 / 100.0;
            let u = (next() % 36_000) as f64 / 100.0;
            let spec = format!("parking:{alt:.1}:{:.2}:{raan:.2}:{u:.2}", cloud.inc_deg);
            let p = ParkingOrbit::parse(&spec)?;
            let leg = if phasing {
                leg(&DriftingOrbit(p), target, ready_s)
            } else {
                leg(&p, target, ready_s)
            };
            (spec, leg)
        } else {
            let mut i = (next() % n) as usize;
            if i == j {
                i = (i + 1) % cloud.objects.len();
            }
            let (norad, chaser) = &cloud.objects[i];
            (norad.to_string(), leg(chaser, target, ready_s))
        };
        let leg = leg?;
        let head = format!("{},{from},{ready_s:.3},{}", cloud.file, cloud.objects[j].0);
        write_leg(&mut w, phasing, &head, &leg)?;
    }
    w.flush()?;
    Ok(())
}

/// The file's column names: a `phasing` row also has the departure and revolutions.
fn write_header(w: &mut impl Write, phasing: bool) -> std::io::Result<()> {
    if phasing {
        writeln!(
            w,
            "catalog,from,ready_s,target_norad,depart_s,tau_s,revs,dv_km_s"
        )
    } else {
        writeln!(w, "catalog,from,ready_s,target_norad,tau_s,dv_km_s")
    }
}

/// One pair's row: `head` (catalogue, origin, ready time, target), then its leg.
fn write_leg(w: &mut impl Write, phasing: bool, head: &str, leg: &Leg) -> std::io::Result<()> {
    if phasing {
        writeln!(
            w,
            "{head},{:.6},{:.6},{},{:.9}",
            leg.depart_s, leg.tof_s, leg.revs, leg.dv_km_s
        )
    } else {
        writeln!(w, "{head},{:.17e},{:.17e}", leg.tof_s, leg.dv_km_s)
    }
}
