//! The actor-critic: a method-specific body (SIAMS's FiLM-modulated encoder or a baseline),
//! the shared GNN task encoder, and the shared actor and critic heads.
//!
//! ```text
//! state embedding = body(obs, spec, next symbol, task embedding)   (per Method)
//! task embedding  = GNN(graph(φ))                                   [B, 32]
//! x               = [state embedding, task embedding]
//! actor:  x → 64 → 64 → 64 (ReLU) → logits [B, n]  |  μ = scale·tanh(·) [B, d], σ (below)
//! critic: x → 64 → 64 (tanh) → 1                                    value [B]
//! ```
//!
//! The Gaussian head's `μ = mean_scale · tanh(·)` has `mean_scale = 1`, because the arm's
//! action box is `[−1, 1]³` (LTL2Action's factor 2 targets a `[−2, 2]` box). Its σ is one of
//! two ([`GaussianStd`]):
//!
//! - `state_independent` (the default): a learned `log σ` parameter, one per action dimension
//!   and the same in every state (CleanRL-style; its gradient comes from every sample). It is
//!   unbounded, and the arm's entropy bonus is tuned to keep it in check.
//! - `bounded`: LTL2Action's `σ = softplus(tanh(s)) + 1e-3`, where `s` is a second `d` outputs of
//!   the actor (as LTL2Action's separate σ layer on the same hidden layers): state-dependent and
//!   within `(softplus(−1), softplus(1)) + 1e-3 ≈ (0.3143, 1.3143)`.
//!
//! Both are [`ActionHead`] fields.

use burn::module::{Module, Param};
use burn::nn::Initializer;
use burn::tensor::activation::softplus;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};
use siams_ltl::Operator;
use siams_spec::SPEC_DIM;

use crate::activation::tanh;
use crate::baselines::{
    CareBody, CareConfig, NaiveBody, NaiveConfig, SoftModuleBody, SoftModuleConfig,
};
use crate::cnn::CnnConfig;
use crate::dist::DistParams;
use crate::error::{PolicyError, check_shape};
use crate::film::{FilmEncoder, FilmLayers};
use crate::gnn::{GnnConfig, GnnEncoder};
use crate::input::{Obs, PolicyInput};
use crate::mlp::{Activation, Mlp, MlpConfig};
use crate::state::{ObservationConfig, StateEncoder};

/// Proposition slots of the default vocabulary (more than any scenario has propositions).
pub const DEFAULT_PROP_SLOTS: usize = 8;

/// The task-conditioning method (paper, section VI-A).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// SIAMS: the state encoder's features modulated by FiLM from the next symbol's spec.
    #[default]
    Siams,
    /// Naive: one-hot next symbol ⊕ spec through one linear layer, concatenated to the CNN
    /// features ([`NaiveBody`]).
    Naive,
    /// CARE: a mixture of state encoders weighted by attention from the context
    /// ([`CareBody`]).
    Care,
    /// Soft-Module: modules routed softly by the context ([`SoftModuleBody`]).
    SoftModule,
}

impl Method {
    /// Every method, in the paper's table order.
    pub const ALL: [Method; 4] = [
        Method::Siams,
        Method::Care,
        Method::Naive,
        Method::SoftModule,
    ];
}

impl std::str::FromStr for Method {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "siams" => Ok(Method::Siams),
            "naive" => Ok(Method::Naive),
            "care" => Ok(Method::Care),
            "soft_module" | "soft-module" => Ok(Method::SoftModule),
            other => Err(format!(
                "unknown method `{other}` (expected siams, naive, care or soft_module)"
            )),
        }
    }
}

/// The floor LTL2Action adds to the bounded head's σ: `σ = softplus(tanh(s)) + 1e-3`.
pub const BOUNDED_STD_FLOOR: f32 = 1e-3;

/// How the Gaussian head gives its standard deviation σ (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaussianStd {
    /// A learned `log σ` per action dimension, the same in every state
    /// ([`ActorCritic::log_std`], starting at `init_log_std`); the actor outputs the means alone.
    /// Unbounded. What every policy before the choice existed has.
    #[default]
    StateIndependent,
    /// LTL2Action's state-dependent σ: the actor outputs `2·dim` values, the means'
    /// pre-activations and then σ's, `s`, and `σ = softplus(tanh(s)) + 1e-3`
    /// ([`BOUNDED_STD_FLOOR`]), which lies in `(softplus(−1), softplus(1)) + 1e-3 ≈ (0.3143,
    /// 1.3143)` whatever `s`. No `log σ` parameter.
    Bounded,
}

