//! From a breakup event to a TLE catalog: fragments (NASA SBM), their mean elements just after
//! the breakup, long-term propagation to the chosen epoch, and TLE records.

use std::f64::consts::TAU;

use chrono::{DateTime, Utc};
use glam::DVec3;
use kessler_orbits::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2};
use kessler_orbits::elements::{KeplerElements, true_from_mean_anomaly};
use kessler_orbits::time::seconds_between;
use kessler_orbits::tle_writer::{TleElements, TleWriteError, format_tle_record};
use kessler_orbits::{Catalog, LoadOptions, NoradId, StateVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::breakup::{
    AreaToMassLaw, BreakupType, SizeDistribution, area_m2, characteristic_length_of_mass_m,
    collision_fragment_count, collision_reference_mass_kg, explosion_fragment_count,
    isotropic_unit_vector, sample_delta_v_m_s,
};
use crate::events::{BreakupEvent, BreakupKind, EventError, ParentBody, ParentOrbit};
use crate::propagate::{
    ExponentialAtmosphere, MeanOrbit, PropagateError, PropagationOutcome,
    REENTRY_PERIGEE_ALTITUDE_KM, j2_secular_rates, propagate_mean_orbit,
};

/// Drag coefficient of a tumbling fragment in free-molecular flow: 2.2, the customary value
/// (e.g. Vallado ch. 8; Montenbruck & Gill, *Satellite Orbits*, §3.5).
pub const DEFAULT_DRAG_COEFFICIENT: f64 = 2.2;

/// SGP4's reference density for B*, kg/(m²·Earth radius): B* = ρ₀·B/2 with B = C_D·A/m
/// (Hoots & Roehrich, Spacetrack Report No. 3, 1980). It is the density at q₀ = 120 km,
/// 2.461e-8 kg/m³, times one Earth radius.
pub const BSTAR_REFERENCE_DENSITY: f64 = 0.156_966_15;

/// SGP4's own density profile, kg/m³: ρ₀((q₀ − s)/(h − s))⁴ with ρ₀ = 2.461e-8 kg/m³,
/// q₀ = 120 km and s = 78 km, lowered to h_p − 78 km for perigees below 156 km and to 20 km
/// below 98 km (Hoots & Roehrich 1980).
pub fn sgp4_density_kg_m3(altitude_km: f64, perigee_altitude_km: f64) -> f64 {
    let s = if perigee_altitude_km >= 156.0 {
        78.0
    } else if perigee_altitude_km >= 98.0 {
        perigee_altitude_km - 78.0
    } else {
        20.0
    };
    2.461e-8 * ((120.0 - s) / (altitude_km - s).max(1.0)).powi(4)
}

/// B* (1/Earth radii) of a fragment with ballistic coefficient `b_m2_kg` = C_D·A/m.
///
/// The textbook value ρ₀B/2 assumes SGP4's density profile, which at 800 km is about 20 times
/// denser than the exponential atmosphere of the decay model (that is why fitted B* values of
/// real debris are much smaller than ρ₀B/2). The B* written is therefore scaled by
/// ρ_model(h_p)/ρ_SGP4(h_p) at the perigee altitude h_p, so that SGP4 decays the synthetic TLE
/// at the rate kessler's own model does. The result falls in the range of real debris B*.
pub fn bstar_per_earth_radius(
    b_m2_kg: f64,
    perigee_altitude_km: f64,
    atmosphere: &ExponentialAtmosphere,
) -> f64 {
    let ratio = atmosphere.density_kg_m3(perigee_altitude_km)
        / sgp4_density_kg_m3(perigee_altitude_km, perigee_altitude_km);
    BSTAR_REFERENCE_DENSITY * b_m2_kg / 2.0 * ratio
}

/// First catalog number of synthetic fragments. Real catalog numbers are below 70000 (2026),
/// so 90000 and up never clash with a real object; past 99999 the writer switches to alpha-5.
pub const DEFAULT_FIRST_NORAD: NoradId = 90_000;

/// Most fragments one run may generate (a 1 mm threshold would ask for millions).
pub const MAX_FRAGMENTS: usize = 2_000_000;

/// Which parents' fragments go into the catalog.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum ParentSelection {
    #[default]
    All,
    /// Parents by [`ParentBody::key`].
    Keys(Vec<String>),
}

