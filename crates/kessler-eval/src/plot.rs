//! Figures: an embedded font (no system fonts needed), colours, the frame every PNG shares
//! ([`draw_png`], [`legend`]), and the report's charts — box plots per planner
//! ([`box_plot`]), empirical distribution functions ([`ecdf_plot`]) and the learning curve
//! ([`learning_curve`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Once;

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, RGBColor};

use kessler_orbits::summary::quantile_sorted;

use crate::error::{EvalError, Result};

/// The font family name every plot uses.
pub const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans under [`FONT`] (once per process).
pub fn init_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Registration only fails for malformed font data, which the embedded font is not;
        // a failure would show as missing text, not as a crash.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Viridis-like colour for `x` ∈ [0, 1] (piecewise-linear through five anchor colours).
pub fn viridis(x: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let pos = x * (ANCHORS.len() - 1) as f64;
    let i = (pos.floor() as usize).min(ANCHORS.len() - 2);
    let f = pos - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let lerp = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// The categorical palette of planners (matplotlib's tab10).
pub const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The colour of the `k`-th planner.
pub fn color(k: usize) -> RGBColor {
    COLORS[k % COLORS.len()]
}

/// A drawing area of a PNG file.
pub type Png<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws a PNG of `size` pixels to `path`, atomically: fonts registered, a white page,
/// `draw` on it, presented; plotters' errors become [`EvalError::Plot`] naming the file.
pub fn draw_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Png<'_>) -> Result<(), String>,
) -> Result<()> {
    kessler_io::produce_atomic(path, |tmp| {
        init_fonts();
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| EvalError::plot(path, e))?;
        draw(&root).map_err(|e| EvalError::plot(path, e))?;
        root.present().map_err(|e| EvalError::plot(path, e))
    })
}

/// `?` for plotters' results inside [`draw_png`]: the error as its message.
pub trait Drawn<T> {
    fn drawn(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> Drawn<T> for std::result::Result<T, E> {
    fn drawn(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// The legend box every chart uses, at `position`.
pub fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    legend_sized(chart, position, 15, 0.85)
}

/// The legend box with another font size (px) and background opacity, for crowded panels.
pub fn legend_sized<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
    background_alpha: f64,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(background_alpha))
        .border_style(BLACK)
        .label_font((FONT, font_px))
        .draw()
        .drawn()
}

/// Quartiles, whiskers (furthest value within 1.5 IQR of the box) and outliers of a sample.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxStats {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub low: f64,
    pub high: f64,
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// `None` for an empty sample. Quartiles by linear interpolation (NumPy's default).
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| quantile_sorted(&v, p);
        let (q1, median, q3) = (q(0.25), q(0.5), q(0.75));
        let reach = 1.5 * (q3 - q1);
        let inside = |x: &&f64| **x >= q1 - reach && **x <= q3 + reach;
        let low = v.iter().find(inside).copied().unwrap_or(q1);
        let high = v.iter().rev().find(inside).copied().unwrap_or(q3);
        let outliers = v
            .iter()
            .copied()
            .filter(|x| *x < low || *x > high)
            .collect();
        Some(Self {
            q1,
            median,
            q3,
            low,
            high,
            outliers,
        })
    }
}

