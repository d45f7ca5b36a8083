//! Masked PPO, with sb3-contrib `MaskablePPO` semantics, read top to bottom:
//! [`PpoConfig`] (every hyper-parameter, the seed's values as defaults), the [`Rollout`] buffer,
//! [`compute_gae`], [`normalise_advantages`], [`ppo_loss`] and [`clip_grad_norm`]. The trainer
//! ([`crate::train`]) strings them together; nothing here knows about orbits.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::policy::{Policy, PolicyInput, masked_log_probs};

/// PPO hyper-parameters (SPEC §6; sb3 names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Adam learning rate (constant).
    pub learning_rate: f64,
    /// Environment steps per environment per rollout.
    pub n_steps: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Passes over each rollout.
    pub n_epochs: usize,
    /// Discount factor γ.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Surrogate clip range ε.
    pub clip_range: f64,
    /// Value-loss weight.
    pub vf_coef: f64,
    /// Entropy-bonus weight.
    pub ent_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// Adam ε (SB3's 1e-5, not PyTorch's 1e-8).
    pub adam_eps: f64,
    /// Normalise advantages per minibatch.
    pub normalize_advantage: bool,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            learning_rate: 3e-4,
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: 0.5,
            adam_eps: 1e-5,
            normalize_advantage: true,
        }
    }
}

impl PpoConfig {
    /// Rejects values PPO cannot run with.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("learning_rate", self.learning_rate),
            ("clip_range", self.clip_range),
            ("max_grad_norm", self.max_grad_norm),
            ("adam_eps", self.adam_eps),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "{name} must be a positive number, got {}",
                    kessler_orbits::display::shown(v)
                ));
            }
        }
        // Adam's step is the learning rate: above 1 the first update throws the weights away.
        if self.learning_rate > 1.0 {
            return Err(format!(
                "learning_rate must be in (0, 1], got {}",
                kessler_orbits::display::shown(self.learning_rate)
            ));
        }
        for (name, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name} must be in [0, 1], got {v}"));
            }
        }
        for (name, v) in [("vf_coef", self.vf_coef), ("ent_coef", self.ent_coef)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be ≥ 0, got {v}"));
            }
        }
        for (name, v) in [
            ("n_steps", self.n_steps),
            ("batch_size", self.batch_size),
            ("n_epochs", self.n_epochs),
        ] {
            if v == 0 {
                return Err(format!("{name} must be at least 1"));
            }
        }
        Ok(())
    }
}

/// One rollout of `n_steps × n_envs` transitions, index `t * n_envs + k` (time-major, as SB3).
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    pub n_envs: usize,
    pub obs_dim: usize,
    pub n_actions: usize,
    pub obs: Vec<f32>,
    /// `true` = valid action.
    pub masks: Vec<bool>,
    pub actions: Vec<usize>,
    pub log_probs: Vec<f32>,
    pub values: Vec<f64>,
    pub rewards: Vec<f64>,
    /// The transition is the first of its episode (SB3's `episode_starts`).
    pub episode_starts: Vec<bool>,
}

impl Rollout {
    pub fn new(n_envs: usize, obs_dim: usize, n_actions: usize) -> Self {
        Self {
            n_envs,
            obs_dim,
            n_actions,
            ..Self::default()
        }
    }

