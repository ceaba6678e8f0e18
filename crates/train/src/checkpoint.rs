//! Checkpoints: a versioned container for resuming a run or evaluating its policy.
//!
//! ```text
//! offset  size  field
//! 0       8     magic  b"SIAMSCKP"
//! 8       4     format version (u32 LE), CHECKPOINT_VERSION
//! 12      8     payload length (u64 LE)
//! 20      8     FNV-1a 64 checksum of the payload (u64 LE)
//! 28      …     payload: sections, each a 4-byte tag, a u64 LE length and the bytes:
//!               CONF  the TrainConfig as JSON
//!               STAT  counters, curriculum state and the RNG position as JSON
//!               MODL  the model's weights: burn's ModuleRecord (burnpack bytes)
//!               OPTM  Adam's state (crate::adam: step count, moments by ParamId)
//! ```
//!
//! burn 0.22.1 replaced the generic recorders (`BinBytesRecorder`, …) with one non-generic
//! record per kind in the burnpack format: `Module::into_record()` /
//! `ModuleRecord::{into_bytes, from_bytes}` / `Module::try_load_record`. Module records keep
//! each parameter's `ParamId`, which is what Adam's state is keyed by, so a loaded optimizer
//! finds its moments. Version 1 stored burn's `OptimizerRecord` instead, which only a
//! synchronous read can produce. Version 2 policies may have read the `features` observation,
//! which leaked the next symbol's detectable area; version 3 has the `state` observation and
//! the config's `scenario` alone (no `env`).
//!
//! Resuming restores the weights, Adam, the counters, the curriculum and the trainer's RNG
//! exactly. Environment episodes in flight are not saved: the resumed run starts fresh
//! episodes whose seeds follow `(seed, updates)`, so a resumed run is deterministic but not
//! identical to one that never stopped.
//!
//! Every read of tensor data is async, so a run on WebGPU in the browser can save too: the
//! weights are read in one transaction into a copy of the policy on `Device::flex()`, whose
//! `into_record` is then a memory copy.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device, Tensor, TensorData, Transaction};

use siams_policy::ActorCritic;

use crate::adam::Adam;
use crate::rollout::floats_of;

use crate::trainer::{RngState, TrainerState};
use crate::{TrainConfig, TrainError, Trainer};

/// The magic bytes every checkpoint starts with.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"SIAMSCKP";
/// The container format this build writes and reads.
pub const CHECKPOINT_VERSION: u32 = 3;
const HEADER_LEN: usize = 28;
const SECTIONS: [&[u8; 4]; 4] = [b"CONF", b"STAT", b"MODL", b"OPTM"];

/// Why an older format version can no longer be read.
fn retired_because(version: u32) -> &'static str {
    match version {
        1 => ": version 1 stored an optimizer record only a synchronous read can write",
        2 => {
            ": version 2 policies may have been trained on the removed `features` observation, \
             which held the next symbol's detectable area (a leak of the mapping specification)"
        }
        _ => "",
    }
}

/// FNV-1a, 64 bits.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The four sections' bytes, in [`SECTIONS`] order.
pub(crate) struct Parts {
    pub sections: [Vec<u8>; 4],
}

pub(crate) fn encode(parts: &Parts) -> Vec<u8> {
    let mut payload = Vec::new();
    for (tag, data) in SECTIONS.iter().zip(&parts.sections) {
        payload.extend_from_slice(*tag);
        payload.extend_from_slice(&(data.len() as u64).to_le_bytes());
        payload.extend_from_slice(data);
    }
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(CHECKPOINT_MAGIC);
    out.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    u64::from_le_bytes(b)
}

