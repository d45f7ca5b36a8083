//! Choosing and parameterising a transfer model on the command line.

use std::sync::Arc;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use kessler_planners::scenario::ModelSpec;
use kessler_transfers::{MinTimeModel, PaperModel, PhasingModel, TransferModel};

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelName {
    /// Immediate departure, single revolution, Δv-optimal time of flight (the seed's setting).
    Paper,
    /// Earliest arrival with waiting, multi-revolution arcs and a Δv cap per leg.
    MinTime,
    /// Least Δv in a one-day departure window over arcs of up to 16 revolutions (campaigns).
    Phasing,
}

/// Transfer model options (SPEC §4). Unset values take the model's documented defaults.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// Transfer model.
    #[arg(long, value_enum, default_value = "paper")]
    pub model: ModelName,
    /// min-time: Δv cap of one leg, km/s [default 5; `inf` removes it].
    #[arg(long)]
    pub dv_cap_km_s: Option<f64>,
    /// min-time, phasing: longest wait before a departure, s [default 12000; phasing 86400].
    #[arg(long)]
    pub wait_max_s: Option<f64>,
    /// min-time, phasing: most complete revolutions of an arc [default 2; phasing 16].
    #[arg(long)]
    pub max_revs: Option<u32>,
    /// Longest time of flight, s [default 12000; phasing 86400].
    #[arg(long)]
    pub tof_max_s: Option<f64>,
}

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>> {
    match v {
        Some(x) if x.is_nan() || x <= 0.0 => bail!("--{name} must be a positive number, got {x}"),
        other => Ok(other),
    }
}

impl ModelArgs {
    pub fn build(&self) -> Result<Arc<dyn TransferModel>> {
        Ok(self.spec()?.build())
    }

    /// The model as a scenario file stores it.
    pub fn spec(&self) -> Result<ModelSpec> {
        let tof_max = positive("tof-max-s", self.tof_max_s)?;
        if let Some(t) = tof_max
            && (!t.is_finite() || t < 300.0)
        {
            bail!("--tof-max-s must be finite and at least 300 s (the shortest flight), got {t}");
        }
        match self.model {
            ModelName::Paper => {
                if self.dv_cap_km_s.is_some() {
                    bail!("--dv-cap-km-s applies to --model min-time only");
                }
                if self.wait_max_s.is_some() || self.max_revs.is_some() {
                    bail!("--wait-max-s and --max-revs apply to --model min-time and phasing only");
                }
                let mut m = PaperModel::default();
                if let Some(t) = tof_max {
                    m.tau_max_s = t;
                }
                Ok(ModelSpec::Paper(m))
            }
            ModelName::Phasing => {
                if self.dv_cap_km_s.is_some() {
                    bail!(
                        "--dv-cap-km-s applies to --model min-time only (a campaign's budget is its --dv-budget-km-s)"
                    );
                }
                let mut m = PhasingModel::default();
                if let Some(t) = tof_max {
                    m.tau_max_s = t;
                }
                if let Some(w) = self.wait_max_s {
                    if !w.is_finite() || w < 0.0 {
                        bail!(
                            "--wait-max-s must be a finite number ≥ 0, got {}",
                            kessler_orbits::display::shown(w)
                        );
                    }
                    m.window_s = w;
                }
                if let Some(r) = self.max_revs {
                    m.max_revs = r;
                }
                m.validate().map_err(|e| self.blame_wait(e))?;
                Ok(ModelSpec::Phasing(m))
            }
            ModelName::MinTime => {
                let mut m = MinTimeModel::default();
                if let Some(t) = tof_max {
                    m.tau_max_s = t;
                }
                if let Some(c) = positive("dv-cap-km-s", self.dv_cap_km_s)? {
                    m.dv_leg_max_km_s = c;
                }
                if let Some(w) = self.wait_max_s {
                    if !w.is_finite() || w < 0.0 {
                        bail!(
                            "--wait-max-s must be a finite number ≥ 0, got {}",
                            kessler_orbits::display::shown(w)
                        );
                    }
                    m.wait_max_s = w;
                }
                if let Some(r) = self.max_revs {
                    if r > kessler_transfers::lambert::MAX_REVS {
                        bail!(
                            "--max-revs must be at most {}",
                            kessler_transfers::lambert::MAX_REVS
                        );
                    }
                    m.max_revs = r;
                }
                m.validate().map_err(|e| self.blame_wait(e))?;
                Ok(ModelSpec::MinTime(m))
            }
        }
    }

    /// A model error that the waiting window caused says so: a huge `--wait-max-s` makes the
    /// departure grid too fine for its step, and the model names the step, not the flag.
    fn blame_wait(&self, e: impl std::fmt::Display) -> anyhow::Error {
        match self.wait_max_s {
            Some(w) => anyhow::anyhow!(
                "--wait-max-s {}: the departure window is too long for the model's grid ({e})",
                kessler_orbits::display::shown(w)
            ),
            None => anyhow::anyhow!("{e}"),
        }
    }
}