impl GaussianStd {
    /// Every head: the default first.
    pub const ALL: [GaussianStd; 2] = [GaussianStd::StateIndependent, GaussianStd::Bounded];
}

impl std::fmt::Display for GaussianStd {
    /// Its name in a config: `state_independent` or `bounded`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            GaussianStd::StateIndependent => "state_independent",
            GaussianStd::Bounded => "bounded",
        })
    }
}

/// The bounded head's σ of the pre-activations `s`, elementwise: `softplus(tanh(s)) + 1e-3`
/// ([`GaussianStd::Bounded`]). tanh is the policy's own ([`crate::activation::tanh`], the same
/// natively and in wasm); burn's softplus never overflows (`ln(1 + eˣ)` through `log1p`, and
/// `x` itself past a threshold), and its argument here lies in `[−1, 1]` anyway.
pub fn bounded_std<const D: usize>(s: Tensor<D>) -> Tensor<D> {
    softplus(tanh(s), 1.0).add_scalar(BOUNDED_STD_FLOOR)
}

/// The actor's output distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActionHead {
    /// Categorical over `n` discrete actions (navigation: 3).
    Categorical {
        /// How many actions.
        n: usize,
    },
    /// Diagonal Gaussian over `dim` continuous dimensions (arm: 3).
    Gaussian {
        /// The action dimension.
        dim: usize,
        /// `μ = mean_scale · tanh(·)` (1: the arm's actions lie in `[−1, 1]`).
        #[serde(default = "default_mean_scale")]
        mean_scale: f32,
        /// The learned `log σ`'s initial value (0: σ = 1); the state-independent σ's only (the
        /// bounded σ has no parameter of its own, so it must be 0 there).
        #[serde(default)]
        init_log_std: f32,
        /// How σ is given: `state_independent` (the default, and what a config without the
        /// field reads as) or `bounded`.
        #[serde(default)]
        std: GaussianStd,
    },
}

fn default_mean_scale() -> f32 {
    1.0
}

impl Default for ActionHead {
    fn default() -> Self {
        ActionHead::Categorical { n: 3 }
    }
}

impl ActionHead {
    /// The actor's output width: `n` logits, `dim` means, or `dim` means and `dim` σ
    /// pre-activations for the bounded σ.
    pub fn width(&self) -> usize {
        match *self {
            ActionHead::Categorical { n } => n,
            ActionHead::Gaussian {
                dim,
                std: GaussianStd::StateIndependent,
                ..
            } => dim,
            ActionHead::Gaussian {
                dim,
                std: GaussianStd::Bounded,
                ..
            } => dim.saturating_mul(2),
        }
    }
}

/// Everything that shapes an [`ActorCritic`]; the defaults are the paper's navigation policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyConfig {
    /// The task-conditioning method (SIAMS).
    pub method: Method,
    /// Which observations the policy reads (pixels).
    pub observation: ObservationConfig,
    /// The action distribution (categorical over 3 actions).
    pub action: ActionHead,
    /// Which state-encoder layers FiLM modulates, for SIAMS (the last).
    pub film_layers: FilmLayers,
    /// The node feature width: the GNN vocabulary's `len()` (13 operators + 2 constants + 8
    /// proposition slots = 23).
    pub vocab_size: usize,
    /// Width of the one-hot next symbol (8).
    pub max_symbols: usize,
    /// The CNN for pixels (Miniworld's 80×60 PPO CNN).
    pub cnn: CnnConfig,
    /// The MLP encoder for feature vectors (64, 64).
    pub mlp: MlpConfig,
    /// The task GNN (8 rounds × 32, as LTL2Action).
    pub gnn: GnnConfig,
    /// The actor's hidden widths, ReLU ([64, 64, 64]).
    pub actor_hidden: Vec<usize>,
    /// The critic's hidden widths, tanh ([64, 64]).
    pub critic_hidden: Vec<usize>,
    /// The Naive baseline's layout.
    pub naive: NaiveConfig,
    /// The CARE baseline's layout.
    pub care: CareConfig,
    /// The Soft-Module baseline's layout.
    pub soft_module: SoftModuleConfig,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        PolicyConfig {
            method: Method::Siams,
            observation: ObservationConfig::Pixels,
            action: ActionHead::default(),
            film_layers: FilmLayers::Last,
            vocab_size: Operator::ALL.len() + 2 + DEFAULT_PROP_SLOTS,
            max_symbols: DEFAULT_PROP_SLOTS,
            cnn: CnnConfig::default(),
            mlp: MlpConfig::default(),
            gnn: GnnConfig::default(),
            actor_hidden: vec![64, 64, 64],
            critic_hidden: vec![64, 64],
            naive: NaiveConfig::default(),
            care: CareConfig::default(),
            soft_module: SoftModuleConfig::default(),
        }
    }
}