/// Settings of one synthetic catalog.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    /// Epoch of the written element sets (must not precede the breakup).
    pub epoch: DateTime<Utc>,
    /// Seeds every random draw (ChaCha8, one stream per parent).
    pub seed: u64,
    /// Smallest characteristic length generated, m.
    pub min_characteristic_length_m: f64,
    pub parents: ParentSelection,
    pub drag_coefficient: f64,
    pub first_norad: NoradId,
    pub atmosphere: ExponentialAtmosphere,
}

impl SynthOptions {
    /// Defaults: seed 1, fragments ≥ 10 cm (the size the public catalog tracks in LEO), all
    /// parents, C_D 2.2, numbers from 90000, the table atmosphere.
    pub fn new(epoch: DateTime<Utc>) -> Self {
        Self {
            epoch,
            seed: 1,
            min_characteristic_length_m: 0.1,
            parents: ParentSelection::All,
            drag_coefficient: DEFAULT_DRAG_COEFFICIENT,
            first_norad: DEFAULT_FIRST_NORAD,
            atmosphere: ExponentialAtmosphere::default(),
        }
    }
}

/// Why a synthetic catalog could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthError {
    #[error(transparent)]
    Event(#[from] EventError),
    #[error("parent {parent}: {problem}")]
    ParentOrbit { parent: String, problem: String },
    #[error("epoch {epoch} is before the breakup at {breakup}")]
    EpochBeforeBreakup {
        epoch: DateTime<Utc>,
        breakup: DateTime<Utc>,
    },
    #[error("{field} = {value} is not allowed: {reason}")]
    BadOption {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("no parent has the key {key:?}; this event has: {available}")]
    UnknownParent { key: String, available: String },
    #[error("{count} fragments is more than the limit {MAX_FRAGMENTS}: raise the minimum size")]
    TooManyFragments { count: usize },
    #[error("catalog numbers from {first} for {count} fragments pass the alpha-5 limit 339999")]
    CatalogNumbers { first: NoradId, count: usize },
    #[error("cannot write fragment {norad}: {source}")]
    Tle {
        norad: NoradId,
        source: TleWriteError,
    },
    #[error(transparent)]
    Propagate(#[from] PropagateError),
}

/// One fragment at the instant of the breakup.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fragment {
    pub parent_index: usize,
    /// Position in its parent's list (stable for a seed, whatever the target epoch).
    pub index_in_parent: usize,
    pub characteristic_length_m: f64,
    pub area_m2: f64,
    pub mass_kg: f64,
    pub area_to_mass_m2_kg: f64,
    /// Ejection velocity relative to the parent, km/s.
    pub delta_v_km_s: DVec3,
}

/// A fragment that is still in orbit at the epoch, with its TLE.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticObject {
    pub fragment: Fragment,
    pub orbit: MeanOrbit,
    pub tle: TleElements,
    /// Name line, line 1, line 2, each ending in `\n`.
    pub record: String,
}

/// What became of one parent's fragments.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ParentTally {
    pub key: String,
    pub name: String,
    /// Fragments drawn from the size law.
    pub generated: usize,
    /// Heaviest fragments removed so that the fragments' mass does not exceed the parent's.
    pub removed_for_mass: usize,
    /// Given a hyperbolic orbit by the ejection velocity.
    pub escaped: usize,
    /// Perigee below the re-entry altitude at the breakup or before the epoch.
    pub reentered: usize,
    pub in_orbit: usize,
    /// Whether this parent's fragments are in the catalog.
    pub selected: bool,
}

/// A synthetic catalog.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticCloud {
    pub event_id: String,
    pub breakup_epoch: DateTime<Utc>,
    pub epoch: DateTime<Utc>,
    pub seed: u64,
    pub min_characteristic_length_m: f64,
    pub parents: Vec<ParentTally>,
    pub objects: Vec<SyntheticObject>,
}

impl SyntheticCloud {
    /// The catalog as 3-line TLE text.
    pub fn to_tle_text(&self) -> String {
        let mut out = String::with_capacity(self.objects.len() * 165);
        for o in &self.objects {
            out.push_str(&o.record);
        }
        out
    }

    /// One line saying what this is, for messages.
    pub fn description(&self) -> String {
        let selected: Vec<&str> = self
            .parents
            .iter()
            .filter(|p| p.selected)
            .map(|p| p.name.as_str())
            .collect();
        format!(
            "synthetic {} fragments >= {} cm of {} (NASA Standard Breakup Model, seed {}), \
             propagated from {} to {}: {} objects in orbit",
            self.event_id,
            self.min_characteristic_length_m * 100.0,
            selected.join(" + "),
            self.seed,
            self.breakup_epoch.format("%Y-%m-%dT%H:%M:%SZ"),
            self.epoch.format("%Y-%m-%dT%H:%M:%SZ"),
            self.objects.len()
        )
    }
}

