//! The trainer's shared formula store and the host → tensor batches the policy reads.
//!
//! Each [`TaskEnv`] interns its formulas in its own store; the GNN batches graphs from one
//! store. [`TaskSpace`] holds that one store and remembers, per environment slot, which shared
//! formula each environment formula is, so a step costs one hash lookup per environment
//! ([`Store::import`] runs once per new formula).

use std::collections::HashMap;

use burn::tensor::Device;
use siams_env::TaskEnv;
use siams_ltl::graph::Vocabulary;
use siams_ltl::{Formula, Store};
use siams_policy::{GraphBatch, Obs, PolicyInput, onehot_next, spec_tensor};
use siams_spec::SPEC_DIM;

use crate::{TrainConfig, TrainError};

/// Which group of environments a slot belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pool {
    /// The training batch.
    Train,
    /// The test and evaluation environments.
    Test,
}

/// The shared store, the GNN vocabulary, and the per-slot formula translation cache.
pub struct TaskSpace {
    /// The one store every formula the policy reads lives in.
    pub store: Store,
    /// The GNN's vocabulary over the scenario's propositions.
    pub vocab: Vocabulary,
    cache: HashMap<(Pool, usize, Formula), Formula>,
}

impl TaskSpace {
    /// An empty store with `config`'s scenario vocabulary.
    pub fn new(config: &TrainConfig) -> Result<Self, TrainError> {
        let mut store = Store::new();
        let vocab = config.vocabulary(&mut store)?;
        Ok(TaskSpace {
            store,
            vocab,
            cache: HashMap::new(),
        })
    }

    /// The shared formula of `env`'s formula `f` (slot `slot` of `pool`).
    pub fn shared(
        &mut self,
        pool: Pool,
        slot: usize,
        env: &TaskEnv,
        f: Formula,
    ) -> Result<Formula, TrainError> {
        if let Some(&g) = self.cache.get(&(pool, slot, f)) {
            return Ok(g);
        }
        let g = self
            .store
            .import(env.store(), f)
            .map_err(|e| TrainError::Formula(e.to_string()))?;
        self.cache.insert((pool, slot, f), g);
        Ok(g)
    }

    /// Forgets the translations of `pool`'s slots (their environments were replaced).
    pub fn forget(&mut self, pool: Pool) {
        self.cache.retain(|(p, _, _), _| *p != pool);
    }
}

/// Observation rows on the host.
#[derive(Clone, Copy, Debug)]
pub enum HostObs<'a> {
    /// RGB8 frames, `PIXELS_LEN` bytes each.
    Pixels(&'a [u8]),
    /// State rows of `len` floats.
    State(&'a [f32], usize),
}

/// A batch on the host, ready to upload.
pub struct HostBatch<'a> {
    /// The observations, one row per sample.
    pub obs: HostObs<'a>,
    /// The next symbol's spec vector per sample.
    pub specs: &'a [[f32; SPEC_DIM]],
    /// The next symbol's index per sample.
    pub next: &'a [Option<usize>],
    /// The progressed task formula per sample, in [`TaskSpace::store`].
    pub formulas: &'a [Formula],
}

impl TaskSpace {
    /// Uploads `batch` to `device` as the policy's input.
    pub fn input(
        &self,
        batch: &HostBatch<'_>,
        max_symbols: usize,
        device: &Device,
    ) -> Result<PolicyInput, TrainError> {
        let b = batch.formulas.len();
        let obs = match batch.obs {
            HostObs::Pixels(frames) => Obs::pixels_from_rgb8(
                frames,
                b,
                siams_policy::input::OBS_HEIGHT,
                siams_policy::input::OBS_WIDTH,
                device,
            )?,
            HostObs::State(rows, len) => Obs::state_from_rows(rows, b, len, device)?,
        };
        Ok(PolicyInput {
            obs,
            spec: spec_tensor(batch.specs, device)?,
            next_symbol: onehot_next(batch.next, max_symbols, device)?,
            tasks: GraphBatch::build(&self.store, &self.vocab, batch.formulas, device)?,
        })
    }
}
