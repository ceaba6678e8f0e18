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

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use siams_ltl::{Formula, Store};
use siams_policy::input::{OBS_CHANNELS, OBS_HEIGHT, OBS_WIDTH};
use siams_policy::{
    ActionHead, Actions, ActorCritic, ObservationConfig, PolicyConfig, PolicyInput, PolicyOutput,
};
use siams_spec::SPEC_DIM;

use crate::batch::{HostBatch, HostObs, TaskSpace};
use crate::bytes::{Reader, Writer};
use crate::loss::{PpoInputs, ppo_loss_share};
use crate::params::{ReplaceValues, parameters};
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
        struct Register<'a> {
            grads: std::vec::IntoIter<Option<Vec<f32>>>,
            out: GradientsParams,
            device: &'a Device,
        }
        impl ModuleVisitor for Register<'_> {
            fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
                if let Some(Some(values)) = self.grads.next() {
                    let data = TensorData::new(values, param.lazy_shape());
                    self.out
                        .register::<D>(param.id, Tensor::from_data(data, self.device));
                }
            }
        }
        let mut register = Register {
            grads: self.grads.into_iter(),
            out: GradientsParams::new(),
            device,
        };
        model.visit(&mut register);
        register.out
    }

    /// The answer's bytes.
    fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.count(self.grads.len());
        for g in &self.grads {
            match g {
                None => w.u64(u64::MAX),
                Some(values) => {
                    w.count(values.len());
                    w.floats(values);
                }
            }
        }
        w.floats(&self.terms);
        w.0
    }

    /// Reads [`ShardGradient::encode`]'s bytes for a policy of `params` parameters.
    pub fn decode(bytes: &[u8], params: usize) -> Result<ShardGradient, TrainError> {
        let mut r = Reader::new(bytes, "a shard's gradient");
        let count = r.count(params)?;
        let mut grads = Vec::with_capacity(count);
        for _ in 0..count {
            let n = r.u64()?;
            grads.push(if n == u64::MAX {
                None
            } else {
                let n = usize::try_from(n).unwrap_or(usize::MAX);
                Some(r.floats(n)?)
            });
        }
        let t = r.floats(5)?;
        r.finish()?;
        Ok(ShardGradient {
            grads,
            terms: [t[0], t[1], t[2], t[3], t[4]],
        })
    }
}

/// A request's bytes: the parameters (from [`parameters`]) and the shard's samples.
pub(crate) fn encode_request(params: &[Vec<f32>], s: &ShardSamples) -> Vec<u8> {
    let mut w = Writer::default();
    w.count(params.len());
    for p in params {
        w.count(p.len());
        w.floats(p);
    }
    let n = s.len();
    w.count(n);
    w.count(s.minibatch);
    w.count(s.obs_len);
    w.u64(u64::from(!s.pixels.is_empty()));
    if s.pixels.is_empty() {
        w.floats(&s.states);
    } else {
        w.0.extend_from_slice(&s.pixels);
    }
    w.floats(s.specs.as_flattened());
    for next in &s.next {
        w.u64(next.map_or(u64::MAX, |i| i as u64));
    }
    w.count(s.formulas.len());
    for text in &s.formulas {
        w.count(text.len());
        w.0.extend_from_slice(text.as_bytes());
    }
    for &f in &s.formula_of {
        w.count(f);
    }
    let r = &s.rows;
    w.count(r.action_dim);
    if r.action_dim == 0 {
        for &a in &r.actions {
            w.u64(u64::from(a));
        }
    } else {
        w.floats(&r.continuous);
    }
    for rows in [&r.old_log_prob, &r.old_value, &r.advantages, &r.returns] {
        w.floats(rows);
    }
    w.0
}

