//! Draws the figure of docs/synthetic-data.md: the synthetic Iridium 33 cloud against the real
//! debris at 2021-10-02 (histograms of inclination, mean altitude, eccentricity and RAAN
//! spread) and the number of objects in orbit over time.
//!
//! cargo run --release -p kessler-synth --features figures --example figure [-- OUT.png]

use std::path::PathBuf;

use kessler_orbits::{Catalog, LoadOptions};
use kessler_synth::compare::{CatalogComparison, Quantity, compare_at_epoch_of, debris_only};
use kessler_synth::{BreakupEvent, SynthOptions};
use plotters::coord::Shift;
use plotters::prelude::*;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/data/");
const FILES: [&str; 5] = [
    "iridium-33-debris-2017-03-06.tle",
    "iridium-33-debris-2021-01-30.tle",
    "iridium-33-debris-2021-10-02.tle",
    "iridium-33-debris-2025-02-15.tle",
    "iridium-33-debris-2026-02-10.tle",
];
const PANEL_FILE: &str = "iridium-33-debris-2021-10-02.tle";

type Error = Box<dyn std::error::Error>;

/// Text uses the DejaVu font embedded by the `dejavu` crate (no system fonts needed), as the
/// CLI's plots do.
const FONT: &str = "sans-serif";

fn load_real(file: &str) -> Result<Catalog, Error> {
    let options = LoadOptions {
        skip_bad: true,
        ..Default::default()
    };
    Ok(Catalog::load(
        &PathBuf::from(format!("{DATA}{file}")),
        options,
    )?)
}

/// Fraction of the sample in each of `bins` equal bins over [lo, hi] (values outside are
/// clamped into the end bins so the tails stay visible).
fn histogram(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<f64> {
    let mut h = vec![0.0; bins];
    for v in values {
        let i = (((v - lo) / (hi - lo)) * bins as f64)
            .floor()
            .clamp(0.0, (bins - 1) as f64) as usize;
        h[i] += 1.0;
    }
    h.iter().map(|c| c / values.len().max(1) as f64).collect()
}

fn steps(h: &[f64], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let w = (hi - lo) / h.len() as f64;
    let mut pts = vec![(lo, 0.0)];
    for (i, &y) in h.iter().enumerate() {
        pts.push((lo + w * i as f64, y));
        pts.push((lo + w * (i + 1) as f64, y));
    }
    pts.push((hi, 0.0));
    pts
}

/// The histogram panels: quantity, axis label, x range and whether the axis is log10.
const HISTOGRAMS: [(Quantity, &str, f64, f64, bool); 4] = [
    (
        Quantity::InclinationDeg,
        "inclination (deg)",
        85.5,
        87.3,
        false,
    ),
    (
        Quantity::MeanAltitudeKm,
        "mean altitude a - Re (km)",
        400.0,
        1600.0,
        false,
    ),
    (
        Quantity::Eccentricity,
        "log10 eccentricity",
        -4.0,
        -0.5,
        true,
    ),
    (
        Quantity::RaanDeviationDeg,
        "RAAN - circular mean (deg)",
        -180.0,
        180.0,
        false,
    ),
];

type Panel<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// (year, objects in orbit) points.
type Counts = Vec<(f64, f64)>;

fn main() -> Result<(), Error> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../docs/synthetic-data-iridium-33.png"
            ))
        });
    let event = kessler_synth::builtin_event(kessler_synth::DEFAULT_EVENT)?;
    let options = kessler_synth::default_options();

    let real = load_real(PANEL_FILE)?;
    let (epoch, cloud, comparison) = compare_at_epoch_of(&real, &event, &options)?;
    let syn_catalog =
        Catalog::from_text(&cloud.to_tle_text(), "synthetic", LoadOptions::default())?;
    let syn: Vec<&sgp4::Elements> = syn_catalog.objects.iter().map(|o| &o.elements).collect();
    let real_debris = debris_only(&real);

    plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "cannot register the embedded font")?;
    let root = BitMapBackend::new(&out, (1500, 950)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(40);
    title.titled(
        &format!(
            "Synthetic (NASA SBM, seed 1) vs real Iridium 33 debris at {}",
            epoch.format("%Y-%m-%d")
        ),
        (FONT, 26),
    )?;
    let panels = body.split_evenly((2, 3));
    for (panel, spec) in panels.iter().zip(HISTOGRAMS) {
        histogram_panel(panel, spec, &syn, &real_debris, &comparison)?;
    }
    let (syn_counts, real_counts) = objects_in_orbit(&event, &options)?;
    counts_panel(&panels[4], syn_counts, &real_counts)?;
    notes_panel(&panels[5])?;
    root.present()?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// One quantity's histograms, synthetic against real, titled with their KS distance.
fn histogram_panel(
    panel: &Panel<'_>,
    (q, label, lo, hi, log): (Quantity, &str, f64, f64, bool),
    syn: &[&sgp4::Elements],
    real_debris: &[&sgp4::Elements],
    comparison: &CatalogComparison,
) -> Result<(), Error> {
    let transform = |v: Vec<f64>| -> Vec<f64> {
        if log {
            v.iter().map(|x| x.max(1e-7).log10()).collect()
        } else {
            v
        }
    };
    let s = transform(q.values(syn));
    let r = transform(q.values(real_debris));
    let bins = 30;
    let hs = histogram(&s, lo, hi, bins);
    let hr = histogram(&r, lo, hi, bins);
    let ymax = hs.iter().chain(&hr).fold(0.0f64, |m, &v| m.max(v)) * 1.15;
    let ks = comparison
        .rows
        .iter()
        .find(|row| row.quantity == q)
        .map_or(f64::NAN, |row| row.ks.distance);
    let mut chart = ChartBuilder::on(panel)
        .caption(format!("{label}   KS D = {ks:.2}"), (FONT, 18))
        .margin(12)
        .x_label_area_size(32)
        .y_label_area_size(48)
        .build_cartesian_2d(lo..hi, 0.0..ymax)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .y_desc("fraction of objects")
        .draw()?;
    let w = (hi - lo) / bins as f64;
    chart
        .draw_series(hr.iter().enumerate().map(|(i, &y)| {
            Rectangle::new(
                [(lo + w * i as f64, 0.0), (lo + w * (i + 1) as f64, y)],
                RGBColor(150, 150, 150).mix(0.5).filled(),
            )
        }))?
        .label(format!("real ({} objects)", r.len()))
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 18, y + 5)],
                RGBColor(150, 150, 150).mix(0.5).filled(),
            )
        });
    chart
        .draw_series(LineSeries::new(steps(&hs, lo, hi), BLUE.stroke_width(2)))?
        .label(format!("synthetic ({} objects)", s.len()))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// Objects in orbit over time (year, count): synthetic yearly, real at the five file epochs.