/// Equinoctial-like elements that stay defined for near-circular orbits: the correction from
/// osculating to mean elements is applied in these.
#[derive(Debug, Clone, Copy)]
struct Nonsingular {
    a_km: f64,
    inc_rad: f64,
    raan_rad: f64,
    ex: f64,
    ey: f64,
    /// Mean argument of latitude ω + M.
    lambda_rad: f64,
}

fn wrap_pi(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
}

impl Nonsingular {
    fn of_mean(o: &MeanOrbit) -> Self {
        Self {
            a_km: o.semi_major_axis_km,
            inc_rad: o.inclination_rad,
            raan_rad: o.raan_rad,
            ex: o.eccentricity * o.arg_perigee_rad.cos(),
            ey: o.eccentricity * o.arg_perigee_rad.sin(),
            lambda_rad: o.arg_perigee_rad + o.mean_anomaly_rad,
        }
    }

    fn of_kepler(k: &KeplerElements) -> Self {
        Self {
            a_km: k.semi_major_axis_km,
            inc_rad: k.inclination_rad,
            raan_rad: k.raan_rad,
            ex: k.eccentricity * k.arg_periapsis_rad.cos(),
            ey: k.eccentricity * k.arg_periapsis_rad.sin(),
            lambda_rad: k.arg_periapsis_rad + k.mean_anomaly_rad,
        }
    }

    /// `self + (mean − osc)` element by element (angles wrapped).
    fn corrected(&self, offset: &Offset) -> Self {
        Self {
            a_km: self.a_km + offset.a_km,
            inc_rad: (self.inc_rad + offset.inc_rad).clamp(0.0, std::f64::consts::PI),
            raan_rad: self.raan_rad + offset.raan_rad,
            ex: self.ex + offset.ex,
            ey: self.ey + offset.ey,
            lambda_rad: self.lambda_rad + offset.lambda_rad,
        }
    }

    fn to_mean(self) -> MeanOrbit {
        let e = self.ex.hypot(self.ey);
        let argp = if e > 0.0 { self.ey.atan2(self.ex) } else { 0.0 };
        MeanOrbit {
            semi_major_axis_km: self.a_km,
            eccentricity: e,
            inclination_rad: self.inc_rad,
            raan_rad: self.raan_rad.rem_euclid(TAU),
            arg_perigee_rad: argp.rem_euclid(TAU),
            mean_anomaly_rad: (self.lambda_rad - argp).rem_euclid(TAU),
        }
    }
}

/// Mean minus osculating elements of a parent at the breakup.
#[derive(Debug, Clone, Copy, Default)]
struct Offset {
    a_km: f64,
    inc_rad: f64,
    raan_rad: f64,
    ex: f64,
    ey: f64,
    lambda_rad: f64,
}

/// A parent at the breakup: its osculating state and the mean − osculating offset that turns a
/// fragment's osculating elements (parent state + Δv) into mean elements. Using the parent's
/// offset for its fragments removes the J2 short-period terms to first order (they depend on
/// position, which fragments share at t = 0), and keeps the written TLEs consistent with the
/// parent's own mean elements.
struct ParentAtBreakup {
    state: StateVector,
    offset: Offset,
}

fn advance_j2(o: &MeanOrbit, dt_s: f64) -> MeanOrbit {
    let r = j2_secular_rates(o);
    MeanOrbit {
        raan_rad: (o.raan_rad + r.raan_rad_s * dt_s).rem_euclid(TAU),
        arg_perigee_rad: (o.arg_perigee_rad + r.arg_perigee_rad_s * dt_s).rem_euclid(TAU),
        mean_anomaly_rad: (o.mean_anomaly_rad + r.mean_anomaly_rad_s * dt_s).rem_euclid(TAU),
        ..*o
    }
}