/// Reads `encode_request`'s bytes (`params` parameters expected, each at most its size in
/// `sizes`).
fn decode_request(
    bytes: &[u8],
    sizes: &[usize],
) -> Result<(Vec<Vec<f32>>, ShardSamples), TrainError> {
    let mut r = Reader::new(bytes, "a shard's request");
    let count = r.count(sizes.len())?;
    if count != sizes.len() {
        return Err(TrainError::Mismatch(format!(
            "a shard's request has {count} parameters, the policy {}",
            sizes.len()
        )));
    }
    let mut params = Vec::with_capacity(count);
    for &size in sizes {
        let n = r.count(size)?;
        if n != size {
            return Err(TrainError::Mismatch(format!(
                "a shard's request gives a parameter {n} values where the policy has {size}"
            )));
        }
        params.push(r.floats(n)?);
    }
    let n = r.count(crate::MAX_BATCH)?;
    let minibatch = r.count(crate::MAX_BATCH)?;
    let obs_len = r.count(1 << 24)?;
    let pixels = r.u64()? != 0;
    let values = n
        .checked_mul(obs_len)
        .ok_or_else(|| TrainError::Corrupted("a shard's request is too large".to_owned()))?;
    let mut s = ShardSamples {
        obs_len,
        minibatch,
        ..ShardSamples::default()
    };
    if pixels {
        s.pixels = r.take(values)?.to_vec();
    } else {
        s.states = r.floats(values)?;
    }
    s.specs = r
        .floats(n * SPEC_DIM)?
        .chunks_exact(SPEC_DIM)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect();
    for _ in 0..n {
        let v = r.u64()?;
        s.next
            .push((v != u64::MAX).then(|| usize::try_from(v).unwrap_or(usize::MAX)));
    }
    let distinct = r.count(n)?;
    for _ in 0..distinct {
        let len = r.count(1 << 20)?;
        let text = std::str::from_utf8(r.take(len)?)
            .map_err(|_| TrainError::Corrupted("a shard's formula is not UTF-8".to_owned()))?;
        s.formulas.push(text.to_owned());
    }
    for _ in 0..n {
        let f = r.count(distinct.saturating_sub(1))?;
        s.formula_of.push(f);
    }
    let rows = &mut s.rows;
    rows.action_dim = r.count(1 << 16)?;
    if rows.action_dim == 0 {
        for _ in 0..n {
            rows.actions
                .push(u32::try_from(r.u64()?).unwrap_or(u32::MAX));
        }
    } else {
        rows.continuous = r.floats(n * rows.action_dim)?;
    }
    rows.old_log_prob = r.floats(n)?;
    rows.old_value = r.floats(n)?;
    rows.advantages = r.floats(n)?;
    rows.returns = r.floats(n)?;
    r.finish()?;
    Ok((params, s))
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
    struct Read<'a>(&'a GradientsParams, Vec<Option<Vec<f32>>>);
    impl ModuleVisitor for Read<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let g = self.0.get::<D>(param.id);
            self.1
                .push(g.map(|g| g.into_data().try_into_vec::<f32>().unwrap_or_default()));
        }
    }
    let mut read = Read(&grads, Vec::new());
    model.visit(&mut read);
    let scalar = |t: Tensor<1>| {
        t.into_data()
            .try_into_vec::<f32>()
            .ok()
            .and_then(|v| v.first().copied())
            .unwrap_or(f32::NAN)
    };
    Ok(ShardGradient {
        grads: read.1,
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
pub(crate) use threads::ThreadPool;

/// A pool of helper threads, each with its own [`ShardWorker`], for the tests: they show that
/// helpers sent bytes compute what the trainer computes. It is not used for training: burn
/// 0.22.1's autodiff registers every operation (and starts and cleans up every backward pass)
/// under one process-wide lock (`GraphMutexClient::graph`), so threads of one process building
/// graphs at once contend for it (measured on `state`, 2 cores: 3.4–3.8 s with a helper thread
/// against 2.8–3.5 s without, 0.7–0.9 s of system time against 0.05).
#[cfg(test)]
mod threads {
    use std::panic::{self, AssertUnwindSafe};
    use std::sync::mpsc::{Sender, channel};
    use std::sync::{Arc, Mutex};
    use std::task::{Poll, Waker};
    use std::thread;

    use super::{ShardFuture, ShardPool, ShardWorker};
    use crate::{TrainConfig, TrainError};

    /// A helper's answer (see [`ShardFuture`]).
    type Answer = Result<Vec<u8>, String>;

    /// An answer slot shared by a helper thread and the future awaiting it: the answer once
    /// there is one, and the waker of the future waiting for it.
    #[derive(Default)]
    struct Slot(Mutex<(Option<Answer>, Option<Waker>)>);

    type Job = (Vec<u8>, Arc<Slot>);

    /// Helper threads computing shards (see the module docs).
    pub struct ThreadPool {
        senders: Vec<Sender<Job>>,
    }

    impl ThreadPool {
        /// `helpers` threads for the run `config`.
        pub fn new(config: &TrainConfig, helpers: usize) -> Result<ThreadPool, TrainError> {
            let mut senders = Vec::with_capacity(helpers);
            for k in 0..helpers {
                let mut worker = ShardWorker::new(config)?;
                let (send, receive) = channel::<Job>();
                thread::Builder::new()
                    .name(format!("siams-shard-{}", k + 1))
                    .spawn(move || {
                        for (request, slot) in receive {
                            // A panic is an answer too, so the trainer never waits forever.
                            let answer = panic::catch_unwind(AssertUnwindSafe(|| {
                                worker.compute(&request).map_err(|e| e.to_string())
                            }))
                            .unwrap_or_else(|_| Err(format!("shard helper {} panicked", k + 1)));
                            let mut guard = slot.0.lock().unwrap_or_else(|e| e.into_inner());
                            guard.0 = Some(answer);
                            if let Some(waker) = guard.1.take() {
                                waker.wake();
                            }
                        }
                    })
                    .map_err(|e| TrainError::Device(format!("no helper thread: {e}")))?;
                senders.push(send);
            }
            Ok(ThreadPool { senders })
        }
    }

    impl ShardPool for ThreadPool {
        fn helpers(&self) -> usize {
            self.senders.len()
        }

        fn compute(&self, helper: usize, request: Vec<u8>) -> ShardFuture {
            let slot = Arc::new(Slot::default());
            let sent = self
                .senders
                .get(helper)
                .map(|s| s.send((request, slot.clone())).is_ok())
                .unwrap_or(false);
            Box::pin(std::future::poll_fn(move |cx| {
                if !sent {
                    return Poll::Ready(Err(format!("shard helper {helper} has stopped")));
                }
                let mut guard = slot.0.lock().unwrap_or_else(|e| e.into_inner());
                match guard.0.take() {
                    Some(answer) => Poll::Ready(answer),
                    None => {
                        guard.1 = Some(cx.waker().clone());
                        Poll::Pending
                    }
                }
            }))
        }
    }
}