fn objects_in_orbit(
    event: &BreakupEvent,
    options: &SynthOptions,
) -> Result<(Counts, Counts), Error> {
    let mut syn_counts = Vec::new();
    for year in 2010..=2026 {
        let mut o = options.clone();
        o.epoch = kessler_orbits::time::parse_utc(&format!("{year}-01-01"))?;
        syn_counts.push((
            f64::from(year),
            kessler_synth::synthesize(event, &o)?.objects.len() as f64,
        ));
    }
    let mut real_counts = Vec::new();
    for f in FILES {
        let c = load_real(f)?;
        let e = kessler_orbits::summary::CatalogSummary::of(&c).epoch_median;
        let year = 1970.0 + e.timestamp() as f64 / (365.2425 * 86_400.0);
        real_counts.push((year, debris_only(&c).len() as f64));
    }
    Ok((syn_counts, real_counts))
}

/// The objects-in-orbit panel: the synthetic curve and the real files as dots.
fn counts_panel(
    panel: &Panel<'_>,
    syn_counts: Counts,
    real_counts: &[(f64, f64)],
) -> Result<(), Error> {
    let mut chart = ChartBuilder::on(panel)
        .caption("Iridium 33 debris in orbit", (FONT, 18))
        .margin(12)
        .x_label_area_size(32)
        .y_label_area_size(48)
        .build_cartesian_2d(2009.0..2027.0, 0.0..500.0)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc("year")
        .y_desc("objects")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .draw()?;
    chart
        .draw_series(LineSeries::new(syn_counts, BLUE.stroke_width(2)))?
        .label("synthetic >= 10 cm, static atmosphere")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(
            real_counts
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 6, BLACK.filled())),
        )?
        .label("real catalog files")
        .legend(|(x, y)| Circle::new((x + 9, y), 5, BLACK.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()?;
    Ok(())
}

/// What the figure shows and where it is discussed.
fn notes_panel(panel: &Panel<'_>) -> Result<(), Error> {
    let notes = [
        "Synthetic: Iridium 33 fragments >= 10 cm of the",
        "2009-02-10 collision (NASA Standard Breakup Model),",
        "J2 + drag (Vallado exponential atmosphere), seed 1.",
        "Real: Celestrak-style IRIDIUM 33 DEB files.",
        "Histograms clamp values outside the axis into the",
        "end bins. Table and discussion:",
        "docs/synthetic-data.md",
    ];
    for (i, line) in notes.iter().enumerate() {
        panel.draw(&Text::new(*line, (20, 40 + 26 * i as i32), (FONT, 18)))?;
    }
    Ok(())
}
