//! Guided beam search: beam search over partial tours in which a guide's estimate of each
//! child's leg decides which exact legs are computed (docs/guided-search.md).
//!
//! Plain beam search computes the exact leg of every child of every kept prefix — about
//! `width × n / 2` legs a step — and keeps the `width` earliest arrivals. Here each child is
//! first ranked by its *estimated* arrival (the parent's arrival plus the guide's leg time,
//! about a microsecond), the exact legs are computed for the first `expand` of them only, and
//! the `width` earliest exact arrivals are kept (merged by visited set and current object, as
//! `beam` does). The work saved buys a wider beam in the same time. When every computed child
//! is infeasible (a Δv budget, the horizon), the next `expand` are tried, so a guide never
//! turns a feasible step into a dead end.
//!
//! Planners: `ppo-search` (the guided search sized to `beam`'s time) and `ppo`'s
//! `decode=guided` (a narrow one at about greedy's time; what `decode=auto`, the default, means
//! with the shipped policy). The guide is the learned leg-time
//! network ([`crate::guide`]) or, for comparison, the hand-made plane-angle rule
//! ([`Guide::PlaneAngle`]).

use std::collections::HashSet;
use std::sync::Arc;

use kessler_planners::registry::{PlannerEntry, from_options};
use kessler_planners::{
    Objective, Plan, PlanContext, PlanError, Planner, Problem, Stop, TOUR_OBJECTIVES, bad_option,
};
use kessler_transfers::{LegOracle, Origin};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::guide::{Estimate, LegGuide, load_guide, pair_features, plane_angle_rad, shipped_guide};

/// Leg time of the hand-made plane-angle guide for coplanar orbits, s: a typical
/// Δv-optimal leg between Iridium 33 fragments (SPEC §4: 4,900–5,700 s).
pub const PLANE_GUIDE_BASE_S: f64 = 5000.0;
/// The plane angle that doubles the hand-made guide's leg time, rad.
pub const PLANE_GUIDE_ANGLE_RAD: f64 = 0.1;

/// What ranks the children of a search step.
#[derive(Debug, Clone)]
pub enum Guide {
    /// A trained leg-time network, with the SHA-256 of its JSON as kessler writes it.
    Learned {
        guide: Arc<LegGuide>,
        digest: String,
    },
    /// Hand-made: leg time = [`PLANE_GUIDE_BASE_S`] × (1 + plane angle /
    /// [`PLANE_GUIDE_ANGLE_RAD`]); plane changes are what Δv pays for.
    PlaneAngle,
}

impl Guide {
    /// `default` (the shipped guide), `plane` (the hand-made rule) or a guide file.
    pub fn named(name: &str) -> Result<Self, String> {
        if name == "plane" {
            return Ok(Self::PlaneAngle);
        }
        let (guide, digest) = load_guide(name, shipped_guide, Estimate::LegTime)?;
        Ok(Self::Learned { guide, digest })
    }

    /// What decides its estimates, for a planner's fingerprint.
    pub fn fingerprint(&self) -> String {
        match self {
            Self::Learned { digest, .. } => format!("guide sha256={digest}"),
            Self::PlaneAngle => "guide=plane".into(),
        }
    }

    /// Refuses a learned guide on a scenario of another transfer model than its own.
    pub fn check(&self, planner: &str, problem: &Problem) -> Result<(), PlanError> {
        let model_name = problem.oracle().model().name();
        if let Self::Learned { guide, .. } = self
            && guide.model().name() != model_name
        {
            return Err(PlanError::Other {
                planner: planner.into(),
                message: format!(
                    "the guide was trained on the `{}` model and this scenario uses `{model_name}`: \
                         train one for it (`kessler train-guide --model {model_name} …`) and give it as \
                         guide=FILE, or use guide=plane",
                    guide.model().name()
                ),
            });
        }
        Ok(())
    }

    /// The estimated leg time from `origin` ready at `t_s` to object `to`, s; infinite when a
    /// state is unavailable (the exact leg will say why).
    fn estimate(
        &self,
        oracle: &LegOracle,
        chaser: &Option<kessler_orbits::StateVector>,
        to: usize,
        t_s: f64,
    ) -> f64 {
        let (Some(c), Ok(track)) = (chaser, oracle.track(Origin::Object(to))) else {
            return f64::INFINITY;
        };
        let Ok(target) = track.state_at(t_s) else {
            return f64::INFINITY;
        };
        match self {
            Self::Learned { guide, .. } => guide.estimate(&pair_features(c, &target)),
            Self::PlaneAngle => {
                PLANE_GUIDE_BASE_S * (1.0 + plane_angle_rad(c, &target) / PLANE_GUIDE_ANGLE_RAD)
            }
        }
    }
}

