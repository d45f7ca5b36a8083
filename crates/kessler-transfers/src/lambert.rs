//! Lambert arcs by Izzo's algorithm (2015, the solver SPEC §1 names and that pykep implements),
//! solved one branch at a time by this crate's `izzo` module; the `lambert_izzo` crate, which
//! solves every branch up to a count together, is its test oracle (`branch_tests`).
//!
//! What this layer adds, and why:
//! - **Sense of motion instead of short/long way.** SPEC §4 requires the arc to turn in the
//!   chaser's sense, (r1 × v1)·h_chaser > 0. The caller passes the desired angular-momentum
//!   direction and the wrapper picks [`TransferWay::Short`] or [`TransferWay::Long`] so that
//!   it holds; this is pykep's `cw` flag generalised from ±z to any direction.
//! - **Typed errors checked up front**, including a collinearity floor far above the crate's
//!   (1e-15): below [`COLLINEAR_SIN_ANGLE`] the transfer plane is set by round-off.
//! - **Finite output guaranteed**: every velocity is checked; a non-finite one is an error.
//! - **glam vectors** and a flat list of arcs labelled by revolution count and branch.
//!
//! Units: km, s, km/s, km³/s².

use glam::DVec3;

use crate::izzo::{BranchError, Geometry};
use lambert_izzo::{BoundedRevs, LambertError, TransferWay};

/// Below this sin(transfer angle) r1 and r2 are treated as collinear. Positions carry ~1e-16
/// relative round-off, so the plane normal r1 × r2 has a direction error of ~1e-16/sin θ; at
/// 1e-10 that is 1e-6 rad, and below it the plane (hence the Δv) would be noise.
pub const COLLINEAR_SIN_ANGLE: f64 = 1e-10;

/// Below this |cos| of the angle between r1 × r2 and the desired direction, the sense of the
/// arc cannot be decided from the data (the desired angular momentum lies in the plane of
/// the transfer, so both ways are equally "wrong").
pub const DIRECTION_MIN_COS: f64 = 1e-12;

/// The most complete revolutions that can be requested (the solver's cap).
pub const MAX_REVS: u32 = BoundedRevs::MAX;

/// Which Lambert solution an arc is, for a given revolution count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// The zero-revolution solution (exactly one exists for any geometry and time of flight).
    Single,
    /// Multi-revolution solution whose transfer orbit has the longer period (larger
    /// semi-major axis, higher energy) of the two for this revolution count.
    LongPeriod,
    /// Multi-revolution solution whose transfer orbit has the shorter period.
    ShortPeriod,
}

/// One Lambert arc from r1 to r2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LambertArc {
    /// Complete revolutions before arrival (0 for [`Branch::Single`]).
    pub revs: u32,
    pub branch: Branch,
    /// Velocity on the arc at r1 (departure), km/s.
    pub v1_km_s: DVec3,
    /// Velocity on the arc at r2 (arrival), km/s.
    pub v2_km_s: DVec3,
}

/// Which input position an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    R1,
    R2,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::R1 => "r1",
            Self::R2 => "r2",
        })
    }
}

