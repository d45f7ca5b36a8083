//! The part of a plan's picture only a budget has (`plan_plot.rs` draws the rest): the Δv
//! spent since the last refuel against the budget, and in all, over time.

use kessler_planners::{Dest, Plan, Problem};
use plotters::prelude::*;

use crate::plot::{Drawn, FONT, Png, legend_sized};

/// The Δv spent since the last refuel against the budget, and in all, over time.
pub(crate) fn budget(area: &Png<'_>, problem: &Problem, plan: &Plan) -> Result<(), String> {
    let err = |e: String| format!("the Δv chart: {e}");
    let m = *problem.rules();
    let day = 86_400.0;
    // Step curves: Δv is spent at each leg's burns (drawn at the arrival for simplicity of
    // reading: the leg's total), reset by a refuel.
    let mut since = vec![(0.0, 0.0)];
    let mut total = vec![(0.0, 0.0)];
    let (mut s, mut t) = (0.0_f64, 0.0_f64);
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
