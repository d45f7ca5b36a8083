//! The evaluation summary: result rows → `summary.md` (the seed's Table I and II layout, a
//! one-way ANOVA, paired comparisons with confidence intervals, optimality gaps, disturbed
//! runs) and its figures.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use kessler_io::write_atomic;
use kessler_orbits::summary::quantile_sorted;

use crate::error::Result;
use crate::plot::{box_plot, ecdf_plot};
use crate::rows::{FailureRow, ResultRow};
use crate::stats::{Moments, one_way_anova, paired};

/// Results grouped by planner, each in scenario order; only scenarios every planner solved.
pub struct Table {
    pub scenarios: Vec<String>,
    pub planners: Vec<String>,
    /// planner → (ttr per scenario, exec per scenario)
    pub ttr: BTreeMap<String, Vec<f64>>,
    pub exec: BTreeMap<String, Vec<f64>>,
    /// Scenarios left out because some planner has no result for them.
    pub incomplete: Vec<String>,
}

impl Table {
    pub fn new(rows: &[ResultRow], planner_order: &[String]) -> Self {
        let mut scenarios: Vec<String> = rows.iter().map(|r| r.scenario.clone()).collect();
        scenarios.sort();
        scenarios.dedup();
        let mut by: BTreeMap<(&str, &str), &ResultRow> = BTreeMap::new();
        for r in rows {
            by.insert((r.scenario.as_str(), r.planner.as_str()), r);
        }
        let planners: Vec<String> = planner_order
            .iter()
            .filter(|p| rows.iter().any(|r| &r.planner == *p))
            .cloned()
            .collect();
        let (complete, incomplete): (Vec<String>, Vec<String>) =
            scenarios.into_iter().partition(|s| {
                planners
                    .iter()
                    .all(|p| by.contains_key(&(s.as_str(), p.as_str())))
            });
        let mut ttr = BTreeMap::new();
        let mut exec = BTreeMap::new();
        for p in &planners {
            let get = |f: fn(&ResultRow) -> f64| -> Vec<f64> {
                complete
                    .iter()
                    .map(|s| f(by[&(s.as_str(), p.as_str())]))
                    .collect()
            };
            ttr.insert(p.clone(), get(|r| r.ttr()));
            exec.insert(p.clone(), get(|r| r.exec_s));
        }
        Self {
            scenarios: complete,
            planners,
            ttr,
            exec,
            incomplete,
        }
    }
}

fn moments_table(
    out: &mut String,
    title: &str,
    unit: &str,
    data: &BTreeMap<String, Vec<f64>>,
    planners: &[String],
) {
    let _ = writeln!(out, "### {title}\n");
    let _ = writeln!(
        out,
        "| planner | count | sum [{unit}] | average [{unit}] | variance [{unit}²] |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|");
    for p in planners {
        let m = Moments::of(&data[p]);
        let variance = if m.count < 2 {
            "— (one sample: no n − 1 variance)".to_string()
        } else {
            format!("{:.4e}", m.variance)
        };
        let mean = if m.count == 0 {
            "— (no sample)".to_string()
        } else {
            format!("{:.4}", m.mean)
        };
        let _ = writeln!(
            out,
            "| {p} | {} | {:.4} | {mean} | {variance} |",
            m.count, m.sum
        );
    }
    out.push('\n');
}

/// The markdown summary. `title` heads it; `seed_reference` (optional) is inserted after the
/// tables (e.g. the seed paper's own numbers).
pub fn summary_markdown(table: &Table, title: &str, seed_reference: Option<&str>) -> String {
    let mut out = format!("# {title}\n\n");
    let _ = writeln!(
        out,
        "{} scenarios, planners: {}.{}\n",
        table.scenarios.len(),
        table.planners.join(", "),
        if table.incomplete.is_empty() {
            String::new()
        } else {
            format!(
                " {} scenario(s) left out because a planner found no feasible tour: {}.",
                table.incomplete.len(),
                table.incomplete.join(", ")
            )
        }
    );
    moments_table(
        &mut out,
        "Table I — time to rendezvous (TTR)",
        "s",
        &table.ttr,
        &table.planners,
    );
    moments_table(
        &mut out,
        "Table II — execution time",
        "s",
        &table.exec,
        &table.planners,
    );
    out += "Variance is the sample variance (n − 1). Execution time is the wall time from start \
            to complete sequence, legs included, as the seed measures it.\n\n";
    if let Some(r) = seed_reference {
        out += r;
        out += "\n";
    }
    anova_section(&mut out, table);
    paired_section(&mut out, table);
    out
}

