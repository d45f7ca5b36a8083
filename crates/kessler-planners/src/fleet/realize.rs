//! Planned chains flown: each transfer a J2 drift leg
//! ([`kessler_transfers::drift_leg::drift_leg`]) to the planned rendezvous epoch, its drift
//! orbit polished on the flown Δv; where a leg cannot be flown as planned, the final arc's
//! revolutions and then the arrival epoch (a few hours either way) are varied.

use rayon::prelude::*;

use kessler_transfers::drift_leg::{DriftLeg, DriftLegError, DriftLegOptions};
use kessler_transfers::impulse_nlp::optimised_drift_leg;

use super::mass::MassError;
use super::planned::PlannedMission;
use super::problem::FleetProblem;

/// A mission flown: its targets, rendezvous epochs and legs, launch mass and cost.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownMission {
    pub targets: Vec<usize>,
    pub arrivals_day: Vec<f64>,
    pub legs: Vec<DriftLeg>,
    pub m0_kg: f64,
    pub cost_meur: f64,
}

impl FlownMission {
    /// The mission of these legs, priced: its launch mass and cost, or why the spacecraft
    /// cannot carry the propellant.
    pub fn priced(
        problem: &FleetProblem,
        targets: Vec<usize>,
        arrivals_day: Vec<f64>,
        legs: Vec<DriftLeg>,
    ) -> Result<Self, MassError> {
        let dv: Vec<f64> = legs.iter().map(|l| l.dv_km_s).collect();
        let m = problem.mass.launch_mass(&dv)?;
        Ok(Self {
            targets,
            arrivals_day,
            legs,
            m0_kg: m.m0_kg,
            cost_meur: problem.cost.mission_meur(m.m0_kg, problem.mass.dry_kg),
        })
    }

    pub fn dv_km_s(&self) -> f64 {
        // + 0.0: an empty sum of floats is −0.
        self.legs.iter().map(|l| l.dv_km_s).sum::<f64>() + 0.0
    }
}

/// Why a planned mission could not be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RealizeError {
    #[error("transfer {index} (target {from} to {to}): {reason}")]
    Leg {
        index: usize,
        from: u32,
        to: u32,
        reason: DriftLegError,
    },
    #[error(transparent)]
    Mass(#[from] MassError),
}

/// The dearest flown leg accepted, km/s.
pub const MAX_LEG_KM_S: f64 = 2.0;

