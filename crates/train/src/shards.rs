//! Data-parallel minibatches (`ppo.shards`): each PPO minibatch is split into `S` shards, each
//! shard's share of the loss ([`ppo_loss_share`]: its sums over the whole minibatch's sample
//! count) is differentiated on its own, and the shards' gradients are added in shard order
//! before the norm clipping and Adam's step. The loss is a sum over samples, so the result is
//! the minibatch's gradient up to the order of the additions; the order is fixed, so a run's
//! bytes depend on `S` but not on where the shards are computed.
//!
//! Shard 0 is always the trainer's own. The others go to a [`ShardPool`] when one is set
//! ([`Trainer::set_shard_pool`](crate::Trainer::set_shard_pool): helpers in other wasm
//! instances, such as Web Workers, each with its own memory) and are computed by the trainer in
//! turn otherwise. Natively they are computed in turn: threads of one process would contend for
//! burn's autodiff, which finds every operation's graph under one process-wide lock. A helper is a
//! [`ShardWorker`]: its own copy of the policy, given the current parameters and one shard's
//! samples in each request (the bytes of `encode_request`) and answering with the shard's
//! gradient (the bytes [`ShardWorker::compute`] returns). Requests carry the formulas in
//! LTL2Action's prefix form, which re-parses to the same formula (`siams-ltl`'s printing
//! round-trip property), so a helper builds the trainer's graphs in its own store.
//!
//! Sharding runs on the CPU backend (Flex) only: every shard reads its gradient back.

use std::collections::HashMap;
use std::future::Future;
use std::pin::Pin;

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use siams_ltl::{Formula, Store};
use siams_policy::input::{OBS_CHANNELS, OBS_HEIGHT, OBS_WIDTH};
use siams_policy::{
    ActionHead, Actions, ActorCritic, ObservationConfig, PolicyConfig, PolicyInput, PolicyOutput,
};
use siams_spec::SPEC_DIM;

use crate::batch::{HostBatch, HostObs, TaskSpace};
use crate::loss::{PpoInputs, ppo_loss_share};
use crate::params::{self, ReplaceValues, parameters};
use crate::rollout::Rollout;
use crate::{PpoConfig, TrainConfig, TrainError};

/// A shard's computation in flight: the bytes of its [`ShardWorker::compute`] answer, or why
/// there are none.
pub type ShardFuture = Pin<Box<dyn Future<Output = Result<Vec<u8>, String>>>>;

/// Helpers that compute shards' gradients elsewhere (threads, Web Workers). `Send`, as the
/// trainer is; a pool of the page's workers keeps its JavaScript handles outside (the page is
/// one thread).
pub trait ShardPool: Send {
    /// How many helpers there are (shard `k ≥ 1` goes to helper `(k − 1) mod helpers`).
    fn helpers(&self) -> usize;

    /// Hands `request` (the bytes of `encode_request`) to helper `helper`. The work must
    /// start when this is called, not when the future is first polled: the trainer computes
    /// its own shard before it awaits the helpers'. An error (or an answer that does not
    /// decode) costs the trainer its pool: it computes that shard and every later one itself
    /// (`Trainer::take_pool_failure` says why).
    fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture;
}

/// The samples of one shard, on the host, with what its loss needs.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct ShardSamples {
    /// Observation length per sample (bytes for pixels, floats for states).
    pub obs_len: usize,
    /// RGB8 frames (pixel observations), else empty.
    pub pixels: Vec<u8>,
    /// State rows (state observations), else empty.
    pub states: Vec<f32>,
    /// The next symbol's spec vector per sample.
    pub specs: Vec<[f32; SPEC_DIM]>,
    /// The next symbol per sample.
    pub next: Vec<Option<usize>>,
    /// The shard's distinct formulas in prefix form.
    pub formulas: Vec<String>,
    /// Each sample's formula (index into `formulas`).
    pub formula_of: Vec<usize>,
    /// The samples' actions and loss rows.
    pub rows: LossRows,
    /// The whole minibatch's sample count.
    pub minibatch: usize,
}

