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
//! [`Trainer::checkpoint`](crate::Trainer::checkpoint) writes one and
//! [`Trainer::from_checkpoint`](crate::Trainer::from_checkpoint) resumes from one
//! (`trainer/save.rs`); this module is the format.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::container::{self, Format};
use crate::curriculum::CurriculumState;
use crate::{TrainConfig, TrainError};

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

/// The counters and RNG a checkpoint carries besides weights and the optimizer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrainerState {
    pub updates: u64,
    pub env_steps: u64,
    pub curriculum: CurriculumState,
    pub rng: RngState,
}

/// A ChaCha8 stream's exact position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RngState {
    pub seed: [u8; 32],
    pub stream: u64,
    pub word_pos_hi: u64,
    pub word_pos_lo: u64,
}

impl RngState {
    pub fn of(rng: &ChaCha8Rng) -> Self {
        let pos = rng.get_word_pos();
        RngState {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos_hi: (pos >> 64) as u64,
            word_pos_lo: pos as u64,
        }
    }

    pub fn restore(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos((u128::from(self.word_pos_hi) << 64) | u128::from(self.word_pos_lo));
        rng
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
