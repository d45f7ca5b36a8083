//! What every planner shares: the [`Planner`] trait, the [`Plan`] it returns, its errors, and
//! the leg-by-leg walk that scores partial tours exactly as [`Problem::fly`] does.

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use kessler_orbits::NoradId;
use kessler_transfers::oracle::OracleError;
use kessler_transfers::{Leg, LegOracle, Origin};
use serde::Serialize;

use crate::objective::{Objective, Outcome};
use crate::problem::{Dest, Flight, FlyError, MissionCost, Problem};

/// A mission planner: chooses which objects to visit, in what order (and, for the models that
/// allow it, when), for the problems whose objective it supports.
///
/// Planners are deterministic for a given problem and `seed` (whatever the number of
/// threads), except where a wall-clock limit stops them, which their options say.
pub trait Planner: Send + Sync {
    /// Short name for tables and files (`greedy`, `ga`, `local(greedy)`, ...).
    fn name(&self) -> String;
    /// The objectives it plans for; [`check_supports`] refuses any other problem.
    fn objectives(&self) -> &'static [Objective];
    /// Plans `problem`. Never returns a plan that breaks its rules (a leg without a transfer,
    /// over the Δv budget, past the horizon), nor, when the objective visits every object, an
    /// incomplete one: [`PlanError::Infeasible`] when no such plan was found.
    fn plan(&self, problem: &Problem, seed: u64) -> Result<Plan, PlanError>;

    /// What, beyond its spec's options, decides this planner's plans (a learned planner: its
    /// weights), for the fingerprint of a resumable run. Most planners are their options.
    fn fingerprint(&self) -> String {
        self.name()
    }

    /// Whether its plans may say `proven_optimal: Some(_)` (the planners that can prove an
    /// optimum: `exact`, `mcts`); a result that claims a proof from any other is not its own.
    fn proves_optimality(&self) -> bool {
        false
    }

    /// Whether [`Planner::next_from`] re-plans from a mid-tour state (online planners).
    fn replans_online(&self) -> bool {
        false
    }

    /// Online re-planning: the next object after `done` (visited in that order), with the
    /// chaser at `stop`; `Ok(None)` at a dead end. Only planners whose
    /// [`Planner::replans_online`] is true implement it.
    fn next_from(
        &self,
        _problem: &Problem,
        _done: &[usize],
        _stop: &Stop,
        _seed: u64,
    ) -> Result<Option<usize>, PlanError> {
        Err(PlanError::Other {
            planner: self.name(),
            message: "plans ahead of time only; it cannot re-plan from a mid-tour state".into(),
        })
    }
}

/// The objectives of the planners that visit every object in least time.
pub const TOUR_OBJECTIVES: &[Objective] = &[Objective::MinTime];
/// The objectives of the planners that choose a subset (SPEC §10's campaigns).
pub const SUBSET_OBJECTIVES: &[Objective] = &[Objective::MaxVisits, Objective::MaxWeight];

