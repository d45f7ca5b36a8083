//! `kessler view` of a fleet: the same page as a tour's, drawing every mission of a campaign.
//!
//! What differs from a tour's data block (`"kind": "fleet"`):
//! - the targets move on their secular-J2 mean elements (GTOC9's debris model), so each track
//!   carries those elements and their rates, and the page moves them exactly as kessler does
//!   (a catalogue target's SGP4 motion is drawn on its mean elements: a picture, not the
//!   ephemeris; docs/viewer.md);
//! - a spacecraft flies under Kepler + J2 between impulses, so each leg segment carries its
//!   flown states, sampled evenly, and the page steps two-body from the nearest one (the
//!   display's error stays under a few km at the sample spacing used here);
//! - the plan has `missions` (each spacecraft's targets, span, Δv, m0 and cost) and no
//!   spacecraft flies between two missions.

use kessler_orbits::frames::gmst_rad;
use kessler_orbits::time::format_utc;
use kessler_planners::Problem;
use kessler_planners::fleet::{FleetProblem, TargetMotion};
use kessler_transfers::oracle::Origin;
use serde_json::{Value, json};

use crate::trajectory::{MissionEvent, SegmentKind, Trajectory, TrajectoryError, origin_name};
use crate::view::{VIEW_FORMAT, elements_json, page_html, round, state_array, utc_after};

/// One fleet plan to show: its label and its missions' events.
#[derive(Debug, Clone, Copy)]
pub struct FleetViewPlan<'a> {
    pub planner: &'a str,
    pub missions: &'a [Vec<MissionEvent>],
}

/// Spacecraft samples in all the page aims at (about 5 MB): their spacing is the largest of
/// [`MIN_CHASER_STEP_S`] and what keeps them under this.
const CHASER_BUDGET: f64 = 60_000.0;
const MIN_CHASER_STEP_S: f64 = 300.0;
/// The orbit lines are redrawn once a day of the slider.
const ORBIT_STEP_S: f64 = 86_400.0;

/// The page of fleet `plans` on a fleet `problem`.
pub fn fleet_view_html(
    problem: &Problem,
    plans: &[FleetViewPlan],
    title: &str,
) -> Result<String, TrajectoryError> {
    Ok(page_html(&fleet_view_data(problem, plans, title)?, title))
}

/// The data block of a fleet page (public for the tests: what the page is given).
pub fn fleet_view_data(
    problem: &Problem,
    plans: &[FleetViewPlan],
    title: &str,
) -> Result<Value, TrajectoryError> {
    let fleet = problem.fleet_problem().ok_or(TrajectoryError::NoState {
        what: "a fleet view".into(),
        t_s: 0.0,
        reason: "the problem is not a fleet (min-cost)".into(),
    })?;
    let t0 = problem.t0();
    let trajectories = plans
        .iter()
        .map(|p| Trajectory::fleet(problem, p.missions))
        .collect::<Result<Vec<_>, _>>()?;
    let span_s = trajectories
        .iter()
        .map(Trajectory::end_s)
        .fold(0.0, f64::max)
        .max(ORBIT_STEP_S);
    let tracks: Vec<Value> = (0..fleet.targets.len())
        .map(|i| target_track(problem, fleet, i))
        .collect::<Result<_, _>>()?;
    let mut plan_data = Vec::with_capacity(plans.len());
    for (p, traj) in plans.iter().zip(&trajectories) {
        plan_data.push(fleet_plan_json(problem, fleet, p, traj)?);
    }
    let samples = (span_s / ORBIT_STEP_S).ceil() as usize + 1;
    Ok(json!({
        "format": VIEW_FORMAT,
        "kind": "fleet",
        "title": title,
        "t0_utc": format_utc(&t0),
        "gmst0_rad": gmst_rad(&t0),
        "frame": "TEME",
        "mu_km3_s2": fleet.model.mu_km3_s2,
        "earth_radius_km": fleet.model.r_eq_km,
        "objective": problem.rules().objective.name(),
        "candidates": fleet.targets.len(),
        "dv_budget_km_s": Value::Null,
        "horizon_s": problem.rules().horizon_s,
        "span_s": span_s,
        "step_s": ORBIT_STEP_S,
        "samples": samples,
        "tracks": tracks,
        "plans": plan_data,
    }))
}

