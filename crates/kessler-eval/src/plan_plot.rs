//! One plan as a picture (`kessler plan … --plot FILE.png`), for every kind of problem: the
//! timeline of its stops (wait, flight, service or refuel, each leg's Δv; the horizon when there
//! is one), the objects' orbital planes at t0 (RAAN against inclination) with the path through
//! the stops (`planes.rs`), and for a campaign the Δv since the last refuel against the budget
//! (`campaign_plot.rs`).

use std::path::Path;

use kessler_planners::scenario::Scenario;
use kessler_planners::{Dest, Plan, Problem};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::error::Result;
use crate::planes::DEPOT_C;
use crate::plot::{Drawn, FONT, Png, draw_png, legend_sized, viridis};

const WAIT_C: RGBColor = RGBColor(190, 190, 190);
const SERVICE_C: RGBColor = RGBColor(250, 200, 120);

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws `plan` of `scenario` into `path` (PNG), whatever the problem. A tour: its timeline
/// and the objects' planes with the visiting order. A campaign: its timeline, its Δv against
/// the budget, and the candidates' planes with the visited ones in order.
pub fn plot_plan(path: &Path, scenario: &Scenario, plan: &Plan) -> Result<()> {
    let problem = scenario
        .problem()
        .map_err(|e| crate::EvalError::plot(path, e.to_string()))?;
    let planes = |area: &Png<'_>| {
        let caption = if problem.objective().visits_all() {
            "Orbital planes at t0 and the visiting order".to_string()
        } else {
            format!(
                "Candidates' planes at t0: {} visited of {}",
                plan.visits,
                problem.len()
            )
        };
        crate::planes::plane_map(area, problem.oracle(), plan, &caption)
    };
    if problem.objective().visits_all() {
        return draw_png(path, (1500, 650), |root| {
            let (left, right) = root.split_horizontally(900);
            timeline(&left, &problem, plan)?;
            planes(&right)
        });
    }
    draw_png(path, (1600, 900), |root| {
        let (left, right) = root.split_horizontally(900);
        let (top, bottom) = left.split_vertically(540);
        timeline(&top, &problem, plan)?;
        crate::campaign_plot::budget(&bottom, &problem, plan)?;
        planes(&right)
    })
}

/// The time axis: hours for a plan of up to two days, else days.
fn time_unit(span_s: f64) -> (f64, &'static str) {
    if span_s <= 2.0 * 86_400.0 {
        (3_600.0, "h")
    } else {
        (86_400.0, "days")
    }
}

/// The caption: what the objective judges the plan by.
fn caption(problem: &Problem, plan: &Plan) -> String {
    if problem.objective().visits_all() {
        format!(
            "{}: TTR {:.0} s ({:.2} h), Δv {:.3} km/s",
            plan.planner,
            plan.ttr_s(),
            plan.ttr_s() / 3600.0,
            plan.dv_km_s
        )
    } else {
        format!(
            "{}: {} of {} visited, Δv {:.3} km/s, last arrival {:.2} d",
            plan.planner,
            plan.visits,
            problem.len(),
            plan.dv_km_s,
            plan.end_s / 86_400.0
        )
    }
}

/// One row per stop, first on top: its wait, flight and service (or refuel) as bars, its Δv.
fn timeline(area: &Png<'_>, problem: &Problem, plan: &Plan) -> std::result::Result<(), String> {
    let err = |e: String| format!("the timeline: {e}");
    let rules = problem.rules();
    let after_s = |d: &Dest| match d {
        Dest::Object(_) => rules.service_s,
        Dest::Depot => rules.refuel.map_or(0.0, |r| r.refuel_s),
        Dest::Launch => 0.0,
    };
    let end_s = plan
        .stops
        .last()
        .map_or(3_600.0, |(d, l)| l.arrive_s + after_s(d));
    let span_s = if rules.horizon_s.is_finite() {
        rules.horizon_s.max(end_s)
    } else {
        end_s
    };
    let (unit, unit_name) = time_unit(span_s);
    let t_end = (span_s / unit).max(0.1);
    let n = plan.stops.len();
    let labels = stop_labels(problem, plan);
    let mut chart = ChartBuilder::on(area)
        .caption(caption(problem, plan), (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(150)
        // Room on the right for the Δv labels.
        .build_cartesian_2d(0.0..t_end * 1.16, -0.5..(n.max(1) as f64 - 0.5))
        .drawn()
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc(format!("time since t0 [{unit_name}]"))
        .y_labels(n.max(1))
        .y_label_formatter(&|y| {
            let k = y.round();
            if (y - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < n {
                labels[n - 1 - k as usize].clone()
            } else {
                String::new()
            }
        })
        .label_style((FONT, 13))
        .draw()
        .drawn()
        .map_err(err)?;
    for (k, (d, leg)) in plan.stops.iter().enumerate() {
        let y = (n - 1 - k) as f64;
        let h = 0.32;
        let bar = |a: f64, b: f64, c: RGBColor| {
            Rectangle::new([(a / unit, y - h), (b / unit, y + h)], c.filled())
        };
        let (after_c, flight_c) = match d {
            Dest::Object(_) => (SERVICE_C, viridis(k as f64 / (n.max(2) - 1) as f64)),
            Dest::Depot | Dest::Launch => (DEPOT_C, DEPOT_C),
        };
        let after = leg.arrive_s + after_s(d);
        chart
            .draw_series([
                bar(leg.ready_s, leg.depart_s, WAIT_C),
                bar(leg.depart_s, leg.arrive_s, flight_c),
                bar(leg.arrive_s, after, after_c),
            ])
            .drawn()
            .map_err(err)?;
        chart
            .draw_series([Text::new(
                format!("Δv {:.3} km/s", leg.dv_km_s),
                (after / unit + t_end * 0.01, y + 0.18),
                (FONT, 12),
            )])
            .drawn()
            .map_err(err)?;
    }
    let depot = plan.stops.iter().any(|(d, _)| *d == Dest::Depot);
    timeline_legend(&mut chart, rules.horizon_s / unit, n, depot).map_err(err)
}

/// Each stop's row label: where its leg comes from and goes to.
fn stop_labels(problem: &Problem, plan: &Plan) -> Vec<String> {
    let mut from = "parking".to_string();
    plan.stops
        .iter()
        .map(|(d, _)| {
            let to = match d {
                Dest::Object(i) => problem.objects()[*i].norad.to_string(),
                Dest::Depot => "depot".into(),
                Dest::Launch => "launch".into(),
            };
            let l = format!("{from} → {to}");
            from = to;
            l
        })
        .collect()
}

/// The horizon line (when there is one) and what the bar colours mean.
fn timeline_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    horizon: f64,
    rows: usize,
    depot: bool,
) -> std::result::Result<(), String> {
    if horizon.is_finite() {
        chart
            .draw_series([PathElement::new(
                vec![(horizon, -0.5), (horizon, rows.max(1) as f64 - 0.5)],
                RED.stroke_width(2),
            )])
            .drawn()?
            .label("horizon")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], RED.stroke_width(2)));
    }
    let mut keys = vec![
        ("wait", WAIT_C),
        ("flight", viridis(0.5)),
        ("service", SERVICE_C),
    ];
    if depot {
        keys.push(("depot", DEPOT_C));
    }
    for (name, c) in keys {
        chart
            .draw_series([Rectangle::new([(0.0, 0.0), (0.0, 0.0)], c.filled())])
            .drawn()?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
    }
    legend_sized(chart, SeriesLabelPosition::UpperRight, 13, 0.9)
}