/// Refuses `planner` on a problem whose objective it does not support, naming both.
pub fn check_supports(planner: &dyn Planner, problem: &Problem) -> Result<(), PlanError> {
    let objective = problem.objective();
    if planner.objectives().contains(&objective) {
        return Ok(());
    }
    Err(PlanError::Unsupported {
        planner: planner.name(),
        objective,
        supported: planner
            .objectives()
            .iter()
            .map(|o| o.name())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// A planner's result: the stops with their legs (as [`Problem::fly`] flies them, so
/// re-flying them gives exactly this plan), what they achieve and what it cost to find.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub planner: String,
    /// The visited objects (indices into the scenario's objects) in order.
    pub order: Vec<usize>,
    /// The same order as NORAD ids.
    pub norad: Vec<NoradId>,
    /// Every stop in order with its leg, depot stops included.
    pub stops: Vec<(Dest, Leg)>,
    pub visits: usize,
    /// The visited weight (= visits when every weight is 1).
    pub weight: f64,
    pub refuels: usize,
    /// Δv spent in all, km/s.
    pub dv_km_s: f64,
    /// The last arrival, s after t0 (0 when nothing is visited): a tour's TTR.
    pub end_s: f64,
    /// `Some(true)`: proven optimal; `Some(false)`: an exact planner stopped (limit) or could
    /// not prove it; `None`: the planner makes no optimality claim.
    pub proven_optimal: Option<bool>,
    pub stats: PlanStats,
    /// A fleet's cost, MEUR: Σ over its missions of c + α (m0 − m_dry)² (`min-cost` only).
    pub cost_meur: Option<f64>,
    /// A fleet's missions, in launch order (`min-cost` only; each begins at a
    /// [`Dest::Launch`] stop).
    pub missions: Option<Vec<MissionCost>>,
}

impl Plan {
    /// The plan of a flown stop list.
    pub fn from_flight(
        planner: String,
        problem: &Problem,
        flight: Flight,
        proven_optimal: Option<bool>,
        stats: PlanStats,
    ) -> Self {
        let order = flight.sequence();
        let norad = order.iter().map(|&i| problem.objects()[i].norad).collect();
        let fleet = problem.objective().is_fleet();
        Self {
            cost_meur: fleet.then_some(flight.cost_meur),
            missions: fleet.then_some(flight.missions),
            planner,
            order,
            norad,
            visits: flight.visits,
            weight: flight.weight,
            refuels: flight.refuels,
            dv_km_s: flight.dv_km_s,
            end_s: flight.end_s,
            stops: flight.stops,
            proven_optimal,
            stats,
        }
    }

    /// The plan of visiting `order` as [`Problem::fly`] flies it: for planners outside this
    /// crate.
    pub fn from_order(
        planner: String,
        problem: &Problem,
        order: Vec<usize>,
        stats: PlanStats,
    ) -> Result<Plan, PlanError> {
        let dests: Vec<Dest> = order.iter().map(|&i| Dest::Object(i)).collect();
        let flight = problem.fly(&dests, false)?;
        Ok(Self::from_flight(planner, problem, flight, None, stats))
    }

    /// Time to rendezvous, s: the last arrival.
    pub fn ttr_s(&self) -> f64 {
        self.end_s
    }

    /// Δv spent in all, km/s.
    pub fn total_dv_km_s(&self) -> f64 {
        self.dv_km_s
    }

    /// The legs in order.
    pub fn legs(&self) -> impl ExactSizeIterator<Item = &Leg> {
        self.stops.iter().map(|(_, l)| l)
    }

    /// What the plan achieves, for comparison ([`Objective::beats`]).
    pub fn outcome(&self) -> Outcome {
        Outcome {
            weight: self.weight,
            dv_km_s: self.dv_km_s,
            end_s: self.end_s,
            cost_meur: self.cost_meur.unwrap_or(0.0),
        }
    }

    /// The stops without their legs.
    pub fn dests(&self) -> Vec<Dest> {
        self.stops.iter().map(|(d, _)| *d).collect()
    }
}

/// Work done to find a plan.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PlanStats {
    /// Legs asked of the oracle (cache hits included).
    pub leg_queries: u64,
    /// Legs the oracle had to compute during this plan (its cache growth; other users of the
    /// same oracle at the same time would be counted too).
    pub new_legs: u64,
    /// Tours scored, complete or abandoned part-way (distinct GA chromosomes: repeats are
    /// memoised; local-search neighbours; exact's complete tours; ...).
    pub tours_evaluated: u64,
    /// Wall-clock time of `plan`, s.
    pub elapsed_s: f64,
    /// Which limit stopped the search early, if one did.
    pub stopped_by: Option<Limit>,
}

/// A search limit that was reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Limit {
    TimeLimit,
    LegBudget,
    EvaluationBudget,
}

impl Limit {
    /// The name in files (`time-limit`, …), as JSON spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::TimeLimit => "time-limit",
            Self::LegBudget => "leg-budget",
            Self::EvaluationBudget => "evaluation-budget",
        }
    }
}

