//! Writes the stored random real pairs that `tests/paper_search.rs` checks the `paper` model's
//! search against: for each pair, the leg of the exhaustive scan (`PaperModel::leg_full_scan`).
//!
//! `cargo run --release -p kessler-transfers --example paper_pairs -- OUT.csv [PAIRS [SEED]]`
//! (the stored file: 20,000 pairs, the default seed).
//!
//! Pairs are drawn (seeded, so the file is reproducible) within one catalogue at a time, from
//! the Iridium 33 and Cosmos 2251 debris files of 2021-10-02 in testdata/data; one pair in ten
//! starts from a random circular parking orbit near the cloud. Ready times are uniform in
//! [0, 200,000 s) after 2021-10-02T00:00:00Z.

use std::io::Write;
use std::path::PathBuf;

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::PaperModel;
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};

const FILES: [&str; 2] = [
    "iridium-33-debris-2021-10-02.tle",
    "cosmos-2251-debris-2021-10-02.tle",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: paper_pairs OUT.csv [PAIRS [SEED]]")?;
    let pairs: usize = args.next().map_or(Ok(20_000), |s| s.parse())?;
    let mut seed: u64 = args.next().map_or(Ok(0x5eed_2022), |s| s.parse())?;
    let t0 = parse_utc("2021-10-02T00:00:00Z")?;
    let mut clouds = Vec::new();
    for file in FILES {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../testdata/data")
            .join(file);
        let cat = Catalog::load(&path, LoadOptions::default())?;
        // Objects with a state over the whole span of ready times and legs.
        let objects: Vec<_> = cat
            .objects
            .iter()
            .filter_map(|o| {
                let track = Sgp4Track::new(o.ephemeris.clone(), &t0).ok()?;
                let ok = (0..=50).all(|k| track.state_at(k as f64 * 5_000.0).is_ok());
                ok.then(|| (o.norad, TabulatedTrack::new(track)))
            })
            .collect();
        let mean_inc = ParkingOrbit::default_for(&cat.objects)?.inc_deg;
        clouds.push((file, objects, mean_inc));
    }
    let model = PaperModel::default();
    let mut next = move || {
        // xorshift64: a fixed, dependency-free sequence.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut w = std::io::BufWriter::new(std::fs::File::create(&out)?);
    writeln!(w, "catalog,from,ready_s,target_norad,tau_s,dv_km_s")?;
    for _ in 0..pairs {
        let (file, objects, mean_inc) = &clouds[(next() % 2) as usize];
        let n = objects.len() as u64;
        let j = (next() % n) as usize;
        let ready_s = (next() % 200_000_000) as f64 / 1_000.0;
        let (from, leg) = if next() % 10 == 0 {
            let alt = 600.0 + (next() % 300) as f64;
            let raan = (next() % 36_000) as f64 / 100.0;
            let u = (next() % 36_000) as f64 / 100.0;
            let spec = format!("parking:{alt:.1}:{mean_inc:.2}:{raan:.2}:{u:.2}");
            let p = ParkingOrbit::parse(&spec)?;
            (spec, model.leg_full_scan(&p, &objects[j].1, ready_s))
        } else {
            let mut i = (next() % n) as usize;
            if i == j {
                i = (i + 1) % objects.len();
            }
            let from = objects[i].0.to_string();
            (
                from,
                model.leg_full_scan(&objects[i].1, &objects[j].1, ready_s),
            )
        };
        let leg = leg?;
        writeln!(
            w,
            "{file},{from},{ready_s:.3},{},{:.17e},{:.17e}",
            objects[j].0, leg.tof_s, leg.dv_km_s
        )?;
    }
    w.flush()?;
    Ok(())
}