/// The one-way ANOVA of TTR across the planners.
fn anova_section(out: &mut String, table: &Table) {
    let groups: Vec<&[f64]> = table
        .planners
        .iter()
        .map(|p| table.ttr[p].as_slice())
        .collect();
    *out += "### One-way ANOVA of TTR across planners\n\n";
    match one_way_anova(&groups) {
        Some(a) => {
            let _ = writeln!(
                out,
                "F({}, {}) = {:.4}, p = {:.4e}\n",
                a.df_between, a.df_within, a.f, a.p
            );
        }
        None => *out += "undefined (fewer than two planners or no variance)\n\n",
    }
}

/// Each pair of planners compared on TTR, scenario by scenario.
fn paired_section(out: &mut String, table: &Table) {
    *out += "### Paired comparisons of TTR\n\n\
            Each pair of planners once, the one with the lower mean TTR as A. Mean reduction = \
            100 · (mean TTR of B − mean TTR of A) / mean TTR of B. Δ = mean per-scenario \
            difference B − A with its 95 % confidence interval; p from a paired t-test; W/L = \
            scenarios where A is shorter / longer.\n\n";
    *out += "| A | B | mean reduction | Δ [s] | 95 % CI [s] | t | p | W/L |\n|---|---|---:|---:|---|---:|---:|---:|\n";
    let mean = |p: &String| Moments::of(&table.ttr[p]).mean;
    for (i, x) in table.planners.iter().enumerate() {
        for y in &table.planners[i + 1..] {
            let (a, b) = if mean(y) < mean(x) { (y, x) } else { (x, y) };
            match paired(&table.ttr[a], &table.ttr[b]) {
                Some(c) => {
                    let (t, p) = if c.t.is_finite() && c.p.is_finite() {
                        (format!("{:.3}", c.t), format!("{:.3e}", c.p))
                    } else {
                        ("—".into(), "— (every difference equal: no t-test)".into())
                    };
                    let reduction = if c.mean_reduction_pct.is_finite() {
                        format!("{:+.2} %", c.mean_reduction_pct)
                    } else {
                        "— (mean TTR of B is 0)".into()
                    };
                    let _ = writeln!(
                        out,
                        "| {a} | {b} | {reduction} | {:.1} | [{:.1}, {:.1}] | {t} | {p} | {}/{} |",
                        c.mean_diff, c.ci95_low, c.ci95_high, c.wins, c.losses
                    );
                }
                None => {
                    let _ = writeln!(
                        out,
                        "| {a} | {b} | — | — | — (fewer than two paired scenarios) | — | — | — |"
                    );
                }
            }
        }
    }
    out.push('\n');
}

/// The summary section on disturbed runs (empty without them).
pub fn disturbance_markdown(
    rows: &[ResultRow],
    planners: &[String],
    mean_s: Option<f64>,
) -> String {
    let mut out = String::new();
    if rows.iter().all(|r| r.disturbed_ttr_s.is_none()) {
        return out;
    }
    out += "## Dynamic decision-making: removals that take longer than planned\n\n";
    if let Some(m) = mean_s {
        let _ = writeln!(
            out,
            "Each object's service time gets an extra exponential delay of mean {m:.0} s (the same draws for every planner). Online planners re-plan from where the chaser really is after each rendezvous; the others fly the plan they made beforehand, each leg leaving when the chaser is ready.\n"
        );
    }
    out += "| planner | mode | scenarios | mean planned TTR (s) | mean disturbed TTR (s) | increase |\n|---|---|---:|---:|---:|---:|\n";
    for p in planners {
        let both: Vec<(f64, f64, bool)> = rows
            .iter()
            .filter(|r| &r.planner == p)
            .filter_map(|r| Some((r.ttr(), r.disturbed_ttr_s?, r.replanned.unwrap_or(false))))
            .collect();
        if both.is_empty() {
            continue;
        }
        let n = both.len() as f64;
        let planned = both.iter().map(|b| b.0).sum::<f64>() / n;
        let disturbed = both.iter().map(|b| b.1).sum::<f64>() / n;
        let _ = writeln!(
            out,
            "| {p} | {} | {} | {planned:.0} | {disturbed:.0} | {:+.1} % |",
            if both[0].2 {
                "online re-planning"
            } else {
                "fixed plan"
            },
            both.len(),
            100.0 * (disturbed / planned - 1.0)
        );
    }
    out.push('\n');
    out
}

