//! `kessler catalog …`: information about a catalog and its objects' states.

use std::path::PathBuf;

use anyhow::Result;
use chrono::{DateTime, Utc};
use clap::{Args, Subcommand};
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::summary::{CatalogSummary, Distribution};
use kessler_orbits::time::{format_utc, parse_utc};
use kessler_orbits::{Catalog, KeplerElements};
use serde::Serialize;

use crate::catalog_source::{LoadArgs, load_catalog_or_builtin};
use crate::output::{emit, emit_json};

#[derive(Subcommand, Debug)]
pub enum CatalogCommand {
    /// Object count, epochs and the distributions of inclination, altitude, eccentricity, RAAN.
    Info(InfoArgs),
    /// Every object's TEME state and osculating elements at one instant.
    States(StatesArgs),
    /// Write a synthetic debris catalog (NASA Standard Breakup Model) as a TLE file.
    Synth(crate::cmd_synth::SynthArgs),
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Catalog file (TLE, 3LE, OMM JSON or OMM CSV) [default: the built-in synthetic cloud].
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub load: LoadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct StatesArgs {
    /// Catalog file (TLE, 3LE, OMM JSON or OMM CSV) [default: the built-in synthetic cloud].
    pub file: Option<PathBuf>,
    /// UTC instant, ISO 8601 (e.g. 2021-10-02T00:00:00Z).
    #[arg(long)]
    pub at: String,
    #[command(flatten)]
    pub load: LoadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(command: &CatalogCommand) -> Result<()> {
    match command {
        CatalogCommand::Info(a) => info(a),
        CatalogCommand::States(a) => states(a),
        CatalogCommand::Synth(a) => crate::cmd_synth::run(a),
    }
}

#[derive(Serialize)]
struct SkippedJson {
    line: usize,
    object: Option<String>,
    problem: String,
}

fn skipped_json(catalog: &Catalog) -> Vec<SkippedJson> {
    catalog
        .skipped
        .iter()
        .map(|s| SkippedJson {
            line: s.line,
            object: s.object.clone(),
            problem: s.problem.to_string(),
        })
        .collect()
}

fn info(args: &InfoArgs) -> Result<()> {
    let catalog = load_catalog_or_builtin(args.file.as_deref(), args.load.options())?;
    let summary = CatalogSummary::of(&catalog);
    if args.json {
        #[derive(Serialize)]
        struct InfoJson<'a> {
            #[serde(flatten)]
            summary: &'a CatalogSummary,
            skipped_records: Vec<SkippedJson>,
        }
        let out = InfoJson {
            summary: &summary,
            skipped_records: skipped_json(&catalog),
        };
        return emit_json(&out);
    }
    emit(&info_table(&summary))
}

fn info_table(s: &CatalogSummary) -> String {
    let mut out = String::new();
    out += &format!("catalog   {} ({})\n", s.source, s.format);
    out += &format!("objects   {} ({} skipped)\n", s.objects, s.skipped);
    out += &format!(
        "epochs    min {}   median {}   max {}\n\n",
        format_utc(&s.epoch_min),
        format_utc(&s.epoch_median),
        format_utc(&s.epoch_max)
    );
    out += &format!(
        "{:<20}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n",
        "", "min", "p10", "p25", "median", "p75", "p90", "max", "mean"
    );
    let row = |name: &str, d: &Distribution, decimals: usize| {
        format!(
            "{name:<20}{:>10.d$}{:>10.d$}{:>10.d$}{:>10.d$}{:>10.d$}{:>10.d$}{:>10.d$}{:>10.d$}\n",
            d.min,
            d.p10,
            d.p25,
            d.median,
            d.p75,
            d.p90,
            d.max,
            d.mean,
            d = decimals
        )
    };
    out += &row("inclination [deg]", &s.inclination_deg, 3);
    out += &row("mean altitude [km]", &s.mean_altitude_km, 1);
    out += &row("eccentricity", &s.eccentricity, 5);
    out += &row("RAAN [deg]", &s.raan_deg, 2);
    out += "\nRAAN spread: ";
    match s.raan_spread.circular_mean_deg {
        Some(m) => out += &format!("circular mean {m:.2} deg, "),
        None => out += "circular mean undefined, ",
    }
    out += &format!(
        "mean resultant length {:.3} (1 = one plane, 0 = uniform)\n",
        s.raan_spread.mean_resultant_length
    );
    out += "objects per 30-deg RAAN sector:";
    for c in s.raan_spread.sector_counts_30deg {
        out += &format!(" {c}");
    }
    out += "\n";
    out
}

#[derive(Serialize)]
struct ElementsJson {
    semi_major_axis_km: f64,
    eccentricity: f64,
    inclination_deg: f64,
    raan_deg: f64,
    arg_periapsis_deg: f64,
    true_anomaly_deg: f64,
    mean_anomaly_deg: f64,
}

impl From<&KeplerElements> for ElementsJson {
    fn from(e: &KeplerElements) -> Self {
        Self {
            semi_major_axis_km: e.semi_major_axis_km,
            eccentricity: e.eccentricity,
            inclination_deg: e.inclination_rad.to_degrees(),
            raan_deg: e.raan_rad.to_degrees(),
            arg_periapsis_deg: e.arg_periapsis_rad.to_degrees(),
            true_anomaly_deg: e.true_anomaly_rad.to_degrees(),
            mean_anomaly_deg: e.mean_anomaly_rad.to_degrees(),
        }
    }
}

#[derive(Serialize)]
struct StateJson {
    norad: u32,
    name: Option<String>,
    position_km: Option<[f64; 3]>,
    velocity_km_s: Option<[f64; 3]>,
    elements: Option<ElementsJson>,
    error: Option<String>,
}

fn states(args: &StatesArgs) -> Result<()> {
    let at = parse_utc(&args.at)?;
    let catalog = load_catalog_or_builtin(args.file.as_deref(), args.load.options())?;
    let rows = state_rows(&catalog, &at);
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            at: String,
            frame: &'static str,
            source: &'a str,
            objects: &'a [StateJson],
            failed: usize,
            skipped_records: Vec<SkippedJson>,
        }
        let out = Out {
            at: format_utc(&at),
            frame: "TEME",
            source: &catalog.source,
            objects: &rows,
            failed,
            skipped_records: skipped_json(&catalog),
        };
        emit_json(&out)?;
    } else {
        emit(&states_table(&at, &catalog.source, &rows))?;
    }
    if failed > 0 {
        eprintln!(
            "warning: {failed} object(s) could not be propagated to {}",
            format_utc(&at)
        );
    }
    Ok(())
}

