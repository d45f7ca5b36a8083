//! Policies: the [`Policy`] trait every architecture implements (what PPO's loss, the trainer,
//! the policy file and the `ppo` planner use), the [`Architecture`] trait the trainer builds
//! a fresh one from, and the first architecture, `seed-mlp` ([`ActorCritic`]): SPEC §6's two
//! separate MLPs (64-64, tanh) over the observation, one giving a logit per object (the actor),
//! one giving the state value (the critic).
//!
//! Masking and sampling are free functions, the same for every architecture: an invalid
//! action gets a logit of −1e8 (what sb3-contrib's `MaskableCategorical` does), so its
//! probability is exactly 0 in f32.
//!
//! Architectures are found by name in the policy file ([`crate::policy_file::architectures`],
//! [`crate::policy_file::load_policy`]); adding one is an implementation of [`Policy`] (and of
//! [`Architecture`] for its shape, to train it) and an entry in `ARCHITECTURES` there.

use std::fmt;

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::log_softmax;
use burn::tensor::{Bool, Device, Tensor, TensorData};
use kessler_planners::rng::unit;
use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::features::{Observation, obs_dim};

/// The architecture-specific fields of a policy file (its shapes and weights), as
/// [`Policy::save`] writes them and [`Policy::load`] reads them.
pub type Network = serde_json::Map<String, serde_json::Value>;

/// How many objects (the action count) a policy can plan for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objects {
    /// Scenarios of exactly this many objects (its layers are sized for them).
    Exactly(usize),
    /// Any number of objects.
    Any,
}

impl Objects {
    pub fn admits(self, n: usize) -> bool {
        match self {
            Self::Exactly(k) => k == n,
            Self::Any => true,
        }
    }
}

impl fmt::Display for Objects {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Exactly(n) => write!(f, "{n}"),
            Self::Any => f.write_str("any number of"),
        }
    }
}

/// What a policy acts on: a batch of observation rows and their action masks.
#[derive(Debug, Clone)]
pub struct PolicyInput {
    /// `[batch, obs_dim]`, the environment's observations.
    pub obs: Tensor<2>,
    /// `[batch, n_actions]`, `true` where an action is *invalid* (visited or infeasible).
    pub invalid: Tensor<2, Bool>,
}

impl PolicyInput {
    /// `batch` rows: `obs` row-major (`batch × obs_dim` values) and `valid`, the action masks
    /// (`true` = valid, `batch × n_actions` values).
    pub fn new(obs: Vec<f32>, valid: &[bool], batch: usize, device: &Device) -> Self {
        let batch = batch.max(1);
        let d = obs.len() / batch;
        Self {
            obs: Tensor::from_data(TensorData::new(obs, [batch, d]), device),
            invalid: invalid_tensor(valid, valid.len() / batch, device),
        }
    }
}

/// A policy network: batched logits and values from observations with their masks, and its
/// weights as plain numbers for the policy file.
///
/// The trait is object-safe (the planner holds a `Box<dyn Policy>` of whatever architecture
/// its file names); training also needs the network to be a burn [`Module`] (see
/// [`Architecture`]). Nothing here fixes the observation length or the action count: each
/// policy declares them ([`Policy::objects`], [`Policy::obs_dim`]).
pub trait Policy: Send + Sync + fmt::Debug {
    /// The architecture's name, recorded in the policy file (`"seed-mlp"`).
    fn arch(&self) -> &'static str;
    /// The same, without a network at hand.
    fn arch_name() -> &'static str
    where
        Self: Sized;
    /// The scenario sizes it can plan for.
    fn objects(&self) -> Objects;
    /// The observation layout it reads.
    fn observation(&self) -> Observation;
    /// The length of the observation rows it reads for `n_objects` action slots.
    fn obs_dim(&self, n_objects: usize) -> usize {
        self.observation().dim(n_objects)
    }
    /// Unmasked logits, `[batch, n_actions]` (the caller masks them: [`masked_log_probs`]).
    fn logits(&self, input: &PolicyInput) -> Tensor<2>;
    /// State values, `[batch]`.
    fn values(&self, input: &PolicyInput) -> Tensor<1>;
    /// Its fields of the policy file: shapes and every weight as plain numbers.
    fn save(&self) -> Network;
    /// Rebuilds the policy on `device` from the fields [`Policy::save`] wrote, checking them.
    fn load(network: &Network, device: &Device) -> Result<Self, String>
    where
        Self: Sized;
}