/// Why a planner returned no plan.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{planner}: no feasible tour found: {reason}")]
    Infeasible { planner: String, reason: String },
    #[error("{planner}: option {option}: {message}")]
    BadOption {
        planner: String,
        option: &'static str,
        message: String,
    },
    #[error("{planner}: {objects} objects are more than it handles ({max})")]
    TooManyObjects {
        planner: String,
        objects: usize,
        max: usize,
    },
    #[error("unknown planner {name:?} (known: {known})")]
    UnknownPlanner { name: String, known: String },
    #[error("planner {spec:?}: {message}")]
    BadSpec { spec: String, message: String },
    /// The planner's time limit (its own, or that of the planner that runs it) passed before
    /// it had a complete tour.
    #[error(
        "{planner}: the time limit of {limit_s:.2} s was reached before any complete tour was found ({objects} objects)"
    )]
    TimeLimit {
        planner: String,
        limit_s: f64,
        objects: usize,
    },
    #[error("{planner}: {message}")]
    Other { planner: String, message: String },
    #[error(
        "planner {planner} does not plan for the objective {objective} (it plans for: {supported})"
    )]
    Unsupported {
        planner: String,
        objective: Objective,
        supported: String,
    },
    #[error(transparent)]
    Oracle(#[from] OracleError),
    #[error("the plan does not fly (a planner bug): {0}")]
    Fly(#[from] FlyError),
}

/// The error of an option value out of range.
pub fn bad_option(planner: &str, option: &'static str, message: String) -> PlanError {
    PlanError::BadOption {
        planner: planner.into(),
        option,
        message,
    }
}

/// Where the chaser is after some legs of a tour: enough to take the next one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    pub origin: Origin,
    /// When the chaser is ready to leave (arrival + service time; 0 at the start).
    pub ready_s: f64,
    /// Arrival at the current object (0 at the start): the TTR when the tour ends here.
    pub arrive_s: f64,
    /// Δv spent so far, km/s.
    pub dv_km_s: f64,
}

impl Stop {
    pub const START: Stop = Stop {
        origin: Origin::Parking,
        ready_s: 0.0,
        arrive_s: 0.0,
        dv_km_s: 0.0,
    };
}

/// Longest time limit a planner accepts, s (about 31 years: beyond it a limit is a typo, and
/// [`Duration`] could not hold every float).
pub const MAX_TIME_LIMIT_S: f64 = 1e9;

/// Checks a planner's `time_limit_s` option: `None`, or a number in [0, [`MAX_TIME_LIMIT_S`]].
pub fn check_time_limit(planner: &str, time_limit_s: Option<f64>) -> Result<(), PlanError> {
    match time_limit_s {
        Some(t) if !(0.0..=MAX_TIME_LIMIT_S).contains(&t) => Err(bad_option(
            planner,
            "time_limit_s",
            format!("{t} must be in [0, {MAX_TIME_LIMIT_S:e}] s"),
        )),
        _ => Ok(()),
    }
}

thread_local! {
    /// The deadline of the planner that runs the current one (see [`with_deadline`]).
    static AMBIENT_DEADLINE: Cell<Option<Instant>> = const { Cell::new(None) };
}

/// Runs `f` (typically another planner's `plan`) so that every [`PlanContext`] made inside it
/// on this thread keeps `deadline` too: a planner's time limit then bounds the planners it
/// starts from.
pub fn with_deadline<R>(deadline: Option<Instant>, f: impl FnOnce() -> R) -> R {
    let outer = AMBIENT_DEADLINE.with(Cell::get);
    AMBIENT_DEADLINE.with(|d| d.set(earlier(outer, deadline)));
    let result = f();
    AMBIENT_DEADLINE.with(|d| d.set(outer));
    result
}

/// The earlier of two optional deadlines (None: no deadline).
fn earlier(a: Option<Instant>, b: Option<Instant>) -> Option<Instant> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// What a planner works with: the problem's legs as feasible-or-not under its rules (applied
/// exactly as [`Problem::fly`] applies them), the time limit, and the counters that become the
/// plan's [`PlanStats`]. A new planner that takes its legs through [`PlanContext::step`] (or
/// `Problem::step`) and ends with [`PlanContext::finish`] gets the rules, the statistics and the
/// final re-flight for free.
pub struct PlanContext<'a> {
    pub problem: &'a Problem,
    pub oracle: &'a LegOracle,
    /// Objects in the scenario.
    pub n: usize,
    leg_queries: AtomicU64,
    tours: AtomicU64,
    cached_at_start: usize,
    started: Instant,
    deadline: Option<Instant>,
}

