//! Fleets for kessler: the files, checks and reports of a campaign of many spacecraft (GTOC9's
//! "Kessler Run"), above the problem model and its fleet planners (`kessler-planners`).
//!
//! - [`files`]: mission files in GTOC9's submission format, read and written.
//! - [`folder`]: a folder of mission files as the missions `view` and `export` draw.
//! - [`check`]: every event of a mission file re-flown under every rule; a campaign's J.
//! - [`report`]: `report.md`, the Gantt chart and the chains over the nodal drift.
//! - [`published`]: a published campaign (MTS-DP's result741) read as plans.
//! - [`solve`]: `fleet solve`'s folder — planned, flown, resumed, re-planned — and `refly`.

pub mod check;
pub mod files;
pub mod folder;
pub mod published;
pub mod report;
pub mod solve;

pub use check::{CampaignReport, MissionReport, Violation, check_campaign, check_dir, report_text};
pub use files::{MissionEvent, MissionFileError, mission_text, parse_mission};
pub use report::write_fleet_report;
pub use solve::{SolveError, SolveSpec, recorded_source, refly, refuse_input_in_output, solve};
