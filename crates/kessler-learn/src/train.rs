//! The PPO training loop, for a policy of any [`Architecture`] (the seed's MLP by default).
//! Each update ([`Trainer::update`]) is two phases, CleanRL style: rollout collection (the
//! environments stepped in parallel with the current policy, then GAE) and optimisation
//! (`n_epochs` passes of shuffled minibatches on the clipped objective).
//!
//! Everything random comes from the seed: environment `k` draws its episodes from
//! `seed + k`, and update `u` samples actions and shuffles minibatches from stream `u` of the
//! seed. A [`Trainer`] can be saved after any update ([`Trainer::checkpoint`]) and rebuilt
//! ([`Trainer::restore`]) exactly: the network, Adam's moments, the counters and each
//! environment's episode (replayed from its actions), so an interrupted run resumed from its
//! last checkpoint continues as if it had never stopped.

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::checkpoint;
use crate::env::{DebrisEnv, EnvSnapshot, Step};
use crate::error::{EnvError, TrainError};
use crate::policy::{
    Architecture, Policy, PolicyConfig, PolicyInput, SEED_MLP, masked_log_probs, sample_masked,
    to_f32_vec,
};
use crate::ppo::{
    Minibatch, PpoConfig, Rollout, clip_grad_norm, compute_gae, explained_variance, ppo_loss,
};

/// What to train and for how long; `A` is the policy's architecture and shape (the seed's
/// MLP by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig<A = PolicyConfig> {
    pub ppo: PpoConfig,
    /// Environment steps in all (the run stops at the first update boundary at or past it).
    pub total_steps: u64,
    pub n_envs: usize,
    pub seed: u64,
    pub policy: A,
}

impl<A: Architecture> TrainConfig<A> {
    pub fn validate(&self) -> Result<(), TrainError> {
        self.ppo.validate().map_err(TrainError::Config)?;
        if self.n_envs == 0 {
            return Err(TrainError::Config("n_envs must be at least 1".into()));
        }
        self.policy.validate().map_err(TrainError::Config)
    }
}

/// One row of `train_log.csv`: an update.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateRow {
    pub update: u64,
    pub global_step: u64,
    /// Episodes finished so far.
    pub episodes: u64,
    /// Mean return of the episodes finished during this update's rollout (empty if none).
    pub episode_reward_mean: Option<f64>,
    /// Their mean TTR, s.
    pub episode_ttr_mean_s: Option<f64>,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy_loss: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub explained_variance: f64,
    /// Mean global gradient norm before clipping.
    pub grad_norm: f64,
    pub learning_rate: f64,
    /// Environment steps per second of this update (rollout + optimisation).
    pub steps_per_s: f64,
    /// Wall time of the rollout (environments and inference), s.
    pub rollout_s: f64,
    /// Wall time of the optimisation epochs, s.
    pub optimise_s: f64,
    /// Training wall time so far, s (all sessions of a resumed run).
    pub elapsed_s: f64,
}

/// One row of `episodes.csv`: a finished episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    pub episode: u64,
    pub update: u64,
    pub global_step: u64,
    pub env: usize,
    /// Cumulative reward (1 − TTR/T_max for a complete tour).
    pub reward: f64,
    pub ttr_s: f64,
    pub completed: bool,
}

/// Counters and environment states saved with a checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "A: Architecture")]
struct TrainerState<A> {
    /// The policy's architecture (checkpoints written before there was a choice: seed-mlp).
    #[serde(default = "seed_mlp")]
    arch: String,
    config: TrainConfig<A>,
    update: u64,
    global_step: u64,
    episodes: u64,
    elapsed_s: f64,
    envs: Vec<EnvSnapshot>,
}

fn seed_mlp() -> String {
    SEED_MLP.into()
}

const CHECKPOINT_MAGIC: &[u8] = b"kessler-ppo-checkpoint-v1\n";

/// PPO on a set of environments, for a policy of architecture `A` (the seed's MLP by default).
pub struct Trainer<A: Architecture = PolicyConfig> {
    config: TrainConfig<A>,
    device: Device,
    model: A::Policy,
    optim: ModuleOptimizer,
    envs: Vec<DebrisEnv>,
    /// Objects per episode (every environment has the same).
    n_objects: usize,
    obs: Vec<Vec<f32>>,
    episode_starts: Vec<bool>,
    episode_returns: Vec<f64>,
    update: u64,
    global_step: u64,
    episodes: u64,
    elapsed_s: f64,
}

