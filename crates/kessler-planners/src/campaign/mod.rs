//! Budgeted campaigns (SPEC §10): which debris to visit, and in what order, within a Δv budget
//! and a horizon, with optional refuelling at a depot.
//!
//! - [`Campaign`]: one scenario's campaign — its leg oracle, mission and weights — and the one
//!   rule of a move ([`Campaign::step`]: a leg that fits the budget left and the horizon), used
//!   by every planner and by [`Campaign::fly`], which checks a given plan (`kessler score`).
//! - [`CampaignPlanner`]: `greedy`, `beam`, `ga`, `local` and `exact` (see
//!   [`registry::CampaignRegistry`]); every plan they return flies under [`Campaign::fly`].
//!
//! A plan is a list of stops ([`Dest`]): objects, each at most once, and depot stops in between
//! when refuelling is on. The objective is the visited weight (every weight 1 for
//! `max-visits`); ties go to less total Δv, then to an earlier final arrival
//! ([`Outcome::beats`]).

mod beam;
mod exact;
mod greedy;
pub mod registry;
mod search;

use kessler_orbits::NoradId;
use kessler_transfers::oracle::OracleError;
use kessler_transfers::{Leg, LegError, LegOracle, Origin};
use serde::Serialize;

use crate::plan::{Limit, PlanContext, PlanError, PlanStats};
use crate::scenario::{Mission, Objective};

pub use beam::{CampaignBeam, CampaignBeamOptions, next_beam};
pub use exact::{CampaignExact, CampaignExactOptions};
pub use greedy::CampaignGreedy;
pub use registry::{CampaignPlannerEntry, CampaignRegistry, NamedCampaignPlanner};
pub use search::{CampaignGa, CampaignGaOptions, CampaignLocal, CampaignLocalOptions};

/// Where a leg of a campaign goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Dest {
    /// Object `i` of the scenario (an index).
    Object(usize),
    /// The refuelling depot.
    Depot,
}

impl Dest {
    /// Where the chaser is after the leg.
    pub fn origin(self) -> Origin {
        match self {
            Self::Object(i) => Origin::Object(i),
            Self::Depot => Origin::Depot,
        }
    }
}

/// One scenario's campaign: the legs, the limits and the weights.
#[derive(Debug)]
pub struct Campaign {
    oracle: LegOracle,
    mission: Mission,
    weights: Vec<f64>,
}

/// Where a campaign stands after some stops: enough to take the next one and to score it.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignState {
    pub at: Origin,
    /// When the chaser may leave (arrival + service or refuel time; 0 at the start).
    pub ready_s: f64,
    /// The last arrival (0 at the start): what the horizon limits.
    pub end_s: f64,
    /// Δv spent since the start or the last refuel, km/s (never above the budget).
    pub dv_since_refuel_km_s: f64,
    /// Δv spent in all, km/s.
    pub dv_km_s: f64,
    pub weight: f64,
    pub visits: usize,
    pub refuels: usize,
    pub visited: Vec<bool>,
    /// The stops so far and their legs.
    pub stops: Vec<(Dest, Leg)>,
}

impl CampaignState {
    /// The result so far, for comparison.
    pub fn outcome(&self) -> Outcome {
        Outcome {
            weight: self.weight,
            dv_km_s: self.dv_km_s,
            end_s: self.end_s,
        }
    }

    /// The visited objects in order.
    pub fn sequence(&self) -> Vec<usize> {
        self.stops
            .iter()
            .filter_map(|(d, _)| match d {
                Dest::Object(i) => Some(*i),
                Dest::Depot => None,
            })
            .collect()
    }

    /// The stops without their legs.
    pub fn dests(&self) -> Vec<Dest> {
        self.stops.iter().map(|(d, _)| *d).collect()
    }
}

/// What a campaign plan achieves, in the order it is judged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    pub weight: f64,
    pub dv_km_s: f64,
    pub end_s: f64,
}

impl Outcome {
    /// SPEC §10: more weight; at equal weight less total Δv; then an earlier final arrival.
    /// Weights equal to a relative 1e-12 are equal: the same set summed in another order must
    /// not win on rounding.
    pub fn beats(&self, other: &Outcome) -> bool {
        let scale = self.weight.abs().max(other.weight.abs()).max(1.0);
        if (self.weight - other.weight).abs() > 1e-12 * scale {
            return self.weight > other.weight;
        }
        if self.dv_km_s != other.dv_km_s {
            return self.dv_km_s < other.dv_km_s;
        }
        self.end_s < other.end_s
    }
}

