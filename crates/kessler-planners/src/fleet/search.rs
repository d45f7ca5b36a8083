//! Chains and campaigns on the leg estimate ([`kessler_transfers::drift_leg::estimate_transfer`]).
//!
//! - A *chain* (one mission) is grown by beam search: from every free target at the mission's
//!   start, each step tries every free target at its best arrival epoch (the estimated Δv plus a
//!   price on the days it takes, so that the chain does not idle its window away), and keeps the
//!   best partial chains of each length. Every partial chain is a candidate mission; the one
//!   with the least cost per target removed is chosen.
//! - The *campaign* is synthesised mission after mission: each gets an even share of the time
//!   left (the missions still needed at the planned targets per mission, the gaps between them
//!   deducted), and the next starts a mission gap after its end. Several settings of the planned
//!   size and the time price are tried and the campaign of least estimated J is kept.

use std::sync::Mutex;

use rayon::prelude::*;

use kessler_transfers::drift_leg::estimate_transfer;

use super::planned::{
    GAP_MARGIN_DAYS, PlannedCampaign, PlannedMission, SearchOptions, calibrated_launch_mass,
    estimated_j,
};
use super::problem::FleetProblem;
use super::repair::repair;

/// Every mission of every whole campaign a search judged: the pool it recombines.
pub type Judged = Mutex<Vec<PlannedMission>>;

pub(super) fn keep(judged: &Judged, campaign: &PlannedCampaign) {
    if let Ok(mut j) = judged.lock() {
        j.extend(campaign.missions.iter().cloned());
    }
}

/// Why no campaign was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    #[error(
        "{left} targets fit in no mission: the synthesis reached day {day:.1} (window end {end:.1}) and no mission could take them"
    )]
    WindowTooShort { left: usize, day: f64, end: f64 },
    #[error("the problem has no targets")]
    NoTargets,
}

/// The best arrival at `to`, leaving `from` (reached at `arrival_day`), no later than
/// `latest_day`: (epoch, estimated Δv km/s, score).
fn best_arrival(
    problem: &FleetProblem,
    from: usize,
    to: usize,
    arrival_day: f64,
    latest_day: f64,
    o: &SearchOptions,
) -> Option<(f64, f64, f64)> {
    let rules = &problem.rules;
    let depart = arrival_day + rules.stay_days;
    let first = depart + o.min_transfer_days;
    let last = (arrival_day + rules.max_rendezvous_gap_days - GAP_MARGIN_DAYS)
        .min(latest_day - rules.stay_days);
    if last < first {
        return None;
    }
    if o.banned
        .contains(&(problem.targets[from].id, problem.targets[to].id))
    {
        return None;
    }
    let (a, b) = (&problem.targets[from].mean, &problem.targets[to].mean);
    // The drift orbit must keep its perigee above the rule's, with a margin for the
    // eccentricity the legs pick up.
    let e = a.e.max(b.e) + 0.005;
    let low = |da: f64| a.a_km.min(b.a_km).min(a.a_km + da) * (1.0 - e);
    let score = |t: f64| {
        let est = estimate_transfer(&problem.model, a, b, depart, t);
        let dv = if low(est.delta_a_km) < rules.min_perigee_km + 10.0 {
            f64::INFINITY
        } else {
            est.dv_km_s
        };
        (
            dv,
            dv * o.dv_calibration + o.day_price_km_s * (t - arrival_day),
        )
    };
    let mut best = (first, score(first));
    let mut t = first;
    while t < last {
        t = (t + o.arrival_step_days).min(last);
        let s = score(t);
        if s.1 < best.1.1 {
            best = (t, s);
        }
    }
    // Refine by halving steps around the best grid point.
    let mut step = o.arrival_step_days / 2.0;
    while step > 1.0 / 64.0 {
        for c in [best.0 - step, best.0 + step] {
            if (first..=last).contains(&c) {
                let s = score(c);
                if s.1 < best.1.1 {
                    best = (c, s);
                }
            }
        }
        step /= 2.0;
    }
    best.1.0.is_finite().then_some((best.0, best.1.0, best.1.1))
}

#[derive(Debug, Clone)]
struct Chain {
    targets: Vec<usize>,
    arrivals: Vec<f64>,
    dvs: Vec<f64>,
    score: f64,
}

