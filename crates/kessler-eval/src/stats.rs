//! The statistics of an evaluation: the seed's Table I / II columns, a one-way ANOVA across
//! planners, and paired comparisons (each scenario is flown by every planner, so differences
//! are paired).

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// Count, sum, average and variance of a sample (variance with n − 1, i.e. the sample variance).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Moments {
    pub count: usize,
    pub sum: f64,
    pub mean: f64,
    pub variance: f64,
}

impl Moments {
    pub fn of(x: &[f64]) -> Self {
        let n = x.len();
        let sum: f64 = x.iter().sum();
        let mean = if n > 0 { sum / n as f64 } else { f64::NAN };
        let variance = if n > 1 {
            x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        Self {
            count: n,
            sum,
            mean,
            variance,
        }
    }
}

/// One-way analysis of variance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Anova {
    pub f: f64,
    pub p: f64,
    pub df_between: usize,
    pub df_within: usize,
}

/// One-way ANOVA of several groups; `None` when it is undefined (fewer than two groups, no
/// residual degrees of freedom, or zero variance within groups).
pub fn one_way_anova(groups: &[&[f64]]) -> Option<Anova> {
    let k = groups.len();
    let n: usize = groups.iter().map(|g| g.len()).sum();
    if k < 2 || n <= k || groups.iter().any(|g| g.is_empty()) {
        return None;
    }
    let grand = groups.iter().flat_map(|g| g.iter()).sum::<f64>() / n as f64;
    let mut ss_between = 0.0;
    let mut ss_within = 0.0;
    for g in groups {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        ss_between += g.len() as f64 * (m - grand).powi(2);
        ss_within += g.iter().map(|v| (v - m).powi(2)).sum::<f64>();
    }
    let (d1, d2) = (k - 1, n - k);
    if ss_within <= 0.0 {
        return None;
    }
    let f = (ss_between / d1 as f64) / (ss_within / d2 as f64);
    let dist = FisherSnedecor::new(d1 as f64, d2 as f64).ok()?;
    Some(Anova {
        f,
        p: dist.sf(f),
        df_between: d1,
        df_within: d2,
    })
}

/// Paired comparison of planner A against planner B over the same scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// 100 · (mean B − mean A) / mean B: how much shorter A's tours are on average.
    pub mean_reduction_pct: f64,
    /// Mean of the per-scenario differences B − A, s, with its 95 % confidence interval.
    pub mean_diff: f64,
    pub ci95_low: f64,
    pub ci95_high: f64,
    /// Paired t statistic and its two-sided p-value (NaN when all differences are equal).
    pub t: f64,
    pub p: f64,
    /// Scenarios where A is strictly better / worse than B.
    pub wins: usize,
    pub losses: usize,
}

/// Paired t comparison; `None` with fewer than two pairs or unequal lengths.
pub fn paired(a: &[f64], b: &[f64]) -> Option<Paired> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let n = a.len() as f64;
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let m = Moments::of(&d);
    let se = (m.variance / n).sqrt();
    let dist = StudentsT::new(0.0, 1.0, n - 1.0).ok()?;
    let q = dist.inverse_cdf(0.975);
    let (t, p) = if se > 0.0 {
        let t = m.mean / se;
        (t, 2.0 * dist.sf(t.abs()))
    } else {
        (f64::NAN, f64::NAN)
    };
    let mean_b = b.iter().sum::<f64>() / n;
    let mean_a = a.iter().sum::<f64>() / n;
    Some(Paired {
        mean_reduction_pct: 100.0 * (mean_b - mean_a) / mean_b,
        mean_diff: m.mean,
        ci95_low: m.mean - q * se,
        ci95_high: m.mean + q * se,
        t,
        p,
        wins: d.iter().filter(|x| **x > 0.0).count(),
        losses: d.iter().filter(|x| **x < 0.0).count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_use_the_sample_variance() {
        let m = Moments::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((m.count, m.sum, m.mean), (4, 10.0, 2.5));
        assert!((m.variance - 5.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn anova_matches_hand_computation() {
        // Means 2, 3, 6; SSB = 26 (df 2), SSW = 6 (df 6): F = 13, and for df1 = 2 the tail is
        // (1 + 2F/6)^(-3).
        let a = one_way_anova(&[&[1.0, 2.0, 3.0], &[2.0, 3.0, 4.0], &[5.0, 6.0, 7.0]]).unwrap();
        assert!((a.f - 13.0).abs() < 1e-12);
        assert!((a.p - (1.0f64 + 26.0 / 6.0).powi(-3)).abs() < 1e-9);
        assert_eq!((a.df_between, a.df_within), (2, 6));
        assert!(one_way_anova(&[&[1.0, 2.0]]).is_none());
    }

    #[test]
    fn paired_t_matches_hand_computation() {
        // Differences 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), t = 2.5 / (sd / 2) = 3.873 (df 3),
        // between t(0.975; 3) = 3.182 and t(0.99; 3) = 4.541.
        let p = paired(&[10.0, 10.0, 10.0, 10.0], &[11.0, 12.0, 13.0, 14.0]).unwrap();
        assert!((p.t - 2.5 / ((5.0f64 / 3.0).sqrt() / 2.0)).abs() < 1e-12);
        assert!(p.p > 0.02 && p.p < 0.05, "{}", p.p);
        assert!((p.mean_reduction_pct - 100.0 * 2.5 / 12.5).abs() < 1e-12);
        assert!(p.ci95_low > 0.0 && p.ci95_high > p.ci95_low);
        let half = 3.182_446 * (5.0f64 / 3.0).sqrt() / 2.0;
        assert!((p.ci95_high - p.ci95_low - 2.0 * half).abs() < 1e-4);
        assert_eq!((p.wins, p.losses), (4, 0));
    }
}
