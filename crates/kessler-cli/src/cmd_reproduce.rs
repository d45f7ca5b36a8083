//! `kessler reproduce`: the seed paper's experiment end to end — object split, evaluation
//! scenarios, the PPO policy (shipped, given, or trained here), every planner, the seed's
//! tables beside ours, statistics, optimality gaps, figures, and a self-contained
//! `report.html`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use base64::Engine as _;
use clap::{Args, Parser};
use plotters::prelude::*;

use crate::catalog_source::CatalogArgs;
use crate::cmd_evaluate::{EvalOptions, evaluate, write_report};
use crate::output::{produce_atomic, write_atomic_str};
use crate::plot::{FONT, init_fonts};
use crate::report::{ResultRow, Table};

/// The planners of the study. `exact` gets a per-scenario time limit so that the whole run
/// stays within minutes; it reports whether it proved its tour optimal.
pub const DEFAULT_PLANNERS: &str = "greedy,ga,ppo,beam,exact[time_limit_s=1],local";

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// Output folder.
    #[arg(long, default_value = "reproduce")]
    pub out: PathBuf,
    /// Evaluation scenarios.
    #[arg(long, default_value_t = 100)]
    pub scenarios: usize,
    /// Objects per scenario (the shipped policy is for 10).
    #[arg(long, default_value_t = 10)]
    pub objects: usize,
    /// Policy file for `ppo` [default: the shipped policy].
    #[arg(long, value_name = "FILE", conflicts_with = "train_steps")]
    pub policy: Option<PathBuf>,
    /// Train a policy here first, for this many steps, on the catalog's train split.
    #[arg(long)]
    pub train_steps: Option<u64>,
    /// Planners, comma-separated (options as NAME[key=value;…]).
    #[arg(long, default_value = DEFAULT_PLANNERS)]
    pub planners: String,
    /// Seed of the scenario draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seed of the randomised planners and of training.
    #[arg(long, default_value_t = 0)]
    pub planner_seed: u64,
    /// Start over instead of resuming the run in --out.
    #[arg(long)]
    pub restart: bool,
}

/// The seed paper's Tables I and II (its own data, Python on an M1).
const SEED_NUMBERS: [(&str, f64, f64); 3] = [
    ("ppo", 49_186.0, 0.135),
    ("ga", 55_239.0, 546.6),
    ("greedy", 56_971.0, 0.326),
];

#[derive(Parser)]
struct TrainCli {
    #[command(flatten)]
    args: crate::cmd_train::TrainArgs,
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    if args.scenarios == 0 {
        bail!("--scenarios must be at least 1");
    }
    // Bad specs fail here, before scenarios are sampled; built for real below, once the
    // policy is known.
    crate::planner_spec::build_list(&args.planners, args.policy.as_deref())?;
    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let scenario_dir = out.join("scenarios");
    if args.restart || !scenario_dir.exists() {
        let _ = std::fs::remove_dir_all(&scenario_dir);
        crate::cmd_plan::sample_into(
            &args.catalog,
            "eval",
            args.scenarios,
            args.objects,
            args.seed,
            &scenario_dir,
        )?;
    } else {
        eprintln!(
            "using the scenarios sampled earlier in {}",
            scenario_dir.display()
        );
    }

    let mut trained_curve = None;
    let policy_path = match (args.train_steps, &args.policy) {
        (Some(steps), _) => {
            let dir = out.join("training");
            let mut argv: Vec<String> = vec![
                "train".into(),
                "--out".into(),
                dir.display().to_string(),
                "--steps".into(),
                steps.to_string(),
                "--objects".into(),
                args.objects.to_string(),
                "--seed".into(),
                args.planner_seed.to_string(),
            ];
            if let Some(c) = &args.catalog.catalog {
                argv.extend(["--catalog".into(), c.display().to_string()]);
            }
            if args.restart {
                let _ = std::fs::remove_dir_all(&dir);
            } else {
                argv.push("--resume".into());
            }
            let cli = TrainCli::try_parse_from(&argv).map_err(|e| anyhow!("{e}"))?;
            let policy = dir.join(crate::cmd_train::POLICY);
            if policy.exists() && !args.restart {
                eprintln!("using the policy trained earlier in {}", dir.display());
            } else {
                crate::cmd_train::run(&cli.args)?;
            }
            trained_curve = Some(dir.join(crate::cmd_train::LEARNING_CURVE));
            Some(policy)
        }
        (None, p) => p.clone(),
    };
    let named = crate::planner_spec::build_list(&args.planners, policy_path.as_deref())?;
    let planners: Vec<String> = named.iter().map(|p| p.label.clone()).collect();
    let (rows, failures) = evaluate(
        &scenario_dir,
        &named,
        out,
        &EvalOptions {
            seed: args.planner_seed,
            restart: args.restart,
            sequential: false,
            disturb: None,
        },
    )?;

