//! What the search works with and produces: its settings, and missions and campaigns as
//! planned on the leg estimate (before they are flown).

use super::mass::MissionMass;
use super::problem::FleetProblem;

/// Planned rendezvous gaps stay this far below the rule, days, so that a leg may arrive a
/// little early without breaking the next one's gap.
pub const GAP_MARGIN_DAYS: f64 = 0.3;

/// How chains and campaigns are searched.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SearchOptions {
    /// Partial chains kept at each length.
    pub beam_width: usize,
    /// Children kept from each partial chain before the beam is cut.
    pub children_per_chain: usize,
    /// The price of a day of mission time, km/s per day.
    pub day_price_km_s: f64,
    /// Arrival epochs tried on this grid, days, then refined.
    pub arrival_step_days: f64,
    /// The shortest transfer (departure to arrival), days.
    pub min_transfer_days: f64,
    /// A flown leg costs about this times its estimate (measured: docs/gtoc9/README.md).
    pub dv_calibration: f64,
    /// Chains are kept below this launch mass (calibrated estimate), kg, for a margin.
    pub max_launch_kg: f64,
    /// No transfer of more than this estimate, km/s: beyond it the drift legs are not
    /// flown reliably (and never pay).
    pub max_transfer_km_s: f64,
    /// Transfers (from id, to id) never planned: legs that could not be flown.
    pub banned: Vec<(u32, u32)>,
    /// Planned targets per mission: sets each mission's share of the window.
    pub targets_per_mission: f64,
    /// A mission may use this times its share of the window.
    pub time_slack: f64,
    /// The pilot method: candidates tried for each mission (1: greedy), each judged by its
    /// greedy completion at this beam width.
    pub pilot_candidates: usize,
    pub pilot_beam_width: usize,
    /// The campaign chosen from the pool of every mission the synthesis judged
    /// ([`super::pool`]): the most nodes of its branch and bound (0: no pool).
    #[serde(default = "default_pool_nodes")]
    pub pool_nodes: usize,
    /// Rounds of the moves that plan runs of the campaign's missions again
    /// ([`super::reshape`]; 0: none).
    #[serde(default)]
    pub reshape_rounds: usize,
}

/// The pool selection's node budget by default: seconds on the GTOC9 pool.
pub const DEFAULT_POOL_NODES: usize = 2_000_000;

/// Rounds of reshaping moves by default (each lowers the estimated J by 0.5–2 % on GTOC9).
pub const DEFAULT_RESHAPE_ROUNDS: usize = 12;

fn default_pool_nodes() -> usize {
    DEFAULT_POOL_NODES
}

/// A search setting out of its range: which field of [`SearchOptions`], its value, and the
/// range it must be in.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the search's {field} is {value}: it must be {range}")]
pub struct SettingError {
    pub field: &'static str,
    pub value: String,
    pub range: String,
}

impl SearchOptions {
    /// Every setting within its range, or the first that is not (by field; `fleet solve`'s
    /// `--beam` is `beam_width`, its `--pilot` `pilot_candidates`; the fleet planners'
    /// options name them as `FleetOptions` does).
    pub fn validate(&self) -> Result<(), SettingError> {
        let count = |field: &'static str, v: usize, max: usize| {
            if (1..=max).contains(&v) {
                Ok(())
            } else {
                Err(SettingError {
                    field,
                    value: v.to_string(),
                    range: format!("in 1..={max}"),
                })
            }
        };
        count("beam_width", self.beam_width, 4096)?;
        count("children_per_chain", self.children_per_chain, 256)?;
        count("pilot_candidates", self.pilot_candidates, 256)?;
        count("pilot_beam_width", self.pilot_beam_width, 4096)?;
        for (field, v, max) in [
            ("pool_nodes", self.pool_nodes, 1_000_000_000),
            ("reshape_rounds", self.reshape_rounds, 1000),
        ] {
            if v > max {
                return Err(SettingError {
                    field,
                    value: v.to_string(),
                    range: format!("in 0..={max}"),
                });
            }
        }
        let number = |field: &'static str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(SettingError {
                    field,
                    value: kessler_orbits::display::shown(v),
                    range: format!("a number in {lo}..={hi}"),
                })
            }
        };
        number("targets_per_mission", self.targets_per_mission, 1.0, 1000.0)?;
        number("day_price_km_s", self.day_price_km_s, 0.0, 1.0)?;
        number("arrival_step_days", self.arrival_step_days, 0.01, 30.0)?;
        number("min_transfer_days", self.min_transfer_days, 0.0, 30.0)?;
        number("dv_calibration", self.dv_calibration, 0.1, 10.0)?;
        number("max_launch_kg", self.max_launch_kg, 1.0, 1e6)?;
        number("max_transfer_km_s", self.max_transfer_km_s, 0.0, 10.0)?;
        number("time_slack", self.time_slack, 0.01, 100.0)
    }
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            beam_width: 64,
            children_per_chain: 10,
            day_price_km_s: 0.003,
            arrival_step_days: 1.0,
            min_transfer_days: 1.0,
            dv_calibration: 1.45,
            max_launch_kg: 6_700.0,
            max_transfer_km_s: 0.6,
            banned: Vec::new(),
            targets_per_mission: 12.0,
            time_slack: 1.1,
            pilot_candidates: 1,
            pilot_beam_width: 8,
            pool_nodes: DEFAULT_POOL_NODES,
            reshape_rounds: DEFAULT_RESHAPE_ROUNDS,
        }
    }
}

