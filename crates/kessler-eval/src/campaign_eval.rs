//! Campaign evaluation (SPEC §10): every campaign planner on every campaign scenario,
//! journaled and resumable like the tour evaluation, then `campaign-results.csv` and a summary
//! of visits, weight, Δv and time per planner, with execution times and paired confidence
//! intervals against the first planner.

use std::collections::HashSet;
use std::path::Path;
use std::sync::Mutex;

use kessler_io::{Fingerprint, digest_hex, to_csv, write_atomic};
use kessler_planners::NamedPlanner;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{EvalError, Result};
use crate::evaluate::{
    FAILURES, Journals, NamedScenario, RunRow, into_inner, lock, scenario_entries,
};
use crate::stats::{Moments, paired};
use crate::{FailureRow, Progress, run_planner};

/// The journal of finished campaign runs and its final table.
pub const CAMPAIGN_JOURNAL: &str = "campaign-results.partial.csv";
pub const CAMPAIGN_RESULTS: &str = "campaign-results.csv";

/// One campaign planner on one scenario (a row of `campaign-results.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignRow {
    pub scenario: String,
    pub planner: String,
    pub candidates: usize,
    pub visits: usize,
    pub weight: f64,
    pub total_dv_km_s: f64,
    /// The final arrival, s after t0.
    pub end_s: f64,
    pub refuels: usize,
    /// Wall time including building the leg oracle, s.
    pub exec_s: f64,
    pub oracle_s: f64,
    /// Whether an exact planner proved the plan optimal (empty for the others).
    pub proven: Option<bool>,
    /// `time-limit` when a limit stopped the search (empty otherwise).
    pub stopped_by: Option<String>,
    /// Visited NORAD ids in order, space-separated.
    pub sequence: String,
}

impl RunRow for CampaignRow {
    fn run(&self) -> (&str, &str) {
        (&self.scenario, &self.planner)
    }
}

impl CampaignRow {
    /// Whether the row is a possible result: finite, non-negative numbers, no more visits
    /// than candidates, a sequence of that many ids.
    fn check(&self) -> std::result::Result<(), String> {
        for (name, x) in [
            ("weight", self.weight),
            ("total_dv_km_s", self.total_dv_km_s),
            ("end_s", self.end_s),
            ("exec_s", self.exec_s),
            ("oracle_s", self.oracle_s),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("{name} = {x} is not a finite, non-negative number"));
            }
        }
        if self.visits > self.candidates || self.sequence.split_whitespace().count() != self.visits
        {
            return Err(format!(
                "{} visits of {} candidates with the sequence {:?}",
                self.visits, self.candidates, self.sequence
            ));
        }
        Ok(())
    }
}

/// Options of a campaign evaluation.
#[derive(Debug, Clone, Default)]
pub struct CampaignEvalOptions {
    pub seed: u64,
    pub restart: bool,
    pub sequential: bool,
    /// Other inputs the results depend on (how the scenarios were made), for the fingerprint.
    pub provenance: Vec<(String, serde_json::Value)>,
}

/// What the results depend on: the program, the scenarios' contents, each planner's complete
/// options, the seed and the provenance.
pub fn campaign_fingerprint(
    scenarios: &[NamedScenario],
    planners: &[NamedPlanner],
    options: &CampaignEvalOptions,
) -> Fingerprint {
    let planners: Vec<String> = planners
        .iter()
        .map(|p| {
            format!(
                "{} = {} ({})",
                p.label,
                p.resolved,
                digest_hex(p.planner.fingerprint().as_bytes())
            )
        })
        .collect();
    let mut f = Fingerprint::new()
        .with("kessler_version", env!("CARGO_PKG_VERSION"))
        .with("evaluation", "campaign")
        .with("scenarios", scenario_entries(scenarios))
        .with("planners", planners)
        .with("planner_seed", options.seed);
    for (name, value) in &options.provenance {
        f = f.with(name, value);
    }
    f
}

