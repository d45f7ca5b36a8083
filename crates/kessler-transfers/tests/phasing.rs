//! The `phasing` model (SPEC §10) on real Iridium 33 debris: its window lower bound never
//! exceeds a leg it can fly (so rejecting by the bound never loses a feasible leg), its legs
//! keep to the window and the deadline, its search lands near a much finer grid, and a chaser
//! in the parking orbit drifts with J2.

mod common;

use std::sync::Arc;

use common::catalog;
use kessler_orbits::ParkingOrbit;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::time::parse_utc;
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{
    LegError, LegOracle, Origin, PhasingModel, TransferModel, dv_lower_bound_km_s, solve_lambert,
    two_impulse_dv,
};

fn tracks(indices: &[usize]) -> Vec<TabulatedTrack> {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    indices
        .iter()
        .map(|&i| {
            TabulatedTrack::new(
                Sgp4Track::new(catalog().objects[i].ephemeris.clone(), &t0).unwrap(),
            )
        })
        .collect()
}

/// Pairs whose planes are close (a two-state bound at t0 under `max_km_s`): the ones a
/// campaign can afford, where the bound must be right and the search good.
fn close_pairs(count: usize, max_km_s: f64) -> Vec<(usize, usize)> {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let n = catalog().objects.len();
    let states: Vec<_> = catalog()
        .objects
        .iter()
        .map(|o| {
            Sgp4Track::new(o.ephemeris.clone(), &t0)
                .unwrap()
                .state_at(0.0)
                .unwrap()
        })
        .collect();
    let mut out = Vec::new();
    // A fixed stride through the pairs: deterministic and spread over the file.
    let mut k = 0usize;
    while out.len() < count && k < n * n {
        let (i, j) = ((k * 7919) % n, (k * 104_729 + 13) % n);
        k += 1;
        if i != j && dv_lower_bound_km_s(&states[i], &states[j]) < max_km_s {
            out.push((i, j));
        }
    }
    out
}

#[test]
fn window_bound_never_exceeds_a_leg_the_model_can_fly() {
    let model = PhasingModel::default();
    let pairs = close_pairs(16, 1.5);
    assert_eq!(pairs.len(), 16);
    let mut tightest = f64::INFINITY;
    for (k, &(i, j)) in pairs.iter().enumerate() {
        let t = tracks(&[i, j]);
        let ready = (k as f64) * 7_321.0;
        let bound = model.window_lower_bound_km_s(&t[0], &t[1], ready);
        assert!(bound.is_finite() && bound >= 0.0);
        let leg = model.leg(&t[0], &t[1], ready).unwrap();
        assert!(
            bound <= leg.dv_km_s,
            "pair {i}->{j}: window bound {bound} above the search's leg {}",
            leg.dv_km_s
        );
        tightest = tightest.min(leg.dv_km_s / bound.max(1e-9));
        // Stronger: below every arc anywhere in the window, not only the one the search chose.
        for s in 0..40 {
            let depart = ready + (s as f64 * 2_113.7) % model.window_s;
            let tof = model.tau_min_s + (s as f64 * 5_419.3) % (model.tau_max_s - model.tau_min_s);
            let c = t[0].state_at(depart).unwrap();
            let target = t[1].state_at(depart + tof).unwrap();
            let arcs = solve_lambert(
                c.position_km,
                target.position_km,
                tof,
                MU_EARTH_KM3_S2,
                c.angular_momentum(),
                16,
            )
            .unwrap_or_default();
            for arc in &arcs {
                let dv = two_impulse_dv(c.velocity_km_s, arc, target.velocity_km_s);
                assert!(
                    bound <= dv,
                    "pair {i}->{j}: bound {bound} above an arc of {dv} km/s in the window"
                );
            }
            // And the window bound never claims more than the bound at the states themselves.
            assert!(bound <= dv_lower_bound_km_s(&c, &target) + 1e-12);
        }
    }
    println!(
        "tightest leg Δv / window bound over {} pairs: {tightest:.3}",
        pairs.len()
    );
}

#[test]
fn legs_keep_to_the_window_the_time_of_flight_and_the_deadline() {
    let t = tracks(&[0, 19]);
    let model = PhasingModel::default();
    let ready = 5_000.0;
    let leg = model.leg(&t[0], &t[1], ready).unwrap();
    assert!(leg.depart_s >= ready && leg.depart_s <= ready + model.window_s);
    assert!(leg.tof_s >= model.tau_min_s && leg.tof_s <= model.tau_max_s);
    assert!(leg.revs <= model.max_revs);
    assert!((leg.arrive_s - leg.depart_s - leg.tof_s).abs() < 1e-9);
    assert!(leg.dv_km_s.is_finite() && leg.dv_km_s < 1.0, "{leg:?}");

    // A deadline before the unconstrained arrival: the leg arrives by it, at some cost.
    let deadline = leg.arrive_s - 20_000.0;
    let bounded = model.with_deadline(deadline);
    let early = bounded.leg(&t[0], &t[1], ready).unwrap();
    assert!(early.arrive_s <= deadline, "{early:?}");
    assert!(early.dv_km_s >= leg.dv_km_s - 0.02, "{early:?} vs {leg:?}");

    // No time of flight fits: a typed error, not a leg past the deadline.
    let e = model
        .with_deadline(ready + model.tau_min_s - 1.0)
        .leg(&t[0], &t[1], ready)
        .unwrap_err();
    assert!(matches!(e, LegError::PastDeadline { .. }), "{e:?}");
    assert_eq!(
        model
            .with_deadline(ready + 100.0)
            .window_lower_bound_km_s(&t[0], &t[1], ready),
        f64::INFINITY
    );
}

