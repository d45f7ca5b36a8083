//! The search over whole campaigns (issue 35): the selection from the pool of judged missions
//! is the cheapest exact cover of the pool that keeps the mission gaps (checked against an
//! exhaustive enumeration of every cover), and the reshaping moves never make a campaign
//! dearer nor break its rules.

use kessler_orbits::gtoc9::builtin_debris;
use kessler_planners::fleet::planned::estimated_j;
use kessler_planners::fleet::pool::{dedupe, select_campaign, with_sub_chains};
use kessler_planners::fleet::reshape::improve;
use kessler_planners::fleet::search::{Judged, best_synthesis};
use kessler_planners::fleet::{FleetProblem, PlannedMission, SearchOptions};

const IDS: [u32; 9] = [81, 62, 57, 95, 103, 45, 11, 82, 71];

fn problem() -> FleetProblem {
    let mut problem = FleetProblem::gtoc9(&builtin_debris().unwrap());
    problem.targets.retain(|t| IDS.contains(&t.id));
    problem
}

fn settings() -> Vec<SearchOptions> {
    [2.0, 3.0]
        .iter()
        .map(|&size| SearchOptions {
            beam_width: 4,
            children_per_chain: 4,
            pilot_candidates: 3,
            pilot_beam_width: 2,
            targets_per_mission: size,
            ..SearchOptions::default()
        })
        .collect()
}

/// Every exact cover of the targets by `pool` whose missions keep the gap between them: the
/// least cost, by plain enumeration (no bound, no ordering).
fn exhaustive(problem: &FleetProblem, pool: &[PlannedMission], calibration: f64) -> f64 {
    fn go(
        problem: &FleetProblem,
        pool: &[(u64, f64, f64, f64)],
        covered: u64,
        chosen: &mut Vec<usize>,
        cost: f64,
        best: &mut f64,
    ) {
        let all = (1u64 << problem.targets.len()) - 1;
        if covered == all {
            *best = best.min(cost);
            return;
        }
        let t = (!covered).trailing_zeros();
        for (k, &(bits, start, free, c)) in pool.iter().enumerate() {
            if bits >> t & 1 == 0 || bits & covered != 0 {
                continue;
            }
            let apart = chosen.iter().all(|&o| {
                let (_, s2, f2, _) = pool[o];
                free <= s2 + 1e-9 || f2 <= start + 1e-9
            });
            if apart {
                chosen.push(k);
                go(problem, pool, covered | bits, chosen, cost + c, best);
                chosen.pop();
            }
        }
    }
    let gap = problem.rules.mission_gap_days;
    let cols: Vec<(u64, f64, f64, f64)> = pool
        .iter()
        .filter_map(|m| {
            let (_, c) = m.estimated_cost(problem, calibration)?;
            let bits = m.targets.iter().fold(0u64, |b, &t| b | 1 << t);
            Some((bits, m.arrivals_day[0], m.end_day(problem) + gap, c))
        })
        .collect();
    let mut best = f64::INFINITY;
    go(problem, &cols, 0, &mut Vec::new(), 0.0, &mut best);
    best
}

/// Each target visited once, the missions in time order with the gap between them, in the
/// window.
fn assert_valid(problem: &FleetProblem, missions: &[PlannedMission]) {
    let r = &problem.rules;
    let mut seen = vec![0; problem.targets.len()];
    for (k, m) in missions.iter().enumerate() {
        for &t in &m.targets {
            seen[t] += 1;
        }
        assert!(m.arrivals_day[0] >= r.window_start_day - 1e-9);
        assert!(m.end_day(problem) <= r.window_end_day + 1e-9);
        if k > 0 {
            let prev = missions[k - 1].end_day(problem) + r.mission_gap_days;
            assert!(
                m.arrivals_day[0] >= prev - 1e-9,
                "mission {k} starts too early"
            );
        }
    }
    assert!(seen.iter().all(|&s| s == 1), "targets visited: {seen:?}");
}

#[test]
fn the_pool_selection_is_the_cheapest_cover_an_exhaustive_search_finds() {
    let problem = problem();
    let judged = Judged::default();
    let best = best_synthesis(&problem, &settings(), &judged, &|_, _| {}).unwrap();
    let pool = with_sub_chains(&dedupe(judged.into_inner().unwrap()), 1);
    assert!(pool.len() >= 20, "a pool of {} missions", pool.len());
    let calibration = best.options.dv_calibration;
    let truth = exhaustive(&problem, &pool, calibration);
    // No incumbent: the branch and bound must find the optimum itself, and prove it.
    let s = select_campaign(&problem, &pool, calibration, f64::INFINITY, 10_000_000).unwrap();
    assert!(s.proven, "{} nodes", s.nodes);
    let (missions, j) = s.found.unwrap();
    assert!(
        (j - truth).abs() < 1e-9,
        "selection {j}, exhaustive {truth}"
    );
    assert!((estimated_j(&problem, &missions, calibration) - j).abs() < 1e-9);
    assert!(j <= best.est_j_meur + 1e-9);
    assert_valid(&problem, &missions);
    // With the optimum as the incumbent, nothing cheaper is found.
    let again = select_campaign(&problem, &pool, calibration, truth, 10_000_000).unwrap();
    assert!(again.proven && again.found.is_none());
}

#[test]
fn reshaping_never_makes_a_campaign_dearer_nor_breaks_its_rules() {
    let problem = problem();
    let judged = Judged::default();
    let o = SearchOptions {
        pilot_candidates: 1,
        ..settings()[0].clone()
    };
    let best = best_synthesis(&problem, std::slice::from_ref(&o), &judged, &|_, _| {}).unwrap();
    assert_valid(&problem, &best.missions);
    let rounds = std::sync::Mutex::new(0);
    let o = SearchOptions {
        reshape_rounds: 4,
        ..o
    };
    let better = improve(&problem, best.clone(), &o, &judged, &|r| {
        *rounds.lock().unwrap() = r
    });
    assert!(better.est_j_meur <= best.est_j_meur + 1e-9);
    let j = estimated_j(&problem, &better.missions, o.dv_calibration);
    assert!(
        (j - better.est_j_meur).abs() < 1e-9,
        "{j} vs {}",
        better.est_j_meur
    );
    assert_valid(&problem, &better.missions);
    assert!(*rounds.lock().unwrap() >= 1);
}
