//! `kessler leg` (one leg) and `kessler porkchop` (Δv over departure × time of flight).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, anyhow, bail};
use clap::Args;
use kessler_orbits::time::{format_utc, parse_utc};
use kessler_orbits::{Catalog, CatalogObject, NoradId, ParkingOrbit};
use kessler_planfile::{LegFrom, LegJson};
use kessler_transfers::{
    Leg, LegError, LegOracle, Origin, PaperModel, PhasingModel, PorkchopGrid, TransferModel,
};
use serde::Serialize;

use crate::catalog_source::{CatalogArgs, resolve_catalog};
use crate::model_args::ModelArgs;
use crate::output::{emit, emit_json};

#[derive(Args, Debug)]
pub struct LegArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Scenario epoch t0 (UTC, ISO 8601); times are seconds after it.
    #[arg(long)]
    pub t0: String,
    /// Where the chaser starts: a NORAD id (co-orbiting that object) or
    /// parking:ALT_KM:INC_DEG:RAAN_DEG:U_DEG.
    #[arg(long)]
    pub from: String,
    /// When the chaser is ready to leave, s after t0.
    #[arg(long, default_value_t = 0.0)]
    pub ready: f64,
    /// Target NORAD id.
    #[arg(long)]
    pub to: NoradId,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Warns on stderr, as `plan` does, when t0 is far from an object's element epoch: SGP4 is no
/// longer accurate there (a leg in 1900 from 2021 elements is kilometres a second off).
fn warn_stale(t0: &chrono::DateTime<chrono::Utc>, objects: &[&CatalogObject]) {
    let days = crate::cmd_plan::STALE_EPOCH_DAYS;
    let stale: Vec<String> = objects
        .iter()
        .filter_map(|o| {
            let d = (*t0 - o.ephemeris.epoch()).num_seconds() as f64 / 86_400.0;
            (d.abs() > days).then(|| format!("{} ({d:+.0} d)", o.norad))
        })
        .collect();
    if !stale.is_empty() {
        eprintln!(
            "warning: t0 is more than {days} days from the element epoch of {}, where SGP4 is no \
             longer accurate",
            stale.join(", ")
        );
    }
}

/// The latest `--ready` accepted, s after t0 (a year).
const MAX_READY_S: f64 = 3.2e7;

fn find(catalog: &Catalog, norad: NoradId) -> Result<&CatalogObject> {
    catalog.find(norad).ok_or_else(|| {
        let some: Vec<String> = catalog
            .objects
            .iter()
            .take(5)
            .map(|o| o.norad.to_string())
            .collect();
        anyhow!(
            "NORAD {norad} is not in {} ({} objects, e.g. {})",
            catalog.source,
            catalog.objects.len(),
            some.join(", ")
        )
    })
}

/// The chaser's origin as given on the command line.
enum From {
    Parking(ParkingOrbit),
    Object(NoradId),
}

fn parse_from(s: &str) -> Result<From> {
    if s.trim_start().starts_with("parking") {
        return Ok(From::Parking(ParkingOrbit::parse(s)?));
    }
    s.trim().parse::<NoradId>().map(From::Object).map_err(|_| {
        anyhow!("--from {s:?}: expected a NORAD id or parking:ALT_KM:INC_DEG:RAAN_DEG:U_DEG")
    })
}

/// `leg --json`: the leg plus its model and epoch.
#[derive(Serialize)]
struct SingleLegJson {
    model: &'static str,
    t0: String,
    #[serde(flatten)]
    leg: LegJson,
}

pub fn run_leg(args: &LegArgs) -> Result<()> {
    // Within a year of t0: SGP4 elements are kilometres off long before, and past it the
    // propagation itself fails with a message about the elements, not about --ready.
    if !(args.ready.is_finite() && (0.0..=MAX_READY_S).contains(&args.ready)) {
        bail!(
            "--ready must be a number of seconds in [0, {MAX_READY_S:e}] (a year after t0), got {}",
            kessler_orbits::display::shown(args.ready)
        );
    }
    let t0 = parse_utc(&args.t0)?;
    let catalog = resolve_catalog(&args.catalog)?;
    let model = args.model.build()?;
    let target = find(&catalog, args.to)?;
    let from = parse_from(&args.from)?;
    let (objects, parking, origin) = match &from {
        From::Parking(p) => (vec![target], *p, Origin::Parking),
        From::Object(id) => {
            let chaser = find(&catalog, *id)?;
            let parking = ParkingOrbit::default_for([chaser, target])?;
            (vec![target, chaser], parking, Origin::Object(1))
        }
    };
    warn_stale(&t0, &objects);
    let oracle = LegOracle::new(t0, parking, &objects, model.clone())?;
    let leg = match oracle.leg(origin, 0, args.ready)? {
        Ok(leg) => leg,
        Err(e) => bail!(no_leg_message(args, &oracle, model.as_ref(), &e)),
    };
    let j = SingleLegJson {
        model: model.name(),
        t0: format_utc(&t0),
        leg: LegJson::new(
            match &from {
                From::Object(n) => LegFrom::Object(*n),
                From::Parking(_) => LegFrom::Parking(args.from.trim().to_string()),
            },
            args.to,
            &t0,
            &leg,
        ),
    };
    if args.json {
        return emit_json(&j);
    }
    emit_leg_table(&j, &leg)
}

