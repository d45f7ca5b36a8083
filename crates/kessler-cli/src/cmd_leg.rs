//! `kessler leg` (one leg) and `kessler porkchop` (Δv over departure × time of flight).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use kessler_orbits::time::{add_seconds, format_utc, parse_utc};
use kessler_orbits::{Catalog, CatalogObject, NoradId, ParkingOrbit};
use kessler_transfers::model::fixed_single_rev_leg;
use kessler_transfers::{Leg, LegOracle, Origin, PaperModel};
use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use crate::catalog_source::{CatalogArgs, resolve_catalog};
use crate::model_args::ModelArgs;
use crate::output::{emit, emit_json, produce_atomic};
use crate::plot::{FONT, init_fonts, viridis};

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

/// Where a leg starts: an object's NORAD id (a JSON number, like `to`), or the parking orbit
/// (the string `parking`, or the parking-orbit spec `leg --from` was given).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LegFrom {
    Object(NoradId),
    Parking(String),
}

impl std::fmt::Display for LegFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Object(n) => write!(f, "{n}"),
            Self::Parking(s) => f.write_str(s),
        }
    }
}

/// One leg as the CLI prints it (`leg --json`, and every leg of `plan --json` / `score --json`).
#[derive(Serialize)]
pub struct LegJson {
    /// The object the chaser leaves (a NORAD number), or the parking orbit (a string).
    pub from: LegFrom,
    pub to: NoradId,
    pub ready_s: f64,
    pub depart_s: f64,
    pub arrive_s: f64,
    pub depart_utc: String,
    pub arrive_utc: String,
    pub wait_s: f64,
    pub tof_s: f64,
    pub revs: u32,
    pub branch: kessler_transfers::Branch,
    pub dv_km_s: f64,
    pub dv_depart_km_s: [f64; 3],
    pub dv_arrive_km_s: [f64; 3],
}

impl LegJson {
    pub fn new(from: LegFrom, to: NoradId, t0: &chrono::DateTime<chrono::Utc>, leg: &Leg) -> Self {
        let utc = |s: f64| {
            add_seconds(t0, s)
                .map(|t| format_utc(&t))
                .unwrap_or_default()
        };
        Self {
            from,
            to,
            ready_s: leg.ready_s,
            depart_s: leg.depart_s,
            arrive_s: leg.arrive_s,
            depart_utc: utc(leg.depart_s),
            arrive_utc: utc(leg.arrive_s),
            wait_s: leg.wait_s,
            tof_s: leg.tof_s,
            revs: leg.revs,
            branch: leg.branch,
            dv_km_s: leg.dv_km_s,
            dv_depart_km_s: leg.dv_depart_km_s.to_array(),
            dv_arrive_km_s: leg.dv_arrive_km_s.to_array(),
        }
    }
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
    if !args.ready.is_finite() || args.ready < 0.0 {
        bail!(
            "--ready must be a finite number of seconds ≥ 0, got {}",
            args.ready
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
    let oracle = LegOracle::new(t0, parking, &objects, model.clone())?;
    let leg = oracle
        .leg(origin, 0, args.ready)?
        .with_context(|| format!("no {} leg from {} to {}", model.name(), args.from, args.to))?;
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

#[derive(Args, Debug)]
pub struct PorkchopArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Epoch of the first departure (UTC, ISO 8601).
    #[arg(long)]
    pub t0: String,
    /// Chaser (departure) object, NORAD id.
    #[arg(long)]
    pub from: NoradId,
    /// Target object, NORAD id.
    #[arg(long)]
    pub to: NoradId,
    /// Departure window after t0, s.
    #[arg(long, default_value_t = 12_000.0)]
    pub depart_span_s: f64,
    /// Departure step, s.
    #[arg(long, default_value_t = 60.0)]
    pub depart_step_s: f64,
    /// Shortest time of flight, s.
    #[arg(long, default_value_t = 300.0)]
    pub tof_min_s: f64,
    /// Longest time of flight, s.
    #[arg(long, default_value_t = 12_000.0)]
    pub tof_max_s: f64,
    /// Time-of-flight step, s.
    #[arg(long, default_value_t = 60.0)]
    pub tof_step_s: f64,
    /// Output image: .png or .svg.
    #[arg(long, default_value = "porkchop.png")]
    pub out: PathBuf,
}

pub fn run_porkchop(args: &PorkchopArgs) -> Result<()> {
    for (name, v) in [
        ("depart-span-s", args.depart_span_s),
        ("depart-step-s", args.depart_step_s),
        ("tof-min-s", args.tof_min_s),
        ("tof-max-s", args.tof_max_s),
        ("tof-step-s", args.tof_step_s),
    ] {
        if !v.is_finite() || v <= 0.0 {
            bail!("--{name} must be a positive number, got {v}");
        }
    }
    if args.tof_max_s <= args.tof_min_s {
        bail!("--tof-max-s must exceed --tof-min-s");
    }
    let nd = (args.depart_span_s / args.depart_step_s).floor() as usize + 1;
    let nt = ((args.tof_max_s - args.tof_min_s) / args.tof_step_s).floor() as usize + 1;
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
    let t0 = parse_utc(&args.t0)?;
    let catalog = resolve_catalog(&args.catalog)?;
    let chaser = find(&catalog, args.from)?;
    let target = find(&catalog, args.to)?;
    let parking = ParkingOrbit::default_for([chaser, target])?;
    let oracle = LegOracle::new(
        t0,
        parking,
        &[chaser, target],
        Arc::new(PaperModel::default()),
    )?;
    let (ct, tt) = (
        oracle.track(Origin::Object(0))?,
        oracle.track(Origin::Object(1))?,
    );
    let grid: Vec<f64> = (0..nd * nt)
        .into_par_iter()
        .map(|k| {
            let d = (k / nt) as f64 * args.depart_step_s;
            let tau = args.tof_min_s + (k % nt) as f64 * args.tof_step_s;
            fixed_single_rev_leg(ct, tt, d, tau).map_or(f64::NAN, |l| l.dv_km_s)
        })
        .collect();
    let (kmin, dvmin) = grid
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, v)| (k, *v))
        .ok_or_else(|| anyhow!("no Lambert arc anywhere on the grid"))?;
    let mut finite: Vec<f64> = grid.iter().copied().filter(|v| v.is_finite()).collect();
    finite.sort_by(f64::total_cmp);
    // Colour scale from the minimum to the 90th percentile: the few huge Δv near 180°
    // transfers would otherwise wash out the structure.
    let vmax = finite[(finite.len() - 1) * 9 / 10].max(dvmin + 1e-6);
    let best_d = (kmin / nt) as f64 * args.depart_step_s;
    let best_tau = args.tof_min_s + (kmin % nt) as f64 * args.tof_step_s;