fn parent_at_breakup(
    parent: &ParentBody,
    breakup: &DateTime<Utc>,
) -> Result<ParentAtBreakup, SynthError> {
    let fail = |problem: String| SynthError::ParentOrbit {
        parent: parent.name.clone(),
        problem,
    };
    match &parent.orbit {
        ParentOrbit::Tle { line1, line2 } => {
            let text = format!("{}\n{}\n", line1.trim_end(), line2.trim_end());
            let catalog = Catalog::from_text(&text, &parent.name, LoadOptions::default())
                .map_err(|e| fail(e.to_string()))?;
            let object = &catalog.objects[0];
            let el = &object.elements;
            let state = object
                .ephemeris
                .state_at(breakup)
                .map_err(|e| fail(e.to_string()))?;
            let mean_at_tle = MeanOrbit {
                semi_major_axis_km: MeanOrbit::semi_major_axis_of_mean_motion_km(el.mean_motion),
                eccentricity: el.eccentricity,
                inclination_rad: el.inclination.to_radians(),
                raan_rad: el.right_ascension.to_radians(),
                arg_perigee_rad: el.argument_of_perigee.to_radians(),
                mean_anomaly_rad: el.mean_anomaly.to_radians(),
            };
            let dt = seconds_between(&object.ephemeris.epoch(), breakup);
            let mean = Nonsingular::of_mean(&advance_j2(&mean_at_tle, dt));
            let osc = KeplerElements::from_state(&state, MU_EARTH_KM3_S2)
                .map_err(|e| fail(e.to_string()))?;
            let osc = Nonsingular::of_kepler(&osc);
            Ok(ParentAtBreakup {
                state,
                offset: Offset {
                    a_km: mean.a_km - osc.a_km,
                    inc_rad: mean.inc_rad - osc.inc_rad,
                    raan_rad: wrap_pi(mean.raan_rad - osc.raan_rad),
                    ex: mean.ex - osc.ex,
                    ey: mean.ey - osc.ey,
                    lambda_rad: wrap_pi(mean.lambda_rad - osc.lambda_rad),
                },
            })
        }
        ParentOrbit::Mean(m) => {
            // Mean elements given directly: taken as osculating at the breakup (offset 0).
            let at_epoch = MeanOrbit {
                semi_major_axis_km: m.semi_major_axis_km,
                eccentricity: m.eccentricity,
                inclination_rad: m.inclination_deg.to_radians(),
                raan_rad: m.raan_deg.to_radians(),
                arg_perigee_rad: m.arg_perigee_deg.to_radians(),
                mean_anomaly_rad: m.mean_anomaly_deg.to_radians(),
            };
            let o = advance_j2(&at_epoch, seconds_between(&m.epoch, breakup));
            let k = KeplerElements {
                semi_major_axis_km: o.semi_major_axis_km,
                eccentricity: o.eccentricity,
                inclination_rad: o.inclination_rad,
                raan_rad: o.raan_rad,
                arg_periapsis_rad: o.arg_perigee_rad,
                true_anomaly_rad: true_from_mean_anomaly(o.mean_anomaly_rad, o.eccentricity),
                mean_anomaly_rad: o.mean_anomaly_rad,
            };
            Ok(ParentAtBreakup {
                state: k.to_state(MU_EARTH_KM3_S2),
                offset: Offset::default(),
            })
        }
    }
}

fn breakup_type(kind: &BreakupKind) -> BreakupType {
    match kind {
        BreakupKind::Collision { .. } => BreakupType::Collision,
        BreakupKind::Explosion { .. } => BreakupType::Explosion,
    }
}

/// Expected number of fragments ≥ `lc_min_m` of each parent: for a collision the SBM count
/// N = 0.1 M^0.75 Lc^−1.71 shared between the parents in proportion to their masses (the SBM
/// gives only the total; a mass split is our assumption), for an explosion 6 S Lc^−1.6.
pub fn expected_fragment_counts(event: &BreakupEvent, lc_min_m: f64) -> Vec<f64> {
    match event.kind {
        BreakupKind::Collision {
            impact_velocity_km_s,
        } => {
            let masses: Vec<f64> = event.parents.iter().map(|p| p.mass_kg).collect();
            let total: f64 = masses.iter().sum();
            let m_ref = collision_reference_mass_kg(masses[0], masses[1], impact_velocity_km_s);
            let n = collision_fragment_count(m_ref, lc_min_m);
            masses.iter().map(|m| n * m / total).collect()
        }
        BreakupKind::Explosion { scale } => vec![explosion_fragment_count(scale, lc_min_m)],
    }
}