/// Every object's state and osculating elements at `at`, or why it has none.
fn state_rows(catalog: &Catalog, at: &DateTime<Utc>) -> Vec<StateJson> {
    catalog
        .objects
        .iter()
        .map(|o| {
            let state = o.ephemeris.state_at(at);
            let (state, error) = match state {
                Ok(s) => (Some(s), None),
                Err(e) => (None, Some(e.to_string())),
            };
            let elements = state.and_then(|s| KeplerElements::from_state(&s, MU_EARTH_KM3_S2).ok());
            StateJson {
                norad: o.norad,
                name: o.name.clone(),
                position_km: state.map(|s| s.position_km.to_array()),
                velocity_km_s: state.map(|s| s.velocity_km_s.to_array()),
                elements: elements.as_ref().map(ElementsJson::from),
                error,
            }
        })
        .collect()
}

/// The text form of `kessler catalog states`: a header, then one line per object.
fn states_table(at: &DateTime<Utc>, source: &str, rows: &[StateJson]) -> String {
    let mut text = format!("TEME states at {} from {}\n", format_utc(at), source);
    text += &format!(
        "{:>7} {:<24} {:>11} {:>11} {:>11} {:>9} {:>9} {:>9} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "norad",
        "name",
        "x_km",
        "y_km",
        "z_km",
        "vx_km_s",
        "vy_km_s",
        "vz_km_s",
        "a_km",
        "e",
        "i_deg",
        "raan_deg",
        "argp_deg",
        "nu_deg"
    );
    text.push('\n');
    for r in rows {
        text += &state_line(r);
    }
    text
}

/// One object's line of the states table (its error when it has no state).
fn state_line(r: &StateJson) -> String {
    let name: String = r
        .name
        .clone()
        .unwrap_or_default()
        .chars()
        .take(24)
        .collect();
    match (&r.position_km, &r.velocity_km_s, &r.elements) {
        (Some(p), Some(v), Some(e)) => format!(
            "{:>7} {:<24} {:>11.3} {:>11.3} {:>11.3} {:>9.5} {:>9.5} {:>9.5} {:>10.3} {:>8.6} {:>8.4} {:>8.3} {:>8.3} {:>8.3}\n",
            r.norad,
            name,
            p[0],
            p[1],
            p[2],
            v[0],
            v[1],
            v[2],
            e.semi_major_axis_km,
            e.eccentricity,
            e.inclination_deg,
            e.raan_deg,
            e.arg_periapsis_deg,
            e.true_anomaly_deg
        ),
        _ => format!(
            "{:>7} {:<24} error: {}\n",
            r.norad,
            name,
            r.error.as_deref().unwrap_or("elements undefined")
        ),
    }
}