/// A partial tour of the search.
#[derive(Debug, Clone)]
struct Prefix {
    order: Vec<usize>,
    visited: Vec<bool>,
    stop: Stop,
}

/// The search's size: prefixes kept and exact legs computed per step, and whether greedy's
/// tour is kept as the incumbent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GuidedWidth {
    pub width: usize,
    pub expand: usize,
    pub incumbent: bool,
    /// `width` and `expand` are for [`SCALE_OBJECTS`] objects and grow with a scenario's size
    /// ([`GuidedWidth::for_objects`]).
    pub scale: bool,
}

/// The size that [`GuidedWidth::scale`] refers `width` and `expand` to.
pub const SCALE_OBJECTS: usize = 10;

impl GuidedWidth {
    /// The width and expansion used on a scenario of `n` objects. With `scale`, at n objects
    /// (f = n / [`SCALE_OBJECTS`]) the exact legs per step grow as f — as greedy's and beam's
    /// do, so the search keeps its share of their time — and the beam as √f: the estimates
    /// of a step grow as width × n, and a wider beam pays off less than more exact legs.
    pub fn for_objects(self, n: usize) -> Self {
        if !self.scale {
            return self;
        }
        let f = n.max(1) as f64 / SCALE_OBJECTS as f64;
        let grow = |k: usize, by: f64| ((k as f64 * by).ceil() as usize).clamp(1, MAX_GUIDED_WIDTH);
        Self {
            width: grow(self.width, f.sqrt()),
            expand: grow(self.expand, f),
            ..self
        }
    }
}

/// Guided beam search completing the tour that visited `done` and stands at `stop`: the best
/// complete order and its TTR, or `None` when every prefix reached a dead end.
///
/// With `size.incumbent`, greedy's own tour (SPEC §8: the shortest leg at each stop, ties to
/// the lower index) is followed beside the beam — every child of its prefix computed exactly,
/// its children competing for the beam's places — and kept as the incumbent, so the result is
/// never worse than greedy's.
pub fn guided_search(
    ctx: &PlanContext<'_>,
    guide: &Guide,
    size: GuidedWidth,
    done: &[usize],
    stop: Stop,
) -> Result<Option<(Vec<usize>, f64)>, PlanError> {
    let oracle = ctx.oracle;
    let n = ctx.n;
    let mut visited = vec![false; n];
    for &j in done {
        if let Some(v) = visited.get_mut(j) {
            *v = true;
        }
    }
    let size = size.for_objects(n);
    let start = Prefix {
        order: done.to_vec(),
        visited,
        stop,
    };
    let mut lane = size.incumbent.then(|| start.clone());
    let mut beam = vec![start];
    let lower = oracle.model().min_leg_duration_s();
    for _ in done.len()..n {
        if ctx.out_of_time() {
            return Err(ctx.time_limit_error("ppo-search"));
        }
        let lane_children = match &lane {
            Some(l) => exact_children(ctx, l)?,
            None => Vec::new(),
        };
        let children = ranked_children(ctx, guide, &beam, lower);
        let step = SearchStep {
            beam: &beam,
            lane: lane.as_ref(),
            lane_children: &lane_children,
            children: &children,
        };
        let kept = keep_earliest(ctx, size, &step)?;
        lane = lane.and_then(|l| advance_lane(l, &lane_children));
        // Greedy's lane, when alive, put its children in the first batch.
        if kept.is_empty() {
            return Ok(None);
        }
        beam = kept;
    }
    for _ in &beam {
        ctx.count_tour();
    }
    let complete = |p: &Prefix| p.order.len() == n;
    Ok(beam
        .into_iter()
        .chain(lane)
        .filter(complete)
        .min_by(|a, b| a.stop.arrive_s.total_cmp(&b.stop.arrive_s))
        .map(|p| (p.order, p.stop.arrive_s)))
}

/// Greedy's lane: every child of `lane` exact, as (leg time, object, stop).
fn exact_children(
    ctx: &PlanContext<'_>,
    lane: &Prefix,
) -> Result<Vec<(f64, usize, Stop)>, PlanError> {
    Ok((0..ctx.n)
        .filter(|&j| !lane.visited[j])
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&j| {
            Ok(ctx
                .step(&lane.stop, j)?
                .map(|(s, leg)| (leg.duration_s(), j, s)))
        })
        .collect::<Result<Vec<_>, PlanError>>()?
        .into_iter()
        .flatten()
        .collect::<Vec<_>>())
}