/// Draws the fragments of parent `parent_index` (size, A/m, mass, Δv), in a random stream of
/// its own so that a parent's fragments do not depend on which other parents are selected.
///
/// Mass budget: if the drawn fragments weigh more than the parent, the heaviest are removed
/// until they do not (the SBM conserves mass only on average; enforcing it is our choice, in
/// the spirit of K11). Collision ejection speeds are capped at the impact speed (a physical bound the
/// log-normal tail would otherwise pass for the smallest fragments).
pub fn generate_fragments(
    event: &BreakupEvent,
    parent_index: usize,
    seed: u64,
    lc_min_m: f64,
) -> Result<(Vec<Fragment>, usize), SynthError> {
    let parent = &event.parents[parent_index];
    let kind = breakup_type(&event.kind);
    let lc_max_m = characteristic_length_of_mass_m(parent.mass_kg);
    if !(lc_min_m.is_finite() && lc_min_m > 0.0 && lc_min_m < lc_max_m) {
        return Err(SynthError::BadOption {
            field: "min_characteristic_length_m",
            value: lc_min_m,
            reason: "must be positive and below the parent's own size",
        });
    }
    let expected = expected_fragment_counts(event, lc_min_m)[parent_index];
    if expected.is_nan() || expected >= MAX_FRAGMENTS as f64 {
        return Err(SynthError::TooManyFragments {
            count: expected.min(usize::MAX as f64) as usize,
        });
    }
    let count = expected.round() as usize;
    let sizes = SizeDistribution::for_breakup(kind, lc_min_m, lc_max_m);
    let v_cap_m_s = match event.kind {
        BreakupKind::Collision {
            impact_velocity_km_s,
        } => impact_velocity_km_s * 1e3,
        BreakupKind::Explosion { .. } => f64::INFINITY,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(parent_index as u64);
    let mut fragments: Vec<Fragment> = (0..count)
        .map(|i| {
            let lc = sizes.sample(&mut rng);
            let chi = AreaToMassLaw::new(parent.class, lc).sample_log10(&mut rng);
            let am = 10f64.powf(chi);
            let area = area_m2(lc);
            let dv_m_s = sample_delta_v_m_s(&mut rng, kind, chi).min(v_cap_m_s);
            let dir = isotropic_unit_vector(&mut rng);
            Fragment {
                parent_index,
                index_in_parent: i,
                characteristic_length_m: lc,
                area_m2: area,
                mass_kg: area / am,
                area_to_mass_m2_kg: am,
                delta_v_km_s: dir * (dv_m_s * 1e-3),
            }
        })
        .collect();
    let mut total: f64 = fragments.iter().map(|f| f.mass_kg).sum();
    let mut removed = 0;
    while total > parent.mass_kg {
        let Some((heaviest, _)) = fragments
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.mass_kg.total_cmp(&b.1.mass_kg))
        else {
            break;
        };
        total -= fragments.remove(heaviest).mass_kg;
        removed += 1;
    }
    Ok((fragments, removed))
}

/// Piece letters of the international designator: A–Z without I and O, then two and three
/// letters (the catalog convention). `None` past three letters.
fn piece_code(mut index: usize) -> Option<String> {
    const LETTERS: &[u8] = b"ABCDEFGHJKLMNPQRSTUVWXYZ";
    let base = LETTERS.len();
    let mut width = 1;
    let mut span = base;
    while index >= span {
        index -= span;
        width += 1;
        span *= base;
        if width > 3 {
            return None;
        }
    }
    let mut code = vec![b'A'; width];
    for slot in code.iter_mut().rev() {
        *slot = LETTERS[index % base];
        index /= base;
    }
    String::from_utf8(code).ok()
}

/// Launch part (`YYYY-NNN`) of a designator, if it has one.
fn launch_of(designator: &str) -> Option<&str> {
    let d = designator.trim();
    let b = d.as_bytes();
    if b.len() >= 8 && b[4] == b'-' && b[..4].iter().chain(&b[5..8]).all(u8::is_ascii_digit) {
        Some(&d[..8])
    } else {
        None
    }
}

