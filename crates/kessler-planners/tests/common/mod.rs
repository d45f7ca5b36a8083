//! Shared test helpers: the Iridium 33 catalog, sampled scenarios and brute force.

#![allow(dead_code)]

use std::path::Path;
use std::sync::OnceLock;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_planners::Plan;
use kessler_planners::scenario::{ModelSpec, Scenario, sample_scenarios, split_objects};
use kessler_transfers::{LegOracle, fly};
use rayon::prelude::*;

pub const IRIDIUM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../testdata/data/iridium-33-debris-2021-10-02.tle"
);
pub const SEQUENCES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../testdata/reference/sequences-paper-model.csv"
);

pub fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| Catalog::load(Path::new(IRIDIUM), LoadOptions::default()).unwrap())
}

/// `count` scenarios of `size` objects from the test split.
pub fn scenarios(model: ModelSpec, size: usize, count: usize, seed: u64) -> Vec<Scenario> {
    let split = split_objects(catalog(), 2024);
    sample_scenarios(catalog(), &split.test, count, size, &model, seed).unwrap()
}

/// The best order over all n! permutations, each flown with `fly` (independent of the
/// planners' code); `None` when no permutation flies. Ties keep the lexicographically first.
pub fn brute_force(oracle: &LegOracle) -> Option<(Vec<usize>, f64)> {
    let n = oracle.len();
    let best_per_first: Vec<Option<(Vec<usize>, f64)>> = (0..n)
        .into_par_iter()
        .map(|first| {
            let mut rest: Vec<usize> = (0..n).filter(|&j| j != first).collect();
            let mut best: Option<(Vec<usize>, f64)> = None;
            loop {
                let mut order = vec![first];
                order.extend(&rest);
                if let Ok(t) = fly(oracle, &order)
                    && best.as_ref().is_none_or(|b| t.ttr_s < b.1)
                {
                    best = Some((order, t.ttr_s));
                }
                if !next_permutation(&mut rest) {
                    break;
                }
            }
            best
        })
        .collect();
    best_per_first
        .into_iter()
        .flatten()
        .fold(None, |acc: Option<(Vec<usize>, f64)>, b| match acc {
            Some(a) if a.1 <= b.1 => Some(a),
            _ => Some(b),
        })
}

/// (shortest, longest TTR, orders that fly) over all permutations.
pub fn ttr_range(oracle: &LegOracle) -> (f64, f64, usize) {
    let mut order: Vec<usize> = (0..oracle.len()).collect();
    let (mut lo, mut hi, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0);
    loop {
        if let Ok(t) = fly(oracle, &order) {
            lo = lo.min(t.ttr_s);
            hi = hi.max(t.ttr_s);
            count += 1;
        }
        if !next_permutation(&mut order) {
            return (lo, hi, count);
        }
    }
}

/// Lexicographic next permutation; false after the last.
pub fn next_permutation(v: &mut [usize]) -> bool {
    if v.len() < 2 {
        return false;
    }
    let mut i = v.len() - 1;
    while i > 0 && v[i - 1] >= v[i] {
        i -= 1;
    }
    if i == 0 {
        return false;
    }
    let mut j = v.len() - 1;
    while v[j] <= v[i - 1] {
        j -= 1;
    }
    v.swap(i - 1, j);
    v[i..].reverse();
    true
}

/// A plan is a permutation, its tour is what `fly` gives for its order (bit for bit), and
/// its NORAD list matches.
pub fn assert_valid(oracle: &LegOracle, plan: &Plan) {
    let n = oracle.len();
    let mut sorted = plan.order.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        (0..n).collect::<Vec<_>>(),
        "{}: not a permutation",
        plan.planner
    );
    // The seed's own scoring of an order (kessler_transfers::fly) and the problem's one rule
    // must agree to the bit.
    let again = fly(oracle, &plan.order).unwrap();
    let legs: Vec<_> = plan.legs().copied().collect();
    assert_eq!(again.legs, legs, "{}: legs differ from fly", plan.planner);
    assert_eq!(
        (again.ttr_s, again.total_dv_km_s),
        (plan.ttr_s(), plan.dv_km_s),
        "{}: tour differs from fly",
        plan.planner
    );
    assert_eq!(plan.stops.len(), n);
    assert!(plan.ttr_s() > 0.0 || n == 0);
    for (k, &i) in plan.order.iter().enumerate() {
        assert_eq!(plan.norad[k], oracle.objects()[i].norad);
    }
}