/// A mission as planned: targets (indices into the problem's), rendezvous epochs and the
/// estimated Δv of each transfer.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlannedMission {
    pub targets: Vec<usize>,
    pub arrivals_day: Vec<f64>,
    pub est_dv_km_s: Vec<f64>,
}

impl PlannedMission {
    /// The end: the last rendezvous plus the stay.
    pub fn end_day(&self, problem: &FleetProblem) -> f64 {
        self.arrivals_day.last().copied().unwrap_or(f64::NAN) + problem.rules.stay_days
    }

    /// Launch mass and cost with the calibrated estimates, or `None` if the spacecraft cannot
    /// carry the propellant.
    pub fn estimated_cost(&self, problem: &FleetProblem, calibration: f64) -> Option<(f64, f64)> {
        let m = calibrated_launch_mass(problem, &self.est_dv_km_s, calibration)?;
        Some((
            m.m0_kg,
            problem.cost.mission_meur(m.m0_kg, problem.mass.dry_kg),
        ))
    }
}

/// The launch mass of a mission whose transfers are estimated at `est_dv_km_s`, each priced
/// at `calibration` times its estimate; `None` if the spacecraft cannot carry the propellant.
pub fn calibrated_launch_mass(
    problem: &FleetProblem,
    est_dv_km_s: &[f64],
    calibration: f64,
) -> Option<MissionMass> {
    let dv: Vec<f64> = est_dv_km_s.iter().map(|d| d * calibration).collect();
    problem.mass.launch_mass(&dv).ok()
}

/// A campaign as planned.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlannedCampaign {
    pub missions: Vec<PlannedMission>,
    /// Σ of the missions' estimated costs, MEUR.
    pub est_j_meur: f64,
    /// The settings that found it.
    pub options: SearchOptions,
}

/// Σ of the missions' estimated costs at `calibration`, MEUR (infinite if one cannot fly).
pub fn estimated_j(problem: &FleetProblem, missions: &[PlannedMission], calibration: f64) -> f64 {
    missions
        .iter()
        .map(|m| {
            m.estimated_cost(problem, calibration)
                .map_or(f64::INFINITY, |c| c.1)
        })
        .sum()
}

impl PlannedCampaign {
    /// Whether this can be a plan of `problem` (one read back from a file): settings in range,
    /// at least one mission, each of targets of the problem visited at most once, as many
    /// epochs as targets and one estimate per transfer, epochs increasing within the window,
    /// estimates and J finite and not negative. The first flaw, in words (mission 1-based).
    pub fn check(&self, problem: &FleetProblem) -> Result<(), String> {
        self.options
            .validate()
            .map_err(|e| format!("options: {e}"))?;
        if self.missions.is_empty() {
            return Err("it holds no missions".into());
        }
        if !(self.est_j_meur.is_finite() && self.est_j_meur >= 0.0 && self.est_j_meur < 1e9) {
            return Err(format!(
                "est_j_meur is {:e}, not a cost in MEUR",
                self.est_j_meur
            ));
        }
        let (n, r) = (problem.targets.len(), &problem.rules);
        let mut seen = vec![false; n];
        for (k, m) in self.missions.iter().enumerate() {
            let at = |what: String| format!("mission {}: {what}", k + 1);
            if m.targets.is_empty()
                || m.arrivals_day.len() != m.targets.len()
                || m.est_dv_km_s.len() + 1 != m.targets.len()
            {
                return Err(at(format!(
                    "{} targets, {} epochs and {} estimates (as many epochs, one estimate fewer)",
                    m.targets.len(),
                    m.arrivals_day.len(),
                    m.est_dv_km_s.len()
                )));
            }
            for &t in &m.targets {
                match seen.get_mut(t) {
                    None => return Err(at(format!("target {t}: the problem has {n}"))),
                    Some(true) => return Err(at(format!("target {t} is visited twice"))),
                    Some(s) => *s = true,
                }
            }
            let window = r.window_start_day - 1.0..=r.window_end_day + 1.0;
            for (j, d) in m.arrivals_day.iter().enumerate() {
                if !window.contains(d) {
                    return Err(at(format!(
                        "epoch {} ({d:e} d) is outside the window",
                        j + 1
                    )));
                }
                if j > 0 && *d <= m.arrivals_day[j - 1] {
                    return Err(at(format!("epoch {} is not after the one before", j + 1)));
                }
            }
            if let Some(v) = m
                .est_dv_km_s
                .iter()
                .find(|v| !(v.is_finite() && (0.0..=100.0).contains(*v)))
            {
                return Err(at(format!("a transfer estimated at {v:e} km/s")));
            }
        }
        Ok(())
    }
}