/// Makes the synthetic catalog of `event` at `options.epoch`.
pub fn synthesize(
    event: &BreakupEvent,
    options: &SynthOptions,
) -> Result<SyntheticCloud, SynthError> {
    let selected = check_options(event, options)?;
    // Every parent's fragments are drawn (cheap) so catalog numbers do not depend on the
    // selection; only the selected ones are propagated.
    let mut drawn = Vec::with_capacity(event.parents.len());
    for i in 0..event.parents.len() {
        drawn.push(generate_fragments(
            event,
            i,
            options.seed,
            options.min_characteristic_length_m,
        )?);
    }
    let total: usize = drawn.iter().map(|(f, _)| f.len()).sum();
    if options.first_norad as usize + total > kessler_orbits::tle::ALPHA5_MAX as usize + 1 {
        return Err(SynthError::CatalogNumbers {
            first: options.first_norad,
            count: total,
        });
    }

    let mut tallies = Vec::with_capacity(event.parents.len());
    let mut objects = Vec::new();
    let mut next_norad = options.first_norad;
    for (pi, (fragments, removed)) in drawn.iter().enumerate() {
        let parent = &event.parents[pi];
        let mut tally = ParentTally {
            key: parent.key.clone(),
            name: parent.name.clone(),
            generated: fragments.len() + removed,
            removed_for_mass: *removed,
            escaped: 0,
            reentered: 0,
            in_orbit: 0,
            selected: selected[pi],
        };
        let first_of_parent = next_norad;
        next_norad += fragments.len() as NoradId;
        if !selected[pi] {
            tallies.push(tally);
            continue;
        }
        let at_breakup = parent_at_breakup(parent, &event.epoch)?;
        let launch = launch_of(&parent.intl_designator);
        for (k, f) in fragments.iter().enumerate() {
            let norad = first_of_parent + k as NoradId;
            match fragment_fate(event, options, parent, &at_breakup, launch, f, norad)? {
                Fate::Escaped => tally.escaped += 1,
                Fate::Reentered => tally.reentered += 1,
                Fate::InOrbit(object) => {
                    tally.in_orbit += 1;
                    objects.push(*object);
                }
            }
        }
        tallies.push(tally);
    }
    Ok(SyntheticCloud {
        event_id: event.id.clone(),
        breakup_epoch: event.epoch,
        epoch: options.epoch,
        seed: options.seed,
        min_characteristic_length_m: options.min_characteristic_length_m,
        parents: tallies,
        objects,
    })
}

/// Checks the event and the options; returns which parents are selected.
fn check_options(event: &BreakupEvent, options: &SynthOptions) -> Result<Vec<bool>, SynthError> {
    event.validate()?;
    if options.epoch < event.epoch {
        return Err(SynthError::EpochBeforeBreakup {
            epoch: options.epoch,
            breakup: event.epoch,
        });
    }
    if !(options.drag_coefficient.is_finite() && options.drag_coefficient > 0.0) {
        return Err(SynthError::BadOption {
            field: "drag_coefficient",
            value: options.drag_coefficient,
            reason: "must be positive",
        });
    }
    let scale = options.atmosphere.density_scale;
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(SynthError::BadOption {
            field: "density_scale",
            value: scale,
            reason: "must be zero or positive",
        });
    }
    Ok(match &options.parents {
        ParentSelection::All => vec![true; event.parents.len()],
        ParentSelection::Keys(keys) => {
            for k in keys {
                if !event.parents.iter().any(|p| &p.key == k) {
                    return Err(SynthError::UnknownParent {
                        key: k.clone(),
                        available: event
                            .parents
                            .iter()
                            .map(|p| p.key.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    });
                }
            }
            event
                .parents
                .iter()
                .map(|p| keys.contains(&p.key))
                .collect()
        }
    })
}

/// What became of one fragment by the epoch.
enum Fate {
    /// Left on a hyperbolic or degenerate orbit.
    Escaped,
    /// Its perigee was too low at the breakup, or drag brought it down before the epoch.
    Reentered,
    InOrbit(Box<SyntheticObject>),
}

