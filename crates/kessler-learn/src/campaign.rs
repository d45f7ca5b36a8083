//! The learned campaign planner (SPEC §10): a `pointer` policy over campaign features —
//! each candidate's leg measured against what is left of the budget and the horizon — that
//! picks the next object; trained by behaviour cloning of a search planner (beam) on the train
//! split.
//!
//! Features ([`CAMPAIGN_FEATURES_VERSION`]), per candidate `j` whose leg from the chaser's
//! state fits the budget left and the horizon (others are all zeros and masked), with
//! `r_j = w_j / max(Δv_j, 1 mm/s)` greedy's ratio and `r*` its best:
//!
//! | # | feature |
//! |---|---|
//! | 0 | ln(r* / r_j): the regret against greedy's choice (the pointer's bias input: an untrained policy is greedy) |
//! | 1 | Δv_j / budget left |
//! | 2 | Δv_j / (1 km/s), clamped to [0, 5] |
//! | 3 | leg time (wait + flight) / time left to the horizon |
//! | 4 | leg time / 1 day |
//! | 5 | wait / 1 day |
//! | 6 | w_j / the mean weight of the candidates |
//! | 7, 8 | sin, cos of ΔΩ (candidate RAAN − chaser RAAN) |
//! | 9, 10 | sin, cos of the candidate's phase ahead of the chaser in the chaser's plane |
//! | 11 | angle between the chaser's and the candidate's planes, rad × 10 |
//! | 12, 13 | smallest and mean plane angle from the candidate to the other unvisited candidates, rad × 10 |
//!
//! Global: budget left / B, time left / H, reachable candidates / candidates.
//!
//! The mask is what the campaign rules allow (SPEC §10) — a leg that fits the budget left and
//! arrives by the horizon — less the objects of weight 0, which add nothing. When none does and refuelling is on, the planner stops
//! at the depot (as greedy does) and asks again.

