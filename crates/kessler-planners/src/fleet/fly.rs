//! A fleet as a [`Problem`] (objective `min-cost`): its targets are the problem's objects (each
//! with its own track: secular J2 for GTOC9's debris, SGP4 for a catalogue's), its legs are
//! GTOC9's drift legs, and a plan is a list of stops in which each mission begins with a
//! [`Dest::Launch`].
//!
//! [`Problem::fly_fleet`] is a fleet's `fly`: it flies a stop list with its rendezvous epochs
//! (and each final arc's revolutions) under every mission rule and prices it, as
//! [`Problem::fly`] does a tour. A planner's plan is built from the missions it flew
//! ([`flight_of`]); `kessler score` re-flies its stops, whose epochs pass through seconds after
//! t0, so the two agree to rounding (the tests hold them within 1e-6 MEUR).

use std::sync::Arc;

use rayon::prelude::*;

use kessler_orbits::StateVector;
use kessler_orbits::j2::J2Model;
use kessler_orbits::parking::ParkingOrbit;
use kessler_transfers::drift_leg::{DriftLeg, DriftLegOptions};
use kessler_transfers::impulse_nlp::optimised_drift_leg;
use kessler_transfers::oracle::{OracleError, OracleObject};
use kessler_transfers::track::{TabulatedTrack, Track};
use kessler_transfers::{Branch, DriftModel, Leg, LegOracle};

use super::problem::{FleetProblem, FleetTarget, utc_of_day};
use super::realize::FlownMission;
use crate::objective::Objective;
use crate::problem::{Dest, Flight, FlyError, MissionCost, Problem, Rules};

/// A fleet target seen from the problem's `t0` (its window's start), seconds after it.
struct TargetTrack {
    target: FleetTarget,
    model: J2Model,
    t0_day: f64,
}

impl Track for TargetTrack {
    fn state_at(&self, t_s: f64) -> Result<StateVector, kessler_orbits::PropagationError> {
        if !t_s.is_finite() {
            return Err(kessler_orbits::PropagationError::TimeOutOfRange);
        }
        Ok(self
            .target
            .state_at_day(&self.model, self.t0_day + t_s / DAY_S))
    }
}

/// The rules of a fleet's [`Problem`] (`min-cost`): no Δv budget, the window as the horizon
/// (t0 at its start), the stay as the service time.
pub fn fleet_rules(fleet: &FleetProblem) -> Rules {
    let r = &fleet.rules;
    Rules {
        objective: Objective::MinCost,
        dv_budget_km_s: f64::INFINITY,
        horizon_s: (r.window_end_day - r.window_start_day) * DAY_S,
        service_s: r.stay_days * DAY_S,
        refuel: None,
    }
}

/// One stop of a fleet plan as given to [`Problem::fly_fleet`]: where, when (the rendezvous
/// epoch, s after t0; a launch's is its mission's first rendezvous) and, for a transfer, the
/// final arc's complete revolutions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetStop {
    pub dest: Dest,
    pub arrive_s: f64,
    pub revs: u32,
}

const DAY_S: f64 = 86_400.0;

impl Problem {
    /// The `min-cost` problem of a fleet: every target removed, missions one after another,
    /// t0 at the window's start.
    pub fn fleet(fleet: FleetProblem) -> Result<Self, OracleError> {
        let t0_day = fleet.rules.window_start_day;
        let t0 = utc_of_day(t0_day);
        let objects: Vec<OracleObject> = fleet
            .targets
            .iter()
            .map(|t| OracleObject {
                norad: t.id,
                name: Some(t.name.clone()),
                track: TabulatedTrack::of(Box::new(TargetTrack {
                    target: t.clone(),
                    model: fleet.model,
                    t0_day,
                })),
            })
            .collect();
        // A fleet has no parking orbit (each launch reaches its first target); the first
        // target's plane stands in where a picture wants one.
        let parking = fleet.targets.first().map_or(
            ParkingOrbit {
                alt_km: 700.0,
                inc_deg: 98.0,
                raan_deg: 0.0,
                u_deg: 0.0,
            },
            |t| ParkingOrbit {
                alt_km: t.mean.a_km - fleet.model.r_eq_km,
                inc_deg: t.mean.i_rad.to_degrees(),
                raan_deg: t.mean.raan_rad.to_degrees().rem_euclid(360.0),
                u_deg: 0.0,
            },
        );
        let r = &fleet.rules;
        let model = DriftModel {
            max_leg_s: r.max_rendezvous_gap_days * DAY_S,
            stay_s: r.stay_days * DAY_S,
        };
        let oracle = LegOracle::with_objects(t0, parking, objects, Arc::new(model))?;
        let mut problem = Self::new(oracle, fleet_rules(&fleet), Vec::new());
        problem.fleet = Some(Arc::new(fleet));
        Ok(problem)
    }

