//! The incremental [`Trainer`]: one [`step`](Trainer::step) is one rollout, one PPO update
//! and, when due, one curriculum test.
//!
//! Every read of tensor data is async ([`Transaction::execute_async`]), so the page can await
//! `step()` in a worker or between animation frames; natively [`Trainer::step_blocking`]
//! drives the same future.
//!
//! # Determinism
//!
//! The same configuration gives the same checkpoint bytes (parameter ids are numbered in
//! module order, not drawn). The initial weights follow `seed` (burn's device RNG is seeded
//! with it just before the network is built and every parameter is materialised at once:
//! burn initialises lazily and its seed is process-global, so two trainers built concurrently
//! in one process may swap draws). Environment episodes follow `episode_seed(seed, env,
//! episode)`; action noise, minibatch shuffles and anti-curriculum task picks come from one
//! ChaCha8 stream seeded from `seed`; test `i` has its own stream, `episode_seed(seed ^
//! TEST_STREAM, TEST_INDEX_STREAM, i)`, so every test draws fresh starts, specs (outside the
//! held-out region) and, for nav2, a fresh sample of tasks (see [`TEST_STREAM`]).
//!
//! [`Transaction::execute_async`]: burn::tensor::Transaction::execute_async

use burn::module::Module;
use burn::tensor::Device;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use siams_env::{Env, Space, TaskSource, VecEnv, episode_seed};
use siams_policy::{ActorCritic, PolicyConfig};
use web_time::Instant;

use crate::adam::Adam;
use crate::batch::{Pool, TaskSpace};
use crate::curriculum::{CurriculumState, TaskResult};
use crate::eval::{Actor, EpisodeRunner, EvalConfig, EvalReport, curriculum_tasks, run_eval};
use crate::gae::explained_variance;
use crate::params::{Materialise, NumberParams};
use crate::rollout::{Gathered, Rollout};
use crate::shards::ShardPool;
use crate::{CurriculumKind, TrainConfig, TrainError};

mod collect;
mod curriculum_test;
mod save;
mod update;

use curriculum_test::check_test_size;

/// XORed into the run's seed for the curriculum tests' episode seeds and action noise, so
/// tests never replay training episodes.
pub const TEST_STREAM: u64 = 0x7E57_5EED_7E57_5EED;
/// The environment index of [`episode_seed`] whose episodes seed each test's own stream (its
/// episode index is the test's index).
const TEST_INDEX_STREAM: u64 = u64::MAX - 2;
/// The environment index of [`episode_seed`] that seeds the trainer's own RNG stream.
const RNG_STREAM: u64 = u64::MAX;
/// The environment index of [`episode_seed`] whose episodes seed a resumed run's batch.
const RESUME_STREAM: u64 = u64::MAX - 1;

/// What one [`Trainer::step`] did, with CleanRL's metric names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateMetrics {
    /// Updates done (this one included).
    pub update: u64,
    /// Environment steps done (this update's included).
    pub env_steps: u64,
    /// The curriculum level after this update (and its test, if one ran).
    pub level: usize,
    /// The mean success over the tested tasks at the latest test (`null` before the first).
    pub test_success: Option<f32>,
    /// Environment steps per second of this update's rollout and optimisation.
    pub sps: f32,
    /// The learning rate used.
    pub lr: f64,
    /// The clipped surrogate loss, averaged over the update's minibatches.
    pub policy_loss: f32,
    /// The value loss, averaged over the minibatches.
    pub value_loss: f32,
    /// The policy's entropy, averaged over the minibatches.
    pub entropy: f32,
    /// `mean((ratio − 1) − log ratio)`, averaged over the minibatches.
    pub approx_kl: f32,
    /// The fraction of samples whose ratio was clipped, averaged over the minibatches.
    pub clip_frac: f32,
    /// `1 − Var(R − V) / Var(R)` over the rollout (`null` when the returns do not vary).
    pub explained_variance: Option<f32>,
    /// The global gradient norm before clipping, averaged over the minibatches.
    pub grad_norm: f32,
    /// The mean return of the episodes that ended during the rollout (`null` if none did).
    pub episode_return: Option<f32>,
    /// Their success rate (`null` if none ended).
    pub episode_success: Option<f32>,
    /// How many episodes ended during the rollout.
    pub episodes: usize,
    /// Wall-clock seconds the rollout took (acting and stepping the environments).
    pub rollout_seconds: f64,
    /// Wall-clock seconds the PPO update took (all epochs and minibatches).
    pub update_seconds: f64,
    /// On updates that ran a test: every tested task's success.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tests: Option<Vec<TaskResult>>,
    /// On updates that ran a test: the wall-clock seconds it took (outside `sps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_seconds: Option<f64>,
}

