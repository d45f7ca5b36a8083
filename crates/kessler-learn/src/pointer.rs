//! The `pointer` architecture: one shared scorer per candidate over leg features, for any
//! number of objects (the default learned policy).
//!
//! It reads [`Observation::Legs`]: a row of features per candidate slot (the leg from where
//! the chaser is to that candidate, relative elements, a cheap look-ahead) and a few global
//! numbers. Like the attention model of Kool et al. and POMO, the network is a function of
//! the *set* of candidates, not of slot positions, so it plans scenarios of any size and
//! shuffling the objects does not change its choices:
//!
//! - context c = the mean of the valid candidates' feature rows, with the global features;
//! - actor: logit_j = MLP_a([f_j, c]) − β · f_j[0], where f_j[0] is the candidate's regret
//!   against the shortest leg (feature 0). MLP_a's output layer starts at zero and β at
//!   [`PointerConfig::greedy_bias`], so the untrained policy decodes greedily (the shortest
//!   leg has the largest logit) and training learns what greedy lacks;
//! - critic: V = MLP_c(c).
//!
//! Policy-file fields (NumPy reads them as for `seed-mlp`, `h = np.tanh(x @ W + b)` between
//! layers, no tanh after the last): `policy` (the shape, with the feature version), `actor`,
//! `critic` (lists of `{"weight": [[…]], "bias": […]}`) and `regret_weight` (β).

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::features::{
    CAMPAIGN_FEATURES_VERSION, GLOBAL_FEATURES, LEG_FEATURES, LEG_FEATURES_VERSION, Observation,
};
use crate::policy::{
    Architecture, DenseLayer, Mlp, Network, Objects, Policy, PolicyInput, from_network, to_f32_vec,
    to_network,
};

/// The architecture's name.
pub const POINTER: &str = "pointer";

/// The shape of a `pointer` policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointerConfig {
    /// The observation it reads ([`LEG_FEATURES_VERSION`]).
    pub features: String,
    /// Numbers per candidate ([`LEG_FEATURES`]).
    pub candidate_features: usize,
    /// Global numbers ([`GLOBAL_FEATURES`]).
    pub global_features: usize,
    /// Hidden widths of the actor's and of the critic's MLP.
    pub hidden: Vec<usize>,
    /// The initial weight β of the regret bias: with it > 0, the untrained policy decodes
    /// greedily; 0 starts from a uniform policy (an ablation).
    pub greedy_bias: f64,
}

impl Default for PointerConfig {
    fn default() -> Self {
        Self {
            features: LEG_FEATURES_VERSION.into(),
            candidate_features: LEG_FEATURES,
            global_features: GLOBAL_FEATURES,
            hidden: vec![64, 64],
            greedy_bias: 5.0,
        }
    }
}

impl PointerConfig {
    fn actor_input(&self) -> usize {
        2 * self.candidate_features + self.global_features
    }

    fn critic_input(&self) -> usize {
        self.candidate_features + self.global_features
    }
}

impl Architecture for PointerConfig {
    type Policy = PointerPolicy;
    const NAME: &'static str = POINTER;

    fn validate(&self) -> Result<(), String> {
        let known =
            self.features == LEG_FEATURES_VERSION || self.features == CAMPAIGN_FEATURES_VERSION;
        if !known
            || self.candidate_features != LEG_FEATURES
            || self.global_features != GLOBAL_FEATURES
        {
            return Err(format!(
                "the policy reads features {:?} ({} per candidate, {} global); this kessler \
                 computes {LEG_FEATURES_VERSION:?} (tours) and {:?} (campaigns), \
                 {LEG_FEATURES} per candidate and {GLOBAL_FEATURES} global",
                self.features,
                self.candidate_features,
                self.global_features,
                CAMPAIGN_FEATURES_VERSION
            ));
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err("hidden layers must be given and non-zero".into());
        }
        if !(self.greedy_bias.is_finite() && self.greedy_bias >= 0.0) {
            return Err(format!(
                "greedy_bias must be finite and ≥ 0, got {}",
                self.greedy_bias
            ));
        }
        Ok(())
    }

    fn objects(&self) -> Objects {
        Objects::Any
    }

    fn observation(&self) -> Observation {
        if self.features == CAMPAIGN_FEATURES_VERSION {
            Observation::Campaign
        } else {
            Observation::Legs
        }
    }

    fn init_policy(&self, seed: u64, device: &Device) -> PointerPolicy {
        let mut rng = kessler_planners::rng::rng(seed, 0x5EED_0002);
        PointerPolicy {
            actor: Mlp::orthogonal(self.actor_input(), &self.hidden, 1, 0.0, &mut rng, device),
            critic: Mlp::orthogonal(self.critic_input(), &self.hidden, 1, 1.0, &mut rng, device),
            regret_weight: Param::from_tensor(Tensor::from_data(
                TensorData::new(vec![self.greedy_bias as f32], [1]),
                device,
            )),
            greedy_bias: self.greedy_bias,
            campaign: self.observation() == Observation::Campaign,
        }
    }
}

