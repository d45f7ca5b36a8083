//! Lambert arcs against ESA pykep 3.0.1 (SPEC §9), against two-body propagation, and on
//! degenerate input.

use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use std::path::PathBuf;

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2 as MU;
use kessler_orbits::propagate::propagate_two_body;
use kessler_transfers::lambert::{
    Branch, Endpoint, LambertArc, LambertSolveError, MAX_REVS, solve_lambert, solve_lambert_single,
};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// SPEC §9: every velocity component within 1e-6 km/s of pykep.
const REFERENCE_TOL_KM_S: f64 = 1e-6;

/// The reference does not record the `max_revs` each case was solved with, but every case's
/// revolution counts are 0..=k with no gaps, and our solver, asked for more, finds counts above
/// k too (genuine arcs: they check out by propagation): pykep was capped at k per case. So each
/// case is solved with max_revs = k and must match exactly; asked for up to this many, we may
/// only append arcs with more than k revolutions.
const EXTRA_REVS_PROBE: u32 = 8;

#[derive(Debug, Clone, Copy)]
struct Row {
    mu: f64,
    r1: DVec3,
    r2: DVec3,
    tof_s: f64,
    prograde: bool,
    revs: u32,
    v1: DVec3,
    v2: DVec3,
}

fn reference_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/reference/lambert-pykep-leo.csv")
}

fn load_reference() -> BTreeMap<u64, Vec<Row>> {
    let path = reference_path();
    let mut reader = csv::Reader::from_path(&path)
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()));
    let headers = reader.headers().expect("header row").clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name} missing in {}", path.display()))
    };
    let names = [
        "case_id",
        "mu_km3_s2",
        "r1_x_km",
        "r1_y_km",
        "r1_z_km",
        "r2_x_km",
        "r2_y_km",
        "r2_z_km",
        "tof_s",
        "prograde",
        "revs",
        "v1_x_km_s",
        "v1_y_km_s",
        "v1_z_km_s",
        "v2_x_km_s",
        "v2_y_km_s",
        "v2_z_km_s",
    ];
    let idx: Vec<usize> = names.iter().map(|n| col(n)).collect();
    let mut cases: BTreeMap<u64, Vec<Row>> = BTreeMap::new();
    for (n, rec) in reader.records().enumerate() {
        let rec = rec.unwrap_or_else(|e| panic!("{}: record {n}: {e}", path.display()));
        let f = |k: usize| -> f64 {
            rec[idx[k]]
                .trim()
                .parse()
                .unwrap_or_else(|e| panic!("record {n} column {}: {e}", names[k]))
        };
        let v3 = |k: usize| DVec3::new(f(k), f(k + 1), f(k + 2));
        let row = Row {
            mu: f(1),
            r1: v3(2),
            r2: v3(5),
            tof_s: f(8),
            prograde: match rec[idx[9]].trim() {
                "1" => true,
                "0" => false,
                other => panic!("record {n}: prograde {other:?}"),
            },
            revs: rec[idx[10]].trim().parse().expect("revs"),
            v1: v3(11),
            v2: v3(14),
        };
        let id: u64 = rec[idx[0]].trim().parse().expect("case_id");
        cases.entry(id).or_default().push(row);
    }
    cases
}

/// Largest component difference between a reference row and an arc, km/s.
fn max_component_diff(row: &Row, arc: &LambertArc) -> f64 {
    (row.v1 - arc.v1_km_s)
        .abs()
        .max_element()
        .max((row.v2 - arc.v2_km_s).abs().max_element())
}

fn direction(prograde: bool) -> DVec3 {
    if prograde { DVec3::Z } else { -DVec3::Z }
}

