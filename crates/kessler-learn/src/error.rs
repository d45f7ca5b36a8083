//! The errors of the environment ([`EnvError`]) and of training ([`TrainError`]). They sit
//! below every other module so that the observation layouts, the environment, behaviour
//! cloning and the trainer can all return them without depending on one another.

use kessler_planners::scenario::ScenarioError;

#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("action {action} is masked (visited or infeasible)")]
    MaskedAction { action: usize },
    #[error("action {action} out of range: the scenario has {n} objects")]
    BadAction { action: usize, n: usize },
    #[error("the episode is over: call reset")]
    Done,
    #[error("cannot build the episode: {0}")]
    Scenario(#[from] ScenarioError),
    #[error("cannot sample an episode: {0}")]
    Sample(String),
    #[error("state unavailable: {0}")]
    State(String),
    #[error(
        "this scenario's objective is {0}: the tour environment visits every object in least \
         time (objective min-time); a campaign (SPEC §10) is planned by the campaign planners"
    )]
    Objective(kessler_planners::Objective),
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("bad training configuration: {0}")]
    Config(String),
    #[error("environment {env}: {source}")]
    Env {
        env: usize,
        #[source]
        source: EnvError,
    },
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("the policy produced a non-finite {0}: training diverged")]
    NonFinite(&'static str),
    #[error(transparent)]
    Io(#[from] kessler_io::IoError),
    /// The output directory already holds a run and resuming was not asked for.
    #[error(
        "{dir} already holds a training run: resume it (--resume) or choose another output directory"
    )]
    Exists { dir: String },
    /// Resuming is impossible: the stored run differs, or its files do not read back.
    #[error("--resume: {0}")]
    Resume(String),
}
