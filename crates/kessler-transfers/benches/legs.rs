//! One `paper` leg end to end (SGP4 included), cold and warm, and one `min-time` leg.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::track::{Sgp4Track, TabulatedTrack};
use kessler_transfers::{LegOracle, MinTimeModel, Origin, PaperModel, TransferModel, fly};

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
    let cat = Catalog::load(&path, LoadOptions::default()).unwrap();
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let a = Sgp4Track::new(cat.objects[3].ephemeris.clone(), &t0).unwrap();
    let b = Sgp4Track::new(cat.objects[40].ephemeris.clone(), &t0).unwrap();
    let paper = PaperModel::default();

    let mut g = c.benchmark_group("paper leg");
    // Every state from SGP4 (about 410 target states and 410 Lambert solves per leg).
    g.bench_function("direct SGP4", |bench| {
        let mut ready = 0.0;
        bench.iter(|| {
            ready += 61.7;
            paper.leg(&a, &b, black_box(ready % 40_000.0)).unwrap()
        })
    });
    // The oracle's tracks: SGP4 on a 60 s grid (built once per hour of scenario time), then
    // interpolation. The tables are warm after the first pass over the ready times.
    let ta = TabulatedTrack::new(a.clone());
    let tb = TabulatedTrack::new(b.clone());
    g.bench_function("tabulated SGP4", |bench| {
        let mut ready = 0.0;
        bench.iter(|| {
            ready += 61.7;
            paper.leg(&ta, &tb, black_box(ready % 40_000.0)).unwrap()
        })
    });
    // The same over many pairs: how much the plane-change bound prunes depends on the pair
    // (the pair above is nearly coplanar, the worst case).
    let tracks: Vec<TabulatedTrack> = cat.objects[100..120]
        .iter()
        .map(|o| TabulatedTrack::new(Sgp4Track::new(o.ephemeris.clone(), &t0).unwrap()))
        .collect();
    // Pair k of the 380 (every ordered pair of the 20 objects) and its ready time.
    let pair = |k: usize| {
        let (i, j) = (k % 20, (k / 20 + k) % 20);
        let j = if i == j { (j + 1) % 20 } else { j };
        (&tracks[i], &tracks[j], (k % 37) as f64 * 997.0)
    };
    g.bench_function("tabulated SGP4, 380 pairs", |bench| {
        let mut k = 0usize;
        bench.iter(|| {
            k += 1;
            let (a, b, ready) = pair(k);
            paper.leg(a, b, black_box(ready)).unwrap()
        })
    });
    // The exhaustive scan the model used before its search (kept as the test oracle), on the
    // same pairs: the ratio of the two is the search's speed-up.
    g.bench_function("tabulated SGP4, 380 pairs, full scan (before)", |bench| {
        let mut k = 0usize;
        bench.iter(|| {
            k += 1;
            let (a, b, ready) = pair(k);
            paper.leg_full_scan(a, b, black_box(ready)).unwrap()
        })
    });
    g.finish();

    // A whole 10-object tour through a fresh oracle (tables built from cold each time).
    let objects: Vec<_> = cat.objects[100..110].iter().collect();
    let parking = ParkingOrbit::default_for(objects.iter().copied()).unwrap();
    let order: Vec<usize> = (0..10).collect();
    let mut g = c.benchmark_group("paper tour");
    g.sample_size(20);
    g.bench_function("10 legs, cold oracle", |bench| {
        bench.iter(|| {
            let oracle =
                LegOracle::new(t0, parking, &objects, Arc::new(PaperModel::default())).unwrap();
            fly(&oracle, black_box(&order)).unwrap().ttr_s
        })
    });
    g.finish();

    let mut g = c.benchmark_group("min-time leg");
    g.sample_size(10);
    let capped = MinTimeModel::default();
    g.bench_function("cap 5 km/s, max 2 revs", |bench| {
        let mut ready = 0.0;
        bench.iter(|| {
            ready += 611.7;
            let _ = capped.leg(&ta, &tb, black_box(ready % 40_000.0));
        })
    });
    g.finish();
    let _ = Origin::Parking;
}

criterion_group!(benches, bench);
criterion_main!(benches);
