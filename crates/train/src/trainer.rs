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

use std::ops::Range;

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use siams_env::{Env, ObsMode, Space, TaskSource, VecEnv, episode_seed};
use siams_policy::{ActorCritic, PolicyConfig};
use web_time::Instant;

use crate::adam::Adam;
use crate::batch::{HostBatch, HostObs, Pool, TaskSpace};
use crate::clip::{clip_grad_norm, parameter_sum};
use crate::curriculum::{CurriculumState, TaskResult};
use crate::eval::{
    Actor, EpisodeJob, EpisodeRunner, EvalConfig, EvalReport, RunSettings, SPEC_STREAM, Specs,
    curriculum_tasks, run_eval,
};
use crate::gae::{explained_variance, gae};
use crate::loss::ppo_loss;
use crate::params::{self, Materialise, NumberParams};
use crate::rollout::{Gathered, HostActions, Rollout, read_batch, read_floats};
use crate::shards::{self, LossRows, ShardGradient, ShardPool, ShardSamples};
use crate::test_sample::{test_size, test_tasks};
use crate::{CurriculumKind, MAX_EVAL_EPISODES, TrainConfig, TrainError};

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

/// The means over an update's minibatches of PPO's losses and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
struct UpdateLosses {
    policy_loss: f32,
    value_loss: f32,
    entropy: f32,
    approx_kl: f32,
    clip_frac: f32,
    grad_norm: f32,
    /// Whether every parameter is finite after the update.
    parameters_finite: bool,
}

impl UpdateLosses {
    /// A [`TrainError::Diverged`] naming what turned non-finite in `update`, if anything did.
    fn check_finite(&self, update: u64) -> Result<(), TrainError> {
        let named = [
            ("policy_loss", self.policy_loss),
            ("value_loss", self.value_loss),
            ("entropy", self.entropy),
            ("approx_kl", self.approx_kl),
            ("grad_norm", self.grad_norm),
        ];
        let what = named
            .iter()
            .find(|(_, v)| !v.is_finite())
            .map(|&(name, _)| name)
            .or((!self.parameters_finite).then_some("the policy's parameters"));
        match what {
            Some(what) => Err(TrainError::Diverged { update, what }),
            None => Ok(()),
        }
    }
}