    /// The fleet's spacecraft, cost, rules and targets' mean elements (`min-cost` problems).
    pub fn fleet_problem(&self) -> Option<&FleetProblem> {
        self.fleet.as_deref()
    }

    /// Flies a fleet plan: every mission from its launch, each transfer a drift leg between
    /// the given rendezvous epochs with its final arc's revolutions, under every mission rule
    /// (each target once, the stay, the rendezvous and mission gaps, the window, the
    /// propellant); every target must be removed unless `partial`.
    pub fn fly_fleet(&self, stops: &[FleetStop], partial: bool) -> Result<Flight, FlyError> {
        let flown = self.fly_fleet_missions(stops)?;
        let flight = flight_of(self, &flown);
        if !partial && flight.visits < self.len() {
            return Err(FlyError::Incomplete {
                visited: flight.visits,
                objects: self.len(),
                objective: Objective::MinCost,
            });
        }
        Ok(flight)
    }
}

impl Problem {
    /// The missions of a fleet plan, flown as [`Problem::fly_fleet`] flies them (every rule
    /// but completeness): each with its drift legs' impulses, for a picture or an export.
    pub fn fly_fleet_missions(&self, stops: &[FleetStop]) -> Result<Vec<FlownMission>, FlyError> {
        let fleet = self
            .fleet_problem()
            .ok_or_else(|| FlyError::Fleet("the problem is not a fleet (min-cost)".into()))?;
        let missions = split_missions(self, stops)?;
        let flown: Vec<FlownMission> = missions
            .par_iter()
            .enumerate()
            .map(|(k, m)| fly_given(fleet, m, k))
            .collect::<Result<_, _>>()?;
        check_gaps(fleet, &flown)?;
        Ok(flown)
    }
}

/// A mission as given: targets, rendezvous epochs (days) and final-arc revolutions.
struct GivenMission {
    targets: Vec<usize>,
    arrivals_day: Vec<f64>,
    revs: Vec<u32>,
}

fn split_missions(problem: &Problem, stops: &[FleetStop]) -> Result<Vec<GivenMission>, FlyError> {
    let fleet_err = |k: usize, what: String| FlyError::Fleet(format!("stop {}: {what}", k + 1));
    let t0_day = problem
        .fleet_problem()
        .map_or(0.0, |f| f.rules.window_start_day);
    let mut seen = vec![false; problem.len()];
    let mut missions: Vec<GivenMission> = Vec::new();
    for (k, s) in stops.iter().enumerate() {
        if !s.arrive_s.is_finite() {
            return Err(fleet_err(
                k,
                format!("epoch {} s is not a finite number", s.arrive_s),
            ));
        }
        match s.dest {
            Dest::Launch => missions.push(GivenMission {
                targets: Vec::new(),
                arrivals_day: Vec::new(),
                revs: Vec::new(),
            }),
            Dest::Depot => return Err(fleet_err(k, "a fleet has no depot".into())),
            Dest::Object(i) => {
                if i >= problem.len() {
                    return Err(FlyError::BadIndex {
                        index: i,
                        len: problem.len(),
                    });
                }
                if std::mem::replace(&mut seen[i], true) {
                    return Err(fleet_err(
                        k,
                        format!("{} is removed twice", problem.dest_name(s.dest)),
                    ));
                }
                let m = missions
                    .last_mut()
                    .ok_or_else(|| fleet_err(k, "a fleet plan begins with a launch".into()))?;
                m.targets.push(i);
                m.arrivals_day.push(t0_day + s.arrive_s / DAY_S);
                m.revs.push(s.revs);
            }
        }
    }
    if let Some(k) = missions.iter().position(|m| m.targets.is_empty()) {
        return Err(FlyError::Fleet(format!(
            "mission {} is launched to no target",
            k + 1
        )));
    }
    Ok(missions)
}

fn mission_err(k: usize, what: impl std::fmt::Display) -> FlyError {
    FlyError::Fleet(format!("mission {}: {what}", k + 1))
}

