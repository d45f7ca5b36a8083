//! What a mission optimises: one objective per problem, and everything that follows from it —
//! whether every object must be visited, which plan wins, which metrics a result carries.
//!
//! Adding an objective is adding a variant here (its name, [`Objective::visits_all`],
//! [`Objective::beats`] and [`Objective::metrics`]) and declaring it in the planners that
//! support it (`PlannerEntry::objectives` in the registry); nothing else needs to change.

use serde::{Deserialize, Serialize};

/// What a mission optimises.
/// Two plans' total weights within this are equal (a quarter of
/// [`crate::scenario::MIN_WEIGHT`]; [`crate::scenario::MAX_WEIGHT`] says why it is enough).
pub const WEIGHT_TIE: f64 = 2.5e-4;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Visit every object; least time to rendezvous (the last arrival), SPEC §1.
    MinTime,
    /// Visit every object; least total Δv (ties: the earlier last arrival).
    MinDv,
    /// Visit any subset; the most objects (every weight 1), SPEC §10.
    MaxVisits,
    /// Visit any subset; the most total weight, SPEC §10.
    MaxWeight,
    /// A fleet (GTOC9): every object removed by missions launched one after another; the
    /// least cost Σ cᵢ + α (m0ᵢ − m_dry)², MEUR (ties: less total Δv).
    MinCost,
}

/// Every objective, in the order `kessler planners` lists them.
pub const OBJECTIVES: [Objective; 5] = [
    Objective::MinTime,
    Objective::MinDv,
    Objective::MaxVisits,
    Objective::MaxWeight,
    Objective::MinCost,
];

/// The figures a plan is judged by.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Outcome {
    /// The visited weight (the number of visits when every weight is 1).
    pub weight: f64,
    /// Δv spent in all, km/s.
    pub dv_km_s: f64,
    /// The last arrival, s after t0 (0 when nothing is visited): the TTR of a complete tour.
    pub end_s: f64,
    /// A fleet's cost, MEUR (`min-cost`; 0 for every other objective).
    pub cost_meur: f64,
}

/// Which of a plan's metrics an objective's results carry (the others are `null`/empty).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Metrics {
    /// The time to rendezvous with every object (`ttr_s`): only when every object is visited.
    pub ttr: bool,
    /// The visited weight (`weight`): only when objects may carry weights.
    pub weight: bool,
    /// A fleet's cost and missions (`cost_meur`, `missions`): only for `min-cost`.
    pub cost: bool,
}

impl Objective {
    /// The name in files and on the command line (`min-time`, `max-visits`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::MinTime => "min-time",
            Self::MinDv => "min-dv",
            Self::MaxVisits => "max-visits",
            Self::MaxWeight => "max-weight",
            Self::MinCost => "min-cost",
        }
    }

    /// The objective by name; the message lists the names.
    pub fn parse(name: &str) -> Result<Self, String> {
        let name = name.trim();
        OBJECTIVES
            .into_iter()
            .find(|o| o.name() == name)
            .ok_or_else(|| {
                let known: Vec<&str> = OBJECTIVES.iter().map(|o| o.name()).collect();
                format!(
                    "unknown objective {name:?} (expected one of {})",
                    known.join(", ")
                )
            })
    }

    /// Whether a plan must visit every object (else any subset, including none).
    pub fn visits_all(self) -> bool {
        matches!(self, Self::MinTime | Self::MinDv | Self::MinCost)
    }

    /// Whether plans are fleets: missions launched one after another, each stop list
    /// beginning with a launch (`min-cost`).
    pub fn is_fleet(self) -> bool {
        self == Self::MinCost
    }

    /// Whether objects may carry weights other than 1.
    pub fn weighted(self) -> bool {
        self == Self::MaxWeight
    }

    /// The metrics a result of this objective carries.
    pub fn metrics(self) -> Metrics {
        Metrics {
            ttr: matches!(self, Self::MinTime | Self::MinDv),
            weight: matches!(self, Self::MaxVisits | Self::MaxWeight),
            cost: self.is_fleet(),
        }
    }

    /// Whether `a` is a better plan than `b` under this objective.
    ///
    /// - `min-time`: the earlier last arrival (then less Δv);
    /// - `min-dv`: less total Δv (then the earlier last arrival);
    /// - `min-cost`: the lower cost (then less total Δv);
    /// - `max-visits`, `max-weight` (SPEC §10): more weight; at equal weight less total Δv, then
    ///   an earlier last arrival. Weights within [`WEIGHT_TIE`] are equal: the same set summed
    ///   in another order must not win on rounding, and one visit more always counts.
    pub fn beats(self, a: &Outcome, b: &Outcome) -> bool {
        let by = |x: f64, y: f64, then_x: f64, then_y: f64| {
            if x != y { x < y } else { then_x < then_y }
        };
        match self {
            Self::MinTime => by(a.end_s, b.end_s, a.dv_km_s, b.dv_km_s),
            Self::MinDv => by(a.dv_km_s, b.dv_km_s, a.end_s, b.end_s),
            Self::MinCost => by(a.cost_meur, b.cost_meur, a.dv_km_s, b.dv_km_s),
            Self::MaxVisits | Self::MaxWeight => {
                if (a.weight - b.weight).abs() > WEIGHT_TIE {
                    return a.weight > b.weight;
                }
                by(a.dv_km_s, b.dv_km_s, a.end_s, b.end_s)
            }
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_ones_list_the_known() {
        for o in OBJECTIVES {
            assert_eq!(Objective::parse(o.name()), Ok(o));
            let json = serde_json::to_value(o).unwrap();
            assert_eq!(json, o.name());
        }
        let e = Objective::parse("max").unwrap_err();
        assert!(
            e.contains("min-time, min-dv, max-visits, max-weight, min-cost"),
            "{e}"
        );
    }

    #[test]
    fn each_objective_ranks_by_its_own_figure_first() {
        let fast = Outcome {
            weight: 2.0,
            dv_km_s: 3.0,
            end_s: 100.0,
            cost_meur: 70.0,
        };
        let cheap = Outcome {
            weight: 2.0,
            dv_km_s: 1.0,
            end_s: 200.0,
            cost_meur: 60.0,
        };
        let more = Outcome {
            weight: 3.0,
            dv_km_s: 9.0,
            end_s: 900.0,
            cost_meur: 50.0,
        };
        assert!(Objective::MinTime.beats(&fast, &cheap));
        assert!(Objective::MinDv.beats(&cheap, &fast));
        assert!(Objective::MaxVisits.beats(&more, &cheap));
        assert!(Objective::MaxWeight.beats(&cheap, &fast));
        assert!(Objective::MinCost.beats(&more, &cheap) && Objective::MinCost.beats(&cheap, &fast));
        // Rounding of the same weight summed in another order does not decide.
        let a = Outcome {
            weight: 0.1 + 0.2,
            ..cheap
        };
        let b = Outcome {
            weight: 0.3,
            dv_km_s: 1.5,
            ..cheap
        };
        assert!(Objective::MaxWeight.beats(&a, &b));
        assert!(!Objective::MinTime.beats(&fast, &fast));
    }
}
