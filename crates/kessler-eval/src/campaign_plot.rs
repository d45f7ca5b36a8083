//! A campaign plan as a picture (`kessler plan … --plot FILE.png` on a campaign scenario).
//! Top left, the timeline of stops (wait, flight, service or refuel, each leg's Δv); bottom
//! left, the Δv spent since the last refuel against the budget, and in all, over time; right,
//! every candidate's orbital plane at t0 (RAAN against inclination), the visited ones coloured
//! in visiting order, with the parking orbit and the depot.

use kessler_planners::Dest;
use kessler_planners::campaign::{Campaign, CampaignPlan};
use kessler_planners::scenario::Scenario;
use kessler_transfers::Origin;
use plotters::prelude::*;

use crate::planes::{Plane, plane_of, planes_of};
use crate::plot::{Drawn, FONT, Png, draw_png, legend_sized, viridis};

/// Draws a campaign `plan` of `scenario` into `path` (PNG): its timeline, its Δv against the
/// budget, and the candidates' planes with the visited ones in order.
pub(crate) fn plot_campaign(
    path: &std::path::Path,
    scenario: &Scenario,
    plan: &CampaignPlan,
) -> crate::error::Result<()> {
    let campaign = scenario
        .problem()
        .map_err(|e| crate::EvalError::plot(path, e.to_string()))?;
    draw_png(path, (1600, 900), |root| {
        let (left, right) = root.split_horizontally(900);
        let (top, bottom) = left.split_vertically(540);
        timeline(&top, scenario, &plan.planner, plan)?;
        budget(&bottom, scenario, plan)?;
        candidates_map(&right, &campaign, plan)
    })
}

const DEPOT_C: RGBColor = RGBColor(30, 110, 200);
const PARKING_C: RGBColor = RGBColor(200, 40, 40);

fn stop_name(scenario: &Scenario, d: Dest) -> String {
    match d {
        Dest::Object(i) => scenario.objects()[i].norad.to_string(),
        Dest::Depot => "depot".into(),
    }
}

pub(crate) fn timeline(
    area: &Png<'_>,
    scenario: &Scenario,
    label: &str,
    plan: &CampaignPlan,
) -> Result<(), String> {
    let err = |e: String| format!("the timeline: {e}");
    let m = *scenario.mission();
    let n = plan.stops.len();
    let horizon_d = m.horizon_s / 86_400.0;
    let mut from = "parking".to_string();
    let labels: Vec<String> = plan
        .stops
        .iter()
        .map(|(d, _)| {
            let to = stop_name(scenario, *d);
            let l = format!("{from} → {to}");
            from = to;
            l
        })
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{label}: {} of {} visited, Δv {:.3} km/s, last arrival {:.2} d",
                plan.visits,
                scenario.objects().len(),
                plan.dv_km_s,
                plan.end_s / 86_400.0
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(140)
        .build_cartesian_2d(0.0..horizon_d * 1.14, -0.5..(n.max(1) as f64 - 0.5))
        .drawn()
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc("time since t0 [days]")
        .y_labels(n.max(1))
        .y_label_formatter(&|y| {
            let k = y.round();
            if (y - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < n {
                labels[n - 1 - k as usize].clone()
            } else {
                String::new()
            }
        })
        .label_style((FONT, 12))
        .draw()
        .drawn()
        .map_err(err)?;
    let wait_c = RGBColor(190, 190, 190);
    let service_c = RGBColor(250, 200, 120);
    let day = 86_400.0;
    for (k, (d, leg)) in plan.stops.iter().enumerate() {
        let y = (n - 1 - k) as f64;
        let h = 0.32;
        let bar = |a: f64, b: f64, c: RGBColor| {
            Rectangle::new([(a / day, y - h), (b / day, y + h)], c.filled())
        };
        let (after_s, after_c, flight_c) = match d {
            Dest::Object(_) => (
                m.service_s,
                service_c,
                viridis(k as f64 / (n.max(2) - 1) as f64),
            ),
            Dest::Depot => (m.refuel.map_or(0.0, |r| r.refuel_s), DEPOT_C, DEPOT_C),
        };
        chart
            .draw_series([
                bar(leg.ready_s, leg.depart_s, wait_c),
                bar(leg.depart_s, leg.arrive_s, flight_c),
                bar(leg.arrive_s, leg.arrive_s + after_s, after_c),
            ])
            .drawn()
            .map_err(err)?;
        chart
            .draw_series([Text::new(
                format!("{:.3} km/s", leg.dv_km_s),
                ((leg.arrive_s + after_s) / day + horizon_d * 0.01, y + 0.18),
                (FONT, 11),
            )])
            .drawn()
            .map_err(err)?;
    }
    chart
        .draw_series([PathElement::new(
            vec![(horizon_d, -0.5), (horizon_d, n.max(1) as f64 - 0.5)],
            RED.stroke_width(2),
        )])
        .drawn()
        .map_err(err)?
        .label("horizon")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], RED.stroke_width(2)));
    for (name, c) in [
        ("wait", wait_c),
        ("flight", viridis(0.5)),
        ("service", service_c),
        ("depot", DEPOT_C),
    ] {
        chart
            .draw_series([Rectangle::new([(0.0, 0.0), (0.0, 0.0)], c.filled())])
            .drawn()
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
    }
    legend_sized(&mut chart, SeriesLabelPosition::UpperRight, 12, 0.9).map_err(err)
}

