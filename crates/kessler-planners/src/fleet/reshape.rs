//! A search over whole campaigns: large-neighbourhood moves that take a run of consecutive
//! missions apart and plan their targets again, together, in the same stretch of the window.
//!
//! The synthesis plans mission after mission, each in its share of the time left; the last
//! ones are left with the targets that fit nowhere else, and fly them in small missions (each
//! paying the launch's base cost). A move here sees the whole stretch at once: the targets of
//! missions `i..j` between the end of mission `i − 1` and the start of mission `j`, planned
//! again as at most `j − i` missions, each in its share of the stretch, what is left inserted
//! where it costs least ([`super::repair`]). The best move of each round is kept while one
//! lowers the estimated J; every campaign a move makes goes to the pool ([`super::pool`]),
//! where moves on different stretches combine.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Mutex;

use rayon::prelude::*;

use super::planned::{PlannedCampaign, PlannedMission, SearchOptions, estimated_j};
use super::problem::FleetProblem;
use super::repair::{mission_bounds, repair};
use super::search::{Judged, Partial, keep};

/// The longest run of missions a move plans again.
pub const MAX_RUN: usize = 6;

/// A stretch planned again: its targets, its start and end (bits of the days), the most
/// missions.
type StretchKey = (Vec<usize>, u64, u64, usize);

/// A stretch as planned: its missions, and the targets they left.
type Planned = (Vec<PlannedMission>, Vec<usize>);

/// Stretches already planned, with their missions and the targets they left: a round plans
/// again only the stretches the last move changed.
#[derive(Debug, Default)]
pub struct Stretches(Mutex<HashMap<StretchKey, Planned>>);

impl Stretches {
    /// The targets `free` planned between `lo` and `hi` as at most `count` missions: the
    /// missions and the targets left.
    fn plan(
        &self,
        problem: &FleetProblem,
        free: Vec<bool>,
        (lo, hi): (f64, f64),
        count: usize,
        o: &SearchOptions,
    ) -> Planned {
        let targets: Vec<usize> = (0..free.len()).filter(|&t| free[t]).collect();
        let key = (targets, lo.to_bits(), hi.to_bits(), count);
        if let Some(hit) = self.0.lock().ok().and_then(|m| m.get(&key).cloned()) {
            return hit;
        }
        let mut partial = Partial::within(free, lo, hi);
        while !partial.done(problem) && partial.missions.len() < count {
            let next = partial.candidates(problem, 1, o).swap_remove(0);
            partial.push(problem, next);
        }
        let left: Vec<usize> = (0..partial.free.len())
            .filter(|&t| partial.free[t])
            .collect();
        let planned = (partial.missions, left);
        if let Ok(mut m) = self.0.lock() {
            m.insert(key, planned.clone());
        }
        planned
    }
}

/// The campaign with missions `run` planned again as at most `count` missions in their stretch
/// of the window; `None` when what is left fits in no mission.
pub fn reshape(
    problem: &FleetProblem,
    campaign: &PlannedCampaign,
    run: Range<usize>,
    count: usize,
    o: &SearchOptions,
    stretches: &Stretches,
) -> Option<PlannedCampaign> {
    let ms = &campaign.missions;
    if run.start >= run.end || run.end > ms.len() || count == 0 {
        return None;
    }
    // The stretch: from the first mission's earliest start to the last one's latest end.
    let (lo, _) = mission_bounds(problem, ms, run.start);
    let (_, hi) = mission_bounds(problem, ms, run.end - 1);
    let mut free = vec![false; problem.targets.len()];
    for m in &ms[run.clone()] {
        for &t in &m.targets {
            free[t] = true;
        }
    }
    let targets = free.iter().filter(|f| **f).count();
    let o = SearchOptions {
        targets_per_mission: targets as f64 / count as f64,
        ..o.clone()
    };
    let (planned, leftovers) = stretches.plan(problem, free, (lo, hi), count, &o);
    let mut missions = ms[..run.start].to_vec();
    missions.extend(planned);
    missions.extend_from_slice(&ms[run.end..]);
    if !repair(problem, &mut missions, &leftovers, &o).is_empty() {
        return None;
    }
    Some(PlannedCampaign {
        est_j_meur: estimated_j(problem, &missions, o.dv_calibration),
        missions,
        options: campaign.options.clone(),
    })
}

/// `campaign` improved by at most `o.reshape_rounds` rounds of [`reshape`] moves (every run of
/// 2 to [`MAX_RUN`] consecutive missions planned again in its stretch of the window), the
/// best move of each round kept while it lowers the estimated J. Every campaign a move makes
/// goes to `judged`. `progress` is told the rounds done.
pub fn improve(
    problem: &FleetProblem,
    campaign: PlannedCampaign,
    o: &SearchOptions,
    judged: &Judged,
    progress: &(dyn Fn(usize) + Sync),
) -> PlannedCampaign {
    let mut best = campaign;
    let stretches = Stretches::default();
    for round in 0..o.reshape_rounds {
        let k = best.missions.len();
        // Each run planned again in one stretch as as many missions. (As one mission fewer,
        // with what is left inserted elsewhere, it never won a round on GTOC9: docs/gtoc9.)
        let runs: Vec<Range<usize>> = (2..=MAX_RUN.min(k))
            .flat_map(|w| (0..=k - w).map(move |i| i..i + w))
            .collect();
        let found = runs
            .par_iter()
            .enumerate()
            .filter_map(|(n, run)| {
                let c = reshape(problem, &best, run.clone(), run.len(), o, &stretches)?;
                keep(judged, &c);
                Some((n, c))
            })
            .min_by(|a, b| {
                a.1.est_j_meur
                    .total_cmp(&b.1.est_j_meur)
                    .then(a.0.cmp(&b.0))
            });
        progress(round + 1);
        match found {
            Some((_, c)) if c.est_j_meur < best.est_j_meur - 1e-6 => best = c,
            _ => break,
        }
    }
    best
}
