//! Learning for kessler: the reinforcement-learning environment of SPEC §6 ([`env`](mod@env)), the
//! [`Policy`] trait and its architectures ([`policy`], burn on its pure-Rust CPU backend; the
//! seed's actor-critic MLP is `seed-mlp`), masked PPO with sb3-contrib `MaskablePPO`
//! semantics ([`ppo`]), the training loop with exact checkpoints ([`train`]), a training run
//! in a directory with its logs, checkpoint, resume and policy file ([`run`]), the policy file
//! and the architectures it can name ([`policy_file`]), the trained policy as a planner
//! ([`planner`]), and the learned leg-time guide that steers search (`ppo`'s fast mode and
//! `ppo-search`: [`guide`], [`guided`], [`guide_train`]).
//!
//! The modules are layered one way, each using only those before it: [`error`], `checkpoint`
//! (the checkpoint files' framing), [`features`], [`env`](mod@env), [`policy`], [`pointer`](mod@pointer), [`ppo`],
//! [`policy_file`], [`guide`] (the learned leg-time guide), [`guided`] (guided beam search and
//! `ppo-search`), [`guide_train`] (training a guide), [`imitation`], [`train`], [`run`],
//! [`planner`], [`registry`](mod@registry), [`campaign`], [`campaign_env`] (the campaign
//! environment, SPEC §10).

pub mod campaign;
pub mod campaign_env;
pub mod campaign_guided;
mod checkpoint;
pub mod env;
pub mod error;
pub mod features;
pub mod guide;
mod guide_checkpoint;
pub mod guide_train;
pub mod guided;
pub mod imitation;
pub mod planner;
pub mod pointer;
pub mod policy;
pub mod policy_file;
pub mod ppo;
pub mod registry;
pub mod run;
pub mod train;

pub use campaign_env::{CampaignEnv, CampaignSource, CampaignStep};
pub use env::{DebrisEnv, Disturbance, EnvSnapshot, EpisodeSource, Step, VecEnv};
pub use error::{EnvError, TrainError};
pub use features::{LEG_FEATURES_VERSION, Observation, obs_dim};
pub use imitation::{WarmProgress, WarmStart, WarmStartReport};
pub use planner::{Decode, PpoPlanner, shipped_policy, shipped_seed_policy};
pub use pointer::{POINTER, PointerConfig, PointerPolicy};
pub use policy::{
    ActorCritic, Architecture, Objects, Policy, PolicyConfig, PolicyInput, SEED_MLP, SeedMlpWeights,
};
pub use policy_file::{PolicyFile, PolicyFileError, TrainingInfo, architectures};
pub use ppo::PpoConfig;
pub use registry::{PpoOptions, registry};
pub use run::{Opened, TrainOutcome, TrainProgress, TrainRun, TrainSpec};
pub use train::{EpisodeRow, TrainConfig, Trainer, UpdateRow};
