//! The actor-critic policy of SPEC §6: two separate MLPs (64-64, tanh) over the observation,
//! one giving a logit per object (the actor), one giving the state value (the critic).
//!
//! The model is plain burn modules with no reference to the trainer, so another architecture
//! only has to provide [`ActorCritic::logits`] and [`ActorCritic::values`]. Masking and
//! sampling are free functions: an invalid action gets a logit of −1e8 (what sb3-contrib's
//! `MaskableCategorical` does), so its probability is exactly 0 in f32.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::log_softmax;
use burn::tensor::{Bool, Device, Tensor, TensorData};
use kessler_planners::rng::unit;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Logit given to masked actions (sb3-contrib's value).
pub const MASKED_LOGIT: f32 = -1e8;

/// Shape of the policy: observation length, action count and hidden layer widths.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PolicyConfig {
    pub obs_dim: usize,
    pub n_actions: usize,
    /// Hidden widths of each of the two networks (SPEC: 64, 64).
    pub hidden: Vec<usize>,
}

impl PolicyConfig {
    /// The SPEC's networks for `n` objects.
    pub fn for_objects(n: usize) -> Self {
        Self {
            obs_dim: crate::env::obs_dim(n),
            n_actions: n,
            hidden: vec![64, 64],
        }
    }

    /// A new policy, orthogonally initialised from `seed` as SB3 does: gain √2 on hidden
    /// layers, 0.01 on the actor's output, 1 on the critic's output, zero biases.
    pub fn init(&self, seed: u64, device: &Device) -> ActorCritic {
        let mut rng = kessler_planners::rng::rng(seed, 0x5EED_0001);
        ActorCritic {
            actor: Mlp::orthogonal(
                self.obs_dim,
                &self.hidden,
                self.n_actions,
                0.01,
                &mut rng,
                device,
            ),
            critic: Mlp::orthogonal(self.obs_dim, &self.hidden, 1, 1.0, &mut rng, device),
        }
    }
}

/// A tanh multi-layer perceptron with a linear output layer.
#[derive(Module, Debug)]
pub struct Mlp {
    pub layers: Vec<Linear>,
}

impl Mlp {
    fn orthogonal(
        input: usize,
        hidden: &[usize],
        output: usize,
        output_gain: f64,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Self {
        let mut widths = vec![input];
        widths.extend_from_slice(hidden);
        widths.push(output);
        let last = widths.len() - 2;
        let layers = widths
            .windows(2)
            .enumerate()
            .map(|(k, w)| {
                let gain = if k == last {
                    output_gain
                } else {
                    std::f64::consts::SQRT_2
                };
                let weight = orthogonal_matrix(w[0], w[1], gain, rng);
                Linear {
                    weight: Param::from_tensor(Tensor::from_data(
                        TensorData::new(weight, [w[0], w[1]]),
                        device,
                    )),
                    bias: Some(Param::from_tensor(Tensor::zeros([w[1]], device))),
                }
            })
            .collect();
        Self { layers }
    }

    /// The layers as plain numbers (for the policy file).
    pub fn to_dense(&self) -> Vec<DenseLayer> {
        self.layers
            .iter()
            .map(|l| {
                let [rows, cols] = l.weight.val().dims();
                let w = to_f32_vec(l.weight.val());
                DenseLayer {
                    weight: w.chunks(cols.max(1)).map(<[f32]>::to_vec).collect(),
                    bias: l
                        .bias
                        .as_ref()
                        .map(|b| to_f32_vec(b.val()))
                        .unwrap_or_else(|| vec![0.0; cols]),
                }
                .with_rows(rows)
            })
            .collect()
    }

    /// Layers from plain numbers; checks that the shapes chain from `input` to `output`.
    pub fn from_dense(
        layers: &[DenseLayer],
        input: usize,
        output: usize,
        device: &Device,
    ) -> Result<Self, String> {
        let mut width = input;
        let mut out = Vec::with_capacity(layers.len());
        for (k, l) in layers.iter().enumerate() {
            let cols = l.bias.len();
            if l.weight.len() != width || l.weight.iter().any(|r| r.len() != cols) {
                return Err(format!(
                    "layer {k}: weight must be {width} rows of {cols} values (the bias length)"
                ));
            }
            let flat: Vec<f32> = l.weight.concat();
            if flat.iter().chain(&l.bias).any(|x| !x.is_finite()) {
                return Err(format!("layer {k}: non-finite weight"));
            }
            out.push(Linear {
                weight: Param::from_tensor(Tensor::from_data(
                    TensorData::new(flat, [width, cols]),
                    device,
                )),
                bias: Some(Param::from_tensor(Tensor::from_data(
                    TensorData::new(l.bias.clone(), [cols]),
                    device,
                ))),
            });
            width = cols;
        }
        if out.is_empty() || width != output {
            return Err(format!(
                "the layers end with {width} outputs; {output} expected"
            ));
        }
        Ok(Self { layers: out })
    }

    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (k, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if k < last {
                x = x.tanh();
            }
        }
        x
    }
}