/// The `count` best missions (least estimated cost per target, at least `min_targets` of
/// them, else the longest; no two with the same targets) starting at `start_day` among the
/// free targets, ending by `end_day`. Best first.
pub fn best_chains(
    problem: &FleetProblem,
    free: &[bool],
    start_day: f64,
    end_day: f64,
    min_targets: usize,
    count: usize,
    o: &SearchOptions,
) -> Vec<PlannedMission> {
    let mut beam: Vec<Chain> = (0..problem.targets.len())
        .filter(|&i| free[i])
        .map(|i| Chain {
            targets: vec![i],
            arrivals: vec![start_day],
            dvs: vec![],
            score: 0.0,
        })
        .collect();
    let mut shortlist = Shortlist {
        best: Vec::new(),
        min_targets,
        count,
    };
    for c in &beam {
        shortlist.consider(problem, o, c);
    }
    let window = (start_day, end_day);
    while !beam.is_empty() {
        let children = next_chains(problem, free, window, o, &beam);
        for c in &children {
            shortlist.consider(problem, o, c);
        }
        beam = children;
    }
    shortlist
        .best
        .into_iter()
        .map(|(_, c)| PlannedMission {
            targets: c.targets,
            arrivals_day: c.arrivals,
            est_dv_km_s: c.dvs,
        })
        .collect()
}

/// The best missions seen so far, best first, each with its estimated cost per target (plus
/// a penalty per target short of `min_targets`).
struct Shortlist {
    best: Vec<(f64, Chain)>,
    min_targets: usize,
    count: usize,
}

impl Shortlist {
    /// Keeps `c` when it is among the `count` best, in place of a worse chain of the same
    /// targets (none of a better one).
    fn consider(&mut self, problem: &FleetProblem, o: &SearchOptions, c: &Chain) {
        let (best, count) = (&mut self.best, self.count);
        let m = PlannedMission {
            targets: c.targets.clone(),
            arrivals_day: c.arrivals.clone(),
            est_dv_km_s: c.dvs.clone(),
        };
        if let Some((_, cost)) = m.estimated_cost(problem, o.dv_calibration) {
            // Short of `min_targets`, length comes first.
            let short = self.min_targets.saturating_sub(c.targets.len()) as f64;
            let per = cost / c.targets.len() as f64 + 1e6 * short;
            if best.len() < count || best.last().is_some_and(|(b, _)| per < *b) {
                let mut set = c.targets.clone();
                set.sort_unstable();
                let same = best.iter().position(|(_, b)| {
                    let mut s2 = b.targets.clone();
                    s2.sort_unstable();
                    s2 == set
                });
                match same {
                    Some(k) if best[k].0 <= per => return,
                    Some(k) => {
                        best.remove(k);
                    }
                    None => {}
                }
                best.push((per, c.clone()));
                best.sort_by(|a, b| a.0.total_cmp(&b.0));
                best.truncate(count);
            }
        }
    }
}

/// The beam's next step: each chain extended by every free target it can reach within
/// `window` (start and end day), its `children_per_chain` best kept, then one chain per (set
/// visited, last target) and the `beam_width` best of those.
fn next_chains(
    problem: &FleetProblem,
    free: &[bool],
    window: (f64, f64),
    o: &SearchOptions,
    beam: &[Chain],
) -> Vec<Chain> {
    let (start_day, end_day) = window;
    let children: Vec<Chain> = beam
        .par_iter()
        .flat_map_iter(|c| {
            let last = *c.targets.last().unwrap_or(&0);
            let t = *c.arrivals.last().unwrap_or(&start_day);
            let mut kids: Vec<Chain> = (0..problem.targets.len())
                .filter(|&j| free[j] && !c.targets.contains(&j))
                .filter_map(|j| {
                    let (tj, dv, s) = best_arrival(problem, last, j, t, end_day, o)?;
                    if dv > o.max_transfer_km_s {
                        return None;
                    }
                    let mut k = c.clone();
                    k.targets.push(j);
                    k.arrivals.push(tj);
                    k.dvs.push(dv);
                    k.score += s;
                    let m = calibrated_launch_mass(problem, &k.dvs, o.dv_calibration)?;
                    (m.m0_kg <= o.max_launch_kg).then_some(k)
                })
                .collect();
            kids.sort_by(|a, b| a.score.total_cmp(&b.score));
            kids.truncate(o.children_per_chain);
            kids
        })
        .collect();
    // One chain per (set visited, last target): the best.
    crate::beam_depth::next_depth(
        children,
        o.beam_width,
        |c| {
            let mut set = c.targets.clone();
            set.sort_unstable();
            Some((set, *c.targets.last().unwrap_or(&0)))
        },
        |a, b| a.score.total_cmp(&b.score),
    )
}