use std::sync::Arc;
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;
use kessler_orbits::Catalog;
use kessler_planners::campaign::{Campaign, CampaignPlan, CampaignState, Dest};
use kessler_planners::registry::PlannerEntry;
use kessler_planners::scenario::{Mission, ModelSpec, sample_scenarios};
use kessler_planners::{Limit, PlanContext, PlanError};
use kessler_planners::{Objective, Planner, SUBSET_OBJECTIVES};
use kessler_transfers::{Origin, PhasingModel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::TrainError;
pub use crate::features::CAMPAIGN_FEATURES_VERSION;
use crate::features::{Observation, Orbit, put_global, put_row, state_at};
use crate::imitation::{Demo, WarmProgress, WarmStart, clone_behaviour, demo_rollout};
use crate::pointer::{PointerConfig, PointerPolicy};
use crate::policy::{Architecture, Policy, PolicyInput, argmax_masked, to_f32_vec};
use crate::policy_file::{PolicyFile, PolicyFileError, TrainingInfo};
use crate::ppo::Rollout;

/// Legs below this Δv count as this much in greedy's ratio (as the greedy planner counts).
const MIN_DV_KM_S: f64 = 1e-3;

/// What the policy sees at one state, and where each valid action leads.
pub struct CampaignObservation {
    /// `n × 14 + 3` features.
    pub obs: Vec<f32>,
    /// The action mask (one per candidate).
    pub valid: Vec<bool>,
    /// The state after each valid action.
    pub next: Vec<Option<CampaignState>>,
}

fn env_error(e: impl std::fmt::Display) -> PlanError {
    PlanError::Other {
        planner: "ppo".into(),
        message: e.to_string(),
    }
}

/// The observation of `state` (legs computed in parallel; the window bound skips the
/// candidates it rules out).
pub fn observe_campaign(
    campaign: &Campaign,
    ctx: &PlanContext,
    state: &CampaignState,
) -> Result<CampaignObservation, PlanError> {
    let n = campaign.len();
    let next = next_states(campaign, ctx, state)?;
    let valid: Vec<bool> = next.iter().map(Option::is_some).collect();
    let weights = campaign.weights();
    let oracle = campaign.oracle();
    let budget = campaign.budget_km_s();
    let left = campaign.budget_left_km_s(state).max(1e-9);
    let time_left = (campaign.horizon_s() - state.ready_s).max(1.0);
    let leg_of = |j: usize| {
        next[j]
            .as_ref()
            .and_then(|s| s.stops.last())
            .map(|(_, l)| *l)
    };
    let ratio = |j: usize| leg_of(j).map(|l| weights[j] / l.dv_km_s.max(MIN_DV_KM_S));
    let best = (0..n).filter_map(ratio).fold(0.0_f64, f64::max);
    let mean_w = mean_unvisited_weight(campaign, state);
    let chaser = Orbit::of(&state_at(oracle, state.at, state.ready_s).map_err(env_error)?)
        .map_err(env_error)?;
    let orbits = unvisited_orbits(campaign, state);
    let mut obs = vec![0f32; Observation::Campaign.dim(n)];
    for j in 0..n {
        let (Some(leg), Some(o), Some(r)) = (leg_of(j), orbits[j].as_ref(), ratio(j)) else {
            continue;
        };
        let (near, mean) = o.neighbours(j, &orbits);
        let d_raan = o.raan_rad - chaser.raan_rad;
        let (sin_u, cos_u) = chaser.phase(o);
        let day = 86_400.0;
        let row = [
            (best / r).ln().max(0.0),
            (leg.dv_km_s / left).clamp(0.0, 1.0),
            leg.dv_km_s.clamp(0.0, 5.0),
            (leg.duration_s() / time_left).clamp(0.0, 1.0),
            leg.duration_s() / day,
            leg.wait_s / day,
            weights[j] / mean_w,
            d_raan.sin(),
            d_raan.cos(),
            sin_u,
            cos_u,
            10.0 * chaser.plane_angle(o),
            10.0 * near,
            10.0 * mean,
        ];
        put_row(&mut obs, j, row);
    }
    let reachable = valid.iter().filter(|v| **v).count();
    let global = [
        (left / budget).clamp(0.0, 1.0),
        (time_left / campaign.horizon_s()).clamp(0.0, 1.0),
        reachable as f64 / n.max(1) as f64,
    ];
    put_global(&mut obs, n, global);
    Ok(CampaignObservation { obs, valid, next })
}

/// The state after each candidate the campaign rules allow from `state` (None for the
/// others), legs computed in parallel.
fn next_states(
    campaign: &Campaign,
    ctx: &PlanContext,
    state: &CampaignState,
) -> Result<Vec<Option<CampaignState>>, PlanError> {
    let candidates = campaign.candidates(state, false)?;
    let steps: Vec<(usize, Option<CampaignState>)> = candidates
        .par_iter()
        .map(|&(j, _)| campaign.step(ctx, state, Dest::Object(j)).map(|s| (j, s)))
        .collect::<Result<_, _>>()?;
    let mut next: Vec<Option<CampaignState>> = vec![None; campaign.len()];
    for (j, s) in steps {
        next[j] = s;
    }
    Ok(next)
}

/// The mean weight of the objects not visited yet (at least 1e-9, as it divides).
fn mean_unvisited_weight(campaign: &Campaign, state: &CampaignState) -> f64 {
    let weights = campaign.weights();
    let unvisited: Vec<f64> = (0..campaign.len())
        .filter(|&j| !state.visited[j])
        .map(|j| weights[j])
        .collect();
    (unvisited.iter().sum::<f64>() / unvisited.len().max(1) as f64).max(1e-9)
}

/// The orbit now of each object not visited yet. An object without a state now (decayed, or
/// its elements invalid by then) is no candidate and no neighbour.
fn unvisited_orbits(campaign: &Campaign, state: &CampaignState) -> Vec<Option<Orbit>> {
    (0..campaign.len())
        .map(|j| {
            if state.visited[j] {
                return None;
            }
            let s = state_at(campaign.oracle(), Origin::Object(j), state.ready_s).ok()?;
            Orbit::of(&s).ok()
        })
        .collect()
}

/// The learned campaign planner: at each stop the policy's most probable valid object, or
/// (`width` > 1) a beam guided by the policy: each state of a depth is expanded by the policy's
/// `width` most probable objects, and the `width` best children (the campaign beam's rank) go
/// on; the best state seen is the plan.
pub struct CampaignPolicyPlanner {
    policy: Arc<dyn Policy>,
    device: Device,
    digest: String,
    /// Beam width of the decoding (1: follow the most probable object).
    pub width: usize,
}

impl CampaignPolicyPlanner {
    /// The planner of a policy file; it must read campaign features.
    pub fn new(file: &PolicyFile) -> Result<Self, PlanError> {
        let device = Device::flex();
        let policy = file.build(&device).map_err(env_error)?;
        if policy.observation() != Observation::Campaign {
            return Err(env_error(format!(
                "the policy reads {:?} features, not a campaign's ({CAMPAIGN_FEATURES_VERSION}): \
                 train one with `kessler train-campaign`",
                policy.observation()
            )));
        }
        Ok(Self {
            policy: Arc::from(policy),
            device,
            digest: serde_json::to_vec(file)
                .map(|b| kessler_io::digest_hex(&b))
                .unwrap_or_default(),
            width: 1,
        })
    }

    /// A planner for a policy built in memory (it must read campaign features).
    pub fn from_policy(policy: Box<dyn Policy>, device: Device) -> Result<Self, PlanError> {
        if policy.observation() != Observation::Campaign {
            return Err(env_error("the policy does not read campaign features"));
        }
        Ok(Self {
            policy: Arc::from(policy),
            device,
            digest: String::new(),
            width: 1,
        })
    }

    /// The states after the policy's `k` most probable objects from `state`, most probable
    /// first (empty: nothing reachable).
    fn top(
        &self,
        campaign: &Campaign,
        ctx: &PlanContext,
        state: &CampaignState,
        k: usize,
    ) -> Result<Vec<CampaignState>, PlanError> {
        let CampaignObservation {
            obs,
            valid,
            mut next,
        } = observe_campaign(campaign, ctx, state)?;
        if !valid.iter().any(|v| *v) {
            return Ok(Vec::new());
        }
        let input = PolicyInput::new(obs, &valid, 1, &self.device);
        let logits = to_f32_vec(self.policy.logits(&input));
        if logits.iter().any(|x| x.is_nan()) {
            return Err(env_error("the policy gave a non-finite logit"));
        }
        let first = argmax_masked(&logits, &valid)
            .ok_or_else(|| env_error("the policy gave no valid action"))?;
        let mut order: Vec<usize> = (0..valid.len())
            .filter(|&j| valid[j] && j != first)
            .collect();
        order.sort_by(|&a, &b| logits[b].total_cmp(&logits[a]).then(a.cmp(&b)));
        order.insert(0, first);
        Ok(order
            .into_iter()
            .take(k)
            .filter_map(|j| next[j].take())
            .collect())
    }

    /// The next state by the policy (`None`: nothing reachable).
    fn choose(
        &self,
        campaign: &Campaign,
        ctx: &PlanContext,
        state: &CampaignState,
    ) -> Result<Option<CampaignState>, PlanError> {
        Ok(self.top(campaign, ctx, state, 1)?.pop())
    }

    /// The children of `state` in the policy-guided beam; with nothing reachable and some
    /// budget spent, the depot stop (its children come a depth later).
    fn beam_children(
        &self,
        campaign: &Campaign,
        ctx: &PlanContext,
        state: &CampaignState,
    ) -> Result<Vec<CampaignState>, PlanError> {
        let kids = self.top(campaign, ctx, state, self.width)?;
        if kids.is_empty()
            && campaign.refuels()
            && state.dv_since_refuel_km_s > 0.0
            && let Some(refuelled) = campaign.step(ctx, state, Dest::Depot)?
        {
            return Ok(vec![refuelled]);
        }
        Ok(kids)
    }
}

impl Planner for CampaignPolicyPlanner {
    fn name(&self) -> String {
        "ppo".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        SUBSET_OBJECTIVES
    }

    fn fingerprint(&self) -> String {
        format!("ppo policy sha256={}", self.digest)
    }

    fn plan(&self, campaign: &Campaign, _seed: u64) -> Result<CampaignPlan, PlanError> {
        let ctx = PlanContext::new(campaign, None);
        let mut state = campaign.start();
        let mut stopped = None;
        if self.width > 1 {
            let mut best = campaign.start();
            let mut beam = vec![campaign.start()];
            while !beam.is_empty() {
                if ctx.out_of_time() {
                    stopped = Some(Limit::TimeLimit);
                    break;
                }
                let expanded: Vec<Vec<CampaignState>> = beam
                    .par_iter()
                    .map(|s| self.beam_children(campaign, &ctx, s))
                    .collect::<Result<_, _>>()?;
                beam = kessler_planners::campaign::next_beam(
                    campaign,
                    &ctx,
                    expanded.into_iter().flatten(),
                    self.width,
                    &mut best,
                );
            }
            state = best;
        } else {
            state = self.follow(campaign, &ctx, state, &mut stopped)?;
        }
        let mut dests = state.dests();
        while dests.last() == Some(&Dest::Depot) {
            dests.pop();
        }
        ctx.finish_stops(self.name(), &dests, None, stopped)
    }
}

impl CampaignPolicyPlanner {
    /// Greedy decoding from `state`: the most probable object until nothing is reachable
    /// (refuelling first when that makes one reachable).
    fn follow(
        &self,
        campaign: &Campaign,
        ctx: &PlanContext,
        mut state: CampaignState,
        stopped: &mut Option<Limit>,
    ) -> Result<CampaignState, PlanError> {
        loop {
            if ctx.out_of_time() {
                *stopped = Some(Limit::TimeLimit);
                return Ok(state);
            }
            if let Some(next) = self.choose(campaign, ctx, &state)? {
                state = next;
                continue;
            }
            if campaign.refuels()
                && state.dv_since_refuel_km_s > 0.0
                && let Some(refuelled) = campaign.step(ctx, &state, Dest::Depot)?
                && let Some(next) = self.choose(campaign, ctx, &refuelled)?
            {
                state = next;
                continue;
            }
            return Ok(state);
        }
    }
}

/// How a campaign policy is trained (behaviour cloning of an expert campaign planner).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignTraining {
    /// The expert, a campaign planner spec.
    pub expert: String,
    /// Training scenarios the expert plans.
    pub scenarios: usize,
    /// Candidates per scenario.
    pub objects: usize,
    pub epochs: usize,
    pub learning_rate: f64,
    pub batch_size: usize,
    pub hidden: Vec<usize>,
    pub seed: u64,
}