/// Why a stop cannot be taken (what [`Campaign::fly`] reports about a given plan).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StopError {
    #[error("object {norad} is visited twice")]
    Revisit { norad: NoradId },
    #[error("the scenario has no refuelling depot")]
    NoDepot,
    #[error("two depot stops in a row")]
    DepotTwice,
    #[error("no leg: {0}")]
    NoLeg(LegError),
    #[error(
        "the leg costs {}{dv_km_s:.4} km/s but only {left_km_s:.4} km/s of the {budget_km_s} km/s budget is left",
        if *at_least { "at least " } else { "" }
    )]
    OverBudget {
        /// The leg's Δv, or (`at_least`) the model's lower bound on it.
        dv_km_s: f64,
        left_km_s: f64,
        budget_km_s: f64,
        /// Rejected by the window bound, without computing the leg.
        at_least: bool,
    },
    #[error("the leg arrives at {arrive_s:.1} s, after the horizon of {horizon_s} s")]
    PastHorizon { arrive_s: f64, horizon_s: f64 },
}

/// A given plan that does not fly ([`Campaign::fly`]): which stop and why.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    #[error("stop {stop} ({to}): {error}")]
    Stop {
        /// 1-based, as a reader counts.
        stop: usize,
        /// The stop's destination as a reader names it (`NORAD n`, `depot`).
        to: String,
        error: StopError,
    },
    #[error("object index {index} out of range ({len} objects)")]
    BadIndex { index: usize, len: usize },
    #[error(transparent)]
    Oracle(#[from] OracleError),
}

impl Campaign {
    /// A campaign over `oracle`'s objects (`weights`: one per object; an oracle with a depot
    /// when `mission` refuels). [`crate::scenario::Scenario::campaign`] builds one from a file.
    pub fn new(oracle: LegOracle, mission: Mission, weights: Vec<f64>) -> Self {
        let mut weights = weights;
        weights.resize(oracle.len(), 1.0);
        if mission.objective == Objective::MaxVisits {
            weights.iter_mut().for_each(|w| *w = 1.0);
        }
        Self {
            oracle,
            mission,
            weights,
        }
    }