/// Optimality gaps: per planner, 100 · (TTR − best TTR known for the scenario) / best, over
/// the scenarios every planner solved.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaps {
    /// planner → gap per scenario, %, in the table's scenario order.
    pub by_planner: BTreeMap<String, Vec<f64>>,
    /// Scenarios whose best known tour is a proven optimum (`exact` finished in its limit).
    pub proven: usize,
    pub scenarios: usize,
}

impl Gaps {
    pub fn new(rows: &[ResultRow], table: &Table) -> Self {
        let mut best: BTreeMap<&str, (f64, bool)> = BTreeMap::new();
        for r in rows
            .iter()
            .filter(|r| table.scenarios.contains(&r.scenario))
        {
            let e = best.entry(&r.scenario).or_insert((f64::INFINITY, false));
            e.0 = e.0.min(r.ttr());
            e.1 |= r.proven == Some(true);
        }
        let by_planner = table
            .planners
            .iter()
            .map(|p| {
                let gaps = table
                    .scenarios
                    .iter()
                    .zip(&table.ttr[p])
                    .map(|(s, t)| {
                        let b = best[s.as_str()].0;
                        100.0 * (t - b) / b
                    })
                    .collect();
                (p.clone(), gaps)
            })
            .collect();
        Self {
            by_planner,
            proven: best.values().filter(|b| b.1).count(),
            scenarios: best.len(),
        }
    }

    /// The gap table (markdown).
    pub fn markdown(&self, planners: &[String]) -> String {
        let mut s = format!(
            "## Optimality gap\n\nGap = (TTR − best TTR known for the scenario) / best, over every planner's tour; \
             for {} of {} scenarios the best is a proven optimum (`exact` finished within its limit).\n\n\
             | planner | scenarios | mean gap | median gap | worst gap | best known found |\n|---|---:|---:|---:|---:|---:|\n",
            self.proven, self.scenarios
        );
        for p in planners {
            let Some(g) = self.by_planner.get(p).filter(|g| !g.is_empty()) else {
                continue;
            };
            let mut v = g.clone();
            v.sort_by(f64::total_cmp);
            let n = v.len();
            let median = quantile_sorted(&v, 0.5);
            let _ = writeln!(
                s,
                "| {p} | {n} | {:.2} % | {median:.2} % | {:.2} % | {} |",
                v.iter().sum::<f64>() / n as f64,
                v[n - 1],
                v.iter().filter(|&&x| x <= 1e-9).count()
            );
        }
        s
    }
}

/// What a report is about.
#[derive(Debug, Clone, Default)]
pub struct ReportOptions<'a> {
    pub title: &'a str,
    /// Inserted after the description line (where the data came from, the command).
    pub description: Option<&'a str>,
    /// Inserted after the tables (e.g. the seed paper's own numbers).
    pub seed_reference: Option<&'a str>,
    /// The mean extra service time of disturbed runs, s.
    pub disturb_mean_s: Option<f64>,
    /// Add the optimality-gap table and its figure.
    pub gaps: bool,
}

/// File names of the figures of a report.
pub const TTR_FIGURE: &str = "ttr_by_planner.png";
pub const EXEC_FIGURE: &str = "exec_time_by_planner.png";
pub const GAP_FIGURE: &str = "gap_distribution.png";

