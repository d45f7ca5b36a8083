//! `kessler scenario sample --problem`, `kessler plan` and `kessler score` on fleet scenarios
//! (objective `min-cost`): the same commands and JSON shape as tours' and campaigns'.

use std::path::Path;

use anyhow::{Result, anyhow, bail};
use kessler_planfile::{PlanFrame, PlanJson};
use kessler_planners::fleet::{FleetSource, FleetStop, parse_fleet_stops};
use kessler_planners::scenario::{FleetScenario, sample_fleets};
use kessler_planners::{NamedPlanner, Objective};

use crate::output::{emit, emit_json, write_atomic_str};
use crate::plan_print::{emit_plans_json_text, legs_table, report_failures};

/// Writes `count` fleet scenarios of `size` targets of `source`'s problem to `out`.
pub fn sample(
    source: &FleetSource,
    (count, size): (usize, usize),
    seed: u64,
    out: &Path,
) -> Result<()> {
    let base = FleetScenario::new(source.load()?)?;
    let scenarios = sample_fleets(&base, count, size, seed)?;
    std::fs::create_dir_all(out).map_err(|e| anyhow!("cannot create {}: {e}", out.display()))?;
    for (k, s) in scenarios.iter().enumerate() {
        write_atomic_str(&out.join(format!("scenario-{k:03}.json")), &s.to_json())?;
    }
    eprintln!(
        "wrote {} fleet scenarios of {size} of the {} targets of {} to {}",
        scenarios.len(),
        base.fleet().targets.len(),
        source.problem,
        out.display()
    );
    Ok(())
}

fn header(path: &Path, s: &FleetScenario) -> String {
    let f = s.fleet();
    let r = &f.rules;
    format!(
        "fleet scenario {} — {} targets, window days {}–{} (MJD2000), {}, stay {} d, rendezvous \
         gap ≤ {} d, mission gap ≥ {} d, drift legs (final revs {}, polish {})\n",
        path.display(),
        f.targets.len(),
        r.window_start_day,
        r.window_end_day,
        Objective::MinCost,
        r.stay_days,
        r.max_rendezvous_gap_days,
        r.mission_gap_days,
        f.flight.final_revs,
        f.flight.polish_evaluations
    )
}

fn plans_table(plans: &[PlanJson]) -> String {
    let mut text = format!(
        "{:<16} {:>6} {:>8} {:>10} {:>14} {:>10}  sequence\n",
        "planner", "visits", "missions", "cost_meur", "total_dv_km_s", "exec_s"
    );
    for p in plans {
        let seq: Vec<String> = p.sequence.iter().map(ToString::to_string).collect();
        text += &format!(
            "{:<16} {:>6} {:>8} {:>10.3} {:>14.3} {:>10.2}  {}\n",
            p.planner.as_deref().unwrap_or("-"),
            p.visits,
            p.missions.as_ref().map_or(0, Vec::len),
            p.cost_meur.unwrap_or(f64::NAN),
            p.total_dv_km_s,
            p.exec_s.unwrap_or(0.0),
            seq.join(" ")
        );
    }
    for p in plans {
        text += &format!(
            "\n{} legs:\n{}",
            p.planner.as_deref().unwrap_or("-"),
            legs_table(&p.legs)
        );
    }
    text
}

/// What `kessler plan` was asked, for a fleet scenario.
pub struct PlanAsk<'a> {
    pub path: &'a Path,
    pub planner: &'a str,
    pub policy: Option<&'a Path>,
    pub seed: u64,
    pub json: bool,
    pub plot: bool,
}

/// `kessler plan` on a fleet scenario.
pub fn run_plan(args: &PlanAsk, scenario: &FleetScenario) -> Result<()> {
    if args.plot {
        bail!(
            "--plot draws tours and campaigns; a fleet's pictures are `kessler fleet solve`'s \
             (gantt.png, raan.png)"
        );
    }
    let planners = crate::planner_spec::build_list(args.planner, args.policy, Objective::MinCost)?;
    let mut outs = Vec::new();
    let mut failures = Vec::new();
    let frame = PlanFrame::of_fleet(scenario);
    for NamedPlanner { label, planner, .. } in &planners {
        match kessler_eval::run_planner(scenario, planner.as_ref(), args.seed) {
            Ok((plan, timing)) => outs.push(PlanJson::new(label, &frame, &plan, timing)),
            Err(e) => failures.push(format!("{label}: {e:#}")),
        }
    }
    if args.json {
        emit_plans_json_text(&outs, &failures, &scenario.to_json())?;
    } else {
        emit(&(header(args.path, scenario) + "\n" + &plans_table(&outs)))?;
    }
    report_failures(&failures, planners.len())
}

/// A fleet's `--sequence`: `launch` before each mission, then each target as `ID@T` (T: the
/// rendezvous epoch, s after t0 — a plan's `arrive_s`) or `ID@T/R` (R: the final arc's
/// complete revolutions; default the scenario's).
fn parse_stops(text: &str, scenario: &FleetScenario) -> Result<Vec<FleetStop>> {
    let f = scenario.fleet();
    let stops = parse_fleet_stops(text, f, Some(f.flight.final_revs))
        .map_err(|e| anyhow!("--sequence: {e}"))?;
    if stops.is_empty() {
        bail!("--sequence is empty");
    }
    Ok(stops)
}

/// `kessler score` on a fleet scenario: the stops flown under every mission rule and priced.
pub fn run_score(
    path: &Path,
    (sequence, partial, json): (&str, bool, bool),
    scenario: &FleetScenario,
) -> Result<()> {
    let stops = parse_stops(sequence, scenario)?;
    let problem = scenario.problem()?;
    let flight = problem
        .fly_fleet(&stops, partial)
        .map_err(|e| anyhow!("--sequence does not fly under the fleet's rules: {e}"))?;
    let out = PlanJson::scored(&PlanFrame::of_problem(&problem), &flight);
    if json {
        return emit_json(&out);
    }
    let mut text = header(path, scenario);
    text += &format!(
        "{} of {} targets removed by {} missions, Δv {:.4} km/s, cost {:.3} MEUR\n",
        out.visits,
        out.objects,
        out.missions.as_ref().map_or(0, Vec::len),
        out.total_dv_km_s,
        out.cost_meur.unwrap_or(f64::NAN)
    );
    for (k, m) in out.missions.iter().flatten().enumerate() {
        text += &format!(
            "  mission {:>2}: {} debris, Δv {:.4} km/s, m0 {:.3} kg, {:.3} MEUR\n",
            k + 1,
            m.debris.len(),
            m.dv_km_s,
            m.m0_kg,
            m.cost_meur
        );
    }
    text += &legs_table(&out.legs);
    emit(&text)
}
