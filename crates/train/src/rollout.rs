//! The rollout buffer (CleanRL's explicit `(steps, envs)` arrays) and async reads of what the
//! policy sampled.
//!
//! Sample `(t, e)` is row `t · envs + e` of every buffer. Observations are stored as the
//! environments wrote them (RGB8 bytes or feature floats) and uploaded per minibatch.

use burn::tensor::{Tensor, TensorData, Transaction};
use siams_env::Action;
use siams_ltl::Formula;
use siams_policy::Actions;
use siams_spec::SPEC_DIM;

use crate::TrainError;
use crate::batch::{HostBatch, HostObs};

/// Actions read back to the host.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum HostActions {
    /// One index per row.
    Discrete(Vec<u32>),
    /// `dim` floats per row (unclipped, as sampled).
    Continuous(Vec<f32>, usize),
}

impl HostActions {
    /// Row `row` as an environment action (continuous actions are *not* clipped here).
    pub fn action(&self, row: usize) -> Action {
        match self {
            HostActions::Discrete(a) => Action::Discrete(a[row]),
            HostActions::Continuous(v, dim) => {
                let mut a = [0.0f32; 3];
                for (k, x) in v[row * dim..(row + 1) * dim].iter().take(3).enumerate() {
                    a[k] = *x;
                }
                Action::Continuous(a)
            }
        }
    }
}

/// Reads `actions` and the `[B]` float tensors `extra` in one async transaction.
pub(crate) async fn read_batch(
    actions: Actions,
    extra: Vec<Tensor<1>>,
) -> Result<(HostActions, Vec<Vec<f32>>), TrainError> {
    let mut tx = Transaction::default();
    let dim = match &actions {
        Actions::Discrete(t) => {
            tx = tx.register(t.clone());
            None
        }
        Actions::Continuous(t) => {
            let dim = t.dims()[1];
            tx = tx.register(t.clone());
            Some(dim)
        }
    };
    for t in extra {
        tx = tx.register(t);
    }
    let mut data = tx.execute_async().await.map_err(TrainError::device)?;
    if data.is_empty() {
        return Err(TrainError::Device(
            "the transaction returned no data".into(),
        ));
    }
    let floats = data
        .split_off(1)
        .into_iter()
        .map(floats_of)
        .collect::<Result<Vec<_>, _>>()?;
    let first = data.remove(0);
    let actions = match dim {
        None => HostActions::Discrete(
            first
                .try_into_vec_as::<i64>()
                .map_err(|e| TrainError::Device(format!("{e:?}")))?
                .into_iter()
                .map(|a| a.max(0) as u32)
                .collect(),
        ),
        Some(dim) => HostActions::Continuous(floats_of(first)?, dim),
    };
    Ok((actions, floats))
}

/// A tensor's data as `f32`s.
pub(crate) fn floats_of(data: TensorData) -> Result<Vec<f32>, TrainError> {
    data.try_into_vec_as::<f32>()
        .map_err(|e| TrainError::Device(format!("{e:?}")))
}

/// Reads `[1]`-shaped (or any) float tensors in one async transaction, each flattened.
pub(crate) async fn read_floats(tensors: Vec<Tensor<1>>) -> Result<Vec<Vec<f32>>, TrainError> {
    if tensors.is_empty() {
        return Ok(Vec::new());
    }
    let mut tx = Transaction::default();
    for t in tensors {
        tx = tx.register(t);
    }
    tx.execute_async()
        .await
        .map_err(TrainError::device)?
        .into_iter()
        .map(floats_of)
        .collect()
}

/// One rollout's samples, `(steps, envs)` row-major.
#[derive(Clone, Debug, Default)]
pub(crate) struct Rollout {
    pub steps: usize,
    pub envs: usize,
    /// Observation length per sample (bytes for pixels, floats for states).
    pub obs_len: usize,
    pub pixels: Vec<u8>,
    pub states: Vec<f32>,
    pub specs: Vec<[f32; SPEC_DIM]>,
    pub next: Vec<Option<usize>>,
    pub formulas: Vec<Formula>,
    pub actions: Vec<u32>,
    pub continuous: Vec<f32>,
    pub action_dim: usize,
    pub log_probs: Vec<f32>,
    pub values: Vec<f32>,
    pub rewards: Vec<f32>,
    pub dones: Vec<bool>,
    pub last_values: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
}

impl Rollout {
    /// Empties the buffers for a rollout of `steps × envs` samples.
    pub fn clear(&mut self, steps: usize, envs: usize, obs_len: usize, action_dim: usize) {
        self.steps = steps;
        self.envs = envs;
        self.obs_len = obs_len;
        self.action_dim = action_dim;
        for v in [
            &mut self.log_probs,
            &mut self.values,
            &mut self.rewards,
            &mut self.last_values,
            &mut self.advantages,
            &mut self.returns,
            &mut self.continuous,
            &mut self.states,
        ] {
            v.clear();
        }
        self.pixels.clear();
        self.specs.clear();
        self.next.clear();
        self.formulas.clear();
        self.actions.clear();
        self.dones.clear();
    }

    /// How many samples it holds.
    pub fn len(&self) -> usize {
        self.formulas.len()
    }

    /// The samples at `indices`, gathered into host buffers (`scratch` keeps the
    /// allocations between minibatches).
    pub fn gather<'a>(&self, indices: &[usize], scratch: &'a mut Gathered) -> HostBatch<'a> {
        scratch.pixels.clear();
        scratch.states.clear();
        scratch.specs.clear();
        scratch.next.clear();
        scratch.formulas.clear();
        let len = self.obs_len;
        for &i in indices {
            if self.pixels.is_empty() {
                scratch
                    .states
                    .extend_from_slice(&self.states[i * len..(i + 1) * len]);
            } else {
                scratch
                    .pixels
                    .extend_from_slice(&self.pixels[i * len..(i + 1) * len]);
            }
            scratch.specs.push(self.specs[i]);
            scratch.next.push(self.next[i]);
            scratch.formulas.push(self.formulas[i]);
        }
        HostBatch {
            obs: if self.pixels.is_empty() {
                HostObs::State(&scratch.states, len)
            } else {
                HostObs::Pixels(&scratch.pixels)
            },
            specs: &scratch.specs,
            next: &scratch.next,
            formulas: &scratch.formulas,
        }
    }
}

/// Reused host buffers of a gathered minibatch.
#[derive(Default)]
pub(crate) struct Gathered {
    pixels: Vec<u8>,
    states: Vec<f32>,
    specs: Vec<[f32; SPEC_DIM]>,
    next: Vec<Option<usize>>,
    formulas: Vec<Formula>,
}
