//! The Δv lower bound (SPEC §10) never exceeds the Δv of a real leg: every Lambert arc between
//! Iridium 33 debris at random times, any revolution count up to 16 and both branches, costs at
//! least the bound; so do arcs between random orbits in either sense.

mod common;

use common::catalog;
use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::time::parse_utc;
use kessler_transfers::track::{Sgp4Track, Track};
use kessler_transfers::{dv_lower_bound_km_s, solve_lambert, two_impulse_dv};
use proptest::prelude::*;

fn state(i: usize, t_s: f64) -> StateVector {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    Sgp4Track::new(catalog().objects[i].ephemeris.clone(), &t0)
        .unwrap()
        .state_at(t_s)
        .unwrap()
}

/// Every arc from `a` to `b` in `tof_s` (up to `max_revs` revolutions, both senses) costs at
/// least the bound; returns how many arcs were checked and the tightest ratio Δv / bound.
fn check_all_arcs(a: &StateVector, b: &StateVector, tof_s: f64, max_revs: u32) -> (usize, f64) {
    let bound = dv_lower_bound_km_s(a, b);
    let (mut arcs, mut tightest) = (0, f64::INFINITY);
    let h = a.position_km.cross(a.velocity_km_s);
    for direction in [h, -h] {
        let Ok(solutions) = solve_lambert(
            a.position_km,
            b.position_km,
            tof_s,
            MU_EARTH_KM3_S2,
            direction,
            max_revs,
        ) else {
            continue;
        };
        for arc in &solutions {
            let dv = two_impulse_dv(a.velocity_km_s, arc, b.velocity_km_s);
            assert!(
                dv >= bound * (1.0 - 1e-12) - 1e-12,
                "arc {} revs {:?}: Δv {dv} km/s below the bound {bound} km/s",
                arc.revs,
                arc.branch
            );
            arcs += 1;
            if bound > 0.0 {
                tightest = tightest.min(dv / bound);
            }
        }
    }
    (arcs, tightest)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn no_debris_leg_beats_the_bound(
        i in 0usize..200,
        j in 0usize..200,
        depart_s in 0.0f64..3.0 * 86_400.0,
        tof_s in 600.0f64..86_400.0,
        max_revs in 0u32..=16,
    ) {
        prop_assume!(i != j);
        let n = catalog().objects.len();
        let (a, b) = (state(i % n, depart_s), state(j % n, depart_s + tof_s));
        check_all_arcs(&a, &b, tof_s, max_revs);
    }

    #[test]
    fn no_leg_between_random_orbits_beats_the_bound(
        r1 in prop::array::uniform3(-9_000.0f64..9_000.0),
        r2 in prop::array::uniform3(-9_000.0f64..9_000.0),
        v1 in prop::array::uniform3(-8.0f64..8.0),
        v2 in prop::array::uniform3(-8.0f64..8.0),
        tof_s in 300.0f64..40_000.0,
        max_revs in 0u32..=4,
    ) {
        let (r1, r2) = (DVec3::from_array(r1), DVec3::from_array(r2));
        prop_assume!(r1.length() > 6_600.0 && r2.length() > 6_600.0);
        let a = StateVector::new(r1, DVec3::from_array(v1));
        let b = StateVector::new(r2, DVec3::from_array(v2));
        check_all_arcs(&a, &b, tof_s, max_revs);
    }
}

/// How tight the bound is on real pairs (printed with --nocapture): the least ratio of an
/// arc's Δv to the bound over a fixed sample, and that the bound is far from trivial there.
#[test]
fn the_bound_is_tight_for_real_pairs() {
    let (mut arcs, mut tightest, mut largest_bound) = (0, f64::INFINITY, 0.0f64);
    for (i, j) in [(0, 1), (3, 40), (10, 77), (25, 150), (60, 61)] {
        for k in 0..8 {
            let depart = k as f64 * 10_000.0;
            for tof in [3_000.0, 20_000.0, 70_000.0] {
                let (a, b) = (state(i, depart), state(j, depart + tof));
                largest_bound = largest_bound.max(dv_lower_bound_km_s(&a, &b));
                let (n, t) = check_all_arcs(&a, &b, tof, 16);
                arcs += n;
                tightest = tightest.min(t);
            }
        }
    }
    eprintln!("{arcs} arcs: least Δv / bound {tightest:.3}; largest bound {largest_bound:.3} km/s");
    assert!(arcs > 1_000);
    assert!(tightest >= 1.0);
    assert!(
        largest_bound > 0.05,
        "the bound rejects something: {largest_bound}"
    );
}

/// What the window bound of SPEC §10 will rest on: SGP4's angular momentum changes no faster
/// than J2's torque allows, `|dh/dt| ≤ r |a_J2| ≤ 3 J2 μ Rₑ² / r³`, within a factor 2 left for
/// J3, J4 and drag. Measured over Iridium 33 debris for a day (printed with --nocapture).
#[test]
fn sgp4_angular_momentum_changes_no_faster_than_j2_allows() {
    // WGS-72, as SGP4.
    let (j2, ae) = (0.001_082_616, 6_378.135);
    let n = catalog().objects.len();
    let mut worst: f64 = 0.0;
    let step = 10.0;
    for i in (0..n).step_by(n.div_ceil(40)) {
        let mut prev = state(i, 0.0);
        for k in 1..=(86_400.0 / step) as usize {
            let s = state(i, k as f64 * step);
            let h = |s: &StateVector| s.position_km.cross(s.velocity_km_s);
            let rate = (h(&s) - h(&prev)).length() / step;
            let r = s.position_km.length().min(prev.position_km.length());
            let allowed = 3.0 * j2 * MU_EARTH_KM3_S2 * ae * ae / r.powi(3);
            worst = worst.max(rate / allowed);
            prev = s;
        }
    }
    eprintln!("largest |dh/dt| of SGP4 over 3 J2 μ Rₑ² / r³: {worst:.3}");
    assert!(worst > 0.05, "h does change: {worst}");
    assert!(worst <= 2.0, "{worst}");
}
