//! The trained policy as a planner (`ppo`), and the policy file it is read from.
//!
//! A policy file is JSON: its format and version, the policy's architecture (`arch`), how it
//! was trained, and the architecture's own fields with every weight as a plain number, so it
//! can be read without kessler. For `seed-mlp` (the only architecture of files written
//! before `arch` existed, which is what a file without it means) those fields are `policy`
//! (the shapes), `actor` and `critic`: lists of layers `{"weight": [[…]], "bias": […]}` with
//! `weight[input][output]`, y = x·W + b and tanh between layers (NumPy:
//! `h = np.tanh(x @ W + b)`, no tanh after the last layer).

use std::path::Path;

use burn::tensor::Device;
use kessler_planners::scenario::ModelSpec;
use kessler_planners::{Plan, PlanContext, PlanError, Planner, Stop};
use kessler_transfers::LegOracle;
use serde::{Deserialize, Serialize};

use crate::env::{action_mask, observe};
use crate::policy::{
    Network, Policy, PolicyInput, SEED_MLP, argmax_masked, load_policy, sample_masked, to_f32_vec,
    unknown_arch,
};
use crate::ppo::PpoConfig;

pub const POLICY_FORMAT: &str = "kessler-ppo-policy";

/// The policy shipped with kessler (trained with the seed's budget on the train split of the
/// real Iridium 33 file, paper model; docs/ppo.md says how).
const SHIPPED_POLICY: &str = include_str!("../policies/ppo-paper-iridium33.json");

/// The shipped policy, parsed and checked.
pub fn shipped_policy() -> Result<PolicyFile, PolicyFileError> {
    PolicyFile::from_json(SHIPPED_POLICY, "the shipped policy")
}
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
    /// The policy's architecture ([`crate::policy::architectures`]); `seed-mlp` when absent.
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

    /// The network as architecture `P` (an error if the file is of another one).
    pub fn build_as<P: Policy>(&self, device: &Device) -> Result<P, String> {
        let policy = P::load(&self.network, device)?;
        if policy.arch() != self.arch {
            return Err(
                if crate::policy::architectures().contains(&self.arch.as_str()) {
                    format!(
                        "the file holds a {:?} policy, not {:?}",
                        self.arch,
                        policy.arch()
                    )
                } else {
                    unknown_arch(&self.arch)
                },
            );
        }
        Ok(policy)
    }
}

/// Plans by following the policy (of any architecture): at each stop, the most probable
/// unmasked object (`stochastic`: a draw from the masked distribution, seeded).
pub struct PpoPlanner {
    policy: Box<dyn Policy>,
    device: Device,
    pub stochastic: bool,
}

impl PpoPlanner {
    pub fn new(file: &PolicyFile) -> Result<Self, PlanError> {
        let device = Device::flex();
        let policy = file.build(&device).map_err(|message| PlanError::Other {
            planner: "ppo".into(),
            message,
        })?;
        Ok(Self::from_policy(policy, device))
    }

    /// A planner for a policy already built on `device`.
    pub fn from_policy(policy: Box<dyn Policy>, device: Device) -> Self {
        Self {
            policy,
            device,
            stochastic: false,
        }
    }

    fn check(&self, oracle: &LegOracle) -> Result<(), PlanError> {
        if !self.policy.objects().admits(oracle.len()) {
            return Err(PlanError::Other {
                planner: self.name(),
                message: format!(
                    "the policy was trained for scenarios of {} objects; this one has {}",
                    self.policy.objects(),
                    oracle.len()
                ),
            });
        }
        let (wants, given) = (
            self.policy.obs_dim(oracle.len()),
            crate::env::obs_dim(oracle.len()),
        );
        if wants != given {
            return Err(PlanError::Other {
                planner: self.name(),
                message: format!(
                    "the policy reads observations of {wants} values; the environment gives {given}"
                ),
            });
        }
        Ok(())
    }

    /// The policy's choice at `stop` with `visited` objects done; `None` when nothing is
    /// valid. Valid: not visited, a feasible leg under the model (its action mask) and, with a
    /// finite Δv budget, within what is left of it.
    fn choose(
        &self,
        ctx: &PlanContext<'_>,
        stop: &Stop,
        visited: &[bool],
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Option<usize>, PlanError> {
        let oracle = ctx.oracle;
        let obs =
            observe(oracle, stop.origin, stop.ready_s, visited).map_err(|e| PlanError::Other {
                planner: self.name(),
                message: e.to_string(),
            })?;
        let mut mask = action_mask(oracle, stop.origin, stop.ready_s, visited);
        if ctx.has_budget() {
            for (j, valid) in mask.iter_mut().enumerate() {
                if *valid {
                    *valid = ctx.step(stop, j)?.is_some();
                }
            }
        }
        let input = PolicyInput::new(obs, &mask, 1, &self.device);
        let logits = to_f32_vec(self.policy.logits(&input));
        Ok(if self.stochastic {
            sample_masked(&logits, &mask, rng)
        } else {
            argmax_masked(&logits, &mask)
        })
    }
}

impl Planner for PpoPlanner {
    fn name(&self) -> String {
        if self.stochastic {
            "ppo-sampled".into()
        } else {
            "ppo".into()
        }
    }

    fn plan(&self, oracle: &LegOracle, seed: u64) -> Result<Plan, PlanError> {
        self.check(oracle)?;
        let ctx = PlanContext::new(oracle, None);
        let mut rng = kessler_planners::rng::rng(seed, 0x0BB0);
        let n = oracle.len();
        let mut visited = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut stop = Stop::START;
        ctx.count_tour();
        while order.len() < n {
            let infeasible = || {
                ctx.infeasible(
                    &self.name(),
                    format!("no feasible leg after {} of {n} objects", order.len()),
                )
            };
            let Some(j) = self.choose(&ctx, &stop, &visited, &mut rng)? else {
                return Err(infeasible());
            };
            let Some((next, _)) = ctx.step(&stop, j)? else {
                return Err(infeasible());
            };
            visited[j] = true;
            order.push(j);
            stop = next;
        }
        ctx.finish(self.name(), order, None, None)
    }

    fn replans_online(&self) -> bool {
        true
    }

    fn next_from(
        &self,
        oracle: &LegOracle,
        done: &[usize],
        stop: &Stop,
        seed: u64,
    ) -> Result<Option<usize>, PlanError> {
        self.check(oracle)?;
        let mut visited = vec![false; oracle.len()];
        for &j in done {
            if let Some(v) = visited.get_mut(j) {
                *v = true;
            }
        }
        let mut rng = kessler_planners::rng::rng(seed, 0x0BB1 + done.len() as u64);
        self.choose(&PlanContext::new(oracle, None), stop, &visited, &mut rng)
    }
}