/// One box per planner of a quantity over the scenarios (`log_y` for execution times).
pub fn box_plot(
    path: &Path,
    title: &str,
    y_desc: &str,
    data: &BTreeMap<String, Vec<f64>>,
    planners: &[String],
    log_y: bool,
) -> Result<()> {
    let boxes: Vec<(usize, &String, BoxStats)> = planners
        .iter()
        .enumerate()
        .filter_map(|(k, p)| Some((k, p, BoxStats::of(data.get(p)?)?)))
        .collect();
    if boxes.is_empty() {
        return Err(EvalError::plot(path, "no values to plot"));
    }
    let (lo, hi) = box_plot_y_range(data, log_y);
    let n = planners.len();
    let names = planners.to_vec();
    let label = move |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            names.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    draw_png(path, (1100, 600), |root| {
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(title, (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80);
        let x = -0.6..(n as f64 - 0.4);
        if log_y {
            let chart = builder
                .build_cartesian_2d(x, (lo..hi).log_scale())
                .drawn()?;
            draw_boxes(chart, &boxes, n, &label, y_desc)
        } else {
            let chart = builder.build_cartesian_2d(x, lo..hi).drawn()?;
            draw_boxes(chart, &boxes, n, &label, y_desc)
        }
    })
}

/// The y range of a box plot: every finite value (positive ones on a log scale), padded.
fn box_plot_y_range(data: &BTreeMap<String, Vec<f64>>, log_y: bool) -> (f64, f64) {
    let (mut lo, mut hi) = data
        .values()
        .flatten()
        .filter(|v| v.is_finite() && (!log_y || **v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if log_y {
        lo = lo.max(1e-7) / 2.0;
        hi = hi.max(lo * 10.0) * 2.0;
    } else {
        let pad = ((hi - lo) * 0.08).max(1.0);
        lo -= pad;
        hi += pad;
    }
    (lo, hi)
}

/// The mesh and the boxes of a box plot, on a linear or a log y axis; planner `k` is at x = k.
fn draw_boxes<'a, DB, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    boxes: &[(usize, &String, BoxStats)],
    n: usize,
    label: &dyn Fn(&f64) -> String,
    y_desc: &str,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n.max(2) * 4 + 1)
        .x_label_formatter(label)
        .y_label_formatter(&|v| {
            if v.abs() >= 100.0 {
                format!("{v:.0}")
            } else {
                format!("{v}")
            }
        })
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .draw()
        .drawn()?;
    for (k, _, b) in boxes {
        draw_box(&mut chart, color(*k), *k as f64, b)?;
    }
    Ok(())
}

/// One box at `x`: the quartiles, the median, whiskers with caps and the outliers as dots.
fn draw_box<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    c: RGBColor,
    x: f64,
    b: &BoxStats,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let w = 0.3;
    chart
        .draw_series([
            Rectangle::new([(x - w, b.q1), (x + w, b.q3)], c.mix(0.25).filled()),
            Rectangle::new([(x - w, b.q1), (x + w, b.q3)], c.stroke_width(2)),
        ])
        .drawn()?;
    chart
        .draw_series([
            PathElement::new([(x - w, b.median), (x + w, b.median)], c.stroke_width(3)),
            PathElement::new([(x, b.q3), (x, b.high)], c.stroke_width(2)),
            PathElement::new([(x, b.q1), (x, b.low)], c.stroke_width(2)),
            PathElement::new(
                [(x - w / 2.0, b.high), (x + w / 2.0, b.high)],
                c.stroke_width(2),
            ),
            PathElement::new(
                [(x - w / 2.0, b.low), (x + w / 2.0, b.low)],
                c.stroke_width(2),
            ),
        ])
        .drawn()?;
    chart
        .draw_series(
            b.outliers
                .iter()
                .map(|&y| Circle::new((x, y), 3, c.filled())),
        )
        .drawn()?;
    Ok(())
}