/// What the episodes that ended during one rollout did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EndedEpisodes {
    count: usize,
    return_sum: f32,
    successes: usize,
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

    /// Fills the rollout buffer; returns what the episodes that ended during it did.
    pub(crate) async fn collect(&mut self) -> Result<EndedEpisodes, TrainError> {
        let (steps, n) = (self.config.ppo.steps, self.config.ppo.envs);
        let model = self.model.valid();
        let dim = match self.action_space {
            Space::Discrete { .. } => 0,
            Space::Box { .. } => self.action_space.len(),
        };
        self.rollout.clear(steps, n, self.obs_len, dim);
        let max_symbols = self.policy_config.max_symbols;
        let mut ended_episodes = EndedEpisodes::default();
        let mut env_actions = Vec::with_capacity(n);
        for t in 0..steps {
            self.record_obs()?;
            let base = t * n;
            let value_input = {
                let r = &self.rollout;
                let batch = HostBatch {
                    obs: step_obs(r, base, n),
                    specs: &r.specs[base..],
                    next: &r.next[base..],
                    formulas: &r.formulas[base..],
                };
                self.space.input(&batch, max_symbols, &self.infer_device)?
            };
            let out = model.forward(&value_input)?;
            let noise = out.dist.draw_noise(&mut self.rng, &self.infer_device);
            let actions = out.dist.sample(noise)?;
            let log_prob = out.dist.log_prob(&actions)?;
            let (actions, floats) = read_batch(actions, vec![log_prob, out.value]).await?;
            self.rollout.log_probs.extend_from_slice(&floats[0]);
            self.rollout.values.extend_from_slice(&floats[1]);
            env_actions.clear();
            for e in 0..n {
                env_actions.push(self.action_space.clip(&actions.action(e)));
            }
            match actions {
                HostActions::Discrete(a) => self.rollout.actions.extend_from_slice(&a),
                HostActions::Continuous(v, _) => self.rollout.continuous.extend_from_slice(&v),
            }
            self.envs.step(&env_actions)?;
            self.rollout.rewards.extend_from_slice(self.envs.rewards());
            let ended: Vec<bool> = self
                .envs
                .terminated()
                .iter()
                .zip(self.envs.truncated())
                .map(|(a, b)| *a || *b)
                .collect();
            for summary in self.envs.drain_finished() {
                ended_episodes.count += 1;
                ended_episodes.return_sum += summary.episode_return;
                ended_episodes.successes += usize::from(summary.success);
            }
            if self.curriculum.kind == CurriculumKind::Anti {
                for (e, &done) in ended.iter().enumerate() {
                    if done && let Some(env) = self.envs.env_mut(e) {
                        let source = self.curriculum.task_source(env, &mut self.rng);
                        env.set_task_source(source);
                    }
                }
            }
            self.rollout.dones.extend_from_slice(&ended);
        }
        // Bootstrap values of the observations after the last step.
        let rows = self.current_rows()?;
        let input = self.space.input(
            &HostBatch {
                obs: match self.config.obs {
                    ObsMode::Pixels => HostObs::Pixels(self.envs.pixels()),
                    ObsMode::State => HostObs::State(self.envs.states(), self.obs_len),
                },
                specs: &rows.0,
                next: &rows.1,
                formulas: &rows.2,
            },
            max_symbols,
            &self.infer_device,
        )?;
        let value = model.forward(&input)?.value;
        let last = read_floats(vec![value]).await?;
        self.rollout.last_values = last.into_iter().next().unwrap_or_default();
        let p = &self.config.ppo;
        let (adv, ret) = gae(
            &self.rollout.rewards,
            &self.rollout.values,
            &self.rollout.dones,
            &self.rollout.last_values,
            p.gamma,
            p.gae_lambda,
        );
        self.rollout.advantages = adv;
        self.rollout.returns = ret;
        Ok(ended_episodes)
    }

    /// The spec vectors, next symbols and shared formulas of the batch's current episodes.
    #[allow(clippy::type_complexity)]
    fn current_rows(
        &mut self,
    ) -> Result<
        (
            Vec<[f32; siams_spec::SPEC_DIM]>,
            Vec<Option<usize>>,
            Vec<siams_ltl::Formula>,
        ),
        TrainError,
    > {
        let n = self.envs.len();
        let (mut specs, mut next, mut formulas) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for e in 0..n {
            let Some(env) = self.envs.env(e) else {
                continue;
            };
            specs.push(env.next_spec_vector());
            next.push(env.next_symbol());
            formulas.push(self.space.shared(Pool::Train, e, env, env.formula())?);
        }
        Ok((specs, next, formulas))
    }

    /// Appends the batch's current observations, specs, next symbols and formulas.
    fn record_obs(&mut self) -> Result<(), TrainError> {
        match self.config.obs {
            ObsMode::Pixels => self.rollout.pixels.extend_from_slice(self.envs.pixels()),
            ObsMode::State => self.rollout.states.extend_from_slice(self.envs.states()),
        }
        let (specs, next, formulas) = self.current_rows()?;
        self.rollout.specs.extend(specs);
        self.rollout.next.extend(next);
        self.rollout.formulas.extend(formulas);
        Ok(())
    }

    /// `epochs` passes of minibatch PPO over the rollout; returns the losses' means over the
    /// minibatches.
    async fn update(&mut self, lr: f64) -> Result<UpdateLosses, TrainError> {
        let p = self.config.ppo.clone();
        let n = self.rollout.len();
        let minibatch = p.minibatch_size.min(n).max(1);
        let mut order: Vec<usize> = (0..n).collect();
        let mut logged: Vec<Tensor<1>> = Vec::new();
        let max_symbols = self.policy_config.max_symbols;
        let device = self.device.clone();
        for _ in 0..p.epochs {
            shuffle(&mut order, &mut self.rng);
            for chunk in order.chunks(minibatch) {
                let r = &self.rollout;
                let pick = |v: &[f32]| -> Vec<f32> { chunk.iter().map(|&i| v[i]).collect() };
                let mut adv = pick(&r.advantages);
                if p.normalize_advantages {
                    normalise(&mut adv);
                }
                let (mut grads, terms) = if p.shards > 1 {
                    let g = self.sharded_gradient(chunk, &adv).await?;
                    let scalar = |v: f32| {
                        Tensor::<1>::from_data(TensorData::new(vec![v], [1]), &self.infer_device)
                    };
                    let terms = g.terms.map(scalar);
                    (g.into_params(&self.model, &self.infer_device), terms)
                } else {
                    let input = {
                        let batch = self.rollout.gather(chunk, &mut self.gathered);
                        self.space.input(&batch, max_symbols, &device)?
                    };
                    let rows = LossRows::gather(&self.rollout, chunk, &adv);
                    let out = self.model.forward(&input)?;
                    let terms = ppo_loss(rows.ppo_inputs(out, &device)?, &p);
                    let grads = terms.loss.backward();
                    let logged = [
                        terms.policy_loss.inner(),
                        terms.value_loss.inner(),
                        terms.entropy.inner(),
                        terms.approx_kl.inner(),
                        terms.clip_frac.inner(),
                    ];
                    (GradientsParams::from_grads(grads, &self.model), logged)
                };
                let norm = clip_grad_norm(&self.model, &mut grads, p.max_grad_norm);
                let model = self.model.clone();
                self.model = self.optim.step(lr, model, grads);
                logged.extend(terms);
                logged.push(
                    norm.map_or_else(|| Tensor::zeros([1], &self.infer_device), Tensor::inner),
                );
            }
        }
        let parameters = parameter_sum(&self.model);
        let has_parameters = parameters.is_some();
        logged.extend(parameters);
        let mut values = read_floats(logged).await?;
        let parameters_finite = if has_parameters {
            values
                .pop()
                .and_then(|v| v.first().copied())
                .is_some_and(f32::is_finite)
        } else {
            true
        };
        let mut sums = [0.0f32; 6];
        let mut count = 0usize;
        for group in values.chunks(6) {
            for (k, v) in group.iter().enumerate() {
                sums[k] += v.first().copied().unwrap_or(0.0);
            }
            count += 1;
        }
        let [
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clip_frac,
            grad_norm,
        ] = sums.map(|s| s / count.max(1) as f32);
        Ok(UpdateLosses {
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clip_frac,
            grad_norm,
            parameters_finite,
        })
    }

    /// One minibatch's gradient in `ppo.shards` shards (see `shards.rs`): shards `1..` go to the
    /// pool's helpers when there are some, shard 0 is computed here meanwhile, and the
    /// gradients are added in shard order; a shard a helper fails to answer is computed here,
    /// and the pool let go. `advantages` are the minibatch's, in `chunk` order.
    pub(crate) async fn sharded_gradient(
        &mut self,
        chunk: &[usize],
        advantages: &[f32],
    ) -> Result<ShardGradient, TrainError> {
        let parts = shards::split(chunk.len(), self.config.ppo.shards);
        let helpers = self.pool.as_ref().map_or(0, |pool| pool.helpers());
        let params = (helpers > 0 && parts.len() > 1).then(|| params::parameters(&self.model));
        let samples = |t: &Trainer, range: &Range<usize>| {
            ShardSamples::gather(
                &t.rollout,
                &t.space.store,
                &chunk[range.clone()],
                &advantages[range.clone()],
                chunk.len(),
            )
        };
        let mut pending = Vec::with_capacity(parts.len().saturating_sub(1));
        for (k, range) in parts.iter().enumerate().skip(1) {
            pending.push(match (&self.pool, &params) {
                (Some(pool), Some(params)) => {
                    let request = shards::encode_request(params, &samples(self, range));
                    Some(pool.compute((k - 1) % helpers, request))
                }
                _ => None,
            });
        }
        let local = |t: &mut Trainer, range: &Range<usize>| {
            let rows = LossRows::gather(
                &t.rollout,
                &chunk[range.clone()],
                &advantages[range.clone()],
            );
            t.local_shard(&chunk[range.clone()], &rows, chunk.len())
        };
        let mut total = local(self, &parts[0])?;
        let count = params::parameter_count(&self.model);
        for (shard, range) in pending.into_iter().zip(parts.iter().skip(1)) {
            let g = match shard {
                None => local(self, range)?,
                Some(future) => match future.await.and_then(|bytes| {
                    ShardGradient::decode(&bytes, count).map_err(|e| e.to_string())
                }) {
                    Ok(g) => g,
                    Err(why) => {
                        // The first failure lets the pool go; the shard is computed here.
                        if self.pool.take().is_some() {
                            self.pool_failure = Some(why);
                        }
                        local(self, range)?
                    }
                },
            };
            total.add(g)?;
        }
        Ok(total)
    }

    /// The gradient of the shard of rollout samples `indices` (`rows`: their loss rows), of a
    /// minibatch of `minibatch` samples, here.
    pub(crate) fn local_shard(
        &mut self,
        indices: &[usize],
        rows: &LossRows,
        minibatch: usize,
    ) -> Result<ShardGradient, TrainError> {
        let input = {
            let batch = self.rollout.gather(indices, &mut self.gathered);
            self.space
                .input(&batch, self.policy_config.max_symbols, &self.device)?
        };
        shards::shard_gradient(
            &self.model,
            &input,
            rows,
            minibatch,
            &self.config.ppo,
            &self.device,
        )
    }

    /// Runs a curriculum test of the active levels' tasks, records it and applies the
    /// strategy's rule; returns every tested task's success.
    async fn test(&mut self) -> Result<Vec<TaskResult>, TrainError> {
        let per_task = self.config.test.episodes_per_task;
        let test_index = self.curriculum.history.len() as u64;
        // Each test has its own stream: fresh starts, specs and task samples every time.
        let base = episode_seed(
            self.config.seed ^ TEST_STREAM,
            TEST_INDEX_STREAM,
            test_index,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(episode_seed(base, RNG_STREAM, 0));
        let mut tested: Vec<(String, usize)> = Vec::new();
        let mut jobs: Vec<EpisodeJob> = Vec::new();
        let sizes: Vec<usize> = self.tasks.iter().map(Vec::len).collect();
        let active = self.curriculum.active_levels();
        let chosen = test_tasks(
            &sizes,
            (*active.start(), *active.end()),
            self.config.test_tasks_per_level(),
            self.config.test.sampling,
            &mut rng,
        );
        // Each task's episodes are seeded by its place among all the curriculum's tasks.
        let first_of_level: Vec<usize> = sizes
            .iter()
            .scan(0, |before, &n| {
                let first = *before;
                *before += n;
                Some(first)
            })
            .collect();
        for (level, t) in chosen {
            let task = &self.tasks[level - 1][t];
            tested.push((task.clone(), level));
            let index = (first_of_level[level - 1] + t) as u64;
            for k in 0..per_task {
                jobs.push(EpisodeJob {
                    task: task.clone(),
                    seed: episode_seed(base, index, k as u64),
                    spec_seed: episode_seed(base ^ SPEC_STREAM, index, k as u64),
                });
            }
        }
        let model = self.model.valid();
        let outcomes = self
            .runner
            .run(
                &self.config,
                Actor {
                    model: &model,
                    device: &self.infer_device,
                    space: &mut self.space,
                },
                &jobs,
                RunSettings {
                    specs: Specs {
                        fixed: &[],
                        region: self.config.training_region(),
                    },
                    greedy: self.config.test.greedy,
                    parallel: self.config.test.parallel,
                },
                &mut rng,
            )
            .await?;
        let results: Vec<TaskResult> = tested
            .iter()
            .enumerate()
            .map(|(i, (task, level))| {
                let chunk = &outcomes[i * per_task..(i + 1) * per_task];
                TaskResult {
                    task: task.clone(),
                    level: *level,
                    success: chunk.iter().filter(|o| o.success).count() as f32 / per_task as f32,
                }
            })
            .collect();
        let record = self
            .curriculum
            .record(self.updates, self.env_steps, results.clone());
        if record.new_level.is_some() {
            self.apply_level();
        }
        Ok(results)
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

/// The largest curriculum test (every level active) runs at most [`MAX_EVAL_EPISODES`]
/// episodes.
fn check_test_size(config: &TrainConfig, tasks: &[Vec<String>]) -> Result<(), TrainError> {
    let sizes: Vec<usize> = tasks.iter().map(Vec::len).collect();
    let tested = test_size(
        &sizes,
        (1, sizes.len()),
        config.test_tasks_per_level(),
        config.test.sampling,
    );
    if tested.saturating_mul(config.test.episodes_per_task) > MAX_EVAL_EPISODES {
        return Err(TrainError::config(
            "test.episodes_per_task",
            format!(
                "× the {tested} tasks of a test of every level is the test's size, which must \
                 be at most {MAX_EVAL_EPISODES} episodes"
            ),
        ));
    }
    Ok(())
}

/// Observation rows `base..base + n` of the rollout.
fn step_obs(r: &Rollout, base: usize, n: usize) -> HostObs<'_> {
    let len = r.obs_len;
    if r.pixels.is_empty() {
        HostObs::State(&r.states[base * len..(base + n) * len], len)
    } else {
        HostObs::Pixels(&r.pixels[base * len..(base + n) * len])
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

/// Fisher–Yates with the trainer's RNG.
fn shuffle(v: &mut [usize], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// `(x − mean) / (std + 1e-8)` with the unbiased std, as CleanRL normalises advantages.
fn normalise(v: &mut [f32]) {
    let n = v.len();
    if n < 2 {
        return;
    }
    let mean = v.iter().sum::<f32>() / n as f32;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / (n - 1) as f32;
    let std = var.sqrt();
    for x in v {
        *x = (*x - mean) / (std + 1e-8);
    }
}