/// One transfer of a mission: target `from` reached at `arrival_day`, `to` reached at
/// `next_day`.
pub fn fly_transfer(
    problem: &FleetProblem,
    from: usize,
    to: usize,
    arrival_day: f64,
    next_day: f64,
    options: &DriftLegOptions,
) -> Result<DriftLeg, DriftLegError> {
    let (a, b) = (&problem.targets[from], &problem.targets[to]);
    let depart = arrival_day + problem.rules.stay_days;
    let mut first_err = None;
    // Alternatives only where the planned leg fails. The arrival may come a few hours early
    // (the search leaves [`super::planned::GAP_MARGIN_DAYS`] of the rendezvous gap for it), never
    // late: the next leg leaves the stay after the planned arrival.
    for shift in [0.0, -0.1, -0.25] {
        let t = next_day + shift;
        for revs in [options.final_revs, options.final_revs + 1, 0] {
            let o = DriftLegOptions {
                final_revs: revs,
                min_perigee_km: options.min_perigee_km.max(problem.rules.min_perigee_km),
                ..*options
            };
            match optimised_drift_leg(&problem.model, a, b, depart, t, &o) {
                // A leg dearer than this flew into a bad corner of the shooting (or the
                // target's ephemeris is not smooth there): an alternative is tried.
                Ok(leg) if leg.dv_km_s > MAX_LEG_KM_S => {
                    first_err.get_or_insert(DriftLegError::TooDear {
                        dv_km_s: leg.dv_km_s,
                        max_km_s: MAX_LEG_KM_S,
                    });
                }
                Ok(leg) => return Ok(leg),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
    }
    Err(first_err.unwrap_or(DriftLegError::NoFinalArc))
}

/// Flies every transfer of `planned` (in parallel); `progress` is called once per leg flown.
pub fn fly_mission(
    problem: &FleetProblem,
    planned: &PlannedMission,
    options: &DriftLegOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<FlownMission, RealizeError> {
    let n = planned.targets.len();
    let legs: Vec<Result<DriftLeg, RealizeError>> = (1..n)
        .into_par_iter()
        .map(|k| {
            let (from, to) = (planned.targets[k - 1], planned.targets[k]);
            let r = fly_transfer(
                problem,
                from,
                to,
                planned.arrivals_day[k - 1],
                planned.arrivals_day[k],
                options,
            )
            .map_err(|reason| RealizeError::Leg {
                index: k,
                from: problem.targets[from].id,
                to: problem.targets[to].id,
                reason,
            });
            progress();
            r
        })
        .collect();
    let legs = legs.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut arrivals = vec![planned.arrivals_day[0]];
    arrivals.extend(legs.iter().map(|l| l.arrive.epoch_day));
    Ok(FlownMission::priced(
        problem,
        planned.targets.clone(),
        arrivals,
        legs,
    )?)
}

/// The final refinement of a flown mission's rendezvous epochs: each in turn (after the
/// first) is moved by the best of `shifts_days` that lowers the Δv of its two legs, flown
/// again, within the rules (the stay, the rendezvous gap with its margin, the mission ending
/// by `latest_end_day`). `progress` is called once per epoch tried.
pub fn refine_epochs(
    problem: &FleetProblem,
    mission: FlownMission,
    latest_end_day: f64,
    options: &DriftLegOptions,
    shifts_days: &[f64],
    progress: &(dyn Fn() + Sync),
) -> Result<FlownMission, RealizeError> {
    let r = &problem.rules;
    let gap = r.max_rendezvous_gap_days - super::planned::GAP_MARGIN_DAYS;
    let shortest = r.stay_days + super::planned::SearchOptions::default().min_transfer_days;
    let mut m = mission;
    let n = m.targets.len();
    for k in 1..n {
        let (prev, now) = (m.arrivals_day[k - 1], m.arrivals_day[k]);
        let next = m.arrivals_day.get(k + 1).copied();
        let current = m.legs[k - 1].dv_km_s + m.legs.get(k).map_or(0.0, |l| l.dv_km_s);
        let tries: Vec<(f64, DriftLeg, Option<DriftLeg>)> = shifts_days
            .par_iter()
            .filter_map(|&d| {
                let t = now + d;
                let fits = (shortest..=gap).contains(&(t - prev))
                    && match next {
                        Some(nx) => (shortest..=gap).contains(&(nx - t)),
                        None => t + r.stay_days <= latest_end_day,
                    };
                if !fits {
                    return None;
                }
                let a =
                    fly_transfer(problem, m.targets[k - 1], m.targets[k], prev, t, options).ok()?;
                let t = a.arrive.epoch_day;
                let b = match next {
                    Some(nx) => {
                        let b =
                            fly_transfer(problem, m.targets[k], m.targets[k + 1], t, nx, options)
                                .ok()?;
                        // The next rendezvous must stay where it is.
                        (b.arrive.epoch_day == nx).then_some(b)?;
                        Some(b)
                    }
                    None => None,
                };
                Some((a.dv_km_s + b.map_or(0.0, |l| l.dv_km_s), a, b))
            })
            .collect();
        progress();
        if let Some((dv, a, b)) = tries.into_iter().min_by(|x, y| x.0.total_cmp(&y.0))
            && dv < current
        {
            m.arrivals_day[k] = a.arrive.epoch_day;
            m.legs[k - 1] = a;
            if let Some(b) = b {
                m.legs[k] = b;
            }
        }
    }
    Ok(FlownMission::priced(
        problem,
        m.targets,
        m.arrivals_day,
        m.legs,
    )?)
}