/// Why no Lambert arc was returned.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LambertSolveError {
    /// An input is NaN or infinite (`what` names it: r1, r2, tof, mu, direction).
    #[error("non-finite input: {what}")]
    NonFiniteInput { what: &'static str },
    #[error("time of flight must be positive, got {tof_s} s")]
    NonPositiveTimeOfFlight { tof_s: f64 },
    #[error("gravitational parameter must be positive, got {mu_km3_s2} km^3/s^2")]
    NonPositiveMu { mu_km3_s2: f64 },
    /// A position so far out that the solver's arithmetic would overflow.
    #[error(
        "position {which} is out of range: |{which}| = {norm_km:e} km exceeds {MAX_POSITION_KM:e} km"
    )]
    PositionOutOfRange { which: Endpoint, norm_km: f64 },
    #[error("position {which} is at the centre of attraction")]
    ZeroPosition { which: Endpoint },
    /// r1 and r2 are (nearly) parallel or anti-parallel: the transfer plane is undefined.
    #[error(
        "r1 and r2 are collinear (sin of transfer angle {sin_angle:.3e} < {COLLINEAR_SIN_ANGLE:e}): transfer plane undefined"
    )]
    Collinear { sin_angle: f64 },
    /// The desired direction is zero or (nearly) in the transfer plane.
    #[error(
        "desired angular-momentum direction is zero or lies in the transfer plane (|cos| = {cos:.3e}): sense of motion undefined"
    )]
    DirectionUndetermined { cos: f64 },
    #[error("max_revs {requested} is larger than the solver's limit {max}")]
    MaxRevsTooLarge { requested: u32, max: u32 },
    /// The solver's iteration failed on the branch with `revs` revolutions.
    #[error("Lambert solver did not converge on the {revs}-revolution branch")]
    NoConvergence { revs: u32 },
    /// The `revs`-revolution branch could not be solved because the solver, which solves every
    /// count up to a budget together, failed on the lower `failed_revs` branch.
    #[error(
        "{revs}-revolution branch not solved: the solver failed on the {failed_revs}-revolution branch, which it must solve first"
    )]
    NotSolved { revs: u32, failed_revs: u32 },
    /// The solver returned a NaN or infinite velocity (never passed on to the caller).
    #[error("Lambert solver returned a non-finite velocity on the {revs}-revolution branch")]
    NonFiniteSolution { revs: u32 },
    /// The time of flight is shorter than the least one `revs` revolutions need.
    #[error("no {revs}-revolution arc: the time of flight is shorter than its minimum")]
    NotFeasible { revs: u32 },
    /// Any other solver error (the solver's error enum is non-exhaustive).
    #[error("Lambert solver error: {0}")]
    Solver(LambertError),
}

impl From<LambertError> for LambertSolveError {
    fn from(e: LambertError) -> Self {
        match e {
            LambertError::NoConvergence { n_revs, .. }
            | LambertError::SingularDenominator { n_revs } => Self::NoConvergence { revs: n_revs },
            other => Self::Solver(other),
        }
    }
}

/// Largest position norm accepted, km (100 AU: any heliocentric problem fits; beyond it the
/// solver's squares of positions lose all precision).
pub const MAX_POSITION_KM: f64 = 1.5e10;

/// Validates the inputs and decides the way; shared by both entry points.
fn prepare(
    r1_km: DVec3,
    r2_km: DVec3,
    tof_s: f64,
    mu_km3_s2: f64,
    direction: DVec3,
) -> Result<TransferWay, LambertSolveError> {
    for (what, ok) in [
        ("r1", r1_km.is_finite()),
        ("r2", r2_km.is_finite()),
        ("tof", tof_s.is_finite()),
        ("mu", mu_km3_s2.is_finite()),
        ("direction", direction.is_finite()),
    ] {
        if !ok {
            return Err(LambertSolveError::NonFiniteInput { what });
        }
    }
    if tof_s <= 0.0 {
        return Err(LambertSolveError::NonPositiveTimeOfFlight { tof_s });
    }
    if mu_km3_s2 <= 0.0 {
        return Err(LambertSolveError::NonPositiveMu { mu_km3_s2 });
    }
    let r1n = r1_km.length();
    let r2n = r2_km.length();
    for (which, norm_km) in [(Endpoint::R1, r1n), (Endpoint::R2, r2n)] {
        if norm_km.is_nan() || norm_km > MAX_POSITION_KM {
            return Err(LambertSolveError::PositionOutOfRange { which, norm_km });
        }
    }
    if r1n == 0.0 {
        return Err(LambertSolveError::ZeroPosition {
            which: Endpoint::R1,
        });
    }
    if r2n == 0.0 {
        return Err(LambertSolveError::ZeroPosition {
            which: Endpoint::R2,
        });
    }
    // Work with unit vectors so that the thresholds are scale-free and nothing overflows.
    let normal = (r1_km / r1n).cross(r2_km / r2n);
    let sin_angle = normal.length();
    if sin_angle.is_nan() || sin_angle < COLLINEAR_SIN_ANGLE {
        return Err(LambertSolveError::Collinear { sin_angle });
    }
    let dn = direction.length();
    let cos = if dn > 0.0 {
        normal.dot(direction / dn) / sin_angle
    } else {
        0.0
    };
    if cos.is_nan() || cos.abs() < DIRECTION_MIN_COS {
        return Err(LambertSolveError::DirectionUndetermined { cos });
    }
    // Short way: h = r1 × v1 is along r1 × r2; long way: against it.
    Ok(if cos > 0.0 {
        TransferWay::Short
    } else {
        TransferWay::Long
    })
}