    pub fn oracle(&self) -> &LegOracle {
        &self.oracle
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Candidate objects.
    pub fn len(&self) -> usize {
        self.oracle.len()
    }

    pub fn is_empty(&self) -> bool {
        self.oracle.is_empty()
    }

    pub fn budget_km_s(&self) -> f64 {
        self.mission.dv_budget_km_s
    }

    pub fn horizon_s(&self) -> f64 {
        self.mission.horizon_s
    }

    /// Whether the depot may be used.
    pub fn refuels(&self) -> bool {
        self.mission.refuel.is_some() && self.oracle.depot().is_some()
    }

    /// The chaser in the parking orbit at t0, nothing spent.
    pub fn start(&self) -> CampaignState {
        CampaignState {
            at: Origin::Parking,
            ready_s: 0.0,
            end_s: 0.0,
            dv_since_refuel_km_s: 0.0,
            dv_km_s: 0.0,
            weight: 0.0,
            visits: 0,
            refuels: 0,
            visited: vec![false; self.len()],
            stops: Vec::new(),
        }
    }

    /// Whether `to` may follow `state` at all (not yet visited; a depot that exists and is
    /// not where the chaser is), before any leg is computed.
    pub fn allowed(&self, state: &CampaignState, to: Dest) -> Result<(), StopError> {
        match to {
            Dest::Object(i) if state.visited[i] => Err(StopError::Revisit {
                norad: self.oracle.objects()[i].norad,
            }),
            Dest::Object(_) => Ok(()),
            Dest::Depot if !self.refuels() => Err(StopError::NoDepot),
            Dest::Depot if state.at == Origin::Depot => Err(StopError::DepotTwice),
            Dest::Depot => Ok(()),
        }
    }

    /// Δv left before the next refuel, km/s.
    pub fn budget_left_km_s(&self, state: &CampaignState) -> f64 {
        self.mission.dv_budget_km_s - state.dv_since_refuel_km_s
    }

    /// The model's lower bound on the next leg's Δv to `to` (0 when the model has none).
    pub fn dv_lower_bound_km_s(&self, state: &CampaignState, to: Dest) -> Result<f64, OracleError> {
        self.oracle
            .dv_lower_bound_km_s(state.at, to.origin(), state.ready_s)
    }

    /// The state after a stop at `to`, or why it cannot be made: the one rule every planner
    /// and [`Campaign::fly`] apply. A leg is taken when its Δv fits what is left of the budget
    /// (`dv_since_refuel + Δv ≤ B`, evaluated in that order everywhere) and it arrives by the
    /// horizon; the window bound rejects a leg before it is computed when it alone exceeds
    /// what is left.
    pub fn try_step(
        &self,
        state: &CampaignState,
        to: Dest,
    ) -> Result<Result<CampaignState, StopError>, OracleError> {
        if let Err(e) = self.allowed(state, to) {
            return Ok(Err(e));
        }
        let budget = self.mission.dv_budget_km_s;
        let left = budget - state.dv_since_refuel_km_s;
        let bound = self.dv_lower_bound_km_s(state, to)?;
        if bound > left {
            return Ok(Err(StopError::OverBudget {
                dv_km_s: bound,
                left_km_s: left,
                budget_km_s: budget,
                at_least: true,
            }));
        }
        let leg = match self
            .oracle
            .leg_between(state.at, to.origin(), state.ready_s)?
        {
            Ok(leg) => leg,
            Err(e) => return Ok(Err(StopError::NoLeg(e))),
        };
        let dv_since = state.dv_since_refuel_km_s + leg.dv_km_s;
        // A NaN Δv (never from a model, but cheap to refuse) fails the check too.
        if dv_since.is_nan() || dv_since > budget {
            return Ok(Err(StopError::OverBudget {
                dv_km_s: leg.dv_km_s,
                left_km_s: left,
                budget_km_s: budget,
                at_least: false,
            }));
        }
        if leg.arrive_s.is_nan() || leg.arrive_s > self.mission.horizon_s {
            return Ok(Err(StopError::PastHorizon {
                arrive_s: leg.arrive_s,
                horizon_s: self.mission.horizon_s,
            }));
        }
        let mut next = state.clone();
        next.at = to.origin();
        next.end_s = leg.arrive_s;
        next.dv_km_s = state.dv_km_s + leg.dv_km_s;
        match to {
            Dest::Object(i) => {
                next.ready_s = leg.arrive_s + self.mission.service_s;
                next.dv_since_refuel_km_s = dv_since;
                next.weight = state.weight + self.weights[i];
                next.visits += 1;
                next.visited[i] = true;
            }
            Dest::Depot => {
                let refuel_s = self.mission.refuel.map_or(0.0, |r| r.refuel_s);
                next.ready_s = leg.arrive_s + refuel_s;
                next.dv_since_refuel_km_s = 0.0;
                next.refuels += 1;
            }
        }
        next.stops.push((to, leg));
        Ok(Ok(next))
    }

    /// [`Campaign::try_step`] for planners: `None` when the stop cannot be made; counts the
    /// query.
    pub fn step(
        &self,
        ctx: &PlanContext,
        state: &CampaignState,
        to: Dest,
    ) -> Result<Option<CampaignState>, PlanError> {
        ctx.count_leg_query();
        Ok(self.try_step(state, to)?.ok())
    }

    /// Flies a given list of stops from the start, checking every rule; the first stop that
    /// breaks one is the error (1-based, with the destination named).
    pub fn fly(&self, dests: &[Dest]) -> Result<CampaignState, FlyError> {
        let mut state = self.start();
        for (k, &to) in dests.iter().enumerate() {
            if let Dest::Object(i) = to
                && i >= self.len()
            {
                return Err(FlyError::BadIndex {
                    index: i,
                    len: self.len(),
                });
            }
            match self.try_step(&state, to)? {
                Ok(next) => state = next,
                Err(error) => {
                    return Err(FlyError::Stop {
                        stop: k + 1,
                        to: self.dest_name(to),
                        error,
                    });
                }
            }
        }
        Ok(state)
    }

    /// `NORAD n` or `depot`.
    pub fn dest_name(&self, to: Dest) -> String {
        match to {
            Dest::Object(i) => self
                .oracle
                .objects()
                .get(i)
                .map_or_else(|| format!("object #{i}"), |o| format!("NORAD {}", o.norad)),
            Dest::Depot => "depot".into(),
        }
    }

    /// The finished plan of a planner: re-flies `dests` with [`Campaign::fly`] (so a plan is
    /// exactly what `score` would say of it), with the context's counters.
    pub fn finish(
        &self,
        ctx: &PlanContext,
        planner: String,
        dests: &[Dest],
        proven_optimal: Option<bool>,
        stopped_by: Option<Limit>,
    ) -> Result<CampaignPlan, PlanError> {
        let state = self.fly(dests).map_err(|e| PlanError::Other {
            planner: planner.clone(),
            message: format!("the planned campaign does not fly (a planner bug): {e}"),
        })?;
        Ok(CampaignPlan::new(
            planner,
            self,
            state,
            proven_optimal,
            ctx.stats(stopped_by),
        ))
    }

    /// The destinations worth trying next from `state`: unvisited objects whose lower bound
    /// fits the budget left, with that bound, in index order; objects of weight 0 only with
    /// `zero_weight` (they add nothing, but a search may pass through one on its way).
    pub fn candidates(
        &self,
        state: &CampaignState,
        zero_weight: bool,
    ) -> Result<Vec<(usize, f64)>, PlanError> {
        let left = self.budget_left_km_s(state);
        let mut out = Vec::new();
        for j in 0..self.len() {
            if state.visited[j] || (!zero_weight && self.weights[j] <= 0.0) {
                continue;
            }
            let bound = self.dv_lower_bound_km_s(state, Dest::Object(j))?;
            if bound <= left {
                out.push((j, bound));
            }
        }
        Ok(out)
    }
}

/// A campaign planner's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignPlan {
    pub planner: String,
    /// The stops in order, with their legs.
    pub stops: Vec<(Dest, Leg)>,
    /// The visited objects in order (indices).
    pub sequence: Vec<usize>,
    /// The same as NORAD ids.
    pub norad: Vec<NoradId>,
    pub visits: usize,
    pub weight: f64,
    pub refuels: usize,
    /// Δv spent in all, km/s.
    pub dv_km_s: f64,
    /// The final arrival, s after t0 (0 when nothing is visited).
    pub end_s: f64,
    /// `Some(true)`: proven optimal; `Some(false)`: an exact planner could not prove it.
    pub proven_optimal: Option<bool>,
    pub stats: PlanStats,
}