pub(crate) fn decode(bytes: &[u8]) -> Result<Parts, TrainError> {
    if bytes.len() < CHECKPOINT_MAGIC.len() || &bytes[..8] != CHECKPOINT_MAGIC {
        return Err(TrainError::NotACheckpoint);
    }
    if bytes.len() < HEADER_LEN {
        return Err(TrainError::Truncated {
            expected: HEADER_LEN as u64,
            got: bytes.len() as u64,
        });
    }
    let mut v = [0u8; 4];
    v.copy_from_slice(&bytes[8..12]);
    let version = u32::from_le_bytes(v);
    if version != CHECKPOINT_VERSION {
        return Err(TrainError::UnsupportedVersion {
            found: version,
            supported: CHECKPOINT_VERSION,
            reason: retired_because(version),
        });
    }
    let len = u64_at(bytes, 12);
    let have = (bytes.len() - HEADER_LEN) as u64;
    if have < len {
        return Err(TrainError::Truncated {
            expected: HEADER_LEN as u64 + len,
            got: bytes.len() as u64,
        });
    }
    if have > len {
        return Err(TrainError::Corrupted(format!(
            "{} bytes follow the end of the checkpoint",
            have - len
        )));
    }
    let payload = &bytes[HEADER_LEN..];
    if checksum(payload) != u64_at(bytes, 20) {
        return Err(TrainError::Corrupted(
            "the checksum does not match: the file was altered after it was written".into(),
        ));
    }
    let mut sections: [Vec<u8>; 4] = Default::default();
    let mut at = 0usize;
    for (k, tag) in SECTIONS.iter().enumerate() {
        if payload.len() < at + 12 {
            return Err(TrainError::Corrupted(format!(
                "section `{}` is missing",
                String::from_utf8_lossy(*tag)
            )));
        }
        if &payload[at..at + 4] != *tag {
            return Err(TrainError::Corrupted(format!(
                "expected section `{}`, found `{}`",
                String::from_utf8_lossy(*tag),
                String::from_utf8_lossy(&payload[at..at + 4])
            )));
        }
        let n = u64_at(payload, at + 4);
        at += 12;
        let end = usize::try_from(n)
            .ok()
            .and_then(|n| at.checked_add(n))
            .filter(|&end| end <= payload.len())
            .ok_or_else(|| {
                TrainError::Corrupted(format!(
                    "section `{}` runs past the end",
                    String::from_utf8_lossy(*tag)
                ))
            })?;
        sections[k] = payload[at..end].to_vec();
        at = end;
    }
    if at != payload.len() {
        return Err(TrainError::Corrupted(
            "unexpected bytes after the last section".into(),
        ));
    }
    Ok(Parts { sections })
}

impl Trainer {
    /// The whole training state as bytes (see the module docs for the layout); every tensor
    /// read is async.
    pub async fn checkpoint(&self) -> Result<Vec<u8>, TrainError> {
        let config = serde_json::to_vec(&self.config)
            .map_err(|e| TrainError::Corrupted(format!("config does not serialise: {e}")))?;
        let state = TrainerState {
            updates: self.updates,
            env_steps: self.env_steps,
            curriculum: self.curriculum.clone(),
            rng: RngState::of(&self.rng),
        };
        let state = serde_json::to_vec(&state)
            .map_err(|e| TrainError::Corrupted(format!("state does not serialise: {e}")))?;
        let model = weights_bytes(&self.model.valid()).await?;
        let optim = self.optim.state().await?;
        Ok(encode(&Parts {
            sections: [config, state, model, optim],
        }))
    }