/// One dense layer as numbers: `weight[input][output]`, `bias[output]` (y = x·W + b).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DenseLayer {
    pub weight: Vec<Vec<f32>>,
    pub bias: Vec<f32>,
}

impl DenseLayer {
    fn with_rows(mut self, rows: usize) -> Self {
        self.weight.resize(rows, vec![0.0; self.bias.len()]);
        self
    }
}

/// The separate actor and critic networks.
#[derive(Module, Debug)]
pub struct ActorCritic {
    pub actor: Mlp,
    pub critic: Mlp,
}

impl ActorCritic {
    /// Unmasked logits, `[batch, n_actions]`.
    pub fn logits(&self, obs: Tensor<2>) -> Tensor<2> {
        self.actor.forward(obs)
    }

    /// State values, `[batch]`.
    pub fn values(&self, obs: Tensor<2>) -> Tensor<1> {
        self.critic.forward(obs).squeeze_dim(1)
    }
}

/// A `rows × cols` matrix (row-major) with orthonormal rows or columns (whichever are fewer)
/// times `gain`: Gram–Schmidt on a Gaussian matrix, which is QR with a positive diagonal of R,
/// as `torch.nn.init.orthogonal_` does.
pub fn orthogonal_matrix(rows: usize, cols: usize, gain: f64, rng: &mut ChaCha8Rng) -> Vec<f32> {
    // Orthonormalise the `k` shorter vectors of length `m`.
    let (k, m) = if rows <= cols {
        (rows, cols)
    } else {
        (cols, rows)
    };
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(k);
    while q.len() < k {
        let mut v: Vec<f64> = (0..m).map(|_| standard_normal(rng)).collect();
        // Twice for numerical orthogonality ("twice is enough").
        for _ in 0..2 {
            for u in &q {
                let d: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(x, a)| *x -= d * a);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-6 {
            q.push(v.into_iter().map(|x| x / norm).collect());
        }
    }
    let mut out = vec![0f32; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let x = if rows <= cols { q[r][c] } else { q[c][r] };
            out[r * cols + c] = (gain * x) as f32;
        }
    }
    out
}

/// Box–Muller from the value-stable ChaCha stream.
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - unit(rng);
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `true` where an action is *invalid*, as a `[batch, n]` tensor (burn's `mask_fill` fills
/// where the mask is true).
pub fn invalid_tensor(masks: &[bool], n: usize, device: &Device) -> Tensor<2, Bool> {
    let invalid: Vec<bool> = masks.iter().map(|&ok| !ok).collect();
    Tensor::from_data(TensorData::new(invalid, [masks.len() / n, n]), device)
}

/// Masked log-probabilities, `[batch, n]`: invalid actions at ≈ −1e8.
pub fn masked_log_probs(logits: Tensor<2>, invalid: Tensor<2, Bool>) -> Tensor<2> {
    log_softmax(logits.mask_fill(invalid, MASKED_LOGIT), 1)
}

/// Probabilities over valid actions from one row of logits (f64, exact zeros where masked).
/// `None` when no action is valid.
pub fn masked_probabilities(logits: &[f32], valid: &[bool]) -> Option<Vec<f64>> {
    let max = logits
        .iter()
        .zip(valid)
        .filter(|(_, v)| **v)
        .map(|(&l, _)| f64::from(l))
        .fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return None;
    }
    let mut p: Vec<f64> = logits
        .iter()
        .zip(valid)
        .map(|(&l, &v)| if v { (f64::from(l) - max).exp() } else { 0.0 })
        .collect();
    let sum: f64 = p.iter().sum();
    p.iter_mut().for_each(|x| *x /= sum);
    Some(p)
}

/// Draws an action from the masked distribution; never a masked one. `None` when none is valid.
pub fn sample_masked(logits: &[f32], valid: &[bool], rng: &mut ChaCha8Rng) -> Option<usize> {
    let p = masked_probabilities(logits, valid)?;
    let u = unit(rng);
    let mut acc = 0.0;
    let mut last_valid = None;
    for (j, &pj) in p.iter().enumerate() {
        if valid[j] {
            last_valid = Some(j);
            acc += pj;
            if u < acc {
                return Some(j);
            }
        }
    }
    // Rounding left `acc` just below 1 and `u` above it.
    last_valid
}

/// The most probable valid action (ties to the lower index). `None` when none is valid.
pub fn argmax_masked(logits: &[f32], valid: &[bool]) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (j, (&l, &v)) in logits.iter().zip(valid).enumerate() {
        if v && best.is_none_or(|(_, b)| l > b) {
            best = Some((j, l));
        }
    }
    best.map(|(j, _)| j)
}

/// Row-major f32 values of a tensor.
pub fn to_f32_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .unwrap_or_default()
}