/// Where a synthesis stands: the missions so far, the targets still free, the next start and
/// the latest end.
#[derive(Debug, Clone)]
pub(super) struct Partial {
    pub(super) missions: Vec<PlannedMission>,
    pub(super) free: Vec<bool>,
    left: usize,
    t: f64,
    end: f64,
}

impl Partial {
    /// A synthesis that leaves `reserved` one-target slots at the window's start.
    fn new(problem: &FleetProblem, reserved: usize) -> Self {
        let n = problem.targets.len();
        Self {
            missions: vec![],
            free: vec![true; n],
            left: n,
            t: problem.rules.window_start_day + reserved as f64 * slot_days(problem),
            end: problem.rules.window_end_day,
        }
    }

    /// A synthesis of the targets `free` between `start_day` and `end_day` only.
    pub(super) fn within(free: Vec<bool>, start_day: f64, end_day: f64) -> Self {
        Self {
            left: free.iter().filter(|f| **f).count(),
            missions: vec![],
            free,
            t: start_day,
            end: end_day,
        }
    }

    pub(super) fn done(&self, problem: &FleetProblem) -> bool {
        self.left == 0 || self.t + problem.rules.stay_days > self.end
    }

    /// The next mission's candidates, best first.
    pub(super) fn candidates(
        &self,
        problem: &FleetProblem,
        count: usize,
        o: &SearchOptions,
    ) -> Vec<PlannedMission> {
        let rules = &problem.rules;
        let (left, t) = (self.left, self.t);
        let k_left = (left as f64 / o.targets_per_mission).ceil().max(1.0);
        let share = (self.end - t - (k_left - 1.0) * rules.mission_gap_days) / k_left;
        let end = if k_left <= 1.0 {
            self.end
        } else {
            (t + share * o.time_slack).min(self.end)
        };
        // Enough targets per mission that the missions still possible can take the rest.
        let possible = ((self.end - t + rules.mission_gap_days) / (share + rules.mission_gap_days))
            .floor()
            .max(1.0);
        let min_targets = (left as f64 / possible.min(k_left)).ceil() as usize;
        let found = best_chains(problem, &self.free, t, end, min_targets, count, o);
        if !found.is_empty() {
            return found;
        }
        // A mission to a single target always flies (no transfer).
        let first = self.free.iter().position(|f| *f).unwrap_or(0);
        vec![PlannedMission {
            targets: vec![first],
            arrivals_day: vec![t],
            est_dv_km_s: vec![],
        }]
    }

    pub(super) fn push(&mut self, problem: &FleetProblem, mission: PlannedMission) {
        for &i in &mission.targets {
            self.free[i] = false;
        }
        self.left -= mission.targets.len();
        self.t = mission.end_day(problem) + problem.rules.mission_gap_days;
        self.missions.push(mission);
    }

    /// Repairs and prices the finished campaign; what is still unplaced goes to the reserved
    /// one-target slots at the start, if there are enough.
    fn finish(
        mut self,
        problem: &FleetProblem,
        reserved: usize,
        o: &SearchOptions,
    ) -> Result<PlannedCampaign, SearchError> {
        let leftovers: Vec<usize> = (0..self.free.len()).filter(|&i| self.free[i]).collect();
        let unplaced = repair(problem, &mut self.missions, &leftovers, o);
        if unplaced.len() > reserved {
            return Err(SearchError::WindowTooShort {
                left: unplaced.len(),
                day: self.t,
                end: problem.rules.window_end_day,
            });
        }
        let singles = unplaced.iter().enumerate().map(|(k, &j)| PlannedMission {
            targets: vec![j],
            arrivals_day: vec![problem.rules.window_start_day + k as f64 * slot_days(problem)],
            est_dv_km_s: vec![],
        });
        self.missions.splice(0..0, singles);
        Ok(PlannedCampaign {
            est_j_meur: estimated_j(problem, &self.missions, o.dv_calibration),
            missions: self.missions,
            options: o.clone(),
        })
    }

