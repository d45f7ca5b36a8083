//! The learned leg guides: small networks that estimate, from the two orbits alone, how long
//! the leg from the chaser to a candidate takes (`leg-time`, for tours) or how much Δv it
//! costs (`leg-dv`, for campaigns), in about a microsecond instead of the tens of microseconds
//! to milliseconds of the exact leg (docs/guided-search.md).
//!
//! Search spends most of its time computing legs, and most of those legs lose. The guide
//! ranks every child of a search step by its estimated arrival, so that the exact leg is
//! computed only for the few that can win ([`crate::guided`]). Every plan is still flown and
//! scored on exact legs: a wrong estimate costs quality, never correctness.
//!
//! What it reads ([`PAIR_FEATURES_VERSION`] `pair-v1`, [`pair_features`]): 13 numbers from the
//! two states at the chaser's ready time, relative so that one guide serves any debris family:
//!
//! | # | feature |
//! |---|---|
//! | 0, 1 | sin, cos of the chaser's angle past the line of nodes of the two planes, in its plane |
//! | 2, 3 | sin, cos of the candidate's angle past the same line, in its plane |
//! | 4, 5 | sin, cos of the candidate's phase ahead of the chaser, in the chaser's plane |
//! | 6 | angle between the two planes, rad × 10 |
//! | 7 | chaser's semi-major axis above the Earth's radius / 1,000 km |
//! | 8 | candidate's semi-major axis − chaser's / 100 km (clamped to ±20) |
//! | 9, 10 | eccentricities × 10 (chaser, candidate; clamped to 10) |
//! | 11, 12 | sin, cos of (feature 2's angle − feature 0's) |
//!
//! The network is a tanh MLP with a linear output; the estimate is `scale × output` (`scale_s`
//! for a leg-time guide, `scale_km_s` for a leg-dv guide). A guide
//! file is JSON (format `kessler-leg-guide`) with every weight as a plain number
//! (`weight[input][output]`, NumPy: `h = np.tanh(x @ W + b)`), the transfer model it was
//! trained on (a guide is refused on a scenario of another model), and how it was trained.

use std::path::Path;

use glam::DVec3;
use kessler_orbits::StateVector;
use kessler_orbits::constants::{EARTH_RADIUS_KM, MU_EARTH_KM3_S2};
use kessler_planners::scenario::ModelSpec;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::policy::DenseLayer;

/// Numbers per (chaser, candidate) pair.
pub const PAIR_FEATURES: usize = 13;
/// The version of the pair feature layout, recorded in the guide files that read it.
pub const PAIR_FEATURES_VERSION: &str = "pair-v1";
/// The guide file's format name.
pub const GUIDE_FORMAT: &str = "kessler-leg-guide";
/// The guide file's format version.
pub const GUIDE_VERSION: u32 = 1;

/// The guide shipped with kessler: trained on the train split of the real Iridium 33 file,
/// `paper` model (docs/guided-search.md says how).
const SHIPPED_GUIDE: &str = include_str!("../policies/guide-leg-time-iridium33.json");

/// The pair features of a chaser and a candidate at the same instant (see the module docs);
/// every entry is finite.
pub fn pair_features(chaser: &StateVector, target: &StateVector) -> [f32; PAIR_FEATURES] {
    let (rc, vc) = (chaser.position_km, chaser.velocity_km_s);
    let (rt, vt) = (target.position_km, target.velocity_km_s);
    let (hc, ht) = (unit_normal(chaser), unit_normal(target));
    let plane = plane_angle_rad(chaser, target);
    // Coplanar orbits have no line of nodes: measure both from the chaser's position then.
    let node = hc.cross(ht);
    let node = if node.length() > 1e-9 {
        node.normalize()
    } else {
        rc.normalize_or_zero()
    };
    // Angles as (sin, cos) straight from their two components: no trigonometry needed.
    let unit = |y: f64, x: f64| {
        let norm = x.hypot(y);
        if norm > 0.0 {
            (y / norm, x / norm)
        } else {
            (0.0, 1.0)
        }
    };
    let (sin_ac, cos_ac) = unit(hc.cross(node).dot(rc), node.dot(rc));
    let (sin_at, cos_at) = unit(ht.cross(node).dot(rt), node.dot(rt));
    let r_hat = rc.normalize_or_zero();
    let (sin_phase, cos_phase) = unit(hc.cross(r_hat).dot(rt), r_hat.dot(rt));
    let (a_c, e_c) = semi_major_and_eccentricity(rc, vc);
    let (a_t, e_t) = semi_major_and_eccentricity(rt, vt);
    let row = [
        sin_ac,
        cos_ac,
        sin_at,
        cos_at,
        sin_phase,
        cos_phase,
        10.0 * plane,
        (a_c - EARTH_RADIUS_KM) / 1000.0,
        ((a_t - a_c) / 100.0).clamp(-20.0, 20.0),
        (10.0 * e_c).min(10.0),
        (10.0 * e_t).min(10.0),
        // sin and cos of (at − ac).
        sin_at * cos_ac - cos_at * sin_ac,
        cos_at * cos_ac + sin_at * sin_ac,
    ];
    // A degenerate state (a NaN from a zero vector) must not poison the network.
    row.map(|x| if x.is_finite() { x as f32 } else { 0.0 })
}

