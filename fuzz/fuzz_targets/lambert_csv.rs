//! Any bytes, read as a batch Lambert CSV: an error, or cases whose every number is finite.
#![no_main]

use kessler_transfers::lambert_csv::parse_cases;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(cases) = parse_cases(data, std::path::Path::new("fuzz.csv")) {
        for c in cases {
            assert!(c.mu_km3_s2.is_finite() && c.tof_s.is_finite());
            assert!(c.r1_km.is_finite() && c.r2_km.is_finite());
        }
    }
});
