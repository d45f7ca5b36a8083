//! kessler's J2 propagator against an independent one: SciPy's DOP853 at rtol 1e-13 from
//! GTOC9 debris states (testdata/gtoc9/j2-reference.csv, made by scripts/j2_reference.py,
//! which also turns the elements into states on its own). Required: within 1 m and 1 mm/s
//! after 10 days (about 140 revolutions).

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::gtoc9::builtin_debris;
use kessler_orbits::j2::GTOC9;

const REFERENCE: &str = include_str!("../../../testdata/gtoc9/j2-reference.csv");

#[test]
fn the_propagator_matches_scipy_dop853() {
    let debris = builtin_debris().unwrap();
    let mut rows = 0;
    for line in REFERENCE.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let id = f[0] as u32;
        let start = StateVector::new(DVec3::new(f[2], f[3], f[4]), DVec3::new(f[5], f[6], f[7]));
        // The reference's own conversion of the elements agrees with kessler's.
        let d = debris.iter().find(|d| d.id == id).unwrap();
        let own = d.orbit.state_at(&GTOC9, d.orbit.epoch_day);
        assert!(
            (own.position_km - start.position_km).length() < 1e-6,
            "debris {id}"
        );
        let end = GTOC9.propagate(&start, f[1] * 86_400.0).unwrap();
        let dr = (end.position_km - DVec3::new(f[8], f[9], f[10])).length();
        let dv = (end.velocity_km_s - DVec3::new(f[11], f[12], f[13])).length();
        assert!(dr < 1e-3, "debris {id}, {} d: {} m", f[1], dr * 1e3);
        assert!(dv < 1e-6, "debris {id}, {} d: {} mm/s", f[1], dv * 1e6);
        rows += 1;
    }
    assert_eq!(rows, 12);
}
