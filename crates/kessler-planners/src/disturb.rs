//! Flying a mission when removals take longer than planned (the seed's "dynamic
//! decision-making"): each object's service time gets a random extra, and a planner either
//! re-plans from where the chaser really is after every rendezvous (online: greedy, beam, ppo)
//! or its plan, made beforehand, is flown as it is (ga, exact, ...), each leg leaving when the
//! chaser is actually ready.

use std::time::Instant;

use crate::problem::Problem;
use serde::Serialize;

use crate::plan::{PlanContext, PlanError, Planner, Stop};
use crate::rng::{rng, unit};

/// Extra service time at each object: exponential with mean `mean_s` (0: none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbance {
    pub mean_s: f64,
}

impl Disturbance {
    /// The extra time at `object` in scenario (or episode) `scenario` under `seed`. The same
    /// arguments give the same draw, so every planner meets the same delays at the same
    /// objects (common random numbers).
    pub fn draw_s(&self, seed: u64, scenario: u64, object: usize) -> f64 {
        if self.mean_s.is_nan() || self.mean_s <= 0.0 {
            return 0.0;
        }
        let mut r = rng(
            seed ^ 0xD157_0DB5_u64,
            scenario.wrapping_mul(1 << 20) + object as u64,
        );
        -self.mean_s * (1.0 - unit(&mut r)).ln()
    }
}

/// One disturbed mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisturbedRun {
    pub planner: String,
    /// Re-planned after each rendezvous (`true`) or a fixed plan flown (`false`).
    pub online: bool,
    pub order: Vec<usize>,
    /// Arrival at the last object, s.
    pub ttr_s: f64,
    pub dv_km_s: f64,
    /// The fixed plan's TTR without disturbances (fixed plans only).
    pub planned_ttr_s: Option<f64>,
    /// Sum of the extra service times met, s.
    pub extra_service_s: f64,
    /// Wall-clock planning time, all re-plans included, s.
    pub elapsed_s: f64,
}

/// Flies `problem` with `planner` when object `j`'s service takes `extra_s(j)` more.
pub fn fly_disturbed(
    planner: &dyn Planner,
    problem: &Problem,
    seed: u64,
    extra_s: &dyn Fn(usize) -> f64,
) -> Result<DisturbedRun, PlanError> {
    let started = Instant::now();
    let ctx = PlanContext::new(problem, None);
    let online = planner.replans_online();
    let (fixed, planned_ttr_s) = if online {
        (None, None)
    } else {
        let plan = planner.plan(problem, seed)?;
        let ttr = plan.ttr_s();
        (Some(plan.order), Some(ttr))
    };
    let mut stop = Stop::START;
    let mut done: Vec<usize> = Vec::with_capacity(ctx.n);
    let mut extra_total = 0.0;
    while done.len() < ctx.n {
        let next = match &fixed {
            Some(order) => order[done.len()],
            None => planner
                .next_from(problem, &done, &stop, seed)?
                .ok_or_else(|| {
                    ctx.infeasible(
                        &planner.name(),
                        format!("dead end after {} of {} objects", done.len(), ctx.n),
                    )
                })?,
        };
        let Some((mut after, _)) = ctx.step(&stop, next)? else {
            return Err(ctx.infeasible(
                &planner.name(),
                format!(
                    "after the delays, the leg to object {next} (stop {} of {}) is infeasible",
                    done.len() + 1,
                    ctx.n
                ),
            ));
        };
        let extra = extra_s(next);
        after.ready_s += extra;
        extra_total += extra;
        done.push(next);
        stop = after;
    }
    Ok(DisturbedRun {
        planner: planner.name(),
        online,
        order: done,
        ttr_s: stop.arrive_s,
        dv_km_s: stop.dv_km_s,
        planned_ttr_s,
        extra_service_s: extra_total,
        elapsed_s: started.elapsed().as_secs_f64(),
    })
}