/// What PPO's loss reads per sample besides the policy's outputs: the rollout's actions,
/// log-probabilities, values, advantages and value targets.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct LossRows {
    /// Continuous actions' width (0: discrete).
    pub action_dim: usize,
    /// Discrete actions, one per sample.
    pub actions: Vec<u32>,
    /// Continuous actions, `action_dim` per sample.
    pub continuous: Vec<f32>,
    /// The rollout's log-probabilities of the actions.
    pub old_log_prob: Vec<f32>,
    /// The rollout's values.
    pub old_value: Vec<f32>,
    /// The advantages (normalised over the whole minibatch when configured).
    pub advantages: Vec<f32>,
    /// The value targets.
    pub returns: Vec<f32>,
}

impl LossRows {
    /// The rows of `rollout`'s samples `indices`, whose advantages are `advantages`.
    pub fn gather(rollout: &Rollout, indices: &[usize], advantages: &[f32]) -> LossRows {
        let pick = |v: &[f32]| -> Vec<f32> { indices.iter().map(|&i| v[i]).collect() };
        let d = rollout.action_dim;
        LossRows {
            action_dim: d,
            actions: if d == 0 {
                indices.iter().map(|&i| rollout.actions[i]).collect()
            } else {
                Vec::new()
            },
            continuous: indices
                .iter()
                .flat_map(|&i| rollout.continuous[i * d..(i + 1) * d].iter().copied())
                .collect(),
            old_log_prob: pick(&rollout.log_probs),
            old_value: pick(&rollout.values),
            advantages: advantages.to_vec(),
            returns: pick(&rollout.returns),
        }
    }

    /// The loss's inputs: the policy's outputs `out` on these samples, and the rows on
    /// `device`.
    pub fn ppo_inputs(&self, out: PolicyOutput, device: &Device) -> Result<PpoInputs, TrainError> {
        let actions = if self.action_dim == 0 {
            Actions::discrete(&self.actions, device)
        } else {
            Actions::continuous(&self.continuous, self.action_dim, device)?
        };
        let vector =
            |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [v.len()]), device);
        Ok(PpoInputs {
            new_log_prob: out.dist.log_prob(&actions)?,
            entropy: out.dist.entropy(),
            value: out.value,
            old_log_prob: vector(&self.old_log_prob),
            old_value: vector(&self.old_value),
            advantages: vector(&self.advantages),
            returns: vector(&self.returns),
        })
    }
}

impl ShardSamples {
    /// How many samples the shard holds.
    pub fn len(&self) -> usize {
        self.formula_of.len()
    }

    /// The samples `indices` of `rollout` (formulas in `store`), whose advantages are
    /// `advantages`, as one shard of a minibatch of `minibatch` samples.
    pub fn gather(
        rollout: &Rollout,
        store: &Store,
        indices: &[usize],
        advantages: &[f32],
        minibatch: usize,
    ) -> ShardSamples {
        let len = rollout.obs_len;
        let mut s = ShardSamples {
            obs_len: len,
            rows: LossRows::gather(rollout, indices, advantages),
            minibatch,
            ..ShardSamples::default()
        };
        let mut index: HashMap<Formula, usize> = HashMap::new();
        for &i in indices {
            let rows = i * len..(i + 1) * len;
            if rollout.pixels.is_empty() {
                s.states.extend_from_slice(&rollout.states[rows]);
            } else {
                s.pixels.extend_from_slice(&rollout.pixels[rows]);
            }
            s.specs.push(rollout.specs[i]);
            s.next.push(rollout.next[i]);
            let f = rollout.formulas[i];
            let texts = &mut s.formulas;
            s.formula_of.push(*index.entry(f).or_insert_with(|| {
                texts.push(store.to_prefix(f));
                texts.len() - 1
            }));
        }
        s
    }
}