/// The shape of a policy before it has weights: what a training run is configured with (and
/// records in its checkpoint and `run.json`), and how to initialise such a network.
pub trait Architecture:
    Clone + fmt::Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// The network it builds.
    type Policy: Policy + Module + 'static;
    /// The architecture's name (what [`Policy::arch`] of its networks returns).
    const NAME: &'static str;
    /// Rejects shapes that cannot be built.
    fn validate(&self) -> Result<(), String>;
    /// The scenario sizes its networks plan for.
    fn objects(&self) -> Objects;
    /// The observation layout its networks read.
    fn observation(&self) -> Observation;
    /// A fresh network, initialised from `seed`.
    fn init_policy(&self, seed: u64, device: &Device) -> Self::Policy;
}

/// The name of the seed's architecture ([`ActorCritic`]).
pub const SEED_MLP: &str = "seed-mlp";

/// Logit given to masked actions (sb3-contrib's value).
pub const MASKED_LOGIT: f32 = -1e8;

/// The shape of a `seed-mlp` policy ([`ActorCritic`]): observation length, action count and
/// hidden layer widths.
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
            obs_dim: obs_dim(n),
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

impl Architecture for PolicyConfig {
    type Policy = ActorCritic;
    const NAME: &'static str = SEED_MLP;

    fn validate(&self) -> Result<(), String> {
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err("hidden layers must be given and non-zero".into());
        }
        if self.n_actions == 0 {
            return Err("the policy needs at least one action".into());
        }
        let expected = obs_dim(self.n_actions);
        if self.obs_dim != expected {
            return Err(format!(
                "obs_dim {} does not match {} objects (expected {expected})",
                self.obs_dim, self.n_actions
            ));
        }
        Ok(())
    }

    fn objects(&self) -> Objects {
        Objects::Exactly(self.n_actions)
    }

    fn observation(&self) -> Observation {
        Observation::Elements
    }

    fn init_policy(&self, seed: u64, device: &Device) -> ActorCritic {
        PolicyConfig::init(self, seed, device)
    }
}

/// A tanh multi-layer perceptron with a linear output layer.
#[derive(Module, Debug)]
pub struct Mlp {
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// Orthogonal weights (gain √2 on hidden layers, `output_gain` on the last; 0 gives a
    /// zero output layer), zero biases.
    pub(crate) fn orthogonal(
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
            let flat = l.checked_flat(k, width)?;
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

    /// The widths of the hidden layers (every layer's output but the last).
    pub fn hidden_widths(&self) -> Vec<usize> {
        let hidden = self.layers.len().saturating_sub(1);
        self.layers[..hidden]
            .iter()
            .map(|l| l.weight.val().dims()[1])
            .collect()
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
    /// The weights row-major, checked to be layer `k` of a network: `inputs` rows of the
    /// bias's length, every number finite.
    pub fn checked_flat(&self, k: usize, inputs: usize) -> Result<Vec<f32>, String> {
        let cols = self.bias.len();
        if self.weight.len() != inputs || self.weight.iter().any(|r| r.len() != cols) {
            return Err(format!(
                "layer {k}: weight must be {inputs} rows of {cols} values (the bias length)"
            ));
        }
        let flat: Vec<f32> = self.weight.concat();
        if flat.iter().chain(&self.bias).any(|x| !x.is_finite()) {
            return Err(format!("layer {k}: non-finite weight"));
        }
        Ok(flat)
    }

    fn with_rows(mut self, rows: usize) -> Self {
        self.weight.resize(rows, vec![0.0; self.bias.len()]);
        self
    }
}

/// The `seed-mlp` policy file fields: the shapes, and every weight as plain numbers
/// (`weight[input][output]`, y = x·W + b, tanh between layers: NumPy reads it as
/// `np.tanh(x @ W + b)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedMlpWeights {
    pub policy: PolicyConfig,
    pub actor: Vec<DenseLayer>,
    pub critic: Vec<DenseLayer>,
}

impl SeedMlpWeights {
    /// The networks on `device`, checked: shapes that chain, finite weights.
    pub fn build(&self, device: &Device) -> Result<ActorCritic, String> {
        let p = &self.policy;
        p.validate()?;
        let model = ActorCritic {
            actor: Mlp::from_dense(&self.actor, p.obs_dim, p.n_actions, device)
                .map_err(|e| format!("actor: {e}"))?,
            critic: Mlp::from_dense(&self.critic, p.obs_dim, 1, device)
                .map_err(|e| format!("critic: {e}"))?,
        };
        if model.config() != *p || model.critic.hidden_widths() != p.hidden {
            return Err(format!(
                "the layers do not have the hidden widths {:?} of `policy`",
                p.hidden
            ));
        }
        Ok(model)
    }