impl Default for CampaignTraining {
    fn default() -> Self {
        Self {
            expert: "beam[width=16]".into(),
            scenarios: 200,
            objects: 50,
            epochs: 60,
            learning_rate: 1e-3,
            batch_size: 64,
            hidden: vec![64, 64],
            seed: 0,
        }
    }
}

/// Most training campaigns accepted (a bigger number is a typo: each is an expert plan).
pub const MAX_CAMPAIGN_SCENARIOS: usize = 100_000;
/// Fewest candidates of a training campaign: with fewer there is no choice to learn.
pub const MIN_CAMPAIGN_OBJECTS: usize = 3;
/// Most candidates of a training campaign.
pub const MAX_CAMPAIGN_OBJECTS: usize = 1_000;

impl CampaignTraining {
    /// Refuses settings it cannot train with, naming the option and its range, before the
    /// expert plans anything.
    pub fn validate(&self) -> Result<(), TrainError> {
        let bad = |m: String| Err(config(m));
        if !(1..=MAX_CAMPAIGN_SCENARIOS).contains(&self.scenarios) {
            return bad(format!(
                "scenarios must be in 1..={MAX_CAMPAIGN_SCENARIOS}, got {}",
                self.scenarios
            ));
        }
        if !(MIN_CAMPAIGN_OBJECTS..=MAX_CAMPAIGN_OBJECTS).contains(&self.objects) {
            return bad(format!(
                "objects must be in {MIN_CAMPAIGN_OBJECTS}..={MAX_CAMPAIGN_OBJECTS}, got {}",
                self.objects
            ));
        }
        crate::policy::check_fit_settings(
            &self.hidden,
            self.epochs,
            self.batch_size,
            self.learning_rate,
        )
    }
}

