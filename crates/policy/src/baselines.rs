//! The paper's task-conditioning baselines (section VI-A): Naive, CARE and Soft-Module.
//!
//! Each is a *body* that turns the observation, the next symbol's spec and one-hot index, and
//! the GNN's task embedding into a state embedding; [`ActorCritic`](crate::ActorCritic) then
//! concatenates the task embedding and runs the shared actor and critic heads, exactly as for
//! SIAMS. None of them uses FiLM.
//!
//! Every baseline's *context* is the same, [`context`]: `[one-hot next symbol, spec]`. The
//! paper describes Naive's and CARE's inputs in the same words ("a one-hot task vector and a
//! specification vector", "a concatenated one-hot task and a specification vector") and
//! Soft-Module's alike ("a concatenated task and specification vector"); the one-hot stands
//! for the task's next symbol, the one the spec belongs to. The whole task reaches every
//! method the same way, as SIAMS's: the GNN's embedding concatenated to the body's output
//! before the actor and critic. (Before issue 26, CARE's and Soft-Module's context also held
//! the GNN's embedding, so their attention and routing saw the whole task and Naive's did not;
//! the `state` Table 1 rows of CARE and Soft-Module in `docs/results` were trained so.)

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::{relu, softmax};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use siams_spec::SPEC_DIM;

use crate::error::PolicyError;
use crate::input::PolicyInput;
use crate::state::StateEncoder;

/// The baselines' context `[B, max_symbols + SPEC_DIM]`: the one-hot next symbol and its
/// spec (see the module's docs).
pub fn context(input: &PolicyInput) -> Tensor<2> {
    Tensor::cat(vec![input.next_symbol.clone(), input.spec.clone()], 1)
}

/// The Naive baseline's layout.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NaiveConfig {
    /// Width of the one-layer encoding of `[one-hot next symbol, spec]` (64).
    pub context_dim: usize,
}

impl Default for NaiveConfig {
    fn default() -> Self {
        NaiveConfig { context_dim: 64 }
    }
}

/// **Naive** (the ablation of spec-aware modulation): the one-hot next symbol and the spec
/// vector go through one fully connected layer (with ReLU), whose output is concatenated to
/// the flattened, un-modulated CNN features: `[CNN(o), ReLU(W·[onehot, c] + b)]`.
#[derive(Module, Debug)]
pub struct NaiveBody {
    /// The state encoder.
    pub encoder: StateEncoder,
    /// `Linear(max_symbols + SPEC_DIM → context_dim)`.
    pub context: Linear,
}

impl NaiveBody {
    /// Builds the body around `encoder`.
    pub fn new(
        encoder: StateEncoder,
        config: &NaiveConfig,
        max_symbols: usize,
        device: &Device,
    ) -> Self {
        NaiveBody {
            context: LinearConfig::new(max_symbols + SPEC_DIM, config.context_dim).init(device),
            encoder,
        }
    }

    /// The state embedding's width.
    pub fn output_len(&self) -> usize {
        self.encoder.output_len() + self.context.weight.dims()[1]
    }

    /// The state embedding `[B, output_len]`.
    pub fn forward(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        let state = self.encoder.forward(&input.obs, None)?;
        let ctx = relu(self.context.forward(context(input)));
        Ok(Tensor::cat(vec![state, ctx], 1))
    }
}

/// The CARE baseline's layout.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CareConfig {
    /// How many state encoders are mixed (6, as in the paper).
    pub encoders: usize,
    /// Width of the context encoding (64).
    pub context_dim: usize,
}

impl Default for CareConfig {
    fn default() -> Self {
        CareConfig {
            encoders: 6,
            context_dim: 64,
        }
    }
}

/// **CARE** (Sodhani et al. 2021, mixture of encoders): `k` independent state encoders
/// (six CNNs by default), each flattened to `[B, D]`, mixed by attention weights from the
/// context: `z = ReLU(W_c·[onehot, c] + b_c)` (the one-layer context encoder),
/// `w = softmax(W_a·z + b_a)` over the `k` encoders, state `= Σ_i w_i · enc_i(o)`; the body
/// outputs `[state, z]`.
///
/// Simplified from CARE: the context is not a pretrained language embedding of a task
/// description but the context vector above, and the attention is a linear map of the context
/// encoding (CARE computes it from the context alone as well).
#[derive(Module, Debug)]
pub struct CareBody {
    /// The `k` state encoders.
    pub encoders: Vec<StateEncoder>,
    /// `Linear(max_symbols + SPEC_DIM → context_dim)`.
    pub context: Linear,
    /// `Linear(context_dim → k)`: attention scores over the encoders.
    pub attention: Linear,
}

impl CareBody {
    /// Builds the body from `make_encoder` (called `k` times) for `max_symbols` symbols.
    pub fn new(
        mut make_encoder: impl FnMut() -> Result<StateEncoder, PolicyError>,
        config: &CareConfig,
        max_symbols: usize,
        device: &Device,
    ) -> Result<Self, PolicyError> {
        if config.encoders == 0 {
            return Err(PolicyError::Config(
                "CARE needs at least one encoder".into(),
            ));
        }
        let encoders = (0..config.encoders)
            .map(|_| make_encoder())
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CareBody {
            encoders,
            context: LinearConfig::new(max_symbols + SPEC_DIM, config.context_dim).init(device),
            attention: LinearConfig::new(config.context_dim, config.encoders).init(device),
        })
    }

    /// The state embedding's width.
    pub fn output_len(&self) -> usize {
        self.encoders[0].output_len() + self.context.weight.dims()[1]
    }

    /// The attention weights `[B, k]` for a [`context`] `[B, max_symbols + SPEC_DIM]`
    /// (rows sum to one), and the context encoding `z`.
    pub fn attention(&self, context: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let z = relu(self.context.forward(context));
        (softmax(self.attention.forward(z.clone()), 1), z)
    }

    /// The state embedding `[B, output_len]`.
    pub fn forward(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        let (weights, z) = self.attention(context(input));
        let features = self
            .encoders
            .iter()
            .map(|e| e.forward(&input.obs, None))
            .collect::<Result<Vec<_>, _>>()?;
        let stacked: Tensor<3> = Tensor::stack(features, 1); // [B, k, D]
        let [b, k, d] = stacked.dims();
        let mixed = weights.reshape([b, 1, k]).matmul(stacked).reshape([b, d]);
        Ok(Tensor::cat(vec![mixed, z], 1))
    }
}

