//! The orbital planes of a problem's orbits at t0 (RAAN against inclination), for the plan
//! pictures.

use kessler_orbits::KeplerElements;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_transfers::{LegOracle, Origin};

use crate::plot::Drawn;

/// (RAAN °, inclination °) of an orbit.
pub(crate) type Plane = (f64, f64);

/// (RAAN °, inclination °) at t0 of an origin of `oracle`.
pub(crate) fn plane_of(oracle: &LegOracle, o: Origin) -> Result<Plane, String> {
    let s = oracle.direct_track(o).drawn()?.state_at(0.0).drawn()?;
    let el = KeplerElements::from_state(&s, MU_EARTH_KM3_S2).drawn()?;
    Ok((el.raan_rad.to_degrees(), el.inclination_rad.to_degrees()))
}

/// The planes of the parking orbit and of every object of `oracle` at t0.
pub(crate) fn planes_of(oracle: &LegOracle) -> Result<(Option<Plane>, Vec<Plane>), String> {
    let plane = |o: Origin| plane_of(oracle, o);
    let parking = plane(Origin::Parking).ok();
    let objects = (0..oracle.len())
        .map(|i| plane(Origin::Object(i)))
        .collect::<Result<Vec<_>, String>>()?;
    Ok((parking, objects))
}