/// One mission flown at exactly its given epochs and revolutions, within the window, the stay
/// and the rendezvous gap, and priced.
fn fly_given(fleet: &FleetProblem, m: &GivenMission, k: usize) -> Result<FlownMission, FlyError> {
    let r = &fleet.rules;
    let first = m.arrivals_day[0];
    let last = m.arrivals_day[m.arrivals_day.len() - 1];
    if first < r.window_start_day || last + r.stay_days > r.window_end_day {
        return Err(mission_err(
            k,
            format!(
                "days {first:.3}–{:.3} leave the window [{}, {}]",
                last + r.stay_days,
                r.window_start_day,
                r.window_end_day
            ),
        ));
    }
    let mut legs: Vec<DriftLeg> = Vec::with_capacity(m.targets.len().saturating_sub(1));
    for j in 1..m.targets.len() {
        let (t_prev, t) = (m.arrivals_day[j - 1], m.arrivals_day[j]);
        let gap = t - t_prev;
        if gap.is_nan() || gap < r.stay_days || gap > r.max_rendezvous_gap_days {
            return Err(mission_err(
                k,
                format!(
                    "transfer {j}: {gap:.4} days between rendezvous (the stay is {} d, the most {} d)",
                    r.stay_days, r.max_rendezvous_gap_days
                ),
            ));
        }
        let options = DriftLegOptions {
            final_revs: m.revs[j],
            min_perigee_km: fleet.flight.min_perigee_km.max(r.min_perigee_km),
            ..fleet.flight
        };
        let (a, b) = (
            &fleet.targets[m.targets[j - 1]],
            &fleet.targets[m.targets[j]],
        );
        let leg = optimised_drift_leg(&fleet.model, a, b, t_prev + r.stay_days, t, &options)
            .map_err(|e| mission_err(k, format!("transfer {j} ({} → {}): {e}", a.id, b.id)))?;
        legs.push(leg);
    }
    FlownMission::priced(fleet, m.targets.clone(), m.arrivals_day.clone(), legs)
        .map_err(|e| mission_err(k, e))
}

/// Missions in launch order, each starting a mission gap after the one before ends.
fn check_gaps(fleet: &FleetProblem, missions: &[FlownMission]) -> Result<(), FlyError> {
    let r = &fleet.rules;
    for k in 1..missions.len() {
        let end = missions[k - 1]
            .arrivals_day
            .last()
            .copied()
            .unwrap_or(f64::NAN)
            + r.stay_days;
        let start = missions[k].arrivals_day[0];
        // Missions are never empty (`split_missions`); a NaN still breaks the rule.
        if (start - end).is_nan() || start - end < r.mission_gap_days {
            return Err(mission_err(
                k,
                format!(
                    "starts {:.4} days after mission {} ends (the least is {} d)",
                    start - end,
                    k,
                    r.mission_gap_days
                ),
            ));
        }
    }
    Ok(())
}

/// The stop list, legs and cost of flown missions: each a launch stop, then its targets.
pub fn flight_of(problem: &Problem, missions: &[FlownMission]) -> Flight {
    let t0_day = problem
        .fleet_problem()
        .map_or(0.0, |f| f.rules.window_start_day);
    let stay_s = problem.rules().service_s;
    let s_of = |day: f64| (day - t0_day) * DAY_S;
    let mut flight = problem.start();
    let mut ready = 0.0;
    for m in missions {
        let first = s_of(m.arrivals_day[0]);
        let launch = still_leg(ready, first);
        flight.stops.push((Dest::Launch, launch));
        flight
            .stops
            .push((Dest::Object(m.targets[0]), still_leg(first, first)));
        for (j, leg) in m.legs.iter().enumerate() {
            let ready_s = s_of(m.arrivals_day[j]) + stay_s;
            flight.stops.push((
                Dest::Object(m.targets[j + 1]),
                drift_as_leg(leg, ready_s, t0_day),
            ));
        }
        for &t in &m.targets {
            flight.visited[t] = true;
        }
        let dv_km_s = m.dv_km_s();
        flight.visits += m.targets.len();
        flight.dv_km_s += dv_km_s;
        flight.cost_meur += m.cost_meur;
        let end = s_of(m.arrivals_day[m.arrivals_day.len() - 1]);
        flight.end_s = end;
        ready = end + stay_s;
        flight.missions.push(MissionCost {
            objects: m.targets.clone(),
            arrivals_s: m.arrivals_day.iter().map(|&d| s_of(d)).collect(),
            dv_km_s,
            m0_kg: m.m0_kg,
            cost_meur: m.cost_meur,
        });
    }
    flight.weight = flight.visits as f64;
    flight.ready_s = ready;
    flight.at = flight.stops.last().map_or(flight.at, |(d, _)| d.origin());
    flight
}

