//! The checker of a fleet's mission files (`kessler fleet check`): every mission re-flown from
//! its impulses by the J2 propagator, against the problem's ephemerides and every rule of
//! docs/gtoc9/rules.md; then the campaign's rules across missions, and J.

use std::path::Path;

use kessler_orbits::StateVector;
use kessler_orbits::elements::KeplerElements;
use kessler_planners::fleet::{FleetProblem, MassModel};

use crate::files::{MissionEvent, MissionFileError, read_mission_file};

/// A broken rule: which, where, and by how much.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub rule: &'static str,
    /// The file and 1-based line, where one line is at fault.
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(
                f,
                "{}, line {l}: {}: {}",
                self.file, self.rule, self.message
            ),
            None => write!(f, "{}: {}: {}", self.file, self.rule, self.message),
        }
    }
}

/// One mission as checked.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionReport {
    pub file: String,
    /// Debris ids in visit order.
    pub targets: Vec<u32>,
    pub arrivals_day: Vec<f64>,
    /// Each transfer's Δv (all its impulses), km/s.
    pub transfers_dv_km_s: Vec<f64>,
    pub m0_kg: Option<f64>,
    pub cost_meur: Option<f64>,
    /// The worst rendezvous: distance (km) and velocity error after the impulse (km/s).
    pub worst_miss_km: f64,
    pub worst_dv_error_km_s: f64,
    pub violations: Vec<Violation>,
}

impl MissionReport {
    pub fn first_day(&self) -> f64 {
        self.arrivals_day.first().copied().unwrap_or(f64::NAN)
    }
    pub fn dv_km_s(&self) -> f64 {
        // + 0.0: an empty sum of floats is −0.
        self.transfers_dv_km_s.iter().sum::<f64>() + 0.0
    }
}

/// A campaign as checked.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignReport {
    pub missions: Vec<MissionReport>,
    /// Rules across missions: window, gaps, repeated targets.
    pub violations: Vec<Violation>,
    pub removed: usize,
    pub targets: usize,
    /// The problem's targets no mission removes (ids, in the problem's order).
    pub missing: Vec<u32>,
    pub j_meur: f64,
}

impl CampaignReport {
    /// Every rule kept and every target removed: a campaign of the problem.
    pub fn is_valid(&self) -> bool {
        self.rules_kept() && self.is_complete()
    }

    /// Every rule kept by the missions there are (a partial set may be checked so).
    pub fn rules_kept(&self) -> bool {
        self.violations.is_empty() && self.missions.iter().all(|m| m.violations.is_empty())
    }

    pub fn is_complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// One mission's check as it goes through the events: the report so far, where the
/// spacecraft is (the debris it co-orbits, since when) or, in flight, its state after the last
/// impulse, that impulse's epoch and the transfer's Δv so far.
struct MissionCheck<'a> {
    problem: &'a FleetProblem,
    file: &'a str,
    report: MissionReport,
    current: i64,
    arrived: f64,
    flying: Option<(StateVector, f64, f64)>,
}

fn m_s(km: f64) -> f64 {
    km * 1000.0
}

/// Whether the check goes on after an event (a broken structure stops it).
type Go = bool;

impl<'a> MissionCheck<'a> {
    fn new(problem: &'a FleetProblem, file: &'a str) -> Self {
        Self {
            problem,
            file,
            report: MissionReport {
                file: file.to_string(),
                targets: vec![],
                arrivals_day: vec![],
                transfers_dv_km_s: vec![],
                m0_kg: None,
                cost_meur: None,
                worst_miss_km: 0.0,
                worst_dv_error_km_s: 0.0,
                violations: vec![],
            },
            current: -1,
            arrived: f64::NAN,
            flying: None,
        }
    }

    fn broken(&mut self, rule: &'static str, line: usize, message: String) {
        self.report.violations.push(Violation {
            rule,
            file: self.file.to_string(),
            line: Some(line),
            message,
        });
    }

