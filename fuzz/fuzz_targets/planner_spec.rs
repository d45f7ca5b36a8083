//! Any text, read as a planner specification (`NAME[key=value;…]`) and built by the registry:
//! an error or a planner, never a panic.
#![no_main]

use kessler_planners::registry::PlannerRegistry;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let registry = PlannerRegistry::builtin();
    let _ = registry.build_list(text);
});
