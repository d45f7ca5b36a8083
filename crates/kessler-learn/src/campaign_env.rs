//! The campaign environment (SPEC §10), the tour environment's sibling over the same
//! [`Problem`]: one step = the next object to visit within the budget and the horizon; the
//! observation is the campaign policy's (`campaign-v1` features, [`observe_campaign`]); the mask
//! the objects the rules allow now; the reward the weight of the object reached (1 for
//! `max-visits`). When nothing is reachable and a depot is on, the chaser refuels there if that
//! makes an object reachable; the episode ends when nothing is.
//!
//! Every move goes through the problem's one rule, so the stops an episode flew are a plan that
//! `kessler score` accepts as it is ([`CampaignEnv::stops`]).

use kessler_orbits::Catalog;
use kessler_planners::scenario::{Mission, ModelSpec, Scenario, sample_scenarios};
use kessler_planners::{Dest, Flight, PlanContext, Problem};
use kessler_transfers::Leg;

use crate::campaign::{CampaignObservation, observe_campaign};
use crate::error::EnvError;
use crate::features::Observation;

/// Where a campaign environment's episodes come from.
#[derive(Clone)]
pub enum CampaignSource {
    /// The same campaign every episode.
    Fixed(Box<Scenario>),
    /// A fresh campaign per reset: `objects` candidates drawn from `pool` (object indices of
    /// `catalog`) as `kessler scenario sample` does, under `mission` and `model`.
    Sampled {
        catalog: Box<Catalog>,
        pool: Vec<usize>,
        objects: usize,
        mission: Mission,
        /// Boxed: the model's parameters would make this variant large.
        model: Box<ModelSpec>,
    },
}

/// One step's outcome.
#[derive(Debug, Clone)]
pub struct CampaignStep {
    pub observation: Vec<f32>,
    /// The visited object's weight (0 when the episode had ended).
    pub reward: f64,
    /// Nothing is reachable any more.
    pub done: bool,
    /// The legs flown in this step: the object's, then the depot's when the chaser had to
    /// refuel to reach anything further.
    pub legs: Vec<(Dest, Leg)>,
}

/// The campaign environment.
pub struct CampaignEnv {
    source: CampaignSource,
    seed: u64,
    episodes: u64,
    problem: Option<Problem>,
    state: Option<Flight>,
    observed: Option<CampaignObservation>,
}

impl CampaignEnv {
    /// An environment over `source`; episode `k` of a sampled source draws its campaign from
    /// `seed` and `k`. A fixed scenario must be a campaign (an objective that chooses a subset).
    pub fn new(source: CampaignSource, seed: u64) -> Result<Self, EnvError> {
        let objective = match &source {
            CampaignSource::Fixed(s) => s.objective(),
            CampaignSource::Sampled { mission, .. } => mission.objective,
        };
        if objective.visits_all() {
            return Err(EnvError::Sample(format!(
                "the campaign environment chooses which objects to visit; objective \
                 {objective} visits every object (the tour environment plans it)"
            )));
        }
        if let CampaignSource::Sampled { pool, objects, .. } = &source
            && (*objects == 0 || pool.len() < *objects)
        {
            return Err(EnvError::Sample(format!(
                "{objects} candidates from a pool of {}",
                pool.len()
            )));
        }
        Ok(Self {
            source,
            seed,
            episodes: 0,
            problem: None,
            state: None,
            observed: None,
        })
    }

    /// Counts episodes afresh from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.seed = seed;
        self.episodes = 0;
    }

    /// Candidates per episode (action slots).
    pub fn n_objects(&self) -> usize {
        match &self.source {
            CampaignSource::Fixed(s) => s.objects().len(),
            CampaignSource::Sampled { objects, .. } => *objects,
        }
    }

    pub fn obs_dim(&self) -> usize {
        Observation::Campaign.dim(self.n_objects())
    }

    /// The episode's problem (after a reset).
    pub fn problem(&self) -> Option<&Problem> {
        self.problem.as_ref()
    }

    /// The stops flown so far with their legs: a plan `score` accepts.
    pub fn flown(&self) -> &[(Dest, Leg)] {
        self.state.as_ref().map_or(&[], |s| s.stops.as_slice())
    }

    /// The stops flown so far, without their legs.
    pub fn stops(&self) -> Vec<Dest> {
        self.flown().iter().map(|(d, _)| *d).collect()
    }

    /// Starts an episode; returns its first observation.
    pub fn reset(&mut self) -> Result<Vec<f32>, EnvError> {
        let scenario = match &self.source {
            CampaignSource::Fixed(s) => (**s).clone(),
            CampaignSource::Sampled {
                catalog,
                pool,
                objects,
                mission,
                model,
            } => {
                let seed = self.seed ^ 0xCA4E_0000_0000_0000 ^ self.episodes;
                sample_scenarios(catalog, pool, 1, *objects, model, seed)
                    .map_err(|e| EnvError::Sample(e.to_string()))?
                    .pop()
                    .ok_or_else(|| EnvError::Sample("no scenario drawn".into()))?
                    .with_mission(*mission, &[])?
            }
        };
        self.episodes += 1;
        let problem = scenario.problem()?;
        let state = problem.start();
        self.state = Some(state);
        self.problem = Some(problem);
        self.observe()?;
        self.observation()
    }

    /// The objects that may be visited now.
    pub fn action_mask(&self) -> Result<Vec<bool>, EnvError> {
        Ok(self.observed.as_ref().ok_or(EnvError::Done)?.valid.clone())
    }

    /// Visits object `action`.
    pub fn step(&mut self, action: usize) -> Result<CampaignStep, EnvError> {
        let n = self.n_objects();
        let observed = self.observed.as_mut().ok_or(EnvError::Done)?;
        if action >= n {
            return Err(EnvError::BadAction { action, n });
        }
        let next = match observed.next.get_mut(action).and_then(Option::take) {
            Some(next) => next,
            None => return Err(EnvError::MaskedAction { action }),
        };
        let before = self.state.as_ref().map_or(0, |s| s.stops.len());
        let reward = next.weight - self.state.as_ref().map_or(0.0, |s| s.weight);
        self.state = Some(next);
        self.observe()?;
        let state = self.state.as_ref().ok_or(EnvError::Done)?;
        Ok(CampaignStep {
            observation: self.observation()?,
            reward,
            done: !self.action_mask()?.iter().any(|v| *v),
            legs: state.stops[before..].to_vec(),
        })
    }

    fn observation(&self) -> Result<Vec<f32>, EnvError> {
        Ok(self.observed.as_ref().ok_or(EnvError::Done)?.obs.clone())
    }

    /// Observes the state; when nothing is reachable, refuels if that makes something
    /// reachable (the stop is then part of the state).
    fn observe(&mut self) -> Result<(), EnvError> {
        let (Some(problem), Some(state)) = (&self.problem, &self.state) else {
            return Err(EnvError::Done);
        };
        let ctx = PlanContext::new(problem, None);
        let state_error = |e: kessler_planners::PlanError| EnvError::State(e.to_string());
        let mut observed = observe_campaign(problem, &ctx, state).map_err(state_error)?;
        if !observed.valid.iter().any(|v| *v)
            && problem.refuels()
            && state.dv_since_refuel_km_s > 0.0
            && let Some(refuelled) = problem
                .step(&ctx, state, Dest::Depot)
                .map_err(state_error)?
        {
            let after = observe_campaign(problem, &ctx, &refuelled).map_err(state_error)?;
            if after.valid.iter().any(|v| *v) {
                observed = after;
                self.state = Some(refuelled);
            }
        }
        self.observed = Some(observed);
        Ok(())
    }
}
