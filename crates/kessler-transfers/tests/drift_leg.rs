//! Drift legs between GTOC9 debris: flown again from their impulses by a tighter integrator
//! they meet the target within GTOC9's tolerances, cheaper than a direct two-impulse leg, and
//! the NLP over their impulses keeps that and never costs more; the estimate is zero for no
//! change and Hohmann's for a change of a alone.

use kessler_orbits::StateVector;
use kessler_orbits::elements::KeplerElements;
use kessler_orbits::gtoc9::builtin_debris;
use kessler_orbits::j2::{GTOC9, J2Model, SecularJ2Orbit};
use kessler_transfers::drift_leg::{
    DriftLeg, DriftLegOptions, Target, drift_leg, estimate_transfer,
};
use kessler_transfers::impulse_nlp::optimised_drift_leg;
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
    let start = a.state_at(&GTOC9, leg.depart.epoch_day);
    assert!((start.position_km - leg.depart.state.position_km).length() < 1e-9);
    let (miss_m, v_err) = reflown_miss(&leg, a, b);
    assert!(miss_m < 100.0, "{miss_m} m from debris 47");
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

/// The leg flown again from A's state at its departure, impulse after impulse, by a tighter
/// integrator than the one that built it: its miss of B at arrival, m, and the velocity
/// error after the rendezvous burn, m/s.
fn reflown_miss(leg: &DriftLeg, a: &SecularJ2Orbit, b: &SecularJ2Orbit) -> (f64, f64) {
    let tight = J2Model {
        rtol: 1e-13,
        atol_km: 1e-11,
        ..GTOC9
    };
    let start = a.state_at(&GTOC9, leg.depart.epoch_day);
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
    let arrive = leg.arrive.epoch_day;
    let end = tight.propagate(&s, (arrive - t) * 86_400.0).unwrap();
    let target = Target::state_at(b, &GTOC9, arrive);
    let miss_m = (end.position_km - target.position_km).length() * 1000.0;
    let v_err = (end.velocity_km_s + leg.arrive.dv_km_s - target.velocity_km_s).length() * 1000.0;
    (miss_m, v_err)
}

/// The least osculating perigee radius just after the leg's first three impulses, km.
fn least_perigee_km(leg: &DriftLeg) -> f64 {
    [&leg.depart, &leg.raise, &leg.dsm]
        .iter()
        .map(|i| {
            let e = KeplerElements::from_state(&i.after(), GTOC9.mu_km3_s2).unwrap();
            e.semi_major_axis_km * (1.0 - e.eccentricity)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_nlp_over_the_impulses_keeps_the_rendezvous_and_never_costs_more() {
    let debris = builtin_debris().unwrap();
    // Legs of mission 3 of the 994.4-MEUR campaign (debris, the stay's end, the next rendezvous, in
    // days after the window's start): 2, 12 and 25 days.
    let cases = [
        (45, 115, 357.119, 359.119),
        (71, 41, 376.025, 378.588),
        (47, 85, 394.681, 418.381),
    ];
    let built = DriftLegOptions {
        min_perigee_km: 6_600.0,
        ..DriftLegOptions::default()
    };
    let optimised = DriftLegOptions {
        impulse_evaluations: 300,
        ..built
    };
    let (mut warm_sum, mut nlp_sum) = (0.0, 0.0);
    for (i, j, depart, arrive) in cases {
        let (a, b) = (&debris[i].orbit, &debris[j].orbit);
        let (depart, arrive) = (T0 + depart, T0 + arrive);
        let warm = drift_leg(&GTOC9, a, b, depart, arrive, &built).unwrap();
        let leg = optimised_drift_leg(&GTOC9, a, b, depart, arrive, &optimised).unwrap();
        assert!(
            leg.dv_km_s <= warm.dv_km_s,
            "{i}→{j}: {} > {}",
            leg.dv_km_s,
            warm.dv_km_s
        );
        assert!(
            leg.depart.epoch_day >= depart,
            "{i}→{j} leaves before the stay ends"
        );
        assert_eq!(leg.arrive.epoch_day, arrive);
        assert!(
            least_perigee_km(&leg) >= 6_600.0,
            "{i}→{j}: {}",
            least_perigee_km(&leg)
        );
        let (miss_m, v_err) = reflown_miss(&leg, a, b);
        assert!(
            miss_m < 100.0 && v_err < 1.0,
            "{i}→{j}: {miss_m} m, {v_err} m/s"
        );
        let total: f64 = [&leg.depart, &leg.raise, &leg.dsm, &leg.arrive]
            .iter()
            .map(|b| b.dv_km_s.length())
            .sum();
        assert!((total - leg.dv_km_s).abs() < 1e-12);
        warm_sum += warm.dv_km_s;
        nlp_sum += leg.dv_km_s;
    }
    // What it is for: the built leg's fixed shape leaves several per cent on these pairs.
    assert!(nlp_sum < 0.97 * warm_sum, "{nlp_sum} vs {warm_sum} km/s");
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