/// The unit normal of a state's orbit plane (zero for a degenerate state).
fn unit_normal(s: &StateVector) -> DVec3 {
    s.position_km.cross(s.velocity_km_s).normalize_or_zero()
}

/// The angle between the orbit planes of two states, rad.
pub fn plane_angle_rad(a: &StateVector, b: &StateVector) -> f64 {
    unit_normal(a).dot(unit_normal(b)).clamp(-1.0, 1.0).acos()
}

fn semi_major_and_eccentricity(r: DVec3, v: DVec3) -> (f64, f64) {
    let rn = r.length();
    let a = 1.0 / (2.0 / rn - v.length_squared() / MU_EARTH_KM3_S2);
    let e = (v.cross(r.cross(v)) / MU_EARTH_KM3_S2 - r / rn).length();
    (a.clamp(0.0, 1e6), e)
}

/// What a guide estimates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Estimate {
    /// The leg's duration (wait + flight), s.
    LegTime,
    /// The leg's Δv, km/s.
    LegDv,
}

impl Estimate {
    /// The name a guide file gives it.
    pub fn name(self) -> &'static str {
        match self {
            Self::LegTime => "leg-time",
            Self::LegDv => "leg-dv",
        }
    }

    /// The unit of its estimates.
    pub fn unit(self) -> &'static str {
        match self {
            Self::LegTime => "s",
            Self::LegDv => "km/s",
        }
    }

    /// The estimate named `name` (`leg-time`, `leg-dv`).
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "leg-time" => Ok(Self::LegTime),
            "leg-dv" => Ok(Self::LegDv),
            other => Err(format!(
                "it estimates {other:?}; this kessler knows \"leg-time\" and \"leg-dv\""
            )),
        }
    }
}

/// The guide named `name` (`default`: `shipped()`, else a guide file) for a search that needs
/// `want` estimates: the guide and the SHA-256 of its JSON as kessler writes it (for a
/// planner's fingerprint). A guide of the other kind is refused, naming how to train one.
pub fn load_guide(
    name: &str,
    shipped: fn() -> Result<(GuideFile, LegGuide), GuideFileError>,
    want: Estimate,
) -> Result<(std::sync::Arc<LegGuide>, String), String> {
    let (file, guide) = match name {
        "default" => shipped(),
        path => GuideFile::load(Path::new(path)),
    }
    .map_err(|e| e.to_string())?;
    let got = guide.estimates();
    if got != want {
        // What each kind ranks, which search needs it, and how to train one.
        let words = |e: Estimate| match e {
            Estimate::LegTime => (
                "tour legs",
                "a tour's search",
                "`kessler train-guide` without --estimates leg-dv",
            ),
            Estimate::LegDv => (
                "campaign legs",
                "a campaign's search",
                "`kessler train-guide --estimates leg-dv`",
            ),
        };
        let (ranks, _, _) = words(got);
        let (_, search, train) = words(want);
        return Err(format!(
            "{name}: a {} guide ranks {ranks}; {search} needs a {} guide ({train})",
            got.name(),
            want.name()
        ));
    }
    let digest = kessler_io::digest_hex(file.to_json().as_bytes());
    Ok((std::sync::Arc::new(guide), digest))
}

