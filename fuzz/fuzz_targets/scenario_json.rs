//! Any text, read as a scenario file: an error, or a scenario that writes back to JSON that
//! reads again.
#![no_main]

use kessler_planners::scenario::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = Scenario::from_json(text, "fuzz") {
        let again = Scenario::from_json(&s.to_json(), "fuzz again");
        assert!(again.is_ok(), "a scenario's own JSON must read back: {again:?}");
    }
});
