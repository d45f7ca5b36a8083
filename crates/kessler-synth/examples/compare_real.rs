//! Compares the built-in synthetic Iridium 33 cloud with the real Iridium 33 debris files in
//! testdata/data at their epochs and prints the markdown table of docs/synthetic-data.md.
//!
//! cargo run --release -p kessler-synth --example compare_real [-- DATA_DIR]

use std::path::PathBuf;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_synth::compare::{compare_at_epoch_of, markdown_table};

const FILES: [&str; 5] = [
    "iridium-33-debris-2017-03-06.tle",
    "iridium-33-debris-2021-01-30.tle",
    "iridium-33-debris-2021-10-02.tle",
    "iridium-33-debris-2025-02-15.tle",
    "iridium-33-debris-2026-02-10.tle",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/data"))
        });
    let event = kessler_synth::builtin_event(kessler_synth::DEFAULT_EVENT)?;
    let options = kessler_synth::default_options();
    let mut rows = Vec::new();
    for f in FILES {
        let real = Catalog::load(
            &dir.join(f),
            LoadOptions {
                skip_bad: true,
                ..Default::default()
            },
        )?;
        let (epoch, cloud, c) = compare_at_epoch_of(&real, &event, &options)?;
        eprintln!("{f}: {:?}", cloud.parents.iter().find(|p| p.selected));
        eprintln!(
            "  RAAN circular mean syn {:?} real {:?}; R syn {:.3} real {:.3}",
            c.synthetic_raan_circular_mean_deg,
            c.real_raan_circular_mean_deg,
            c.synthetic_raan_resultant,
            c.real_raan_resultant
        );
        rows.push((epoch.format("%Y-%m-%d").to_string(), c));
    }
    print!("{}", markdown_table(&rows));
    Ok(())
}