/// A target's track: its mean elements at t0 and their secular rates, which the page moves.
fn target_track(
    problem: &Problem,
    fleet: &FleetProblem,
    i: usize,
) -> Result<Value, TrajectoryError> {
    let t = &fleet.targets[i];
    let t0_day = fleet.rules.window_start_day;
    let m = &t.mean;
    let el = m.elements_at(&fleet.model, t0_day);
    let (raan_dot, argp_dot) = fleet.model.secular_rates(m.a_km, m.e, m.i_rad);
    let s0 = crate::trajectory::state_of(problem, Origin::Object(i), 0.0)?;
    let mut track = json!({
        "id": t.id.to_string(),
        "norad": t.id,
        "name": t.name,
        "weight": 1.0,
        "secular": {
            "a_km": m.a_km,
            "e": m.e,
            "i_rad": m.i_rad,
            "raan_rad": el.raan_rad,
            "argp_rad": el.arg_periapsis_rad,
            "m_rad": el.mean_anomaly_rad,
            "raan_dot_rad_s": raan_dot,
            "argp_dot_rad_s": argp_dot,
            "n_rad_s": (fleet.model.mu_km3_s2 / m.a_km.powi(3)).sqrt(),
            // GTOC9's debris move exactly so; a catalogue target is drawn on its mean orbit.
            "exact": matches!(t.motion, TargetMotion::Secular),
        },
        "states": state_array(&s0),
    });
    if let (Some(el), Value::Object(map)) = (elements_json(&s0), &mut track) {
        map.insert("elements".into(), el);
    }
    Ok(track)
}

/// One transfer of a mission, from its events: its targets (problem indices), when the
/// spacecraft reached the first, left it and reached the second (s after t0), and the Δv of
/// its impulses.
struct Transfer {
    from: usize,
    to: usize,
    previous_arrive_s: f64,
    depart_s: f64,
    arrive_s: f64,
    dv_km_s: f64,
    first_km_s: f64,
    last_km_s: f64,
    impulses: usize,
}

/// A mission's transfers: each from the departure (the last event at a target) to the
/// rendezvous with the next target.
fn transfers(events: &[MissionEvent]) -> Vec<Transfer> {
    let mut out = Vec::new();
    let Some(mut at) = events.first().and_then(|e| e.object) else {
        return out;
    };
    let mut j = 0;
    while let Some(m) = (j + 1..events.len()).find(|&m| events[m].object.is_some_and(|i| i != at)) {
        let d = (j..m)
            .rev()
            .find(|&d| events[d].object == Some(at))
            .unwrap_or(j);
        let dv: Vec<f64> = events[d..=m].iter().map(|e| e.dv_km_s.length()).collect();
        let to = events[m].object.unwrap_or(at);
        out.push(Transfer {
            from: at,
            to,
            previous_arrive_s: events[j].t_s,
            depart_s: events[d].t_s,
            arrive_s: events[m].t_s,
            dv_km_s: dv.iter().sum(),
            first_km_s: dv[0],
            last_km_s: dv[dv.len() - 1],
            impulses: dv.iter().filter(|&&x| x > 0.0).count(),
        });
        at = to;
        j = m;
    }
    out
}

/// One fleet plan as the page draws it: its legs (transfers), its segments (leg pieces with
/// their flown samples), its missions.
fn fleet_plan_json(
    problem: &Problem,
    fleet: &FleetProblem,
    p: &FleetViewPlan,
    traj: &Trajectory,
) -> Result<Value, TrajectoryError> {
    let t0 = problem.t0();
    let utc = |s: f64| utc_after(&t0, s);
    let flying: f64 = traj
        .segments()
        .iter()
        .filter(|s| s.kind == SegmentKind::Leg)
        .map(|s| s.end_s - s.start_s)
        .sum();
    let step_s = ((flying / CHASER_BUDGET / 60.0).ceil() * 60.0).max(MIN_CHASER_STEP_S);
    let segments = segments_json(traj, step_s)?;
    let transfer_list: Vec<Vec<Transfer>> = p.missions.iter().map(|m| transfers(m)).collect();
    let legs = legs_json(problem, &transfer_list);
    let missions = missions_json(problem, fleet, p, traj, &transfer_list);
    let total_dv: f64 = transfer_list.iter().flatten().map(|t| t.dv_km_s).sum();
    let cost: Option<f64> = missions
        .iter()
        .map(|m| m["cost_meur"].as_f64())
        .sum::<Option<f64>>();
    let visits = p.missions.iter().map(|m| visited(m).len()).sum::<usize>();
    let end_s = traj.end_s();
    let final_track = traj
        .segments()
        .last()
        .map_or(0, |s| object_track(s.to.map_or(s.at, |d| d.origin())));
    Ok(json!({
        "planner": p.planner,
        "visits": visits,
        "refuels": 0,
        "total_dv_km_s": total_dv,
        "weight": visits as f64,
        "cost_meur": cost.map(|c| round(c, 6)),
        "end_s": end_s,
        "end_utc": utc(end_s),
        "legs": legs,
        "segments": segments,
        "missions": missions,
        "final_track": final_track,
        "sample_step_s": step_s,
    }))
}

