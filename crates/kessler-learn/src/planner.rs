//! The trained policy as a planner (`ppo`), and the policy file it is read from.
//!
//! A policy file is JSON: the network shapes, how it was trained, and every weight as a plain
//! number (`weight[input][output]`, y = x·W + b, tanh between layers), so it can be read
//! without kessler (NumPy: `np.tanh(x @ W + b)`).

use std::path::Path;
use std::time::Instant;

use burn::tensor::{Device, Tensor, TensorData};
use kessler_planners::scenario::ModelSpec;
use kessler_planners::{Plan, PlanError, PlanStats, Planner, Stop};
use kessler_transfers::{LegOracle, Origin};
use serde::{Deserialize, Serialize};

use crate::env::{action_mask, observe};
use crate::policy::{
    ActorCritic, DenseLayer, Mlp, PolicyConfig, argmax_masked, sample_masked, to_f32_vec,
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

/// The saved policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    pub format: String,
    pub version: u32,
    pub policy: PolicyConfig,
    pub training: TrainingInfo,
    pub actor: Vec<DenseLayer>,
    pub critic: Vec<DenseLayer>,
}

#[derive(Debug, thiserror::Error)]
pub enum PolicyFileError {
    #[error("{path}: {message}")]
    Read { path: String, message: String },
}

impl PolicyFile {
    pub fn new(model: &ActorCritic, policy: PolicyConfig, training: TrainingInfo) -> Self {
        Self {
            format: POLICY_FORMAT.into(),
            version: POLICY_VERSION,
            policy,
            training,
            actor: model.actor.to_dense(),
            critic: model.critic.to_dense(),
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses and checks a policy file's text (`path` names it in errors).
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
        let expected = crate::env::obs_dim(file.policy.n_actions);
        if file.policy.obs_dim != expected {
            return Err(err(format!(
                "obs_dim {} does not match {} objects (expected {expected})",
                file.policy.obs_dim, file.policy.n_actions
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

    /// The networks on `device`.
    pub fn build(&self, device: &Device) -> Result<ActorCritic, String> {
        let p = &self.policy;
        Ok(ActorCritic {
            actor: Mlp::from_dense(&self.actor, p.obs_dim, p.n_actions, device)
                .map_err(|e| format!("actor: {e}"))?,
            critic: Mlp::from_dense(&self.critic, p.obs_dim, 1, device)
                .map_err(|e| format!("critic: {e}"))?,
        })
    }
}

/// Plans by following the policy: at each stop, the most probable unmasked object
/// (`stochastic`: a draw from the masked distribution, seeded).
pub struct PpoPlanner {
    model: ActorCritic,
    device: Device,
    n_objects: usize,
    pub stochastic: bool,
}

impl PpoPlanner {
    pub fn new(file: &PolicyFile) -> Result<Self, PlanError> {
        let device = Device::flex();
        let model = file.build(&device).map_err(|message| PlanError::Other {
            planner: "ppo".into(),
            message,
        })?;
        Ok(Self {
            model,
            device,
            n_objects: file.policy.n_actions,
            stochastic: false,
        })
    }

    fn check(&self, oracle: &LegOracle) -> Result<(), PlanError> {
        if oracle.len() != self.n_objects {
            return Err(PlanError::Other {
                planner: self.name(),
                message: format!(
                    "the policy was trained for scenarios of {} objects; this one has {}",
                    self.n_objects,
                    oracle.len()
                ),
            });
        }
        Ok(())
    }

    /// The policy's choice at (`origin`, `ready_s`, `visited`); `None` when nothing is valid.
    fn choose(
        &self,
        oracle: &LegOracle,
        origin: Origin,
        ready_s: f64,
        visited: &[bool],
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Result<Option<usize>, PlanError> {
        let obs = observe(oracle, origin, ready_s, visited).map_err(|e| PlanError::Other {
            planner: self.name(),
            message: e.to_string(),
        })?;
        let mask = action_mask(oracle, origin, ready_s, visited);
        let d = obs.len();
        let x = Tensor::<2>::from_data(TensorData::new(obs, [1, d]), &self.device);
        let logits = to_f32_vec(self.model.logits(x));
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
        let started = Instant::now();
        let cached = oracle.cached_legs();
        let mut rng = kessler_planners::rng::rng(seed, 0x0BB0);
        let n = oracle.len();
        let service = oracle.model().service_time_s();
        let mut visited = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let (mut origin, mut ready) = (Origin::Parking, 0.0);
        let mut queries = 0u64;
        while order.len() < n {
            let Some(j) = self.choose(oracle, origin, ready, &visited, &mut rng)? else {
                return Err(PlanError::Infeasible {
                    planner: self.name(),
                    reason: format!("no feasible leg after {} of {n} objects", order.len()),
                });
            };
            queries += 1;
            let leg = oracle
                .leg(origin, j, ready)?
                .map_err(|e| PlanError::Infeasible {
                    planner: self.name(),
                    reason: e.to_string(),
                })?;
            visited[j] = true;
            order.push(j);
            origin = Origin::Object(j);
            ready = leg.arrive_s + service;
        }
        let stats = PlanStats {
            leg_queries: queries,
            new_legs: oracle.cached_legs().saturating_sub(cached) as u64,
            tours_evaluated: 1,
            elapsed_s: started.elapsed().as_secs_f64(),
            stopped_by: None,
        };
        Plan::from_order(self.name(), oracle, order, stats)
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
        self.choose(oracle, stop.origin, stop.ready_s, &visited, &mut rng)
    }
}
