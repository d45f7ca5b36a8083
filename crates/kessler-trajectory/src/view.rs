//! `kessler view`: one self-contained HTML file that shows plans in 3D, in a browser, from disk
//! and with no network. The page (assets/view/) is three.js (vendored, MIT, its licence
//! kept in the file) and the viewer's own script; this module writes the data it draws.
//!
//! What the page gets (a JSON block, `VIEW_FORMAT`): every body's state every `step_s`
//! seconds (the candidates', the parking orbit's, the depot's), and per plan its legs with the
//! state just after each first burn. The page places a body by a two-body step from its
//! nearest sample, and the chaser on a leg by a two-body step from the departure: the arc
//! kessler flew, to the metre. The sample step grows with the scenario so that a 50-object,
//! 7-day campaign stays near 1.5 MB in all; docs/viewer.md states the display's error.

use kessler_orbits::StateVector;
use kessler_orbits::constants::MU_EARTH_KM3_S2;
use kessler_orbits::elements::KeplerElements;
use kessler_orbits::frames::gmst_rad;
use kessler_orbits::time::{add_seconds, format_utc};
use kessler_planners::scenario::Scenario;
use kessler_planners::{Dest, Flight, Problem};
use kessler_transfers::oracle::Origin;
use serde_json::{Value, json};

use crate::trajectory::{SegmentKind, Trajectory, TrajectoryError, origin_name, state_of};

/// A page of every given plan of one scenario (evaluate's and reproduce's view per setting):
/// each (planner, stops) re-flown on `scenario`. Plans that do not fly are left out.
pub fn stops_view_html(
    scenario: &Scenario,
    plans: &[(String, Vec<kessler_planners::Dest>)],
    title: &str,
) -> Result<Option<String>, TrajectoryError> {
    let Ok(problem) = scenario.problem() else {
        return Ok(None);
    };
    let mut flights = Vec::new();
    for (planner, stops) in plans {
        if let Some(flight) = Some(stops)
            .filter(|s| !s.is_empty())
            .and_then(|s| problem.fly(s, true).ok())
        {
            flights.push((planner.clone(), flight));
        }
    }
    if flights.is_empty() {
        return Ok(None);
    }
    let plans: Vec<ViewPlan> = flights
        .iter()
        .map(|(planner, flight)| ViewPlan { planner, flight })
        .collect();
    view_html(scenario, &problem, &plans, title).map(Some)
}

/// The version of the page's data block.
pub const VIEW_FORMAT: u32 = 1;
/// The three.js build the page embeds (scripts/vendor-three.sh makes it).
const THREE_JS: &str = include_str!("../assets/view/three.view.min.js");
const THREE_LICENSE: &str = include_str!("../assets/view/THREE-LICENSE");
const VIEWER_JS: &str = include_str!("../assets/view/viewer.js");
const VIEWER_CSS: &str = include_str!("../assets/view/viewer.css");
const TEMPLATE: &str = include_str!("../assets/view/template.html");

/// Body samples in all the page aims at: their spacing is the largest of [`MIN_STEP_S`] and
/// what keeps them under this.
const SAMPLE_BUDGET: f64 = 20_000.0;
/// Finest body sample spacing, s.
pub const MIN_STEP_S: f64 = 600.0;

/// One plan to show: its label and its flight on the view's problem.
#[derive(Debug, Clone, Copy)]
pub struct ViewPlan<'a> {
    pub planner: &'a str,
    pub flight: &'a Flight,
}

/// The page for `plans`, all flown on `problem` (made from `scenario`); `title` heads it.
pub fn view_html(
    scenario: &Scenario,
    problem: &Problem,
    plans: &[ViewPlan],
    title: &str,
) -> Result<String, TrajectoryError> {
    Ok(page_html(
        &view_data(scenario, problem, plans, title)?,
        title,
    ))
}

/// The self-contained page around a data block.
pub(crate) fn page_html(data: &Value, title: &str) -> String {
    // No `<` at all inside the script block: `</script>` would end it and `<!--<script>` would
    // swallow the page's own script. `<` occurs only inside JSON strings, where `\u003c` is it.
    let data = data.to_string().replace('<', "\\u003c");
    let license = THREE_LICENSE.replace("*/", "* /");
    let three =
        format!("/*! three.js r187 (https://threejs.org), vendored:\n{license}*/\n{THREE_JS}");
    let title = escape_html(title);
    fill(
        TEMPLATE,
        &[
            ("TITLE", &title),
            ("CSS", VIEWER_CSS),
            ("THREE", &three),
            ("VIEWER", VIEWER_JS),
            ("DATA", &data),
        ],
    )
}