/// Why `leg` found no leg: the model's error and, since a leg "without an arc" is often an
/// object without a state, the first object without one at the ready time or the horizon.
fn no_leg_message(
    args: &LegArgs,
    oracle: &LegOracle,
    model: &dyn TransferModel,
    e: &LegError,
) -> String {
    let horizon = args.ready + model.max_leg_duration_s();
    let dead: Vec<String> = [args.ready, horizon]
        .iter()
        .flat_map(|&t| oracle.unavailable_at(t))
        .map(|(n, why)| {
            format!("object {n} has no valid state ({why}): decayed or invalid elements")
        })
        .collect();
    let mut message = format!(
        "no {} leg from {} to {}: {e}",
        model.name(),
        args.from,
        args.to
    );
    if let Some(first) = dead.first() {
        message = format!("{message}; {first}");
    }
    message
}

/// `leg`'s table.
fn emit_leg_table(j: &SingleLegJson, leg: &Leg) -> Result<()> {
    emit(&format!(
        "{} leg {} -> {}   (t0 {})\n\
         ready   {:>12.3} s\n\
         depart  {:>12.3} s   {}\n\
         arrive  {:>12.3} s   {}\n\
         wait    {:>12.3} s\n\
         tof     {:>12.3} s   {} rev(s), {:?} branch\n\
         dv      {:>12.6} km/s (depart {:.6} + arrive {:.6})\n",
        j.model,
        j.leg.from,
        j.leg.to,
        j.t0,
        j.leg.ready_s,
        j.leg.depart_s,
        j.leg.depart_utc,
        j.leg.arrive_s,
        j.leg.arrive_utc,
        j.leg.wait_s,
        j.leg.tof_s,
        j.leg.revs,
        j.leg.branch,
        j.leg.dv_km_s,
        leg.dv_depart_km_s.length(),
        leg.dv_arrive_km_s.length()
    ))
}

/// A porkchop's end: an object's NORAD id (a parking orbit is `leg`'s, not the plot's).
fn porkchop_object(text: &str) -> Result<NoradId, String> {
    if text.trim().starts_with("parking") {
        return Err(format!(
            "{text:?}: a porkchop plot is drawn between two objects (NORAD ids); a leg from a \
             parking orbit is `kessler leg --from parking:…`"
        ));
    }
    text.trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a NORAD id"))
}

#[derive(Args, Debug)]
pub struct PorkchopArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Epoch of the first departure (UTC, ISO 8601).
    #[arg(long)]
    pub t0: String,
    /// Chaser (departure) object, NORAD id.
    #[arg(long, value_parser = porkchop_object)]
    pub from: NoradId,
    /// Target object, NORAD id.
    #[arg(long, value_parser = porkchop_object)]
    pub to: NoradId,
    /// Transfer model whose legs the plot shows: `paper` (single-revolution arcs) or
    /// `phasing` (each cell the cheapest arc of up to --max-revs revolutions; the model's own
    /// leg is printed beside the grid minimum). Sets the defaults below.
    #[arg(long, value_enum, default_value = "paper")]
    pub model: PorkchopModel,
    /// phasing: most complete revolutions of an arc [default 16].
    #[arg(long)]
    pub max_revs: Option<u32>,
    /// Departure window after t0, s [default 12000; phasing 86400].
    #[arg(long)]
    pub depart_span_s: Option<f64>,
    /// Departure step, s [default 60; phasing 600].
    #[arg(long)]
    pub depart_step_s: Option<f64>,
    /// Shortest time of flight, s [default 300; phasing 600].
    #[arg(long)]
    pub tof_min_s: Option<f64>,
    /// Longest time of flight, s [default 12000; phasing 86400].
    #[arg(long)]
    pub tof_max_s: Option<f64>,
    /// Time-of-flight step, s [default 60; phasing 600].
    #[arg(long)]
    pub tof_step_s: Option<f64>,
    /// Output image: .png or .svg.
    #[arg(long, default_value = "porkchop.png")]
    pub out: PathBuf,
    /// Replace the output if it exists (an input is never replaced).
    #[arg(long)]
    pub force: bool,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PorkchopModel {
    Paper,
    Phasing,
}

/// The grid a porkchop plot samples, with the model's defaults filled in.
struct PorkchopSpan {
    depart_span_s: f64,
    depart_step_s: f64,
    tof_min_s: f64,
    tof_max_s: f64,
    tof_step_s: f64,
    max_revs: u32,
}

