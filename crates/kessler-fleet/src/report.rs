//! The report of a checked fleet campaign (`fleet solve` writes it beside the mission files):
//! a table per mission (debris, dates, Δv, m0, cost), the missions' Gantt chart and the
//! RAAN-drift picture of the chains.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use kessler_planners::fleet::FleetProblem;

use crate::check::CampaignReport;
use kessler_eval::Result;
use kessler_eval::plot::{Drawn, FONT, color, draw_png};

/// The files [`write_fleet_report`] writes in the folder: the report and its two figures.
pub const REPORT_FILES: [&str; 3] = ["report.md", "gantt.png", "raan.png"];

/// Writes `report.md`, `gantt.png` and `raan.png` in `dir`.
pub fn write_fleet_report(
    problem: &FleetProblem,
    r: &CampaignReport,
    dir: &Path,
    command: &str,
) -> Result<()> {
    let t0 = problem.rules.window_start_day;
    let mut md = String::new();
    let broken = r.violations.len() + r.missions.iter().map(|m| m.violations.len()).sum::<usize>();
    let _ = writeln!(md, "# Fleet campaign: {}\n", problem.name);
    let _ = writeln!(
        md,
        "**J = {:.3} MEUR** (cᵢ = {} MEUR for every mission, α = {} MEUR/kg²) — {} missions, {} of {} targets removed, {}.\n",
        r.j_meur,
        problem.cost.base_meur,
        problem.cost.alpha_meur_per_kg2,
        r.missions.len(),
        r.removed,
        r.targets,
        if broken == 0 {
            "every rule kept (`kessler fleet check`)".to_string()
        } else {
            format!("{broken} broken rules")
        }
    );
    let _ = writeln!(md, "Made by `{command}`. Days are MJD2000.\n");
    let _ = writeln!(
        md,
        "| mission | debris | first rendezvous | end | Δv [m/s] | m0 [kg] | cost [MEUR] |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|");
    for m in &r.missions {
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.1} | {} | {} |",
            m.file,
            m.targets.len(),
            m.first_day(),
            m.arrivals_day.last().copied().unwrap_or(f64::NAN) + problem.rules.stay_days,
            m.dv_km_s() * 1000.0,
            m.m0_kg.map_or("-".into(), |x| format!("{x:.1}")),
            m.cost_meur.map_or("-".into(), |x| format!("{x:.3}"))
        );
    }
    let _ = writeln!(md, "\n![Gantt chart of the missions](gantt.png)\n");
    let _ = writeln!(md, "![RAAN of the debris and the chains](raan.png)\n");
    let _ = writeln!(
        md,
        "The grey dots are every debris' node drifting under J2, seen from a frame that turns at their mean nodal rate; each coloured chain is one mission, a dot per rendezvous.\n"
    );
    for m in &r.missions {
        let _ = writeln!(md, "## {}\n", m.file);
        let _ = writeln!(
            md,
            "| # | debris | rendezvous [MJD2000] | day of the window | transfer Δv [m/s] |"
        );
        let _ = writeln!(md, "|---:|---:|---:|---:|---:|");
        for (k, (&id, &t)) in m.targets.iter().zip(&m.arrivals_day).enumerate() {
            let dv = if k == 0 {
                "launch".to_string()
            } else {
                format!("{:.1}", m.transfers_dv_km_s[k - 1] * 1000.0)
            };
            let _ = writeln!(md, "| {} | {id} | {t:.6} | {:.2} | {dv} |", k + 1, t - t0);
        }
        let _ = writeln!(md);
        for v in &m.violations {
            let _ = writeln!(md, "- BROKEN: {v}");
        }
    }
    let [report, gantt_png, raan_png] = REPORT_FILES;
    kessler_io::write_atomic(&dir.join(report), md.as_bytes())?;
    gantt(problem, r, &dir.join(gantt_png))?;
    raan(problem, r, &dir.join(raan_png))?;
    Ok(())
}

