//! A folder of mission files (what `fleet solve` and `fleet refly` write) as the missions
//! `kessler view` draws and `kessler export` writes: its problem (`problem.json`, GTOC9 when
//! it has none) and each mission file's events, in file-name order.

use std::path::Path;

use kessler_planners::Problem;
use kessler_trajectory::trajectory::MissionEvent as PathEvent;

use crate::check::mission_files;
use crate::files::{DSM_ID, MissionEvent, read_mission_file};
use crate::solve::{SolveError, recorded_source};

const DAY_S: f64 = 86_400.0;

/// A folder's problem and missions.
#[derive(Debug)]
pub struct FleetFolder {
    pub problem: Problem,
    /// Each mission's events, seconds after the problem's t0.
    pub missions: Vec<Vec<PathEvent>>,
    /// The mission files, by name.
    pub files: Vec<String>,
}

/// Reads `dir`: its recorded problem and every `mission-*.txt`.
pub fn read_fleet_folder(dir: &Path) -> Result<FleetFolder, SolveError> {
    let fleet = recorded_source(dir)?
        .load()
        .map_err(|e| SolveError::Io(format!("{}: its problem: {e}", dir.display())))?;
    let t0_day = fleet.rules.window_start_day;
    let ids: Vec<u32> = fleet.targets.iter().map(|t| t.id).collect();
    let problem = Problem::fleet(fleet)
        .map_err(|e| SolveError::Io(format!("{}: its problem: {e}", dir.display())))?;
    let paths = mission_files(dir)?;
    if paths.is_empty() {
        return Err(SolveError::Io(format!(
            "{}: no mission files (mission-*.txt): not a fleet folder",
            dir.display()
        )));
    }
    let mut missions = Vec::with_capacity(paths.len());
    let mut files = Vec::with_capacity(paths.len());
    for path in &paths {
        let name = path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let events = read_mission_file(path)?;
        missions.push(path_events(
            &events,
            &ids,
            t0_day,
            &path.display().to_string(),
        )?);
        files.push(name);
    }
    Ok(FleetFolder {
        problem,
        missions,
        files,
    })
}

/// A mission file's events as a trajectory's: targets by their index in `ids`, epochs in
/// seconds after `t0_day`.
pub fn path_events(
    events: &[MissionEvent],
    ids: &[u32],
    t0_day: f64,
    file: &str,
) -> Result<Vec<PathEvent>, SolveError> {
    events
        .iter()
        .map(|e| {
            let object = if e.id == DSM_ID {
                None
            } else {
                let i = u32::try_from(e.id)
                    .ok()
                    .and_then(|id| ids.iter().position(|&t| t == id))
                    .ok_or_else(|| {
                        SolveError::Io(format!(
                            "{file}, line {}: id {} is not a target of the folder's problem",
                            e.line, e.id
                        ))
                    })?;
                Some(i)
            };
            Ok(PathEvent {
                t_s: (e.epoch_day - t0_day) * DAY_S,
                state: e.state,
                dv_km_s: e.dv_km_s,
                object,
            })
        })
        .collect()
}
