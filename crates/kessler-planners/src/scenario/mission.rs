//! A mission's objective and limits: for a campaign (SPEC §10), *which* debris to visit, and
//! in what order, within what a spacecraft can really do — a total Δv budget, a horizon, a
//! service time at each object and, optionally, a refuelling depot whose stops restore the
//! budget; for a tour, every object (`min-time`, `min-dv`), by default with no limits beyond
//! the transfer model's.
//!
//! In a scenario file it is the optional `mission` block; the objects may then carry a
//! `weight` (objective `max-weight`):
//!
//! ```json
//! "mission": {"objective": "max-visits", "dv_budget_km_s": 3.0, "horizon_s": 604800,
//!             "service_s": 0, "refuel": {"depot": {"alt_km": 780, "inc_deg": 86.4,
//!             "raan_deg": 120, "u_deg": 0}, "refuel_s": 3600}}
//! ```
//!
//! Missing keys take the defaults below (a block without an objective is `max-visits`);
//! unknown keys are an error. A scenario without the block is the time-to-rendezvous problem
//! of SPEC §1 ([`Mission::tour`]).

use kessler_orbits::ParkingOrbit;
use kessler_orbits::display::shown;
use serde::{Deserialize, Serialize};
use serde_json::Value;

pub use crate::objective::Objective;

/// SPEC §10's default total Δv budget B, km/s.
pub const DEFAULT_DV_BUDGET_KM_S: f64 = 3.0;
/// SPEC §10's default horizon H: 7 days, s.
pub const DEFAULT_HORIZON_S: f64 = 7.0 * 86_400.0;
/// SPEC §10's default time a depot stop takes, s.
pub const DEFAULT_REFUEL_S: f64 = 3_600.0;
/// The largest budget accepted, km/s: no spacecraft carries more (an electric tug over its
/// whole life, say); a larger number is a unit mistake (m/s for km/s).
pub const MAX_DV_BUDGET_KM_S: f64 = 50.0;
/// The longest horizon accepted: one year, s. SGP4 states of element sets a year old are
/// kilometres off, and the legs with them.
pub const MAX_HORIZON_S: f64 = 365.0 * 86_400.0;

/// A refuelling depot: a circular orbit given like the parking orbit; a stop there takes
/// `refuel_s` and restores the budget to B. It may be visited any number of times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refuel {
    pub depot: ParkingOrbit,
    pub refuel_s: f64,
}

/// The objective and the limits of a mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mission {
    pub objective: Objective,
    /// Δv that may be spent since the start or the last refuel, km/s (∞: no budget beyond the
    /// model's, only for an objective that visits every object).
    pub dv_budget_km_s: f64,
    /// The final arrival must be no later than t0 + `horizon_s` (∞: none, likewise).
    pub horizon_s: f64,
    /// Time spent at each object after the rendezvous, s.
    pub service_s: f64,
    pub refuel: Option<Refuel>,
}

impl Default for Mission {
    /// SPEC §10's defaults: max-visits, 3 km/s, 7 days, no service time, no depot.
    fn default() -> Self {
        Self {
            objective: Objective::MaxVisits,
            dv_budget_km_s: DEFAULT_DV_BUDGET_KM_S,
            horizon_s: DEFAULT_HORIZON_S,
            service_s: 0.0,
            refuel: None,
        }
    }
}

impl Mission {
    /// The seed's tour (SPEC §1): every object in least time, no budget or horizon beyond the
    /// transfer model's. What a scenario without a `mission` block means.
    pub fn tour() -> Self {
        Self {
            objective: Objective::MinTime,
            dv_budget_km_s: f64::INFINITY,
            horizon_s: f64::INFINITY,
            service_s: 0.0,
            refuel: None,
        }
    }