    /// The greedy completion: the best candidate each time.
    fn complete(
        mut self,
        problem: &FleetProblem,
        reserved: usize,
        o: &SearchOptions,
    ) -> Result<PlannedCampaign, SearchError> {
        while !self.done(problem) {
            let next = self.candidates(problem, 1, o).swap_remove(0);
            self.push(problem, next);
        }
        self.finish(problem, reserved, o)
    }
}

/// A campaign that visits every target, mission after mission, with these settings: the
/// greedy synthesis when `o.pilot_candidates` ≤ 1, else the pilot method — each mission is
/// the candidate whose greedy completion (at `o.pilot_beam_width`) gives the least J.
/// `progress` is told the number of targets planned so far; `judged` gets the missions of
/// every whole campaign judged (the completions and the result).
///
/// Targets that fit nowhere are flown alone at the window's start: the synthesis is run again
/// leaving that many one-target slots there (up to [`MAX_RESERVED`]).
pub fn synthesize(
    problem: &FleetProblem,
    o: &SearchOptions,
    judged: &Judged,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<PlannedCampaign, SearchError> {
    if problem.targets.is_empty() {
        return Err(SearchError::NoTargets);
    }
    let mut reserved = 0;
    loop {
        match synthesize_with(problem, reserved, o, judged, progress) {
            Err(SearchError::WindowTooShort { left, .. }) if reserved < MAX_RESERVED => {
                reserved = (reserved + left).min(MAX_RESERVED);
            }
            other => return other,
        }
    }
}

/// The most one-target slots [`synthesize`] reserves.
pub const MAX_RESERVED: usize = 8;

/// One slot of a one-target mission: its stay and the gap after it.
fn slot_days(problem: &FleetProblem) -> f64 {
    problem.rules.stay_days + problem.rules.mission_gap_days
}

fn synthesize_with(
    problem: &FleetProblem,
    reserved: usize,
    o: &SearchOptions,
    judged: &Judged,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<PlannedCampaign, SearchError> {
    let n = problem.targets.len();
    let mut partial = Partial::new(problem, reserved);
    let rollout = SearchOptions {
        beam_width: o.pilot_beam_width,
        ..o.clone()
    };
    while !partial.done(problem) {
        let candidates = partial.candidates(problem, o.pilot_candidates.max(1), o);
        let next = if candidates.len() == 1 {
            candidates.into_iter().next()
        } else {
            candidates
                .into_par_iter()
                .map(|c| {
                    let mut trial = partial.clone();
                    trial.push(problem, c.clone());
                    let j = match trial.complete(problem, reserved, &rollout) {
                        Ok(r) => {
                            keep(judged, &r);
                            r.est_j_meur
                        }
                        Err(_) => f64::INFINITY,
                    };
                    (j, c)
                })
                .collect::<Vec<_>>()
                .into_iter()
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, c)| c)
        };
        let Some(next) = next else { break };
        partial.push(problem, next);
        progress(n - partial.left);
    }
    let done = partial.finish(problem, reserved, o)?;
    keep(judged, &done);
    Ok(done)
}

/// The settings tried by [`best_campaign`]: planned targets per mission × price of a day.
pub fn variants(base: &SearchOptions, sizes: &[f64], day_prices: &[f64]) -> Vec<SearchOptions> {
    let mut out = Vec::new();
    for &s in sizes {
        for &p in day_prices {
            out.push(SearchOptions {
                targets_per_mission: s,
                day_price_km_s: p,
                ..base.clone()
            });
        }
    }
    out
}

/// The campaign of least estimated J over these settings, synthesised; `judged` gets every
/// whole campaign judged.
pub fn best_synthesis(
    problem: &FleetProblem,
    settings: &[SearchOptions],
    judged: &Judged,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PlannedCampaign, SearchError> {
    let mut best: Option<PlannedCampaign> = None;
    let mut last_err = SearchError::NoTargets;
    for (k, o) in settings.iter().enumerate() {
        match synthesize(problem, o, judged, &|_| {}) {
            Ok(c) => {
                if best.as_ref().is_none_or(|b| c.est_j_meur < b.est_j_meur) {
                    best = Some(c);
                }
            }
            Err(e) => last_err = e,
        }
        progress(k + 1, settings.len());
    }
    best.ok_or(last_err)
}