    let title = format!(
        "Δv [km/s], {} → {}   (t0 {})",
        args.from,
        args.to,
        format_utc(&t0)
    );
    let draw = |path: &std::path::Path| -> Result<()> {
        init_fonts();
        let size = (1000, 720);
        let err = |e: String| anyhow!("cannot draw {}: {e}", args.out.display());
        macro_rules! render {
            ($backend:expr) => {{
                let root = $backend.into_drawing_area();
                root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
                let (main, bar) = root.split_horizontally(850);
                let mut chart = ChartBuilder::on(&main)
                    .caption(&title, (FONT, 22))
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(65)
                    .build_cartesian_2d(
                        0.0..args.depart_span_s / 3600.0,
                        args.tof_min_s / 60.0..args.tof_max_s / 60.0,
                    )
                    .map_err(|e| err(e.to_string()))?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_desc("departure after t0 [h]")
                    .y_desc("time of flight [min]")
                    .x_label_formatter(&|v| format!("{v:.1}"))
                    .y_label_formatter(&|v| format!("{v:.0}"))
                    .label_style((FONT, 15))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
                let (dh, tm) = (args.depart_step_s / 3600.0, args.tof_step_s / 60.0);
                chart
                    .draw_series(grid.iter().enumerate().map(|(k, v)| {
                        let x = (k / nt) as f64 * dh;
                        let y = args.tof_min_s / 60.0 + (k % nt) as f64 * tm;
                        let c = if v.is_finite() {
                            viridis((v - dvmin) / (vmax - dvmin))
                        } else {
                            RGBColor(200, 200, 200)
                        };
                        Rectangle::new([(x, y), (x + dh, y + tm)], c.filled())
                    }))
                    .map_err(|e| err(e.to_string()))?;
                chart
                    .draw_series(std::iter::once(Cross::new(
                        (best_d / 3600.0 + dh / 2.0, best_tau / 60.0 + tm / 2.0),
                        9,
                        RED.stroke_width(3),
                    )))
                    .map_err(|e| err(e.to_string()))?
                    .label(format!(
                        "minimum {dvmin:.3} km/s: depart +{best_d:.0} s, τ {best_tau:.0} s"
                    ))
                    .legend(|(x, y)| Cross::new((x + 8, y), 6, RED.stroke_width(3)));
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 15))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
                // Colour bar.
                let mut cb = ChartBuilder::on(&bar)
                    .margin_top(50)
                    .margin_bottom(57)
                    .margin_right(10)
                    .y_label_area_size(95)
                    .build_cartesian_2d(0.0..1.0, dvmin..vmax)
                    .map_err(|e| err(e.to_string()))?;
                cb.configure_mesh()
                    .disable_mesh()
                    .disable_x_axis()
                    .y_desc("Δv [km/s]")
                    .y_label_formatter(&|v| format!("{v:.0}"))
                    .label_style((FONT, 14))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
                let steps = 100;
                cb.draw_series((0..steps).map(|i| {
                    let a = dvmin + (vmax - dvmin) * i as f64 / steps as f64;
                    let b = dvmin + (vmax - dvmin) * (i + 1) as f64 / steps as f64;
                    Rectangle::new(
                        [(0.0, a), (1.0, b)],
                        viridis(i as f64 / steps as f64).filled(),
                    )
                }))
                .map_err(|e| err(e.to_string()))?;
                root.present().map_err(|e| err(e.to_string()))?;
            }};
        }
        if ext.as_deref() == Some("svg") {
            render!(SVGBackend::new(path, size));
        } else {
            render!(BitMapBackend::new(path, size));
        }
        Ok(())
    };
    produce_atomic(&args.out, draw)?;
    eprintln!(
        "wrote {} ({nd} departures × {nt} flight times); minimum Δv {dvmin:.4} km/s at departure +{best_d:.0} s, τ {best_tau:.0} s",
        args.out.display()
    );
    Ok(())
}