/// One shard's gradient and its logged loss terms.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ShardGradient {
    /// Per parameter in module order: its gradient's values, or `None` when the loss does not
    /// reach it.
    pub grads: Vec<Option<Vec<f32>>>,
    /// The shard's share of the policy loss, value loss, entropy, approximate KL and clip
    /// fraction (their sum over the shards is the minibatch's).
    pub terms: [f32; 5],
}

impl ShardGradient {
    /// Adds `other` (a later shard) into `self`.
    pub fn add(&mut self, other: ShardGradient) -> Result<(), TrainError> {
        if other.grads.len() != self.grads.len() {
            return Err(TrainError::Corrupted(format!(
                "a shard's gradient has {} parameters, the policy {}",
                other.grads.len(),
                self.grads.len()
            )));
        }
        for (mine, theirs) in self.grads.iter_mut().zip(other.grads) {
            match (mine.as_mut(), theirs) {
                (_, None) => {}
                (None, Some(g)) => *mine = Some(g),
                (Some(m), Some(g)) if m.len() == g.len() => {
                    for (a, b) in m.iter_mut().zip(g) {
                        *a += b;
                    }
                }
                (Some(m), Some(g)) => {
                    return Err(TrainError::Corrupted(format!(
                        "a shard's gradient has {} values where the parameter has {}",
                        g.len(),
                        m.len()
                    )));
                }
            }
        }
        for (a, b) in self.terms.iter_mut().zip(other.terms) {
            *a += b;
        }
        Ok(())
    }

    /// The gradients as burn's, for clipping and Adam (on `device`, without autodiff).
    pub fn into_params(self, model: &ActorCritic, device: &Device) -> GradientsParams {
        params::gradients_from_values(model, self.grads, device)
    }
}

/// The gradient of one shard's share of the loss: `input` holds the shard's samples, `rows`
/// their actions and loss rows, `minibatch` the whole minibatch's sample count.
pub(crate) fn shard_gradient(
    model: &ActorCritic,
    input: &PolicyInput,
    rows: &LossRows,
    minibatch: usize,
    ppo: &PpoConfig,
    device: &Device,
) -> Result<ShardGradient, TrainError> {
    let out = model.forward(input)?;
    let terms = ppo_loss_share(rows.ppo_inputs(out, device)?, ppo, minibatch);
    let grads = GradientsParams::from_grads(terms.loss.backward(), model);
    let scalar = |t: Tensor<1>| {
        t.into_data()
            .try_into_vec::<f32>()
            .ok()
            .and_then(|v| v.first().copied())
            .unwrap_or(f32::NAN)
    };
    Ok(ShardGradient {
        grads: params::gradient_values(model, &grads),
        terms: [
            scalar(terms.policy_loss),
            scalar(terms.value_loss),
            scalar(terms.entropy),
            scalar(terms.approx_kl),
            scalar(terms.clip_frac),
        ],
    })
}

/// A helper's side: its own policy and formula store, computing the shards it is sent.
pub struct ShardWorker {
    config: TrainConfig,
    model: Option<ActorCritic>,
    sizes: Vec<usize>,
    space: TaskSpace,
    parsed: HashMap<String, Formula>,
    device: Device,
}

impl ShardWorker {
    /// A helper for the run `config` (the trainer's resolved config), on the CPU backend.
    pub fn new(config: &TrainConfig) -> Result<ShardWorker, TrainError> {
        config.validate()?;
        let config = config.clone().resolved();
        let device = Device::flex().autodiff();
        let model = config.policy_config()?.init(&device)?;
        let sizes = parameters(&model).iter().map(Vec::len).collect();
        Ok(ShardWorker {
            space: TaskSpace::new(&config)?,
            config,
            model: Some(model),
            sizes,
            parsed: HashMap::new(),
            device,
        })
    }

