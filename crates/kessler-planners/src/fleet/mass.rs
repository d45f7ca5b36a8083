//! The mass a mission of a fleet needs at launch and what it costs. GTOC9's model is the built-in instance
//! (docs/gtoc9/rules.md §1.7–1.9): each target receives a de-orbit package that the
//! spacecraft leaves there; every transfer burns propellant by Tsiolkovsky's equation; the
//! launch puts the spacecraft on its first target; a mission costs c + α (m0 − m_dry)².

/// A spacecraft's masses and engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassModel {
    pub dry_kg: f64,
    /// The most propellant it can carry at launch.
    pub max_propellant_kg: f64,
    /// Left at each target (GTOC9's de-orbit package).
    pub package_kg: f64,
    pub isp_s: f64,
    pub g0_m_s2: f64,
}

/// GTOC9's spacecraft: 2,000 kg dry, ≤ 5,000 kg of propellant, 30 kg per debris, Isp 340 s.
pub const GTOC9_SPACECRAFT: MassModel = MassModel {
    dry_kg: 2_000.0,
    max_propellant_kg: 5_000.0,
    package_kg: 30.0,
    isp_s: 340.0,
    g0_m_s2: 9.806_65,
};

/// A mission's cost model: c + α (m0 − m_dry)², MEUR.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostModel {
    pub base_meur: f64,
    pub alpha_meur_per_kg2: f64,
}

/// GTOC9's cost with the base cost at its final value, 55 MEUR, as later papers report J
/// (the competition's base cost rose from 45 to 55 MEUR with the submission date).
pub const GTOC9_COST: CostModel = CostModel {
    base_meur: 55.0,
    alpha_meur_per_kg2: 2.0e-6,
};

/// What a mission needs at launch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionMass {
    /// Launch mass: dry + propellant + every package.
    pub m0_kg: f64,
    pub propellant_kg: f64,
    pub packages: usize,
}

/// Why a mission cannot be flown by the spacecraft.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MassError {
    #[error("transfer {index}: Δv {dv_km_s} km/s is not a finite number ≥ 0")]
    BadDv { index: usize, dv_km_s: f64 },
    #[error(
        "the mission needs {propellant_kg:.3} kg of propellant, more than the {max_kg} kg the spacecraft carries"
    )]
    TooMuchPropellant { propellant_kg: f64, max_kg: f64 },
}

impl MassModel {
    /// Effective exhaust velocity, km/s.
    pub fn exhaust_km_s(&self) -> f64 {
        self.isp_s * self.g0_m_s2 / 1000.0
    }

    /// The launch mass of a mission to `transfers_dv_km_s.len() + 1` targets, whose transfers
    /// (each both its impulses) cost these Δv in order. Backwards from the end: the spacecraft
    /// ends dry; it carried each target's package until that target; each transfer multiplies
    /// the mass before it by exp(Δv / c).
    pub fn launch_mass(&self, transfers_dv_km_s: &[f64]) -> Result<MissionMass, MassError> {
        let c = self.exhaust_km_s();
        let mut m = self.dry_kg + self.package_kg; // arriving at the last target
        for (index, &dv) in transfers_dv_km_s.iter().enumerate().rev() {
            if !(dv.is_finite() && dv >= 0.0) {
                return Err(MassError::BadDv {
                    index: index + 1,
                    dv_km_s: dv,
                });
            }
            m = m * (dv / c).exp() + self.package_kg;
        }
        let packages = transfers_dv_km_s.len() + 1;
        let propellant_kg = m - self.dry_kg - self.package_kg * packages as f64;
        if propellant_kg > self.max_propellant_kg {
            return Err(MassError::TooMuchPropellant {
                propellant_kg,
                max_kg: self.max_propellant_kg,
            });
        }
        Ok(MissionMass {
            m0_kg: m,
            propellant_kg,
            packages,
        })
    }
}

impl CostModel {
    /// A mission's cost, MEUR, for launch mass `m0_kg` of a spacecraft of `dry_kg`.
    pub fn mission_meur(&self, m0_kg: f64, dry_kg: f64) -> f64 {
        self.base_meur + self.alpha_meur_per_kg2 * (m0_kg - dry_kg).powi(2)
    }
}
