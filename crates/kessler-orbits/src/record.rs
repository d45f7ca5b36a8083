//! One catalog record, whatever its format: the object it loads into, what can be wrong with
//! it, and the checks every record passes before it is propagated. Below [`crate::catalog`]
//! and [`crate::omm`] so that each format's parser and the loader share them without
//! depending on each other.

use std::fmt;

use serde::Serialize;

use crate::NoradId;
use crate::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2, SECONDS_PER_DAY};
use crate::ephemeris::Ephemeris;

/// One object of a catalog, ready to propagate.
#[derive(Debug, Clone)]
pub struct CatalogObject {
    pub norad: NoradId,
    pub name: Option<String>,
    pub elements: sgp4::Elements,
    pub ephemeris: Ephemeris,
    /// The two TLE lines when the object came from a TLE file.
    pub tle_lines: Option<[String; 2]>,
    /// 1-based line where the record starts in its file.
    pub line: usize,
}

impl CatalogObject {
    /// Name if the record has one, else `NORAD n`.
    pub fn label(&self) -> String {
        match &self.name {
            Some(n) if !n.is_empty() => format!("{n} ({})", self.norad),
            _ => format!("NORAD {}", self.norad),
        }
    }
}

/// A record that could not be loaded: where it is, which object, what is wrong.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordError {
    pub source: String,
    pub line: usize,
    pub object: Option<String>,
    pub problem: RecordProblem,
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: ", self.source, self.line)?;
        if let Some(o) = &self.object {
            write!(f, "{o}: ")?;
        }
        write!(f, "{}", self.problem)
    }
}

impl std::error::Error for RecordError {}

/// A skipped record (see [`LoadOptions::skip_bad`](crate::catalog::LoadOptions::skip_bad)).
pub type SkippedRecord = RecordError;

/// What is wrong with one record.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RecordProblem {
    #[error("TLE line {which} has {len} characters, expected 69 (truncated or padded line?)")]
    LineLength { which: u8, len: usize },
    #[error("TLE line {which} contains non-ASCII characters")]
    NonAscii { which: u8 },
    #[error("TLE line {which} checksum mismatch: computed {computed}, the line says {found}")]
    Checksum {
        which: u8,
        computed: u8,
        found: char,
    },
    #[error("TLE line {which} has an invalid catalog number {field:?}")]
    BadCatalogNumber { which: u8, field: String },
    #[error("catalog numbers of line 1 ({line1}) and line 2 ({line2}) differ")]
    CatalogNumberMismatch { line1: NoradId, line2: NoradId },
    #[error("TLE line 1 is not followed by its line 2 (file truncated?)")]
    MissingLine2,
    #[error("name line {name:?} is not followed by TLE lines 1 and 2 (file truncated?)")]
    MissingTleLines { name: String },
    #[error("TLE line 2 without a preceding line 1")]
    OrphanLine2,
    #[error("TLE line {which}: {detail}")]
    Field { which: u8, detail: String },
    #[error("{0}")]
    Elements(String),
    #[error("OMM field {field}: {message}")]
    Omm { field: String, message: String },
    #[error("catalog number {norad} appears again (first at line {first_line})")]
    Duplicate { norad: NoradId, first_line: usize },
}

/// A catalog that could not be loaded at all.
#[derive(Debug, thiserror::Error)]
pub enum CatalogError {
    #[error("{source_name}: cannot read: {error}")]
    Io {
        source_name: String,
        error: std::io::Error,
    },
    #[error("{source_name}: empty catalog: no element sets found")]
    Empty { source_name: String },
    #[error("{source_name}: not a text catalog: {detail}")]
    NotText { source_name: String, detail: String },
    #[error("{source_name}:{line}:{column}: invalid JSON: {message}")]
    Json {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{source_name}:{line}: invalid CSV: {message}")]
    Csv {
        source_name: String,
        line: usize,
        message: String,
    },
    #[error("{0}")]
    Record(Box<RecordError>),
    #[error("{source_name}: no valid record ({count} bad); the first: {first}")]
    NoValidRecord {
        source_name: String,
        count: usize,
        first: Box<RecordError>,
    },
}

/// Mean altitude a − R⊕ from the element set's (Kozai) mean motion, km.
pub fn mean_altitude_km(el: &sgp4::Elements) -> f64 {
    let n_rad_s = el.mean_motion * std::f64::consts::TAU / SECONDS_PER_DAY;
    (MU_EARTH_KM3_S2 / (n_rad_s * n_rad_s)).cbrt() - EARTH_RADIUS_KM
}

/// A number for a message: plain when short, in scientific notation when huge or tiny (an
/// absurd input is reported as `1e300`, not as a 301-digit number).
pub(crate) fn short_number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-4..1e9).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Earliest element epoch accepted: the first satellite's launch (Sputnik 1, 1957-10-04).
pub const MIN_EPOCH_YEAR: i32 = 1957;
/// Latest element epoch accepted.
pub const MAX_EPOCH_YEAR: i32 = 2100;