pub(crate) fn budget(
    area: &Png<'_>,
    scenario: &Scenario,
    plan: &CampaignPlan,
) -> Result<(), String> {
    let err = |e: String| format!("the Δv chart: {e}");
    let m = *scenario.mission();
    let day = 86_400.0;
    // Step curves: Δv is spent at each leg's burns (drawn at the arrival for simplicity of
    // reading: the leg's total), reset by a refuel.
    let mut since = vec![(0.0, 0.0)];
    let mut total = vec![(0.0, 0.0)];
    let (mut s, mut t) = (0.0, 0.0);
    for (d, leg) in &plan.stops {
        let x = leg.arrive_s / day;
        since.push((x, s));
        total.push((x, t));
        s += leg.dv_km_s;
        t += leg.dv_km_s;
        since.push((x, s));
        total.push((x, t));
        if *d == Dest::Depot {
            s = 0.0;
            since.push((x, s));
        }
    }
    let horizon_d = m.horizon_s / day;
    since.push((horizon_d, s));
    total.push((horizon_d, t));
    let y_max = (t.max(m.dv_budget_km_s) * 1.1).max(0.1);
    let mut chart = ChartBuilder::on(area)
        .caption("Δv against the budget", (FONT, 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..horizon_d * 1.14, 0.0..y_max)
        .drawn()
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time since t0 [days]")
        .y_desc("Δv [km/s]")
        .label_style((FONT, 12))
        .draw()
        .drawn()
        .map_err(err)?;
    chart
        .draw_series([PathElement::new(
            vec![(0.0, m.dv_budget_km_s), (horizon_d, m.dv_budget_km_s)],
            RED.stroke_width(2),
        )])
        .drawn()
        .map_err(err)?
        .label(format!("budget {} km/s", m.dv_budget_km_s))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], RED.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(since, BLUE.stroke_width(2)))
        .drawn()
        .map_err(err)?
        .label("since the last refuel")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLUE.stroke_width(2)));
    if plan.refuels > 0 {
        chart
            .draw_series(LineSeries::new(total, BLACK.mix(0.6).stroke_width(1)))
            .drawn()
            .map_err(err)?
            .label("in all")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLACK.stroke_width(1)));
    }
    legend_sized(&mut chart, SeriesLabelPosition::LowerRight, 12, 0.9).map_err(err)
}

pub(crate) fn candidates_map(
    area: &Png<'_>,
    campaign: &Campaign,
    plan: &CampaignPlan,
) -> Result<(), String> {
    let err = |e: String| format!("the orbital planes: {e}");
    let oracle = campaign.oracle();
    let (parking, objects) = planes_of(oracle)?;
    let depot: Option<Plane> = oracle
        .depot()
        .and_then(|_| plane_of(oracle, Origin::Depot).ok());
    let mut pts = objects.clone();
    pts.extend(parking);
    pts.extend(depot);
    let (r_lo, r_hi, i_lo, i_hi) = pts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
    );
    let r_pad = ((r_hi - r_lo) * 0.08).max(0.5);
    let i_pad = ((i_hi - i_lo) * 0.08).max(0.05);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "Candidates' planes at t0: {} visited of {}",
                plan.visits,
                objects.len()
            ),
            (FONT, 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (r_lo - r_pad)..(r_hi + r_pad),
            (i_lo - i_pad)..(i_hi + i_pad),
        )
        .drawn()
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("RAAN [°]")
        .y_desc("inclination [°]")
        .label_style((FONT, 13))
        .draw()
        .drawn()
        .map_err(err)?;
    let grey = RGBColor(150, 150, 150);
    chart
        .draw_series(
            objects
                .iter()
                .enumerate()
                .filter(|(i, _)| !plan.order.contains(i))
                .map(|(_, p)| Circle::new(*p, 4, grey.filled())),
        )
        .drawn()
        .map_err(err)?
        .label("not visited")
        .legend(move |(x, y)| Circle::new((x + 7, y), 4, grey.filled()));
    let mut path: Vec<Plane> = parking.into_iter().collect();
    for (d, _) in &plan.stops {
        match d {
            Dest::Object(i) => path.push(objects[*i]),
            Dest::Depot => path.extend(depot),
        }
    }
    chart
        .draw_series(LineSeries::new(path, BLACK.mix(0.5).stroke_width(1)))
        .drawn()
        .map_err(err)?;
    let n = plan.order.len();
    for (k, &i) in plan.order.iter().enumerate() {
        let p = objects[i];
        let c = viridis(k as f64 / (n.max(2) - 1) as f64);
        chart
            .draw_series([
                Circle::new(p, 7, c.filled()),
                Circle::new(p, 7, BLACK.stroke_width(1)),
            ])
            .drawn()
            .map_err(err)?;
        chart
            .draw_series([EmptyElement::at(p)
                + Text::new(
                    format!("{}", k + 1),
                    (9, -6),
                    (FONT, 12).into_font().color(&BLACK),
                )])
            .drawn()
            .map_err(err)?;
    }
    if let Some(p) = parking {
        chart
            .draw_series([TriangleMarker::new(p, 9, PARKING_C.filled())])
            .drawn()
            .map_err(err)?
            .label("parking orbit (start)")
            .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, PARKING_C.filled()));
    }
    if let Some(p) = depot {
        chart
            .draw_series([Cross::new(p, 8, DEPOT_C.stroke_width(3))])
            .drawn()
            .map_err(err)?
            .label("depot")
            .legend(|(x, y)| Cross::new((x + 7, y), 5, DEPOT_C.stroke_width(2)));
    }
    legend_sized(&mut chart, SeriesLabelPosition::UpperRight, 13, 0.9).map_err(err)
}