/// Empirical distribution functions: for each planner, the share of scenarios with a value
/// ≤ x (a step curve).
pub fn ecdf_plot(
    path: &Path,
    title: &str,
    x_desc: &str,
    data: &BTreeMap<String, Vec<f64>>,
    planners: &[String],
) -> Result<()> {
    let max = data
        .values()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(1.0);
    draw_png(path, (1100, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..max * 1.05, 0.0..1.05)
            .drawn()?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("share of scenarios with value ≤ x")
            .label_style((FONT, 15))
            .draw()
            .drawn()?;
        for (k, p) in planners.iter().enumerate() {
            let Some(values) = data.get(p).filter(|v| !v.is_empty()) else {
                continue;
            };
            let mut v = values.clone();
            v.sort_by(f64::total_cmp);
            let n = v.len() as f64;
            let mut pts = vec![(0.0, 0.0)];
            for (i, x) in v.iter().enumerate() {
                pts.push((*x, i as f64 / n));
                pts.push((*x, (i + 1) as f64 / n));
            }
            pts.push((max * 1.05, 1.0));
            let c = color(k);
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .drawn()?
                .label(p.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
}

/// A porkchop plot of `grid` (PNG or SVG by the extension of `path`): Δv over departure ×
/// time of flight, the minimum marked; `steps` are the grid spacings (departure, flight), s.
pub fn porkchop_plot(
    path: &Path,
    grid: &kessler_transfers::PorkchopGrid,
    (depart_step_s, tof_step_s): (f64, f64),
    title: &str,
) -> Result<()> {
    let Some((best_d, best_tau, dvmin)) = grid.minimum() else {
        return Err(EvalError::plot(path, "no Lambert arc anywhere on the grid"));
    };
    let mut finite: Vec<f64> = grid
        .dv_km_s
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    finite.sort_by(f64::total_cmp);
    // Colour scale from the minimum to the 90th percentile: the few huge Δv near 180°
    // transfers would otherwise wash out the structure.
    let vmax = finite[(finite.len() - 1) * 9 / 10].max(dvmin + 1e-6);
    let figure = Porkchop {
        grid,
        depart_step_s,
        tof_step_s,
        title,
        best_d,
        best_tau,
        dvmin,
        vmax,
    };
    let svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let size = (1000, 720);
    kessler_io::produce_atomic(path, |tmp| {
        init_fonts();
        let drawn = if svg {
            figure.render(SVGBackend::new(tmp, size).into_drawing_area())
        } else {
            figure.render(BitMapBackend::new(tmp, size).into_drawing_area())
        };
        drawn.map_err(|e| EvalError::plot(path, e))
    })
}

/// A porkchop plot to draw: the grid, its spacings, its minimum and the top of the colour
/// scale.
struct Porkchop<'a> {
    grid: &'a kessler_transfers::PorkchopGrid,
    depart_step_s: f64,
    tof_step_s: f64,
    title: &'a str,
    best_d: f64,
    best_tau: f64,
    dvmin: f64,
    vmax: f64,
}

/// The porkchop's chart: departure [h] × time of flight [min].
type PorkchopChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl Porkchop<'_> {
    /// The grid on the left, the colour bar on the right (on a PNG or an SVG backend).
    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).drawn()?;
        let (main, bar) = root.split_horizontally(850);
        let mut chart = self.draw_grid(&main)?;
        self.mark_minimum(&mut chart)?;
        self.draw_colour_bar(&bar)?;
        root.present().drawn()?;
        Ok(())
    }

    /// Axes and one coloured cell per grid point (grey where no arc exists).
    fn draw_grid<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<PorkchopChart<'a, DB>, String> {
        let (grid, dvmin, vmax) = (self.grid, self.dvmin, self.vmax);
        let nt = grid.tofs_s.len();
        let last = |v: &[f64]| v.last().copied().unwrap_or(0.0);
        let span_h = (last(&grid.departures_s) + self.depart_step_s) / 3600.0;
        let tof_min_m = grid.tofs_s.first().copied().unwrap_or(0.0) / 60.0;
        let tof_max_m = (last(&grid.tofs_s) + self.tof_step_s) / 60.0;
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, (FONT, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..span_h, tof_min_m..tof_max_m)
            .drawn()?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("departure after t0 [h]")
            .y_desc("time of flight [min]")
            .x_label_formatter(&|v| format!("{v:.1}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 15))
            .draw()
            .drawn()?;
        let (dh, tm) = (self.depart_step_s / 3600.0, self.tof_step_s / 60.0);
        chart
            .draw_series(grid.dv_km_s.iter().enumerate().map(|(k, v)| {
                let x = grid.departures_s[k / nt] / 3600.0;
                let y = grid.tofs_s[k % nt] / 60.0;
                let c = if v.is_finite() {
                    viridis((v - dvmin) / (vmax - dvmin))
                } else {
                    RGBColor(200, 200, 200)
                };
                Rectangle::new([(x, y), (x + dh, y + tm)], c.filled())
            }))
            .drawn()?;
        Ok(chart)
    }

    /// A cross on the cheapest cell, named in the legend.
    fn mark_minimum<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut PorkchopChart<'a, DB>,
    ) -> Result<(), String> {
        let (best_d, best_tau, dvmin) = (self.best_d, self.best_tau, self.dvmin);
        let (dh, tm) = (self.depart_step_s / 3600.0, self.tof_step_s / 60.0);
        chart
            .draw_series(std::iter::once(Cross::new(
                (best_d / 3600.0 + dh / 2.0, best_tau / 60.0 + tm / 2.0),
                9,
                RED.stroke_width(3),
            )))
            .drawn()?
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
            .drawn()
    }

    /// The Δv colour scale, from the minimum to the top of the scale.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let (dvmin, vmax) = (self.dvmin, self.vmax);
        let mut cb = ChartBuilder::on(area)
            .margin_top(50)
            .margin_bottom(57)
            .margin_right(10)
            .y_label_area_size(95)
            .build_cartesian_2d(0.0..1.0, dvmin..vmax)
            .drawn()?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("Δv [km/s]")
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 14))
            .draw()
            .drawn()?;
        let steps = 100;
        cb.draw_series((0..steps).map(|i| {
            let a = dvmin + (vmax - dvmin) * i as f64 / steps as f64;
            let b = dvmin + (vmax - dvmin) * (i + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis(i as f64 / steps as f64).filled(),
            )
        }))
        .drawn()?;
        Ok(())
    }
}