/// Solves Lambert's problem from `r1_km` to `r2_km` in `tof_s`, for every solution with up to
/// `max_revs` complete revolutions, turning so that (r1 × v1)·`direction` > 0.
///
/// Returns the single-revolution arc first, then for each feasible revolution count in
/// ascending order its [`Branch::LongPeriod`] and [`Branch::ShortPeriod`] arcs. Counts whose
/// minimum time of flight exceeds `tof_s` are simply absent (not an error).
///
/// # Errors
/// [`LambertSolveError`] for invalid or degenerate input, `max_revs > MAX_REVS`, or a solver
/// failure on any branch (the whole call fails; use [`solve_lambert_single`] as a fallback if
/// only the single-revolution arc is needed).
pub fn solve_lambert(
    r1_km: DVec3,
    r2_km: DVec3,
    tof_s: f64,
    mu_km3_s2: f64,
    direction: DVec3,
    max_revs: u32,
) -> Result<Vec<LambertArc>, LambertSolveError> {
    if max_revs > MAX_REVS {
        return Err(LambertSolveError::MaxRevsTooLarge {
            requested: max_revs,
            max: MAX_REVS,
        });
    }
    let problem = LambertBranches::new(r1_km, r2_km, tof_s, mu_km3_s2, direction)?;
    let mut arcs = Vec::with_capacity(1 + 2 * max_revs as usize);
    arcs.push(problem.arc(0, Branch::Single, None)?.0);
    // T_min grows with the count: the first that does not fit ends the list.
    for revs in (1..=max_revs).take_while(|&m| problem.geometry.fits(tof_s, m)) {
        for branch in [Branch::LongPeriod, Branch::ShortPeriod] {
            arcs.push(problem.arc_of_fitting(revs, branch, None)?.0);
        }
    }
    Ok(arcs)
}

/// Every arc of [`solve_lambert`], with a solver failure kept to its own branch: the result
/// has the single-revolution arc (or its error) first, then for each revolution count up to
/// `max_revs` its two arcs, or one error for that count. The solver solves all counts up to
/// a budget together, so after a count fails the higher ones are tried on their own budget
/// and are reported as errors only if they fail too. Counts whose minimum time of flight
/// exceeds `tof_s` are absent.
///
/// # Errors
/// [`LambertSolveError`] for invalid or degenerate input or `max_revs > MAX_REVS` (nothing
/// to solve); a failure of one branch is an entry of the result instead.
pub fn solve_lambert_each(
    r1_km: DVec3,
    r2_km: DVec3,
    tof_s: f64,
    mu_km3_s2: f64,
    direction: DVec3,
    max_revs: u32,
) -> Result<Vec<Result<LambertArc, LambertSolveError>>, LambertSolveError> {
    match solve_lambert(r1_km, r2_km, tof_s, mu_km3_s2, direction, max_revs) {
        Ok(arcs) => return Ok(arcs.into_iter().map(Ok).collect()),
        Err(
            LambertSolveError::NoConvergence { .. } | LambertSolveError::NonFiniteSolution { .. },
        ) => {}
        Err(e) => return Err(e),
    }
    let mut out = vec![solve_lambert_single(
        r1_km, r2_km, tof_s, mu_km3_s2, direction,
    )];
    for m in 1..=max_revs {
        match solve_lambert(r1_km, r2_km, tof_s, mu_km3_s2, direction, m) {
            // Only this count's pair: the lower ones are already in `out`.
            Ok(arcs) => out.extend(arcs.into_iter().filter(|a| a.revs == m).map(Ok)),
            Err(
                LambertSolveError::NoConvergence { revs }
                | LambertSolveError::NonFiniteSolution { revs },
            ) if revs != m => {
                out.push(Err(LambertSolveError::NotSolved {
                    revs: m,
                    failed_revs: revs,
                }));
            }
            Err(e) => out.push(Err(e)),
        }
    }
    Ok(out)
}

/// The single-revolution arc only (the `paper` model's hot path: no allocation, no
/// multi-revolution work). Same conventions and errors as [`solve_lambert`]; solved by this
/// crate's own one-branch implementation of the same algorithm ([`LambertBranches`]).
///
/// # Errors
/// [`LambertSolveError`] for invalid or degenerate input or a solver failure.
pub fn solve_lambert_single(
    r1_km: DVec3,
    r2_km: DVec3,
    tof_s: f64,
    mu_km3_s2: f64,
    direction: DVec3,
) -> Result<LambertArc, LambertSolveError> {
    LambertBranches::new(r1_km, r2_km, tof_s, mu_km3_s2, direction)?
        .arc(0, Branch::Single, None)
        .map(|(arc, _)| arc)
}