    fn target_state(&self, id: i64, day: f64) -> Option<StateVector> {
        let k = self.problem.target_index(u32::try_from(id).ok()?)?;
        Some(self.problem.targets[k].state_at_day(&self.problem.model, day))
    }

    fn tolerances(&self) -> (f64, f64) {
        let r = &self.problem.rules;
        (r.position_tol_km, r.velocity_tol_km_s)
    }

    fn perigee(&mut self, s: &StateVector, line: usize) {
        let min_km = self.problem.rules.min_perigee_km;
        if let Ok(e) = KeplerElements::from_state(s, self.problem.model.mu_km3_s2) {
            let rp = e.semi_major_axis_km * (1.0 - e.eccentricity);
            if e.eccentricity >= 1.0 || rp < min_km {
                self.broken(
                    "perigee",
                    line,
                    format!(
                        "after the impulse the perigee radius is {rp:.3} km (e = {:.6}), below {min_km} km",
                        e.eccentricity
                    ),
                );
            }
        }
    }

    /// The first event: the arrival at a debris, where the launch put the spacecraft.
    fn first(&mut self, first: &MissionEvent) -> Go {
        let Some(deb) = (first.id >= 0)
            .then(|| self.target_state(first.id, first.epoch_day))
            .flatten()
        else {
            self.broken(
                "structure",
                first.line,
                format!(
                    "the first event must be the arrival at a debris of the problem, not id {}",
                    first.id
                ),
            );
            return false;
        };
        let (pos_tol, vel_tol) = self.tolerances();
        let dp = (first.state.position_km - deb.position_km).length();
        let dv_after = (first.state.velocity_km_s + first.dv_km_s - deb.velocity_km_s).length();
        if dp > pos_tol || dv_after > vel_tol {
            self.broken(
                "launch",
                first.line,
                format!(
                    "the mission starts {:.3} m and {:.6} m/s from debris {} (tolerances {} m, {} m/s)",
                    m_s(dp),
                    m_s(dv_after),
                    first.id,
                    m_s(pos_tol),
                    m_s(vel_tol)
                ),
            );
        }
        self.report.targets.push(first.id as u32);
        self.report.arrivals_day.push(first.epoch_day);
        self.current = first.id;
        self.arrived = first.epoch_day;
        true
    }

    /// The departure from the debris the spacecraft co-orbits.
    fn departure(&mut self, ev: &MissionEvent) -> Go {
        let current = self.current;
        if ev.id != current {
            self.broken(
                "structure",
                ev.line,
                format!(
                    "expected the departure from debris {current} (its id), found id {}",
                    ev.id
                ),
            );
            return false;
        }
        let stay = ev.epoch_day - self.arrived;
        let stay_days = self.problem.rules.stay_days;
        if stay < stay_days - 1e-9 {
            self.broken(
                "stay",
                ev.line,
                format!(
                    "leaves debris {current} {stay:.6} days after reaching it; the rule is at least {stay_days} days"
                ),
            );
        }
        let Some(deb) = self.target_state(current, ev.epoch_day) else {
            return false;
        };
        let (pos_tol, vel_tol) = self.tolerances();
        let dp = (ev.state.position_km - deb.position_km).length();
        let dvel = (ev.state.velocity_km_s - deb.velocity_km_s).length();
        if dp > pos_tol || dvel > vel_tol {
            self.broken(
                "departure state",
                ev.line,
                format!(
                    "the state is {:.3} m and {:.6} m/s from debris {current}, with which the spacecraft co-orbits",
                    m_s(dp),
                    m_s(dvel)
                ),
            );
        }
        let s = StateVector::new(deb.position_km, deb.velocity_km_s + ev.dv_km_s);
        self.perigee(&s, ev.line);
        self.flying = Some((s, ev.epoch_day, ev.dv_km_s.length()));
        true
    }