/// One rollout and what the optimisation needs from it.
struct Collected {
    rollout: Rollout,
    advantages: Vec<f64>,
    returns: Vec<f64>,
    /// The episodes that ended during the rollout.
    finished: Vec<EpisodeRow>,
}

/// Means over the minibatches of one optimisation phase.
struct Optimised {
    policy_loss: f64,
    value_loss: f64,
    entropy_loss: f64,
    approx_kl: f64,
    clip_fraction: f64,
    grad_norm: f64,
}

fn optimizer(cfg: &PpoConfig) -> ModuleOptimizer {
    AdamConfig::new().with_epsilon(cfg.adam_eps as f32).init()
}

fn env_error(env: usize) -> impl Fn(EnvError) -> TrainError {
    move |source| TrainError::Env { env, source }
}

/// One action per environment, drawn from its row of `log_probs` (`n_actions` each) under its
/// mask.
fn sample_actions(
    log_probs: &[f32],
    masks: &[Vec<bool>],
    n_actions: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<usize>, TrainError> {
    let mut actions = Vec::with_capacity(masks.len());
    for (k, mask) in masks.iter().enumerate() {
        let row = &log_probs[k * n_actions..(k + 1) * n_actions];
        let a = sample_masked(row, mask, rng).ok_or(TrainError::Env {
            env: k,
            source: EnvError::Done,
        })?;
        actions.push(a);
    }
    Ok(actions)
}

impl<A: Architecture> Trainer<A> {
    /// A fresh run over `envs` (one per `config.n_envs`, built by the caller with seeds
    /// `config.seed + k`).
    pub fn new(config: TrainConfig<A>, envs: Vec<DebrisEnv>) -> Result<Self, TrainError> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let model = config.policy.init_policy(config.seed, &device);
        let (mut envs, n_objects) = prepare_envs(&config, &model, envs)?;
        let obs = envs
            .par_iter_mut()
            .enumerate()
            .map(|(k, e)| e.reset().map_err(env_error(k)))
            .collect::<Result<Vec<_>, _>>()?;
        let n = envs.len();
        Ok(Self {
            optim: optimizer(&config.ppo),
            config,
            device,
            model,
            envs,
            n_objects,
            obs,
            episode_starts: vec![true; n],
            episode_returns: vec![0.0; n],
            update: 0,
            global_step: 0,
            episodes: 0,
            elapsed_s: 0.0,
        })
    }

    pub fn config(&self) -> &TrainConfig<A> {
        &self.config
    }

    pub fn global_step(&self) -> u64 {
        self.global_step
    }

    pub fn updates_done(&self) -> u64 {
        self.update
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.episodes
    }

    pub fn elapsed_s(&self) -> f64 {
        self.elapsed_s
    }

    /// Whether the step budget is spent.
    pub fn finished(&self) -> bool {
        self.global_step >= self.config.total_steps
    }

    /// Allows extending (or shortening) a resumed run.
    pub fn set_total_steps(&mut self, steps: u64) {
        self.config.total_steps = steps;
    }

    /// The current policy, without autodiff (for planning and saving).
    pub fn policy(&self) -> A::Policy {
        self.model.valid()
    }

    /// Behaviour cloning before the first update ([`crate::imitation`]): the expert of `warm`
    /// plans scenarios of `sizes` objects drawn from `pool`, and the policy is fitted to its
    /// choices (Adam's state starts afresh for PPO afterwards).
    pub fn warm_start(
        &mut self,
        catalog: &kessler_orbits::Catalog,
        pool: &[usize],
        sizes: std::ops::RangeInclusive<usize>,
        model: &kessler_planners::scenario::ModelSpec,
        warm: &crate::imitation::WarmStart,
        progress: &(dyn Fn(crate::imitation::WarmProgress) + Sync),
    ) -> Result<crate::imitation::WarmStartReport, TrainError> {
        let started = Instant::now();
        warm.validate().map_err(TrainError::Config)?;
        let observation = self.model.observation();
        let (demos, returns, expert_mean_ttr_s) = crate::imitation::demonstrations(
            catalog,
            pool,
            sizes,
            model,
            observation,
            warm,
            self.config.ppo.gamma,
            self.config.seed,
            progress,
        )?;
        if demos.n_actions != self.n_objects {
            return Err(TrainError::Config(format!(
                "warm start: {} action slots, the environments have {}",
                demos.n_actions, self.n_objects
            )));
        }
        let (fitted, agreement) = crate::imitation::clone_behaviour(
            self.model.clone(),
            &demos,
            &returns,
            warm,
            self.config.ppo.vf_coef,
            self.config.ppo.max_grad_norm,
            self.config.seed,
            &self.device,
            progress,
        )?;
        self.model = fitted;
        self.optim = optimizer(&self.config.ppo);
        let wall_time_s = started.elapsed().as_secs_f64();
        self.elapsed_s += wall_time_s;
        Ok(crate::imitation::WarmStartReport {
            demonstrations: demos.len(),
            expert_mean_ttr_s,
            agreement,
            wall_time_s,
        })
    }

    /// One PPO update: collect a rollout with the current policy, then optimise on it.
    pub fn update(&mut self) -> Result<(UpdateRow, Vec<EpisodeRow>), TrainError> {
        let started = Instant::now();
        // Update `u` samples its actions, then shuffles its minibatches, from stream `u`.
        let mut rng = kessler_planners::rng::rng(self.config.seed, 0x7241_0000 + self.update);
        let collected = self.collect_rollout(&mut rng)?;
        let rollout_s = started.elapsed().as_secs_f64();
        let losses = self.optimise(&collected, &mut rng)?;
        let secs = started.elapsed().as_secs_f64();
        self.elapsed_s += secs;

        let Collected {
            rollout,
            returns,
            finished,
            ..
        } = collected;
        let row = UpdateRow {
            update: self.update,
            global_step: self.global_step,
            episodes: self.episodes,
            episode_reward_mean: mean_of(finished.iter().map(|e| e.reward)),
            episode_ttr_mean_s: mean_of(finished.iter().map(|e| e.ttr_s)),
            policy_loss: losses.policy_loss,
            value_loss: losses.value_loss,
            entropy_loss: losses.entropy_loss,
            approx_kl: losses.approx_kl,
            clip_fraction: losses.clip_fraction,
            explained_variance: explained_variance(&rollout.values, &returns),
            grad_norm: losses.grad_norm,
            learning_rate: self.config.ppo.learning_rate,
            steps_per_s: rollout.len() as f64 / secs.max(1e-9),
            rollout_s,
            optimise_s: secs - rollout_s,
            elapsed_s: self.elapsed_s,
        };
        self.update += 1;
        Ok((row, finished))
    }

    /// The action masks of every environment now.
    fn masks(&self) -> Result<Vec<Vec<bool>>, TrainError> {
        self.envs
            .par_iter()
            .enumerate()
            .map(|(k, e)| e.action_mask().map_err(env_error(k)))
            .collect()
    }

    /// Rollout collection: `n_steps` steps of every environment with the current policy (no
    /// gradients), actions drawn from `rng`; then GAE, bootstrapped from the value of the
    /// observations after the last step.
    fn collect_rollout(&mut self, rng: &mut ChaCha8Rng) -> Result<Collected, TrainError> {
        let k_envs = self.envs.len();
        let obs_dim = self.obs.first().map_or(0, Vec::len);
        let mut rollout = Rollout::new(k_envs, obs_dim, self.n_objects);
        let mut finished = Vec::new();
        let acting = self.model.valid();
        let inference = self.device.clone().inner();

        for _ in 0..self.config.ppo.n_steps {
            let masks = self.masks()?;
            let flat_obs: Vec<f32> = self.obs.concat();
            let flat_masks: Vec<bool> = masks.concat();
            let input = PolicyInput::new(flat_obs.clone(), &flat_masks, k_envs, &inference);
            let log_probs = to_f32_vec(masked_log_probs(
                acting.logits(&input),
                input.invalid.clone(),
            ));
            let values = to_f32_vec(acting.values(&input));
            let actions = sample_actions(&log_probs, &masks, self.n_objects, rng)?;
            let steps = self.step_envs(&actions)?;
            rollout.obs.extend_from_slice(&flat_obs);
            rollout.masks.extend_from_slice(&flat_masks);
            finished.extend(self.record_steps(
                steps,
                &actions,
                &log_probs,
                &values,
                &mut rollout,
            )?);
        }

        let last_values = self.last_values(&acting, &inference)?;
        let cfg = &self.config.ppo;
        let (advantages, returns) = compute_gae(
            &rollout,
            &last_values,
            &self.episode_starts,
            cfg.gamma,
            cfg.gae_lambda,
        );
        Ok(Collected {
            rollout,
            advantages,
            returns,
            finished,
        })
    }

    /// Steps environment k with `actions[k]`, every environment in parallel.
    fn step_envs(&mut self, actions: &[usize]) -> Result<Vec<Step>, TrainError> {
        let steps = self
            .envs
            .par_iter_mut()
            .zip(actions.par_iter())
            .enumerate()
            .map(|(k, (e, &a))| e.step(a).map_err(env_error(k)))
            .collect::<Result<Vec<_>, _>>()?;
        self.global_step += self.envs.len() as u64;
        Ok(steps)
    }

    /// Appends one step of every environment to `rollout` (`log_probs` and `values` those of
    /// the policy before it) and starts a new episode where one ended; returns the episodes
    /// that ended.
    fn record_steps(
        &mut self,
        steps: Vec<Step>,
        actions: &[usize],
        log_probs: &[f32],
        values: &[f32],
        rollout: &mut Rollout,
    ) -> Result<Vec<EpisodeRow>, TrainError> {
        let n_actions = self.n_objects;
        let mut finished = Vec::new();
        for (k, step) in steps.into_iter().enumerate() {
            let lp = log_probs[k * n_actions + actions[k]];
            if !lp.is_finite() || !values[k].is_finite() {
                return Err(TrainError::NonFinite("log-probability or value"));
            }
            rollout.actions.push(actions[k]);
            rollout.log_probs.push(lp);
            rollout.values.push(f64::from(values[k]));
            rollout.rewards.push(step.reward);
            rollout.episode_starts.push(self.episode_starts[k]);
            self.episode_returns[k] += step.reward;
            if step.done {
                finished.push(EpisodeRow {
                    episode: self.episodes,
                    update: self.update,
                    global_step: self.global_step,
                    env: k,
                    reward: self.episode_returns[k],
                    ttr_s: step.leg.arrive_s,
                    completed: !step.stuck,
                });
                self.episodes += 1;
                self.episode_returns[k] = 0.0;
                self.obs[k] = self.envs[k].reset().map_err(env_error(k))?;
                self.episode_starts[k] = true;
            } else {
                self.obs[k] = step.observation;
                self.episode_starts[k] = false;
            }
        }
        Ok(finished)
    }

    /// The policy's values of the observations now, which bootstrap GAE after a rollout.
    fn last_values(&self, acting: &A::Policy, inference: &Device) -> Result<Vec<f64>, TrainError> {
        let last = PolicyInput::new(
            self.obs.concat(),
            &self.masks()?.concat(),
            self.envs.len(),
            inference,
        );
        Ok(to_f32_vec(acting.values(&last))
            .into_iter()
            .map(f64::from)
            .collect())
    }

    /// Optimisation: `n_epochs` passes over the rollout in minibatches shuffled from `rng`,
    /// one clipped-gradient Adam step on the PPO loss per minibatch.
    fn optimise(&mut self, c: &Collected, rng: &mut ChaCha8Rng) -> Result<Optimised, TrainError> {
        let cfg = &self.config.ppo;
        let mut sums = [0.0f64; 6];
        let mut batches = 0usize;
        let mut indices: Vec<usize> = (0..c.rollout.len()).collect();
        for _ in 0..cfg.n_epochs {
            kessler_planners::rng::shuffle(rng, &mut indices);
            for chunk in indices.chunks(cfg.batch_size) {
                let mb = Minibatch::gather(
                    &c.rollout,
                    &c.advantages,
                    &c.returns,
                    chunk,
                    cfg.normalize_advantage,
                    &self.device,
                );
                let loss = ppo_loss(&self.model, &mb, cfg);
                if !loss.policy.is_finite() || !loss.value.is_finite() {
                    return Err(TrainError::NonFinite("loss"));
                }
                let mut grads = GradientsParams::from_grads(loss.total.backward(), &self.model);
                let norm = clip_grad_norm(&self.model, &mut grads, cfg.max_grad_norm);
                self.model = self
                    .optim
                    .step(cfg.learning_rate, self.model.clone(), grads);
                for (s, v) in sums.iter_mut().zip([
                    loss.policy,
                    loss.value,
                    loss.entropy,
                    loss.approx_kl,
                    loss.clip_fraction,
                    norm,
                ]) {
                    *s += v;
                }
                batches += 1;
            }
        }
        let mean = |i: usize| sums[i] / batches.max(1) as f64;
        Ok(Optimised {
            policy_loss: mean(0),
            value_loss: mean(1),
            entropy_loss: mean(2),
            approx_kl: mean(3),
            clip_fraction: mean(4),
            grad_norm: mean(5),
        })
    }

    /// The whole training state as bytes (write them atomically).
    pub fn checkpoint(&self) -> Result<Vec<u8>, TrainError> {
        let state = TrainerState {
            arch: A::NAME.into(),
            config: self.config.clone(),
            update: self.update,
            global_step: self.global_step,
            episodes: self.episodes,
            elapsed_s: self.elapsed_s,
            envs: self.envs.iter().map(DebrisEnv::snapshot).collect(),
        };
        let json = serde_json::to_vec(&state).map_err(|e| TrainError::Checkpoint(e.to_string()))?;
        let model = self
            .model
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| TrainError::Checkpoint(e.to_string()))?;
        let optim = self
            .optim
            .into_bytes()
            .map_err(|e| TrainError::Checkpoint(e.to_string()))?;
        Ok(checkpoint::pack(CHECKPOINT_MAGIC, &[&json, &model, &optim]))
    }

    /// Rebuilds a trainer from [`Trainer::checkpoint`] bytes over freshly built `envs` (the
    /// same sources and seeds as the original run). A checkpoint of another architecture is
    /// an error naming it.
    pub fn restore(bytes: &[u8], envs: Vec<DebrisEnv>) -> Result<Self, TrainError> {
        let parts = checkpoint::unpack(bytes, CHECKPOINT_MAGIC, 3, "PPO")?;
        let arch: ArchOnly = serde_json::from_slice(parts[0])
            .map_err(|e| TrainError::Checkpoint(format!("state: {e}")))?;
        if arch.arch != A::NAME {
            return Err(TrainError::Checkpoint(format!(
                "the checkpoint is of a {:?} policy, not {:?}",
                arch.arch,
                A::NAME
            )));
        }
        let state: TrainerState<A> = serde_json::from_slice(parts[0])
            .map_err(|e| TrainError::Checkpoint(format!("state: {e}")))?;
        let config = state.config.clone();
        config.validate()?;
        let device = Device::flex().autodiff();
        let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(parts[1].to_vec()))
            .map_err(|e| TrainError::Checkpoint(format!("model: {e}")))?;
        let model = config
            .policy
            .init_policy(config.seed, &device)
            .try_load_record(record)
            .map_err(|e| TrainError::Checkpoint(format!("model: {e}")))?;
        let (mut envs, n_objects) = prepare_envs(&config, &model, envs)?;
        if envs.len() != state.envs.len() {
            return Err(TrainError::Checkpoint(format!(
                "the checkpoint has {} environments, {} given",
                state.envs.len(),
                envs.len()
            )));
        }
        let optim = optimizer(&config.ppo)
            .from_bytes(Bytes::from_bytes_vec(parts[2].to_vec()))
            .map_err(|e| TrainError::Checkpoint(format!("optimizer: {e}")))?;
        let mut obs = Vec::with_capacity(envs.len());
        let mut returns = Vec::with_capacity(envs.len());
        let mut starts = Vec::with_capacity(envs.len());
        for (k, (env, snap)) in envs.iter_mut().zip(&state.envs).enumerate() {
            let (o, ret) = env.restore(snap).map_err(env_error(k))?;
            obs.push(o);
            returns.push(ret);
            starts.push(snap.actions.is_empty());
        }
        Ok(Self {
            config,
            device,
            model,
            optim,
            envs,
            n_objects,
            obs,
            episode_starts: starts,
            episode_returns: returns,
            update: state.update,
            global_step: state.global_step,
            episodes: state.episodes,
            elapsed_s: state.elapsed_s,
        })
    }
}