/// Every child of the beam as (estimated arrival, parent rank, object), ranked by its
/// estimated arrival; ties by parent rank, then object.
fn ranked_children(
    ctx: &PlanContext<'_>,
    guide: &Guide,
    beam: &[Prefix],
    lower: f64,
) -> Vec<(f64, usize, usize)> {
    let oracle = ctx.oracle;
    let n = ctx.n;
    let mut children: Vec<(f64, usize, usize)> = beam
        .par_iter()
        .enumerate()
        .flat_map_iter(|(p, prefix)| {
            let t = prefix.stop.ready_s;
            let chaser = oracle
                .track(prefix.stop.origin)
                .ok()
                .and_then(|tr| tr.state_at(t).ok());
            (0..n)
                .filter(|&j| !prefix.visited[j])
                .map(|j| {
                    // A non-finite estimate ranks last, never first.
                    let tau = guide.estimate(oracle, &chaser, j, t);
                    let tau = if tau.is_finite() {
                        tau.max(lower)
                    } else {
                        f64::INFINITY
                    };
                    (prefix.stop.ready_s + tau, p, j)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    children.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    children
}

/// One step's candidates: the beam, greedy's lane with its exact children, and the beam's
/// children ranked by estimate.
struct SearchStep<'a> {
    beam: &'a [Prefix],
    lane: Option<&'a Prefix>,
    lane_children: &'a [(f64, usize, Stop)],
    children: &'a [(f64, usize, usize)],
}

/// The `width` earliest exact arrivals, merged by visited set and current object, from the
/// first batch of `expand` ranked children that has a feasible one (empty at a dead end).
fn keep_earliest(
    ctx: &PlanContext<'_>,
    size: GuidedWidth,
    step: &SearchStep<'_>,
) -> Result<Vec<Prefix>, PlanError> {
    let beam = step.beam;
    // The lane's children are told apart by a parent rank past the beam's.
    let lane_parent = beam.len();
    let mut kept: Vec<Prefix> = Vec::new();
    for (k, batch) in step.children.chunks(size.expand.max(1)).enumerate() {
        let stepped = batch
            .par_iter()
            .map(|&(_, p, j)| Ok(ctx.step(&beam[p].stop, j)?.map(|(s, _)| (p, j, s))))
            .collect::<Result<Vec<_>, PlanError>>()?;
        let mut next: Vec<(usize, usize, Stop)> = stepped.into_iter().flatten().collect();
        if k == 0 {
            next.extend(
                step.lane_children
                    .iter()
                    .map(|&(_, j, s)| (lane_parent, j, s)),
            );
        }
        next.sort_by(|a, b| {
            a.2.arrive_s
                .total_cmp(&b.2.arrive_s)
                .then((a.0, a.1).cmp(&(b.0, b.1)))
        });
        let mut seen: HashSet<(Vec<bool>, usize)> = HashSet::new();
        for (p, j, s) in next {
            if kept.len() == size.width {
                break;
            }
            let parent = match step.lane {
                Some(l) if p == lane_parent => l,
                _ => &beam[p],
            };
            let mut visited = parent.visited.clone();
            visited[j] = true;
            if !seen.insert((visited.clone(), j)) {
                continue;
            }
            let mut order = parent.order.clone();
            order.push(j);
            kept.push(Prefix {
                order,
                visited,
                stop: s,
            });
        }
        if !kept.is_empty() {
            break;
        }
    }
    Ok(kept)
}

/// Greedy's lane continued by its shortest leg (ties to the lower index); `None` when it has
/// no feasible child.
fn advance_lane(mut lane: Prefix, lane_children: &[(f64, usize, Stop)]) -> Option<Prefix> {
    let (_, j, s) = lane_children
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))?;
    lane.visited[*j] = true;
    lane.order.push(*j);
    lane.stop = *s;
    Some(lane)
}

/// Online re-planning by guided search: the next object of the best tour completing `done`
/// from `stop` (`None` at a dead end).
pub fn guided_next(
    ctx: &PlanContext<'_>,
    guide: &Guide,
    size: GuidedWidth,
    done: &[usize],
    stop: &Stop,
) -> Result<Option<usize>, PlanError> {
    let found = guided_search(ctx, guide, size, done, *stop)?;
    Ok(found.and_then(|(order, _)| order.get(done.len()).copied()))
}

/// Default width of `ppo-search`.
pub const DEFAULT_SEARCH_WIDTH: usize = 24;
/// Default exact legs per step of `ppo-search`.
pub const DEFAULT_SEARCH_EXPAND: usize = 28;
/// Largest width or expansion accepted (a bigger one is a typo, not a plan).
pub const MAX_GUIDED_WIDTH: usize = 4096;

/// Options of `ppo-search`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchOptions {
    /// Prefixes kept per step.
    pub width: usize,
    /// Exact legs computed per step (the children of best estimated arrival).
    pub expand: usize,
    /// `default` (the shipped learned guide), `plane` (the hand-made plane-angle rule) or a
    /// guide file from `kessler train-guide`.
    pub guide: String,
    /// Follow greedy's tour beside the search and keep it as the incumbent: never worse than
    /// greedy.
    pub incumbent: bool,
    /// `width` and `expand` are for 10 objects and grow with the scenario's size (the exact
    /// legs in proportion, the beam as the square root).
    pub scale: bool,
    /// Wall-clock limit, s (none by default).
    pub time_limit_s: Option<f64>,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            width: DEFAULT_SEARCH_WIDTH,
            expand: DEFAULT_SEARCH_EXPAND,
            guide: "default".into(),
            incumbent: true,
            scale: true,
            time_limit_s: None,
        }
    }
}

