//! `kessler plan` and `kessler score` of a campaign scenario (SPEC §10): which debris, within
//! the budget and the horizon.

use anyhow::{Result, anyhow, bail};
use kessler_eval::{CampaignJson, run_campaign_planner};
use kessler_orbits::NoradId;
use kessler_orbits::time::format_utc;
use kessler_planners::campaign::Dest;
use kessler_planners::scenario::Scenario;

use crate::cmd_plan::{PlanArgs, ScoreArgs, emit_plans_json, legs_table, report_failures};
use crate::output::{emit, emit_json};

/// The campaign's header line: candidates, limits and model.
fn header(path: &std::path::Path, scenario: &Scenario) -> String {
    let m = scenario.mission().copied().unwrap_or_default();
    let depot = m.refuel.map_or("no depot".to_string(), |r| {
        format!("depot {} (refuel {} s)", r.depot, r.refuel_s)
    });
    format!(
        "campaign {} — {} candidates, t0 {}, {}, budget {} km/s, horizon {:.2} d, service {} s, {}, model {}\n",
        path.display(),
        scenario.objects().len(),
        format_utc(&scenario.t0()),
        m.objective.name(),
        m.dv_budget_km_s,
        m.horizon_s / 86_400.0,
        m.service_s,
        depot,
        scenario.model().name(),
    )
}

pub fn run_campaign_plan(args: &PlanArgs, scenario: &Scenario) -> Result<()> {
    let registry = kessler_learn::campaign::campaign_registry(args.policy.as_deref());
    let planners = registry.build_list(&args.planner)?;
    let mut outs = Vec::new();
    let mut plans = Vec::new();
    let mut failures = Vec::new();
    for p in &planners {
        match run_campaign_planner(scenario, p.planner.as_ref(), args.seed) {
            Ok((plan, timing)) => {
                outs.push(CampaignJson::from_plan(&p.label, scenario, &plan, timing));
                plans.push((p.label.clone(), plan));
            }
            Err(e) => failures.push(format!("{}: {e:#}", p.label)),
        }
    }
    if let Some(path) = &args.plot {
        match plans.first() {
            Some((label, plan)) => {
                kessler_eval::plan_plot::plot_campaign(path, scenario, label, plan)?;
                eprintln!("wrote {} ({label})", path.display());
            }
            None => bail!("no plan to draw: every planner failed"),
        }
    }
    if args.json {
        emit_plans_json(&outs, &failures)?;
    } else {
        let mut text = header(&args.scenario, scenario) + "\n";
        text += &format!(
            "{:<16} {:>6} {:>8} {:>8} {:>8} {:>7} {:>9} {:>7}  sequence (NORAD)\n",
            "planner", "visits", "weight", "dv_km_s", "end_d", "refuels", "exec_s", "proven"
        );
        for p in &outs {
            let seq: Vec<String> = p.sequence.iter().map(|n| n.to_string()).collect();
            text += &format!(
                "{:<16} {:>6} {:>8.3} {:>8.3} {:>8.3} {:>7} {:>9.3} {:>7}  {}\n",
                p.planner.as_deref().unwrap_or("-"),
                p.visits,
                p.weight,
                p.total_dv_km_s,
                p.end_s / 86_400.0,
                p.refuels,
                p.exec_s.unwrap_or(0.0),
                match (p.proven, p.stopped_by) {
                    (Some(true), _) => "yes".to_string(),
                    (Some(false), _) | (None, Some(_)) => "no".into(),
                    (None, None) => "-".into(),
                },
                seq.join(" ")
            );
        }
        for p in &outs {
            text += &format!(
                "\n{} legs:\n{}",
                p.planner.as_deref().unwrap_or("-"),
                legs_table(&p.legs)
            );
        }
        emit(&text)?;
    }
    report_failures(&failures, planners.len())
}

/// A campaign's stop list from `--sequence`: NORAD ids of the scenario's objects and `depot`.
fn parse_stops(text: &str, scenario: &Scenario) -> Result<Vec<Dest>> {
    text.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| {
            if s.eq_ignore_ascii_case("depot") {
                return Ok(Dest::Depot);
            }
            let n: NoradId = s
                .parse()
                .map_err(|_| anyhow!("--sequence: {s:?} is neither a NORAD id nor `depot`"))?;
            scenario
                .objects()
                .iter()
                .position(|o| o.norad == n)
                .map(Dest::Object)
                .ok_or_else(|| anyhow!("--sequence: NORAD {n} is not a candidate of this campaign"))
        })
        .collect()
}

pub fn run_campaign_score(args: &ScoreArgs, scenario: &Scenario) -> Result<()> {
    let stops = parse_stops(&args.sequence, scenario)?;
    let campaign = scenario.campaign()?;
    let state = campaign
        .fly(&stops)
        .map_err(|e| anyhow!("--sequence does not fly as a campaign: {e}"))?;
    let out = CampaignJson::from_state(scenario, &state);
    if args.json {
        return emit_json(&out);
    }
    let mut text = header(&args.scenario, scenario);
    text += &format!(
        "{} of {} candidates visited, weight {:.3}, Δv {:.4} of {} km/s, last arrival {:.3} d of {:.2} d, {} refuel(s)\n",
        out.visits,
        out.candidates,
        out.weight,
        out.total_dv_km_s,
        out.dv_budget_km_s,
        out.end_s / 86_400.0,
        out.horizon_s / 86_400.0,
        out.refuels
    );
    text += &legs_table(&out.legs);
    emit(&text)
}