/// File name of the learning curve in a training folder.
pub const LEARNING_CURVE: &str = "learning_curve.png";

/// The seed's Fig. 5: cumulative reward of every training episode, with a running mean.
pub fn learning_curve(path: &Path, episodes: &[kessler_learn::EpisodeRow]) -> Result<()> {
    if episodes.is_empty() {
        return Err(EvalError::plot(path, "no finished episode to plot"));
    }
    let pts: Vec<(f64, f64)> = episodes
        .iter()
        .map(|e| (e.episode as f64, e.reward))
        .collect();
    let window = (episodes.len() / 100).clamp(1, 2000);
    let mut running = Vec::with_capacity(pts.len());
    let mut sum = 0.0;
    for (i, p) in pts.iter().enumerate() {
        sum += p.1;
        if i >= window {
            sum -= pts[i - window].1;
        }
        running.push((p.0, sum / (i + 1).min(window) as f64));
    }
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let pad = ((hi - lo) * 0.05).max(0.01);
    let x_max = pts.last().map_or(1.0, |p| p.0.max(1.0));
    let cloud = RGBColor(120, 150, 200);
    let line = RGBColor(200, 60, 40);
    draw_png(path, (1100, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Learning curve: cumulative reward per episode", (FONT, 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))
            .drawn()?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc("cumulative reward (1 − TTR / T_max)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 15))
            .draw()
            .drawn()?;
        // Thin the cloud to at most ~20,000 points: the picture is the same.
        let stride = (pts.len() / 20_000).max(1);
        chart
            .draw_series(
                pts.iter()
                    .step_by(stride)
                    .map(|&p| Circle::new(p, 1, cloud.mix(0.35).filled())),
            )
            .drawn()?
            .label("episode")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, cloud.filled()));
        chart
            .draw_series(LineSeries::new(
                running.iter().step_by(stride).copied(),
                line.stroke_width(2),
            ))
            .drawn()?
            .label(format!("running mean ({window} episodes)"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], line.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_stats_match_numpy() {
        // np.percentile([1, 2, 3, 4, 100], [25, 50, 75]) = 2, 3, 4; 100 is beyond 4 + 1.5·2.
        let b = BoxStats::of(&[4.0, 1.0, 100.0, 3.0, 2.0]).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (2.0, 3.0, 4.0));
        assert_eq!((b.low, b.high), (1.0, 4.0));
        assert_eq!(b.outliers, vec![100.0]);
        assert!(BoxStats::of(&[]).is_none());
    }
}
