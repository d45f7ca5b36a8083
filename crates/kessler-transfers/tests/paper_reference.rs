//! The `paper` model against independent legs and tours computed with python-sgp4 + pykep
//! (testdata/reference/legs-paper-model.csv and sequences-paper-model.csv).

use std::path::PathBuf;
use std::sync::Arc;

use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions, ParkingOrbit};
use kessler_transfers::model::fixed_single_rev_leg;
use kessler_transfers::track::{Sgp4Track, Track};
use kessler_transfers::{LegOracle, Origin, PaperModel, TransferModel, fly};

fn testdata(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
}

fn catalog() -> Catalog {
    Catalog::load(
        &testdata("data/iridium-33-debris-2021-10-02.tle"),
        LoadOptions::default(),
    )
    .unwrap()
}

fn rows(rel: &str) -> Vec<csv::StringRecord> {
    let mut r = csv::Reader::from_path(testdata(rel)).unwrap();
    r.records().map(|x| x.unwrap()).collect()
}

#[test]
fn legs_match_pykep_reference() {
    let cat = catalog();
    let model = PaperModel::default();
    let legs = rows("reference/legs-paper-model.csv");
    assert_eq!(legs.len(), 40);
    let mut worst_tau: f64 = 0.0;
    let mut worst_dv: f64 = 0.0;
    for row in &legs {
        let t0 = parse_utc(&row[0]).unwrap();
        let ready: f64 = row[2].parse().unwrap();
        let target_id: u32 = row[3].parse().unwrap();
        let tau_ref: f64 = row[4].parse().unwrap();
        let dv_ref: f64 = row[5].parse().unwrap();
        let target = Sgp4Track::new(cat.find(target_id).unwrap().ephemeris.clone(), &t0).unwrap();
        let leg = if row[1].starts_with("parking:") {
            let p = ParkingOrbit::parse(&row[1]).unwrap();
            model.leg(&p, &target, ready)
        } else {
            let from: u32 = row[1].parse().unwrap();
            let chaser = Sgp4Track::new(cat.find(from).unwrap().ephemeris.clone(), &t0).unwrap();
            model.leg(&chaser, &target, ready)
        }
        .unwrap();
        assert_eq!(leg.wait_s, 0.0);
        assert_eq!(leg.revs, 0);
        let dtau = (leg.tof_s - tau_ref).abs();
        let ddv = (leg.dv_km_s - dv_ref).abs();
        worst_tau = worst_tau.max(dtau);
        worst_dv = worst_dv.max(ddv);
        assert!(ddv < 1e-3, "{row:?}: dv {} vs {dv_ref}", leg.dv_km_s);
        assert!(dtau < 1.0, "{row:?}: tau {} vs {tau_ref}", leg.tof_s);
        // The impulses add up to the reported Δv.
        let sum = leg.dv_depart_km_s.length() + leg.dv_arrive_km_s.length();
        assert!((sum - leg.dv_km_s).abs() < 1e-12);
        let _ = target.state_at(leg.arrive_s).unwrap();
    }
    eprintln!(
        "worst |Δτ| {worst_tau:.4} s, worst |ΔΔv| {:.4} m/s",
        worst_dv * 1e3
    );
}

