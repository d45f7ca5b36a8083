//! One description of a planning problem, whatever its kind: a seed-style tour (visit every
//! object in least time, SPEC §1), a budgeted campaign (which objects, SPEC §10), or anything
//! between, such as visiting every object for the least Δv.
//!
//! - the targets and their ephemerides, the chaser's start (the parking orbit) and the transfer
//!   model: the [`LegOracle`];
//! - the constraints: [`Rules`] — the Δv budget since the start or the last refuel, the horizon,
//!   the service time at each object, the refuelling depot;
//! - the [`Objective`], which also says whether every object must be visited;
//! - the objects' weights.
//!
//! [`Problem::try_step`] is the one rule of a move, used by every planner (through
//! [`Rules::admit`] in a tour planner's light step, or `Problem::step`) and by [`Problem::fly`], which checks a
//! given plan (`kessler score`). A plan is a list of stops ([`Dest`]): objects, each at most
//! once, and depot stops in between when refuelling is on.

use std::ops::Deref;
use std::sync::Arc;

use kessler_orbits::NoradId;
use kessler_transfers::oracle::OracleError;
use kessler_transfers::{Leg, LegError, LegOracle, Origin};
use serde::Serialize;

use crate::fleet::problem::FleetProblem;
use crate::objective::{Objective, Outcome};
use crate::scenario::mission::{Mission, Refuel};

/// Where a leg goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Dest {
    /// Object `i` of the scenario (an index).
    Object(usize),
    /// The refuelling depot.
    Depot,
    /// A fleet's next spacecraft launched (`min-cost`): it closes the mission before and
    /// starts the next, whose first object the launch reaches.
    Launch,
}

impl Dest {
    /// Where the chaser is after the leg (after a launch: on the ground, about to start, as
    /// in the parking orbit before a tour's first leg).
    pub fn origin(self) -> Origin {
        match self {
            Self::Object(i) => Origin::Object(i),
            Self::Depot => Origin::Depot,
            Self::Launch => Origin::Parking,
        }
    }
}

/// The constraints every move is checked against (SPEC §4's mission budget and service time,
/// SPEC §10's campaign limits: one set of rules for both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rules {
    pub objective: Objective,
    /// Δv that may be spent since the start or the last refuel, km/s (∞: unlimited).
    pub dv_budget_km_s: f64,
    /// Every arrival must be no later than t0 + `horizon_s` (∞: no horizon).
    pub horizon_s: f64,
    /// Time spent at each object after the rendezvous, s.
    pub service_s: f64,
    pub refuel: Option<Refuel>,
}

impl Rules {
    /// The rules of a mission flown with a model that may bring its own budget and service
    /// time (`min-time`'s): the tighter budget, both service times.
    pub fn new(mission: &Mission, model_budget_km_s: f64, model_service_s: f64) -> Self {
        Self {
            objective: mission.objective,
            dv_budget_km_s: mission.dv_budget_km_s.min(model_budget_km_s),
            horizon_s: mission.horizon_s,
            // 0 + s is s exactly: a tour's numbers are its model's to the bit.
            service_s: mission.service_s + model_service_s,
            refuel: mission.refuel,
        }
    }

    /// The one rule of a leg: it fits what is left of the budget (`dv_since_refuel + Δv ≤ B`,
    /// evaluated in that order everywhere) and arrives by the horizon. Returns the Δv spent
    /// since the last refuel after the leg.
    pub fn admit(&self, dv_since_refuel_km_s: f64, leg: &Leg) -> Result<f64, StopError> {
        let dv_since = dv_since_refuel_km_s + leg.dv_km_s;
        // A NaN Δv (never from a model, but cheap to refuse) fails the check too.
        if dv_since.is_nan() || dv_since > self.dv_budget_km_s {
            return Err(StopError::OverBudget {
                dv_km_s: leg.dv_km_s,
                left_km_s: self.dv_budget_km_s - dv_since_refuel_km_s,
                budget_km_s: self.dv_budget_km_s,
                at_least: false,
            });
        }
        if leg.arrive_s.is_nan() || leg.arrive_s > self.horizon_s {
            return Err(StopError::PastHorizon {
                arrive_s: leg.arrive_s,
                horizon_s: self.horizon_s,
            });
        }
        Ok(dv_since)
    }
}

/// One problem: the legs, the rules and the weights; for a fleet (`min-cost`), also the
/// fleet's spacecraft, cost and mission rules ([`Problem::fleet`]).
#[derive(Debug)]
pub struct Problem {
    oracle: LegOracle,
    rules: Rules,
    weights: Vec<f64>,
    /// Set by `Problem::fleet` (fleet/fly.rs).
    pub(crate) fleet: Option<Arc<FleetProblem>>,
}