/// Follows fragment `f` of `parent` from the breakup to the epoch; in orbit, it becomes the
/// catalog object `norad` with its TLE.
fn fragment_fate(
    event: &BreakupEvent,
    options: &SynthOptions,
    parent: &ParentBody,
    at_breakup: &ParentAtBreakup,
    launch: Option<&str>,
    f: &Fragment,
    norad: NoradId,
) -> Result<Fate, SynthError> {
    let state = StateVector::new(
        at_breakup.state.position_km,
        at_breakup.state.velocity_km_s + f.delta_v_km_s,
    );
    let Ok(osc) = KeplerElements::from_state(&state, MU_EARTH_KM3_S2) else {
        return Ok(Fate::Escaped);
    };
    if !(osc.eccentricity < 1.0 && osc.semi_major_axis_km > 0.0) {
        return Ok(Fate::Escaped);
    }
    let mean = Nonsingular::of_kepler(&osc)
        .corrected(&at_breakup.offset)
        .to_mean();
    if mean.eccentricity >= 1.0 || mean.perigee_altitude_km() < REENTRY_PERIGEE_ALTITUDE_KM {
        return Ok(Fate::Reentered);
    }
    let b_m2_kg = options.drag_coefficient * f.area_to_mass_m2_kg;
    let outcome = propagate_mean_orbit(
        &mean,
        &event.epoch,
        &options.epoch,
        b_m2_kg,
        &options.atmosphere,
    )?;
    let PropagationOutcome::InOrbit {
        orbit,
        decay,
        mean_anomaly_advance_rad,
    } = outcome
    else {
        return Ok(Fate::Reentered);
    };
    // ṅ = −(3/2)(n/a)·ȧ, written as ṅ/2 in rev/day².
    let n_rad_s = orbit.mean_motion_rad_s();
    let ndot_rad_s2 = -1.5 * n_rad_s / orbit.semi_major_axis_km * decay.semi_major_axis_km_s;
    let ndot_half_rev_day2 = ndot_rad_s2 * 86_400.0 * 86_400.0 / TAU / 2.0;
    let intl_designator = match (launch, piece_code(24 + f.index_in_parent)) {
        (Some(l), Some(p)) => format!("{l}{p}"),
        _ => String::new(),
    };
    let tle = TleElements {
        name: Some(format!("{} DEB (SYN)", parent.name)),
        norad,
        classification: 'U',
        intl_designator,
        epoch: options.epoch,
        mean_motion_dot_rev_day2: ndot_half_rev_day2,
        mean_motion_ddot_rev_day3: 0.0,
        bstar_per_earth_radius: bstar_per_earth_radius(
            b_m2_kg,
            orbit.perigee_altitude_km(),
            &options.atmosphere,
        ),
        element_set_number: 999,
        inclination_deg: orbit.inclination_rad.to_degrees(),
        raan_deg: orbit.raan_rad.to_degrees(),
        eccentricity: orbit.eccentricity,
        arg_perigee_deg: orbit.arg_perigee_rad.to_degrees(),
        mean_anomaly_deg: orbit.mean_anomaly_rad.to_degrees(),
        mean_motion_rev_day: orbit.mean_motion_rev_day(),
        revolution_number: ((mean_anomaly_advance_rad / TAU).floor().max(0.0) as u64 % 100_000)
            as u32,
    };
    let record = format_tle_record(&tle).map_err(|source| SynthError::Tle { norad, source })?;
    Ok(Fate::InOrbit(Box::new(SyntheticObject {
        fragment: *f,
        orbit,
        tle,
        record,
    })))
}