/// Runs every planner on every campaign scenario into `out` (resuming a journaled run with the
/// same fingerprint), writes `campaign-results.csv` (and `failures.csv` when a planner failed),
/// and returns the rows in (scenario, planner) order.
pub fn evaluate_campaigns(
    scenarios: &[NamedScenario],
    planners: &[NamedPlanner],
    out: &Path,
    options: &CampaignEvalOptions,
    progress: &(dyn Fn(Progress<'_>) + Sync),
) -> Result<(Vec<CampaignRow>, Vec<FailureRow>)> {
    if scenarios.is_empty() || planners.is_empty() {
        return Err(EvalError::Invalid(
            "an evaluation needs at least one scenario and one planner".into(),
        ));
    }
    if let Some(s) = scenarios
        .iter()
        .find(|s| s.scenario.objective().visits_all())
    {
        return Err(EvalError::Invalid(format!(
            "scenario {} has no \"mission\" block: a campaign evaluation needs campaign \
             scenarios only",
            s.name
        )));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| EvalError::Invalid(format!("cannot create {}: {e}", out.display())))?;
    let journals = Journals::<CampaignRow>::open_files(
        out,
        (CAMPAIGN_JOURNAL, CAMPAIGN_RESULTS),
        options.restart,
        &campaign_fingerprint(scenarios, planners, options),
    )?;
    let done = journals.done();
    let Journals {
        results: journal,
        failures,
        mut rows,
        mut failed,
    } = journals;
    let journal_path = out.join(CAMPAIGN_JOURNAL);
    let names: HashSet<&str> = scenarios.iter().map(|s| s.name.as_str()).collect();
    let labels: HashSet<&str> = planners.iter().map(|p| p.label.as_str()).collect();
    for r in &rows {
        if !names.contains(r.scenario.as_str()) || !labels.contains(r.planner.as_str()) {
            return Err(EvalError::Invalid(format!(
                "{}: row {} / {} is not of this run (use --restart)",
                journal_path.display(),
                r.scenario,
                r.planner
            )));
        }
        r.check().map_err(|e| {
            EvalError::Invalid(format!(
                "{}: row {} / {}: {e} (use --restart)",
                journal_path.display(),
                r.scenario,
                r.planner
            ))
        })?;
    }
    let to_run: Vec<Vec<&NamedPlanner>> = scenarios
        .iter()
        .map(|s| {
            planners
                .iter()
                .filter(|p| !done.contains(&(s.name.clone(), p.label.clone())))
                .collect()
        })
        .collect();
    progress(Progress::Start {
        to_do: to_run.iter().map(Vec::len).sum(),
        resumed: done.len(),
    });
    let new_rows = Mutex::new(Vec::new());
    let new_failures = Mutex::new(Vec::new());
    let run_scenario = |(i, todo): (usize, &Vec<&NamedPlanner>)| -> Result<()> {
        let NamedScenario { name, scenario } = &scenarios[i];
        for p in todo {
            match run_planner(scenario, p.planner.as_ref(), options.seed) {
                Ok((plan, timing)) => {
                    let row = CampaignRow {
                        scenario: name.clone(),
                        planner: p.label.clone(),
                        candidates: scenario.objects().len(),
                        visits: plan.visits,
                        weight: plan.weight,
                        total_dv_km_s: plan.dv_km_s,
                        end_s: plan.end_s,
                        refuels: plan.refuels,
                        exec_s: timing.exec_s,
                        oracle_s: timing.oracle_s,
                        proven: plan.proven_optimal,
                        stopped_by: plan.stats.stopped_by.map(|_| "time-limit".to_string()),
                        sequence: plan
                            .norad
                            .iter()
                            .map(|n| n.to_string())
                            .collect::<Vec<_>>()
                            .join(" "),
                    };
                    journal.append(std::slice::from_ref(&row))?;
                    lock(&new_rows).push(row);
                }
                Err(e) => {
                    let row = FailureRow {
                        scenario: name.clone(),
                        planner: p.label.clone(),
                        error: e.to_string(),
                    };
                    failures.append(std::slice::from_ref(&row))?;
                    lock(&new_failures).push(row);
                }
            }
            progress(Progress::Done {
                scenario: name,
                planner: &p.label,
            });
        }
        Ok(())
    };
    if options.sequential {
        to_run.iter().enumerate().try_for_each(run_scenario)?;
    } else {
        to_run.par_iter().enumerate().try_for_each(run_scenario)?;
    }
    rows.extend(into_inner(new_rows));
    failed.extend(into_inner(new_failures));
    let rank = |s: &str, p: &str| {
        (
            scenarios.iter().position(|x| x.name == s),
            planners.iter().position(|x| x.label == p),
        )
    };
    rows.sort_by_key(|r| rank(&r.scenario, &r.planner));
    failed.sort_by_key(|r| rank(&r.scenario, &r.planner));
    let csv_err = |e: csv::Error| EvalError::Invalid(format!("cannot write CSV: {e}"));
    write_atomic(
        &out.join(CAMPAIGN_RESULTS),
        to_csv(&rows).map_err(csv_err)?.as_bytes(),
    )?;
    if !failed.is_empty() {
        write_atomic(
            &out.join(FAILURES),
            to_csv(&failed).map_err(csv_err)?.as_bytes(),
        )?;
    }
    Ok((rows, failed))
}

/// The summary of a campaign evaluation (Markdown): per planner the mean visits, weight, Δv
/// and final arrival with 95 % intervals, execution times, and each planner against the first
/// one on the scenarios both planned (paired: mean difference in visits with its 95 %
/// interval, wins and losses).
pub fn campaign_summary_markdown(rows: &[CampaignRow], planners: &[String], title: &str) -> String {
    let by = |p: &str| -> Vec<&CampaignRow> { rows.iter().filter(|r| r.planner == p).collect() };
    let ci = |m: &Moments, n: usize| 1.96 * (m.variance / n.max(1) as f64).sqrt();
    let mut s = format!("# {title}\n\n");
    s += "| planner | runs | visits (mean ± 95 %) | weight | Δv used [km/s] | last arrival [d] | refuels | proven | exec mean [s] | exec max [s] |\n";
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for p in planners {
        let r = by(p);
        if r.is_empty() {
            continue;
        }
        let col = |f: &dyn Fn(&CampaignRow) -> f64| {
            let v: Vec<f64> = r.iter().map(|x| f(x)).collect();
            Moments::of(&v)
        };
        let visits = col(&|x| x.visits as f64);
        let weight = col(&|x| x.weight);
        let dv = col(&|x| x.total_dv_km_s);
        let end = col(&|x| x.end_s / 86_400.0);
        let refuels = col(&|x| x.refuels as f64);
        let exec = col(&|x| x.exec_s);
        let exec_max = r.iter().map(|x| x.exec_s).fold(0.0, f64::max);
        let proven = r.iter().filter(|x| x.proven == Some(true)).count();
        let proven = if r.iter().any(|x| x.proven.is_some()) {
            format!("{proven}/{}", r.len())
        } else {
            "-".into()
        };
        s += &format!(
            "| {p} | {} | {:.2} ± {:.2} | {:.2} | {:.3} ± {:.3} | {:.2} | {:.2} | {proven} | {:.3} | {:.3} |\n",
            r.len(),
            visits.mean,
            ci(&visits, r.len()),
            weight.mean,
            dv.mean,
            ci(&dv, r.len()),
            end.mean,
            refuels.mean,
            exec.mean,
            exec_max
        );
    }
    let Some(base) = planners.first() else {
        return s;
    };
    s += &format!(
        "\nAgainst {base}, on the scenarios both planned (paired; visits — the weight for \
         max-weight):\n\n| planner | pairs | mean gain | 95 % interval | more than {base} | wins / losses |\n|---|---:|---:|---:|---:|---:|\n"
    );
    let base_rows = by(base);
    for p in planners.iter().skip(1) {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for r in by(p) {
            if let Some(q) = base_rows.iter().find(|q| q.scenario == r.scenario) {
                a.push(q.weight);
                b.push(r.weight);
            }
        }
        // `paired(a, b)` reports B − A: the gain of this planner over the base.
        match paired(&a, &b) {
            Some(t) => {
                let mean_a = a.iter().sum::<f64>() / a.len() as f64;
                let pct = if mean_a > 0.0 {
                    format!("{:+.1} %", 100.0 * t.mean_diff / mean_a)
                } else {
                    "-".into()
                };
                s += &format!(
                    "| {p} | {} | {:+.2} | [{:+.2}, {:+.2}] | {pct} | {} / {} |\n",
                    a.len(),
                    t.mean_diff,
                    t.ci95_low,
                    t.ci95_high,
                    t.wins,
                    t.losses
                );
            }
            None => s += &format!("| {p} | {} | - | - | - | - |\n", a.len()),
        }
    }
    s
}

/// The real debris files `reproduce --campaign` samples by default, built into the program so
/// that it runs anywhere: Iridium 33 and Cosmos 2251 debris of 2021-10-02 (testdata/data,
/// sources in its SOURCES.md).
pub fn campaign_catalogs() -> Result<Vec<(String, kessler_orbits::Catalog)>> {
    const FILES: [(&str, &str); 2] = [
        (
            "Iridium 33 debris, 2021-10-02 (332 objects)",
            include_str!("../../../testdata/data/iridium-33-debris-2021-10-02.tle"),
        ),
        (
            "Cosmos 2251 debris, 2021-10-02 (1048 objects)",
            include_str!("../../../testdata/data/cosmos-2251-debris-2021-10-02.tle"),
        ),
    ];
    FILES
        .iter()
        .map(|(label, text)| {
            kessler_orbits::Catalog::from_text(text, label, kessler_orbits::LoadOptions::default())
                .map(|c| (label.to_string(), c))
                .map_err(|e| EvalError::Invalid(format!("built-in catalog {label}: {e}")))
        })
        .collect()
}

/// The planners `reproduce --campaign` compares by default.
pub const CAMPAIGN_PLANNERS: &str = "greedy,beam,ga,local,ppo";

/// `reproduce --campaign`: the campaign study of SPEC §10 end to end.
#[derive(Debug, Clone)]
pub struct CampaignStudy {
    pub out: std::path::PathBuf,
    /// Scenarios in all, split evenly over the catalogs (the first ones take the remainder).
    pub scenarios: usize,
    /// Candidates per scenario.
    pub objects: usize,
    pub scenario_seed: u64,
    pub planner_seed: u64,
    pub planners: String,
    /// Policy file of the campaign `ppo` planner (None: the shipped one).
    pub policy: Option<std::path::PathBuf>,
    pub mission: kessler_planners::scenario::Mission,
    pub restart: bool,
    /// The command line, for the report.
    pub command: String,
}

/// Samples the study's scenarios (phasing model, the study's mission) from each catalog's
/// evaluation split into `out/scenarios` (scenario-000… in catalog order), evaluates the
/// planners on them, and writes `summary.md`: the overall table, one per catalog, and the
/// follow-up paper's numbers beside them, labelled as theirs.
pub fn reproduce_campaign(
    study: &CampaignStudy,
    catalogs: &[(String, kessler_orbits::Catalog)],
    progress: &(dyn Fn(Progress<'_>) + Sync),
) -> Result<(Vec<CampaignRow>, Vec<FailureRow>)> {
    use kessler_planners::scenario::{
        ModelSpec, SplitName, sample_scenarios, sampling::DEFAULT_SPLIT_SEED, split_objects,
    };
    if study.scenarios == 0 || catalogs.is_empty() {
        return Err(EvalError::Invalid(
            "at least one scenario and one catalog are needed".into(),
        ));
    }
    study
        .mission
        .validate()
        .map_err(|e| EvalError::Invalid(format!("mission: {e}")))?;
    let registry = kessler_learn::registry(study.policy.as_deref());
    let planners = registry.build_list(&study.planners, study.mission.objective)?;
    let labels: Vec<String> = planners.iter().map(|p| p.label.clone()).collect();
    let model = ModelSpec::Phasing(kessler_transfers::PhasingModel::default());
    let mut sampled = Vec::new();
    let mut ranges = Vec::new();
    for (k, (label, catalog)) in catalogs.iter().enumerate() {
        let count =
            study.scenarios / catalogs.len() + usize::from(k < study.scenarios % catalogs.len());
        let split = split_objects(catalog, DEFAULT_SPLIT_SEED);
        let from = sampled.len();
        for s in sample_scenarios(
            catalog,
            split.get(SplitName::Eval),
            count,
            study.objects,
            &model,
            study.scenario_seed,
        )
        .map_err(|e| EvalError::Invalid(format!("{label}: {e}")))?
        {
            sampled.push(
                s.with_mission(study.mission, &[])
                    .map_err(|e| EvalError::Invalid(e.to_string()))?,
            );
        }
        ranges.push((label.clone(), from, sampled.len()));
    }
    let dir = study.out.join("scenarios");
    crate::place_scenarios(&dir, &sampled, study.restart)?;
    let scenarios = crate::load_scenarios(&dir)?;
    let provenance = vec![(
        "catalogs".to_string(),
        serde_json::json!(
            catalogs
                .iter()
                .map(|(l, c)| format!("{l} sha256={}", c.content_digest()))
                .collect::<Vec<_>>()
        ),
    )];
    let (rows, failures) = evaluate_campaigns(
        &scenarios,
        &planners,
        &study.out,
        &CampaignEvalOptions {
            seed: study.planner_seed,
            restart: study.restart,
            sequential: false,
            provenance,
        },
        progress,
    )?;
    let m = &study.mission;
    let mut md = campaign_summary_markdown(
        &rows,
        &labels,
        &format!(
            "Campaigns: {} scenarios of {} candidates, {} km/s, {:.1} days",
            scenarios.len(),
            study.objects,
            m.dv_budget_km_s,
            m.horizon_s / 86_400.0
        ),
    );
    md += &format!(
        "\nScenarios: {} candidates from the evaluation split (70/15/15, split seed \
         {DEFAULT_SPLIT_SEED}) of each catalogue, scenario seed {}; `phasing` transfer model \
         (defaults); objective {}, budget {} km/s, horizon {} s, service {} s, {}. Planner \
         seed {}. Command: `{}`.\n",
        study.objects,
        study.scenario_seed,
        m.objective.name(),
        m.dv_budget_km_s,
        m.horizon_s,
        m.service_s,
        m.refuel.map_or("no depot".to_string(), |r| format!(
            "depot {} (refuel {} s)",
            r.depot, r.refuel_s
        )),
        study.planner_seed,
        study.command
    );
    for (label, from, to) in &ranges {
        // `place_scenarios` names scenario k `scenario-{k:03}` (loading sorts by name, which
        // is not k's order beyond 999).
        let names: HashSet<String> = (*from..*to).map(|k| format!("scenario-{k:03}")).collect();
        let part: Vec<CampaignRow> = rows
            .iter()
            .filter(|r| names.contains(&r.scenario))
            .cloned()
            .collect();
        md += "\n";
        md += &campaign_summary_markdown(&part, &labels, label).replacen("# ", "## ", 1);
    }
    md += "\n## The follow-up paper's numbers (their physics, not ours)\n\n\
           arXiv 2602.17685 (the seed's authors): 50 debris, 3 km/s, 7 days, refuelling, a \
           simplified co-elliptic transfer model and randomised debris fields. Debris visited: \
           greedy 15–18, MCTS 25–29, masked PPO 29–32. Their transfers are cheaper and faster \
           than ours (real TLEs, full plane changes, least-Δv legs of up to a day's wait and a \
           day's flight), so compare planners on the same scenarios, not these numbers.\n";
    write_atomic(&study.out.join("summary.md"), md.as_bytes())?;
    Ok((rows, failures))
}
