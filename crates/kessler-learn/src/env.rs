//! The debris-rendezvous environment (SPEC §6).
//!
//! **Observation**: one of the layouts of [`crate::features`], by default SPEC §6's
//! ([`Observation::Elements`]).
//!
//! **Action**: index of the next object. **Mask**: objects already visited, and objects whose
//! leg is infeasible under the transfer model (the `min-time` Δv cap; `paper` legs always
//! exist, so there the mask is the visited flags alone and no leg is computed for it).
//! An episode that reaches a state with no feasible next object ends there (`done`, without
//! the +1).
//!
//! **Disturbances** (the seed's "dynamic decision-making"): optionally, each rendezvous lasts
//! an extra, exponentially distributed time of a given mean (a removal that takes longer than
//! planned), drawn from the episode's seed, so the policy has to act on where it really is.
//! **Reward**: −T_t / T_max per step (T_t = the leg's wait + flight time, T_max = the model's
//! longest leg), plus 1 on the last step. An episode's return is therefore
//! 1 − TTR / T_max when it visits every object.

use kessler_orbits::Catalog;
pub use kessler_planners::disturb::Disturbance;
use kessler_planners::scenario::{ModelSpec, Scenario, sample_scenarios};
use kessler_planners::{Problem, Stop};
use kessler_transfers::{Leg, LegOracle, Origin};

use crate::error::EnvError;
use crate::features::Observation;
use rayon::prelude::*;

/// Where episodes come from.
#[derive(Clone)]
pub enum EpisodeSource {
    /// The same scenario every episode.
    Fixed(Box<Scenario>),
    /// A fresh scenario per reset, drawn from `pool` (object indices of `catalog`, e.g. the
    /// train split) as `kessler scenario sample` does, of a size drawn uniformly from `sizes`
    /// (per episode, from its seed; a single size draws nothing).
    Sampled {
        catalog: Box<Catalog>,
        pool: Vec<usize>,
        sizes: std::ops::RangeInclusive<usize>,
        model: ModelSpec,
    },
}

/// What a step returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub observation: Vec<f32>,
    pub reward: f64,
    pub done: bool,
    /// `done` because no feasible next object was left (the tour is incomplete).
    pub stuck: bool,
    pub leg: Leg,
    /// The disturbance added to the service time at the object just reached, s.
    pub extra_service_s: f64,
}

/// Where an environment is, enough to rebuild it exactly (checkpoints): which episode, and the
/// actions taken in it so far.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EnvSnapshot {
    /// Episodes started before the current one.
    pub episode: u64,
    pub actions: Vec<usize>,
}

/// One environment.
pub struct DebrisEnv {
    source: EpisodeSource,
    /// The episode's problem: its legs and its rules (the model's Δv budget and service time).
    problem: Option<Problem>,
    origin: Origin,
    ready_s: f64,
    /// Δv spent so far, km/s (what the problem's budget limits).
    dv_km_s: f64,
    visited: Vec<bool>,
    actions: Vec<usize>,
    episodes: u64,
    seed: u64,
    disturbance: Disturbance,
    observation: Observation,
}

impl DebrisEnv {
    /// An environment with SPEC §6's observation ([`Observation::Elements`]); see
    /// [`DebrisEnv::with_observation`].
    pub fn new(source: EpisodeSource, seed: u64) -> Self {
        Self {
            source,
            problem: None,
            origin: Origin::Parking,
            ready_s: 0.0,
            dv_km_s: 0.0,
            visited: Vec::new(),
            actions: Vec::new(),
            episodes: 0,
            seed,
            disturbance: Disturbance::default(),
            observation: Observation::Elements,
        }
    }

    /// Observations laid out as `kind` (what the policy reads). With mixed sizes, every
    /// observation and mask has [`DebrisEnv::n_objects`] slots (the largest size), the slots
    /// beyond the episode's objects padding that is never a valid action.
    pub fn with_observation(mut self, kind: Observation) -> Self {
        self.observation = kind;
        self
    }

    pub fn observation_kind(&self) -> Observation {
        self.observation
    }

    /// Length of this environment's observations.
    pub fn obs_dim(&self) -> usize {
        self.observation.dim(self.n_objects())
    }

