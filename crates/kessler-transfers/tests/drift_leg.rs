//! Drift legs between GTOC9 debris: flown again from their impulses by a tighter integrator
//! they meet the target within GTOC9's tolerances, cheaper than a direct two-impulse leg; the estimate is zero for no change and Hohmann's for a change of a alone.

use kessler_orbits::StateVector;
use kessler_orbits::gtoc9::builtin_debris;
use kessler_orbits::j2::{GTOC9, J2Model, SecularJ2Orbit};
use kessler_transfers::drift_leg::{DriftLegOptions, Target, drift_leg, estimate_transfer};
use kessler_transfers::j2_leg::{Shooting, best_j2_leg};

const T0: f64 = 23_467.0;

#[test]
fn a_drift_leg_flown_again_meets_its_target() {
    let debris = builtin_debris().unwrap();
    let (a, b) = (&debris[19].orbit, &debris[47].orbit);
    let (depart, arrive) = (T0 + 323.2, T0 + 348.2);
    let leg = drift_leg(&GTOC9, a, b, depart, arrive, &DriftLegOptions::default()).unwrap();
    assert!(leg.depart.epoch_day >= depart && leg.depart.epoch_day < depart + 0.07);
    assert_eq!(leg.arrive.epoch_day, arrive);
    // An independent flight: a tighter integrator, impulse after impulse.
    let tight = J2Model {
        rtol: 1e-13,
        atol_km: 1e-11,
        ..GTOC9
    };
    let start = a.state_at(&GTOC9, leg.depart.epoch_day);
    assert!((start.position_km - leg.depart.state.position_km).length() < 1e-9);
    let mut s = StateVector::new(start.position_km, start.velocity_km_s + leg.depart.dv_km_s);
    let mut t = leg.depart.epoch_day;
    for next in [&leg.raise, &leg.dsm] {
        s = tight
            .propagate(&s, (next.epoch_day - t) * 86_400.0)
            .unwrap();
        assert!((s.position_km - next.state.position_km).length() < 1e-3);
        s = StateVector::new(s.position_km, s.velocity_km_s + next.dv_km_s);
        t = next.epoch_day;
    }
    let end = tight.propagate(&s, (arrive - t) * 86_400.0).unwrap();
    let target = Target::state_at(b, &GTOC9, arrive);
    let miss_m = (end.position_km - target.position_km).length() * 1000.0;
    assert!(miss_m < 100.0, "{miss_m} m from debris 47");
    let v_err = (end.velocity_km_s + leg.arrive.dv_km_s - target.velocity_km_s).length() * 1000.0;
    assert!(v_err < 1.0, "{v_err} m/s off debris 47's velocity");
    let total = leg.depart.dv_km_s.length()
        + leg.raise.dv_km_s.length()
        + leg.dsm.dv_km_s.length()
        + leg.arrive.dv_km_s.length();
    assert!((total - leg.dv_km_s).abs() < 1e-12);

    // Cheaper than going at once: the best two-impulse J2 leg departing at the same time,
    // over up to 8 revolutions, pays the whole plane change and the phasing.
    let direct = [0.2, 0.3, 0.4, 0.5]
        .iter()
        .filter_map(|days| {
            let to = Target::state_at(b, &GTOC9, depart + days);
            best_j2_leg(
                &GTOC9,
                &start,
                &to,
                days * 86_400.0,
                8,
                &Shooting::default(),
            )
            .ok()
            .flatten()
        })
        .map(|l| l.dv_km_s)
        .fold(f64::INFINITY, f64::min);
    assert!(direct.is_finite());
    assert!(
        leg.dv_km_s < 0.8 * direct,
        "{} km/s, direct {direct}",
        leg.dv_km_s
    );
}

#[test]
fn the_estimate_is_zero_for_no_change_and_hohmann_for_a_change_of_a() {
    let debris = builtin_debris().unwrap();
    let a = debris[5].orbit;
    let same = estimate_transfer(&GTOC9, &a, &a, T0, T0 + 10.0);
    assert!(same.dv_km_s < 1e-12, "{}", same.dv_km_s);
    // The same plane at arrival, 40 km higher: V Δa / (2a) for a small change, whatever the
    // drift (the node rates differ, but the estimate may not use a drift it cannot undo
    // for free — it must not come out cheaper than the change of a itself).
    let arrive = T0 + 0.001;
    let mut b: SecularJ2Orbit = a;
    b.a_km += 40.0;
    b.epoch_day = arrive;
    let mut a_now = a;
    let el = a.elements_at(&GTOC9, arrive);
    a_now.epoch_day = arrive;
    a_now.raan_rad = el.raan_rad;
    a_now.argp_rad = el.arg_periapsis_rad;
    b.raan_rad = el.raan_rad;
    b.argp_rad = el.arg_periapsis_rad;
    let est = estimate_transfer(&GTOC9, &a_now, &b, arrive, arrive);
    let mean_a = a.a_km + 20.0;
    let hohmann = (GTOC9.mu_km3_s2 / mean_a).sqrt() * 40.0 / (2.0 * mean_a);
    assert!(
        (est.dv_km_s - hohmann).abs() < 1e-9 * hohmann.max(1.0),
        "{} vs {hohmann}",
        est.dv_km_s
    );
    // A longer drift can only help.
    let longer = estimate_transfer(
        &GTOC9,
        &debris[19].orbit,
        &debris[47].orbit,
        T0 + 323.2,
        T0 + 348.2,
    );
    let shorter = estimate_transfer(
        &GTOC9,
        &debris[19].orbit,
        &debris[47].orbit,
        T0 + 347.0,
        T0 + 348.2,
    );
    assert!(longer.dv_km_s < shorter.dv_km_s);
}

#[test]
fn too_short_a_leg_is_refused() {
    let debris = builtin_debris().unwrap();
    let e = drift_leg(
        &GTOC9,
        &debris[1].orbit,
        &debris[2].orbit,
        T0,
        T0 + 0.1,
        &DriftLegOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("too short"), "{e}");
}