    /// Computes the shard `request` (the bytes of `encode_request`) holds, with the
    /// parameters it carries; returns the answer's bytes (a `ShardGradient`).
    pub fn compute(&mut self, request: &[u8]) -> Result<Vec<u8>, TrainError> {
        let (params, s) = decode_request(request, &self.sizes)?;
        let model = self
            .model
            .take()
            .ok_or_else(|| TrainError::Device("a helper lost its policy".to_owned()))?;
        let model = model.map(&mut ReplaceValues {
            values: params.into_iter(),
            device: self.device.clone(),
            require_grad: true,
        });
        let result = self.gradient(&model, &s);
        self.model = Some(model);
        result.map(|g| g.encode())
    }

    fn gradient(
        &mut self,
        model: &ActorCritic,
        s: &ShardSamples,
    ) -> Result<ShardGradient, TrainError> {
        let policy = self.config.policy_config()?;
        check_fits(s, &policy)?;
        let mut distinct = Vec::with_capacity(s.formulas.len());
        for text in &s.formulas {
            let f = match self.parsed.get(text) {
                Some(&f) => f,
                None => {
                    let f = self.space.store.parse_prefix(text).map_err(|e| {
                        TrainError::Formula(format!("a shard's formula `{text}`: {e}"))
                    })?;
                    self.parsed.insert(text.clone(), f);
                    f
                }
            };
            distinct.push(f);
        }
        let formulas: Vec<Formula> = s.formula_of.iter().map(|&i| distinct[i]).collect();
        let batch = HostBatch {
            obs: if s.pixels.is_empty() {
                HostObs::State(&s.states, s.obs_len)
            } else {
                HostObs::Pixels(&s.pixels)
            },
            specs: &s.specs,
            next: &s.next,
            formulas: &formulas,
        };
        let input = self.space.input(&batch, policy.max_symbols, &self.device)?;
        shard_gradient(
            model,
            &input,
            &s.rows,
            s.minibatch,
            &self.config.ppo,
            &self.device,
        )
    }
}

/// Fails unless the samples `s` fit the policy `policy` reads and acts with: their observation
/// length, their actions' kind, width and range, and at least one sample with a formula.
fn check_fits(s: &ShardSamples, policy: &PolicyConfig) -> Result<(), TrainError> {
    let mismatch = |what: String| Err(TrainError::Mismatch(format!("a shard's request: {what}")));
    let obs_len = match policy.observation {
        ObservationConfig::Pixels => OBS_HEIGHT * OBS_WIDTH * OBS_CHANNELS,
        ObservationConfig::State { len } => len,
    };
    if s.obs_len != obs_len
        || s.pixels.is_empty() != matches!(policy.observation, ObservationConfig::State { .. })
    {
        return mismatch(format!(
            "observations of {} values for a policy that reads {obs_len}",
            s.obs_len
        ));
    }
    if s.len() == 0 || s.formulas.is_empty() {
        return mismatch("no samples".to_owned());
    }
    match policy.action {
        ActionHead::Categorical { n } => {
            if s.rows.action_dim != 0 || s.rows.actions.iter().any(|&a| a as usize >= n) {
                return mismatch(format!("actions outside the policy's {n} discrete ones"));
            }
        }
        ActionHead::Gaussian { dim, .. } => {
            if s.rows.action_dim != dim {
                return mismatch(format!(
                    "{}-wide actions for a policy of {dim}",
                    s.rows.action_dim
                ));
            }
        }
    }
    Ok(())
}

/// `len` samples split into at most `shards` contiguous, non-empty parts whose sizes differ by
/// at most one (the first ones larger).
pub(crate) fn split(len: usize, shards: usize) -> Vec<std::ops::Range<usize>> {
    let parts = shards.clamp(1, len.max(1));
    let (base, extra) = (len / parts, len % parts);
    let mut start = 0;
    (0..parts)
        .map(|k| {
            let end = start + base + usize::from(k < extra);
            let range = start..end;
            start = end;
            range
        })
        .filter(|r| !r.is_empty())
        .collect()
}

#[cfg(test)]
mod threads;
mod wire;

#[cfg(test)]
pub(crate) use threads::ThreadPool;
use wire::decode_request;
pub(crate) use wire::encode_request;
