//! The trained policy as a planner (`ppo`), and the policy file it is read from.
//!
//! A policy file is JSON: the network shapes, how it was trained, and every weight as a plain
//! number (`weight[input][output]`, y = x·W + b, tanh between layers), so it can be read
//! without kessler (NumPy: `np.tanh(x @ W + b)`).

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use kessler_planners::scenario::ModelSpec;
use kessler_planners::{Plan, PlanContext, PlanError, Planner, Stop};
use kessler_transfers::LegOracle;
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