/// One Lambert problem (positions, time of flight, sense of motion) whose branches are solved
/// one at a time: the searches over revolution counts and neighbouring times of flight use it
/// to solve only the branches that can still win, each started from a neighbour's solution.
#[derive(Debug, Clone, Copy)]
pub struct LambertBranches {
    geometry: Geometry,
    tof_s: f64,
}

/// A starting point for [`LambertBranches::arc`]: Lancaster's x of a neighbouring solution on
/// the same branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchStart(pub f64);

impl LambertBranches {
    /// Every arc of `revs` revolutions: the single arc for 0, else both branches (long
    /// period first); none when the count does not fit, and a failed branch left out.
    pub fn arcs_of(&self, revs: u32) -> Vec<LambertArc> {
        if revs == 0 {
            return self
                .arc(0, Branch::Single, None)
                .map(|(a, _)| a)
                .into_iter()
                .collect();
        }
        if !self.geometry.fits(self.tof_s, revs) {
            return Vec::new();
        }
        [Branch::LongPeriod, Branch::ShortPeriod]
            .into_iter()
            .filter_map(|b| self.arc_of_fitting(revs, b, None).ok())
            .map(|(a, _)| a)
            .collect()
    }

    /// Validates the input and fixes the way that turns in `direction` (as [`solve_lambert`]).
    ///
    /// # Errors
    /// [`LambertSolveError`] for invalid or degenerate input.
    pub fn new(
        r1_km: DVec3,
        r2_km: DVec3,
        tof_s: f64,
        mu_km3_s2: f64,
        direction: DVec3,
    ) -> Result<Self, LambertSolveError> {
        let way = prepare(r1_km, r2_km, tof_s, mu_km3_s2, direction)?;
        Ok(Self {
            geometry: Geometry::new(r1_km, r2_km, mu_km3_s2, way == TransferWay::Long),
            tof_s,
        })
    }

    /// The arc of `revs` complete revolutions on `branch` ([`Branch::Single`] for 0), and
    /// where it converged (a start for a neighbouring problem).
    ///
    /// # Errors
    /// [`LambertSolveError::NotFeasible`] when the time of flight is shorter than the count's
    /// minimum, [`LambertSolveError::NoConvergence`] or
    /// [`LambertSolveError::NonFiniteSolution`] when the iteration fails.
    pub fn arc(
        &self,
        revs: u32,
        branch: Branch,
        start: Option<BranchStart>,
    ) -> Result<(LambertArc, BranchStart), LambertSolveError> {
        if revs > 0 && !self.geometry.fits(self.tof_s, revs) {
            return Err(LambertSolveError::NotFeasible { revs });
        }
        self.arc_of_fitting(revs, branch, start)
    }

    /// [`Self::arc`] for a count known to fit.
    fn arc_of_fitting(
        &self,
        revs: u32,
        branch: Branch,
        start: Option<BranchStart>,
    ) -> Result<(LambertArc, BranchStart), LambertSolveError> {
        let branch = if revs == 0 { Branch::Single } else { branch };
        let solution = self
            .geometry
            .solve(
                self.tof_s,
                revs,
                branch == Branch::LongPeriod,
                start.map(|s| s.0),
            )
            .map_err(|BranchError::NoConvergence| LambertSolveError::NoConvergence { revs })?;
        let (v1, v2) = (solution.v1_km_s, solution.v2_km_s);
        if !(v1.is_finite() && v2.is_finite()) {
            return Err(LambertSolveError::NonFiniteSolution { revs });
        }
        let arc = LambertArc {
            revs,
            branch,
            v1_km_s: v1,
            v2_km_s: v2,
        };
        Ok((arc, BranchStart(solution.x)))
    }
}