/// What a campaign training did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CampaignTrainingReport {
    pub demonstrations: usize,
    /// The expert's mean visits on its scenarios.
    pub expert_mean_visits: f64,
    /// Fraction of stops where the policy's choice is the expert's.
    pub agreement: f64,
    pub wall_time_s: f64,
}

/// Trains a campaign policy on the train splits (70/15/15, the default split seed) of
/// `catalogs`, scenario k drawn from catalog k mod their number: the expert plans `scenarios`
/// campaigns of `mission` (phasing model), its stops are replayed into (observation, mask,
/// choice, weight still to come) and the pointer is fitted to its choices.
pub fn train_campaign_policy(
    catalogs: &[(String, Catalog)],
    mission: Mission,
    opts: &CampaignTraining,
    progress: &(dyn Fn(WarmProgress) + Sync),
) -> Result<(PolicyFile, CampaignTrainingReport), TrainError> {
    let started = Instant::now();
    opts.validate()?;
    let expert = kessler_planners::PlannerRegistry::builtin()
        .build(&opts.expert, mission.objective)
        .map_err(|e| config(format!("expert: {e}")))?;
    let model = ModelSpec::Phasing(PhasingModel::default());
    let n = opts.objects;
    if catalogs.is_empty() {
        return Err(config("no catalog to train on".into()));
    }
    let episodes = expert_episodes(catalogs, mission, &model, expert.as_ref(), opts, progress)?;
    let visits: usize = episodes.iter().map(|(_, v)| v).sum();
    let (rollout, returns) = demo_rollout(
        episodes.iter().map(|(steps, _)| steps.as_slice()),
        Observation::Campaign.dim(n),
        n,
    );
    if returns.is_empty() {
        return Err(config(
            "the expert visited nothing: no demonstrations".into(),
        ));
    }
    let (plain, agreement) = fit_campaign_policy(&rollout, &returns, opts, progress)?;
    let wall = started.elapsed().as_secs_f64();
    let training = campaign_training_info(catalogs, model, opts, returns.len(), wall);
    let file = PolicyFile::new(&plain, training);
    Ok((
        file,
        CampaignTrainingReport {
            demonstrations: returns.len(),
            expert_mean_visits: visits as f64 / episodes.len().max(1) as f64,
            agreement,
            wall_time_s: wall,
        },
    ))
}