/// PPO with a curriculum over one [`VecEnv`], stepped one update at a time.
pub struct Trainer {
    pub(crate) config: TrainConfig,
    policy_config: PolicyConfig,
    pub(crate) device: Device,
    infer_device: Device,
    pub(crate) model: ActorCritic,
    pub(crate) optim: Adam,
    envs: VecEnv,
    action_space: Space,
    obs_len: usize,
    pub(crate) space: TaskSpace,
    runner: EpisodeRunner,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) curriculum: CurriculumState,
    /// Every curriculum task's text, level by level (index 0 is level 1).
    tasks: Vec<Vec<String>>,
    pub(crate) updates: u64,
    pub(crate) env_steps: u64,
    /// The update count at which the environments last started fresh episodes.
    envs_fresh_at: Option<u64>,
    pub(crate) rollout: Rollout,
    gathered: Gathered,
    /// Where shards `1..` of each minibatch are computed (`ppo.shards > 1`; none: here).
    pub(crate) pool: Option<Box<dyn ShardPool>>,
    /// Why the pool was let go, until [`Trainer::take_pool_failure`] takes it.
    pool_failure: Option<String>,
}

impl Trainer {
    /// Builds the environments, the policy (on `Device::flex().autodiff()`) and Adam for
    /// `config`, after [validating](TrainConfig::validate) it.
    pub fn new(config: TrainConfig) -> Result<Trainer, TrainError> {
        Trainer::new_on(config, Device::flex())
    }

    /// [`Trainer::new`] on `device` (given without autodiff: the policy trains on
    /// `device.autodiff()` and acts on `device`), e.g. the browser's WebGPU device from
    /// `Device::wgpu_options().init_async().await`.
    pub fn new_on(config: TrainConfig, device: Device) -> Result<Trainer, TrainError> {
        let seed = config.seed;
        Trainer::build(config, seed, device)
    }

    /// [`Trainer::new_on`] whose environment batch is seeded with `env_seed`.
    pub(crate) fn build(
        config: TrainConfig,
        env_seed: u64,
        device: Device,
    ) -> Result<Trainer, TrainError> {
        config.validate()?;
        // A trainer's config holds every default it resolved, so a checkpoint says what ran.
        let mut config = config.resolved();
        let policy_config = config.policy_config()?;
        let infer_device = device.inner();
        if infer_device != Device::flex() {
            // Shards are the CPU backend's (each reads its gradient back): elsewhere a
            // minibatch is computed whole, and the config says so.
            config.ppo.shards = 1;
        }
        let device = infer_device.clone().autodiff();
        device.seed(config.seed);
        let model = policy_config.init(&device)?;
        model.visit(&mut Materialise);
        let model = model.map(&mut NumberParams::default());
        let optim = Adam::new(config.ppo.adam_eps);
        let space = TaskSpace::new(&config)?;

        let probe = config.make_env()?;
        let curriculum = CurriculumState::new(
            config.curriculum,
            probe.curriculum().max_level(),
            config.test.threshold,
        );
        let tasks = curriculum_tasks(&config)?;
        check_test_size(&config, &tasks)?;
        let action_space = probe.action_space();
        let obs_len = probe.observation_space().len();
        let mut rng = ChaCha8Rng::seed_from_u64(episode_seed(config.seed, RNG_STREAM, 0));
        let envs = build_envs(&config, &curriculum, &mut rng, env_seed)?;
        Ok(Trainer {
            config,
            policy_config,
            device,
            infer_device,
            model,
            optim,
            envs,
            action_space,
            obs_len,
            space,
            runner: EpisodeRunner::default(),
            rng,
            curriculum,
            tasks,
            updates: 0,
            env_steps: 0,
            envs_fresh_at: None,
            rollout: Rollout::default(),
            gathered: Gathered::default(),
            pool: None,
            pool_failure: None,
        })
    }