    /// An event in flight: a deep-space manoeuvre or the arrival at the next debris, the
    /// spacecraft flown to it from the last impulse.
    fn in_flight(&mut self, ev: &MissionEvent, (s, t, dv_so_far): (StateVector, f64, f64)) -> Go {
        let flown = match self
            .problem
            .model
            .propagate(&s, (ev.epoch_day - t) * 86_400.0)
        {
            Ok(f) => f,
            Err(e) => {
                self.broken(
                    "dynamics",
                    ev.line,
                    format!("the flight to this event failed: {e}"),
                );
                return false;
            }
        };
        let (pos_tol, vel_tol) = self.tolerances();
        let dp = (flown.position_km - ev.state.position_km).length();
        let dvel = (flown.velocity_km_s - ev.state.velocity_km_s).length();
        if dp > pos_tol || dvel > vel_tol {
            self.broken(
                "flown state",
                ev.line,
                format!(
                    "the state in the file is {:.3} m and {:.6} m/s from the state flown from the previous impulse",
                    m_s(dp),
                    m_s(dvel)
                ),
            );
        }
        let dv_total = dv_so_far + ev.dv_km_s.length();
        if ev.id == -1 {
            let after = StateVector::new(flown.position_km, flown.velocity_km_s + ev.dv_km_s);
            self.perigee(&after, ev.line);
            self.flying = Some((after, ev.epoch_day, dv_total));
            return true;
        }
        self.arrival(ev, &flown, dv_total)
    }

    /// The arrival at the next debris: the rendezvous within the tolerances, within the gap.
    fn arrival(&mut self, ev: &MissionEvent, flown: &StateVector, dv_total: f64) -> Go {
        let Some(deb) = self.target_state(ev.id, ev.epoch_day) else {
            self.broken(
                "unknown debris",
                ev.line,
                format!("id {} is not a debris of the problem", ev.id),
            );
            return false;
        };
        if self.report.targets.contains(&(ev.id as u32)) {
            self.broken(
                "repeated debris",
                ev.line,
                format!("debris {} is visited twice", ev.id),
            );
        }
        let (pos_tol, vel_tol) = self.tolerances();
        let miss = (flown.position_km - deb.position_km).length();
        let verr = (flown.velocity_km_s + ev.dv_km_s - deb.velocity_km_s).length();
        self.report.worst_miss_km = self.report.worst_miss_km.max(miss);
        self.report.worst_dv_error_km_s = self.report.worst_dv_error_km_s.max(verr);
        if miss > pos_tol {
            self.broken(
                "rendezvous position",
                ev.line,
                format!(
                    "arrives {:.3} m from debris {}; the tolerance is {} m",
                    m_s(miss),
                    ev.id,
                    m_s(pos_tol)
                ),
            );
        }
        if verr > vel_tol {
            self.broken(
                "rendezvous velocity",
                ev.line,
                format!(
                    "after the impulse the velocity is {:.6} m/s from debris {}'s; the tolerance is {} m/s",
                    m_s(verr),
                    ev.id,
                    m_s(vel_tol)
                ),
            );
        }
        let gap = ev.epoch_day - self.arrived;
        let most = self.problem.rules.max_rendezvous_gap_days;
        if gap > most + 1e-9 {
            let current = self.current;
            self.broken(
                "rendezvous gap",
                ev.line,
                format!(
                    "reaches debris {} {gap:.6} days after debris {current}; the rule is at most {most} days",
                    ev.id
                ),
            );
        }
        self.report.targets.push(ev.id as u32);
        self.report.arrivals_day.push(ev.epoch_day);
        self.report.transfers_dv_km_s.push(dv_total);
        self.current = ev.id;
        self.arrived = ev.epoch_day;
        self.flying = None;
        true
    }