/// Least Δv over a grid of departures × times of flight, every arc of up to 16 revolutions.
fn grid_minimum(
    chaser: &dyn Track,
    target: &dyn Track,
    depart_step_s: f64,
    tau_step_s: f64,
    model: &PhasingModel,
) -> f64 {
    let mut best = f64::INFINITY;
    let mut depart = 0.0;
    while depart <= model.window_s {
        let c = chaser.state_at(depart).unwrap();
        let mut tof = model.tau_min_s;
        while tof <= model.tau_max_s {
            let t = target.state_at(depart + tof).unwrap();
            if let Ok(arcs) = solve_lambert(
                c.position_km,
                t.position_km,
                tof,
                MU_EARTH_KM3_S2,
                c.angular_momentum(),
                model.max_revs,
            ) {
                for arc in &arcs {
                    best = best.min(two_impulse_dv(c.velocity_km_s, arc, t.velocity_km_s));
                }
            }
            tof += tau_step_s;
        }
        depart += depart_step_s;
    }
    best
}

#[test]
fn search_lands_near_a_much_finer_grid() {
    // The benchmark (`cargo bench -p kessler-transfers --bench phasing`) measures this over a
    // larger set against a ten-times finer grid; here three pairs against a grid 4× finer in
    // departure and 12× finer in time of flight than the search's coarse grid.
    let model = PhasingModel::default();
    for (i, j) in [(0, 2), (0, 19), (0, 29)] {
        let t = tracks(&[i, j]);
        let leg = model.leg(&t[0], &t[1], 0.0).unwrap();
        let fine = grid_minimum(&t[0], &t[1], 900.0, 300.0, &model);
        assert!(
            leg.dv_km_s <= fine + 0.03,
            "pair {i}->{j}: search {} km/s, finer grid {fine} km/s",
            leg.dv_km_s
        );
    }
}

#[test]
fn a_chaser_in_the_parking_orbit_drifts_under_the_phasing_model_only() {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let parking = ParkingOrbit::new(780.0, 86.4, 120.0, 0.0).unwrap();
    let objects: Vec<_> = catalog().objects[..2].iter().collect();
    let phasing = LegOracle::new(t0, parking, &objects, Arc::new(PhasingModel::default())).unwrap();
    let paper = LegOracle::new(
        t0,
        parking,
        &objects,
        Arc::new(kessler_transfers::PaperModel::default()),
    )
    .unwrap();
    let day = 86_400.0;
    let drifting = phasing
        .track(Origin::Parking)
        .unwrap()
        .state_at(day)
        .unwrap();
    let circle = paper.track(Origin::Parking).unwrap().state_at(day).unwrap();
    assert_eq!(drifting, parking.drifting_state_at(day));
    assert_eq!(circle, parking.state_at(day));
    // J2 moves the node by −0.42°/day and the argument of latitude by −6.5°/day here: far.
    assert!((drifting.position_km - circle.position_km).length() > 500.0);

    // The depot drifts too, and is a leg's origin and destination.
    let depot = ParkingOrbit::new(790.0, 86.4, 121.0, 40.0).unwrap();
    let with_depot = phasing.with_depot(depot);
    assert_eq!(
        with_depot
            .track(Origin::Depot)
            .unwrap()
            .state_at(day)
            .unwrap(),
        depot.drifting_state_at(day)
    );
    let to_depot = with_depot
        .leg_between(Origin::Object(0), Origin::Depot, 0.0)
        .unwrap()
        .unwrap();
    assert!(to_depot.dv_km_s.is_finite());
    assert!(
        with_depot
            .dv_lower_bound_km_s(Origin::Object(0), Origin::Depot, 0.0)
            .unwrap()
            <= to_depot.dv_km_s
    );
    assert!(paper.track(Origin::Depot).is_err());
}

/// The search's settings are checked: a revolution window that holds no count, or is not a
/// number, is refused naming the field; `inf` searches every count, and the default window's
/// leg is within 5 m/s of it.
#[test]
fn the_revolution_window_is_validated_and_inf_searches_every_count() {
    for bad in [0.2, f64::NAN, -1.0] {
        let m = PhasingModel {
            revs_window: bad,
            ..PhasingModel::default()
        };
        let e = m.validate().unwrap_err();
        assert_eq!(e.field, "revs_window", "{bad}");
    }
    let every = PhasingModel {
        revs_window: f64::INFINITY,
        ..PhasingModel::default()
    };
    assert!(every.validate().is_ok());
    let cat = common::catalog();
    let t0 = kessler_orbits::time::parse_utc("2021-10-02T00:00:00Z").unwrap();
    let track = |i: usize| {
        kessler_transfers::track::TabulatedTrack::new(
            kessler_transfers::track::Sgp4Track::new(cat.objects[i].ephemeris.clone(), &t0)
                .unwrap(),
        )
    };
    let (a, b) = (track(3), track(40));
    let windowed = PhasingModel::default().leg(&a, &b, 1_000.0).unwrap();
    let full = every.leg(&a, &b, 1_000.0).unwrap();
    assert!(
        windowed.dv_km_s <= full.dv_km_s + 5e-3,
        "{windowed:?} vs {full:?}"
    );
}