/// One dense layer, row-major `inputs × outputs`, for the estimate's hot path.
#[derive(Debug, Clone, PartialEq)]
struct Dense {
    weight: Vec<f32>,
    bias: Vec<f32>,
}

/// A trained leg estimator (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LegGuide {
    layers: Vec<Dense>,
    estimates: Estimate,
    scale: f64,
    model: ModelSpec,
    widest: usize,
}

impl LegGuide {
    /// A guide from plain layers (`weight[input][output]`), checked: the shapes must chain
    /// from [`PAIR_FEATURES`] inputs to one output, every number finite, `scale` (in the unit
    /// of what it estimates) > 0.
    pub fn new(
        layers: &[DenseLayer],
        estimates: Estimate,
        scale: f64,
        model: ModelSpec,
    ) -> Result<Self, String> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(format!("the scale must be a positive number, got {scale}"));
        }
        let mut width = PAIR_FEATURES;
        let mut out = Vec::with_capacity(layers.len());
        for (k, l) in layers.iter().enumerate() {
            let cols = l.bias.len();
            let weight = l.checked_flat(k, width)?;
            out.push(Dense {
                weight,
                bias: l.bias.clone(),
            });
            width = cols;
        }
        if out.is_empty() || width != 1 {
            return Err(format!("the layers end with {width} outputs; 1 expected"));
        }
        let widest = out.iter().map(|d| d.bias.len()).max().unwrap_or(1);
        Ok(Self {
            layers: out,
            estimates,
            scale,
            model,
            widest,
        })
    }

    /// What it estimates.
    pub fn estimates(&self) -> Estimate {
        self.estimates
    }

    /// The output unit, in the unit of what it estimates.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The transfer model the guide was trained on.
    pub fn model(&self) -> &ModelSpec {
        &self.model
    }

    /// The estimate from these features, in the unit of what it estimates: s for a leg time,
    /// km/s for a Δv (not clamped: the caller knows the model's window and budget).
    pub fn estimate(&self, x: &[f32; PAIR_FEATURES]) -> f64 {
        const STACK: usize = 64;
        if self.widest <= STACK {
            let (mut h, mut next) = ([0f32; STACK], [0f32; STACK]);
            h[..PAIR_FEATURES].copy_from_slice(x);
            self.forward(&mut h, &mut next, PAIR_FEATURES)
        } else {
            let (mut h, mut next) = (vec![0f32; self.widest], vec![0f32; self.widest]);
            h[..PAIR_FEATURES].copy_from_slice(x);
            self.forward(&mut h, &mut next, PAIR_FEATURES)
        }
    }

    /// The network on `h[..width]`, with `next` as scratch (both at least `widest` long).
    fn forward<'a>(&self, mut h: &'a mut [f32], mut next: &'a mut [f32], mut width: usize) -> f64 {
        let last = self.layers.len() - 1;
        for (k, layer) in self.layers.iter().enumerate() {
            let cols = layer.bias.len();
            let out = &mut next[..cols];
            out.copy_from_slice(&layer.bias);
            for (i, &hi) in h[..width].iter().enumerate() {
                let row = &layer.weight[i * cols..(i + 1) * cols];
                for (o, &w) in out.iter_mut().zip(row) {
                    *o += hi * w;
                }
            }
            if k < last {
                for o in out.iter_mut() {
                    *o = o.tanh();
                }
            }
            std::mem::swap(&mut h, &mut next);
            width = cols;
        }
        self.scale * f64::from(h[0])
    }
}

/// How a guide file says it was made.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GuideTraining {
    /// The command line, where known.
    pub command: String,
    /// SHA-256 of each training catalogue.
    pub catalog_sha256: Vec<String>,
    pub pairs: usize,
    pub epochs: usize,
    /// On the held-out pairs: mean and root-mean-square error of the estimate, in the unit of
    /// what it estimates (s, km/s).
    #[serde(alias = "validation_mae_s")]
    pub validation_mae: f64,
    #[serde(alias = "validation_rmse_s")]
    pub validation_rmse: f64,
    /// A leg-dv guide's labels were clamped to this, km/s (what is above it is "at least
    /// this"); none for a leg time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_dv_km_s: Option<f64>,
    /// Wall time of the whole run, s.
    pub wall_time_s: f64,
}