impl PorkchopArgs {
    fn span(&self) -> Result<PorkchopSpan> {
        let phasing = self.model == PorkchopModel::Phasing;
        let pick = |v: Option<f64>, paper: f64, phasing_default: f64| {
            v.unwrap_or(if phasing { phasing_default } else { paper })
        };
        let span = PorkchopSpan {
            depart_span_s: pick(self.depart_span_s, 12_000.0, 86_400.0),
            depart_step_s: pick(self.depart_step_s, 60.0, 600.0),
            tof_min_s: pick(self.tof_min_s, 300.0, 600.0),
            tof_max_s: pick(self.tof_max_s, 12_000.0, 86_400.0),
            tof_step_s: pick(self.tof_step_s, 60.0, 600.0),
            max_revs: match (self.max_revs, phasing) {
                (Some(_), false) => bail!("--max-revs applies to --model phasing only"),
                (Some(r), true) if r > kessler_transfers::lambert::MAX_REVS => bail!(
                    "--max-revs must be at most {}",
                    kessler_transfers::lambert::MAX_REVS
                ),
                (Some(r), true) => r,
                (None, true) => 16,
                (None, false) => 0,
            },
        };
        for (name, v) in [
            ("depart-span-s", span.depart_span_s),
            ("depart-step-s", span.depart_step_s),
            ("tof-min-s", span.tof_min_s),
            ("tof-max-s", span.tof_max_s),
            ("tof-step-s", span.tof_step_s),
        ] {
            if !v.is_finite() || v <= 0.0 {
                bail!("--{name} must be a positive number, got {v}");
            }
        }
        if span.tof_max_s <= span.tof_min_s {
            bail!("--tof-max-s must exceed --tof-min-s");
        }
        Ok(span)
    }
}

pub fn run_porkchop(args: &PorkchopArgs) -> Result<()> {
    let span = args.span()?;
    let nd = (span.depart_span_s / span.depart_step_s).floor() as usize + 1;
    let nt = ((span.tof_max_s - span.tof_min_s) / span.tof_step_s).floor() as usize + 1;
    if nd * nt > 4_000_000 {
        bail!("grid of {nd} × {nt} points is too large (at most 4,000,000)");
    }
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png" | "svg")) {
        bail!("--out must end in .png or .svg, got {}", args.out.display());
    }
    let inputs: Vec<&std::path::Path> = args.catalog.catalog.iter().map(|p| p.as_path()).collect();
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    let t0 = parse_utc(&args.t0)?;
    let catalog = resolve_catalog(&args.catalog)?;
    let chaser = find(&catalog, args.from)?;
    let target = find(&catalog, args.to)?;
    warn_stale(&t0, &[chaser, target]);
    let parking = ParkingOrbit::default_for([chaser, target])?;
    let model: Arc<dyn kessler_transfers::TransferModel> = match args.model {
        PorkchopModel::Paper => Arc::new(PaperModel::default()),
        PorkchopModel::Phasing => Arc::new(PhasingModel {
            window_s: span.depart_span_s,
            tau_min_s: span.tof_min_s,
            tau_max_s: span.tof_max_s,
            max_revs: span.max_revs,
            ..PhasingModel::default()
        }),
    };
    model.validate()?;
    let oracle = LegOracle::new(t0, parking, &[chaser, target], model)?;
    let departures: Vec<f64> = (0..nd).map(|i| i as f64 * span.depart_step_s).collect();
    let tofs: Vec<f64> = (0..nt)
        .map(|i| span.tof_min_s + i as f64 * span.tof_step_s)
        .collect();
    let grid = PorkchopGrid::compute_multi_rev(
        oracle.track(Origin::Object(0))?,
        oracle.track(Origin::Object(1))?,
        departures,
        tofs,
        span.max_revs,
    );
    let (best_d, best_tau, dvmin) = grid
        .minimum()
        .ok_or_else(|| anyhow!("no Lambert arc anywhere on the grid"))?;
    let title = format!(
        "Δv [km/s], {} → {}   (t0 {})",
        args.from,
        args.to,
        format_utc(&t0)
    );
    kessler_eval::plot::porkchop_plot(
        &args.out,
        &grid,
        (span.depart_step_s, span.tof_step_s),
        &title,
    )?;
    eprintln!(
        "wrote {} ({nd} departures × {nt} flight times); minimum Δv {dvmin:.4} km/s at departure +{best_d:.0} s, τ {best_tau:.0} s",
        args.out.display()
    );
    if args.model == PorkchopModel::Phasing
        && let Ok(leg) = oracle.leg(Origin::Object(0), 1, 0.0)?
    {
        eprintln!(
            "phasing model's leg: Δv {:.4} km/s at departure +{:.0} s, τ {:.0} s, {} rev(s)",
            leg.dv_km_s, leg.depart_s, leg.tof_s, leg.revs
        );
    }
    Ok(())
}