    let catalog_name = args.catalog.catalog.as_ref().map_or_else(
        || kessler_synth::default_dataset().description.to_string(),
        |p| p.display().to_string(),
    );
    let policy_name = match (&args.train_steps, &policy_path) {
        (Some(s), _) => format!("trained here for {s} steps"),
        (None, Some(p)) => p.display().to_string(),
        (None, None) => "the shipped policy (docs/ppo.md)".to_string(),
    };
    let table = Table::new(&rows, &planners);
    let seed_md = seed_comparison(&table);
    let mut md = write_report(
        &rows,
        &failures,
        &planners,
        out,
        "kessler reproduce: the seed paper's experiment",
        Some(&seed_md),
        None,
    )?;
    md.insert_str(
        md.find('\n').map_or(0, |i| i + 1),
        &format!(
            "\nCatalogue: {catalog_name}. {} evaluation scenarios of {} objects from the evaluation split (70/15/15, split seed 2024), scenario seed {}, paper transfer model. PPO policy: {policy_name}. Command: `kessler reproduce {}`.\n",
            args.scenarios,
            args.objects,
            args.seed,
            std::env::args().skip(2).collect::<Vec<_>>().join(" ")
        ),
    );
    md += &gap_section(&rows, &planners, out)?;
    if let Some(curve) = &trained_curve
        && curve.exists()
    {
        std::fs::copy(curve, out.join("learning_curve.png"))
            .with_context(|| format!("cannot copy {}", curve.display()))?;
        md += "\n## Training\n\n![Learning curve](learning_curve.png)\n";
    }
    write_atomic_str(&out.join("summary.md"), &md)?;
    write_html(out, &md)?;
    eprintln!(
        "wrote {} results ({} runs without a plan): {}, {}, {}",
        rows.len(),
        failures.len(),
        out.join("results.csv").display(),
        out.join("summary.md").display(),
        out.join("report.html").display()
    );
    Ok(())
}

/// The seed's Table I/II numbers beside ours.
fn seed_comparison(table: &Table) -> String {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mut s = String::from(
        "### Beside the seed paper (its own data — 2023 objects, Python on an M1)\n\n\
         | planner | seed mean TTR [s] | kessler mean TTR [s] | seed mean execution [s] | kessler mean execution [s] |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for p in &table.planners {
        let base = p.split('[').next().unwrap_or(p);
        let seed = SEED_NUMBERS.iter().find(|(n, _, _)| *n == base);
        let _ = writeln!(
            s,
            "| {p} | {} | {:.0} | {} | {:.4} |",
            seed.map_or("—".into(), |x| format!("{:.0}", x.1)),
            mean(&table.ttr[p]),
            seed.map_or("—".into(), |x| format!("{}", x.2)),
            mean(&table.exec[p]),
        );
    }
    s += "\nThe seed's TTRs come from other objects and epochs, so compare planners within a \
          column; the seed claims PPO −13.7 % vs greedy and −11.0 % vs GA.\n";
    s
}

/// Optimality gap of each planner to the best tour known for each scenario (a proven optimum
/// when `exact` proved one), a table and the gaps' distribution.
fn gap_section(rows: &[ResultRow], planners: &[String], out: &Path) -> Result<String> {
    let mut best: BTreeMap<&str, (f64, bool)> = BTreeMap::new();
    for r in rows {
        let e = best.entry(&r.scenario).or_insert((f64::INFINITY, false));
        if r.ttr_s < e.0 {
            e.0 = r.ttr_s;
        }
        e.1 |= r.proven == Some(true);
    }
    let proven = best.values().filter(|b| b.1).count();
    let mut gaps: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in rows {
        let b = best[r.scenario.as_str()].0;
        gaps.entry(r.planner.clone())
            .or_default()
            .push(100.0 * (r.ttr_s - b) / b);
    }
    let mut s = format!(
        "## Optimality gap\n\nGap = (TTR − best TTR known for the scenario) / best, over every planner's tour; \
         for {proven} of {} scenarios the best is a proven optimum (`exact` finished within its limit).\n\n\
         | planner | scenarios | mean gap | median gap | worst gap | best known found |\n|---|---:|---:|---:|---:|---:|\n",
        best.len()
    );
    for p in planners {
        let Some(g) = gaps.get(p) else { continue };
        let mut v = g.clone();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        let _ = writeln!(
            s,
            "| {p} | {n} | {:.2} % | {median:.2} % | {:.2} % | {} |",
            v.iter().sum::<f64>() / n as f64,
            v[n - 1],
            v.iter().filter(|&&x| x <= 1e-9).count()
        );
    }
    if !gaps.is_empty() {
        gap_plot(&out.join("gap_distribution.png"), &gaps, planners)?;
        s += "\n![Gap distribution](gap_distribution.png)\n";
    }
    Ok(s)
}