#[test]
fn reproduces_every_pykep_solution() {
    let cases = load_reference();
    let total_rows: usize = cases.values().map(Vec::len).sum();
    // README: 1,000 cases, 2,746 solutions. Guards against a silently truncated file.
    assert_eq!(cases.len(), 1000);
    assert_eq!(total_rows, 2746);

    let mut worst = 0.0_f64;
    let mut extra_arcs = 0;
    let mut failures = Vec::new();
    for (&id, rows) in &cases {
        let c = rows[0];
        let cap = rows.iter().map(|r| r.revs).max().unwrap_or(0);
        let dir = direction(c.prograde);
        let arcs = match solve_lambert(c.r1, c.r2, c.tof_s, c.mu, dir, cap) {
            Ok(a) => a,
            Err(e) => {
                failures.push(format!("case {id}: {e}"));
                continue;
            }
        };
        compare_with_pykep(id, rows, &arcs, cap, &mut worst, &mut failures);
        extra_arcs += check_arcs_above_cap(id, &c, &arcs, cap, dir);
        // The hot-path entry agrees exactly with the full one on the single-revolution arc.
        let single = solve_lambert_single(c.r1, c.r2, c.tof_s, c.mu, dir).unwrap();
        assert_eq!(single, arcs[0], "case {id}");
    }
    assert!(
        failures.is_empty(),
        "{} mismatches (worst {worst:.3e} km/s):\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!(
        "pykep reference: {} cases, {total_rows} solutions matched, worst component error \
         {worst:.3e} km/s; {extra_arcs} further arcs above the per-case cap verified",
        cases.len()
    );
}

/// Matches one case's arcs with pykep's revolution count by revolution count, recording the
/// worst component error and every mismatch.
fn compare_with_pykep(
    id: u64,
    rows: &[Row],
    arcs: &[LambertArc],
    cap: u32,
    worst: &mut f64,
    failures: &mut Vec<String>,
) {
    for revs in 0..=cap {
        let ref_rows: Vec<&Row> = rows.iter().filter(|r| r.revs == revs).collect();
        let our: Vec<&LambertArc> = arcs.iter().filter(|a| a.revs == revs).collect();
        // Match as a set: the best of the (one or two) assignments.
        let err = match (ref_rows.as_slice(), our.as_slice()) {
            ([r], [a]) => max_component_diff(r, a),
            ([r0, r1], [a0, a1]) => {
                let direct = max_component_diff(r0, a0).max(max_component_diff(r1, a1));
                let swapped = max_component_diff(r0, a1).max(max_component_diff(r1, a0));
                direct.min(swapped)
            }
            _ => {
                failures.push(format!(
                    "case {id}: {} pykep solutions with {revs} revs, we have {}",
                    ref_rows.len(),
                    our.len()
                ));
                continue;
            }
        };
        *worst = worst.max(err);
        if err > REFERENCE_TOL_KM_S {
            failures.push(format!(
                "case {id} revs {revs}: max component error {err:.3e} km/s"
            ));
        }
    }
    if arcs.len() != rows.len() {
        failures.push(format!(
            "case {id}: {} pykep solutions, we have {}",
            rows.len(),
            arcs.len()
        ));
    }
}

/// Asking for more revolutions keeps the same arcs first and only appends higher counts,
/// each a genuine solution (this is what shows that pykep was capped, not blind). Returns
/// how many arcs were appended.
fn check_arcs_above_cap(id: u64, c: &Row, arcs: &[LambertArc], cap: u32, dir: DVec3) -> usize {
    let more = solve_lambert(c.r1, c.r2, c.tof_s, c.mu, dir, EXTRA_REVS_PROBE)
        .unwrap_or_else(|e| panic!("case {id}: {e}"));
    assert_eq!(&more[..arcs.len()], arcs, "case {id}");
    let mut extra_arcs = 0;
    for extra in &more[arcs.len()..] {
        assert!(extra.revs > cap, "case {id}: {extra:?}");
        let start = StateVector {
            position_km: c.r1,
            velocity_km_s: extra.v1_km_s,
        };
        let end = propagate_two_body(&start, c.tof_s, c.mu).unwrap();
        let miss = (end.position_km - c.r2).length() / c.r2.length();
        assert!(
            miss < 1e-6,
            "case {id}: {extra:?} misses r2 by {miss:.3e} relative"
        );
        extra_arcs += 1;
    }
    extra_arcs
}