/// A guide file: the network, what it reads, the model it estimates and how it was trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuideFile {
    pub format: String,
    pub version: u32,
    /// What it estimates: `leg-time` or `leg-dv` ([`Estimate`]).
    pub estimates: String,
    /// [`PAIR_FEATURES_VERSION`].
    pub features: String,
    /// The transfer model it was trained on, as a scenario writes it.
    pub model: Value,
    pub hidden: Vec<usize>,
    /// The output unit of a leg-time guide, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_s: Option<f64>,
    /// The output unit of a leg-dv guide, km/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_km_s: Option<f64>,
    pub layers: Vec<DenseLayer>,
    pub training: GuideTraining,
}

/// Why a guide file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum GuideFileError {
    #[error("{path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: not a kessler leg guide: {message}")]
    Format { path: String, message: String },
}

impl GuideFile {
    /// The file of a trained `guide`.
    pub fn new(layers: Vec<DenseLayer>, hidden: Vec<usize>, guide: &LegGuide) -> Self {
        let time = guide.estimates == Estimate::LegTime;
        Self {
            format: GUIDE_FORMAT.into(),
            version: GUIDE_VERSION,
            estimates: guide.estimates.name().into(),
            features: PAIR_FEATURES_VERSION.into(),
            model: guide.model.to_json_value(),
            hidden,
            scale_s: time.then_some(guide.scale),
            scale_km_s: (!time).then_some(guide.scale),
            layers,
            training: GuideTraining::default(),
        }
    }

    pub fn to_json(&self) -> String {
        // Plain data: serialising it cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses and checks a guide file; `path` names it in errors.
    pub fn from_json(text: &str, path: &str) -> Result<(Self, LegGuide), GuideFileError> {
        let bad = |message: String| GuideFileError::Format {
            path: path.into(),
            message,
        };
        let value: Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not JSON ({e})")))?;
        if value.get("format").and_then(Value::as_str) != Some(GUIDE_FORMAT) {
            let hint = if value.get("arch").is_some() || value.get("policy").is_some() {
                ": it is a policy file (give it as `policy=`, not `guide=`)"
            } else {
                ""
            };
            return Err(bad(format!("its format is not {GUIDE_FORMAT:?}{hint}")));
        }
        let file: GuideFile = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
        if file.version != GUIDE_VERSION {
            return Err(bad(format!(
                "version {} (this kessler reads version {GUIDE_VERSION})",
                file.version
            )));
        }
        let estimates = Estimate::parse(&file.estimates).map_err(bad)?;
        if file.features != PAIR_FEATURES_VERSION {
            return Err(bad(format!(
                "features {:?}; this kessler computes {PAIR_FEATURES_VERSION:?}",
                file.features
            )));
        }
        let model =
            ModelSpec::from_json_value(&file.model).map_err(|e| bad(format!("model: {e}")))?;
        let scale = match (estimates, file.scale_s, file.scale_km_s) {
            (Estimate::LegTime, Some(s), None) | (Estimate::LegDv, None, Some(s)) => s,
            (Estimate::LegTime, ..) => return Err(bad("a leg-time guide has scale_s only".into())),
            (Estimate::LegDv, ..) => return Err(bad("a leg-dv guide has scale_km_s only".into())),
        };
        let guide = LegGuide::new(&file.layers, estimates, scale, model).map_err(bad)?;
        Ok((file, guide))
    }

    pub fn load(path: &Path) -> Result<(Self, LegGuide), GuideFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| GuideFileError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json(&text, &path.display().to_string())
    }
}