    /// [`Trainer::checkpoint`], blocking on the future (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn checkpoint_blocking(&self) -> Result<Vec<u8>, TrainError> {
        crate::block_on(self.checkpoint())
    }

    /// Rebuilds a trainer from [`Trainer::checkpoint`]'s bytes; training continues from its
    /// counters, curriculum, weights and optimizer state. Any defect is an error saying what
    /// is wrong (never a panic).
    pub fn from_checkpoint(bytes: &[u8]) -> Result<Trainer, TrainError> {
        Trainer::from_checkpoint_on(bytes, Device::flex())
    }

    /// [`Trainer::from_checkpoint`] training on `device` (without autodiff; see
    /// [`Trainer::new_on`]).
    pub fn from_checkpoint_on(bytes: &[u8], device: Device) -> Result<Trainer, TrainError> {
        let Parts { sections } = decode(bytes)?;
        let [config, state, model, optim] = sections;
        let config = read_config(&config)?;
        let state: TrainerState = serde_json::from_slice(&state)
            .map_err(|e| TrainError::Corrupted(format!("the training state does not read: {e}")))?;
        let mut trainer = Trainer::build(config, 0, device)?;
        trainer.model = load_weights(trainer.model.clone(), model, &trainer.config)?;
        trainer.optim = Adam::load(
            trainer.config.ppo.adam_eps,
            &optim,
            &trainer.model,
            &trainer.device,
        )?;
        let max_level = trainer.curriculum.max_level;
        let c = &state.curriculum;
        if c.kind != trainer.config.curriculum
            || c.max_level != max_level
            || !(1..=max_level).contains(&c.level)
        {
            return Err(TrainError::Mismatch(format!(
                "the curriculum state ({:?}, level {} of {}) does not fit the configuration \
                 ({:?}, {} levels)",
                c.kind, c.level, c.max_level, trainer.config.curriculum, max_level
            )));
        }
        trainer.updates = state.updates;
        trainer.env_steps = state.env_steps;
        trainer.curriculum = state.curriculum;
        trainer.rng = state.rng.restore();
        trainer.reseed_envs()?;
        Ok(trainer)
    }

    /// Writes [`Trainer::checkpoint`] to `path` (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<(), TrainError> {
        let path = path.as_ref();
        let bytes = self.checkpoint_blocking()?;
        std::fs::write(path, bytes).map_err(|e| TrainError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a checkpoint file written by [`Trainer::save`] (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Trainer, TrainError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| TrainError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Trainer::from_checkpoint(&bytes)
    }
}

/// The configuration section of a checkpoint.
pub(crate) fn read_config(bytes: &[u8]) -> Result<TrainConfig, TrainError> {
    serde_json::from_slice(bytes)
        .map_err(|e| TrainError::Corrupted(format!("the configuration does not read: {e}")))
}

/// `model` with the weights section `bytes` loaded (a mismatch names `config`'s policy).
pub(crate) fn load_weights(
    model: ActorCritic,
    bytes: Vec<u8>,
    config: &TrainConfig,
) -> Result<ActorCritic, TrainError> {
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes))
        .map_err(|e| TrainError::Corrupted(format!("the weights do not read: {e}")))?;
    model.try_load_record(record).map_err(|e| {
        TrainError::Mismatch(format!(
            "the weights do not fit a {:?} policy with {:?} observations: {e}",
            config.method, config.obs
        ))
    })
}

/// The burnpack bytes of `model`'s weights, read from any device in one async transaction.
pub(crate) async fn weights_bytes(
    model: &siams_policy::ActorCritic,
) -> Result<Vec<u8>, TrainError> {
    struct Collect(Vec<Tensor<1>>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let t = param.val();
            let n = t.shape().num_elements();
            self.0.push(t.reshape([n]));
        }
    }
    /// Replaces each parameter, in visiting order, by the values read, on flex.
    struct Rebuild(std::vec::IntoIter<Vec<f32>>, Device);
    impl ModuleMapper for Rebuild {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let (id, tensor, mapper) = param.consume();
            let shape = tensor.shape();
            let values = self.0.next().unwrap_or_default();
            let copy = Tensor::from_data(TensorData::new(values, shape), &self.1);
            Param::from_mapped_value(id, copy, mapper)
        }
    }
    let mut collect = Collect(Vec::new());
    model.visit(&mut collect);
    let mut tx = Transaction::default();
    for t in collect.0 {
        tx = tx.register(t);
    }
    let values = tx
        .execute_async()
        .await
        .map_err(TrainError::device)?
        .into_iter()
        .map(floats_of)
        .collect::<Result<Vec<_>, _>>()?;
    let copy = model
        .clone()
        .map(&mut Rebuild(values.into_iter(), Device::flex()));
    copy.into_record()
        .into_bytes()
        .map(|b| b.to_vec())
        .map_err(|e| TrainError::Corrupted(format!("weights do not serialise: {e}")))
}