/// Every target of a fleet is a track, in the problem's order.
fn object_track(at: Origin) -> usize {
    match at {
        Origin::Object(i) => i,
        _ => 0,
    }
}

/// The targets a mission meets, in order.
fn visited(events: &[MissionEvent]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    for i in events.iter().filter_map(|e| e.object) {
        if out.last() != Some(&i) {
            out.push(i);
        }
    }
    out
}

/// Each mission's targets, span, Δv, and (where the spacecraft carries the propellant) its
/// launch mass and cost by the problem's rules.
fn missions_json(
    problem: &Problem,
    fleet: &FleetProblem,
    p: &FleetViewPlan,
    traj: &Trajectory,
    transfer_list: &[Vec<Transfer>],
) -> Vec<Value> {
    p.missions
        .iter()
        .enumerate()
        .map(|(k, events)| {
            let mine = traj.segments().iter().filter(|s| s.spacecraft == k);
            let start_s = mine.clone().map(|s| s.start_s).fold(f64::INFINITY, f64::min);
            let end_s = mine.map(|s| s.end_s).fold(f64::NEG_INFINITY, f64::max);
            let dvs: Vec<f64> = transfer_list[k].iter().map(|t| t.dv_km_s).collect();
            let mass = fleet.mass.launch_mass(&dvs).ok();
            let targets: Vec<String> = visited(events)
                .into_iter()
                .map(|i| origin_name(problem, Origin::Object(i)))
                .collect();
            json!({
                "mission": k + 1,
                "targets": targets,
                "start_s": start_s,
                "end_s": end_s,
                "dv_km_s": dvs.iter().sum::<f64>(),
                "m0_kg": mass.as_ref().map(|m| round(m.m0_kg, 6)),
                "cost_meur": mass.map(|m| round(fleet.cost.mission_meur(m.m0_kg, fleet.mass.dry_kg), 6)),
            })
        })
        .collect()
}

/// The segments as the page draws them, each leg piece with its flown states `step_s` apart
/// at most.
fn segments_json(traj: &Trajectory, step_s: f64) -> Result<Vec<Value>, TrajectoryError> {
    let mut segments = Vec::with_capacity(traj.segments().len());
    for seg in traj.segments() {
        let mut v = json!({
            "kind": seg.kind.name(),
            "start_s": seg.start_s,
            "end_s": seg.end_s,
            "track": if seg.kind == SegmentKind::Leg { Value::Null } else { json!(object_track(seg.at)) },
            "leg": seg.leg,
            "spacecraft": seg.spacecraft,
        });
        if seg.kind == SegmentKind::Leg {
            let states: Vec<f64> = traj
                .sample_segment(seg, step_s)?
                .iter()
                .flat_map(|(_, s)| state_array(s))
                .collect();
            if let Value::Object(m) = &mut v {
                m.insert("states".into(), json!(states));
            }
        }
        segments.push(v);
    }
    Ok(segments)
}

/// Each transfer (a leg of the page), mission by mission: its ends, times and Δv.
fn legs_json(problem: &Problem, transfer_list: &[Vec<Transfer>]) -> Vec<Value> {
    let t0 = problem.t0();
    let utc = |s: f64| utc_after(&t0, s);
    let stay_s = problem.rules().service_s;
    let name = |i: usize| origin_name(problem, Origin::Object(i));
    let mut legs = Vec::new();
    for (mission, transfers) in transfer_list.iter().enumerate() {
        for t in transfers {
            let ready_s = (t.previous_arrive_s + stay_s).min(t.depart_s);
            legs.push(json!({
                "from": name(t.from),
                "to": name(t.to),
                "from_track": t.from,
                "to_track": t.to,
                "refuel": false,
                "mission": mission,
                "previous_arrive_s": t.previous_arrive_s,
                "ready_s": ready_s,
                "depart_s": t.depart_s,
                "arrive_s": t.arrive_s,
                "depart_utc": utc(t.depart_s),
                "arrive_utc": utc(t.arrive_s),
                "wait_s": t.depart_s - ready_s,
                "tof_s": t.arrive_s - t.depart_s,
                "revs": Value::Null,
                "impulses": t.impulses,
                "dv_km_s": t.dv_km_s,
                "dv_depart_km_s": t.first_km_s,
                "dv_arrive_km_s": t.last_km_s,
            }));
        }
    }
    legs
}
