use kessler_io::IoError;
use kessler_planners::PlanError;
use kessler_planners::scenario::ScenarioError;

/// Why an evaluation, a report or a study stopped.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Io(#[from] IoError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error("cannot draw {path}: {message}")]
    Plot { path: String, message: String },
    #[error(transparent)]
    Train(#[from] kessler_learn::TrainError),
    #[error("{0}")]
    Invalid(String),
}

impl EvalError {
    pub(crate) fn plot(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::Plot {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

pub type Result<T, E = EvalError> = std::result::Result<T, E>;
