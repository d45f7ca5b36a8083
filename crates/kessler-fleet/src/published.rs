//! Published GTOC9 campaigns read as plans, to be flown with kessler's legs: MTS-DP's result
//! (Zhang et al., JGCD 2024; the final block of `gtoc9_par/output_result/result741.txt` in the
//! history of github.com/zhong-zh15/gtoc9_MTS-DP, kept in testdata/gtoc9 with its source).
//!
//! The block: `Removal total num and Total dv:  N J`, then one `Removal num n : ids…` line per
//! mission, one `Epoch a~b : arr dep arr dep … arr` line per mission (days after MJD2000
//! 23467) and one `Dv total : dv…` line per mission (each transfer's Δv, m/s, from MTS-DP's
//! analytic model).

use kessler_orbits::display::shown;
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

/// One numbered line of the block: its line number and its numbers.
type NumberLine = (usize, Vec<f64>);

/// The block's lines by kind: the stated J, and per mission its ids, epochs and Δv.
#[derive(Default)]
struct Block {
    stated: Option<f64>,
    ids: Vec<NumberLine>,
    epochs: Vec<NumberLine>,
    /// Each `Epoch a~b` line's label, beside its epochs.
    labels: Vec<String>,
    dvs: Vec<NumberLine>,
}

fn fail(source: &str, line: usize, message: String) -> PublishedError {
    PublishedError {
        source_name: source.to_string(),
        line,
        message,
    }
}

/// The largest Δv a published leg may state, m/s (GTOC9's legs are hundreds of m/s).
const MAX_LEG_DV_M_S: f64 = 20_000.0;

fn numbers(source: &str, line: usize, s: &str) -> Result<Vec<f64>, PublishedError> {
    s.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| fail(source, line, format!("`{t}` is not a number")))
        })
        .collect()
}

fn read_block(text: &str, source: &str) -> Result<Block, PublishedError> {
    let mut b = Block::default();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let not_ours = || {
            fail(
                source,
                line,
                "not a line of MTS-DP's final block (`Removal …`, `Epoch a~b : …` or \
                 `Dv total : …`)"
                    .into(),
            )
        };
        let Some((head, tail)) = raw.split_once(':') else {
            return Err(not_ours());
        };
        let head = head.trim();
        if head.starts_with("Removal total") {
            b.stated = numbers(source, line, tail)?.get(1).copied();
        } else if let Some(count) = head.strip_prefix("Removal num") {
            let ids = numbers(source, line, tail)?;
            let announced = numbers(source, line, count)?;
            if !ids.is_empty() && announced.len() == 1 && announced[0] != ids.len() as f64 {
                return Err(fail(
                    source,
                    line,
                    format!(
                        "the line announces {} debris and lists {}",
                        announced[0],
                        ids.len()
                    ),
                ));
            }
            b.ids.push((line, ids));
        } else if let Some(range) = head.strip_prefix("Epoch") {
            b.epochs.push((line, numbers(source, line, tail)?));
            b.labels.push(range.to_string());
        } else if let Some(total) = head.strip_prefix("Dv") {
            let dvs = numbers(source, line, tail)?;
            if let Some(x) = dvs.iter().find(|x| !(0.0..=MAX_LEG_DV_M_S).contains(*x)) {
                return Err(fail(
                    source,
                    line,
                    format!(
                        "a Δv of {} m/s: a leg's Δv is at least 0 and at most {MAX_LEG_DV_M_S} m/s",
                        shown(*x)
                    ),
                ));
            }
            let stated = numbers(source, line, total)?;
            let sum: f64 = dvs.iter().sum();
            if let [t] = stated[..]
                && (t - sum).abs() > 0.05 + 1e-4 * t.abs()
            {
                return Err(fail(
                    source,
                    line,
                    format!(
                        "the line states a total of {} m/s and its values sum to {sum:.3}",
                        shown(t)
                    ),
                ));
            }
            b.dvs.push((line, dvs));
        } else {
            return Err(not_ours());
        }
    }
    Ok(b)
}

/// An `Epoch a~b` line's label names its first and last epochs: a label that says otherwise
/// is an edited line.
fn agree_with_label(
    source: &str,
    line: usize,
    label: &str,
    epochs: &[f64],
) -> Result<(), PublishedError> {
    let Some((a, b)) = label.trim().split_once('~') else {
        return Ok(());
    };
    let (Ok(a), Ok(b)) = (a.trim().parse::<f64>(), b.trim().parse::<f64>()) else {
        return Err(fail(
            source,
            line,
            format!("the epoch range `{}` is not `a~b` in days", label.trim()),
        ));
    };
    let near = |x: f64, y: Option<&f64>| y.is_some_and(|y| (x - y).abs() <= 0.05);
    if !near(a, epochs.first()) || !near(b, epochs.last()) {
        return Err(fail(
            source,
            line,
            format!(
                "the line's range {}~{} is not its first and last epochs",
                shown(a),
                shown(b)
            ),
        ));
    }
    Ok(())
}

