//! What an evaluation of campaigns (SPEC §10) says: the summary of visits, weight, Δv and time
//! per planner, with execution times and paired confidence intervals against the first
//! planner; and `reproduce --campaign`. The runs themselves are the one evaluation loop's
//! ([`crate::evaluate()`]: the same journals, checks, `results.csv` and fingerprint as tours).

use std::collections::HashSet;

use kessler_io::write_atomic;

use crate::error::{EvalError, Result};
use crate::stats::{Moments, paired};
use crate::{EvalOptions, Evaluation, Progress, ResultRow};

/// The summary of a campaign evaluation (Markdown): per planner the mean visits, weight, Δv
/// and final arrival with 95 % intervals, execution times, and each planner against the first
/// one on the scenarios both planned (paired: mean difference in visits with its 95 %
/// interval, wins and losses).
pub fn campaign_summary_markdown(rows: &[ResultRow], planners: &[String], title: &str) -> String {
    let by = |p: &str| -> Vec<&ResultRow> { rows.iter().filter(|r| r.planner == p).collect() };
    let visits = |x: &ResultRow| x.visits.unwrap_or(0) as f64;
    let weight = |x: &ResultRow| x.weight.unwrap_or_else(|| visits(x));
    let ci = |m: &Moments, n: usize| 1.96 * (m.variance / n.max(1) as f64).sqrt();
    let mut s = format!("# {title}\n\n");
    s += "| planner | runs | visits (mean ± 95 %) | weight | Δv used [km/s] | last arrival [d] | refuels | proven | exec mean [s] | exec max [s] |\n";
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for p in planners {
        let r = by(p);
        if r.is_empty() {
            continue;
        }
        let col = |f: &dyn Fn(&ResultRow) -> f64| {
            let v: Vec<f64> = r.iter().map(|x| f(x)).collect();
            Moments::of(&v)
        };
        let (visits, weight) = (col(&visits), col(&weight));
        let dv = col(&|x| x.total_dv_km_s);
        let end = col(&|x| x.end_s.unwrap_or(0.0) / 86_400.0);
        let refuels = col(&|x| x.refuels.unwrap_or(0) as f64);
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
        let (b, a) = crate::rows::paired_values(&by(p), &base_rows, weight);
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
pub const CAMPAIGN_PLANNERS: &str = "greedy,beam,mcts,ga,local,ppo,ppo-search";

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
) -> Result<Evaluation> {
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
    let (sampled, ranges) = sample_study(study, catalogs)?;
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
    let done = crate::evaluate(
        &scenarios,
        &planners,
        &study.out,
        &EvalOptions {
            seed: study.planner_seed,
            restart: study.restart,
            provenance,
            ..EvalOptions::default()
        },
        progress,
    )?;
    let rows = &done.rows;
    let md = study_summary(study, rows, &labels, (scenarios.len(), &ranges));
    write_atomic(&study.out.join("summary.md"), md.as_bytes())?;
    Ok(done)
}

/// The study's scenarios (phasing model, the study's mission) from each catalog's evaluation
/// split, in catalog order, with each catalog's label and range of scenario indices.
fn sample_study(
    study: &CampaignStudy,
    catalogs: &[(String, kessler_orbits::Catalog)],
) -> Result<(Vec<kessler_planners::scenario::Scenario>, Vec<CatalogRange>)> {
    use kessler_planners::scenario::{
        ModelSpec, SplitName, sample_scenarios, sampling::DEFAULT_SPLIT_SEED, split_objects,
    };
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
    Ok((sampled, ranges))
}

/// A catalog's label and the range of its scenarios' indices in the study.
type CatalogRange = (String, usize, usize);

/// The study's `summary.md`: the overall table, how the scenarios were made, one table per
/// catalog, and the follow-up paper's numbers beside them, labelled as theirs.
fn study_summary(
    study: &CampaignStudy,
    rows: &[ResultRow],
    labels: &[String],
    (scenarios, ranges): (usize, &[CatalogRange]),
) -> String {
    use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;
    let m = &study.mission;
    let mut md = campaign_summary_markdown(
        rows,
        labels,
        &format!(
            "Campaigns: {} scenarios of {} candidates, {} km/s, {:.1} days",
            scenarios,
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
    for (label, from, to) in ranges {
        // `place_scenarios` names scenario k `scenario-{k:03}` (loading sorts by name, which
        // is not k's order beyond 999).
        let names: HashSet<String> = (*from..*to).map(|k| format!("scenario-{k:03}")).collect();
        let part: Vec<ResultRow> = rows
            .iter()
            .filter(|r| names.contains(&r.scenario))
            .cloned()
            .collect();
        md += "\n";
        md += &campaign_summary_markdown(&part, labels, label).replacen("# ", "## ", 1);
    }
    md += "\n## The follow-up paper's numbers (their physics, not ours)\n\n\
           arXiv 2602.17685 (the seed's authors): 50 debris, 3 km/s, 7 days, refuelling, a \
           simplified co-elliptic transfer model and randomised debris fields. Debris visited: \
           greedy 15–18, MCTS 25–29, masked PPO 29–32. Their transfers are cheaper and faster \
           than ours (real TLEs, full plane changes, least-Δv legs of up to a day's wait and a \
           day's flight), so compare planners on the same scenarios, not these numbers.\n";
    md
}
