//! Helpers shared by the transfer tests.
#![allow(dead_code)]

pub mod pairs;

use std::path::PathBuf;
use std::sync::OnceLock;

use kessler_orbits::{Catalog, LoadOptions};

/// The real Iridium 33 debris file of 2021-10-02 (testdata/), loaded once.
pub fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../testdata/data/iridium-33-debris-2021-10-02.tle");
        Catalog::load(&p, LoadOptions::default()).unwrap()
    })
}
