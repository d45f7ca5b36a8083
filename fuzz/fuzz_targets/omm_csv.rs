//! Any bytes, read as a catalogue of this format: an error or a catalogue whose every object
//! propagates to its epoch without a panic or a non-finite state.
#![no_main]

use kessler_orbits::{Catalog, LoadOptions, catalog::CatalogFormat};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions {
        skip_bad: data.first().is_some_and(|b| b & 1 == 1),
        format: Some(CatalogFormat::OmmCsv),
    };
    if let Ok(catalog) = Catalog::from_bytes(data, "fuzz", options) {
        for o in &catalog.objects {
            if let Ok(s) = o.ephemeris.state_at(&o.ephemeris.epoch()) {
                assert!(s.is_finite());
            }
        }
    }
});
