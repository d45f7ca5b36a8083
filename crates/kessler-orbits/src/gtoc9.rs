//! GTOC9's debris ("The Kessler Run", ESA ACT 2017): id, epoch [MJD2000], a [m], e, i, Ω, ω,
//! M [rad] per object. Two spellings are read: the official `debris.csv` (one header line,
//! comma- or whitespace-separated) and the header-less copy in testdata/gtoc9 (from the
//! MTS-DP repository; its SOURCES.md). Each debris moves as a [`SecularJ2Orbit`].

use std::path::Path;

use crate::j2::SecularJ2Orbit;

/// One debris of the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gtoc9Debris {
    pub id: u32,
    pub orbit: SecularJ2Orbit,
}

/// Why a debris file could not be read: the file, the line (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Gtoc9Error {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}, line {line}: {message}")]
    Line {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: no debris")]
    Empty { path: String },
}

const FIELDS: [&str; 8] = [
    "id",
    "epoch_mjd2000",
    "a_m",
    "e",
    "i_rad",
    "raan_rad",
    "argp_rad",
    "m_rad",
];

/// The 123 debris of GTOC9, built in (testdata/gtoc9/debris_data.txt, its SOURCES.md).
pub const BUILTIN_DEBRIS_TEXT: &str = include_str!("../../../testdata/gtoc9/debris_data.txt");

/// The built-in debris, parsed.
pub fn builtin_debris() -> Result<Vec<Gtoc9Debris>, Gtoc9Error> {
    parse_debris(BUILTIN_DEBRIS_TEXT, "the built-in GTOC9 debris")
}

/// The most a debris file may hold.
const MAX_DEBRIS_FILE_BYTES: u64 = 16 << 20;

/// Reads a debris file.
pub fn load_debris(path: &Path) -> Result<Vec<Gtoc9Debris>, Gtoc9Error> {
    let shown = path.display().to_string();
    // GTOC9's file is 30 kB; a byte-order mark is dropped.
    let text = kessler_io::read_text_bounded(path, MAX_DEBRIS_FILE_BYTES).map_err(|e| {
        Gtoc9Error::Read {
            path: shown.clone(),
            message: e.reason(),
        }
    })?;
    parse_debris(&text, &shown)
}

/// The semi-major axis of a debris line's values `v` (in [`FIELDS`] order), km, once its
/// orbit is checked to be an Earth orbit clear of the Earth; else what is wrong.
fn checked_a_km(v: &[f64; 8]) -> Result<f64, String> {
    let a_km = v[2] / 1000.0;
    if !(6_378.137..1e6).contains(&a_km) {
        return Err(format!(
            "a_m = {} is not an Earth orbit's semi-major axis",
            v[2]
        ));
    }
    if !(0.0..1.0).contains(&v[3]) {
        return Err(format!(
            "e = {} is not an ellipse's eccentricity (0 ≤ e < 1)",
            v[3]
        ));
    }
    if !(0.0..=std::f64::consts::PI).contains(&v[4]) {
        return Err(format!("i_rad = {} is outside [0, π]", v[4]));
    }
    if a_km * (1.0 - v[3]) < 6_378.137 {
        return Err(format!(
            "the perigee ({:.1} km) is inside the Earth",
            a_km * (1.0 - v[3])
        ));
    }
    Ok(a_km)
}

/// Parses the text of a debris file; `source` names it in errors.
pub fn parse_debris(text: &str, source: &str) -> Result<Vec<Gtoc9Debris>, Gtoc9Error> {
    let mut out: Vec<Gtoc9Debris> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let fail = |message: String| Gtoc9Error::Line {
            path: source.to_string(),
            line,
            message,
        };
        let fields: Vec<&str> = raw
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        if fields.is_empty() {
            continue;
        }
        // A header: the first line, and no number in it. (A first line that only starts with
        // something else, a stray word, is a debris line with an error, not a header.)
        if out.is_empty() && k == 0 && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            continue;
        }
        if fields.len() != FIELDS.len() {
            return Err(fail(format!(
                "{} fields, expected {} ({})",
                fields.len(),
                FIELDS.len(),
                FIELDS.join(", ")
            )));
        }
        let mut v = [0.0; 8];
        for (j, f) in fields.iter().enumerate() {
            v[j] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| fail(format!("{} = {f:?} is not a finite number", FIELDS[j])))?;
        }
        if v[0] < 0.0 || v[0].fract() != 0.0 || v[0] > f64::from(u32::MAX) {
            return Err(fail(format!("id = {} is not a whole number ≥ 0", v[0])));
        }
        let id = v[0] as u32;
        if out.iter().any(|d| d.id == id) {
            return Err(fail(format!("debris {id} appears twice")));
        }
        let a_km = checked_a_km(&v).map_err(fail)?;
        out.push(Gtoc9Debris {
            id,
            orbit: SecularJ2Orbit {
                epoch_day: v[1],
                a_km,
                e: v[3],
                i_rad: v[4],
                raan_rad: v[5],
                argp_rad: v[6],
                mean_anomaly_rad: v[7],
            },
        });
    }
    if out.is_empty() {
        return Err(Gtoc9Error::Empty {
            path: source.to_string(),
        });
    }
    Ok(out)
}