/// The ranges SGP4's elements must be in, field by field.
fn check_elements(el: &sgp4::Elements) -> Result<(), RecordProblem> {
    let bad = |field: &str, x: f64, range: &str| {
        Err(RecordProblem::Elements(format!(
            "{field} {} outside {range}",
            short_number(x)
        )))
    };
    if !(0.0..=180.0).contains(&el.inclination) {
        return bad("inclination", el.inclination, "[0, 180]°");
    }
    for (field, x) in [
        ("right ascension of the ascending node", el.right_ascension),
        ("argument of perigee", el.argument_of_perigee),
        ("mean anomaly", el.mean_anomaly),
    ] {
        if !(0.0..=360.0).contains(&x) {
            return bad(field, x, "[0, 360]°");
        }
    }
    if !(0.0..1.0).contains(&el.eccentricity) {
        return bad("eccentricity", el.eccentricity, "[0, 1)");
    }
    if !(el.mean_motion.is_finite() && el.mean_motion > 0.0) {
        return bad("mean motion", el.mean_motion, "(0, ∞) rev/day");
    }
    // Kepler's third law. Real element sets with the perigee below the surface exist (the
    // public catalogue has one; SGP4 propagates it), but an orbit whose apogee is inside the
    // Earth is no orbit at all.
    let a_km = mean_altitude_km(el) + crate::constants::EARTH_RADIUS_KM;
    let apogee_km = a_km * (1.0 + el.eccentricity) - crate::constants::EARTH_RADIUS_KM;
    if apogee_km < 0.0 {
        return Err(RecordProblem::Elements(format!(
            "mean motion {} rev/day and eccentricity {} put the whole orbit inside the Earth (apogee {} km below the surface)",
            short_number(el.mean_motion),
            el.eccentricity,
            short_number(-apogee_km)
        )));
    }
    if a_km > crate::MAX_STATE_RADIUS_KM {
        return Err(RecordProblem::Elements(format!(
            "mean motion {} rev/day puts the semi-major axis at {} km, beyond any Earth orbit",
            short_number(el.mean_motion),
            short_number(a_km)
        )));
    }
    if !el.drag_term.is_finite() {
        return bad("B* drag term", el.drag_term, "finite numbers");
    }
    let year = chrono::Datelike::year(&el.datetime);
    if !(MIN_EPOCH_YEAR..=MAX_EPOCH_YEAR).contains(&year) {
        return Err(RecordProblem::Elements(format!(
            "epoch {} outside the years {MIN_EPOCH_YEAR}–{MAX_EPOCH_YEAR}",
            el.datetime
        )));
    }
    Ok(())
}

/// Validates elements and builds the propagator.
pub(crate) fn finish_object(
    elements: sgp4::Elements,
    tle_lines: Option<[String; 2]>,
    line: usize,
) -> Result<CatalogObject, RecordProblem> {
    let norad = NoradId::try_from(elements.norad_id).map_err(|_| {
        RecordProblem::Elements(format!("catalog number {} too large", elements.norad_id))
    })?;
    check_elements(&elements)?;
    let ephemeris =
        Ephemeris::from_elements(&elements).map_err(|e| RecordProblem::Elements(e.to_string()))?;
    Ok(CatalogObject {
        norad,
        name: elements.object_name.clone().filter(|n| !n.is_empty()),
        elements,
        ephemeris,
        tle_lines,
        line,
    })
}