    /// Rebuilds the environment batch for a resumed run, and every
    /// [`TrainConfig::fresh_episodes_every`] updates: seeded by `(seed, updates)`, with the
    /// curriculum's current task sources.
    pub(crate) fn reseed_envs(&mut self) -> Result<(), TrainError> {
        let env_seed = episode_seed(self.config.seed, RESUME_STREAM, self.updates);
        self.envs = build_envs(&self.config, &self.curriculum, &mut self.rng, env_seed)?;
        self.envs_fresh_at = Some(self.updates);
        self.space.forget(Pool::Train);
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The policy's configuration (derived from the training configuration).
    pub fn policy_config(&self) -> &PolicyConfig {
        &self.policy_config
    }

    /// The policy being trained (on the autodiff device; `.valid()` gives a plain copy).
    pub fn policy(&self) -> &ActorCritic {
        &self.model
    }

    /// Updates done.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Environment steps done.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }

    /// The current curriculum level.
    pub fn level(&self) -> usize {
        self.curriculum.level
    }

    /// The curriculum's state and test history.
    pub fn curriculum(&self) -> &CurriculumState {
        &self.curriculum
    }

    /// Every curriculum task's formula text at `level` (1-based; empty outside the levels).
    pub fn tasks(&self, level: usize) -> &[String] {
        level
            .checked_sub(1)
            .and_then(|i| self.tasks.get(i))
            .map_or(&[], Vec::as_slice)
    }

    /// Changes the run's step budget (a resumed run continues to the new budget). The
    /// learning-rate schedule, when annealed, follows the new budget from here on.
    pub fn set_total_steps(&mut self, total_steps: u64) {
        self.config.total_steps = Some(total_steps);
    }

    /// Whether the run stands at an update where all environments start fresh episodes
    /// ([`TrainConfig::fresh_episodes_every`]): a checkpoint taken here resumes into the
    /// same run as one that never stopped.
    pub fn at_fresh_episode_point(&self) -> bool {
        let every = self.config.fresh_episodes_every;
        every > 0 && self.updates > 0 && self.updates.is_multiple_of(every)
    }

    /// Whether the configured number of environment steps has been reached.
    pub fn done(&self) -> bool {
        self.env_steps >= self.config.step_budget()
    }

    /// Whether a run with a budget of `total_steps` would have stopped where this one stands:
    /// it has reached the budget, and its last update began below it. (An update takes a
    /// whole rollout, so a run ends up to one rollout past its budget: 4,001,792 steps for 4 M
    /// at 2,048 a rollout.)
    pub fn stopped_at_budget(&self, total_steps: u64) -> bool {
        let rollout = self.config.ppo.batch_size() as u64;
        self.env_steps >= total_steps && self.env_steps.saturating_sub(rollout) < total_steps
    }

    /// One rollout and one PPO update, then a curriculum test when one is due (every
    /// `test.every_updates` updates, and before the first with `test.at_start`).
    pub async fn step(&mut self) -> Result<UpdateMetrics, TrainError> {
        if self.at_fresh_episode_point() && self.envs_fresh_at != Some(self.updates) {
            // What resuming from a checkpoint taken here does (it reseeds once, on load).
            self.reseed_envs()?;
        }
        let mut tests = None;
        let mut test_seconds = None;
        if self.updates == 0 && self.config.test.at_start && self.curriculum.history.is_empty() {
            let started = Instant::now();
            tests = Some(self.test().await?);
            test_seconds = Some(started.elapsed().as_secs_f64());
        }
        let started = Instant::now();
        let lr = self.learning_rate();
        let ended = self.collect().await?;
        let rollout_seconds = started.elapsed().as_secs_f64();
        let losses = self.update(lr).await?;
        // A diverged update is not counted or checkpointed: the run stops here.
        losses.check_finite(self.updates + 1)?;
        let update_seconds = started.elapsed().as_secs_f64() - rollout_seconds;
        let batch = self.rollout.len() as u64;
        self.updates += 1;
        self.env_steps += batch;
        let seconds = started.elapsed().as_secs_f64();
        let every = self.config.test.every_updates;
        if every > 0 && self.updates.is_multiple_of(every) {
            let started = Instant::now();
            tests = Some(self.test().await?);
            test_seconds = Some(test_seconds.unwrap_or(0.0) + started.elapsed().as_secs_f64());
        }
        let ev = explained_variance(&self.rollout.values, &self.rollout.returns);
        Ok(UpdateMetrics {
            update: self.updates,
            env_steps: self.env_steps,
            level: self.curriculum.level,
            test_success: self.curriculum.latest().map(|t| t.mean_success),
            sps: if seconds > 0.0 {
                (batch as f64 / seconds) as f32
            } else {
                0.0
            },
            lr,
            policy_loss: losses.policy_loss,
            value_loss: losses.value_loss,
            entropy: losses.entropy,
            approx_kl: losses.approx_kl,
            clip_frac: losses.clip_frac,
            grad_norm: losses.grad_norm,
            explained_variance: (!ev.is_nan()).then_some(ev),
            episode_return: (ended.count > 0).then(|| ended.return_sum / ended.count as f32),
            episode_success: (ended.count > 0).then(|| ended.successes as f32 / ended.count as f32),
            episodes: ended.count,
            rollout_seconds,
            update_seconds,
            tests,
            test_seconds,
        })
    }

    /// Computes shards `1..` of each minibatch in `pool`'s helpers from now on (`ppo.shards >
    /// 1`; the page's helper workers). Results do not change: only where shards are computed.
    pub fn set_shard_pool(&mut self, pool: Box<dyn ShardPool>) {
        self.pool = Some(pool);
        self.pool_failure = None;
    }

    /// Why the shard pool was let go, once: a helper that fails (no answer, or one that does
    /// not decode) costs the run its pool, and its shards and every later one are computed
    /// here, so the run's numbers stay those it would have had.
    pub fn take_pool_failure(&mut self) -> Option<String> {
        self.pool_failure.take()
    }

    /// [`Trainer::step`], blocking on the future (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn step_blocking(&mut self) -> Result<UpdateMetrics, TrainError> {
        crate::block_on(self.step())
    }

