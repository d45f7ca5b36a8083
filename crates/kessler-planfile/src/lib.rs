//! Plan files for kessler: a plan as JSON and back.
//!
//! - [`json`]: plans and legs as `plan --json`, `score --json` and `leg --json` print them and
//!   Python returns them — one shape for tours, campaigns and fleets, defined once.
//! - [`file`]: a `plan --json` file read back, each plan re-flown on its scenario
//!   (`kessler view`, `kessler export`).

pub mod file;
pub mod json;

pub use json::{
    LegFrom, LegJson, MissionJson, PlanFrame, PlanJson, StopId, Timing, legs_json, legs_json_of,
    stop_ids,
};