/// A problem is its legs plus rules: reading its objects, model and legs through the oracle
/// is what planners do most.
impl Deref for Problem {
    type Target = LegOracle;
    fn deref(&self) -> &LegOracle {
        &self.oracle
    }
}

/// Where a plan stands after some stops: enough to take the next one and to score it.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    pub at: Origin,
    /// When the chaser may leave (arrival + service or refuel time; 0 at the start).
    pub ready_s: f64,
    /// The last arrival (0 at the start): what the horizon limits, a tour's TTR.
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
    /// A fleet's cost so far, MEUR (`min-cost`; 0 otherwise).
    pub cost_meur: f64,
    /// A fleet's missions so far (`min-cost`; empty otherwise).
    pub missions: Vec<MissionCost>,
}

/// One mission of a fleet as flown: what it removes, when, and what it costs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionCost {
    /// The objects (indices) in order.
    pub objects: Vec<usize>,
    /// Their rendezvous epochs, s after t0.
    pub arrivals_s: Vec<f64>,
    /// Δv of its transfers, km/s (the launch delivers the spacecraft to its first object).
    pub dv_km_s: f64,
    /// Launch mass, kg.
    pub m0_kg: f64,
    /// c + α (m0 − m_dry)², MEUR.
    pub cost_meur: f64,
}

impl Flight {
    /// The result so far, for comparison ([`Objective::beats`]).
    pub fn outcome(&self) -> Outcome {
        Outcome {
            weight: self.weight,
            dv_km_s: self.dv_km_s,
            end_s: self.end_s,
            cost_meur: self.cost_meur,
        }
    }

    /// The visited objects in order.
    pub fn sequence(&self) -> Vec<usize> {
        self.stops
            .iter()
            .filter_map(|(d, _)| match d {
                Dest::Object(i) => Some(*i),
                Dest::Depot | Dest::Launch => None,
            })
            .collect()
    }

    /// The stops without their legs.
    pub fn dests(&self) -> Vec<Dest> {
        self.stops.iter().map(|(d, _)| *d).collect()
    }
}

/// Why a stop cannot be taken (what [`Problem::fly`] reports about a given plan).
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
    #[error("a launch is a stop of a fleet (objective min-cost) only")]
    NoLaunch,
    #[error(
        "a fleet's stops are flown with their epochs, mission by mission (Problem::fly_fleet), not one by one"
    )]
    FleetStep,
}

/// A given plan that does not fly ([`Problem::fly`]): which stop and why.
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
    #[error(
        "visits {visited} of the {objects} objects, but the objective {objective} visits every object"
    )]
    Incomplete {
        visited: usize,
        objects: usize,
        objective: Objective,
    },
    #[error(transparent)]
    Oracle(#[from] OracleError),
    #[error("{0}")]
    Fleet(String),
}

impl Problem {
    /// A problem over `oracle`'s objects (`weights`: one per object, 1 when missing; an oracle
    /// with a depot when the rules refuel). [`crate::scenario::Scenario::problem`] builds one
    /// from a file.
    pub fn new(oracle: LegOracle, rules: Rules, weights: Vec<f64>) -> Self {
        let mut weights = weights;
        weights.resize(oracle.len(), 1.0);
        if !rules.objective.weighted() {
            weights.iter_mut().for_each(|w| *w = 1.0);
        }
        Self {
            oracle,
            rules,
            weights,
            fleet: None,
        }
    }

    /// The seed's tour of every object in least time, under the model's own budget and
    /// service time (SPEC §1, §4).
    pub fn tour(oracle: LegOracle) -> Self {
        let model = oracle.model();
        let rules = Rules::new(
            &Mission::tour(),
            model.dv_budget_km_s(),
            model.service_time_s(),
        );
        Self::new(oracle, rules, Vec::new())
    }

    /// The same problem under another objective (the rules otherwise unchanged).
    pub fn with_objective(mut self, objective: Objective) -> Self {
        self.rules.objective = objective;
        if !objective.weighted() {
            self.weights.iter_mut().for_each(|w| *w = 1.0);
        }
        self
    }

    pub fn oracle(&self) -> &LegOracle {
        &self.oracle
    }

    /// The legs without the rules.
    pub fn into_oracle(self) -> LegOracle {
        self.oracle
    }

    pub fn rules(&self) -> &Rules {
        &self.rules
    }

    pub fn objective(&self) -> Objective {
        self.rules.objective
    }

    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    pub fn budget_km_s(&self) -> f64 {
        self.rules.dv_budget_km_s
    }