fn gantt(problem: &FleetProblem, r: &CampaignReport, path: &Path) -> Result<()> {
    let rules = &problem.rules;
    let t0 = rules.window_start_day;
    let span = rules.window_end_day - t0;
    let n = r.missions.len().max(1);
    draw_png(path, (1100, 120 + 34 * n as u32), |area| {
        let mut chart = ChartBuilder::on(area)
            .caption("Missions in the window", (FONT, 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(12)
            .build_cartesian_2d(0.0..span * 1.25, 0.0..n as f64)
            .drawn()?;
        chart
            .configure_mesh()
            .x_desc("days since the window opens")
            .disable_y_mesh()
            .y_labels(0)
            .label_style((FONT, 12))
            .draw()
            .drawn()?;
        for (k, m) in r.missions.iter().enumerate() {
            let (s, e) = (
                m.first_day() - t0,
                m.arrivals_day.last().copied().unwrap_or(f64::NAN) + rules.stay_days - t0,
            );
            let y = (n - 1 - k) as f64;
            chart
                .draw_series([Rectangle::new(
                    [(s, y + 0.15), (e.max(s + 2.0), y + 0.85)],
                    color(k).filled(),
                )])
                .drawn()?;
            chart
                .draw_series([Text::new(
                    format!(
                        "{}: {} debris, {}",
                        m.file.trim_end_matches(".txt"),
                        m.targets.len(),
                        m.cost_meur.map_or("-".into(), |c| format!("{c:.1} MEUR"))
                    ),
                    (e + 8.0, y + 0.7),
                    (FONT, 12),
                )])
                .drawn()?;
        }
        Ok(())
    })
}

/// The targets' mean nodal (RAAN) rate, deg/day.
fn mean_nodal_rate_deg_day(problem: &FleetProblem) -> f64 {
    let rates: Vec<f64> = problem
        .targets
        .iter()
        .map(|t| {
            problem
                .model
                .secular_rates(t.mean.a_km, t.mean.e, t.mean.i_rad)
                .0
        })
        .collect();
    rates.iter().sum::<f64>() / rates.len().max(1) as f64 * 86_400.0 * 180.0 / std::f64::consts::PI
}

fn raan(problem: &FleetProblem, r: &CampaignReport, path: &Path) -> Result<()> {
    let rules = &problem.rules;
    let t0 = rules.window_start_day;
    let span = rules.window_end_day - t0;
    // Nodes seen from a frame turning at the targets' mean nodal rate: each target is a slow
    // line, and a chain shows how the spacecraft crosses them.
    let mean_rate_deg_day = mean_nodal_rate_deg_day(problem);
    let relative = |raan_rad: f64, day: f64| -> f64 {
        (raan_rad.to_degrees() - mean_rate_deg_day * (day - t0)).rem_euclid(360.0)
    };
    let raan_at = |id: u32, day: f64| -> Option<f64> {
        let k = problem.target_index(id)?;
        let el = problem.targets[k].mean.elements_at(&problem.model, day);
        Some(relative(el.raan_rad, day))
    };
    draw_png(path, (1100, 650), |area| {
        let mut chart = ChartBuilder::on(area)
            .caption("The chains along the nodal drift", (FONT, 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..span, 0.0..360.0)
            .drawn()?;
        chart
            .configure_mesh()
            .x_desc("days since the window opens")
            .y_desc(format!("RAAN − {mean_rate_deg_day:.4}°/day × t [deg]"))
            .label_style((FONT, 12))
            .draw()
            .drawn()?;
        let mut grey = Vec::new();
        for t in &problem.targets {
            let mut d = 0.0;
            while d <= span {
                let o = relative(t.mean.elements_at(&problem.model, t0 + d).raan_rad, t0 + d);
                grey.push(Circle::new((d, o), 1, RGBColor(190, 190, 190).filled()));
                d += 4.0;
            }
        }
        chart.draw_series(grey).drawn()?;
        for (k, m) in r.missions.iter().enumerate() {
            let pts: Vec<(f64, f64)> = m
                .targets
                .iter()
                .zip(&m.arrivals_day)
                .filter_map(|(&id, &t)| Some((t - t0, raan_at(id, t)?)))
                .collect();
            // A chain crossing 0/360° is drawn in pieces.
            let mut piece: Vec<(f64, f64)> = Vec::new();
            for p in &pts {
                if let Some(last) = piece.last()
                    && (p.1 - last.1).abs() > 180.0
                {
                    chart
                        .draw_series(LineSeries::new(piece.clone(), color(k).stroke_width(2)))
                        .drawn()?;
                    piece.clear();
                }
                piece.push(*p);
            }
            chart
                .draw_series(LineSeries::new(piece, color(k).stroke_width(2)))
                .drawn()?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color(k).filled())))
                .drawn()?;
        }
        Ok(())
    })
}
