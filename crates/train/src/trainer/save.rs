//! Saving a trainer and resuming one: [`Trainer::checkpoint`] writes the whole training state
//! in the checkpoint format (`checkpoint.rs`), [`Trainer::from_checkpoint`] resumes from it and
//! [`Trainer::from_policy`] builds an evaluating trainer from a policy file or checkpoint.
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

use burn::module::Module;
use burn::tensor::Device;

use super::Trainer;
use crate::TrainError;
use crate::adam::Adam;
use crate::checkpoint::{Parts, RngState, TrainerState, decode, encode, read_config, read_state};
use crate::weights::{load_weights, weights_bytes};

impl Trainer {
    /// The whole training state as bytes (the layout: [`crate::checkpoint`]); every tensor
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
