//! Lower bounds on a leg's Δv that need no Lambert solve (SPEC §10): a campaign planner rejects
//! with them the pairs that cannot fit its remaining budget before it searches for a leg.
//!
//! The bound rests on the angular momentum. A two-impulse arc keeps one angular momentum,
//! `h_arc = r₁ × v_dep = r₂ × v_arr`. The first burn changes the chaser's `h₁ = r₁ × v₁` by
//! `r₁ × Δv₁`, the second changes `h_arc` into the target's `h₂ = r₂ × v₂` by `r₂ × Δv₂`, so
//! `|h₂ − h₁| ≤ |r₁| |Δv₁| + |r₂| |Δv₂| ≤ max(|r₁|, |r₂|) (|Δv₁| + |Δv₂|)`:
//!
//! `Δv ≥ |h₂ − h₁| / max(|r₁|, |r₂|)`
//!
//! for every arc between those two states — any revolution count, either branch, either sense.
//! It holds the plane change (it is exactly `2 v sin(α/2)` between circular orbits of one
//! radius whose planes are α apart) and the change of orbit size; it says nothing of phase
//! (two objects on one orbit, apart along it, have a bound of 0).

use kessler_orbits::StateVector;

/// The least Δv, km/s, that any two-impulse transfer can have from `chaser` (its state at the
/// first burn) to `target` (its state at the second burn): `|h₂ − h₁| / max(|r₁|, |r₂|)`
/// (see the module documentation for the proof).
pub fn dv_lower_bound_km_s(chaser: &StateVector, target: &StateVector) -> f64 {
    let h1 = chaser.position_km.cross(chaser.velocity_km_s);
    let h2 = target.position_km.cross(target.velocity_km_s);
    let r = chaser.position_km.length().max(target.position_km.length());
    (h2 - h1).length() / r
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use kessler_orbits::ParkingOrbit;

    #[test]
    fn it_is_the_plane_change_between_equal_circles() {
        for alpha_deg in [0.0_f64, 0.5, 3.0, 20.0, 90.0] {
            let a = ParkingOrbit::new(780.0, 86.4, 100.0, 0.0).unwrap();
            let b = ParkingOrbit::new(780.0, 86.4 + alpha_deg, 100.0, 0.0).unwrap();
            // Both at the ascending node, u = 0: the planes are alpha apart there.
            let (sa, sb) = (a.state_at(0.0), b.state_at(0.0));
            let v = sa.velocity_km_s.length();
            let want = 2.0 * v * (alpha_deg.to_radians() / 2.0).sin();
            let got = dv_lower_bound_km_s(&sa, &sb);
            assert!((got - want).abs() < 1e-12, "{alpha_deg}°: {got} vs {want}");
        }
        // Same orbit, another phase: nothing to bound.
        let a = ParkingOrbit::new(780.0, 86.4, 100.0, 0.0).unwrap();
        let far = dv_lower_bound_km_s(&a.state_at(0.0), &a.state_at(1_000.0));
        assert!(far < 1e-12, "{far}");
        // Symmetric in the two orbits' sizes: |h2 − h1| over the larger radius.
        let low = ParkingOrbit::new(500.0, 0.0, 0.0, 0.0)
            .unwrap()
            .state_at(0.0);
        let high = StateVector::new(
            -DVec3::X * (6_378.137 + 900.0),
            -DVec3::Y * (398_600.441_8 / (6_378.137 + 900.0_f64)).sqrt(),
        );
        let b = dv_lower_bound_km_s(&low, &high);
        let h = |s: &StateVector| s.position_km.cross(s.velocity_km_s).length();
        assert!((b - (h(&high) - h(&low)) / high.position_km.length()).abs() < 1e-12);
    }
}