/// A leg that moves nothing: a launch (from the previous mission's end to its first
/// rendezvous) or the rendezvous the launch delivers.
fn still_leg(ready_s: f64, at_s: f64) -> Leg {
    Leg {
        ready_s,
        depart_s: at_s,
        arrive_s: at_s,
        tof_s: 0.0,
        wait_s: at_s - ready_s,
        revs: 0,
        branch: Branch::Single,
        dv_depart_km_s: glam::DVec3::ZERO,
        dv_arrive_km_s: glam::DVec3::ZERO,
        dv_km_s: 0.0,
    }
}

/// A drift leg as a [`Leg`]: its first and last impulses, its final arc's revolutions, the Δv
/// of all four impulses.
fn drift_as_leg(leg: &DriftLeg, ready_s: f64, t0_day: f64) -> Leg {
    let depart_s = (leg.depart.epoch_day - t0_day) * DAY_S;
    let arrive_s = (leg.arrive.epoch_day - t0_day) * DAY_S;
    Leg {
        ready_s,
        depart_s,
        arrive_s,
        tof_s: arrive_s - depart_s,
        wait_s: depart_s - ready_s,
        revs: leg.final_revs,
        branch: Branch::Single,
        dv_depart_km_s: leg.depart.dv_km_s,
        dv_arrive_km_s: leg.arrive.dv_km_s,
        dv_km_s: leg.dv_km_s,
    }
}

/// The stops of a flight as [`Problem::fly_fleet`] takes them.
pub fn fleet_stops(stops: &[(Dest, Leg)]) -> Vec<FleetStop> {
    stops
        .iter()
        .map(|(d, l)| FleetStop {
            dest: *d,
            arrive_s: l.arrive_s,
            revs: l.revs,
        })
        .collect()
}

/// One `ID@T/R` token of a fleet's stops as text: (id, rendezvous epoch in s after t0, final
/// arc's complete revolutions); `ID@T` takes `default_revs` when given.
pub fn parse_stop_token(t: &str, default_revs: Option<u32>) -> Result<(u32, f64, u32), String> {
    let bad = || format!("{t:?} is neither `launch` nor ID@SECONDS/REVS");
    let (id, rest) = t.split_once('@').ok_or_else(bad)?;
    let (at, revs) = match (rest.split_once('/'), default_revs) {
        (Some((at, revs)), _) => (at, revs.parse().map_err(|_| bad())?),
        (None, Some(revs)) => (rest, revs),
        (None, None) => return Err(bad()),
    };
    let id = id.parse().map_err(|_| bad())?;
    let at: f64 = at.parse().map_err(|_| bad())?;
    if !at.is_finite() {
        return Err(bad());
    }
    Ok((id, at, revs))
}

/// A fleet's stops as text — `launch` before each mission, then `ID@T/R` per target (a
/// plan's legs' `arrive_s` and `revs`), separated by spaces or commas — as
/// [`Problem::fly_fleet`] takes them: a launch's epoch is its mission's first rendezvous.
pub fn parse_fleet_stops(
    text: &str,
    fleet: &FleetProblem,
    default_revs: Option<u32>,
) -> Result<Vec<FleetStop>, String> {
    let mut stops: Vec<FleetStop> = Vec::new();
    let mut launch_at = None;
    for t in text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
    {
        if t.eq_ignore_ascii_case("launch") {
            launch_at = Some(stops.len());
            stops.push(FleetStop {
                dest: Dest::Launch,
                arrive_s: 0.0,
                revs: 0,
            });
            continue;
        }
        let (id, arrive_s, revs) = parse_stop_token(t, default_revs)?;
        let i = fleet
            .target_index(id)
            .ok_or_else(|| format!("{id} is not a target of this fleet"))?;
        if let Some(k) = launch_at.take() {
            stops[k].arrive_s = arrive_s;
        }
        stops.push(FleetStop {
            dest: Dest::Object(i),
            arrive_s,
            revs,
        });
    }
    Ok(stops)
}
