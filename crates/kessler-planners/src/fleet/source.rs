//! Where a fleet problem comes from: GTOC9's built-in debris, a GTOC9-format debris file, or a
//! catalogue (TLE, 3LE, OMM) whose objects move by SGP4, with an optional subset. This is what
//! a `fleet solve` folder records in its `problem.json`, so that `fleet check` finds the same
//! problem again.

use std::path::Path;

use kessler_orbits::gtoc9::{Gtoc9Error, builtin_debris, load_debris};
use kessler_orbits::{Catalog, CatalogError, LoadOptions};
use serde::{Deserialize, Serialize};

use super::problem::FleetProblem;

/// A catalogue problem's window unless it says otherwise, days.
pub const DEFAULT_WINDOW_DAYS: f64 = 730.0;

/// Whether a catalogue problem's window may be `days` long: in (0, 36525], a century.
pub fn window_days_in_range(days: f64) -> bool {
    days.is_finite() && days > 0.0 && days <= 36_525.0
}

/// A fleet problem by source (the fields of `problem.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetSource {
    /// `gtoc9`, a GTOC9-format debris file, or a catalogue file.
    pub problem: String,
    /// Only these targets (ids).
    pub debris: Option<Vec<u32>>,
    /// Only the `first` targets of lowest id.
    #[serde(default)]
    pub first: Option<usize>,
    /// A catalogue problem's window, days from the day after its newest element set.
    #[serde(default)]
    pub window_days: Option<f64>,
}

/// Why a fleet problem could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error(transparent)]
    Debris(#[from] Gtoc9Error),
    #[error(transparent)]
    Catalog(#[from] CatalogError),
    #[error("--debris: no debris {id} in {problem}")]
    UnknownId { id: u32, problem: String },
    #[error("{problem}: no targets")]
    NoTargets { problem: String },
    #[error("--window-days: {} must be a number of days in (0, 36525]", kessler_orbits::display::shown(*.0))]
    Window(f64),
}

impl FleetSource {
    /// The whole problem `problem` (`gtoc9`, a debris file or a catalogue); `window_days` is
    /// kept for a catalogue only (GTOC9's window is its rules').
    pub fn new(problem: &str, window_days: f64) -> Self {
        Self {
            problem: problem.to_string(),
            debris: None,
            first: None,
            window_days: is_catalog(problem).then_some(window_days),
        }
    }

    /// GTOC9 whole.
    pub fn gtoc9() -> Self {
        Self {
            problem: "gtoc9".into(),
            debris: None,
            first: None,
            window_days: None,
        }
    }

    /// Whether the source is a catalogue (by its name; a `.txt` only with TLE lines).
    pub fn is_catalog(&self) -> bool {
        is_catalog(&self.problem)
    }

    /// The problem.
    pub fn load(&self) -> Result<FleetProblem, SourceError> {
        let mut problem = if self.problem == "gtoc9" {
            FleetProblem::gtoc9(&builtin_debris()?)
        } else if self.is_catalog() {
            let days = self.window_days.unwrap_or(DEFAULT_WINDOW_DAYS);
            if !window_days_in_range(days) {
                return Err(SourceError::Window(days));
            }
            let catalog = Catalog::load(Path::new(&self.problem), LoadOptions::default())?;
            FleetProblem::from_catalog(&self.problem, &catalog.objects, days)
        } else {
            let mut p = FleetProblem::gtoc9(&load_debris(Path::new(&self.problem))?);
            p.name = self.problem.clone();
            p
        };
        if let Some(ids) = &self.debris {
            if let Some(&id) = ids.iter().find(|id| problem.target_index(**id).is_none()) {
                return Err(SourceError::UnknownId {
                    id,
                    problem: self.problem.clone(),
                });
            }
            problem.targets.retain(|t| ids.contains(&t.id));
        }
        if let Some(n) = self.first {
            problem.targets.sort_by_key(|t| t.id);
            problem.targets.truncate(n);
        }
        if problem.targets.is_empty() {
            return Err(SourceError::NoTargets {
                problem: self.problem.clone(),
            });
        }
        Ok(problem)
    }
}

/// A catalogue by its name: TLE, 3LE or OMM (a GTOC9 debris file is none of these).
pub fn is_catalog(path: &str) -> bool {
    let lower = path.to_ascii_lowercase();
    [".tle", ".3le", ".json", ".csv"]
        .iter()
        .any(|e| lower.ends_with(e))
        || (lower.ends_with(".txt")
            && std::fs::read_to_string(path).is_ok_and(|t| t.lines().any(|l| l.starts_with("1 "))))
}