/// Total Δv (km/s) of a two-impulse rendezvous along `arc` (SPEC §4): the departure burn from
/// the chaser's velocity onto the arc plus the arrival burn matching the target's velocity,
/// |v1 − v_chaser| + |v_target − v2|.
pub fn two_impulse_dv(v_chaser_dep_km_s: DVec3, arc: &LambertArc, v_target_arr_km_s: DVec3) -> f64 {
    (arc.v1_km_s - v_chaser_dep_km_s).length() + (v_target_arr_km_s - arc.v2_km_s).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    use kessler_orbits::constants::MU_EARTH_KM3_S2 as MU;

    #[test]
    fn quarter_orbit_circular_transfer() {
        // 90° between two points of a circular orbit in a quarter period: the arc is the
        // circular orbit itself.
        let r = 7000.0;
        let v = (MU / r).sqrt();
        let tof = std::f64::consts::FRAC_PI_2 * (r * r * r / MU).sqrt();
        let r1 = DVec3::new(r, 0.0, 0.0);
        let r2 = DVec3::new(0.0, r, 0.0);
        let arc = solve_lambert_single(r1, r2, tof, MU, DVec3::Z).unwrap();
        assert!(
            (arc.v1_km_s - DVec3::new(0.0, v, 0.0)).length() < 1e-9,
            "{arc:?}"
        );
        assert!((arc.v2_km_s - DVec3::new(-v, 0.0, 0.0)).length() < 1e-9);
        assert!(two_impulse_dv(DVec3::new(0.0, v, 0.0), &arc, DVec3::new(-v, 0.0, 0.0)) < 2e-9);
        // Asking for the opposite sense takes the long way (270° retrograde).
        let retro = solve_lambert_single(r1, r2, tof, MU, -DVec3::Z).unwrap();
        assert!(r1.cross(retro.v1_km_s).z < 0.0);
    }

    #[test]
    fn max_revs_beyond_cap_is_rejected() {
        let r1 = DVec3::new(7000.0, 0.0, 0.0);
        let r2 = DVec3::new(0.0, 7000.0, 0.0);
        assert_eq!(
            solve_lambert(r1, r2, 3000.0, MU, DVec3::Z, MAX_REVS + 1),
            Err(LambertSolveError::MaxRevsTooLarge {
                requested: MAX_REVS + 1,
                max: MAX_REVS
            })
        );
        assert!(solve_lambert(r1, r2, 3000.0, MU, DVec3::Z, MAX_REVS).is_ok());
    }

    #[test]
    fn two_impulse_dv_sums_both_burns() {
        let arc = LambertArc {
            revs: 0,
            branch: Branch::Single,
            v1_km_s: DVec3::new(1.0, 2.0, 3.0),
            v2_km_s: DVec3::new(-1.0, 0.0, 0.0),
        };
        let dv = two_impulse_dv(DVec3::new(1.0, 2.0, 0.0), &arc, DVec3::new(-1.0, 4.0, 0.0));
        assert!((dv - 7.0).abs() < 1e-15);
    }
}

#[cfg(test)]
mod branch_tests {
    use super::*;
    use kessler_orbits::constants::MU_EARTH_KM3_S2 as MU;
    use lambert_izzo::{LambertInput, LambertSolution, RevolutionBudget, lambert};