/// Every failure of a campaign training is a bad configuration (of the expert, the
/// catalogues or the shape), reported as the trainer reports its own.
fn config(message: String) -> TrainError {
    TrainError::Config(message)
}

/// The expert's demonstrations on `opts.scenarios` campaigns of `mission`, scenario k drawn
/// from the train split of catalog k mod their number, each with the expert's visits.
fn expert_episodes(
    catalogs: &[(String, Catalog)],
    mission: Mission,
    model: &ModelSpec,
    expert: &dyn Planner,
    opts: &CampaignTraining,
    progress: &(dyn Fn(WarmProgress) + Sync),
) -> Result<Vec<(Vec<Demo>, usize)>, TrainError> {
    let pools: Vec<Vec<usize>> = catalogs
        .iter()
        .map(|(_, c)| {
            kessler_planners::scenario::split_objects(
                c,
                kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED,
            )
            .train
        })
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    (0..opts.scenarios)
        .into_par_iter()
        .map(|k| {
            let seed = opts.seed ^ 0xCA4A_0000_0000_0000 ^ k as u64;
            let source = k % catalogs.len();
            let scenario = sample_scenarios(
                &catalogs[source].1,
                &pools[source],
                1,
                opts.objects,
                model,
                seed,
            )
            .map_err(|e| config(e.to_string()))?
            .pop()
            .ok_or_else(|| config("no scenario drawn".into()))?
            .with_mission(mission, &[])
            .map_err(|e| config(e.to_string()))?;
            let campaign = scenario.problem().map_err(|e| config(e.to_string()))?;
            let episode = expert_demos(&campaign, expert, seed)?;
            let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(WarmProgress::Expert {
                done: finished,
                total: opts.scenarios,
            });
            Ok(episode)
        })
        .collect()
}