/// The architecture of a checkpoint's state, read before the rest.
#[derive(Deserialize)]
struct ArchOnly {
    #[serde(default = "seed_mlp")]
    arch: String,
}

/// Gives `envs` the policy's observation layout and checks them against the configuration
/// and the policy; returns them and their action-slot count.
fn prepare_envs<A: Architecture>(
    config: &TrainConfig<A>,
    policy: &A::Policy,
    envs: Vec<DebrisEnv>,
) -> Result<(Vec<DebrisEnv>, usize), TrainError> {
    let envs: Vec<DebrisEnv> = envs
        .into_iter()
        .map(|e| e.with_observation(policy.observation()))
        .collect();
    if envs.len() != config.n_envs {
        return Err(TrainError::Config(format!(
            "{} environments given for n_envs = {}",
            envs.len(),
            config.n_envs
        )));
    }
    let n = envs.first().map_or(0, DebrisEnv::n_objects);
    for (k, e) in envs.iter().enumerate() {
        let m = e.n_objects();
        if m != n {
            return Err(TrainError::Config(format!(
                "the environments have {n} and {m} objects: they must all have the same"
            )));
        }
        e.check().map_err(env_error(k))?;
        if !policy.objects().admits(m)
            || !policy.objects().admits(e.min_objects())
            || policy.obs_dim(m) != e.obs_dim()
        {
            return Err(TrainError::Config(format!(
                "an environment has {m} objects; the policy is for {}",
                policy.objects()
            )));
        }
    }
    Ok((envs, n))
}

fn mean_of(it: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = it.collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}