/// The Soft-Module baseline's layout.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoftModuleConfig {
    /// Module layers (2, as in the paper).
    pub layers: usize,
    /// Modules per layer (2, as in the paper).
    pub modules: usize,
    /// Width of the state and context embeddings and of every module (64).
    pub width: usize,
}

impl Default for SoftModuleConfig {
    fn default() -> Self {
        SoftModuleConfig {
            layers: 2,
            modules: 2,
            width: 64,
        }
    }
}

/// **Soft-Module** (Yang et al. 2020, soft modularisation), simplified: the flattened CNN
/// features are embedded, `x = ReLU(W_s·CNN(o))`, and the context
/// `[onehot, c]` too, `z = ReLU(W_z·ctx)`. Layer 0's modules read `x`:
/// `o⁰_j = ReLU(W⁰_j·x)`. Between layers a routing network maps `z` to probabilities
/// `p^l: [B, M, M]` (softmax over source modules, one row per destination module) and
/// layer `l + 1`'s module `j` reads `Σ_i p^l_{j,i} · o^l_i`: `o^{l+1}_j = ReLU(W^{l+1}_j · …)`.
/// The body outputs the mean of the last layer's modules, `[B, width]`.
///
/// Simplified from Soft-Module: its routing network reads the product `f(s) ⊙ g(z)` of state
/// and context embeddings and feeds each layer's routing probabilities into the next; here
/// routing reads the context embedding alone (as the paper describes: "a concatenated task and
/// specification vector are input to the routing network") with one independent linear map
/// per layer transition. The paper also drops Soft-Module's loss weighting by task difficulty.
#[derive(Module, Debug)]
pub struct SoftModuleBody {
    /// The state encoder.
    pub encoder: StateEncoder,
    /// `Linear(encoder output → width)`.
    pub state_embed: Linear,
    /// `Linear(max_symbols + SPEC_DIM → width)`.
    pub context_embed: Linear,
    /// The modules, layer after layer: module `j` of layer `l` is `modules[l·M + j]`.
    pub modules: Vec<Linear>,
    /// One `Linear(width → M·M)` per layer transition: routing logits.
    pub routing: Vec<Linear>,
    /// Modules per layer.
    #[module(skip)]
    per_layer: usize,
}

impl SoftModuleBody {
    /// Builds the body around `encoder` for `max_symbols` symbols.
    pub fn new(
        encoder: StateEncoder,
        config: &SoftModuleConfig,
        max_symbols: usize,
        device: &Device,
    ) -> Result<Self, PolicyError> {
        let (l, m, w) = (config.layers, config.modules, config.width);
        if l == 0 || m == 0 || w == 0 {
            return Err(PolicyError::Config(format!(
                "Soft-Module needs layers, modules and width ({l}, {m}, {w})"
            )));
        }
        Ok(SoftModuleBody {
            state_embed: LinearConfig::new(encoder.output_len(), w).init(device),
            context_embed: LinearConfig::new(max_symbols + SPEC_DIM, w).init(device),
            modules: (0..l * m)
                .map(|_| LinearConfig::new(w, w).init(device))
                .collect(),
            routing: (1..l)
                .map(|_| LinearConfig::new(w, m * m).init(device))
                .collect(),
            per_layer: m,
            encoder,
        })
    }

    /// The state embedding's width.
    pub fn output_len(&self) -> usize {
        self.state_embed.weight.dims()[1]
    }

    /// The routing probabilities `[B, M (to), M (from)]` between layer `l` and `l + 1` for the
    /// context embedding `z` (each row sums to one).
    pub fn routing(&self, l: usize, z: Tensor<2>) -> Tensor<3> {
        let m = self.per_layer;
        let [b, _] = z.dims();
        softmax(self.routing[l].forward(z).reshape([b, m, m]), 2)
    }

    /// The state embedding `[B, width]`.
    pub fn forward(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        let m = self.per_layer;
        let features = self.encoder.forward(&input.obs, None)?;
        let x = relu(self.state_embed.forward(features));
        let z = relu(self.context_embed.forward(context(input)));
        let [b, w] = x.dims();
        let mut outs: Vec<Tensor<2>> = self.modules[..m]
            .iter()
            .map(|module| relu(module.forward(x.clone())))
            .collect();
        for l in 1..self.modules.len() / m {
            let p = self.routing(l - 1, z.clone());
            let stacked: Tensor<3> = Tensor::stack(outs, 1); // [B, M, w]
            let inputs = p.matmul(stacked); // [B, M, w]
            outs = self.modules[l * m..(l + 1) * m]
                .iter()
                .enumerate()
                .map(|(j, module)| {
                    let input = inputs.clone().narrow(1, j, 1).reshape([b, w]);
                    relu(module.forward(input))
                })
                .collect();
        }
        let stacked: Tensor<3> = Tensor::stack(outs, 1);
        Ok(stacked.mean_dim(1).reshape([b, w]))
    }
}
