//! The policy file, and the architectures it can name.
//!
//! A policy file is JSON: its format and version, the policy's architecture (`arch`), how it
//! was trained, and the architecture's own fields with every weight as a plain number, so it
//! can be read without kessler. For `seed-mlp` (the only architecture of files written
//! before `arch` existed, which is what a file without it means) those fields are `policy`
//! (the shapes), `actor` and `critic`: lists of layers `{"weight": [[…]], "bias": […]}` with
//! `weight[input][output]`, y = x·W + b and tanh between layers (NumPy:
//! `h = np.tanh(x @ W + b)`, no tanh after the last layer).
//!
//! The list of architectures ([`architectures`], [`load_policy`]) is here, above every
//! architecture's module, because it is the one place that needs all of them: adding an
//! architecture is an entry in `ARCHITECTURES`.

use std::path::Path;

use burn::tensor::Device;
use kessler_planners::scenario::ModelSpec;
use serde::{Deserialize, Serialize};

use crate::pointer::{POINTER, PointerPolicy};
use crate::policy::{ActorCritic, Network, Policy, SEED_MLP};
use crate::ppo::PpoConfig;

/// Loads a network of one architecture from its policy-file fields.
type LoadFn = fn(&Network, &Device) -> Result<Box<dyn Policy>, String>;

/// One known architecture: its name and how to load a network of it.
struct ArchEntry {
    name: &'static str,
    load: LoadFn,
}

fn load_boxed<P: Policy + 'static>(
    network: &Network,
    device: &Device,
) -> Result<Box<dyn Policy>, String> {
    Ok(Box::new(P::load(network, device)?))
}

/// Every architecture this kessler reads.
const ARCHITECTURES: &[ArchEntry] = &[
    ArchEntry {
        name: POINTER,
        load: load_boxed::<PointerPolicy>,
    },
    ArchEntry {
        name: SEED_MLP,
        load: load_boxed::<ActorCritic>,
    },
];

/// The names of the known architectures.
pub fn architectures() -> Vec<&'static str> {
    ARCHITECTURES.iter().map(|a| a.name).collect()
}

/// A network of architecture `arch` from its policy-file fields; an unknown architecture is
/// an error naming it and the known ones.
pub fn load_policy(
    arch: &str,
    network: &Network,
    device: &Device,
) -> Result<Box<dyn Policy>, String> {
    let entry = ARCHITECTURES
        .iter()
        .find(|a| a.name == arch)
        .ok_or_else(|| unknown_arch(arch))?;
    (entry.load)(network, device)
}

/// The error for an architecture this kessler does not know.
pub fn unknown_arch(arch: &str) -> String {
    format!(
        "unknown policy architecture {arch:?} (this kessler knows: {})",
        architectures().join(", ")
    )
}

pub const POLICY_FORMAT: &str = "kessler-ppo-policy";

pub const POLICY_VERSION: u32 = 1;

/// How a policy was trained (recorded in its file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingInfo {
    pub steps: u64,
    pub updates: u64,
    pub episodes: u64,
    pub seed: u64,
    pub envs: usize,
    /// Catalogue file, or "built-in".
    pub catalog: String,
    pub split: String,
    pub objects_per_episode: usize,
    /// With mixed sizes, the most objects per episode (`objects_per_episode` the fewest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_objects_per_episode: Option<usize>,
    pub model: ModelSpec,
    pub disturbance_mean_s: f64,
    pub wall_time_s: f64,
    pub ppo: PpoConfig,
}

fn seed_mlp() -> String {
    SEED_MLP.into()
}

/// The saved policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyFile {
    pub format: String,
    pub version: u32,
    /// The policy's architecture ([`architectures`]); `seed-mlp` when absent.
    #[serde(default = "seed_mlp")]
    pub arch: String,
    pub training: TrainingInfo,
    /// The architecture's fields ([`Policy::save`]), at the top level of the file beside
    /// the others; the architecture rejects fields it does not know.
    #[serde(flatten)]
    pub network: Network,
}

#[derive(Debug, thiserror::Error)]
pub enum PolicyFileError {
    #[error("{path}: {message}")]
    Read { path: String, message: String },
}

impl PolicyFile {
    /// The file of `policy` (any architecture) trained as `training` says.
    pub fn new(policy: &dyn Policy, training: TrainingInfo) -> Self {
        Self {
            format: POLICY_FORMAT.into(),
            version: POLICY_VERSION,
            arch: policy.arch().into(),
            training,
            network: policy.save(),
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses and checks a policy file's text (`path` names it in errors): its format and
    /// version, a known architecture, and a network that builds.
    pub fn from_json(text: &str, path: &str) -> Result<Self, PolicyFileError> {
        let err = |message: String| PolicyFileError::Read {
            path: path.into(),
            message,
        };
        let file: PolicyFile = serde_json::from_str(text).map_err(|e| {
            err(format!(
                "not a kessler policy file (line {}, column {}): {e}",
                e.line(),
                e.column()
            ))
        })?;
        if file.format != POLICY_FORMAT {
            return Err(err(format!(
                "format is {:?}, expected {POLICY_FORMAT:?}",
                file.format
            )));
        }
        if file.version != POLICY_VERSION {
            return Err(err(format!(
                "version {} is not supported (this kessler reads version {POLICY_VERSION})",
                file.version
            )));
        }
        file.build(&Device::flex()).map_err(err)?;
        Ok(file)
    }

    pub fn load(path: &Path) -> Result<Self, PolicyFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| PolicyFileError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// The network on `device`, of whatever architecture the file names.
    pub fn build(&self, device: &Device) -> Result<Box<dyn Policy>, String> {
        load_policy(&self.arch, &self.network, device)
    }

    /// The network as architecture `P` (an error naming both if the file is of another one).
    pub fn build_as<P: Policy>(&self, device: &Device) -> Result<P, String> {
        if self.arch != P::arch_name() {
            return Err(if architectures().contains(&self.arch.as_str()) {
                format!(
                    "the file holds a {:?} policy, not {:?}",
                    self.arch,
                    P::arch_name()
                )
            } else {
                unknown_arch(&self.arch)
            });
        }
        P::load(&self.network, device)
    }
}