    /// Every field in range; the message names the field (`dv_budget_km_s: …`). An objective
    /// that visits every object may leave the budget and the horizon unlimited.
    pub fn validate(&self) -> Result<(), String> {
        if self.objective.is_fleet() {
            return Err(format!(
                "objective: {} is a fleet's objective, planned on a fleet scenario (`\"kind\": \"fleet\"`, \
                 `kessler scenario sample --problem gtoc9`), not on a scenario of TLE objects",
                self.objective
            ));
        }
        let finite = |name: &str, v: f64| {
            if v.is_finite() || (v == f64::INFINITY && self.objective.visits_all()) {
                Ok(())
            } else {
                Err(format!("{name}: must be a finite number, got {}", shown(v)))
            }
        };
        finite("dv_budget_km_s", self.dv_budget_km_s)?;
        if self.dv_budget_km_s <= 0.0
            || (self.dv_budget_km_s > MAX_DV_BUDGET_KM_S && self.dv_budget_km_s.is_finite())
        {
            return Err(format!(
                "dv_budget_km_s: must be above 0 and at most {MAX_DV_BUDGET_KM_S} km/s, got {}",
                shown(self.dv_budget_km_s)
            ));
        }
        finite("horizon_s", self.horizon_s)?;
        if self.horizon_s <= 0.0 || (self.horizon_s > MAX_HORIZON_S && self.horizon_s.is_finite()) {
            return Err(format!(
                "horizon_s: must be above 0 and at most {MAX_HORIZON_S} s (one year), got {}",
                shown(self.horizon_s)
            ));
        }
        finite("service_s", self.service_s)?;
        if self.service_s < 0.0 || self.service_s >= self.horizon_s {
            return Err(format!(
                "service_s: must be at least 0 and below the horizon ({} s), got {}",
                shown(self.horizon_s),
                shown(self.service_s)
            ));
        }
        if let Some(r) = &self.refuel {
            // The tour planners never refuel: a depot is for the objectives that choose a
            // subset, whose planners use it.
            if self.objective.visits_all() {
                return Err(format!(
                    "refuel: a depot is for a campaign (max-visits, max-weight), not for {}",
                    self.objective
                ));
            }
            finite("refuel.refuel_s", r.refuel_s)?;
            if r.refuel_s < 0.0 || r.refuel_s >= self.horizon_s {
                return Err(format!(
                    "refuel.refuel_s: must be at least 0 and below the horizon ({} s), got {}",
                    shown(self.horizon_s),
                    shown(r.refuel_s)
                ));
            }
            ParkingOrbit::new(
                r.depot.alt_km,
                r.depot.inc_deg,
                r.depot.raan_deg,
                r.depot.u_deg,
            )
            .map_err(|e| format!("refuel.depot: {e}"))?;
        }
        Ok(())
    }

    /// The mission of a scenario file's `mission` block, checked; the message names the field.
    pub fn from_json_value(value: &Value) -> Result<Self, String> {
        let file = MissionFile::deserialize(value).map_err(|e| e.to_string())?;
        // The depot is checked with the rest, by `validate`.
        let refuel = file.refuel.map(|r| Refuel {
            depot: ParkingOrbit {
                alt_km: r.depot.alt_km,
                inc_deg: r.depot.inc_deg,
                raan_deg: r.depot.raan_deg,
                u_deg: r.depot.u_deg,
            },
            refuel_s: r.refuel_s,
        });
        // A subset objective takes SPEC §10's defaults; one that visits every object is
        // unlimited unless the block says otherwise.
        let (budget, horizon) = if file.objective.visits_all() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (DEFAULT_DV_BUDGET_KM_S, DEFAULT_HORIZON_S)
        };
        let mission = Self {
            objective: file.objective,
            dv_budget_km_s: file.dv_budget_km_s.unwrap_or(budget),
            horizon_s: file.horizon_s.unwrap_or(horizon),
            service_s: file.service_s,
            refuel,
        };
        mission.validate()?;
        Ok(mission)
    }

    /// The `mission` block, every field written out (an unlimited budget or horizon is left
    /// out: JSON has no infinity).
    pub fn to_json_value(&self) -> Value {
        let file = MissionFile {
            objective: self.objective,
            dv_budget_km_s: Some(self.dv_budget_km_s).filter(|b| b.is_finite()),
            horizon_s: Some(self.horizon_s).filter(|h| h.is_finite()),
            service_s: self.service_s,
            refuel: self.refuel.map(|r| RefuelFile {
                depot: DepotFile {
                    alt_km: r.depot.alt_km,
                    inc_deg: r.depot.inc_deg,
                    raan_deg: r.depot.raan_deg,
                    u_deg: r.depot.u_deg,
                },
                refuel_s: r.refuel_s,
            }),
        };
        // Finite numbers and plain strings (validated): serialising cannot fail.
        serde_json::to_value(file).unwrap_or(Value::Null)
    }
}