/// Mean altitude a − R⊕ of a mean orbit, km (as `kessler catalog info` computes it).
pub fn mean_altitude_km(orbit: &MeanOrbit) -> f64 {
    orbit.semi_major_axis_km - EARTH_RADIUS_KM
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::iridium_cosmos_2009;
    use kessler_orbits::time::parse_utc;

    #[test]
    fn bstar_is_in_the_range_of_real_debris() {
        let atm = ExponentialAtmosphere::default();
        // textbook value for A/m = 0.01 m²/kg, C_D 2.2
        let textbook = BSTAR_REFERENCE_DENSITY * 0.022 / 2.0;
        assert!((textbook - 1.7266e-3).abs() < 1e-6);
        // SGP4's profile equals the reference density at 120 km
        assert!((sgp4_density_kg_m3(120.0, 500.0) - 2.461e-8).abs() < 1e-20);
        // at 789 km the scaled B* of such a fragment is ~1e-4, as fitted Iridium 33 debris TLEs
        // show (2.9e-5 to 3.7e-3 in the 2021 file)
        let b = bstar_per_earth_radius(0.022, 789.0, &atm);
        assert!((3e-5..3e-4).contains(&b), "{b}");
        // and scales linearly with A/m
        assert!((bstar_per_earth_radius(0.044, 789.0, &atm) / b - 2.0).abs() < 1e-12);
    }

    #[test]
    fn piece_codes_follow_the_catalog_convention() {
        assert_eq!(piece_code(0).as_deref(), Some("A"));
        assert_eq!(piece_code(7).as_deref(), Some("H"));
        assert_eq!(piece_code(8).as_deref(), Some("J"));
        assert_eq!(piece_code(23).as_deref(), Some("Z"));
        assert_eq!(piece_code(24).as_deref(), Some("AA"));
        assert_eq!(piece_code(24 + 24 * 24 - 1).as_deref(), Some("ZZ"));
        assert_eq!(piece_code(24 + 24 * 24).as_deref(), Some("AAA"));
        assert_eq!(piece_code(24 + 576 + 13_824), None);
        assert_eq!(launch_of("1997-051C"), Some("1997-051"));
        assert_eq!(launch_of("97051C"), None);
    }

    #[test]
    fn parents_meet_at_the_collision() {
        let e = iridium_cosmos_2009();
        let a = parent_at_breakup(&e.parents[0], &e.epoch).unwrap();
        let b = parent_at_breakup(&e.parents[1], &e.epoch).unwrap();
        let miss_km = (a.state.position_km - b.state.position_km).length();
        assert!(miss_km < 10.0, "miss distance {miss_km} km");
        let rel_km_s = (a.state.velocity_km_s - b.state.velocity_km_s).length();
        assert!((rel_km_s - 11.7).abs() < 0.2, "relative speed {rel_km_s}");
        // 789 km is the height above the ellipsoid: at 72.5° N the surface is ~19 km below
        // the equatorial radius (WGS-84 flattening 1/298.257).
        let r = a.state.position_km;
        let sin_lat = r.z / r.length();
        let surface_km = EARTH_RADIUS_KM * (1.0 - sin_lat * sin_lat / 298.257);
        let alt_km = r.length() - surface_km;
        assert!((sin_lat.asin().to_degrees() - 72.5).abs() < 0.5);
        assert!((alt_km - 789.0).abs() < 5.0, "altitude {alt_km}");
        // the mean − osculating offset is of J2 short-period size
        assert!(a.offset.a_km.abs() < 20.0 && a.offset.inc_rad.to_degrees().abs() < 0.05);
    }

    #[test]
    fn fragment_counts_and_mass_budget() {
        let e = iridium_cosmos_2009();
        let n = expected_fragment_counts(&e, 0.1);
        assert!((n[0] / n[1] - 560.0 / 900.0).abs() < 1e-12);
        assert!((n[0] + n[1] - collision_fragment_count(1460.0, 0.1)).abs() < 1e-9);
        let (frags, removed) = generate_fragments(&e, 0, 1, 0.1).unwrap();
        assert_eq!(frags.len() + removed, n[0].round() as usize);
        assert!(frags.iter().map(|f| f.mass_kg).sum::<f64>() <= 560.0);
        assert!(frags.iter().all(|f| f.characteristic_length_m >= 0.1));
        assert!(
            frags
                .iter()
                .all(|f| f.delta_v_km_s.length() <= 11.7 + 1e-12)
        );
        assert!(generate_fragments(&e, 0, 1, 5.0).is_err());
        assert!(generate_fragments(&e, 0, 1, 1e-5).is_err());
    }

    #[test]
    fn selection_and_errors() {
        let e = iridium_cosmos_2009();
        let mut o = SynthOptions::new(parse_utc("2009-03-01").unwrap());
        o.parents = ParentSelection::Keys(vec!["cosmos".into()]);
        let c = synthesize(&e, &o).unwrap();
        assert!(!c.parents[0].selected && c.parents[1].selected);
        assert!(c.objects.iter().all(|x| x.fragment.parent_index == 1));
        // cosmos numbers start after all iridium fragments
        let first = c.objects.iter().map(|x| x.tle.norad).min().unwrap();
        assert!(
            first
                >= DEFAULT_FIRST_NORAD + c.parents[0].generated as u32
                    - c.parents[0].removed_for_mass as u32
        );
        o.parents = ParentSelection::Keys(vec!["fengyun".into()]);
        assert!(matches!(
            synthesize(&e, &o),
            Err(SynthError::UnknownParent { .. })
        ));
        o.parents = ParentSelection::All;
        o.epoch = parse_utc("2008-01-01").unwrap();
        assert!(matches!(
            synthesize(&e, &o),
            Err(SynthError::EpochBeforeBreakup { .. })
        ));
    }

    #[test]
    fn fresh_cloud_keeps_the_parent_plane() {
        // Three weeks after the collision drag has hardly acted: the Iridium cloud sits around
        // the parent's inclination and altitude.
        let e = iridium_cosmos_2009();
        let mut o = SynthOptions::new(parse_utc("2009-03-01").unwrap());
        o.parents = ParentSelection::Keys(vec!["iridium".into()]);
        let c = synthesize(&e, &o).unwrap();
        let t = &c.parents[0];
        assert_eq!(
            t.in_orbit + t.escaped + t.reentered + t.removed_for_mass,
            t.generated
        );
        assert!(t.in_orbit > 300, "{t:?}");
        let mut incs: Vec<f64> = c.objects.iter().map(|x| x.tle.inclination_deg).collect();
        incs.sort_by(f64::total_cmp);
        let median = incs[incs.len() / 2];
        assert!((median - 86.4).abs() < 0.1, "median inclination {median}");
        let mut alts: Vec<f64> = c
            .objects
            .iter()
            .map(|x| mean_altitude_km(&x.orbit))
            .collect();
        alts.sort_by(f64::total_cmp);
        let median = alts[alts.len() / 2];
        assert!((median - 780.0).abs() < 25.0, "median altitude {median}");
    }
}