    pub fn len(&self) -> usize {
        self.actions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// Generalised advantage estimation (Schulman et al. 2016) exactly as SB3's
/// `RolloutBuffer.compute_returns_and_advantage`: `last_values` are V(s) of the observations
/// after the rollout, `last_dones` whether those start a new episode. Returns (advantages,
/// returns = advantages + values).
pub fn compute_gae(
    rollout: &Rollout,
    last_values: &[f64],
    last_dones: &[bool],
    gamma: f64,
    lambda: f64,
) -> (Vec<f64>, Vec<f64>) {
    let k_envs = rollout.n_envs;
    let n = rollout.len() / k_envs.max(1);
    let mut adv = vec![0.0; rollout.len()];
    for k in 0..k_envs {
        let mut last_gae = 0.0;
        for t in (0..n).rev() {
            let i = t * k_envs + k;
            let (next_non_terminal, next_value) = if t == n - 1 {
                (f64::from(u8::from(!last_dones[k])), last_values[k])
            } else {
                let j = (t + 1) * k_envs + k;
                (
                    f64::from(u8::from(!rollout.episode_starts[j])),
                    rollout.values[j],
                )
            };
            let delta =
                rollout.rewards[i] + gamma * next_value * next_non_terminal - rollout.values[i];
            last_gae = delta + gamma * lambda * next_non_terminal * last_gae;
            adv[i] = last_gae;
        }
    }
    let returns = adv
        .iter()
        .zip(&rollout.values)
        .map(|(a, v)| a + v)
        .collect();
    (adv, returns)
}

/// (a − mean) / (std + 1e-8) with the sample standard deviation (PyTorch's `std()`), as SB3
/// does per minibatch; unchanged for a single element.
pub fn normalise_advantages(adv: &[f64]) -> Vec<f64> {
    if adv.len() < 2 {
        return adv.to_vec();
    }
    let n = adv.len() as f64;
    let mean = adv.iter().sum::<f64>() / n;
    let var = adv.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let std = var.sqrt();
    adv.iter().map(|a| (a - mean) / (std + 1e-8)).collect()
}

/// The tensors of one minibatch.
pub struct Minibatch {
    /// The observations and their masks.
    pub input: PolicyInput,
    /// `[batch, 1]`.
    pub actions: Tensor<2, Int>,
    pub old_log_probs: Tensor<1>,
    /// Already normalised if the config says so.
    pub advantages: Tensor<1>,
    pub returns: Tensor<1>,
}

impl Minibatch {
    /// Gathers `indices` of the rollout (advantages normalised here when asked).
    pub fn gather(
        rollout: &Rollout,
        advantages: &[f64],
        returns: &[f64],
        indices: &[usize],
        normalise: bool,
        device: &Device,
    ) -> Self {
        let b = indices.len();
        let (d, a) = (rollout.obs_dim, rollout.n_actions);
        let mut obs = Vec::with_capacity(b * d);
        let mut invalid = Vec::with_capacity(b * a);
        for &i in indices {
            obs.extend_from_slice(&rollout.obs[i * d..(i + 1) * d]);
            invalid.extend(rollout.masks[i * a..(i + 1) * a].iter().map(|&ok| !ok));
        }
        let adv: Vec<f64> = indices.iter().map(|&i| advantages[i]).collect();
        let adv = if normalise {
            normalise_advantages(&adv)
        } else {
            adv
        };
        let f32s = |v: Vec<f64>| -> Tensor<1> {
            let v: Vec<f32> = v.into_iter().map(|x| x as f32).collect();
            Tensor::from_data(TensorData::new(v, [b]), device)
        };
        Self {
            input: PolicyInput {
                obs: Tensor::from_data(TensorData::new(obs, [b, d]), device),
                invalid: Tensor::from_data(TensorData::new(invalid, [b, a]), device),
            },
            actions: Tensor::from_data(
                TensorData::new(
                    indices
                        .iter()
                        .map(|&i| rollout.actions[i] as i64)
                        .collect::<Vec<_>>(),
                    [b, 1],
                ),
                device,
            ),
            old_log_probs: Tensor::from_data(
                TensorData::new(
                    indices
                        .iter()
                        .map(|&i| rollout.log_probs[i])
                        .collect::<Vec<_>>(),
                    [b],
                ),
                device,
            ),
            advantages: f32s(adv),
            returns: f32s(indices.iter().map(|&i| returns[i]).collect()),
        }
    }
}

/// The PPO objective of one minibatch and what is logged about it.
pub struct Loss {
    /// policy + ent_coef · entropy_loss + vf_coef · value, the tensor to differentiate.
    pub total: Tensor<1>,
    pub policy: f64,
    pub value: f64,
    /// −mean entropy (SB3's `entropy_loss`).
    pub entropy: f64,
    /// mean((r − 1) − log r), SB3's `approx_kl`.
    pub approx_kl: f64,
    /// Share of samples with |r − 1| > ε.
    pub clip_fraction: f64,
}

/// The clipped surrogate, the value loss (MSE to the GAE returns, no value clipping: SB3's
/// default) and the entropy of the masked distribution, for any [`Policy`].
pub fn ppo_loss<P: Policy + ?Sized>(model: &P, mb: &Minibatch, cfg: &PpoConfig) -> Loss {
    let log_probs_all = masked_log_probs(model.logits(&mb.input), mb.input.invalid.clone());
    let log_prob: Tensor<1> = log_probs_all
        .clone()
        .gather(1, mb.actions.clone())
        .squeeze_dim(1);
    // Masked entries: p = exp(−1e8) = 0 exactly, so they add 0 · (−1e8) = 0.
    let entropy: Tensor<1> = log_probs_all
        .clone()
        .exp()
        .mul(log_probs_all)
        .sum_dim(1)
        .squeeze_dim::<1>(1)
        .neg();
    let values = model.values(&mb.input);

    let log_ratio = log_prob - mb.old_log_probs.clone();
    let ratio = log_ratio.clone().exp();
    let surrogate = mb.advantages.clone() * ratio.clone();
    let clipped = mb.advantages.clone()
        * ratio
            .clone()
            .clamp(1.0 - cfg.clip_range, 1.0 + cfg.clip_range);
    let policy_loss = surrogate.min_pair(clipped).mean().neg();
    let value_loss = (mb.returns.clone() - values).square().mean();
    let entropy_loss = entropy.mean().neg();
    let total = policy_loss.clone()
        + entropy_loss.clone().mul_scalar(cfg.ent_coef)
        + value_loss.clone().mul_scalar(cfg.vf_coef);

    let ratio_v = crate::policy::to_f32_vec(ratio.detach().without_autodiff());
    let log_ratio_v = crate::policy::to_f32_vec(log_ratio.detach().without_autodiff());
    let n = ratio_v.len().max(1) as f64;
    let approx_kl = ratio_v
        .iter()
        .zip(&log_ratio_v)
        .map(|(&r, &lr)| f64::from(r) - 1.0 - f64::from(lr))
        .sum::<f64>()
        / n;
    let clip_fraction = ratio_v
        .iter()
        .filter(|&&r| (f64::from(r) - 1.0).abs() > cfg.clip_range)
        .count() as f64
        / n;
    let scalar = |t: Tensor<1>| f64::from(t.detach().without_autodiff().into_scalar::<f32>());
    Loss {
        total,
        policy: scalar(policy_loss),
        value: scalar(value_loss),
        entropy: scalar(entropy_loss),
        approx_kl,
        clip_fraction,
    }
}

/// Scales every gradient by min(1, max_norm / ‖g‖) with ‖g‖ the norm over *all* parameters
/// together (PyTorch's `clip_grad_norm_`, which SB3 uses; burn's own clipping is per tensor).
/// Returns the norm before clipping. Any burn module: a trained [`Policy`] is one.
pub fn clip_grad_norm<M: Module>(model: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    struct SquaredNorm<'a> {
        grads: &'a GradientsParams,
        sum: f64,
    }
    impl ModuleVisitor for SquaredNorm<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            if let Some(g) = self.grads.get::<D>(param.id) {
                self.sum += f64::from(g.square().sum().into_scalar::<f32>());
            }
        }
    }
    struct Scale<'a> {
        grads: &'a mut GradientsParams,
        factor: f64,
    }
    impl ModuleVisitor for Scale<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            if let Some(g) = self.grads.remove::<D>(param.id) {
                self.grads.register(param.id, g.mul_scalar(self.factor));
            }
        }
    }
    let mut norm = SquaredNorm { grads, sum: 0.0 };
    model.visit(&mut norm);
    let total = norm.sum.sqrt();
    // PyTorch: clip_coef = max_norm / (total + 1e-6), applied when < 1.
    let coef = max_norm / (total + 1e-6);
    if coef < 1.0 {
        model.visit(&mut Scale {
            grads,
            factor: coef,
        });
    }
    total
}

/// 1 − Var(returns − values) / Var(returns) (SB3's `explained_variance`; NaN-free: 0 when the
/// returns do not vary).
pub fn explained_variance(values: &[f64], returns: &[f64]) -> f64 {
    let var = |x: &mut dyn Iterator<Item = f64>| -> f64 {
        let v: Vec<f64> = x.collect();
        let n = v.len().max(1) as f64;
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n
    };
    let var_y = var(&mut returns.iter().copied());
    if var_y <= 0.0 {
        return 0.0;
    }
    1.0 - var(&mut returns.iter().zip(values).map(|(r, v)| r - v)) / var_y
}
