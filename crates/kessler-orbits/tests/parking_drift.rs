//! The chaser's parking / depot orbit drifts with J2 as a debris object's orbit does under SGP4
//! (SPEC §10): `ParkingOrbit::drifting_state_at` against SGP4 of a TLE with the same mean
//! orbit, over three days.

use std::f64::consts::{PI, TAU};

use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::time::parse_utc;
use kessler_orbits::tle_writer::{TleElements, format_tle_lines};
use kessler_orbits::{Catalog, KeplerElements, LoadOptions, ParkingOrbit, StateVector};

/// The Kozai mean motion (rad/min) whose SGP4 initialisation recovers the Brouwer mean
/// semi-major axis `a_km`: SGP4's `initl` un-Kozai step (Vallado 2006) inverted by fixed-point
/// iteration, for a circular orbit.
fn kozai_mean_motion_rad_min(a_km: f64, inc_deg: f64) -> f64 {
    let g = sgp4::WGS72;
    let a_er = a_km / g.ae;
    let n_unkozai = g.ke / a_er.powf(1.5);
    let c = inc_deg.to_radians().cos();
    let d1 = 0.75 * g.j2 * (3.0 * c * c - 1.0);
    let mut n = n_unkozai;
    for _ in 0..50 {
        let ak = (g.ke / n).powf(2.0 / 3.0);
        let del = d1 / (ak * ak);
        let adel = ak * (1.0 - del * del - del * (1.0 / 3.0 + 134.0 * del * del / 81.0));
        let del = d1 / (adel * adel);
        n = n_unkozai * (1.0 + del);
    }
    n
}

/// An SGP4 track of the parking orbit's mean orbit: circular, no drag, seconds after t0.
fn sgp4_of(p: &ParkingOrbit) -> impl Fn(f64) -> StateVector {
    let t0 = parse_utc("2021-10-02T00:00:00Z").unwrap();
    let n = kozai_mean_motion_rad_min(p.radius_km(), p.inc_deg);
    let el = TleElements {
        name: None,
        norad: 99_001,
        classification: 'U',
        intl_designator: String::new(),
        epoch: t0,
        mean_motion_dot_rev_day2: 0.0,
        mean_motion_ddot_rev_day3: 0.0,
        bstar_per_earth_radius: 0.0,
        element_set_number: 1,
        inclination_deg: p.inc_deg,
        raan_deg: p.raan_deg,
        eccentricity: 0.0,
        arg_perigee_deg: 0.0,
        mean_anomaly_deg: p.u_deg,
        mean_motion_rev_day: n * 1440.0 / TAU,
        revolution_number: 0,
    };
    let [l1, l2] = format_tle_lines(&el).unwrap();
    let catalog =
        Catalog::from_text(&format!("{l1}\n{l2}\n"), "mean.tle", LoadOptions::default()).unwrap();
    let eph = catalog.objects[0].ephemeris.clone();
    move |t_s| eph.state_at_minutes(t_s / 60.0).unwrap()
}

fn wrap_pi(x: f64) -> f64 {
    (x + PI).rem_euclid(TAU) - PI
}

/// RAAN and argument of latitude of `b` minus those of `a` (osculating, rad, wrapped to ±π).
fn angle_differences(a: &StateVector, b: &StateVector) -> (f64, f64) {
    let ea = KeplerElements::from_state(a, MU_EARTH_KM3_S2).unwrap();
    let eb = KeplerElements::from_state(b, MU_EARTH_KM3_S2).unwrap();
    (
        wrap_pi(eb.raan_rad - ea.raan_rad),
        wrap_pi(eb.argument_of_latitude_rad() - ea.argument_of_latitude_rad()),
    )
}

/// SGP4's RAAN and u minus the model's, averaged over one orbit centred on `t_s` (the average
/// removes SGP4's short-period terms, which the mean circle leaves out).
fn mean_offsets(
    p: &ParkingOrbit,
    sgp4: &impl Fn(f64) -> StateVector,
    t_s: f64,
    j2: bool,
) -> (f64, f64) {
    let samples = 120;
    let period = p.period_s();
    let (mut d_raan, mut d_u) = (0.0, 0.0);
    for k in 0..samples {
        let t = t_s + period * ((k as f64 + 0.5) / samples as f64 - 0.5);
        let model = if j2 {
            p.drifting_state_at(t)
        } else {
            p.state_at(t)
        };
        let (a, b) = angle_differences(&model, &sgp4(t));
        d_raan += a;
        d_u += b;
    }
    (d_raan / samples as f64, d_u / samples as f64)
}