#[test]
fn reference_arcs_turn_as_requested() {
    for rows in load_reference().values() {
        let c = rows[0];
        let arcs = solve_lambert(c.r1, c.r2, c.tof_s, c.mu, direction(c.prograde), 3).unwrap();
        for a in &arcs {
            let hz = c.r1.cross(a.v1_km_s).z;
            assert_eq!(hz > 0.0, c.prograde, "{c:?} {a:?}");
        }
        // pykep's rows agree with the convention too (checks our reading of `prograde`).
        for r in rows {
            assert_eq!(r.r1.cross(r.v1).z > 0.0, r.prograde, "{r:?}");
        }
    }
}

/// Degenerate input is an error, never an arc.
mod degenerate_inputs_are_errors {
    use super::*;

    type E = LambertSolveError;
    const R1: DVec3 = DVec3::new(7000.0, 0.0, 0.0);
    const R2: DVec3 = DVec3::new(0.0, 7100.0, 100.0);

    fn single(r1: DVec3, r2: DVec3, tof: f64, mu: f64, d: DVec3) -> Result<LambertArc, E> {
        solve_lambert_single(r1, r2, tof, mu, d)
    }

    #[test]
    fn collinear_endpoints() {
        let (r1, z) = (R1, DVec3::Z);
        assert!(matches!(
            single(r1, 2.0 * r1, 3000.0, MU, z),
            Err(E::Collinear { .. })
        ));
        assert!(matches!(
            single(r1, -r1, 3000.0, MU, z),
            Err(E::Collinear { .. })
        ));
        assert!(matches!(
            single(r1, r1, 3000.0, MU, z),
            Err(E::Collinear { .. })
        ));
        // 1e-12 rad off collinear is still below the floor.
        let almost = DVec3::new(7000.0, 7000.0 * 1e-12, 0.0);
        assert!(matches!(
            single(r1, almost, 3000.0, MU, z),
            Err(E::Collinear { .. })
        ));
    }

    #[test]
    fn non_positive_time_of_flight_mu_or_radius() {
        let (r1, r2, z) = (R1, R2, DVec3::Z);
        assert_eq!(
            single(r1, r2, 0.0, MU, z),
            Err(E::NonPositiveTimeOfFlight { tof_s: 0.0 })
        );
        assert_eq!(
            single(r1, r2, -5.0, MU, z),
            Err(E::NonPositiveTimeOfFlight { tof_s: -5.0 })
        );
        assert_eq!(
            single(r1, r2, 3000.0, 0.0, z),
            Err(E::NonPositiveMu { mu_km3_s2: 0.0 })
        );
        assert_eq!(
            single(DVec3::ZERO, r2, 3000.0, MU, z),
            Err(E::ZeroPosition {
                which: Endpoint::R1
            })
        );
        assert_eq!(
            single(r1, DVec3::ZERO, 3000.0, MU, z),
            Err(E::ZeroPosition {
                which: Endpoint::R2
            })
        );
    }

