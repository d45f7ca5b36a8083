//! Published GTOC9 campaigns read as plans, to be flown with kessler's legs: MTS-DP's result
//! (Zhang et al., JGCD 2024; the final block of `gtoc9_par/output_result/result741.txt` in the
//! history of github.com/zhong-zh15/gtoc9_MTS-DP, kept in testdata/gtoc9 with its source).
//!
//! The block: `Removal total num and Total dv:  N J`, then one `Removal num n : ids…` line per
//! mission, one `Epoch a~b : arr dep arr dep … arr` line per mission (days after MJD2000
//! 23467) and one `Dv total : dv…` line per mission (each transfer's Δv, m/s, from MTS-DP's
//! analytic model).

use kessler_planners::fleet::FleetProblem;
use kessler_planners::fleet::planned::PlannedMission;

/// MTS-DP's epochs count days from this MJD2000.
pub const MTSDP_EPOCH_MJD2000: f64 = 23_467.0;

/// One published mission.
#[derive(Debug, Clone, PartialEq)]
pub struct PublishedMission {
    pub ids: Vec<u32>,
    /// Rendezvous epochs, MJD2000.
    pub arrivals_day: Vec<f64>,
    /// Each transfer's published Δv, m/s.
    pub dv_m_s: Vec<f64>,
}

/// A published campaign and its stated J.
#[derive(Debug, Clone, PartialEq)]
pub struct PublishedCampaign {
    pub stated_j_meur: f64,
    pub missions: Vec<PublishedMission>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}, line {line}: {message}")]
pub struct PublishedError {
    pub source_name: String,
    pub line: usize,
    pub message: String,
}

/// Parses MTS-DP's final block.
pub fn parse_mtsdp(text: &str, source: &str) -> Result<PublishedCampaign, PublishedError> {
    let fail = |line: usize, message: String| PublishedError {
        source_name: source.to_string(),
        line,
        message,
    };
    let numbers = |line: usize, s: &str| -> Result<Vec<f64>, PublishedError> {
        s.split_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| fail(line, format!("`{t}` is not a number")))
            })
            .collect()
    };
    let (mut ids, mut epochs, mut dvs) = (vec![], vec![], vec![]);
    let mut stated = None;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let Some((head, tail)) = raw.split_once(':') else {
            continue;
        };
        let head = head.trim();
        if head.starts_with("Removal total") {
            let v = numbers(line, tail)?;
            stated = v.get(1).copied();
        } else if head.starts_with("Removal num") {
            let v = numbers(line, tail)?;
            ids.push((line, v));
        } else if head.starts_with("Epoch") {
            epochs.push((line, numbers(line, tail)?));
        } else if head.starts_with("Dv") {
            dvs.push((line, numbers(line, tail)?));
        }
    }
    let stated_j_meur =
        stated.ok_or_else(|| fail(1, "no `Removal total num and Total dv` line".into()))?;
    if ids.is_empty() || ids.len() != epochs.len() || ids.len() != dvs.len() {
        return Err(fail(
            1,
            format!(
                "{} missions, {} epoch lines and {} Δv lines: they must be as many",
                ids.len(),
                epochs.len(),
                dvs.len()
            ),
        ));
    }
    let mut missions = Vec::new();
    for ((li, v), ((le, e), (ld, d))) in ids.into_iter().zip(epochs.into_iter().zip(dvs)) {
        let n = v.len();
        if e.len() != 2 * n - 1 {
            return Err(fail(
                le,
                format!("{} epochs for {n} debris, expected {}", e.len(), 2 * n - 1),
            ));
        }
        if d.len() != n - 1 {
            return Err(fail(
                ld,
                format!("{} Δv values for {n} debris, expected {}", d.len(), n - 1),
            ));
        }
        let mut out = Vec::with_capacity(n);
        for x in &v {
            if x.fract() != 0.0 || *x < 0.0 {
                return Err(fail(li, format!("debris id {x} is not a whole number")));
            }
            out.push(*x as u32);
        }
        missions.push(PublishedMission {
            ids: out,
            arrivals_day: e
                .iter()
                .step_by(2)
                .map(|t| MTSDP_EPOCH_MJD2000 + t)
                .collect(),
            dv_m_s: d,
        });
    }
    Ok(PublishedCampaign {
        stated_j_meur,
        missions,
    })
}

/// The published missions as plans of `problem` (their Δv as the estimates).
pub fn as_plans(
    problem: &FleetProblem,
    c: &PublishedCampaign,
) -> Result<Vec<PlannedMission>, String> {
    c.missions
        .iter()
        .map(|m| {
            let targets = m
                .ids
                .iter()
                .map(|id| {
                    problem
                        .target_index(*id)
                        .ok_or_else(|| format!("debris {id} is not in {}", problem.name))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(PlannedMission {
                targets,
                arrivals_day: m.arrivals_day.clone(),
                est_dv_km_s: m.dv_m_s.iter().map(|d| d / 1000.0).collect(),
            })
        })
        .collect()
}
