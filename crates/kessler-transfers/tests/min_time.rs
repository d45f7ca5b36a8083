//! The `min-time` model: Δv cap respected, FIFO (arrival monotone in ready time), never slower
//! than `paper` when uncapped; and the tabulated tracks agree with SGP4.

mod common;

use common::catalog;
use kessler_orbits::ParkingOrbit;
use kessler_orbits::time::parse_utc;
use kessler_transfers::track::{Sgp4Track, TabulatedTrack, Track};
use kessler_transfers::{LegError, MinTimeModel, PaperModel, TransferModel};
use proptest::prelude::*;

fn track(i: usize) -> TabulatedTrack {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    TabulatedTrack::new(Sgp4Track::new(catalog().objects[i].ephemeris.clone(), &t0).unwrap())
}

fn capped(cap: f64) -> MinTimeModel {
    MinTimeModel {
        dv_leg_max_km_s: cap,
        ..MinTimeModel::default()
    }
}

#[test]
fn tabulated_track_matches_sgp4() {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for i in [1, 50, 120, 300] {
        let direct = Sgp4Track::new(catalog().objects[i].ephemeris.clone(), &t0).unwrap();
        let table = TabulatedTrack::new(direct.clone());
        for k in 0..500 {
            let t = k as f64 * 173.37;
            let a = direct.state_at(t).unwrap();
            let b = table.state_at(t).unwrap();
            worst.0 = worst.0.max((a.position_km - b.position_km).length());
            worst.1 = worst.1.max((a.velocity_km_s - b.velocity_km_s).length());
        }
    }
    eprintln!("table error: {:.2e} km, {:.2e} km/s", worst.0, worst.1);
    assert!(worst.0 < 1e-4, "position error {} km", worst.0);
    assert!(worst.1 < 1e-6, "velocity error {} km/s", worst.1);
    eprintln!("table error: {:.2e} km, {:.2e} km/s", worst.0, worst.1);
}

#[test]
fn uncapped_min_time_is_never_slower_than_paper() {
    let paper = PaperModel::default();
    let fast = capped(f64::INFINITY);
    for (a, b, ready) in [
        (3, 40, 0.0),
        (10, 200, 1234.5),
        (77, 5, 40000.0),
        (150, 151, 777.0),
    ] {
        let (from, to) = (track(a), track(b));
        let p = paper.leg(&from, &to, ready).unwrap();
        let m = fast.leg(&from, &to, ready).unwrap();
        assert!(
            m.duration_s() <= p.duration_s() + 1e-9,
            "{} vs {}",
            m.duration_s(),
            p.duration_s()
        );
    }
}

#[test]
fn capped_legs_respect_the_cap_and_report_infeasible() {
    let from = track(3);
    let to = track(40);
    for cap in [0.8, 1.5, 3.0] {
        match capped(cap).leg(&from, &to, 500.0) {
            Ok(leg) => {
                assert!(leg.dv_km_s <= cap + 1e-12, "{} > {cap}", leg.dv_km_s);
                assert!(leg.wait_s >= 0.0 && leg.tof_s >= 300.0 - 1e-9);
                assert!((leg.depart_s + leg.tof_s - leg.arrive_s).abs() < 1e-9);
            }
            Err(LegError::Infeasible { dv_cap_km_s }) => assert_eq!(dv_cap_km_s, cap),
            Err(e) => panic!("{e}"),
        }
    }
    // A tiny cap cannot be met: infeasible, not an error of another kind, not a panic.
    assert!(matches!(
        capped(1e-3).leg(&from, &to, 0.0),
        Err(LegError::Infeasible { .. })
    ));
}

#[test]
fn from_parking_orbit() {
    let p = ParkingOrbit::new(700.0, 86.4, 300.0, 0.0).unwrap();
    let to = track(12);
    let leg = capped(4.0).leg(&p, &to, 0.0).unwrap();
    assert!(leg.dv_km_s <= 4.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn arrival_is_monotone_in_ready_time(pair in 0usize..6, t1 in 0.0f64..20000.0, gap in 0.0f64..3000.0) {
        let pairs = [(3, 40), (10, 200), (77, 5), (150, 151), (20, 21), (300, 2)];
        let (a, b) = pairs[pair];
        let (from, to) = (track(a), track(b));
        let model = capped(3.0);
        let l1 = model.leg(&from, &to, t1);
        let l2 = model.leg(&from, &to, t1 + gap);
        if let (Ok(l1), Ok(l2)) = (l1, l2) {
            prop_assert!(l1.arrive_s <= l2.arrive_s + 1e-9, "{} > {}", l1.arrive_s, l2.arrive_s);
            prop_assert!(l1.dv_km_s <= 3.0 && l2.dv_km_s <= 3.0);
        }
    }
}