    /// As policy-file fields. Through JSON text, so that each weight is held as the shortest
    /// decimal of its f32 (and written so again), not as the longer one of its f64 widening.
    pub fn to_network(&self) -> Network {
        to_network(self)
    }

    /// From policy-file fields.
    pub fn from_network(network: &Network) -> Result<Self, String> {
        from_network(network)
    }
}

/// An architecture's policy-file fields from its weights struct. Through JSON text, so that
/// each weight is held as the shortest decimal of its f32 (and written so again), not as the
/// longer one of its f64 widening.
pub fn to_network<T: Serialize>(fields: &T) -> Network {
    serde_json::to_string(fields)
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok())
        // A struct of numbers, strings and lists always serialises to an object.
        .unwrap_or_default()
}

/// An architecture's weights struct from its policy-file fields.
pub fn from_network<T: DeserializeOwned>(network: &Network) -> Result<T, String> {
    T::deserialize(serde_json::Value::Object(network.clone())).map_err(|e| e.to_string())
}

/// The `seed-mlp` architecture: separate actor and critic networks.
#[derive(Module, Debug)]
pub struct ActorCritic {
    pub actor: Mlp,
    pub critic: Mlp,
}

impl ActorCritic {
    /// Its shape, read off the layers.
    pub fn config(&self) -> PolicyConfig {
        let dims: Vec<[usize; 2]> = self
            .actor
            .layers
            .iter()
            .map(|l| l.weight.val().dims())
            .collect();
        PolicyConfig {
            obs_dim: dims.first().map_or(0, |d| d[0]),
            n_actions: dims.last().map_or(0, |d| d[1]),
            hidden: dims[..dims.len().saturating_sub(1)]
                .iter()
                .map(|d| d[1])
                .collect(),
        }
    }

    /// Its weights as plain numbers.
    pub fn weights(&self) -> SeedMlpWeights {
        SeedMlpWeights {
            policy: self.config(),
            actor: self.actor.to_dense(),
            critic: self.critic.to_dense(),
        }
    }
}

impl Policy for ActorCritic {
    fn arch(&self) -> &'static str {
        SEED_MLP
    }

    fn arch_name() -> &'static str {
        SEED_MLP
    }

    fn objects(&self) -> Objects {
        Objects::Exactly(self.config().n_actions)
    }

    fn observation(&self) -> Observation {
        Observation::Elements
    }

    /// The actor MLP over the observation (the mask is not an input of the seed's network).
    fn logits(&self, input: &PolicyInput) -> Tensor<2> {
        self.actor.forward(input.obs.clone())
    }

    fn values(&self, input: &PolicyInput) -> Tensor<1> {
        self.critic.forward(input.obs.clone()).squeeze_dim(1)
    }

    fn save(&self) -> Network {
        self.weights().to_network()
    }

    fn load(network: &Network, device: &Device) -> Result<Self, String> {
        SeedMlpWeights::from_network(network)?.build(device)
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

/// The checks of a supervised fit's settings (the leg guides', the campaign policy's), each
/// naming the setting and its range: 1 to 8 hidden layers of 1..=1024, epochs in 1..=10000,
/// batch size in 1..=1000000, learning rate in (0, 1].
pub(crate) fn check_fit_settings(
    hidden: &[usize],
    epochs: usize,
    batch_size: usize,
    learning_rate: f64,
) -> Result<(), crate::error::TrainError> {
    let bad = |m: String| Err(crate::error::TrainError::Config(m));
    if hidden.is_empty() || hidden.len() > 8 || hidden.iter().any(|&h| !(1..=1024).contains(&h)) {
        return bad(format!(
            "hidden widths must be 1 to 8 layers of 1..=1024, got {hidden:?}"
        ));
    }
    if !(1..=10_000).contains(&epochs) {
        return bad(format!("epochs must be in 1..=10000, got {epochs}"));
    }
    if !(1..=1_000_000).contains(&batch_size) {
        return bad(format!(
            "batch size must be in 1..=1000000, got {batch_size}"
        ));
    }
    if !(learning_rate.is_finite() && learning_rate > 0.0 && learning_rate <= 1.0) {
        return bad(format!(
            "learning rate must be in (0, 1], got {}",
            kessler_orbits::display::shown(learning_rate)
        ));
    }
    Ok(())
}