    /// The end: not in flight; the launch mass and cost, and the propellant rule.
    fn finish(mut self, last_line: usize) -> MissionReport {
        if self.flying.is_some() {
            self.broken(
                "structure",
                last_line,
                "the mission ends in flight: its last event must be an arrival at a debris".into(),
            );
            return self.report;
        }
        let problem = self.problem;
        let mut report = self.report;
        // The mass and cost are reported even when the propellant is too much (that is a
        // broken rule of its own), so that J can be compared.
        let uncapped = MassModel {
            max_propellant_kg: f64::INFINITY,
            ..problem.mass
        };
        if let Ok(m) = uncapped.launch_mass(&report.transfers_dv_km_s) {
            report.m0_kg = Some(m.m0_kg);
            report.cost_meur = Some(problem.cost.mission_meur(m.m0_kg, problem.mass.dry_kg));
        }
        if let Err(e) = problem.mass.launch_mass(&report.transfers_dv_km_s) {
            report.violations.push(Violation {
                rule: "propellant",
                file: self.file.to_string(),
                line: None,
                message: e.to_string(),
            });
        }
        report
    }
}

/// Checks one mission's events.
pub fn check_mission(problem: &FleetProblem, file: &str, events: &[MissionEvent]) -> MissionReport {
    let mut check = MissionCheck::new(problem, file);
    let Some(first) = events.first() else {
        check.report.violations.push(Violation {
            rule: "structure",
            file: file.to_string(),
            line: None,
            message: "the mission has no events".into(),
        });
        return check.report;
    };
    if !check.first(first) {
        return check.report;
    }
    let mut last_epoch = first.epoch_day;
    for ev in &events[1..] {
        if ev.epoch_day < last_epoch {
            check.broken(
                "epoch order",
                ev.line,
                format!(
                    "epoch {} is before the previous event's {}",
                    ev.epoch_day, last_epoch
                ),
            );
            return check.report;
        }
        last_epoch = ev.epoch_day;
        let go = match check.flying {
            None => check.departure(ev),
            Some(f) => check.in_flight(ev, f),
        };
        if !go {
            return check.report;
        }
    }
    check.finish(events.last().map_or(0, |e| e.line))
}

/// Checks missions (file name, events) as one campaign.
pub fn check_campaign(
    problem: &FleetProblem,
    missions: &[(String, Vec<MissionEvent>)],
) -> CampaignReport {
    let rules = &problem.rules;
    let mut reports: Vec<MissionReport> = missions
        .iter()
        .map(|(f, ev)| check_mission(problem, f, ev))
        .collect();
    reports.sort_by(|a, b| a.first_day().total_cmp(&b.first_day()));
    let mut violations = Vec::new();
    let mut seen: Vec<(u32, String)> = Vec::new();
    let mut prev_end: Option<(f64, String)> = None;
    for m in &reports {
        let Some(&last) = m.arrivals_day.last() else {
            continue;
        };
        let (start, end) = (m.first_day(), last + rules.stay_days);
        if start < rules.window_start_day - 1e-9 || end > rules.window_end_day + 1e-9 {
            violations.push(Violation {
                rule: "window",
                file: m.file.clone(),
                line: None,
                message: format!(
                    "the mission runs {start:.6} to {end:.6} (last rendezvous + stay), outside the window [{}, {}]",
                    rules.window_start_day, rules.window_end_day
                ),
            });
        }
        if let Some((pe, pf)) = &prev_end
            && start < pe + rules.mission_gap_days - 1e-9
        {
            violations.push(Violation {
                rule: "mission gap",
                file: m.file.clone(),
                line: None,
                message: format!(
                    "starts {:.6} days after {pf} ends; the rule is at least {} days",
                    start - pe,
                    rules.mission_gap_days
                ),
            });
        }
        prev_end = Some((end, m.file.clone()));
        for &t in &m.targets {
            if let Some((_, other)) = seen.iter().find(|(id, f)| *id == t && *f != m.file) {
                violations.push(Violation {
                    rule: "repeated debris",
                    file: m.file.clone(),
                    line: None,
                    message: format!("debris {t} is also removed by {other}"),
                });
            }
            seen.push((t, m.file.clone()));
        }
    }
    seen.sort();
    seen.dedup_by(|a, b| a.0 == b.0);
    let missing = problem
        .targets
        .iter()
        .map(|t| t.id)
        .filter(|id| seen.binary_search_by(|(s, _)| s.cmp(id)).is_err())
        .collect();
    let j_meur = reports.iter().filter_map(|m| m.cost_meur).sum();
    CampaignReport {
        missions: reports,
        violations,
        removed: seen.len(),
        targets: problem.targets.len(),
        missing,
        j_meur,
    }
}

