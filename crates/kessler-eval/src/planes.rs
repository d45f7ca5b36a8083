//! The orbital planes of a problem's orbits at t0 (RAAN against inclination), and the one
//! chart of them with a plan's path through its stops (tours and campaigns alike).

use kessler_orbits::KeplerElements;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_planners::{Dest, Plan};
use kessler_transfers::{LegOracle, Origin};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::plot::{Drawn, FONT, Png, legend_sized, viridis};

const PARKING_C: RGBColor = RGBColor(200, 40, 40);
pub(crate) const DEPOT_C: RGBColor = RGBColor(30, 110, 200);
/// Above this many visits a marker carries its rank only, not the NORAD id too.
const LABELLED_VISITS: usize = 20;

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// (RAAN °, inclination °) of an orbit.
pub(crate) type Plane = (f64, f64);

/// (RAAN °, inclination °) at t0 of an origin of `oracle`.
pub(crate) fn plane_of(oracle: &LegOracle, o: Origin) -> Result<Plane, String> {
    let s = oracle.direct_track(o).drawn()?.state_at(0.0).drawn()?;
    let el = KeplerElements::from_state(&s, MU_EARTH_KM3_S2).drawn()?;
    Ok((el.raan_rad.to_degrees(), el.inclination_rad.to_degrees()))
}

/// The planes of the parking orbit and of every object of `oracle` at t0.
pub(crate) fn planes_of(oracle: &LegOracle) -> Result<(Option<Plane>, Vec<Plane>), String> {
    let plane = |o: Origin| plane_of(oracle, o);
    let parking = plane(Origin::Parking).ok();
    let objects = (0..oracle.len())
        .map(|i| plane(Origin::Object(i)))
        .collect::<Result<Vec<_>, String>>()?;
    Ok((parking, objects))
}

/// The planes of every object at t0, the unvisited ones grey, the plan's path from the
/// parking orbit through its stops (the depot included), the visited ones numbered in order.
pub(crate) fn plane_map(
    area: &Png<'_>,
    oracle: &LegOracle,
    plan: &Plan,
    caption: &str,
) -> Result<(), String> {
    let err = |e: String| format!("the orbital planes: {e}");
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
    let r_pad = ((r_hi - r_lo) * 0.1).max(0.5);
    let i_pad = ((i_hi - i_lo) * 0.1).max(0.05);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 20))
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
    draw_path(&mut chart, oracle, plan, (&objects, parking, depot)).map_err(err)?;
    draw_orbits(&mut chart, parking, depot).map_err(err)?;
    legend_sized(&mut chart, SeriesLabelPosition::UpperRight, 13, 0.9).map_err(err)
}

/// The unvisited objects, the path through the stops and the visited objects in order.
fn draw_path<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    oracle: &LegOracle,
    plan: &Plan,
    (objects, parking, depot): (&[Plane], Option<Plane>, Option<Plane>),
) -> Result<(), String> {
    let grey = RGBColor(150, 150, 150);
    if plan.order.len() < objects.len() {
        chart
            .draw_series(
                objects
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| !plan.order.contains(i))
                    .map(|(_, p)| Circle::new(*p, 4, grey.filled())),
            )
            .drawn()?
            .label("not visited")
            .legend(move |(x, y)| Circle::new((x + 7, y), 4, grey.filled()));
    }
    let mut path: Vec<Plane> = parking.into_iter().collect();
    for (d, _) in &plan.stops {
        match d {
            Dest::Object(i) => path.push(objects[*i]),
            Dest::Depot => path.extend(depot),
            Dest::Launch => {}
        }
    }
    chart
        .draw_series(LineSeries::new(path, BLACK.mix(0.5).stroke_width(1)))
        .drawn()?;
    let n = plan.order.len();
    for (k, &i) in plan.order.iter().enumerate() {
        let p = objects[i];
        let c = viridis(k as f64 / (n.max(2) - 1) as f64);
        chart
            .draw_series([
                Circle::new(p, 7, c.filled()),
                Circle::new(p, 7, BLACK.stroke_width(1)),
            ])
            .drawn()?;
        let label = if n <= LABELLED_VISITS {
            format!("{} · {}", k + 1, oracle.objects()[i].norad)
        } else {
            format!("{}", k + 1)
        };
        chart
            .draw_series([EmptyElement::at(p)
                + Text::new(label, (10, -6), (FONT, 12).into_font().color(&BLACK))])
            .drawn()?;
    }
    Ok(())
}

/// The parking orbit (the start) and the depot.
fn draw_orbits<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    parking: Option<Plane>,
    depot: Option<Plane>,
) -> Result<(), String> {
    if let Some(p) = parking {
        chart
            .draw_series([TriangleMarker::new(p, 9, PARKING_C.filled())])
            .drawn()?
            .label("parking orbit (start)")
            .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, PARKING_C.filled()));
    }
    if let Some(p) = depot {
        chart
            .draw_series([Cross::new(p, 8, DEPOT_C.stroke_width(3))])
            .drawn()?
            .label("depot")
            .legend(|(x, y)| Cross::new((x + 7, y), 5, DEPOT_C.stroke_width(2)));
    }
    Ok(())
}
