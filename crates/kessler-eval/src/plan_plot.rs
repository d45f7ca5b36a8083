//! One plan as a picture (`kessler plan … --plot FILE.png`), for every kind of problem. A tour:
//! left, its timeline (one row per leg: waiting, flight, service, with each leg's Δv); right,
//! the objects' orbital planes at t0 (RAAN against inclination) with the visiting order drawn
//! through them. A campaign's picture adds the budget (`campaign_plot`).

use std::path::Path;

use kessler_planners::Plan;
use kessler_planners::scenario::Scenario;
use plotters::prelude::*;

use crate::error::Result;
use crate::planes::{Plane, planes_of};
use crate::plot::{Drawn, FONT, Png, draw_png, legend_sized, viridis};

/// The planes of the parking orbit and of every object at t0.
fn planes(scenario: &Scenario) -> Result<(Option<Plane>, Vec<Plane>), String> {
    planes_of(&scenario.oracle().drawn()?)
}

type Area<'a> = Png<'a>;

fn timeline(area: &Area<'_>, scenario: &Scenario, plan: &Plan) -> Result<(), String> {
    let err = |e: String| format!("the timeline: {e}");
    let legs: Vec<_> = plan.legs().collect();
    let service = scenario.model().build().service_time_s();
    let n = legs.len();
    let t_end_h = legs
        .last()
        .map_or(1.0, |l| (l.arrive_s + service) / 3600.0)
        .max(0.1);
    let norad = |i: usize| scenario.objects()[i].norad.to_string();
    let labels: Vec<String> = (0..n)
        .map(|k| {
            let from = if k == 0 {
                "parking".to_string()
            } else {
                norad(plan.order[k - 1])
            };
            format!("{from} → {}", norad(plan.order[k]))
        })
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{}: TTR {:.0} s ({:.2} h), Δv {:.3} km/s",
                plan.planner,
                plan.ttr_s(),
                plan.ttr_s() / 3600.0,
                plan.dv_km_s
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(150)
        // Room on the right for the Δv labels.
        .build_cartesian_2d(0.0..t_end_h * 1.16, -0.5..(n as f64 - 0.5))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc("time since t0 [h]")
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
        .map_err(|e| err(e.to_string()))?;
    let wait_c = RGBColor(190, 190, 190);
    let service_c = RGBColor(250, 200, 120);
    for (k, leg) in legs.iter().enumerate() {
        // First leg on top.
        let y = (n - 1 - k) as f64;
        let h = 0.32;
        let bar = |a: f64, b: f64, c: RGBColor| {
            Rectangle::new([(a / 3600.0, y - h), (b / 3600.0, y + h)], c.filled())
        };
        let flight_c = viridis(k as f64 / (n.max(2) - 1) as f64);
        chart
            .draw_series([
                bar(leg.ready_s, leg.depart_s, wait_c),
                bar(leg.depart_s, leg.arrive_s, flight_c),
                bar(leg.arrive_s, leg.arrive_s + service, service_c),
            ])
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series([Text::new(
                format!("Δv {:.3} km/s", leg.dv_km_s),
                ((leg.arrive_s + service) / 3600.0 + t_end_h * 0.01, y + 0.18),
                (FONT, 12),
            )])
            .map_err(|e| err(e.to_string()))?;
    }
    // Legend: what the bar colours mean.
    for (name, c) in [
        ("wait", wait_c),
        ("flight", viridis(0.5)),
        ("service", service_c),
    ] {
        chart
            .draw_series([Rectangle::new([(0.0, 0.0), (0.0, 0.0)], c.filled())])
            .map_err(|e| err(e.to_string()))?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
    }
    legend_sized(&mut chart, SeriesLabelPosition::UpperRight, 13, 0.9).map_err(err)
}

fn plane_map(area: &Area<'_>, scenario: &Scenario, plan: &Plan) -> Result<(), String> {
    let err = |e: String| format!("the orbital planes: {e}");
    let (parking, objects) = planes(scenario)?;
    let mut pts: Vec<(f64, f64)> = objects.clone();
    pts.extend(parking);
    let (r_lo, r_hi, i_lo, i_hi) = pts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
    );
    let r_pad = ((r_hi - r_lo) * 0.12).max(0.5);
    let i_pad = ((i_hi - i_lo) * 0.12).max(0.05);
    let mut chart = ChartBuilder::on(area)
        .caption("Orbital planes at t0 and the visiting order", (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (r_lo - r_pad)..(r_hi + r_pad),
            (i_lo - i_pad)..(i_hi + i_pad),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("RAAN [°]")
        .y_desc("inclination [°]")
        .label_style((FONT, 13))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let mut path: Vec<(f64, f64)> = parking.into_iter().collect();
    path.extend(plan.order.iter().map(|&i| objects[i]));
    chart
        .draw_series(LineSeries::new(
            path.clone(),
            BLACK.mix(0.5).stroke_width(1),
        ))
        .map_err(|e| err(e.to_string()))?;
    let n = plan.order.len();
    for (k, &i) in plan.order.iter().enumerate() {
        let p = objects[i];
        let c = viridis(k as f64 / (n.max(2) - 1) as f64);
        chart
            .draw_series([
                Circle::new(p, 7, c.filled()),
                Circle::new(p, 7, BLACK.stroke_width(1)),
            ])
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series([EmptyElement::at(p)
                + Text::new(
                    format!("{} · {}", k + 1, scenario.objects()[i].norad),
                    (10, -6),
                    (FONT, 12).into_font().color(&BLACK),
                )])
            .map_err(|e| err(e.to_string()))?;
    }
    if let Some(p) = parking {
        chart
            .draw_series([TriangleMarker::new(p, 9, RGBColor(200, 40, 40).filled())])
            .map_err(|e| err(e.to_string()))?
            .label("parking orbit (start)")
            .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, RGBColor(200, 40, 40).filled()));
        legend_sized(&mut chart, SeriesLabelPosition::UpperRight, 13, 0.9).map_err(err)?;
    }
    Ok(())
}

/// Draws `plan` of `scenario` into `path` (PNG), whatever the problem. A tour: its timeline
/// and the objects' planes with the visiting order. A campaign: its timeline, its Δv against
/// the budget, and the candidates' planes with the visited ones in order.
pub fn plot_plan(path: &Path, scenario: &Scenario, plan: &Plan) -> Result<()> {
    if !scenario.objective().visits_all() {
        return crate::campaign_plot::plot_campaign(path, scenario, plan);
    }
    draw_png(path, (1500, 650), |root| {
        let (left, right) = root.split_horizontally(900);
        timeline(&left, scenario, plan)?;
        plane_map(&right, scenario, plan)
    })
}