/// Whether `path` is named as a mission file is: `mission-*.txt`.
pub fn is_mission_file(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("mission-") && n.ends_with(".txt"))
}

/// The mission files of a directory: every `mission-*.txt`, by name.
pub fn mission_files(dir: &Path) -> Result<Vec<std::path::PathBuf>, MissionFileError> {
    let read = std::fs::read_dir(dir).map_err(|e| MissionFileError::Read {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut files: Vec<_> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| is_mission_file(p))
        .collect();
    files.sort();
    Ok(files)
}

/// Reads and checks every mission file of `dir`.
pub fn check_dir(problem: &FleetProblem, dir: &Path) -> Result<CampaignReport, MissionFileError> {
    let files = mission_files(dir)?;
    if files.is_empty() {
        return Err(MissionFileError::Empty {
            path: format!("{} (no mission-*.txt)", dir.display()),
        });
    }
    let mut missions = Vec::new();
    for f in files {
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        missions.push((name, read_mission_file(&f)?));
    }
    Ok(check_campaign(problem, &missions))
}

/// The checker's report as text; its last line is `J = … MEUR`.
pub fn report_text(r: &CampaignReport) -> String {
    let mut out = String::new();
    for m in &r.missions {
        let ids: Vec<String> = m.targets.iter().map(|t| t.to_string()).collect();
        out.push_str(&format!(
            "{}: {} debris ({}), {}, Δv {:.3} m/s, m0 {}, cost {}; worst rendezvous {} — {}\n",
            m.file,
            m.targets.len(),
            ids.join(" "),
            match (m.arrivals_day.first(), m.arrivals_day.last()) {
                (Some(a), Some(b)) => format!("days {a:.3}–{b:.3}"),
                _ => "no rendezvous".into(),
            },
            m.dv_km_s() * 1000.0,
            m.m0_kg.map_or("-".into(), |x| format!("{x:.3} kg")),
            m.cost_meur.map_or("-".into(), |x| format!("{x:.3} MEUR")),
            if m.worst_miss_km.is_finite() && m.worst_dv_error_km_s.is_finite() {
                format!(
                    "{:.3} m, {:.6} m/s",
                    m.worst_miss_km * 1000.0,
                    m.worst_dv_error_km_s * 1000.0
                )
            } else {
                "not flown".into()
            },
            if m.violations.is_empty() {
                "valid".to_string()
            } else {
                format!("{} broken rule(s)", m.violations.len())
            }
        ));
        for v in &m.violations {
            out.push_str(&format!("  BROKEN {v}\n"));
        }
    }
    for v in &r.violations {
        out.push_str(&format!("BROKEN {v}\n"));
    }
    if !r.missing.is_empty() {
        let ids: Vec<String> = r.missing.iter().take(20).map(|t| t.to_string()).collect();
        let more = if r.missing.len() > 20 { " …" } else { "" };
        out.push_str(&format!(
            "INCOMPLETE: {} target(s) no mission removes ({}{more}): a campaign removes every target\n",
            r.missing.len(),
            ids.join(" ")
        ));
    }
    let broken = r.violations.len() + r.missions.iter().map(|m| m.violations.len()).sum::<usize>();
    out.push_str(&format!(
        "{} missions, {} of {} targets removed{}, {}\n",
        r.missions.len(),
        r.removed,
        r.targets,
        if r.missing.is_empty() {
            ""
        } else {
            " (incomplete)"
        },
        if broken == 0 {
            "every rule kept".to_string()
        } else {
            format!("{broken} broken rule(s)")
        }
    ));
    // + 0.0: no mission's cost is −0, and "J = -0.000" says nothing.
    out.push_str(&format!("J = {:.3} MEUR\n", r.j_meur + 0.0));
    out
}
