//! What every planner shares: the [`Planner`] trait, the [`Plan`] it returns, its errors, and
//! the leg-by-leg walk that scores partial tours exactly as [`kessler_transfers::fly`] does.

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use kessler_orbits::NoradId;
use kessler_transfers::oracle::OracleError;
use kessler_transfers::tour::TourError;
use kessler_transfers::{Leg, LegOracle, Origin, Tour, fly};
use serde::Serialize;

/// A mission planner: chooses the visiting order of a scenario's objects.
///
/// Planners are deterministic for a given oracle and `seed` (whatever the number of threads),
/// except where a wall-clock limit stops them, which their options say.
pub trait Planner: Send + Sync {
    /// Short name for tables and files (`greedy`, `ga`, `local(greedy)`, ...).
    fn name(&self) -> String;
    /// Plans the scenario of `oracle`. Never returns a tour with an infeasible leg or over the
    /// model's Δv budget: [`PlanError::Infeasible`] when no feasible tour was found.
    fn plan(&self, oracle: &LegOracle, seed: u64) -> Result<Plan, PlanError>;

    /// What, beyond its spec's options, decides this planner's plans (a learned planner: its
    /// weights), for the fingerprint of a resumable run. Most planners are their options.
    fn fingerprint(&self) -> String {
        self.name()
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
        _oracle: &LegOracle,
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

/// A planner's result: the visiting order, the tour it flies (from [`fly`], so re-flying
/// `order` gives exactly this tour) and what it cost to find.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub planner: String,
    /// Object indices (into the scenario's objects) in visiting order; a permutation.
    pub order: Vec<usize>,
    /// The same order as NORAD ids.
    pub norad: Vec<NoradId>,
    pub tour: Tour,
    /// `Some(true)`: proven optimal; `Some(false)`: an exact planner stopped (limit) or could
    /// not prove it; `None`: the planner makes no optimality claim.
    pub proven_optimal: Option<bool>,
    pub stats: PlanStats,
}

impl Plan {
    /// The plan of `order` as [`fly`] flies it: for planners outside this crate.
    pub fn from_order(
        planner: String,
        oracle: &LegOracle,
        order: Vec<usize>,
        stats: PlanStats,
    ) -> Result<Plan, PlanError> {
        let tour = fly(oracle, &order)?;
        let norad = order.iter().map(|&i| oracle.objects()[i].norad).collect();
        Ok(Plan {
            planner,
            order,
            norad,
            tour,
            proven_optimal: None,
            stats,
        })
    }

    /// Time to rendezvous, s.
    pub fn ttr_s(&self) -> f64 {
        self.tour.ttr_s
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
    #[error(transparent)]
    Oracle(#[from] OracleError),
    #[error("the planned order does not fly (a planner bug): {0}")]
    Tour(#[from] TourError),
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

/// What a planner works with: the oracle's legs as feasible-or-not, the model's service time
/// and Δv budget applied exactly as [`fly`] applies them, the time limit, and the counters that
/// become the plan's [`PlanStats`]. A new planner that takes its legs through
/// [`PlanContext::step`] and ends with [`PlanContext::finish`] gets the budget check, the
/// statistics and the final re-flight for free.
pub struct PlanContext<'a> {
    pub oracle: &'a LegOracle,
    /// Objects in the scenario.
    pub n: usize,
    service_s: f64,
    budget_km_s: f64,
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
    pub fn new(oracle: &'a LegOracle, time_limit_s: Option<f64>) -> Self {
        let started = Instant::now();
        let model = oracle.model();
        let own = time_limit_s
            .and_then(|t| Duration::try_from_secs_f64(t.max(0.0)).ok())
            .and_then(|d| started.checked_add(d));
        let deadline = earlier(own, AMBIENT_DEADLINE.with(Cell::get));
        Self {
            oracle,
            n: oracle.len(),
            service_s: model.service_time_s(),
            budget_km_s: model.dv_budget_km_s(),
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
        self.service_s
    }

    /// Whether the Δv budget is finite (then the state of a partial tour includes its Δv).
    pub fn has_budget(&self) -> bool {
        self.budget_km_s.is_finite()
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
    /// is infeasible (no transfer, state unavailable) or would exceed the Δv budget.
    pub fn step(&self, stop: &Stop, to: usize) -> Result<Option<(Stop, Leg)>, PlanError> {
        self.leg_queries.fetch_add(1, Ordering::Relaxed);
        let Ok(leg) = self.oracle.leg(stop.origin, to, stop.ready_s)? else {
            return Ok(None);
        };
        // Same operations in the same order as `fly`, so the numbers agree to the bit.
        let dv = stop.dv_km_s + leg.dv_km_s;
        if dv > self.budget_km_s {
            return Ok(None);
        }
        Ok(Some((
            Stop {
                origin: Origin::Object(to),
                ready_s: leg.arrive_s + self.service_s,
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

    /// The finished plan: flies `order` with [`fly`] (so the tour is the scenario's own
    /// scoring) and fills in the counters.
    pub fn finish(
        &self,
        planner: String,
        order: Vec<usize>,
        proven_optimal: Option<bool>,
        stopped_by: Option<Limit>,
    ) -> Result<Plan, PlanError> {
        let tour = fly(self.oracle, &order)?;
        let norad = order
            .iter()
            .map(|&i| self.oracle.objects()[i].norad)
            .collect();
        Ok(Plan {
            planner,
            order,
            norad,
            tour,
            proven_optimal,
            stats: PlanStats {
                leg_queries: self.leg_queries.load(Ordering::Relaxed),
                new_legs: self.new_legs(),
                tours_evaluated: self.tours.load(Ordering::Relaxed),
                elapsed_s: self.started.elapsed().as_secs_f64(),
                stopped_by,
            },
        })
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
