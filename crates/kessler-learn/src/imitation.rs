//! Behaviour cloning, the warm start of a training run: an expert planner (beam search or
//! exact) plans scenarios of the training split, its tours are replayed as the environment
//! would see them, and the policy is fitted to the expert's choice at every stop
//! (cross-entropy over the masked logits) and its value to the tour's discounted return.
//! PPO then starts from that policy instead of from scratch.
//!
//! Everything is seeded: the scenarios come from the run's seed (a stream the environments do
//! not use) and the minibatches from the same seed, so the warm start is reproducible and a
//! resumed run (which restores the weights from its checkpoint) never needs to redo it.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Device;
use kessler_orbits::Catalog;
use kessler_planners::registry::PlannerRegistry;
use kessler_planners::scenario::{ModelSpec, sample_scenarios};
use kessler_planners::{PlanContext, Stop};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::env::action_mask;
use crate::error::TrainError;
use crate::features::{Observation, observe};
use crate::policy::{Policy, masked_log_probs};
use crate::ppo::{Minibatch, Rollout, clip_grad_norm};

/// How a run is warm-started (recorded in `run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WarmStart {
    /// The expert, a planner spec of the built-in planners (`beam[width=32]`,
    /// `exact[time_limit_s=2]`, …).
    pub expert: String,
    /// Scenarios the expert plans.
    pub scenarios: usize,
    /// Passes over the demonstrations.
    pub epochs: usize,
    pub learning_rate: f64,
    pub batch_size: usize,
}

impl Default for WarmStart {
    fn default() -> Self {
        Self {
            expert: "beam[width=32]".into(),
            scenarios: 2000,
            epochs: 20,
            learning_rate: 1e-3,
            batch_size: 256,
        }
    }
}

impl WarmStart {
    pub fn validate(&self) -> Result<(), String> {
        PlannerRegistry::builtin()
            .build(&self.expert, kessler_planners::Objective::MinTime)
            .map_err(|e| format!("warm-start expert: {e}"))?;
        if self.scenarios == 0 || self.epochs == 0 || self.batch_size == 0 {
            return Err("warm start: scenarios, epochs and batch_size must be at least 1".into());
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(format!(
                "warm start: learning_rate must be a positive number, got {}",
                self.learning_rate
            ));
        }
        Ok(())
    }
}

/// What the warm start reports while it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WarmProgress {
    /// The expert has planned `done` of `total` scenarios.
    Expert { done: usize, total: usize },
    /// `done` of `total` passes over the demonstrations are finished.
    Epoch { done: usize, total: usize },
}

/// What the warm start did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStartReport {
    /// Stops (state, expert choice) imitated.
    pub demonstrations: usize,
    /// The expert's mean TTR over its scenarios, s.
    pub expert_mean_ttr_s: f64,
    /// Fraction of stops where the fitted policy's most probable action is the expert's.
    pub agreement: f64,
    pub wall_time_s: f64,
}

/// The expert's tours of `count` scenarios drawn from `pool`, replayed into a rollout buffer
/// of observations (`observation`, `slots` action slots), masks, actions and discounted
/// returns. Returns the buffer, its returns and the expert's mean TTR.
#[allow(clippy::too_many_arguments)]
pub fn demonstrations(
    catalog: &Catalog,
    pool: &[usize],
    sizes: std::ops::RangeInclusive<usize>,
    model: &ModelSpec,
    observation: Observation,
    warm: &WarmStart,
    gamma: f64,
    seed: u64,
    progress: &(dyn Fn(WarmProgress) + Sync),
) -> Result<(Rollout, Vec<f64>, f64), TrainError> {
    let planned = std::sync::atomic::AtomicUsize::new(0);
    let expert = PlannerRegistry::builtin()
        .build(&warm.expert, kessler_planners::Objective::MinTime)
        .map_err(|e| TrainError::Config(format!("warm-start expert: {e}")))?;
    let slots = *sizes.end();
    let span = sizes.end() - sizes.start() + 1;
    let episodes = (0..warm.scenarios)
        .into_par_iter()
        .map(|k| {
            let scenario_seed = seed ^ 0xB0C1_0000_0000_0000 ^ k as u64;
            let size = sizes.start() + (k % span);
            let scenario = sample_scenarios(catalog, pool, 1, size, model, scenario_seed)
                .map_err(|e| TrainError::Config(format!("warm start: {e}")))?
                .pop()
                .ok_or_else(|| TrainError::Config("warm start: no scenario drawn".into()))?;
            let oracle = scenario
                .problem()
                .map_err(|e| TrainError::Config(format!("warm start: {e}")))?;
            let plan = expert
                .plan(&oracle, scenario_seed)
                .map_err(|e| TrainError::Config(format!("warm-start expert: {e}")))?;
            let steps = replay(&oracle, &plan.order, observation, slots, gamma)?;
            let done = planned.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(WarmProgress::Expert {
                done,
                total: warm.scenarios,
            });
            Ok((steps, plan.ttr_s()))
        })
        .collect::<Result<Vec<_>, TrainError>>()?;
    let ttr: f64 = episodes.iter().map(|(_, t)| t).sum();
    let (rollout, returns) = demo_rollout(
        episodes.iter().map(|(steps, _)| steps.as_slice()),
        observation.dim(slots),
        slots,
    );
    Ok((rollout, returns, ttr / episodes.len().max(1) as f64))
}

/// One demonstration: the observation, the action mask, the expert's action and the return.
pub(crate) type Demo = (Vec<f32>, Vec<bool>, usize, f64);