/// The template with each `{{NAME}}` replaced in one pass, so that no value is searched for
/// another's placeholder.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(open) = rest.find("{{") {
        out.push_str(&rest[..open]);
        let after = &rest[open + 2..];
        match after.find("}}").and_then(|close| {
            let name = &after[..close];
            values
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| (close, *v))
        }) {
            Some((close, value)) => {
                out.push_str(value);
                rest = &after[close + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(crate) fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

pub(crate) fn state_array(s: &StateVector) -> [f64; 6] {
    let r = s.position_km;
    let v = s.velocity_km_s;
    [
        round(r.x, 3),
        round(r.y, 3),
        round(r.z, 3),
        round(v.x, 6),
        round(v.y, 6),
        round(v.z, 6),
    ]
}

/// The data block of the page (public for the tests: what the page is given).
pub fn view_data(
    scenario: &Scenario,
    problem: &Problem,
    plans: &[ViewPlan],
    title: &str,
) -> Result<Value, TrajectoryError> {
    let t0 = scenario.t0();
    let trajectories = plans
        .iter()
        .map(|p| Trajectory::new(problem, &p.flight.stops))
        .collect::<Result<Vec<_>, _>>()?;
    let span_s = trajectories
        .iter()
        .map(Trajectory::end_s)
        .fold(0.0, f64::max)
        .max(3600.0);
    let mut bodies: Vec<(Origin, Value)> = vec![(
        Origin::Parking,
        json!({"id": "parking", "name": "parking orbit"}),
    )];
    if problem.depot().is_some() {
        bodies.push((Origin::Depot, json!({"id": "depot", "name": "depot"})));
    }
    for (i, o) in scenario.objects().iter().enumerate() {
        bodies.push((
            Origin::Object(i),
            json!({
                "id": o.norad.to_string(),
                "norad": o.norad,
                "name": o.name.clone().unwrap_or_default(),
                "weight": scenario.weights().get(i).copied().unwrap_or(1.0),
            }),
        ));
    }
    let raw_step = span_s * bodies.len() as f64 / SAMPLE_BUDGET;
    let step_s = (raw_step / 60.0).ceil().max(MIN_STEP_S / 60.0) * 60.0;
    let n = (span_s / step_s).ceil() as usize;
    let track_of = |at: Origin| -> usize {
        bodies
            .iter()
            .position(|(o, _)| *o == at)
            .unwrap_or_default()
    };
    let tracks = bodies
        .iter()
        .map(|(at, meta)| sampled_track(problem, *at, meta, n, step_s))
        .collect::<Result<Vec<_>, _>>()?;
    let plan_data: Vec<Value> = plans
        .iter()
        .zip(&trajectories)
        .map(|(p, traj)| plan_json(problem, &t0, p, traj, &track_of))
        .collect();
    let rules = problem.rules();
    let finite = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    Ok(json!({
        "format": VIEW_FORMAT,
        "title": title,
        "t0_utc": format_utc(&t0),
        "gmst0_rad": gmst_rad(&t0),
        "frame": "TEME",
        "mu_km3_s2": MU_EARTH_KM3_S2,
        "earth_radius_km": 6378.137,
        "objective": rules.objective.name(),
        "candidates": scenario.objects().len(),
        "dv_budget_km_s": finite(rules.dv_budget_km_s),
        "horizon_s": finite(rules.horizon_s),
        "span_s": span_s,
        "step_s": step_s,
        "samples": n + 1,
        "tracks": tracks,
        "plans": plan_data,
    }))
}

/// A body's track: its states every `step_s` from t0 (`n` steps) and its elements at t0.
fn sampled_track(
    problem: &Problem,
    at: Origin,
    meta: &Value,
    n: usize,
    step_s: f64,
) -> Result<Value, TrajectoryError> {
    let mut states = Vec::with_capacity(6 * (n + 1));
    let mut decayed_s = None;
    let mut s0 = None;
    for k in 0..=n {
        match state_of(problem, at, k as f64 * step_s) {
            Ok(s) => {
                s0.get_or_insert(s);
                states.extend(state_array(&s));
            }
            // A body that decays before the plan ends (SGP4 says where): its track ends
            // there; the page hides it from then on.
            Err(_) if k > 0 => {
                decayed_s = Some(k as f64 * step_s);
                break;
            }
            Err(e) => return Err(e),
        }
    }
    let mut meta = meta.clone();
    if let Value::Object(m) = &mut meta {
        if let Some(d) = decayed_s {
            m.insert("decayed_s".into(), json!(d));
        }
        // The elements at t0, from the first sample (unrounded).
        if let Some(el) = s0.and_then(|s| elements_json(&s)) {
            m.insert("elements".into(), el);
        }
        m.insert("states".into(), json!(states));
    }
    Ok(meta)
}

/// The osculating elements of a state, as the page's info panel shows them.
pub(crate) fn elements_json(s: &StateVector) -> Option<Value> {
    let el = KeplerElements::from_state(s, MU_EARTH_KM3_S2).ok()?;
    let a = el.semi_major_axis_km;
    let e = el.eccentricity;
    Some(json!({
        "a_km": round(a, 3),
        "e": round(e, 6),
        "i_deg": round(el.inclination_rad.to_degrees(), 4),
        "raan_deg": round(el.raan_rad.to_degrees(), 4),
        "argp_deg": round(el.arg_periapsis_rad.to_degrees(), 4),
        "perigee_alt_km": round(a * (1.0 - e) - 6378.137, 1),
        "apogee_alt_km": round(a * (1.0 + e) - 6378.137, 1),
    }))
}

/// A UTC instant `s` after `t0`, as the page prints it.
pub(crate) fn utc_after(t0: &chrono::DateTime<chrono::Utc>, s: f64) -> String {
    add_seconds(t0, s)
        .map(|t| format_utc(&t))
        .unwrap_or_default()
}

/// One plan's legs and segments as the page draws them.
fn plan_json(
    problem: &Problem,
    t0: &chrono::DateTime<chrono::Utc>,
    p: &ViewPlan,
    traj: &Trajectory,
    track_of: &dyn Fn(Origin) -> usize,
) -> Value {
    let utc = |s: f64| utc_after(t0, s);
    let mut legs = Vec::with_capacity(p.flight.stops.len());
    let mut at = Origin::Parking;
    let mut prev_arrive = 0.0;
    // The path already holds each leg's state after its first burn, in leg order.
    let departs = traj.segments().iter().filter_map(|s| s.depart());
    for ((dest, leg), dep) in p.flight.stops.iter().zip(departs) {
        legs.push(json!({
            "from": origin_name(problem, at),
            "to": origin_name(problem, dest.origin()),
            "from_track": track_of(at),
            "to_track": track_of(dest.origin()),
            "refuel": matches!(dest, Dest::Depot),
            "previous_arrive_s": prev_arrive,
            "ready_s": leg.ready_s,
            "depart_s": leg.depart_s,
            "arrive_s": leg.arrive_s,
            "depart_utc": utc(leg.depart_s),
            "arrive_utc": utc(leg.arrive_s),
            "wait_s": leg.wait_s,
            "tof_s": leg.tof_s,
            "revs": leg.revs,
            "dv_km_s": leg.dv_km_s,
            "dv_depart_km_s": leg.dv_depart_km_s.length(),
            "dv_arrive_km_s": leg.dv_arrive_km_s.length(),
            // Full precision: a metre of rounding grows to a kilometre over a day of arc.
            "depart_state": [dep.position_km.x, dep.position_km.y, dep.position_km.z,
                dep.velocity_km_s.x, dep.velocity_km_s.y, dep.velocity_km_s.z],
        }));
        at = dest.origin();
        prev_arrive = leg.arrive_s;
    }
    let segments: Vec<Value> = traj
        .segments()
        .iter()
        .map(|s| {
            json!({
                "kind": s.kind.name(),
                "start_s": s.start_s,
                "end_s": s.end_s,
                "track": if s.kind == SegmentKind::Leg { Value::Null } else { json!(track_of(s.at)) },
                "leg": s.leg,
            })
        })
        .collect();
    let f = p.flight;
    json!({
        "planner": p.planner,
        "visits": f.visits,
        "refuels": f.refuels,
        "total_dv_km_s": f.dv_km_s,
        "weight": f.weight,
        "end_s": f.end_s,
        "end_utc": utc(f.end_s),
        "legs": legs,
        "segments": segments,
        "final_track": track_of(at),
    })
}
