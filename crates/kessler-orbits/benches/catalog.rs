//! Catalog loading and SGP4 throughput on the real files in testdata/data.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use kessler_orbits::{Catalog, LoadOptions};

fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/data")
        .join(name)
}

fn bench(c: &mut Criterion) {
    let full = std::fs::read(testdata("full-catalog-all-2020-05-24.tle")).unwrap();
    let mut g = c.benchmark_group("catalog");
    g.sample_size(20);
    g.bench_function("load full catalogue (19,084 objects, 3.0 MB)", |b| {
        b.iter(|| Catalog::from_bytes(black_box(&full), "full", LoadOptions::default()).unwrap())
    });
    g.finish();
    let iridium = Catalog::load(
        &testdata("iridium-33-debris-2021-10-02.tle"),
        LoadOptions::default(),
    )
    .unwrap();
    let eph = &iridium.objects[1].ephemeris;
    c.bench_function("sgp4 state (one LEO object)", |b| {
        let mut m = 0.0;
        b.iter(|| {
            m += 0.37;
            eph.state_at_minutes(black_box(m)).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