impl PolicyConfig {
    /// Builds the network on `device` (`Device::flex()`, or `.autodiff()` of it to train).
    pub fn init(&self, device: &Device) -> Result<ActorCritic, PolicyError> {
        if self.vocab_size == 0 || self.action.width() == 0 {
            return Err(PolicyError::Config(
                "the vocabulary and the action head need a positive size".into(),
            ));
        }
        let encoder = || StateEncoder::new(self.observation, &self.cnn, &self.mlp, device);
        let task_dim = self.gnn.output;
        let body = match self.method {
            Method::Siams => {
                let encoder = encoder()?;
                let film = FilmEncoder::new(self.film_layers, &encoder.layer_channels(), device);
                Body::Siams(SiamsBody { encoder, film })
            }
            Method::Naive => Body::Naive(NaiveBody::new(
                encoder()?,
                &self.naive,
                self.max_symbols,
                device,
            )),
            Method::Care => Body::Care(CareBody::new(
                encoder,
                &self.care,
                self.max_symbols,
                device,
            )?),
            Method::SoftModule => Body::SoftModule(SoftModuleBody::new(
                encoder()?,
                &self.soft_module,
                self.max_symbols,
                device,
            )?),
        };
        let width = body.output_len() + task_dim;
        let log_std = match self.action {
            ActionHead::Categorical { .. } => None,
            ActionHead::Gaussian {
                std: GaussianStd::Bounded,
                init_log_std,
                ..
            } => {
                if init_log_std != 0.0 {
                    return Err(PolicyError::Config(format!(
                        "`init_log_std` ({init_log_std}) starts the state-independent σ; the \
                         bounded σ comes from the actor and has none"
                    )));
                }
                None
            }
            ActionHead::Gaussian {
                dim,
                init_log_std,
                std: GaussianStd::StateIndependent,
                ..
            } => Some(
                Initializer::Constant {
                    value: f64::from(init_log_std),
                }
                .init([dim], device),
            ),
        };
        Ok(ActorCritic {
            body,
            gnn: self.gnn.init(self.vocab_size, device),
            actor: Mlp::new(
                width,
                &self.actor_hidden,
                self.action.width(),
                Activation::Relu,
                device,
            ),
            critic: Mlp::new(width, &self.critic_hidden, 1, Activation::Tanh, device),
            log_std,
            config: self.clone(),
        })
    }
}

/// **SIAMS**: the state encoder with FiLM from the next symbol's spec on the configured layers
/// (`E = α(c) ⊙ F + β(c)`, [`FilmEncoder`]); its state embedding is the modulated, flattened
/// last feature map.
#[derive(Module, Debug)]
pub struct SiamsBody {
    /// The state encoder.
    pub encoder: StateEncoder,
    /// The spec encoder and its modulation.
    pub film: FilmEncoder,
}

impl SiamsBody {
    /// The state embedding `[B, encoder output]`.
    pub fn forward(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        self.encoder
            .forward(&input.obs, Some((&self.film, &input.spec)))
    }
}

/// The method-specific part of the network.
#[derive(Module, Debug)]
pub enum Body {
    /// SIAMS (FiLM).
    Siams(SiamsBody),
    /// Naive.
    Naive(NaiveBody),
    /// CARE.
    Care(CareBody),
    /// Soft-Module.
    SoftModule(SoftModuleBody),
}

impl Body {
    /// The state embedding's width.
    pub fn output_len(&self) -> usize {
        match self {
            Body::Siams(b) => b.encoder.output_len(),
            Body::Naive(b) => b.output_len(),
            Body::Care(b) => b.output_len(),
            Body::SoftModule(b) => b.output_len(),
        }
    }

    /// The state embedding `[B, output_len]`: the observation conditioned on the next
    /// symbol and its spec, never on the rest of the task (which the actor and critic read
    /// from the GNN's embedding, alike for every method).
    pub fn forward(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        match self {
            Body::Siams(b) => b.forward(input),
            Body::Naive(b) => b.forward(input),
            Body::Care(b) => b.forward(input),
            Body::SoftModule(b) => b.forward(input),
        }
    }
}

/// What [`ActorCritic::forward`] returns.
#[derive(Clone, Debug)]
pub struct PolicyOutput {
    /// The action distribution per sample.
    pub dist: DistParams,
    /// The value estimate per sample, `[B]`.
    pub value: Tensor<1>,
}