    #[test]
    fn non_finite_inputs() {
        let (r1, r2, z) = (R1, R2, DVec3::Z);
        let nan = DVec3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            single(nan, r2, 3000.0, MU, z),
            Err(E::NonFiniteInput { what: "r1" })
        );
        assert_eq!(
            single(r1, nan, 3000.0, MU, z),
            Err(E::NonFiniteInput { what: "r2" })
        );
        assert_eq!(
            single(r1, r2, f64::INFINITY, MU, z),
            Err(E::NonFiniteInput { what: "tof" })
        );
        assert_eq!(
            single(r1, r2, f64::NAN, MU, z),
            Err(E::NonFiniteInput { what: "tof" })
        );
        assert_eq!(
            single(r1, r2, 3000.0, f64::NAN, z),
            Err(E::NonFiniteInput { what: "mu" })
        );
        assert_eq!(
            single(r1, r2, 3000.0, MU, nan),
            Err(E::NonFiniteInput { what: "direction" })
        );
    }

    #[test]
    fn undetermined_direction() {
        let (r1, r2) = (R1, R2);
        assert!(matches!(
            single(r1, r2, 3000.0, MU, DVec3::ZERO),
            Err(E::DirectionUndetermined { .. })
        ));
        // Direction in the transfer plane (r1 × r2 is along (0, -100, 7100)·7000; x is in-plane).
        assert!(matches!(
            single(r1, r2, 3000.0, MU, DVec3::X),
            Err(E::DirectionUndetermined { .. })
        ));
    }

    #[test]
    fn multi_revolution_entry() {
        let (r1, r2, z) = (R1, R2, DVec3::Z);
        assert_eq!(
            solve_lambert(r1, r2, 3000.0, MU, z, MAX_REVS + 1),
            Err(E::MaxRevsTooLarge {
                requested: MAX_REVS + 1,
                max: MAX_REVS
            })
        );
        // The multi-revolution entry validates in the same way.
        assert!(matches!(
            solve_lambert(r1, -r1, 3000.0, MU, z, 2),
            Err(E::Collinear { .. })
        ));
        assert!(matches!(
            solve_lambert(r1, r2, -1.0, MU, z, 2),
            Err(E::NonPositiveTimeOfFlight { .. })
        ));
    }
}

#[test]
fn multi_rev_branches_are_labelled_and_ordered() {
    let r = 7000.0_f64;
    let period = TAU * (r * r * r / MU).sqrt();
    let r1 = DVec3::new(r, 0.0, 0.0);
    let r2 = DVec3::new(0.0, r, 0.0);
    let arcs = solve_lambert(r1, r2, 2.6 * period, MU, DVec3::Z, 3).unwrap();
    let labels: Vec<(u32, Branch)> = arcs.iter().map(|a| (a.revs, a.branch)).collect();
    assert_eq!(
        labels,
        vec![
            (0, Branch::Single),
            (1, Branch::LongPeriod),
            (1, Branch::ShortPeriod),
            (2, Branch::LongPeriod),
            (2, Branch::ShortPeriod),
        ]
    );
    // Long period = larger semi-major axis = larger specific energy at r1.
    let energy = |a: &LambertArc| 0.5 * a.v1_km_s.length_squared() - MU / r;
    assert!(energy(&arcs[1]) > energy(&arcs[2]));
    assert!(energy(&arcs[3]) > energy(&arcs[4]));
    // Too short for any full revolution: only the single arc.
    assert_eq!(
        solve_lambert(r1, r2, 0.5 * period, MU, DVec3::Z, 3)
            .unwrap()
            .len(),
        1
    );
}

fn unit_vector(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(
        phi.cos() * theta.sin(),
        phi.sin() * theta.sin(),
        theta.cos(),
    )
}

/// Checks one arc by propagation: departing r1 with v1, two-body motion reaches r2 after tof
/// with velocity v2.
fn check_by_propagation(
    r1: DVec3,
    r2: DVec3,
    tof_s: f64,
    arc: &LambertArc,
) -> Result<(), TestCaseError> {
    let end = propagate_two_body(
        &StateVector {
            position_km: r1,
            velocity_km_s: arc.v1_km_s,
        },
        tof_s,
        MU,
    )
    .map_err(|e| TestCaseError::fail(format!("propagation failed: {e}")))?;
    let pos_err = (end.position_km - r2).length() / r2.length();
    prop_assert!(
        pos_err < 1e-6,
        "position error {pos_err:.3e} relative for {arc:?}"
    );
    let vel_err = (end.velocity_km_s - arc.v2_km_s).length() / arc.v2_km_s.length();
    prop_assert!(
        vel_err < 1e-6,
        "velocity error {vel_err:.3e} relative for {arc:?}"
    );
    Ok(())
}