#[test]
fn sequences_match_pykep_reference() {
    let cat = catalog();
    let mut total_better = 0;
    for row in rows("reference/sequences-paper-model.csv") {
        let t0 = parse_utc(&row[0]).unwrap();
        let p = ParkingOrbit::new(
            row[1].parse().unwrap(),
            row[2].parse().unwrap(),
            row[3].parse().unwrap(),
            row[4].parse().unwrap(),
        )
        .unwrap();
        let ids: Vec<u32> = row[5]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let ttr_ref: f64 = row[6].parse().unwrap();
        let dv_ref: f64 = row[7].parse().unwrap();
        let taus_ref: Vec<f64> = row[8]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        let objects: Vec<_> = ids.iter().map(|id| cat.find(*id).unwrap()).collect();
        let oracle = LegOracle::new(t0, p, &objects, Arc::new(PaperModel::default())).unwrap();
        let order: Vec<usize> = (0..ids.len()).collect();
        let tour = fly(&oracle, &order).unwrap();
        let rel = (tour.ttr_s - ttr_ref).abs() / ttr_ref;
        assert!(rel < 1e-3, "TTR {} vs {ttr_ref}", tour.ttr_s);
        // Leg by leg from the reference's own ready times: the model picks the reference's τ
        // (within 1 s, or within 1 m/s of its Δv where the curve is flat), and flying the
        // reference's τ values reproduces its total Δv. (Our own tour may drift from the
        // reference after a leg whose Δv curve is flat: sub-second differences in the ready
        // time can flip a near-tie of two minima later on. Its TTR is checked above.)
        let mut ready_ref = 0.0;
        let mut fixed_dv = 0.0;
        let mut better = 0;
        for (k, tau_ref) in taus_ref.iter().enumerate() {
            let chaser = oracle
                .track(if k == 0 {
                    Origin::Parking
                } else {
                    Origin::Object(k - 1)
                })
                .unwrap();
            let target = oracle.track(Origin::Object(k)).unwrap();
            let at_ref = fixed_single_rev_leg(chaser, target, ready_ref, *tau_ref).unwrap();
            let ours = PaperModel::default()
                .leg(chaser, target, ready_ref)
                .unwrap();
            assert!(
                ours.dv_km_s <= at_ref.dv_km_s + 1e-3,
                "leg {k}: {} vs {}",
                ours.dv_km_s,
                at_ref.dv_km_s
            );
            let same =
                (ours.tof_s - tau_ref).abs() < 1.0 || (ours.dv_km_s - at_ref.dv_km_s).abs() < 1e-3;
            if !same {
                // Ours strictly better (by more than 1 m/s, asserted above): the Δv minimum sits
                // at the discontinuity where the sense rule (r × v1)·h > 0 flips the arc from
                // the short to the long way; golden-section search converges onto it and the
                // reference's final point landed on the far side (Δv jumps to ~25 km/s), so it
                // kept the grid point. Seen on 2 of the 50 reference legs.
                better += 1;
                eprintln!(
                    "  leg {k}: ours τ {:.3} Δv {:.6} beats reference τ {tau_ref} Δv {:.6}",
                    ours.tof_s, ours.dv_km_s, at_ref.dv_km_s
                );
            }
            fixed_dv += at_ref.dv_km_s;
            ready_ref += tau_ref;
        }
        assert!(better <= 2, "{better} legs differ from the reference");
        total_better += better;
        assert!((ready_ref - ttr_ref).abs() < 0.01);
        assert!(
            (fixed_dv - dv_ref).abs() < 1e-3 * taus_ref.len() as f64,
            "fixed-τ Δv {fixed_dv} vs {dv_ref}"
        );
        eprintln!(
            "TTR {:.3} vs {ttr_ref} ({rel:.2e} relative), Δv {:.3} vs {dv_ref}",
            tour.ttr_s, tour.total_dv_km_s
        );
        // Asking again hits the cache and gives the same tour.
        let again = fly(&oracle, &order).unwrap();
        assert_eq!(again, tour);
        let _ = oracle.leg(Origin::Parking, 0, 0.0).unwrap().unwrap();
    }
    assert!(
        total_better <= 3,
        "{total_better} of 50 legs differ from the reference"
    );
}

/// The scan is pruned by a plane-change lower bound; it must find what a plain scan of every
/// grid point finds.
#[test]
fn pruned_scan_finds_the_full_scan_minimum() {
    let cat = catalog();
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let model = PaperModel::default();
    for (a, b) in [(3, 40), (10, 200), (77, 5), (150, 151), (300, 2), (55, 250)] {
        let from = Sgp4Track::new(cat.objects[a].ephemeris.clone(), &t0).unwrap();
        let to = Sgp4Track::new(cat.objects[b].ephemeris.clone(), &t0).unwrap();
        for r in 0..4 {
            let ready = r as f64 * 5311.0;
            let (mut best_tau, mut best_dv) = (0.0, f64::INFINITY);
            for k in 0..=390 {
                let tau = 300.0 + 30.0 * k as f64;
                if let Ok(l) = fixed_single_rev_leg(&from, &to, ready, tau)
                    && l.dv_km_s < best_dv
                {
                    (best_tau, best_dv) = (tau, l.dv_km_s);
                }
            }
            let leg = model.leg_full_scan(&from, &to, ready).unwrap();
            assert!(
                leg.dv_km_s <= best_dv + 1e-12,
                "{a}->{b}: {} > {best_dv}",
                leg.dv_km_s
            );
            assert!(
                (leg.tof_s - best_tau).abs() <= 30.0 + 1e-9,
                "{a}->{b}: τ {} vs grid {best_tau}",
                leg.tof_s
            );
        }
    }
}