    fn learning_rate(&self) -> f64 {
        let p = &self.config.ppo;
        if !p.anneal_lr {
            return p.lr;
        }
        let total = self
            .config
            .step_budget()
            .div_ceil(p.batch_size() as u64)
            .max(1);
        let frac = 1.0 - (self.updates as f64 / total as f64);
        p.lr * frac.max(0.0)
    }

    /// Points the training environments' next episodes at the curriculum's active levels.
    fn apply_level(&mut self) {
        match self.curriculum.kind {
            CurriculumKind::Symbol | CurriculumKind::None => {
                let level = *self.curriculum.active_levels().end();
                for env in self.envs.envs_mut() {
                    env.set_task_source(TaskSource::Curriculum { level });
                }
            }
            // Anti picks each episode's task when the previous one ends
            // (`CurriculumState::task_source`).
            CurriculumKind::Anti => {}
        }
    }

    /// Evaluates the current policy on `eval`'s tasks (every curriculum task when none are
    /// given).
    pub async fn evaluate(&mut self, eval: &EvalConfig) -> Result<EvalReport, TrainError> {
        let tasks = self.tasks.concat();
        let model = self.model.valid();
        let actor = Actor {
            model: &model,
            device: &self.infer_device,
            space: &mut self.space,
        };
        run_eval(&self.config, actor, &mut self.runner, &tasks, eval).await
    }

    /// [`Trainer::evaluate`], blocking on the future (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn evaluate_blocking(&mut self, eval: &EvalConfig) -> Result<EvalReport, TrainError> {
        crate::block_on(self.evaluate(eval))
    }
}

/// The training batch: `config.ppo.envs` environments, each pointed at `curriculum`'s tasks,
/// seeded with `env_seed`, stepping on `config.threads` threads.
fn build_envs(
    config: &TrainConfig,
    curriculum: &CurriculumState,
    rng: &mut ChaCha8Rng,
    env_seed: u64,
) -> Result<VecEnv, TrainError> {
    let mut envs = Vec::with_capacity(config.ppo.envs);
    for _ in 0..config.ppo.envs {
        let mut env = config.make_env()?;
        env.set_task_source(curriculum.task_source(&env, rng));
        envs.push(env);
    }
    let mut envs = VecEnv::new(envs, env_seed)?;
    envs.set_threads(config.threads);
    Ok(envs)
}