    /// Scenarios of different sizes with an observation that cannot pad them, or a fixed
    /// scenario that is a campaign.
    pub fn check(&self) -> Result<(), EnvError> {
        // A campaign (SPEC §10) is refused here, before any episode, not at the first reset.
        if let EpisodeSource::Fixed(s) = &self.source
            && s.objective() != kessler_planners::Objective::MinTime
        {
            return Err(EnvError::Objective(s.objective()));
        }
        if let EpisodeSource::Sampled { sizes, .. } = &self.source
            && (sizes.is_empty() || *sizes.start() == 0)
        {
            return Err(EnvError::Sample(format!(
                "no scenario size in {}..={}",
                sizes.start(),
                sizes.end()
            )));
        }
        if !self.observation.pads() && self.min_objects() != self.n_objects() {
            return Err(EnvError::Sample(format!(
                "{:?} observations have one slot per object: scenarios of {} to {} objects need a \
                 policy that reads leg features",
                self.observation,
                self.min_objects(),
                self.n_objects()
            )));
        }
        Ok(())
    }

    /// Adds random extra service times (see [`Disturbance`]).
    pub fn with_disturbance(mut self, disturbance: Disturbance) -> Self {
        self.disturbance = disturbance;
        self
    }

    /// Counts episodes afresh from `seed`: the next reset starts the episodes that a new
    /// environment of this seed would (Gymnasium's `reset(seed=…)`).
    pub fn reseed(&mut self, seed: u64) {
        self.seed = seed;
        self.episodes = 0;
    }

    /// The current episode and its actions (see [`DebrisEnv::restore`]).
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            episode: self.episodes.saturating_sub(1),
            actions: self.actions.clone(),
        }
    }

    /// Rebuilds the state of `snapshot`: the same episode's scenario, the same actions replayed
    /// (and so the same disturbances). Returns the observation and the reward so far.
    pub fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(Vec<f32>, f64), EnvError> {
        self.episodes = snapshot.episode;
        let mut obs = self.reset()?;
        let mut reward = 0.0;
        for &a in &snapshot.actions {
            let step = self.step(a)?;
            obs = step.observation;
            reward += step.reward;
            if step.done {
                return Err(EnvError::Sample(
                    "snapshot replays past the end of its episode".into(),
                ));
            }
        }
        Ok((obs, reward))
    }

    /// Action slots per step: the objects per episode (the largest, with mixed sizes).
    pub fn n_objects(&self) -> usize {
        match &self.source {
            EpisodeSource::Fixed(s) => s.objects().len(),
            EpisodeSource::Sampled { sizes, .. } => *sizes.end(),
        }
    }

    /// The fewest objects an episode has.
    pub fn min_objects(&self) -> usize {
        match &self.source {
            EpisodeSource::Fixed(s) => s.objects().len(),
            EpisodeSource::Sampled { sizes, .. } => *sizes.start(),
        }
    }

    pub fn oracle(&self) -> Option<&LegOracle> {
        self.problem.as_ref().map(Problem::oracle)
    }

    /// Starts an episode: the next sampled scenario (episode k uses stream k of the seed, so a
    /// run is reproducible) or the fixed one.
    pub fn reset(&mut self) -> Result<Vec<f32>, EnvError> {
        let scenario = match &self.source {
            EpisodeSource::Fixed(s) => (**s).clone(),
            EpisodeSource::Sampled {
                catalog,
                pool,
                sizes,
                model,
            } => {
                let episode_seed = self
                    .seed
                    .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    .wrapping_add(self.episodes);
                let (lo, hi) = (*sizes.start(), *sizes.end());
                let size = if hi > lo {
                    let mut rng = kessler_planners::rng::rng(episode_seed, 0x512E);
                    let k = (kessler_planners::rng::unit(&mut rng) * (hi - lo + 1) as f64) as usize;
                    lo + k.min(hi - lo)
                } else {
                    lo
                };
                sample_scenarios(catalog, pool, 1, size, model, episode_seed)
                    .map_err(|e| EnvError::Sample(e.to_string()))?
                    .pop()
                    .ok_or_else(|| EnvError::Sample("no scenario drawn".into()))?
            }
        };
        self.episodes += 1;
        self.problem = Some(scenario.problem()?);
        self.origin = Origin::Parking;
        self.ready_s = 0.0;
        self.dv_km_s = 0.0;
        self.visited = vec![false; scenario.objects().len()];
        self.actions.clear();
        self.observation()
    }

    fn problem_ref(&self) -> Result<&Problem, EnvError> {
        self.problem.as_ref().ok_or(EnvError::Done)
    }

    /// Where the chaser is: what the next leg starts from.
    fn stop(&self) -> Stop {
        Stop {
            origin: self.origin,
            ready_s: self.ready_s,
            arrive_s: 0.0,
            dv_km_s: self.dv_km_s,
        }
    }

    /// Which actions are allowed now: not visited, and a leg the problem's rules admit (one
    /// per slot: padding slots are never allowed).
    pub fn action_mask(&self) -> Result<Vec<bool>, EnvError> {
        let mut mask = action_mask(self.problem_ref()?, &self.stop(), &self.visited);
        mask.resize(self.n_objects().max(mask.len()), false);
        Ok(mask)
    }

    /// Takes action `action` (the next object).
    pub fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let n = self.visited.len();
        if self.problem.is_none() || self.actions.len() >= n {
            return Err(EnvError::Done);
        }
        if action >= n {
            return Err(EnvError::BadAction { action, n });
        }
        if self.visited[action] {
            return Err(EnvError::MaskedAction { action });
        }
        let problem = self.problem_ref()?;
        let leg = match problem.leg(self.origin, action, self.ready_s) {
            Ok(Ok(leg)) => leg,
            _ => return Err(EnvError::MaskedAction { action }),
        };
        // The problem's one rule: a leg over the Δv budget is as masked as one without a
        // transfer.
        let Ok(dv_km_s) = problem.rules().admit(self.dv_km_s, &leg) else {
            return Err(EnvError::MaskedAction { action });
        };
        let t_max = problem.model().max_leg_duration_s();
        let service = problem.rules().service_s;
        let extra_service_s = self.disturbance.draw_s(self.seed, self.episodes, action);
        self.visited[action] = true;
        self.dv_km_s = dv_km_s;
        self.origin = Origin::Object(action);
        self.ready_s = leg.arrive_s + service + extra_service_s;
        self.actions.push(action);
        let complete = self.actions.len() == n;
        let mut reward = -leg.duration_s() / t_max;
        if complete {
            reward += 1.0;
        }
        let observation = self.observation()?;
        let stuck = !complete && !self.action_mask()?.iter().any(|&m| m);
        Ok(Step {
            observation,
            reward,
            done: complete || stuck,
            stuck,
            leg,
            extra_service_s,
        })
    }

    /// The observation at the current time, in the environment's layout
    /// ([`DebrisEnv::with_observation`]; by default the one of the module docs).
    pub fn observation(&self) -> Result<Vec<f32>, EnvError> {
        let problem = self.problem_ref()?;
        let valid = action_mask(problem, &self.stop(), &self.visited);
        crate::features::observe(
            self.observation,
            problem.oracle(),
            self.origin,
            self.ready_s,
            &self.visited,
            &valid,
            self.n_objects().max(self.visited.len()),
        )
    }
}