impl CampaignPlan {
    fn new(
        planner: String,
        campaign: &Campaign,
        state: CampaignState,
        proven_optimal: Option<bool>,
        stats: PlanStats,
    ) -> Self {
        let sequence = state.sequence();
        let norad = sequence
            .iter()
            .map(|&i| campaign.oracle.objects()[i].norad)
            .collect();
        Self {
            planner,
            sequence,
            norad,
            visits: state.visits,
            weight: state.weight,
            refuels: state.refuels,
            dv_km_s: state.dv_km_s,
            end_s: state.end_s,
            stops: state.stops,
            proven_optimal,
            stats,
        }
    }

    pub fn outcome(&self) -> Outcome {
        Outcome {
            weight: self.weight,
            dv_km_s: self.dv_km_s,
            end_s: self.end_s,
        }
    }

    pub fn dests(&self) -> Vec<Dest> {
        self.stops.iter().map(|(d, _)| *d).collect()
    }
}

/// A campaign planner: chooses which objects to visit and in what order.
///
/// Deterministic for a given campaign and `seed`, except where a wall-clock limit stops it
/// (its options say so).
pub trait CampaignPlanner: Send + Sync {
    fn name(&self) -> String;
    /// Never returns a plan that breaks the budget or the horizon; an empty plan (nothing
    /// reachable) is a valid plan.
    fn plan(&self, campaign: &Campaign, seed: u64) -> Result<CampaignPlan, PlanError>;
    /// What, beyond its options, decides its plans (for a resumable run's fingerprint).
    fn fingerprint(&self) -> String {
        self.name()
    }
}

/// Drops trailing depot stops: a plan that ends by refuelling gains nothing from it.
pub(crate) fn trim_depot(mut dests: Vec<Dest>) -> Vec<Dest> {
    while dests.last() == Some(&Dest::Depot) {
        dests.pop();
    }
    dests
}
