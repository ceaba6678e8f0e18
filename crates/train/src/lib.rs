//! siams-train — PPO with the SIAMS curriculum, evaluation, metrics and checkpoints.
//!
//! It owns training: [`PpoConfig`] and [`TrainConfig`] (LTL2Action's PPO defaults, the paper's
//! curriculum and test settings), rollouts in CleanRL's explicit `(steps, envs)` buffers,
//! GAE ([`gae`]), PPO's clipped losses ([`loss`]), global gradient-norm clipping as PyTorch's
//! `clip_grad_norm_` ([`clip`]), the symbol-number curriculum and its anti/none ablations with
//! their test history ([`curriculum`]), evaluation ([`evaluate`], [`Trainer::evaluate`]),
//! checkpoints ([`checkpoint`]) and the incremental, async [`Trainer`] that the page steps
//! between frames and the CLI drives with [`Trainer::step_blocking`].
//!
//! ```
//! use siams_env::ObsMode;
//! use siams_train::{PpoConfig, TestConfig, TrainConfig, Trainer};
//!
//! let config = TrainConfig {
//!     obs: ObsMode::State,
//!     ppo: PpoConfig { envs: 2, steps: 8, minibatch_size: 8, epochs: 1, ..PpoConfig::default() },
//!     test: TestConfig { episodes_per_task: 1, every_updates: 0, ..TestConfig::default() },
//!     ..TrainConfig::default()
//! };
//! let mut trainer = Trainer::new(config).unwrap();
//! let metrics = trainer.step_blocking().unwrap();
//! assert_eq!((metrics.update, metrics.env_steps, metrics.level), (1, 16, 1));
//! assert!(metrics.test_success.is_none()); // no test yet
//!
//! // Checkpoints resume where they left off; bad bytes are errors, not panics.
//! let bytes = trainer.checkpoint_blocking().unwrap();
//! let resumed = Trainer::from_checkpoint(&bytes).unwrap();
//! assert_eq!(resumed.updates(), 1);
//! assert!(Trainer::from_checkpoint(&bytes[..40]).is_err());
//! ```
//!
//! # Choices where the references differ or are silent
//!
//! - **Truncation** is treated like termination (no bootstrap), as LTL2Action and CleanRL.
//! - **Value loss**: torch-ac's `max((V − R)², (V_clip − R)²)` without CleanRL's ½, with
//!   coefficient 0.5 (LTL2Action).
//! - **Advantages** are not normalised by default (LTL2Action); `normalize_advantages` does it
//!   per minibatch as CleanRL.
//! - **Logged losses** are means over all minibatches of the update (torch-ac); CleanRL logs
//!   the last minibatch's.
//! - **Tests** sample actions (LTL2Action's evaluation); `test.greedy` takes the mode.
//!   Each test draws fresh episodes (starts and specs from a stream of its own, by test
//!   index), so promotion is never judged again and again on the same 20 starts and specs.
//!   Specs come from outside the held-out region ([`TrainConfig::holdout`]).
//! - **Tests of nav2** run a fresh sample of 24 tasks per tested level, drawn uniformly from
//!   all the tested levels' tasks ([`TestConfig::tasks_per_level`], [`TestSampling`]),
//!   instead of all 1,956 tasks: the project's deviation from the paper, for time; the
//!   sample's mean estimates the paper's mean over all of them without bias.
//! - **Anti-curriculum** tasks are drawn among the tasks at or above the level by the
//!   trainer, one episode ahead (the environment's own sampler only draws at or below).
//!
//! # burn 0.22.1, as used here
//!
//! - Async reads: `Tensor::into_data_async()` and `burn::tensor::Transaction::default()
//!   .register(t)….execute_async().await` (one read for many tensors; used for every read on
//!   the training path). `into_data`/`into_scalar` are sync.
//! - Inference copies: `Module::valid(&self)` returns the module without autodiff; its inputs
//!   live on `Device::flex()` (the autodiff device is `Device::flex().autodiff()`).
//! - Gradients: `GradientsParams` has no iterator; `get/remove/register::<D>(ParamId)` with a
//!   `ModuleVisitor` over the module give global-norm clipping ([`clip`]).
//! - Records: no generic recorders any more; `Module::into_record()`, `ModuleRecord::
//!   {into_bytes, from_bytes}` and `Module::try_load_record` (burnpack) ([`checkpoint`]).
//!   burn's `ModuleOptimizer` serialises Adam with synchronous reads, so the trainer has its
//!   own Adam ([`adam`]) whose moments it reads asynchronously.
//! - Devices: `Device` picks the backend at run time; [`Trainer::new_on`] takes any device
//!   (flex natively and as the browser's fallback, WebGPU in the page).

pub mod adam;
mod agent;
mod batch;
mod block;
mod bytes;
pub mod checkpoint;
pub mod clip;
mod config;
mod container;
pub mod curriculum;
mod embedding;
mod error;
mod eval;
pub mod gae;
pub mod json;
pub mod loss;
mod params;
pub mod policy;
mod rollout;
pub mod shards;
mod test_sample;
mod trainer;
mod value_map;
mod weights;

pub use agent::Agent;
pub use batch::{HostBatch, HostObs, Pool, TaskSpace};
#[cfg(not(target_arch = "wasm32"))]
pub use block::block_on;
pub use block::now_or_never;
pub use checkpoint::{CHECKPOINT_MAGIC, CHECKPOINT_VERSION, checkpoint_progress};
pub use config::{
    CONTINUOUS_ENTROPY_COEF, CurriculumKind, DISCRETE_ENTROPY_COEF, MAX_BATCH, MAX_ENVS,
    MAX_EPISODES_PER_TASK, MAX_EPOCHS, MAX_EVAL_EPISODES, MAX_PARALLEL, MAX_ROLLOUT_STEPS,
    MAX_SHARDS, MAX_TASKS_PER_LEVEL, MAX_THREADS, PpoConfig, TestConfig, TestSampling, TrainConfig,
    default_test_tasks_per_level,
};
pub use curriculum::{CurriculumState, TaskResult, TestRecord};
pub use embedding::{EMBED_STREAM, EmbedPoint, EmbedRollouts, spec_units};
pub use error::TrainError;
pub use eval::{
    EVAL_STREAM, EvalConfig, EvalRegion, EvalReport, SPEC_STREAM, TaskEval, check_eval, evaluate,
};
pub use policy::{
    EvalSummary, POLICY_MAGIC, POLICY_VERSION, PolicyAbout, PolicyParts, read_policy,
};
pub use shards::{ShardFuture, ShardPool, ShardWorker};
/// FNV-1a 64, the containers' checksum and `siams sweep`'s build identity (siams-render's, the
/// project's one).
pub use siams_render::checksum as fnv1a64;
pub use trainer::{TEST_STREAM, Trainer, UpdateMetrics};
pub use value_map::{MAX_VALUE_CELLS, ValueCell, ValueGrid, ValueMap};

#[cfg(test)]
mod policy_tests;
#[cfg(test)]
mod tests;