/// Which actions are allowed from `stop` with `visited` done: not visited, and a leg the
/// problem's rules admit (legs are only computed when the model can refuse one or the rules
/// can: a Δv budget, a horizon).
pub fn action_mask(problem: &Problem, stop: &Stop, visited: &[bool]) -> Vec<bool> {
    let rules = problem.rules();
    let check_legs = !problem.model().legs_always_exist()
        || rules.dv_budget_km_s.is_finite()
        || rules.horizon_s.is_finite();
    (0..visited.len())
        .map(|j| {
            !visited[j]
                && (!check_legs
                    || matches!(
                        problem.leg(stop.origin, j, stop.ready_s),
                        Ok(Ok(leg)) if rules.admit(stop.dv_km_s, &leg).is_ok()
                    ))
        })
        .collect()
}

/// Several environments stepped in parallel (both cores busy while legs are computed).
pub struct VecEnv {
    pub envs: Vec<DebrisEnv>,
}

impl VecEnv {
    pub fn reset_all(&mut self) -> Vec<Result<Vec<f32>, EnvError>> {
        self.envs.par_iter_mut().map(DebrisEnv::reset).collect()
    }

    /// Steps env k with `actions[k]`.
    pub fn step_all(&mut self, actions: &[usize]) -> Vec<Result<Step, EnvError>> {
        self.envs
            .par_iter_mut()
            .zip(actions.par_iter())
            .map(|(e, &a)| e.step(a))
            .collect()
    }
}