/// The shipped guide, parsed and checked.
pub fn shipped_guide() -> Result<(GuideFile, LegGuide), GuideFileError> {
    GuideFile::from_json(SHIPPED_GUIDE, "the shipped guide")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circular(radius_km: f64, inclination_rad: f64, raan_rad: f64, u_rad: f64) -> StateVector {
        let v = (MU_EARTH_KM3_S2 / radius_km).sqrt();
        let (su, cu) = u_rad.sin_cos();
        let (si, ci) = inclination_rad.sin_cos();
        let (so, co) = raan_rad.sin_cos();
        let p = DVec3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si);
        let q = DVec3::new(-co * su - so * cu * ci, -so * su + co * cu * ci, cu * si);
        StateVector::new(p * radius_km, q * v)
    }

    #[test]
    fn features_of_known_geometry() {
        let r = EARTH_RADIUS_KM + 780.0;
        let chaser = circular(r, 1.5, 0.0, 0.3);
        let target = circular(r + 50.0, 1.5, 0.2, 1.0);
        let f = pair_features(&chaser, &target);
        // Same inclination, RAAN 0.2 apart: the plane angle is 2 asin(sin i sin(ΔΩ/2)).
        let plane = 2.0 * (1.5f64.sin() * 0.1f64.sin()).asin();
        assert!((f64::from(f[6]) - 10.0 * plane).abs() < 1e-5, "{}", f[6]);
        assert!((f64::from(f[7]) - 0.78).abs() < 1e-4);
        assert!((f64::from(f[8]) - 0.5).abs() < 1e-4);
        assert!(f[9].abs() < 1e-5 && f[10].abs() < 1e-5);
        for pair in [[0, 1], [2, 3], [4, 5], [11, 12]] {
            let norm = f[pair[0]].hypot(f[pair[1]]);
            assert!((norm - 1.0).abs() < 1e-5, "{pair:?}");
        }
        // Coplanar: no line of nodes, still finite, zero plane angle.
        let coplanar = pair_features(&chaser, &circular(r, 1.5, 0.0, 2.0));
        assert!(coplanar.iter().all(|x| x.is_finite()));
        assert!(coplanar[6].abs() < 1e-3);
        // A degenerate state gives zeros, not NaN.
        let zero = StateVector::new(DVec3::ZERO, DVec3::ZERO);
        assert!(pair_features(&zero, &target).iter().all(|x| x.is_finite()));
    }

    #[test]
    fn the_estimate_is_the_network() {
        let layers = vec![
            DenseLayer {
                weight: (0..PAIR_FEATURES)
                    .map(|i| vec![0.1 * i as f32, -0.05])
                    .collect(),
                bias: vec![0.2, 0.1],
            },
            DenseLayer {
                weight: vec![vec![2.0], vec![-1.0]],
                bias: vec![0.5],
            },
        ];
        let guide =
            LegGuide::new(&layers, Estimate::LegTime, 3000.0, ModelSpec::default()).unwrap();
        let x = [1.0f32; PAIR_FEATURES];
        let h0 = (0.2f64 + (0..PAIR_FEATURES).map(|i| 0.1 * i as f64).sum::<f64>()).tanh();
        let h1 = (0.1f64 - 0.05 * PAIR_FEATURES as f64).tanh();
        let want = 3000.0 * (2.0 * h0 - h1 + 0.5);
        assert!(
            (guide.estimate(&x) - want).abs() < 1e-2,
            "{}",
            guide.estimate(&x)
        );
        let mut bad = layers.clone();
        bad[1].weight[0][0] = f32::NAN;
        assert!(LegGuide::new(&bad, Estimate::LegTime, 3000.0, ModelSpec::default()).is_err());
        assert!(
            LegGuide::new(
                &layers[..1],
                Estimate::LegTime,
                3000.0,
                ModelSpec::default()
            )
            .is_err()
        );
        assert!(LegGuide::new(&layers, Estimate::LegTime, 0.0, ModelSpec::default()).is_err());
    }

    #[test]
    fn guide_files_round_trip_and_bad_ones_are_refused() {
        let (file, guide) = shipped_guide().unwrap();
        assert_eq!(guide.model().name(), "paper");
        let (again, same) = GuideFile::from_json(&file.to_json(), "x").unwrap();
        assert_eq!(again, file);
        assert_eq!(same, guide);
        let policy = include_str!("../policies/ppo-pointer-iridium33.json");
        let e = GuideFile::from_json(policy, "p.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.json") && e.contains("policy file"), "{e}");
        let mut v: Value = serde_json::from_str(&file.to_json()).unwrap();
        v["features"] = "pair-v0".into();
        let e = GuideFile::from_json(&v.to_string(), "g.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pair-v0"), "{e}");
        assert!(GuideFile::from_json("{", "g.json").is_err());
    }
}
