//! Catalog statistics for `kessler catalog info`.

use chrono::{DateTime, Utc};
use serde::Serialize;

use crate::catalog::Catalog;

/// Re-exported where callers have always found it.
pub use crate::record::mean_altitude_km;

/// Circular mean of angles in degrees, in [0, 360); `None` when undefined (empty or balanced).
pub fn circular_mean_deg(angles_deg: &[f64]) -> Option<f64> {
    let (s, c) = angles_deg.iter().fold((0.0, 0.0), |(s, c), a| {
        let (sa, ca) = a.to_radians().sin_cos();
        (s + sa, c + ca)
    });
    if angles_deg.is_empty() || s.hypot(c) < 1e-12 * angles_deg.len() as f64 {
        return None;
    }
    Some(s.atan2(c).to_degrees().rem_euclid(360.0))
}

/// Mean resultant length R̄ ∈ [0, 1] of angles in degrees (1: all equal, 0: uniform spread).
pub fn mean_resultant_length(angles_deg: &[f64]) -> f64 {
    if angles_deg.is_empty() {
        return 0.0;
    }
    let (s, c) = angles_deg.iter().fold((0.0, 0.0), |(s, c), a| {
        let (sa, ca) = a.to_radians().sin_cos();
        (s + sa, c + ca)
    });
    s.hypot(c) / angles_deg.len() as f64
}

/// Quantiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distribution {
    pub min: f64,
    pub p10: f64,
    pub p25: f64,
    pub median: f64,
    pub p75: f64,
    pub p90: f64,
    pub max: f64,
    pub mean: f64,
}

/// Linear-interpolation quantile (numpy's default) of a sorted slice.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

impl Distribution {
    /// `None` for an empty sample.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Some(Self {
            min: v[0],
            p10: quantile_sorted(&v, 0.10),
            p25: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            p75: quantile_sorted(&v, 0.75),
            p90: quantile_sorted(&v, 0.90),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// RAAN spread: circular statistics and a 12-sector histogram (30° each, from 0°).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RaanSpread {
    pub circular_mean_deg: Option<f64>,
    pub mean_resultant_length: f64,
    pub sector_counts_30deg: [usize; 12],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CatalogSummary {
    pub source: String,
    pub format: String,
    pub objects: usize,
    pub skipped: usize,
    pub epoch_min: DateTime<Utc>,
    pub epoch_median: DateTime<Utc>,
    pub epoch_max: DateTime<Utc>,
    pub inclination_deg: Distribution,
    pub mean_altitude_km: Distribution,
    pub eccentricity: Distribution,
    pub raan_deg: Distribution,
    pub raan_spread: RaanSpread,
}

impl CatalogSummary {
    /// Statistics of a loaded catalog (which is never empty).
    pub fn of(catalog: &Catalog) -> Self {
        let els: Vec<&sgp4::Elements> = catalog.objects.iter().map(|o| &o.elements).collect();
        let dist = |f: &dyn Fn(&sgp4::Elements) -> f64| {
            let v: Vec<f64> = els.iter().map(|e| f(e)).collect();
            Distribution::of(&v).unwrap_or(Distribution {
                min: 0.0,
                p10: 0.0,
                p25: 0.0,
                median: 0.0,
                p75: 0.0,
                p90: 0.0,
                max: 0.0,
                mean: 0.0,
            })
        };
        let mut epochs: Vec<DateTime<Utc>> = els.iter().map(|e| e.datetime.and_utc()).collect();
        epochs.sort();
        let raans: Vec<f64> = els
            .iter()
            .map(|e| e.right_ascension.rem_euclid(360.0))
            .collect();
        let mut sectors = [0usize; 12];
        for r in &raans {
            sectors[((r / 30.0) as usize).min(11)] += 1;
        }
        let epoch_at = |i: usize| epochs.get(i).copied().unwrap_or_default();
        Self {
            source: catalog.source.clone(),
            format: catalog.format.to_string(),
            objects: catalog.objects.len(),
            skipped: catalog.skipped.len(),
            epoch_min: epoch_at(0),
            // Lower median for an even count: an actual epoch of the file.
            epoch_median: epoch_at(epochs.len().saturating_sub(1) / 2),
            epoch_max: epoch_at(epochs.len().saturating_sub(1)),
            inclination_deg: dist(&|e| e.inclination),
            mean_altitude_km: dist(&mean_altitude_km),
            eccentricity: dist(&|e| e.eccentricity),
            raan_deg: dist(&|e| e.right_ascension.rem_euclid(360.0)),
            raan_spread: RaanSpread {
                circular_mean_deg: circular_mean_deg(&raans),
                mean_resultant_length: mean_resultant_length(&raans),
                sector_counts_30deg: sectors,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_mean_wraps() {
        let m = circular_mean_deg(&[350.0, 10.0]).unwrap();
        assert!(m < 1e-9 || (m - 360.0).abs() < 1e-9);
        assert!(circular_mean_deg(&[0.0, 180.0]).is_none());
        assert!((mean_resultant_length(&[5.0, 5.0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quantiles_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&v, 0.5), 2.5);
        assert!((quantile_sorted(&v, 0.1) - 1.3).abs() < 1e-12);
        let d = Distribution::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((d.min, d.median, d.max, d.mean), (1.0, 2.0, 3.0, 2.0));
    }
}
