//! summary.md of an evaluation of fleets (objective `min-cost`): each planner's cost,
//! missions, Δv and time, then each planner against the first on the scenarios both planned,
//! with a paired 95 % interval of the cost it saves.

use crate::rows::ResultRow;
use crate::stats::{Moments, paired};

/// The fleet evaluation's summary (Markdown).
pub fn fleet_summary_markdown(rows: &[ResultRow], planners: &[String], title: &str) -> String {
    let by = |p: &str| -> Vec<&ResultRow> { rows.iter().filter(|r| r.planner == p).collect() };
    let cost = |x: &ResultRow| x.cost_meur.unwrap_or(f64::NAN);
    let ci = |m: &Moments, n: usize| 1.96 * (m.variance / n.max(1) as f64).sqrt();
    let mut s = format!("# {title}\n\n");
    s += "Objective `min-cost`: every target removed, missions one after another; a mission \
          costs c + α (m0 − m_dry)² (MEUR). Each plan is flown with the scenario's drift legs \
          and re-flown by `Problem::fly_fleet` on resume and merge.\n\n";
    s += "| planner | runs | cost [MEUR] (mean ± 95 %) | missions | Δv [km/s] | exec mean [s] | exec max [s] |\n";
    s += "|---|---:|---:|---:|---:|---:|---:|\n";
    for p in planners {
        let r = by(p);
        if r.is_empty() {
            continue;
        }
        let col = |f: &dyn Fn(&ResultRow) -> f64| {
            let v: Vec<f64> = r.iter().map(|x| f(x)).collect();
            Moments::of(&v)
        };
        let c = col(&cost);
        let missions = col(&|x| x.missions.unwrap_or(0) as f64);
        let dv = col(&|x| x.total_dv_km_s);
        let exec = col(&|x| x.exec_s);
        let exec_max = r.iter().map(|x| x.exec_s).fold(0.0, f64::max);
        s += &format!(
            "| {p} | {} | {:.3} ± {:.3} | {:.2} | {:.3} | {:.3} | {:.3} |\n",
            r.len(),
            c.mean,
            ci(&c, r.len()),
            missions.mean,
            dv.mean,
            exec.mean,
            exec_max
        );
    }
    let Some(base) = planners.first() else {
        return s;
    };
    s += &format!(
        "\nAgainst {base}, on the scenarios both planned (paired; the cost each saves, MEUR):\n\n\
         | planner | pairs | mean saving | 95 % interval | cheaper than {base} | wins / losses |\n\
         |---|---:|---:|---:|---:|---:|\n"
    );
    let base_rows = by(base);
    for p in planners.iter().skip(1) {
        let (mine, theirs) = crate::rows::paired_values(&by(p), &base_rows, cost);
        // `paired(a, b)` reports b − a and counts a < b as a win: the saving of this planner.
        match paired(&mine, &theirs) {
            Some(t) => {
                s += &format!(
                    "| {p} | {} | {:+.3} | [{:+.3}, {:+.3}] | {:+.2} % | {} / {} |\n",
                    mine.len(),
                    t.mean_diff,
                    t.ci95_low,
                    t.ci95_high,
                    t.mean_reduction_pct,
                    t.wins,
                    t.losses
                );
            }
            None => s += &format!("| {p} | {} | - | - | - | - |\n", mine.len()),
        }
    }
    s
}