/// Checks a width and an expansion of a guided search.
pub fn check_size(
    planner: &str,
    width: usize,
    expand: usize,
    incumbent: bool,
    scale: bool,
) -> Result<GuidedWidth, PlanError> {
    for (name, k) in [("width", width), ("expand", expand)] {
        if !(1..=MAX_GUIDED_WIDTH).contains(&k) {
            return Err(bad_option(
                planner,
                name,
                format!("must be in 1..={MAX_GUIDED_WIDTH}, got {k}"),
            ));
        }
    }
    Ok(GuidedWidth {
        width,
        expand,
        incumbent,
        scale,
    })
}

/// The `ppo-search` planner: guided beam search ([`guided_search`]).
pub struct GuidedSearchPlanner {
    pub guide: Guide,
    pub size: GuidedWidth,
    pub time_limit_s: Option<f64>,
}

impl GuidedSearchPlanner {
    pub fn new(options: &SearchOptions) -> Result<Self, PlanError> {
        let size = check_size(
            "ppo-search",
            options.width,
            options.expand,
            options.incumbent,
            options.scale,
        )?;
        kessler_planners::check_time_limit("ppo-search", options.time_limit_s)?;
        let guide =
            Guide::named(&options.guide).map_err(|m| bad_option("ppo-search", "guide", m))?;
        Ok(Self {
            guide,
            size,
            time_limit_s: options.time_limit_s,
        })
    }
}

impl Planner for GuidedSearchPlanner {
    fn name(&self) -> String {
        let guide = match self.guide {
            Guide::Learned { .. } => "",
            Guide::PlaneAngle => "-plane",
        };
        format!("ppo-search{guide}")
    }

    fn fingerprint(&self) -> String {
        format!(
            "{} width={} expand={} incumbent={} scale={} time_limit_s={:?} {}",
            self.name(),
            self.size.width,
            self.size.expand,
            self.size.incumbent,
            self.size.scale,
            self.time_limit_s,
            self.guide.fingerprint()
        )
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        self.guide.check(&self.name(), problem)?;
        let ctx = PlanContext::new(problem, self.time_limit_s);
        match guided_search(&ctx, &self.guide, self.size, &[], Stop::START)? {
            Some((order, _)) => ctx.finish(self.name(), order, None, None),
            None => Err(ctx.infeasible(
                &self.name(),
                format!(
                    "every prefix of the search (width {}) reached a dead end",
                    self.size.width
                ),
            )),
        }
    }

    fn replans_online(&self) -> bool {
        true
    }

    fn next_from(
        &self,
        problem: &Problem,
        done: &[usize],
        stop: &Stop,
        _seed: u64,
    ) -> Result<Option<usize>, PlanError> {
        self.guide.check(&self.name(), problem)?;
        let ctx = PlanContext::new(problem, self.time_limit_s);
        guided_next(&ctx, &self.guide, self.size, done, stop)
    }
}

/// The `ppo-search` entry of the registry.
pub fn search_entry() -> PlannerEntry {
    PlannerEntry::new(
        ("ppo-search", TOUR_OBJECTIVES),
        "guided beam search: the learned leg-time guide ranks every child, exact legs only for \
         the `expand` best (guide=plane: the hand-made plane-angle rule); sized to beam's time",
        kessler_planners::registry::options_of(&SearchOptions::default()),
        |opts, _, _| {
            let options: SearchOptions = from_options(opts)?;
            let planner = GuidedSearchPlanner::new(&options).map_err(|e| e.to_string())?;
            Ok(Box::new(planner) as Box<dyn Planner>)
        },
    )
}