proptest! {
    // Failures are saved beside this file (the default looks for a lib.rs and finds none).
    #![proptest_config(ProptestConfig {
        cases: 4000,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    /// Random LEO geometries, 0–3 revolutions: every arc lands on r2 and turns as requested.
    #[test]
    fn lambert_arcs_round_trip_through_propagation(
        alt1 in 200.0f64..2000.0, alt2 in 200.0f64..2000.0,
        th1 in 0.01f64..3.13, ph1 in 0.0f64..TAU,
        th2 in 0.01f64..3.13, ph2 in 0.0f64..TAU,
        tof_s in 300.0f64..24_000.0, prograde in any::<bool>(), max_revs in 0u32..=3,
        dir_th in 0.0f64..PI, dir_ph in 0.0f64..TAU,
        use_z in any::<bool>(),
    ) {
        let r1 = 6378.137 + alt1;
        let r2 = 6378.137 + alt2;
        let r1 = r1 * unit_vector(th1, ph1);
        let r2 = r2 * unit_vector(th2, ph2);
        // Either the reference convention (±z) or an arbitrary chaser angular momentum.
        let dir = if use_z { if prograde { DVec3::Z } else { -DVec3::Z } } else { unit_vector(dir_th, dir_ph) };
        let cos = r1.cross(r2).normalize().dot(dir);
        // Measure-zero degenerate draws (collinear, direction in the plane) are tested elsewhere.
        prop_assume!(r1.normalize().cross(r2.normalize()).length() > 1e-6 && cos.abs() > 1e-9);
        let arcs = solve_lambert(r1, r2, tof_s, MU, dir, max_revs)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert_eq!(arcs[0].branch, Branch::Single);
        prop_assert!(arcs.len() % 2 == 1 && arcs.iter().all(|a| a.revs <= max_revs));
        for arc in &arcs {
            prop_assert!(r1.cross(arc.v1_km_s).dot(dir) > 0.0, "wrong sense: {arc:?}");
            check_by_propagation(r1, r2, tof_s, arc)?;
        }
        let single = solve_lambert_single(r1, r2, tof_s, MU, dir)
            .map_err(|e| TestCaseError::fail(format!("{e}")))?;
        prop_assert_eq!(single, arcs[0]);
    }

    /// Wild input (tiny to huge radii and times, near-collinear, any direction): an error or
    /// finite velocities, never NaN and never a panic.
    #[test]
    fn never_nan(
        log_r1 in -3.0f64..8.0, log_r2 in -3.0f64..8.0, log_tof in -6.0f64..10.0,
        th1 in 0.0f64..PI, ph1 in 0.0f64..TAU,
        log_offset in -16.0f64..0.0, antiparallel in any::<bool>(),
        dir_th in 0.0f64..PI, dir_ph in 0.0f64..TAU, max_revs in 0u32..=5,
    ) {
        let u1 = unit_vector(th1, ph1);
        let perp = u1.any_orthonormal_vector();
        let base = if antiparallel { -u1 } else { u1 };
        let u2 = (base + 10f64.powf(log_offset) * perp).normalize();
        let r1 = 10f64.powf(log_r1) * u1;
        let r2 = 10f64.powf(log_r2) * u2;
        let dir = unit_vector(dir_th, dir_ph);
        let tof = 10f64.powf(log_tof);
        match solve_lambert(r1, r2, tof, MU, dir, max_revs) {
            Ok(arcs) => {
                prop_assert!(!arcs.is_empty());
                for a in arcs {
                    prop_assert!(a.v1_km_s.is_finite() && a.v2_km_s.is_finite(), "{a:?}");
                }
            }
            // All inputs are finite, so this error would be a validation bug.
            Err(e) => prop_assert!(!matches!(e, LambertSolveError::NonFiniteInput { .. }), "{:?}", e),
        }
        if let Ok(a) = solve_lambert_single(r1, r2, tof, MU, dir) {
            prop_assert!(a.v1_km_s.is_finite() && a.v2_km_s.is_finite(), "{a:?}");
        }
    }
}