/// GTOC9's window (days after [`MTSDP_EPOCH_MJD2000`]) and least stay at a debris, days.
const WINDOW_DAYS: f64 = 26_419.0 - MTSDP_EPOCH_MJD2000;
const STAY_DAYS: f64 = 5.0;

/// A mission's epochs (rendezvous, departure, rendezvous, …) are said wrong before anything
/// is flown: each inside the window, in order, and every stay at least GTOC9's.
fn check_epochs(source: &str, line: usize, e: &[f64]) -> Result<(), PublishedError> {
    for (k, t) in e.iter().enumerate() {
        if !(0.0..=WINDOW_DAYS).contains(t) {
            return Err(fail(
                source,
                line,
                format!(
                    "epoch {} ({} days) is outside GTOC9's window, 0 to {WINDOW_DAYS} days",
                    k + 1,
                    shown(*t)
                ),
            ));
        }
        if k > 0 && *t < e[k - 1] {
            return Err(fail(
                source,
                line,
                format!(
                    "epoch {} ({} days) is before the one before it ({})",
                    k + 1,
                    shown(*t),
                    e[k - 1]
                ),
            ));
        }
        // Odd positions are departures: each follows its rendezvous by at least the stay.
        if k % 2 == 1 && t - e[k - 1] < STAY_DAYS - 1e-9 {
            return Err(fail(
                source,
                line,
                format!(
                    "the stay at debris {} of the mission is {:.4} days (departure − rendezvous); GTOC9 requires {STAY_DAYS}",
                    k / 2 + 1,
                    t - e[k - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// One mission from its three lines.
fn mission_of(
    source: &str,
    (li, v): NumberLine,
    (le, e): NumberLine,
    (ld, d): NumberLine,
) -> Result<PublishedMission, PublishedError> {
    let n = v.len();
    if n == 0 {
        return Err(fail(source, li, "the mission names no debris".into()));
    }
    if e.len() != 2 * n - 1 {
        return Err(fail(
            source,
            le,
            format!("{} epochs for {n} debris, expected {}", e.len(), 2 * n - 1),
        ));
    }
    if d.len() != n - 1 {
        return Err(fail(
            source,
            ld,
            format!("{} Δv values for {n} debris, expected {}", d.len(), n - 1),
        ));
    }
    check_epochs(source, le, &e)?;
    let mut ids = Vec::with_capacity(n);
    for x in &v {
        if x.fract() != 0.0 || *x < 0.0 || *x > f64::from(u32::MAX) {
            return Err(fail(
                source,
                li,
                format!("debris id {x} is not a whole number"),
            ));
        }
        ids.push(*x as u32);
    }
    Ok(PublishedMission {
        ids,
        arrivals_day: e
            .iter()
            .step_by(2)
            .map(|t| MTSDP_EPOCH_MJD2000 + t)
            .collect(),
        dv_m_s: d,
    })
}

/// Parses MTS-DP's final block.
pub fn parse_mtsdp(text: &str, source: &str) -> Result<PublishedCampaign, PublishedError> {
    let mut b = read_block(text, source)?;
    let stated_j_meur = b
        .stated
        .ok_or_else(|| fail(source, 1, "no `Removal total num and Total dv` line".into()))?;
    if !(0.0..=1e6).contains(&stated_j_meur) {
        return Err(fail(
            source,
            1,
            format!(
                "the stated total {} is not a cost (0 to 1e6 MEUR)",
                shown(stated_j_meur)
            ),
        ));
    }
    if b.ids.is_empty() {
        return Err(fail(
            source,
            1,
            "no mission: no `Removal num n : ids…` line (is it MTS-DP's final block?)".into(),
        ));
    }
    if b.ids.len() != b.epochs.len() || b.ids.len() != b.dvs.len() {
        return Err(fail(
            source,
            1,
            format!(
                "{} missions, {} epoch lines and {} Δv lines: they must be as many",
                b.ids.len(),
                b.epochs.len(),
                b.dvs.len()
            ),
        ));
    }
    let lines: Vec<usize> = b.ids.iter().map(|(l, _)| *l).collect();
    let labelled: Vec<(usize, Vec<f64>)> = b.epochs.clone();
    let labels = std::mem::take(&mut b.labels);
    let missions: Vec<PublishedMission> = b
        .ids
        .into_iter()
        .zip(b.epochs.into_iter().zip(b.dvs))
        .map(|(ids, (e, d))| mission_of(source, ids, e, d))
        .collect::<Result<_, _>>()?;
    // After the epochs' own checks (window, order, stays), whether each line's label agrees.
    for ((line, epochs), label) in labelled.iter().zip(&labels) {
        agree_with_label(source, *line, label, epochs)?;
    }
    let mut seen = std::collections::HashMap::new();
    for (k, m) in missions.iter().enumerate() {
        for id in &m.ids {
            if let Some(first) = seen.insert(*id, k + 1) {
                return Err(fail(
                    source,
                    lines[k],
                    format!(
                        "debris {id} is removed twice: by missions {first} and {}",
                        k + 1
                    ),
                ));
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    const BLOCK: &str = include_str!("../../../testdata/gtoc9/mtsdp-result741-final.txt");

    #[test]
    fn result741_reads_as_ten_missions_of_123_debris() {
        let c = parse_mtsdp(BLOCK, "r741").unwrap();
        assert_eq!(c.stated_j_meur, 741.257);
        assert_eq!(c.missions.len(), 10);
        assert_eq!(c.missions.iter().map(|m| m.ids.len()).sum::<usize>(), 123);
        let m = &c.missions[0];
        assert_eq!(m.ids[..3], [38, 120, 114]);
        // Arrival, departure, arrival, …: the arrivals are every other epoch.
        assert_eq!(
            m.arrivals_day[..2],
            [MTSDP_EPOCH_MJD2000, MTSDP_EPOCH_MJD2000 + 30.0]
        );
        assert_eq!(m.dv_m_s.len(), m.ids.len() - 1);
    }

    #[test]
    fn a_mission_without_debris_is_named_not_underflowed() {
        let text = BLOCK.replacen(
            "Removal num 8 : 101 36 15 116 80 84 13 48",
            "Removal num 8 :",
            1,
        );
        let e = parse_mtsdp(&text, "r741").unwrap_err();
        assert_eq!(e.line, 6);
        assert!(e.message.contains("names no debris"), "{e}");
    }

    /// Each edit of result741's block, and what the refusal must say: before anything flies.
    #[test]
    fn a_published_block_that_breaks_its_own_shape_or_the_rules_is_refused_at_its_line() {
        let first_epochs = BLOCK
            .lines()
            .find(|l| l.starts_with("Epoch"))
            .unwrap()
            .to_string();
        let (head, tail) = first_epochs.split_once(':').unwrap();
        let mut epochs: Vec<String> = tail.split_whitespace().map(String::from).collect();
        let with = |k: usize, v: &str, epochs: &mut Vec<String>| {
            let old = std::mem::replace(&mut epochs[k], v.to_string());
            let line = format!("{head}: {}", epochs.join(" "));
            epochs[k] = old;
            BLOCK.replacen(&first_epochs, &line, 1)
        };
        let last = epochs.len() - 1;
        let cases = [
            (
                BLOCK.replacen("Removal num 8 : 101", "Removal num 7 : 101", 1),
                "announces 7 debris and lists 8",
            ),
            (
                BLOCK.replacen("Removal num 8 : 101", "Removal num 8 : 38", 1),
                "debris 38 is removed twice: by missions 1 and 5",
            ),
            (with(last, "99999", &mut epochs), "outside GTOC9's window"),
            (with(2, "1", &mut epochs), "before the one before it"),
            (
                with(1, "2", &mut epochs),
                "the stay at debris 1 of the mission is 2.0000 days",
            ),
            (
                "Removal total num and Total dv:  123 741.257\n".to_string(),
                "no mission",
            ),
            (with(last, "1e308", &mut epochs), "epoch 23 (1e308 days)"),
            (
                BLOCK.replacen("Epoch  0~202 :", "Epoch  0~99 :", 1),
                "range 0~99 is not its first and last epochs",
            ),
            (
                BLOCK.replacen("Dv 3158.21 :", "Dv 99999 :", 1),
                "states a total of 99999 m/s and its values sum to 3158.211",
            ),
            (
                format!("{BLOCK}trailing garbage\n"),
                "not a line of MTS-DP's final block",
            ),
            (
                BLOCK.replacen(
                    "Removal total num and Total dv:  123 741.257",
                    "Removal total num and Total dv:  123 -1e308",
                    1,
                ),
                "the stated total -1e308 is not a cost",
            ),
            (
                {
                    let dv = BLOCK.lines().find(|l| l.starts_with("Dv")).unwrap_or("");
                    let first = dv
                        .split(':')
                        .nth(1)
                        .unwrap_or("")
                        .split_whitespace()
                        .next()
                        .unwrap_or("");
                    BLOCK.replacen(&format!(": {first} "), &format!(": -{first} "), 1)
                },
                "a leg's Δv is at least 0",
            ),
        ];
        for (text, says) in cases {
            let e = parse_mtsdp(&text, "r741").unwrap_err();
            assert!(e.message.contains(says), "{e} (wanted: {says})");
        }
    }
}
