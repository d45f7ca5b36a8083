//! The evaluation report: `results.csv` rows → `summary.md` (the seed's Table I and II layout,
//! ANOVA, paired comparisons) and the PNG figures (TTR per scenario, execution time per
//! scenario on a log axis).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::output::produce_atomic;
use crate::plot::{FONT, init_fonts};
use crate::stats::{Moments, one_way_anova, paired};

/// One planner on one scenario (a row of `results.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub scenario: String,
    pub planner: String,
    pub ttr_s: f64,
    pub total_dv_km_s: f64,
    pub exec_s: f64,
    /// NORAD ids in visiting order, space-separated.
    pub sequence: String,
    /// With `--disturb`: the TTR when removals take longer than planned.
    #[serde(default)]
    pub disturbed_ttr_s: Option<f64>,
    /// With `--disturb`: whether the planner re-planned after each rendezvous (online) or its
    /// plan was flown as made.
    #[serde(default)]
    pub replanned: Option<bool>,
    /// Whether the planner proved its tour optimal (exact planners; empty otherwise).
    #[serde(default)]
    pub proven: Option<bool>,
}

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
            ttr.insert(p.clone(), get(|r| r.ttr_s));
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
        let _ = writeln!(
            out,
            "| {p} | {} | {:.4} | {:.4} | {:.4e} |",
            m.count, m.sum, m.mean, m.variance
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
    let groups: Vec<&[f64]> = table
        .planners
        .iter()
        .map(|p| table.ttr[p].as_slice())
        .collect();
    out += "### One-way ANOVA of TTR across planners\n\n";
    match one_way_anova(&groups) {
        Some(a) => {
            let _ = writeln!(
                out,
                "F({}, {}) = {:.4}, p = {:.4e}\n",
                a.df_between, a.df_within, a.f, a.p
            );
        }
        None => out += "undefined (fewer than two planners or no variance)\n\n",
    }
    out += "### Paired comparisons of TTR (row planner vs column planner)\n\n\
            Mean reduction = 100 · (mean TTR of B − mean TTR of A) / mean TTR of B; positive means \
            A's tours are shorter. Δ = mean per-scenario difference B − A with its 95 % confidence \
            interval; p from a paired t-test; W/L = scenarios where A is shorter / longer.\n\n";
    out += "| A | B | mean reduction | Δ [s] | 95 % CI [s] | t | p | W/L |\n|---|---|---:|---:|---|---:|---:|---:|\n";
    for a in &table.planners {
        for b in &table.planners {
            if a == b {
                continue;
            }
            if let Some(c) = paired(&table.ttr[a], &table.ttr[b]) {
                let _ = writeln!(
                    out,
                    "| {a} | {b} | {:+.2} % | {:.1} | [{:.1}, {:.1}] | {:.3} | {:.3e} | {}/{} |",
                    c.mean_reduction_pct,
                    c.mean_diff,
                    c.ci95_low,
                    c.ci95_high,
                    c.t,
                    c.p,
                    c.wins,
                    c.losses
                );
            }
        }
    }
    out.push('\n');
    out
}

pub const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A per-scenario line plot of one quantity for every planner (`log_y` for execution time).
pub fn per_scenario_plot(
    path: &Path,
    title: &str,
    y_desc: &str,
    data: &BTreeMap<String, Vec<f64>>,
    planners: &[String],
    log_y: bool,
) -> Result<()> {
    let n = planners.first().map_or(0, |p| data[p].len());
    if n == 0 {
        return Err(anyhow!("nothing to plot in {}", path.display()));
    }
    let all: Vec<f64> = planners
        .iter()
        .flat_map(|p| data[p].iter().copied())
        .filter(|v| v.is_finite())
        .collect();
    let (mut lo, mut hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if log_y {
        lo = lo.max(1e-7) / 2.0;
        // Head room for the legend (a decade).
        hi = hi.max(lo * 10.0) * 20.0;
    } else {
        let pad = ((hi - lo) * 0.08).max(1.0);
        lo -= pad;
        // Head room for the legend.
        hi += 3.0 * pad;
    }
    let err = |e: String| anyhow!("cannot draw {}: {e}", path.display());
    produce_atomic(path, |tmp| {
        init_fonts();
        let root = BitMapBackend::new(tmp, (1100, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc("scenario")
                    .x_label_formatter(&|v| format!("{v:.0}"))
                    .y_label_formatter(&|v| {
                        if v.abs() >= 100.0 {
                            format!("{v:.0}")
                        } else {
                            format!("{v}")
                        }
                    })
                    .y_desc(y_desc)
                    .label_style((FONT, 15))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
                for (i, p) in planners.iter().enumerate() {
                    let c = COLORS[i % COLORS.len()];
                    let pts: Vec<(f64, f64)> = data[p]
                        .iter()
                        .enumerate()
                        .map(|(k, v)| (k as f64, *v))
                        .collect();
                    chart
                        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                        .map_err(|e| err(e.to_string()))?
                        .label(p.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                        });
                    chart
                        .draw_series(pts.into_iter().map(|q| Circle::new(q, 3, c.filled())))
                        .map_err(|e| err(e.to_string()))?;
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 15))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
            }};
        }
        let x = -0.5..(n as f64 - 0.5);
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(title, (FONT, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80);
        if log_y {
            body!(
                builder
                    .build_cartesian_2d(x, (lo..hi).log_scale())
                    .map_err(|e| err(e.to_string()))?
            );
        } else {
            body!(
                builder
                    .build_cartesian_2d(x, lo..hi)
                    .map_err(|e| err(e.to_string()))?
            );
        }
        root.present().map_err(|e| err(e.to_string()))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(s: &str, p: &str, ttr: f64) -> ResultRow {
        ResultRow {
            disturbed_ttr_s: None,
            replanned: None,
            proven: None,
            scenario: s.into(),
            planner: p.into(),
            ttr_s: ttr,
            total_dv_km_s: 1.0,
            exec_s: 0.01,
            sequence: "1 2".into(),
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
    }
}
