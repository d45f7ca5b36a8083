//! The synthetic Iridium 33 cloud against the real Iridium 33 debris catalogs of
//! testdata/data at their epochs: inclination, mean altitude, eccentricity and RAAN spread,
//! each with its Kolmogorov–Smirnov distance. The bounds below are the honest state of the
//! model (see docs/synthetic-data.md for why the widths differ), and the table committed in
//! the docs must be the one this test computes.

use kessler_orbits::{Catalog, LoadOptions};
use kessler_synth::compare::{CatalogComparison, Quantity, compare_at_epoch_of, markdown_table};
use kessler_synth::stats::wrap_signed_deg;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/data/");
const DOC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/synthetic-data.md");

pub const FILES: [&str; 5] = [
    "iridium-33-debris-2017-03-06.tle",
    "iridium-33-debris-2021-01-30.tle",
    "iridium-33-debris-2021-10-02.tle",
    "iridium-33-debris-2025-02-15.tle",
    "iridium-33-debris-2026-02-10.tle",
];

fn comparisons() -> Vec<(String, CatalogComparison)> {
    let event = kessler_synth::builtin_event(kessler_synth::DEFAULT_EVENT).unwrap();
    let options = kessler_synth::default_options();
    FILES
        .iter()
        .map(|f| {
            let path = format!("{DATA}{f}");
            let real = Catalog::load(
                std::path::Path::new(&path),
                LoadOptions {
                    skip_bad: true,
                    ..Default::default()
                },
            )
            .unwrap_or_else(|e| {
                panic!("{e} (the real files live in testdata/data of the repository)")
            });
            let (epoch, _, c) = compare_at_epoch_of(&real, &event, &options).unwrap();
            (epoch.format("%Y-%m-%d").to_string(), c)
        })
        .collect()
}

fn row(c: &CatalogComparison, q: Quantity) -> &kessler_synth::compare::QuantityComparison {
    c.rows.iter().find(|r| r.quantity == q).unwrap()
}

#[test]
fn synthetic_cloud_against_real_iridium_33_debris() {
    let all = comparisons();
    for (epoch, c) in &all {
        let inc = row(c, Quantity::InclinationDeg);
        let alt = row(c, Quantity::MeanAltitudeKm);
        let ecc = row(c, Quantity::Eccentricity);
        let raan = row(c, Quantity::RaanDeviationDeg);
        // Where the model agrees: the plane and the spread of the planes.
        assert!(
            (inc.synthetic.median - inc.real.median).abs() < 0.1,
            "{epoch}: {inc:?}"
        );
        assert!(
            raan.ks.distance < 0.2,
            "{epoch}: RAAN spread KS {}",
            raan.ks.distance
        );
        let centre = wrap_signed_deg(
            c.synthetic_raan_circular_mean_deg.unwrap() - c.real_raan_circular_mean_deg.unwrap(),
        );
        assert!(
            centre.abs() < 60.0,
            "{epoch}: mean planes {centre} deg apart"
        );
        let ratio = c.synthetic_objects as f64 / c.real_objects as f64;
        assert!((0.5..2.5).contains(&ratio), "{epoch}: {ratio}");
        // Where it does not (documented): the SBM spreads too wide and the static atmosphere
        // decays too slowly. These bounds keep the gap from silently growing.
        assert!(
            inc.ks.distance < 0.6,
            "{epoch}: inclination KS {}",
            inc.ks.distance
        );
        assert!(inc.synthetic.p90 - inc.synthetic.p10 > inc.real.p90 - inc.real.p10);
        assert!(
            alt.ks.distance < 0.65,
            "{epoch}: altitude KS {}",
            alt.ks.distance
        );
        assert!(
            (alt.synthetic.median - alt.real.median).abs() < 100.0,
            "{epoch}: {alt:?}"
        );
        assert!(
            ecc.ks.distance < 0.6,
            "{epoch}: eccentricity KS {}",
            ecc.ks.distance
        );
    }
    let table = markdown_table(&all);
    let doc = std::fs::read_to_string(DOC).unwrap();
    assert!(
        doc.contains(&table),
        "docs/synthetic-data.md is out of date; its table should be:\n{table}"
    );
}
