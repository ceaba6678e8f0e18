//! Checkpoints: a versioned container for resuming a run or evaluating its policy.
//!
//! ```text
//! the container of crate::container, magic b"SIAMSCKP", version CHECKPOINT_VERSION:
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
//! identical to one that never stopped — unless the checkpoint was taken at one of
//! `TrainConfig::fresh_episodes_every`'s updates, where the run that never stopped starts the
//! same fresh episodes.
//!
//! Every read of tensor data is async, so a run on WebGPU in the browser can save too: the
//! weights are read in one transaction into a copy of the policy on `Device::flex()`, whose
//! `into_record` is then a memory copy (`weights.rs`, which the policy file shares).

use burn::tensor::Device;

use burn::module::Module;

use crate::adam::Adam;
use crate::container::{self, Format};
use crate::weights::{load_weights, weights_bytes};

use crate::trainer::{RngState, TrainerState};
use crate::{TrainConfig, TrainError, Trainer};

/// The magic bytes every checkpoint starts with.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"SIAMSCKP";
/// The container format this build writes and reads.
pub const CHECKPOINT_VERSION: u32 = 3;

/// A checkpoint's container: four sections, [`CHECKPOINT_VERSION`].
pub(crate) const CHECKPOINT: Format = Format {
    name: "checkpoint",
    magic: CHECKPOINT_MAGIC,
    version: CHECKPOINT_VERSION,
    tags: &[b"CONF", b"STAT", b"MODL", b"OPTM"],
    retired_because,
};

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

/// The four sections' bytes, in [`CHECKPOINT`]'s order.
pub(crate) struct Parts {
    pub sections: [Vec<u8>; 4],
}

pub(crate) fn encode(parts: &Parts) -> Vec<u8> {
    container::encode(&CHECKPOINT, &parts.sections)
}

pub(crate) fn decode(bytes: &[u8]) -> Result<Parts, TrainError> {
    let sections = container::decode(&CHECKPOINT, bytes)?
        .try_into()
        .map_err(|_| TrainError::Corrupted("a checkpoint has four sections".into()))?;
    Ok(Parts { sections })
}

/// The updates and environment steps a checkpoint was taken at, read without building its
/// trainer (what a sweep logs as the point a resumed run starts from).
pub fn checkpoint_progress(bytes: &[u8]) -> Result<(u64, u64), TrainError> {
    let [_, state, _, _] = decode(bytes)?.sections;
    let state = read_state(&state)?;
    Ok((state.updates, state.env_steps))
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
        let state = read_state(&state)?;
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

    /// A trainer holding the policy of a policy file or a checkpoint ([`crate::read_policy`])
    /// with a fresh optimizer and no counters: what evaluations run (`siams eval`).
    pub fn from_policy(bytes: &[u8]) -> Result<Trainer, TrainError> {
        Trainer::from_policy_on(bytes, Device::flex())
    }

    /// [`Trainer::from_policy`] on `device` (without autodiff; see [`Trainer::new_on`]).
    pub fn from_policy_on(bytes: &[u8], device: Device) -> Result<Trainer, TrainError> {
        let parts = crate::read_policy(bytes)?;
        let mut trainer = Trainer::build(parts.config, 0, device)?;
        trainer.model = load_weights(trainer.model.clone(), parts.weights, &trainer.config)?;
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
    crate::json::from_slice(bytes)
        .map_err(|e| TrainError::Corrupted(format!("the configuration does not read: {e}")))
}

/// The training-state section of a checkpoint (counters, curriculum, RNG).
pub(crate) fn read_state(bytes: &[u8]) -> Result<TrainerState, TrainError> {
    crate::json::from_slice(bytes)
        .map_err(|e| TrainError::Corrupted(format!("the training state does not read: {e}")))
}
