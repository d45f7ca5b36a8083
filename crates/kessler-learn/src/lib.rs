//! Learning for kessler: the reinforcement-learning environment of SPEC §6 ([`env`](mod@env)), the
//! [`Policy`] trait and its architectures ([`policy`], burn on its pure-Rust CPU backend; the
//! seed's actor-critic MLP is `seed-mlp`), masked PPO with sb3-contrib `MaskablePPO`
//! semantics ([`ppo`]), the training loop with exact checkpoints ([`train`]), a training run
//! in a directory with its logs, checkpoint, resume and policy file ([`run`]), and the trained
//! policy as a planner ([`planner`]).

pub mod campaign;
pub mod env;
pub mod features;
pub mod imitation;
pub mod planner;
pub mod pointer;
pub mod policy;
pub mod ppo;
pub mod registry;
pub mod run;
pub mod train;

pub use env::{
    DebrisEnv, Disturbance, EnvError, EnvSnapshot, EpisodeSource, Step, VecEnv, obs_dim,
};
pub use features::{LEG_FEATURES_VERSION, Observation};
pub use imitation::{WarmProgress, WarmStart, WarmStartReport};
pub use planner::{
    Decode, PolicyFile, PolicyFileError, PpoPlanner, TrainingInfo, shipped_policy,
    shipped_seed_policy,
};
pub use pointer::{POINTER, PointerConfig, PointerPolicy};
pub use policy::{
    ActorCritic, Architecture, Objects, Policy, PolicyConfig, PolicyInput, SEED_MLP,
    SeedMlpWeights, architectures,
};
pub use ppo::PpoConfig;
pub use registry::{PpoOptions, registry};
pub use run::{Opened, TrainOutcome, TrainProgress, TrainRun, TrainSpec};
pub use train::{EpisodeRow, TrainConfig, TrainError, Trainer, UpdateRow};