impl<'a> PlanContext<'a> {
    /// A context whose clock starts now; `time_limit_s` (None: no limit) sets the deadline of
    /// [`PlanContext::out_of_time`]. A limit too large for the clock is no limit. Inside
    /// [`with_deadline`] (a planner running another, such as `local`'s start planner) the
    /// earlier of the two deadlines holds.
    pub fn new(problem: &'a Problem, time_limit_s: Option<f64>) -> Self {
        let started = Instant::now();
        let oracle = problem.oracle();
        let own = time_limit_s
            .and_then(|t| Duration::try_from_secs_f64(t.max(0.0)).ok())
            .and_then(|d| started.checked_add(d));
        let deadline = earlier(own, AMBIENT_DEADLINE.with(Cell::get));
        Self {
            problem,
            oracle,
            n: oracle.len(),
            leg_queries: AtomicU64::new(0),
            tours: AtomicU64::new(0),
            cached_at_start: oracle.cached_legs(),
            started,
            deadline,
        }
    }

    /// When [`PlanContext::out_of_time`] turns true (None: never).
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// The error of a planner stopped by the time limit before it had a complete tour.
    pub fn time_limit_error(&self, planner: &str) -> PlanError {
        PlanError::TimeLimit {
            planner: planner.into(),
            limit_s: self.deadline.map_or(0.0, |d| {
                (d.saturating_duration_since(self.started)).as_secs_f64()
            }),
            objects: self.n,
        }
    }

    /// Service time at each object, s.
    pub fn service_s(&self) -> f64 {
        self.problem.rules().service_s
    }

    /// Whether the Δv budget is finite (then the state of a partial tour includes its Δv).
    pub fn has_budget(&self) -> bool {
        self.problem.rules().dv_budget_km_s.is_finite()
    }

    /// Whether the time limit is reached.
    pub fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Counts one tour scored (complete or abandoned).
    pub fn count_tour(&self) {
        self.tours.fetch_add(1, Ordering::Relaxed);
    }

    /// Counts one leg asked of the oracle outside [`PlanContext::step`] (campaign planners).
    pub fn count_leg_query(&self) {
        self.leg_queries.fetch_add(1, Ordering::Relaxed);
    }

    /// The counters so far as a plan's statistics.
    pub fn stats(&self, stopped_by: Option<Limit>) -> PlanStats {
        PlanStats {
            leg_queries: self.leg_queries.load(Ordering::Relaxed),
            new_legs: self.new_legs(),
            tours_evaluated: self.tours.load(Ordering::Relaxed),
            elapsed_s: self.started.elapsed().as_secs_f64(),
            stopped_by,
        }
    }

    /// Leg queries made through [`PlanContext::step`] so far.
    pub fn leg_queries(&self) -> u64 {
        self.leg_queries.load(Ordering::Relaxed)
    }

    /// Tours counted so far ([`PlanContext::count_tour`]).
    pub fn tours_evaluated(&self) -> u64 {
        self.tours.load(Ordering::Relaxed)
    }

    /// Seconds since the context was made.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Legs the oracle computed since this context was made.
    pub fn new_legs(&self) -> u64 {
        self.oracle
            .cached_legs()
            .saturating_sub(self.cached_at_start) as u64
    }

    /// The leg from `stop` to object `to` and where it leaves the chaser, or `None` if the leg
    /// is infeasible (no transfer, state unavailable) or breaks the problem's rules (the Δv
    /// budget, the horizon: [`crate::problem::Rules::admit`]). Tour planners never refuel, so
    /// the Δv so far is the Δv since the last refuel.
    pub fn step(&self, stop: &Stop, to: usize) -> Result<Option<(Stop, Leg)>, PlanError> {
        self.leg_queries.fetch_add(1, Ordering::Relaxed);
        let Ok(leg) = self.oracle.leg(stop.origin, to, stop.ready_s)? else {
            return Ok(None);
        };
        // Same operations in the same order as `Problem::fly`, so the numbers agree to the bit.
        let Ok(dv) = self.problem.rules().admit(stop.dv_km_s, &leg) else {
            return Ok(None);
        };
        Ok(Some((
            Stop {
                origin: Origin::Object(to),
                ready_s: leg.arrive_s + self.service_s(),
                arrive_s: leg.arrive_s,
                dv_km_s: dv,
            },
            leg,
        )))
    }