/// Demonstrations as a rollout buffer (what [`clone_behaviour`] fits) and their returns.
pub(crate) fn demo_rollout<'a>(
    episodes: impl Iterator<Item = &'a [Demo]>,
    obs_dim: usize,
    slots: usize,
) -> (Rollout, Vec<f64>) {
    let mut rollout = Rollout::new(1, obs_dim, slots);
    let mut returns = Vec::new();
    for steps in episodes {
        for (obs, mask, action, ret) in steps {
            rollout.obs.extend_from_slice(obs);
            rollout.masks.extend_from_slice(mask);
            rollout.actions.push(*action);
            rollout.log_probs.push(0.0);
            rollout.values.push(0.0);
            rollout.rewards.push(0.0);
            rollout.episode_starts.push(false);
            returns.push(*ret);
        }
    }
    (rollout, returns)
}

/// The stops of one tour as the environment would observe them, with the discounted return
/// from each (the environment's rewards: −leg time / T_max, +1 at the end).
fn replay(
    oracle: &kessler_planners::Problem,
    order: &[usize],
    observation: Observation,
    slots: usize,
    gamma: f64,
) -> Result<Vec<Demo>, TrainError> {
    let ctx = PlanContext::new(oracle, None);
    let n = oracle.len();
    let t_max = oracle.model().max_leg_duration_s();
    let state = |m: String| TrainError::Config(format!("warm start: {m}"));
    let mut visited = vec![false; n];
    let mut stop = Stop::START;
    let mut out = Vec::with_capacity(n);
    let mut rewards = Vec::with_capacity(n);
    for (k, &j) in order.iter().enumerate() {
        let valid = action_mask(oracle, &stop, &visited);
        let obs = observe(
            observation,
            oracle,
            stop.origin,
            stop.ready_s,
            &visited,
            &valid,
            slots,
        )
        .map_err(|e| state(e.to_string()))?;
        let mut mask = valid;
        mask.resize(slots, false);
        let (next, leg) = ctx
            .step(&stop, j)
            .map_err(|e| state(e.to_string()))?
            .ok_or_else(|| state("the expert's tour does not fly".into()))?;
        rewards.push(-leg.duration_s() / t_max + if k + 1 == n { 1.0 } else { 0.0 });
        out.push((obs, mask, j, 0.0));
        visited[j] = true;
        stop = next;
    }
    let mut ret = 0.0;
    for (d, r) in out.iter_mut().zip(&rewards).rev() {
        ret = r + gamma * ret;
        d.3 = ret;
    }
    Ok(out)
}

/// Fits `model` to the demonstrations: `epochs` passes of shuffled minibatches, each one Adam
/// step on cross-entropy to the expert's action plus `vf_coef` × the value's squared error,
/// gradients clipped to `max_grad_norm`. Returns the fitted model and the agreement of its
/// most probable action with the expert's over the demonstrations.
#[allow(clippy::too_many_arguments)]
pub fn clone_behaviour<P>(
    mut model: P,
    demos: &Rollout,
    returns: &[f64],
    warm: &WarmStart,
    vf_coef: f64,
    max_grad_norm: f64,
    seed: u64,
    device: &Device,
    progress: &(dyn Fn(WarmProgress) + Sync),
) -> Result<(P, f64), TrainError>
where
    P: Policy + Module,
{
    let mut optim: ModuleOptimizer = AdamConfig::new().with_epsilon(1e-5).init();
    let mut rng = kessler_planners::rng::rng(seed, 0xB0C1);
    let mut indices: Vec<usize> = (0..demos.len()).collect();
    let zeros = vec![0.0; demos.len()];
    for epoch in 0..warm.epochs {
        progress(WarmProgress::Epoch {
            done: epoch,
            total: warm.epochs,
        });
        kessler_planners::rng::shuffle(&mut rng, &mut indices);
        for chunk in indices.chunks(warm.batch_size) {
            let mb = Minibatch::gather(demos, &zeros, returns, chunk, false, device);
            let log_probs = masked_log_probs(model.logits(&mb.input), mb.input.invalid.clone());
            let nll = log_probs.gather(1, mb.actions.clone()).mean().neg();
            let values = model.values(&mb.input);
            let value_loss = (mb.returns.clone() - values).square().mean();
            let loss = nll + value_loss.mul_scalar(vf_coef);
            let scalar = f64::from(loss.clone().into_scalar::<f32>());
            if !scalar.is_finite() {
                return Err(TrainError::NonFinite("warm-start loss"));
            }
            let mut grads = GradientsParams::from_grads(loss.backward(), &model);
            clip_grad_norm(&model, &mut grads, max_grad_norm);
            model = optim.step(warm.learning_rate, model, grads);
        }
    }
    progress(WarmProgress::Epoch {
        done: warm.epochs,
        total: warm.epochs,
    });
    // Agreement, without gradients.
    let plain = model.valid();
    let inference = device.clone().inner();
    let mut agree = 0usize;
    for chunk in (0..demos.len()).collect::<Vec<_>>().chunks(1024) {
        let mb = Minibatch::gather(demos, &zeros, returns, chunk, false, &inference);
        let lp = crate::policy::to_f32_vec(masked_log_probs(
            plain.logits(&mb.input),
            mb.input.invalid.clone(),
        ));
        let a = demos.n_actions;
        for (r, &i) in chunk.iter().enumerate() {
            let row = &lp[r * a..(r + 1) * a];
            let mask = &demos.masks[i * a..(i + 1) * a];
            if crate::policy::argmax_masked(row, mask) == Some(demos.actions[i]) {
                agree += 1;
            }
        }
    }
    Ok((model, agree as f64 / demos.len().max(1) as f64))
}