/// The policy and value network (see the module docs).
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// The method-specific state embedding.
    pub body: Body,
    /// The task encoder.
    pub gnn: GnnEncoder,
    /// The actor head.
    pub actor: Mlp,
    /// The critic head.
    pub critic: Mlp,
    /// The Gaussian head's learned, state-independent `log σ` `[dim]`: there exactly for
    /// [`GaussianStd::StateIndependent`] (none for categorical and for the bounded σ, which the
    /// actor outputs).
    pub log_std: Option<Param<Tensor<1>>>,
    /// The configuration it was built from.
    #[module(skip)]
    config: PolicyConfig,
}

impl ActorCritic {
    /// The configuration it was built from.
    pub fn config(&self) -> &PolicyConfig {
        &self.config
    }

    /// Checks every input tensor's shape against the configuration (no tensor data is read).
    pub fn check(&self, input: &PolicyInput) -> Result<(), PolicyError> {
        let c = &self.config;
        let b = input.batch();
        if b == 0 {
            return Err(PolicyError::EmptyBatch { what: "obs" });
        }
        match (&input.obs, c.observation) {
            (Obs::Pixels(x), ObservationConfig::Pixels) => {
                let (ch, h, w) = (c.cnn.in_channels, c.cnn.height, c.cnn.width);
                check_shape(
                    "obs (pixels)",
                    &x.dims(),
                    &[None, Some(ch), Some(h), Some(w)],
                    || format!("[B, {ch}, {h}, {w}]"),
                )?;
            }
            (Obs::State(x), ObservationConfig::State { len }) => {
                check_shape("obs (state)", &x.dims(), &[None, Some(len)], || {
                    format!("[B, {len}]")
                })?;
            }
            (obs, expected) => {
                return Err(PolicyError::Mismatch(format!(
                    "observations of shape {:?} given to a policy configured for {expected:?}",
                    obs.shape()
                )));
            }
        }
        check_shape(
            "spec",
            &input.spec.dims(),
            &[Some(b), Some(SPEC_DIM)],
            || format!("[{b}, {SPEC_DIM}] (B from obs)"),
        )?;
        let m = c.max_symbols;
        check_shape(
            "next_symbol",
            &input.next_symbol.dims(),
            &[Some(b), Some(m)],
            || format!("[{b}, {m}] (B from obs, max_symbols)"),
        )?;
        let t = &input.tasks;
        check_shape("tasks.sample_graph", &[t.samples()], &[Some(b)], || {
            format!("[{b}] (B from obs)")
        })?;
        check_shape(
            "tasks.features",
            &t.features.dims(),
            &[None, Some(c.vocab_size)],
            || format!("[N, {}] (vocab_size)", c.vocab_size),
        )?;
        Ok(())
    }

    /// The task embeddings `[B, 32]` of the input's formulas.
    pub fn task_embedding(&self, input: &PolicyInput) -> Tensor<2> {
        self.gnn.forward(&input.tasks)
    }

    /// The heads' input `[B, state + 32]`: the state embedding and the task embedding.
    pub fn embed(&self, input: &PolicyInput) -> Result<Tensor<2>, PolicyError> {
        self.check(input)?;
        let task = self.task_embedding(input);
        let state = self.body.forward(input)?;
        Ok(Tensor::cat(vec![state, task], 1))
    }

    /// The action distribution and value of every sample, after [`check`](Self::check)ing the
    /// shapes. Pure tensor ops: nothing is read back from the device.
    pub fn forward(&self, input: &PolicyInput) -> Result<PolicyOutput, PolicyError> {
        Ok(self.heads(self.embed(input)?))
    }

    /// The actor's and critic's output for embeddings `x` `[B, state + 32]` from
    /// [`embed`](Self::embed): what [`forward`](Self::forward) computes after embedding, for a
    /// caller that wants the embedding too.
    pub fn heads(&self, x: Tensor<2>) -> PolicyOutput {
        let [b, _] = x.dims();
        let out = self.actor.forward(x.clone());
        let dist = match self.config.action {
            ActionHead::Categorical { .. } => DistParams::Categorical { logits: out },
            ActionHead::Gaussian {
                dim, mean_scale, ..
            } => {
                // `init` builds `log_std` exactly for the state-independent σ.
                let (mean, log_std) = match &self.log_std {
                    Some(log_std) => (out, log_std.val().reshape([1, dim]).repeat_dim(0, b)),
                    None => (
                        out.clone().narrow(1, 0, dim),
                        bounded_std(out.narrow(1, dim, dim)).log(),
                    ),
                };
                DistParams::Gaussian {
                    mean: tanh(mean).mul_scalar(mean_scale),
                    log_std,
                }
            }
        };
        let value = self.critic.forward(x).reshape([b]);
        PolicyOutput { dist, value }
    }
}