    pub fn horizon_s(&self) -> f64 {
        self.rules.horizon_s
    }

    /// Whether the depot may be used.
    pub fn refuels(&self) -> bool {
        self.rules.refuel.is_some() && self.oracle.depot().is_some()
    }

    /// The chaser in the parking orbit at t0, nothing spent.
    pub fn start(&self) -> Flight {
        Flight {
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
            cost_meur: 0.0,
            missions: Vec::new(),
        }
    }

    /// Whether `to` may follow `state` at all (not yet visited; a depot that exists and is
    /// not where the chaser is), before any leg is computed.
    pub fn allowed(&self, state: &Flight, to: Dest) -> Result<(), StopError> {
        if self.fleet.is_some() {
            return Err(StopError::FleetStep);
        }
        match to {
            Dest::Launch => Err(StopError::NoLaunch),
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
    pub fn budget_left_km_s(&self, state: &Flight) -> f64 {
        self.rules.dv_budget_km_s - state.dv_since_refuel_km_s
    }

    /// The model's lower bound on the next leg's Δv to `to` (0 when the model has none).
    pub fn dv_lower_bound_km_s(&self, state: &Flight, to: Dest) -> Result<f64, OracleError> {
        self.oracle
            .dv_lower_bound_km_s(state.at, to.origin(), state.ready_s)
    }

    /// The state after a stop at `to`, or why it cannot be made: the one rule every planner
    /// and [`Problem::fly`] apply ([`Rules::admit`]); with a finite budget, the model's window
    /// bound rejects a leg before it is computed when it alone exceeds what is left.
    pub fn try_step(
        &self,
        state: &Flight,
        to: Dest,
    ) -> Result<Result<Flight, StopError>, OracleError> {
        if let Err(e) = self.allowed(state, to) {
            return Ok(Err(e));
        }
        let budget = self.rules.dv_budget_km_s;
        let left = budget - state.dv_since_refuel_km_s;
        if budget.is_finite() {
            let bound = self.dv_lower_bound_km_s(state, to)?;
            if bound > left {
                return Ok(Err(StopError::OverBudget {
                    dv_km_s: bound,
                    left_km_s: left,
                    budget_km_s: budget,
                    at_least: true,
                }));
            }
        }
        let leg = match self
            .oracle
            .leg_between(state.at, to.origin(), state.ready_s)?
        {
            Ok(leg) => leg,
            Err(e) => return Ok(Err(StopError::NoLeg(e))),
        };
        let dv_since = match self.rules.admit(state.dv_since_refuel_km_s, &leg) {
            Ok(dv) => dv,
            Err(e) => return Ok(Err(e)),
        };
        let mut next = state.clone();
        next.at = to.origin();
        next.end_s = leg.arrive_s;
        next.dv_km_s = state.dv_km_s + leg.dv_km_s;
        match to {
            Dest::Object(i) => {
                next.ready_s = leg.arrive_s + self.rules.service_s;
                next.dv_since_refuel_km_s = dv_since;
                next.weight = state.weight + self.weights[i];
                next.visits += 1;
                next.visited[i] = true;
            }
            // `allowed` refused it: a launch is flown by `fly_fleet`.
            Dest::Launch => return Ok(Err(StopError::NoLaunch)),
            Dest::Depot => {
                let refuel_s = self.rules.refuel.map_or(0.0, |r| r.refuel_s);
                next.ready_s = leg.arrive_s + refuel_s;
                next.dv_since_refuel_km_s = 0.0;
                next.refuels += 1;
            }
        }
        next.stops.push((to, leg));
        Ok(Ok(next))
    }

    /// Flies a given list of stops from the start, checking every rule; the first stop that
    /// breaks one is the error (1-based, with the destination named). With `partial`, an
    /// objective that visits every object accepts a plan that visits only some (a prefix).
    pub fn fly(&self, dests: &[Dest], partial: bool) -> Result<Flight, FlyError> {
        if self.fleet.is_some() {
            return Err(FlyError::Fleet(StopError::FleetStep.to_string()));
        }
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
        if !partial && self.objective().visits_all() && state.visits < self.len() {
            return Err(FlyError::Incomplete {
                visited: state.visits,
                objects: self.len(),
                objective: self.objective(),
            });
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
            Dest::Launch => "launch".into(),
        }
    }

    /// The destinations worth trying next from `state`: unvisited objects whose lower bound
    /// fits the budget left, with that bound, in index order; objects of weight 0 only with
    /// `zero_weight` (they add nothing, but a search may pass through one on its way).
    pub fn candidates(
        &self,
        state: &Flight,
        zero_weight: bool,
    ) -> Result<Vec<(usize, f64)>, OracleError> {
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
