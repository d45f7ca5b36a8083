//! A campaign's limits on the command line (SPEC §10's `mission` block).

use anyhow::{Result, anyhow, bail};
use clap::Args;
use kessler_orbits::ParkingOrbit;
use kessler_planners::scenario::mission::{DEFAULT_REFUEL_S, MAX_HORIZON_S};
use kessler_planners::scenario::{Mission, Objective, Refuel};

/// Campaign options (SPEC §10): which debris to visit under a Δv budget and a horizon. Without
/// `--mission`, a scenario is the tour of every object.
#[derive(Args, Debug, Clone, Default)]
pub struct MissionArgs {
    /// Make the scenarios campaigns with this objective: max-visits or max-weight.
    #[arg(long, value_name = "OBJECTIVE")]
    pub mission: Option<String>,
    /// Campaign: total Δv budget (since the start or the last refuel), km/s [default 3].
    #[arg(long)]
    pub dv_budget_km_s: Option<f64>,
    /// Campaign: horizon, days after t0 [default 7].
    #[arg(long)]
    pub horizon_days: Option<f64>,
    /// Campaign: service time at each object, s [default 0].
    #[arg(long)]
    pub service_s: Option<f64>,
    /// Campaign: a refuelling depot in the circular orbit ALT_KM:INC_DEG:RAAN_DEG:U_DEG; a stop
    /// there restores the budget.
    #[arg(long, value_name = "ALT:INC:RAAN:U")]
    pub refuel_depot: Option<String>,
    /// Campaign: time a depot stop takes, s [default 3600].
    #[arg(long)]
    pub refuel_s: Option<f64>,
}

impl MissionArgs {
    /// The mission the options give (`None` without `--mission`), checked.
    pub fn mission(&self) -> Result<Option<Mission>> {
        let Some(objective) = &self.mission else {
            let stray = [
                ("--dv-budget-km-s", self.dv_budget_km_s.is_some()),
                ("--horizon-days", self.horizon_days.is_some()),
                ("--service-s", self.service_s.is_some()),
                ("--refuel-depot", self.refuel_depot.is_some()),
                ("--refuel-s", self.refuel_s.is_some()),
            ];
            if let Some((flag, _)) = stray.iter().find(|(_, given)| *given) {
                bail!(
                    "{flag} applies to campaigns only: give --mission max-visits (or max-weight)"
                );
            }
            return Ok(None);
        };
        let objective = Objective::parse(objective).map_err(|e| anyhow!("--mission: {e}"))?;
        if self.refuel_s.is_some() && self.refuel_depot.is_none() {
            bail!("--refuel-s needs --refuel-depot ALT:INC:RAAN:U");
        }
        // An objective that visits every object has no limits unless given (SPEC §1's tour);
        // a subset objective takes SPEC §10's defaults.
        let base = if objective.visits_all() {
            Mission::tour()
        } else {
            Mission::default()
        };
        let mut m = Mission { objective, ..base };
        if let Some(b) = self.dv_budget_km_s {
            m.dv_budget_km_s = b;
        }
        if let Some(d) = self.horizon_days {
            let max_days = MAX_HORIZON_S / 86_400.0;
            if !(d > 0.0 && d <= max_days) {
                bail!(
                    "--horizon-days: must be above 0 and at most {max_days} days, got {}",
                    kessler_orbits::display::shown(d)
                );
            }
            m.horizon_s = d * 86_400.0;
        }
        if let Some(s) = self.service_s {
            m.service_s = s;
        }
        if let Some(depot) = &self.refuel_depot {
            let depot = ParkingOrbit::parse(depot).map_err(|e| anyhow!("--refuel-depot: {e}"))?;
            m.refuel = Some(Refuel {
                depot,
                refuel_s: self.refuel_s.unwrap_or(DEFAULT_REFUEL_S),
            });
        }
        m.validate().map_err(|e| {
            // Name the flag, not the file field the message starts with.
            let (field, rest) = e.split_once(": ").unwrap_or(("", &e));
            let flag = match field {
                "dv_budget_km_s" => "--dv-budget-km-s",
                "horizon_s" => "--horizon-days",
                "service_s" => "--service-s",
                "refuel.refuel_s" => "--refuel-s",
                "refuel.depot" => "--refuel-depot",
                _ => return anyhow!(e),
            };
            anyhow!("{flag}: {rest}")
        })?;
        Ok(Some(m))
    }
}

impl MissionArgs {
    /// Whether any campaign option is given.
    pub fn any_given(&self) -> bool {
        self.mission.is_some()
            || self.dv_budget_km_s.is_some()
            || self.horizon_days.is_some()
            || self.service_s.is_some()
            || self.refuel_depot.is_some()
            || self.refuel_s.is_some()
    }

    /// The mission of the options, `--mission` defaulting to max-visits (for commands that are
    /// campaigns by themselves, such as `reproduce --campaign`).
    pub fn mission_or_default(&self) -> Result<Mission> {
        let mut args = self.clone();
        args.mission.get_or_insert_with(|| "max-visits".into());
        args.mission()?
            .ok_or_else(|| anyhow!("internal: a mission with an objective"))
    }
}