/// Writes `summary.md` and its figures into `out` for finished rows; returns the markdown.
pub fn write_report(
    rows: &[ResultRow],
    failures: &[FailureRow],
    planners: &[String],
    out: &Path,
    options: &ReportOptions<'_>,
) -> Result<String> {
    let table = Table::new(rows, planners);
    let mut md = summary_markdown(&table, options.title, options.seed_reference);
    let mut at = md.find('\n').map_or(0, |i| i + 1);
    if let Some(d) = options.description {
        let d = format!("\n{d}\n");
        md.insert_str(at, &d);
        at += d.len();
    }
    md.insert_str(at, &format!("\n{}", findings_section(rows, planners, out)?));
    md += &disturbance_markdown(rows, planners, options.disturb_mean_s);
    if !failures.is_empty() {
        md += "### Runs without a plan\n\n";
        for f in failures {
            let _ = writeln!(md, "- {f}");
        }
        md.push('\n');
    }
    if !table.scenarios.is_empty() {
        box_plot(
            &out.join(TTR_FIGURE),
            "Time to rendezvous by planner",
            "TTR [s]",
            &table.ttr,
            &table.planners,
            false,
        )?;
        box_plot(
            &out.join(EXEC_FIGURE),
            "Execution time by planner",
            "execution time [s] (log scale)",
            &table.exec,
            &table.planners,
            true,
        )?;
        let _ = writeln!(
            md,
            "![TTR by planner]({TTR_FIGURE})\n\n![Execution time by planner]({EXEC_FIGURE})\n\n\
             Boxes span the quartiles with the median inside; whiskers reach the furthest scenario within 1.5 × the box height; dots are the scenarios beyond.\n"
        );
        if options.gaps {
            let gaps = Gaps::new(rows, &table);
            md += &gaps.markdown(&table.planners);
            ecdf_plot(
                &out.join(GAP_FIGURE),
                "Optimality gap to the best known tour, per scenario",
                "gap [%]",
                &gaps.by_planner,
                &table.planners,
            )?;
            let _ = writeln!(md, "\n![Gap distribution]({GAP_FIGURE})");
        }
    }
    write_atomic(&out.join("summary.md"), md.as_bytes())?;
    Ok(md)
}

/// The report's opening: which planner is best at which time, and the Pareto chart
/// (`pareto.png` in `out`); empty when fewer than two planners solved a common scenario.
fn findings_section(rows: &[ResultRow], planners: &[String], out: &Path) -> Result<String> {
    match crate::findings::findings(rows, planners) {
        Some(f) => {
            f.plot(&out.join(crate::findings::PARETO_FIGURE))?;
            Ok(f.markdown(true))
        }
        None => Ok(String::new()),
    }
}

/// `md` with the 3D view's section right after its findings (the report's first section), not
/// at its end where a reader never gets to it.
pub fn with_view_near_the_top(md: &str, view: &str) -> String {
    let after = md.find("## Findings").map_or(0, |f| f + 1);
    match md[after..].find("\n## ") {
        Some(k) => {
            let at = after + k + 1;
            format!("{}{view}\n{}", &md[..at], &md[at..])
        }
        None => format!("{md}\n{view}"),
    }
}

/// File name of the 3D view of a report's scenario.
pub fn view_file(scenario: &str) -> String {
    format!("view-{scenario}.html")
}

/// Writes the 3D view of one scenario (the first every planner solved) with every planner's
/// plan into `out`, and returns the report's paragraph that links it (empty when no plan
/// flies).
pub fn write_view_section(
    rows: &[ResultRow],
    planners: &[String],
    scenarios: &[crate::NamedScenario],
    out: &Path,
) -> Result<String> {
    let table = Table::new(rows, planners);
    let Some(name) = table.scenarios.first() else {
        return Ok(String::new());
    };
    // A fleet's picture is `fleet solve`'s (report.md, gantt.png, raan.png), not this view.
    let Some(scenario) = scenarios
        .iter()
        .find(|s| &s.name == name)
        .and_then(|s| s.scenario.as_legs())
    else {
        return Ok(String::new());
    };
    let picked: Vec<(String, Vec<kessler_planners::Dest>)> = planners
        .iter()
        .filter_map(|p| rows.iter().find(|r| &r.scenario == name && &r.planner == p))
        .filter_map(|r| Some((r.planner.clone(), r.stops(scenario).ok()?)))
        .collect();
    let title = format!("kessler view — {name}");
    let html = kessler_trajectory::view::stops_view_html(scenario, &picked, &title)
        .map_err(|e| crate::EvalError::Invalid(format!("the 3D view of {name}: {e}")))?;
    let Some(html) = html else {
        return Ok(String::new());
    };
    let file = view_file(name);
    write_atomic(&out.join(&file), html.as_bytes())?;
    Ok(format!(
        "## 3D view\n\n[Open `{file}`]({file}): scenario `{name}` in 3D, every planner's plan of it \
         to switch between, with a time slider (docs/viewer.md). It is a separate page beside this report.\n"
    ))
}