/// The expert's plan of `campaign` replayed into its demonstrations: the observation, the
/// mask and the expert's choice at each of its object stops, with the weight still to come;
/// and the expert's visits.
fn expert_demos(
    campaign: &Campaign,
    expert: &dyn Planner,
    seed: u64,
) -> Result<(Vec<Demo>, usize), TrainError> {
    let plan = expert
        .plan(campaign, seed)
        .map_err(|e| config(format!("expert: {e}")))?;
    let ctx = PlanContext::new(campaign, None);
    let mut state = campaign.start();
    let mut demos = Vec::new();
    let weights = campaign.weights();
    for (d, _) in &plan.stops {
        if let Dest::Object(j) = d {
            let o = observe_campaign(campaign, &ctx, &state).map_err(|e| config(e.to_string()))?;
            if o.valid[*j] {
                demos.push((o.obs, o.valid, *j));
            }
        }
        state = campaign
            .step(&ctx, &state, *d)
            .map_err(|e| config(e.to_string()))?
            .ok_or_else(|| config("the expert's campaign does not fly".into()))?;
    }
    // The value target: the weight still to come from each stop (/10).
    let mut to_come: f64 = plan.order.iter().map(|&j| weights[j]).sum();
    let mut out = Vec::with_capacity(demos.len());
    for (obs, valid, j) in demos {
        out.push((obs, valid, j, to_come / 10.0));
        to_come -= weights[j];
    }
    Ok((out, plan.visits))
}

/// A `pointer` over campaign features of `opts.hidden`, fitted to the demonstrations; returns
/// it without autodiff, and its agreement with the expert.
fn fit_campaign_policy(
    rollout: &Rollout,
    returns: &[f64],
    opts: &CampaignTraining,
    progress: &(dyn Fn(WarmProgress) + Sync),
) -> Result<(PointerPolicy, f64), TrainError> {
    let shape = PointerConfig {
        features: CAMPAIGN_FEATURES_VERSION.into(),
        hidden: opts.hidden.clone(),
        ..PointerConfig::default()
    };
    shape.validate().map_err(config)?;
    let device = Device::flex().autodiff();
    let policy: PointerPolicy = shape.init_policy(opts.seed, &device);
    let warm = WarmStart {
        expert: opts.expert.clone(),
        scenarios: opts.scenarios,
        epochs: opts.epochs,
        learning_rate: opts.learning_rate,
        batch_size: opts.batch_size,
    };
    let (fitted, agreement) = clone_behaviour(
        policy, rollout, returns, &warm, 0.5, 0.5, opts.seed, &device, progress,
    )?;
    Ok((fitted.valid(), agreement))
}

/// How a campaign policy was trained, as its file records it (`steps`: the demonstrations).
fn campaign_training_info(
    catalogs: &[(String, Catalog)],
    model: ModelSpec,
    opts: &CampaignTraining,
    steps: usize,
    wall_time_s: f64,
) -> TrainingInfo {
    TrainingInfo {
        steps: steps as u64,
        updates: opts.epochs as u64,
        episodes: opts.scenarios as u64,
        seed: opts.seed,
        envs: 1,
        catalog: catalogs
            .iter()
            .map(|(l, _)| l.as_str())
            .collect::<Vec<_>>()
            .join(" + "),
        split: "train".into(),
        objects_per_episode: opts.objects,
        max_objects_per_episode: None,
        model,
        disturbance_mean_s: 0.0,
        wall_time_s,
        ppo: Default::default(),
    }
}

/// The campaign policy shipped with kessler: imitation of `beam[width=16]` on the train
/// splits of the built-in Iridium 33 and Cosmos 2251 files (docs/campaigns.md says how).
const SHIPPED_CAMPAIGN_POLICY: &str = include_str!("../policies/ppo-campaign.json");