/// The tolerances the drift is held to, per day: RAAN 0.0005°, argument of latitude 0.001°
/// (about 0.13 km along track). Measured: well inside (printed with --nocapture).
const RAAN_TOL_DEG_DAY: f64 = 0.0005;
const U_TOL_DEG_DAY: f64 = 0.001;

#[test]
fn drift_matches_sgp4_of_the_same_mean_orbit() {
    let days = 3.0;
    for p in [
        ParkingOrbit::new(780.0, 86.4, 120.0, 30.0).unwrap(), // Iridium 33's debris
        ParkingOrbit::new(550.0, 53.0, 10.0, 0.0).unwrap(),
        ParkingOrbit::new(700.0, 98.2, 250.0, 200.0).unwrap(), // sun-synchronous: RAAN grows
    ] {
        let sgp4 = sgp4_of(&p);
        let (raan0, u0) = mean_offsets(&p, &sgp4, p.period_s(), true);
        let (raan1, u1) = mean_offsets(&p, &sgp4, days * 86_400.0, true);
        let raan_err = (raan1 - raan0).to_degrees() / days;
        let u_err = (u1 - u0).to_degrees() / days;
        let (raan_dot, u_dot) = p.j2_secular_rates_rad_s();
        let mut worst_km: f64 = 0.0;
        for k in 0..=(days * 96.0) as usize {
            let t = k as f64 * 900.0;
            worst_km =
                worst_km.max((p.drifting_state_at(t).position_km - sgp4(t).position_km).length());
        }
        println!(
            "{p}: RAAN drift {:.4}°/day, model − SGP4 {raan_err:+.5}°/day; u drift beyond two-body \
             {:+.4}°/day, model − SGP4 {u_err:+.5}°/day; position within {worst_km:.1} km of SGP4 over {days} days",
            raan_dot.to_degrees() * 86_400.0,
            (u_dot - p.mean_motion_rad_s()).to_degrees() * 86_400.0,
        );
        assert!(
            raan_err.abs() < RAAN_TOL_DEG_DAY,
            "{p}: RAAN {raan_err}°/day"
        );
        assert!(u_err.abs() < U_TOL_DEG_DAY, "{p}: u {u_err}°/day");
        // The mean circle leaves out SGP4's short-period terms (a few km) and nothing grows.
        assert!(worst_km < 20.0, "{p}: {worst_km} km");
        // Two-body motion (no drift) fails the same check by far: the test can tell.
        let (raan_tb0, u_tb0) = mean_offsets(&p, &sgp4, p.period_s(), false);
        let (raan_tb1, u_tb1) = mean_offsets(&p, &sgp4, days * 86_400.0, false);
        let two_body = ((raan_tb1 - raan_tb0).to_degrees() / days).abs()
            + ((u_tb1 - u_tb0).to_degrees() / days).abs();
        assert!(
            two_body > 20.0 * (RAAN_TOL_DEG_DAY + U_TOL_DEG_DAY),
            "{p}: {two_body}"
        );
    }
}

#[test]
fn drifting_velocity_is_the_derivative_of_the_path() {
    let p = ParkingOrbit::new(780.0, 86.4, 120.0, 30.0).unwrap();
    for t in [0.0, 5_000.0, 200_000.0] {
        let h = 0.5;
        let numeric = (p.drifting_state_at(t + h).position_km
            - p.drifting_state_at(t - h).position_km)
            / (2.0 * h);
        let v = p.drifting_state_at(t).velocity_km_s;
        assert!(
            (numeric - v).length() < 1e-6,
            "{t}: {}",
            (numeric - v).length()
        );
        // Circular: the radius stays, and the speed is the radius times the angular rate.
        assert!((p.drifting_state_at(t).position_km.length() - p.radius_km()).abs() < 1e-9);
    }
    // At t0 the drifting orbit starts where the two-body one does.
    assert!((p.drifting_state_at(0.0).position_km - p.state_at(0.0).position_km).length() < 1e-9);
}