/// `summary.md` and its figures for a finished evaluation, and `report.html` (the same with
/// the figures inlined, and the 3D view of one scenario when `scenarios` are at hand): the one
/// report of `kessler evaluate`, `kessler merge` and Python's `evaluate`, so that each writes
/// what the others do.
pub fn write_evaluation_report(
    done: &crate::Evaluation,
    planners: &[String],
    out: &Path,
    disturb_mean_s: Option<f64>,
    scenarios: Option<&[crate::NamedScenario]>,
) -> Result<String> {
    let mut md = evaluation_markdown(done, planners, out, disturb_mean_s)?;
    if let Some(scenarios) = scenarios {
        let view = write_view_section(&done.rows, planners, scenarios, out)?;
        if !view.is_empty() {
            md = with_view_near_the_top(&md, &view);
            write_atomic(&out.join("summary.md"), md.as_bytes())?;
        }
    }
    crate::html::write_html(out, &md)?;
    Ok(md)
}

fn evaluation_markdown(
    done: &crate::Evaluation,
    planners: &[String],
    out: &Path,
    disturb_mean_s: Option<f64>,
) -> Result<String> {
    // The objective decides what is said: a campaign's rows carry visits and weights, not a
    // time to visit every object.
    let subset = done.rows.iter().any(|r| {
        r.objective
            .as_deref()
            .and_then(|o| kessler_planners::Objective::parse(o).ok())
            .is_some_and(|o| !o.visits_all())
    });
    let fleet = done
        .rows
        .iter()
        .any(|r| r.objective.as_deref() == Some("min-cost"));
    if fleet {
        let scenarios: std::collections::HashSet<&str> =
            done.rows.iter().map(|r| r.scenario.as_str()).collect();
        let md = crate::fleet_eval::fleet_summary_markdown(
            &done.rows,
            planners,
            &format!("Fleet evaluation: {} scenarios", scenarios.len()),
        );
        kessler_io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
        return Ok(md);
    }
    if subset {
        let scenarios: std::collections::HashSet<&str> =
            done.rows.iter().map(|r| r.scenario.as_str()).collect();
        let mut md = crate::campaign_eval::campaign_summary_markdown(
            &done.rows,
            planners,
            &format!("Campaign evaluation: {} scenarios", scenarios.len()),
        );
        let at = md.find('\n').map_or(0, |i| i + 1);
        md.insert_str(
            at,
            &format!("\n{}", findings_section(&done.rows, planners, out)?),
        );
        kessler_io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
        return Ok(md);
    }
    write_report(
        &done.rows,
        &done.failures,
        planners,
        out,
        &ReportOptions {
            title: "kessler evaluation",
            disturb_mean_s,
            ..ReportOptions::default()
        },
    )
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_3d_view_comes_right_after_the_findings() {
        let md = "# R\n\n## Findings\n\nbest\n\n## Table\n\nrows\n";
        let out = super::with_view_near_the_top(md, "## 3D view\n\nlink\n");
        let (f, v, t) = (
            out.find("## Findings").unwrap(),
            out.find("## 3D view").unwrap(),
            out.find("## Table").unwrap(),
        );
        assert!(f < v && v < t, "{out}");
        assert_eq!(super::with_view_near_the_top("# R\n", "V\n"), "# R\n\nV\n");
    }

    use super::*;

    fn row(s: &str, p: &str, ttr: f64) -> ResultRow {
        ResultRow {
            scenario: s.into(),
            planner: p.into(),
            ttr_s: Some(ttr),
            total_dv_km_s: 1.0,
            exec_s: 0.01,
            sequence: "1 2".into(),
            ..ResultRow::default()
        }
    }

    #[test]
    fn table_keeps_only_complete_scenarios_and_summary_has_the_means() {
        let rows = vec![
            row("s1", "greedy", 100.0),
            row("s1", "ga", 90.0),
            row("s2", "greedy", 200.0),
            row("s2", "ga", 180.0),
            row("s3", "greedy", 300.0),
        ];
        let t = Table::new(&rows, &["greedy".into(), "ga".into()]);
        assert_eq!(t.scenarios, vec!["s1", "s2"]);
        assert_eq!(t.incomplete, vec!["s3"]);
        let md = summary_markdown(&t, "test", None);
        assert!(md.contains("| greedy | 2 | 300.0000 | 150.0000 |"), "{md}");
        assert!(md.contains("| ga | 2 | 270.0000 | 135.0000 |"), "{md}");
        assert!(md.contains("| ga | greedy | +10.00 % |"), "{md}");
        assert!(!md.contains("| greedy | ga |"), "each pair once: {md}");
        let gaps = Gaps::new(&rows, &t);
        assert_eq!(gaps.by_planner["ga"], vec![0.0, 0.0]);
        assert!((gaps.by_planner["greedy"][0] - 100.0 * 10.0 / 90.0).abs() < 1e-9);
    }
}