/// The shipped campaign policy, parsed and checked.
pub fn shipped_campaign_policy() -> Result<PolicyFile, PolicyFileError> {
    PolicyFile::from_json(SHIPPED_CAMPAIGN_POLICY, "the shipped campaign policy")
}

/// Options of the campaign `ppo` planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignPpoOptions {
    /// Policy file, or `default` (the shipped campaign policy).
    pub policy: String,
    /// `auto` (`guided` with the shipped policy; with another, `greedy` at width 1 and `beam`
    /// wider), `guided` (the learned leg-Δv guide steering a narrow search of `width` states
    /// and `expand` exact legs a batch, no incumbent: the fast mode), `greedy` (the policy's
    /// most probable object at each stop) or `beam` (a beam of `width` over the policy).
    pub decode: String,
    /// States kept per depth (`guided`, `beam`).
    pub width: usize,
    /// `guided`: exact legs a batch.
    pub expand: usize,
    /// `guided`: `default` (the shipped leg-Δv guide), `plane`, `bound` or a leg-dv guide file.
    pub guide: String,
}

/// The campaign `ppo`'s defaults: the fast mode, at about greedy's time.
pub const CAMPAIGN_PPO_WIDTH: usize = 4;
/// Exact legs a batch of the campaign `ppo`'s guided decoding.
pub const CAMPAIGN_PPO_EXPAND: usize = 4;

impl Default for CampaignPpoOptions {
    fn default() -> Self {
        Self {
            policy: "default".into(),
            decode: "auto".into(),
            width: CAMPAIGN_PPO_WIDTH,
            expand: CAMPAIGN_PPO_EXPAND,
            guide: "default".into(),
        }
    }
}

/// The campaign `ppo` entry (objectives `max-visits`, `max-weight`): the fast mode (the
/// learned leg-Δv guide steering a narrow search) or the learned campaign policy,
/// `default_policy` (or the shipped one) the default of its `policy` option.
pub fn campaign_ppo_entry(default_policy: Option<&std::path::Path>) -> PlannerEntry {
    let defaults = CampaignPpoOptions {
        policy: default_policy.map_or_else(|| "default".into(), |p| p.display().to_string()),
        ..CampaignPpoOptions::default()
    };
    PlannerEntry::new(
        ("ppo", SUBSET_OBJECTIVES),
        "the learned campaign planner's fast mode: the learned leg-Δv guide steering a narrow \
         search (decode=guided, the default); or the learned campaign policy (pointer over \
         budget- and time-aware leg features) decoded greedily or as a beam",
        kessler_planners::registry::options_of(&defaults),
        |opts, _, _| {
            let o: CampaignPpoOptions = kessler_planners::registry::from_options(opts)?;
            if !(1..=64).contains(&o.width) {
                return Err(format!("width: {} must be in 1..=64", o.width));
            }
            let decode = match o.decode.as_str() {
                "auto" if o.policy == "default" => "guided",
                "auto" if o.width == 1 => "greedy",
                "auto" => "beam",
                d @ ("guided" | "greedy" | "beam") => d,
                other => {
                    return Err(format!(
                        "decode must be auto, guided, greedy or beam, got {other:?}"
                    ));
                }
            };
            if decode == "guided" {
                let guided = crate::campaign_guided::CampaignGuidedOptions {
                    width: o.width,
                    expand: o.expand,
                    incumbent: false,
                    guide: o.guide.clone(),
                    time_limit_s: None,
                };
                let p = crate::campaign_guided::CampaignGuidedPlanner::new(&guided, "ppo")
                    .map_err(|e| e.to_string())?;
                return Ok(Box::new(p) as Box<dyn Planner>);
            }
            let file = if o.policy == "default" {
                shipped_campaign_policy().map_err(|e| e.to_string())?
            } else {
                PolicyFile::load(std::path::Path::new(&o.policy)).map_err(|e| e.to_string())?
            };
            let mut planner = CampaignPolicyPlanner::new(&file).map_err(|e| e.to_string())?;
            planner.width = if decode == "greedy" { 1 } else { o.width };
            Ok(Box::new(planner) as Box<dyn Planner>)
        },
    )
}
