//! A campaign (SPEC §10): *which* debris to visit, and in what order, within what a spacecraft
//! can really do — a total Δv budget, a horizon, a service time at each object and, optionally,
//! a refuelling depot whose stops restore the budget.
//!
//! In a scenario file it is the optional `mission` block; the objects may then carry a
//! `weight`:
//!
//! ```json
//! "mission": {"objective": "max-visits", "dv_budget_km_s": 3.0, "horizon_s": 604800,
//!             "service_s": 0, "refuel": {"depot": {"alt_km": 780, "inc_deg": 86.4,
//!             "raan_deg": 120, "u_deg": 0}, "refuel_s": 3600}}
//! ```
//!
//! Missing keys take the defaults below; unknown keys are an error. A scenario without the
//! block is the time-to-rendezvous problem of SPEC §1.

use kessler_orbits::ParkingOrbit;
use serde::{Deserialize, Serialize};
use serde_json::Value;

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

/// What a campaign maximises (ties: less total Δv, then an earlier final arrival).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The number of objects visited (every weight is 1).
    #[default]
    MaxVisits,
    /// The sum of the visited objects' weights.
    MaxWeight,
}

impl Objective {
    /// `max-visits` or `max-weight`, as in the file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::MaxVisits => "max-visits",
            Self::MaxWeight => "max-weight",
        }
    }

    /// The objective by name; the message lists the names.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name.trim() {
            "max-visits" => Ok(Self::MaxVisits),
            "max-weight" => Ok(Self::MaxWeight),
            other => Err(format!(
                "unknown objective {other:?} (expected max-visits or max-weight)"
            )),
        }
    }
}

/// A refuelling depot: a circular orbit given like the parking orbit; a stop there takes
/// `refuel_s` and restores the budget to B. It may be visited any number of times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refuel {
    pub depot: ParkingOrbit,
    pub refuel_s: f64,
}

/// The limits and the objective of a campaign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mission {
    pub objective: Objective,
    /// Δv that may be spent since the start or the last refuel, km/s.
    pub dv_budget_km_s: f64,
    /// The final arrival must be no later than t0 + `horizon_s`.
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
    /// Every field in range; the message names the field (`dv_budget_km_s: …`).
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name}: must be a finite number, got {v}"))
            }
        };
        finite("dv_budget_km_s", self.dv_budget_km_s)?;
        if self.dv_budget_km_s <= 0.0 || self.dv_budget_km_s > MAX_DV_BUDGET_KM_S {
            return Err(format!(
                "dv_budget_km_s: must be above 0 and at most {MAX_DV_BUDGET_KM_S} km/s, got {}",
                self.dv_budget_km_s
            ));
        }
        finite("horizon_s", self.horizon_s)?;
        if self.horizon_s <= 0.0 || self.horizon_s > MAX_HORIZON_S {
            return Err(format!(
                "horizon_s: must be above 0 and at most {MAX_HORIZON_S} s (one year), got {}",
                self.horizon_s
            ));
        }
        finite("service_s", self.service_s)?;
        if self.service_s < 0.0 || self.service_s >= self.horizon_s {
            return Err(format!(
                "service_s: must be at least 0 and below the horizon ({} s), got {}",
                self.horizon_s, self.service_s
            ));
        }
        if let Some(r) = &self.refuel {
            finite("refuel.refuel_s", r.refuel_s)?;
            if r.refuel_s < 0.0 || r.refuel_s >= self.horizon_s {
                return Err(format!(
                    "refuel.refuel_s: must be at least 0 and below the horizon ({} s), got {}",
                    self.horizon_s, r.refuel_s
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
        let mission = Self {
            objective: file.objective,
            dv_budget_km_s: file.dv_budget_km_s,
            horizon_s: file.horizon_s,
            service_s: file.service_s,
            refuel,
        };
        mission.validate()?;
        Ok(mission)
    }

    /// The `mission` block, every field written out.
    pub fn to_json_value(&self) -> Value {
        let file = MissionFile {
            objective: self.objective,
            dv_budget_km_s: self.dv_budget_km_s,
            horizon_s: self.horizon_s,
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

fn default_budget() -> f64 {
    DEFAULT_DV_BUDGET_KM_S
}
fn default_horizon() -> f64 {
    DEFAULT_HORIZON_S
}
fn default_refuel() -> f64 {
    DEFAULT_REFUEL_S
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    #[serde(default)]
    objective: Objective,
    #[serde(default = "default_budget")]
    dv_budget_km_s: f64,
    #[serde(default = "default_horizon")]
    horizon_s: f64,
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
                .contains("max-visits or max-weight")
        );
    }
}
