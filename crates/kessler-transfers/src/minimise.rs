//! One-dimensional minimisation on a bracket: golden-section search, the `paper` model's and the
//! `phasing` model's refinement. (Brent's method was tried for both in issue 22: it needs about
//! a third of the evaluations, but sharp notches of Δv(τ) next to the plane's flips led it to
//! a worse local minimum on 1 leg in 400; golden section keeps the seed's legs.)

/// The end of a golden-section search: the final bracket [a, b] and its two inner points with
/// their values.
pub(crate) struct GoldenBracket {
    pub a: f64,
    pub b: f64,
    pub x1: f64,
    pub f1: f64,
    pub x2: f64,
    pub f2: f64,
}

impl GoldenBracket {
    /// The better inner point: (argument, value).
    pub fn best(&self) -> (f64, f64) {
        if self.f1 <= self.f2 {
            (self.x1, self.f1)
        } else {
            (self.x2, self.f2)
        }
    }
}

/// Golden-section search for a minimum of `f` on [a, b], to a bracket narrower than `tol`.
pub(crate) fn golden_section(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    tol: f64,
) -> GoldenBracket {
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = b - inv_phi * (b - a);
    let mut x2 = a + inv_phi * (b - a);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    while b - a > tol {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - inv_phi * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + inv_phi * (b - a);
            f2 = f(x2);
        }
    }
    GoldenBracket {
        a,
        b,
        x1,
        f1,
        x2,
        f2,
    }
}

/// Nelder–Mead on `f` over `N` parameters from `start`, the first simplex `scale` apart on
/// each axis, for at most `evaluations` calls: (best point, its value). Infinite values (a leg
/// that cannot be flown) are simply worse than any finite one.
pub(crate) fn nelder_mead<const N: usize>(
    f: impl Fn(&[f64; N]) -> f64,
    start: [f64; N],
    scale: [f64; N],
    evaluations: usize,
) -> ([f64; N], f64) {
    let at = |p: [f64; N]| (p, f(&p));
    let mut simplex: Vec<([f64; N], f64)> = vec![at(start)];
    for k in 0..N {
        let mut p = start;
        p[k] += scale[k];
        simplex.push(at(p));
    }
    let mut used = N + 1;
    let combine = |a: &[f64; N], b: &[f64; N], t: f64| -> [f64; N] {
        std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
    };
    while used + 2 <= evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst = simplex[N];
        let centroid: [f64; N] =
            std::array::from_fn(|k| simplex[..N].iter().map(|v| v.0[k]).sum::<f64>() / N as f64);
        let reflected = at(combine(&centroid, &worst.0, -1.0));
        used += 1;
        if reflected.1 < simplex[0].1 {
            let expanded = at(combine(&centroid, &worst.0, -2.0));
            used += 1;
            simplex[N] = if expanded.1 < reflected.1 {
                expanded
            } else {
                reflected
            };
        } else if reflected.1 < simplex[N - 1].1 {
            simplex[N] = reflected;
        } else {
            let contracted = at(combine(&centroid, &worst.0, 0.5));
            used += 1;
            if contracted.1 < worst.1 {
                simplex[N] = contracted;
            } else {
                let best = simplex[0].0;
                for v in simplex.iter_mut().skip(1) {
                    *v = at(combine(&best, &v.0, 0.5));
                    used += 1;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0]
}
