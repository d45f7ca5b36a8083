//! The campaign's repair: targets the synthesis could not fit in the window, and the targets of
//! its smallest missions, are inserted into the other missions where that costs least (the
//! insertion's rendezvous epoch chosen on the estimate, the mission's other epochs kept). A
//! small mission is dissolved when placing its targets elsewhere costs less than flying it.

use kessler_transfers::drift_leg::estimate_transfer;

use super::planned::{GAP_MARGIN_DAYS, PlannedMission, SearchOptions};
use super::problem::FleetProblem;

/// The dearest transfer (estimate, km/s) a leftover may be placed with.
pub const LAST_RESORT_KM_S: f64 = 1.5;

/// Missions of at most this many targets are offered for dissolving.
pub const DISSOLVE_AT_MOST: usize = 4;

/// Mission `m`'s time bounds among `missions` (in time order): the earliest first rendezvous
/// (a mission gap after the previous one's end, or the window's start) and the latest end (a
/// mission gap before the next one's start, and the window's end).
pub fn mission_bounds(problem: &FleetProblem, missions: &[PlannedMission], m: usize) -> (f64, f64) {
    let r = &problem.rules;
    let lo = if m == 0 {
        r.window_start_day
    } else {
        missions[m - 1].end_day(problem) + r.mission_gap_days
    };
    let hi = missions
        .get(m + 1)
        .map_or(r.window_end_day, |n| n.arrivals_day[0] - r.mission_gap_days)
        .min(r.window_end_day);
    (lo, hi)
}

fn est(
    problem: &FleetProblem,
    a: usize,
    b: usize,
    arrive_a: f64,
    arrive_b: f64,
    o: &SearchOptions,
) -> f64 {
    if o.banned
        .contains(&(problem.targets[a].id, problem.targets[b].id))
    {
        return f64::INFINITY;
    }
    estimate_transfer(
        &problem.model,
        &problem.targets[a].mean,
        &problem.targets[b].mean,
        arrive_a + problem.rules.stay_days,
        arrive_b,
    )
    .dv_km_s
}

/// Mission `m` with target `j` inserted where it costs least: (the new mission, Δcost MEUR).
pub fn best_insertion(
    problem: &FleetProblem,
    missions: &[PlannedMission],
    m: usize,
    j: usize,
    o: &SearchOptions,
) -> Option<(PlannedMission, f64)> {
    let r = &problem.rules;
    let mission = &missions[m];
    let (_, old_cost) = mission.estimated_cost(problem, o.dv_calibration)?;
    let (lo, hi) = mission_bounds(problem, missions, m);
    let n = mission.targets.len();
    let t = &mission.arrivals_day;
    let gap = r.max_rendezvous_gap_days - GAP_MARGIN_DAYS;
    let step = r.stay_days + o.min_transfer_days;
    let mut best: Option<(PlannedMission, f64)> = None;
    for p in 0..=n {
        // The window of the new rendezvous epoch.
        let (from, to) = match p {
            0 => ((t[0] - gap).max(lo), t[0] - step),
            _ if p == n => (t[n - 1] + step, (t[n - 1] + gap).min(hi - r.stay_days)),
            _ => (
                (t[p] - gap).max(t[p - 1] + step),
                (t[p - 1] + gap).min(t[p] - step),
            ),
        };
        let mut tj = from;
        while tj <= to {
            let mut dvs = mission.est_dv_km_s.clone();
            let ok = match p {
                0 => {
                    let d = est(problem, j, mission.targets[0], tj, t[0], o);
                    dvs.insert(0, d);
                    d <= o.max_transfer_km_s
                }
                _ if p == n => {
                    let d = est(problem, mission.targets[n - 1], j, t[n - 1], tj, o);
                    dvs.push(d);
                    d <= o.max_transfer_km_s
                }
                _ => {
                    let d1 = est(problem, mission.targets[p - 1], j, t[p - 1], tj, o);
                    let d2 = est(problem, j, mission.targets[p], tj, t[p], o);
                    dvs[p - 1] = d1;
                    dvs.insert(p, d2);
                    d1.max(d2) <= o.max_transfer_km_s
                }
            };
            if ok {
                let mut targets = mission.targets.clone();
                targets.insert(p, j);
                let mut arrivals = t.clone();
                arrivals.insert(p, tj);
                let cand = PlannedMission {
                    targets,
                    arrivals_day: arrivals,
                    est_dv_km_s: dvs,
                };
                if let Some((m0, cost)) = cand.estimated_cost(problem, o.dv_calibration)
                    && m0 <= o.max_launch_kg
                    && best.as_ref().is_none_or(|b| cost - old_cost < b.1)
                {
                    best = Some((cand, cost - old_cost));
                }
            }
            tj += 0.5;
        }
    }
    best
}

/// Inserts `j` into the mission where it costs least; `false` if none can take it.
fn insert_best(
    problem: &FleetProblem,
    missions: &mut [PlannedMission],
    j: usize,
    o: &SearchOptions,
) -> Option<f64> {
    let best = (0..missions.len())
        .filter_map(|m| best_insertion(problem, missions, m, j, o).map(|(c, d)| (m, c, d)))
        .min_by(|a, b| a.2.total_cmp(&b.2))?;
    missions[best.0] = best.1;
    Some(best.2)
}

/// Places `leftovers` and dissolves the small missions that are cheaper placed elsewhere.
/// Returns the targets that could not be placed (empty when the campaign is complete).
pub fn repair(
    problem: &FleetProblem,
    missions: &mut Vec<PlannedMission>,
    leftovers: &[usize],
    o: &SearchOptions,
) -> Vec<usize> {
    let mut unplaced = Vec::new();
    // A leftover must go somewhere: where no leg within the search's limits takes it, a
    // dearer leg (up to LAST_RESORT_KM_S) and a heavier mission may.
    let last_resort = SearchOptions {
        max_transfer_km_s: o.max_transfer_km_s.max(LAST_RESORT_KM_S),
        max_launch_kg: problem.mass.dry_kg + problem.mass.max_propellant_kg,
        ..o.clone()
    };
    for &j in leftovers {
        if insert_best(problem, missions, j, o).is_none()
            && insert_best(problem, missions, j, &last_resort).is_none()
        {
            unplaced.push(j);
        }
    }
    loop {
        let mut order: Vec<usize> = (0..missions.len())
            .filter(|&m| missions[m].targets.len() <= DISSOLVE_AT_MOST)
            .collect();
        order.sort_by_key(|&m| missions[m].targets.len());
        let mut changed = false;
        for m in order {
            let Some((_, saving)) = missions[m].estimated_cost(problem, o.dv_calibration) else {
                continue;
            };
            let mut trial: Vec<PlannedMission> = missions.clone();
            let gone = trial.remove(m);
            let mut added = 0.0;
            let mut placed = true;
            for &j in &gone.targets {
                match insert_best(problem, &mut trial, j, o) {
                    Some(d) => added += d,
                    None => {
                        placed = false;
                        break;
                    }
                }
            }
            if placed && added < saving {
                *missions = trial;
                changed = true;
                break;
            }
        }
        if !changed {
            break;
        }
    }
    unplaced
}