/// Empirical distribution of the gaps: share of scenarios with gap ≤ x, one curve a planner.
fn gap_plot(path: &Path, gaps: &BTreeMap<String, Vec<f64>>, planners: &[String]) -> Result<()> {
    let max = gaps
        .values()
        .flatten()
        .copied()
        .fold(0.0f64, f64::max)
        .max(1.0);
    let err = |e: String| anyhow!("cannot draw {}: {e}", path.display());
    produce_atomic(path, |tmp| {
        init_fonts();
        let root = BitMapBackend::new(tmp, (1100, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Optimality gap to the best known tour, per scenario",
                (FONT, 22),
            )
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..max * 1.05, 0.0..1.05)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("gap [%]")
            .y_desc("share of scenarios with gap ≤ x")
            .label_style((FONT, 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for (k, p) in planners.iter().enumerate() {
            let Some(g) = gaps.get(p) else { continue };
            let mut v = g.clone();
            v.sort_by(f64::total_cmp);
            let n = v.len() as f64;
            let mut pts = vec![(0.0, 0.0)];
            for (i, x) in v.iter().enumerate() {
                pts.push((*x, i as f64 / n));
                pts.push((*x, (i + 1) as f64 / n));
            }
            pts.push((max * 1.05, 1.0));
            let c = crate::report::COLORS[k % crate::report::COLORS.len()];
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| err(e.to_string()))?
                .label(p.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
        Ok(())
    })
}

/// `report.html`: the summary rendered to HTML with every figure inlined (data URIs), so the
/// one file opens offline; each figure also links to its PNG beside it.
pub fn write_html(out: &Path, md: &str) -> Result<()> {
    let parser = pulldown_cmark::Parser::new_ext(md, pulldown_cmark::Options::ENABLE_TABLES);
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, parser);
    // Inline every <img src="X.png"> whose file exists beside the report.
    let mut html_body = String::with_capacity(body.len());
    let mut rest = body.as_str();
    while let Some(i) = rest.find("<img src=\"") {
        let (head, tail) = rest.split_at(i + "<img src=\"".len());
        html_body += head;
        let end = tail.find('"').unwrap_or(0);
        let src = &tail[..end];
        let file = out.join(src);
        match std::fs::read(&file) {
            Ok(bytes) if src.ends_with(".png") && !src.contains('/') => {
                html_body += "data:image/png;base64,";
                html_body += &base64::engine::general_purpose::STANDARD.encode(bytes);
                html_body += "\" data-file=\"";
                html_body += src;
            }
            _ => html_body += src,
        }
        rest = &tail[end..];
    }
    html_body += rest;
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>kessler report</title>\n<style>\n{CSS}\n</style>\n</head>\n<body>\n<main>\n{html_body}\n<footer>Made by kessler {}. Every figure is embedded; the PNG files beside this report are the same pictures.</footer>\n</main>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    write_atomic_str(&out.join("report.html"), &html)
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;color:#1d2327;background:#f6f7f9;margin:0}\
main{max-width:1150px;margin:0 auto;padding:24px 32px;background:#fff;box-shadow:0 0 12px rgba(0,0,0,.06)}\
h1{font-size:1.7em;border-bottom:3px solid #1f77b4;padding-bottom:.3em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}\
table{border-collapse:collapse;margin:1em 0;font-size:.92em}th,td{border:1px solid #d0d4d9;padding:4px 10px}\
th{background:#eef2f6}td{font-variant-numeric:tabular-nums}tr:nth-child(even) td{background:#fafbfc}\
img{max-width:100%;height:auto;border:1px solid #e3e6ea;margin:.6em 0}code{background:#f0f2f4;padding:1px 4px;border-radius:3px}\
footer{margin-top:2em;color:#6b7280;font-size:.85em}";