fn default_objective() -> Objective {
    Objective::MaxVisits
}
fn default_refuel() -> f64 {
    DEFAULT_REFUEL_S
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    /// A block without one is a campaign (the block came with SPEC §10).
    #[serde(default = "default_objective")]
    objective: Objective,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dv_budget_km_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    horizon_s: Option<f64>,
    #[serde(default)]
    service_s: f64,
    /// `null` or absent: no depot.
    #[serde(default)]
    refuel: Option<RefuelFile>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RefuelFile {
    depot: DepotFile,
    #[serde(default = "default_refuel")]
    refuel_s: f64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DepotFile {
    alt_km: f64,
    inc_deg: f64,
    raan_deg: f64,
    #[serde(default)]
    u_deg: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn defaults_fill_missing_keys_and_round_trip() {
        let m = Mission::from_json_value(&json!({})).unwrap();
        assert_eq!(m, Mission::default());
        assert_eq!(m.horizon_s, 604_800.0);
        let full = json!({"objective": "max-weight", "dv_budget_km_s": 2.5, "horizon_s": 86400.0,
            "service_s": 600.0, "refuel": {"depot": {"alt_km": 780.0, "inc_deg": 86.4,
            "raan_deg": 120.0, "u_deg": 0.0}, "refuel_s": 1800.0}});
        let m = Mission::from_json_value(&full).unwrap();
        assert_eq!(m.objective, Objective::MaxWeight);
        assert_eq!(m.refuel.map(|r| r.refuel_s), Some(1800.0));
        assert_eq!(m.to_json_value(), full);
        assert_eq!(Mission::from_json_value(&m.to_json_value()).unwrap(), m);
        // A depot's refuel time defaults to an hour.
        let r = Mission::from_json_value(&json!({"refuel": {"depot": {"alt_km": 700.0,
            "inc_deg": 86.0, "raan_deg": 0.0}}}))
        .unwrap();
        assert_eq!(r.refuel.map(|r| r.refuel_s), Some(DEFAULT_REFUEL_S));
    }

    #[test]
    fn bad_blocks_name_the_field() {
        let err = |v: Value| Mission::from_json_value(&v).unwrap_err();
        assert!(err(json!({"dv_budget_km_s": 0.0})).starts_with("dv_budget_km_s: must be above 0"));
        assert!(err(json!({"dv_budget_km_s": 3000.0})).contains("at most 50 km/s, got 3000"));
        assert!(err(json!({"horizon_s": -1.0})).starts_with("horizon_s:"));
        assert!(err(json!({"horizon_s": 4e7})).contains("one year"));
        assert!(
            err(json!({"service_s": 700000.0}))
                .starts_with("service_s: must be at least 0 and below the horizon")
        );
        assert!(err(json!({"objective": "max-fun"})).contains("unknown variant `max-fun`"));
        // A fleet's objective is a fleet scenario's, not a TLE scenario's mission.
        assert!(err(json!({"objective": "min-cost"})).contains("fleet scenario"));
        // Only an objective that visits every object may go without a budget or a horizon.
        let m = Mission::from_json_value(&json!({"objective": "min-dv"})).unwrap();
        assert_eq!(
            (m.dv_budget_km_s, m.horizon_s),
            (f64::INFINITY, f64::INFINITY)
        );
        assert_eq!(
            m.to_json_value(),
            json!({"objective": "min-dv", "service_s": 0.0, "refuel": null})
        );
        assert!(err(json!({"budget": 3.0})).contains("unknown field `budget`"));
        assert!(err(json!({"dv_budget_km_s": "3"})).contains("invalid type"));
        let e =
            err(json!({"refuel": {"depot": {"alt_km": 10.0, "inc_deg": 86.0, "raan_deg": 0.0}}}));
        assert!(e.starts_with("refuel.depot: invalid parking orbit"), "{e}");
        let e = err(
            json!({"refuel": {"depot": {"alt_km": 700.0, "inc_deg": 86.0, "raan_deg": 0.0}, "refuel_s": -5.0}}),
        );
        assert!(e.starts_with("refuel.refuel_s:"), "{e}");
        assert!(err(json!({"refuel": {"refuel_s": 5.0}})).contains("missing field `depot`"));
    }

    #[test]
    fn objectives_parse_by_name() {
        assert_eq!(Objective::parse("max-visits"), Ok(Objective::MaxVisits));
        assert_eq!(
            Objective::parse("max-weight").map(Objective::name),
            Ok("max-weight")
        );
        assert!(
            Objective::parse("max")
                .unwrap_err()
                .contains("max-visits, max-weight")
        );
    }
}