/// A `pointer` network.
#[derive(Module, Debug)]
pub struct PointerPolicy {
    pub actor: Mlp,
    pub critic: Mlp,
    /// β, the weight of the regret bias.
    pub regret_weight: Param<Tensor<1>>,
    /// The β it was initialised with (recorded in its file).
    pub greedy_bias: f64,
    /// Whether it reads campaign features (SPEC §10) instead of a tour's.
    pub campaign: bool,
}

/// The `pointer` policy-file fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointerWeights {
    pub policy: PointerConfig,
    pub actor: Vec<DenseLayer>,
    pub critic: Vec<DenseLayer>,
    pub regret_weight: f32,
}

impl PointerPolicy {
    pub fn shape(&self) -> PointerConfig {
        PointerConfig {
            features: if self.campaign {
                CAMPAIGN_FEATURES_VERSION.into()
            } else {
                LEG_FEATURES_VERSION.into()
            },
            hidden: self.actor.hidden_widths(),
            greedy_bias: self.greedy_bias,
            ..PointerConfig::default()
        }
    }

    pub fn weights(&self) -> PointerWeights {
        PointerWeights {
            policy: self.shape(),
            actor: self.actor.to_dense(),
            critic: self.critic.to_dense(),
            regret_weight: to_f32_vec(self.regret_weight.val())
                .first()
                .copied()
                .unwrap_or(0.0),
        }
    }

    /// Candidate rows `[b, n, F]` and the context `[b, F + G]` (mean valid row, then the
    /// global features).
    fn split(&self, input: &PolicyInput) -> (Tensor<3>, Tensor<2>) {
        let [b, d] = input.obs.dims();
        let (f, g) = (LEG_FEATURES, GLOBAL_FEATURES);
        let n = d.saturating_sub(g) / f;
        let cand: Tensor<3> = input.obs.clone().narrow(1, 0, n * f).reshape([b, n, f]);
        let global: Tensor<2> = input.obs.clone().narrow(1, n * f, g);
        let valid: Tensor<3> = input
            .invalid
            .clone()
            .bool_not()
            .float()
            .unsqueeze_dim::<3>(2);
        let count: Tensor<3> = valid.clone().sum_dim(1).clamp_min(1.0); // [b, 1, 1]
        let mean: Tensor<3> =
            (cand.clone() * valid.repeat_dim(2, f)).sum_dim(1) / count.repeat_dim(2, f);
        let context = Tensor::cat(vec![mean.reshape([b, f]), global], 1);
        (cand, context)
    }
}

impl Policy for PointerPolicy {
    fn arch(&self) -> &'static str {
        POINTER
    }

    fn arch_name() -> &'static str {
        POINTER
    }

    fn objects(&self) -> Objects {
        Objects::Any
    }

    fn observation(&self) -> Observation {
        if self.campaign {
            Observation::Campaign
        } else {
            Observation::Legs
        }
    }

    fn logits(&self, input: &PolicyInput) -> Tensor<2> {
        let (cand, context) = self.split(input);
        let [b, n, f] = cand.dims();
        let c = context.dims()[1];
        let context = context.unsqueeze_dim::<3>(1).repeat_dim(1, n);
        let x: Tensor<2> = Tensor::cat(vec![cand.clone(), context], 2).reshape([b * n, f + c]);
        let score: Tensor<2> = self.actor.forward(x).reshape([b, n]);
        let regret: Tensor<2> = cand.narrow(2, 0, 1).reshape([b, n]);
        let beta: Tensor<2> = self.regret_weight.val().reshape([1, 1]).repeat_dim(0, b);
        score - regret * beta.repeat_dim(1, n)
    }

    fn values(&self, input: &PolicyInput) -> Tensor<1> {
        let (_, context) = self.split(input);
        self.critic.forward(context).squeeze_dim(1)
    }

    fn save(&self) -> Network {
        to_network(&self.weights())
    }

    fn load(network: &Network, device: &Device) -> Result<Self, String> {
        let w: PointerWeights = from_network(network)?;
        let p = &w.policy;
        p.validate()?;
        if !w.regret_weight.is_finite() {
            return Err("regret_weight is not a finite number".into());
        }
        let actor = Mlp::from_dense(&w.actor, p.actor_input(), 1, device)
            .map_err(|e| format!("actor: {e}"))?;
        let critic = Mlp::from_dense(&w.critic, p.critic_input(), 1, device)
            .map_err(|e| format!("critic: {e}"))?;
        if actor.hidden_widths() != p.hidden || critic.hidden_widths() != p.hidden {
            return Err(format!(
                "the layers do not have the hidden widths {:?} of `policy`",
                p.hidden
            ));
        }
        Ok(Self {
            actor,
            critic,
            regret_weight: Param::from_tensor(Tensor::from_data(
                TensorData::new(vec![w.regret_weight], [1]),
                device,
            )),
            greedy_bias: p.greedy_bias,
            campaign: p.observation() == Observation::Campaign,
        })
    }
}