    /// Walks `order[from..]` starting at `stop` (the state after `order[..from]`). Stops early
    /// when a leg is infeasible or the arrival reaches `cutoff_s` (then no completion can beat
    /// the cutoff, since arrivals only grow). Counts one tour evaluation.
    pub fn walk(
        &self,
        mut stop: Stop,
        order: &[usize],
        from: usize,
        cutoff_s: f64,
    ) -> Result<Walk, PlanError> {
        self.count_tour();
        for (k, &to) in order.iter().enumerate().skip(from) {
            match self.step(&stop, to)? {
                None => {
                    return Ok(Walk {
                        done: k,
                        stop,
                        feasible: false,
                    });
                }
                Some((next, _)) => stop = next,
            }
            if stop.arrive_s >= cutoff_s && k + 1 < order.len() {
                return Ok(Walk {
                    done: k + 1,
                    stop,
                    feasible: true,
                });
            }
        }
        Ok(Walk {
            done: order.len(),
            stop,
            feasible: true,
        })
    }

    /// The finished plan: flies `order` with [`Problem::fly`] (so the plan is the problem's
    /// own scoring) and fills in the counters.
    pub fn finish(
        &self,
        planner: String,
        order: Vec<usize>,
        proven_optimal: Option<bool>,
        stopped_by: Option<Limit>,
    ) -> Result<Plan, PlanError> {
        let dests: Vec<Dest> = order.into_iter().map(Dest::Object).collect();
        self.finish_stops(planner, &dests, proven_optimal, stopped_by)
    }

    /// [`PlanContext::finish`] of a stop list (depot stops included).
    pub fn finish_stops(
        &self,
        planner: String,
        dests: &[Dest],
        proven_optimal: Option<bool>,
        stopped_by: Option<Limit>,
    ) -> Result<Plan, PlanError> {
        let flight = self.problem.fly(dests, false)?;
        Ok(Plan::from_flight(
            planner,
            self.problem,
            flight,
            proven_optimal,
            self.stats(stopped_by),
        ))
    }

    /// The error of a planner that found no feasible tour; objects without a valid state at
    /// `t0` (decayed or invalid elements) are named as the likely cause.
    pub fn infeasible(&self, planner: &str, reason: impl Into<String>) -> PlanError {
        let mut reason = reason.into();
        for (norad, e) in self.oracle.unavailable_at(0.0) {
            reason += &format!("; object {norad} is unreachable: {e} (at t0)");
        }
        PlanError::Infeasible {
            planner: planner.into(),
            reason,
        }
    }

    /// NORAD ids of object indices, for messages.
    pub fn norads(&self, indices: &[usize]) -> Vec<NoradId> {
        indices
            .iter()
            .filter_map(|&i| self.oracle.objects().get(i).map(|o| o.norad))
            .collect()
    }
}

/// The result of [`PlanContext::walk`].
#[derive(Debug, Clone, Copy)]
pub struct Walk {
    /// Legs flown.
    pub done: usize,
    /// State after them.
    pub stop: Stop,
    /// False when leg `done` is infeasible.
    pub feasible: bool,
}

impl Walk {
    /// Completed the whole order.
    pub fn complete(&self, len: usize) -> bool {
        self.feasible && self.done == len
    }
}

impl Problem {
    /// [`Problem::try_step`] for planners: `None` when the stop cannot be made; counts the
    /// query.
    pub fn step(
        &self,
        ctx: &PlanContext,
        state: &Flight,
        to: Dest,
    ) -> Result<Option<Flight>, PlanError> {
        ctx.count_leg_query();
        Ok(self.try_step(state, to)?.ok())
    }
}