    /// A fixed pseudo-random sequence in [0, 1).
    fn uniform(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn to_arc(
        s: &LambertSolution,
        revs: u32,
        branch: Branch,
    ) -> Result<LambertArc, LambertSolveError> {
        let v1 = DVec3::from_array(s.v1);
        let v2 = DVec3::from_array(s.v2);
        if v1.is_finite() && v2.is_finite() {
            Ok(LambertArc {
                revs,
                branch,
                v1_km_s: v1,
                v2_km_s: v2,
            })
        } else {
            Err(LambertSolveError::NonFiniteSolution { revs })
        }
    }

    /// Validates the input, picks the way that turns in `direction`, and calls the solver.
    fn solve_raw(
        r1_km: DVec3,
        r2_km: DVec3,
        tof_s: f64,
        mu_km3_s2: f64,
        direction: DVec3,
        revolutions: RevolutionBudget,
    ) -> Result<lambert_izzo::LambertSolutions, LambertSolveError> {
        let way = prepare(r1_km, r2_km, tof_s, mu_km3_s2, direction)?;
        Ok(lambert(&LambertInput {
            r1: r1_km.to_array(),
            r2: r2_km.to_array(),
            tof: tof_s,
            mu: mu_km3_s2,
            way,
            revolutions,
        })?)
    }

    /// The `lambert_izzo` crate's arcs (the oracle), labelled as `solve_lambert` labels them.
    fn crate_solve_lambert(
        r1_km: DVec3,
        r2_km: DVec3,
        tof_s: f64,
        direction: DVec3,
        max_revs: u32,
    ) -> Result<Vec<LambertArc>, LambertSolveError> {
        let revolutions = if max_revs == 0 {
            RevolutionBudget::SingleOnly
        } else {
            RevolutionBudget::try_up_to(max_revs).unwrap()
        };
        let sols = solve_raw(r1_km, r2_km, tof_s, MU, direction, revolutions)?;
        let mut arcs = vec![to_arc(&sols.single, 0, Branch::Single)?];
        for pair in &sols.multi {
            let revs = pair.n_revs.get();
            let a = to_arc(&pair.long_period, revs, Branch::LongPeriod)?;
            let b = to_arc(&pair.short_period, revs, Branch::ShortPeriod)?;
            // The crate's `long_period` field is Izzo's left root (smaller x), which has the
            // *shorter* period: label by energy (larger |v1|).
            let (long, short) = if a.v1_km_s.length_squared() >= b.v1_km_s.length_squared() {
                (a, b)
            } else {
                (b, a)
            };
            arcs.push(LambertArc {
                branch: Branch::LongPeriod,
                ..long
            });
            arcs.push(LambertArc {
                branch: Branch::ShortPeriod,
                ..short
            });
        }
        Ok(arcs)
    }

    /// This crate's one-branch solver against `lambert_izzo` (the oracle) on every branch of
    /// 5,000 random LEO problems: single revolution and up to 8 revolutions, both ways.
    #[test]
    fn one_branch_solves_match_the_lambert_izzo_crate() {
        let mut seed = 0x1a2b_3c4d_u64;
        let (mut checked, mut worst) = (0, 0.0_f64);
        for _ in 0..5_000 {
            let point = |seed: &mut u64| {
                let r = 6_700.0 + 1_500.0 * uniform(seed);
                let (a, b) = (
                    std::f64::consts::TAU * uniform(seed),
                    uniform(seed) * 2.0 - 1.0,
                );
                r * DVec3::new(b.acos().sin() * a.cos(), b.acos().sin() * a.sin(), b)
            };
            let (r1, r2) = (point(&mut seed), point(&mut seed));
            let tof = 300.0 + 60_000.0 * uniform(&mut seed);
            let direction = if uniform(&mut seed) < 0.5 {
                DVec3::Z
            } else {
                -DVec3::Z
            };
            let Ok(arcs) = crate_solve_lambert(r1, r2, tof, direction, 8) else {
                continue;
            };
            let problem = LambertBranches::new(r1, r2, tof, MU, direction).unwrap();
            for want in &arcs {
                let (got, _) = problem.arc(want.revs, want.branch, None).unwrap();
                let err = (got.v1_km_s - want.v1_km_s)
                    .length()
                    .max((got.v2_km_s - want.v2_km_s).length());
                let scale = want.v1_km_s.length().max(1.0);
                worst = worst.max(err / scale);
                assert!(err < 1e-6 * scale, "{want:?} vs {got:?}");
                checked += 1;
            }
            // Counts the crate finds infeasible are infeasible here too.
            let top = arcs.iter().map(|a| a.revs).max().unwrap_or(0);
            if top < 8 {
                assert!(matches!(
                    problem.arc(top + 1, Branch::LongPeriod, None),
                    Err(LambertSolveError::NotFeasible { .. })
                ));
            }
        }
        assert!(checked > 20_000, "{checked}");
        eprintln!("{checked} arcs, worst relative velocity difference {worst:.2e}");
    }

    /// A start from a neighbouring solution converges to the same arc.
    #[test]
    fn a_neighbours_start_gives_the_same_arc() {
        let r1 = DVec3::new(7_000.0, 0.0, 0.0);
        let r2 = DVec3::new(-1_000.0, 6_900.0, 300.0);
        for (revs, branch) in [
            (0, Branch::Single),
            (3, Branch::LongPeriod),
            (3, Branch::ShortPeriod),
        ] {
            let a = LambertBranches::new(r1, r2, 25_000.0, MU, DVec3::Z).unwrap();
            let b = LambertBranches::new(r1, r2, 25_060.0, MU, DVec3::Z).unwrap();
            let (_, start) = a.arc(revs, branch, None).unwrap();
            let (cold, _) = b.arc(revs, branch, None).unwrap();
            let (warm, _) = b.arc(revs, branch, Some(start)).unwrap();
            assert!(
                (cold.v1_km_s - warm.v1_km_s).length() < 1e-9,
                "{revs} {branch:?}"
            );
        }
    }
}
