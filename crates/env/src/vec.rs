//! [`VecEnv`]: N taskable environments stepped together, with auto-reset, per-environment seed
//! streams, and every observation in one contiguous buffer (the rollout buffer a trainer reads).
//!
//! Auto-reset follows gymnasium's "same step" mode (CleanRL's `SyncVectorEnv`): when an
//! environment's episode ends, its reward and flags are reported for that step, the episode's
//! summary is queued (see [`VecEnv::drain_finished`]), and the observation written is the
//! first one of the next episode.

use crate::seed::episode_seed;
use crate::task::{Env, Obs, ObsMode, PIXELS_LEN, TaskEnv};
use crate::{Action, EnvError, Space};

/// How a finished episode went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSummary {
    /// Which environment of the batch it ran in.
    pub env: usize,
    /// The seed its reset used.
    pub seed: u64,
    /// Its undiscounted return.
    pub episode_return: f32,
    /// Its length in steps.
    pub length: u32,
    /// Whether the task formula became true.
    pub success: bool,
}

/// Per-environment bookkeeping that travels with it into a worker thread.
struct Slot {
    env: TaskEnv,
    index: u64,
    episode: u64,
    seed: u64,
    outcome: StepOutcome,
}

/// N environments stepped in lockstep.
pub struct VecEnv {
    slots: Vec<Slot>,
    base_seed: u64,
    obs_mode: ObsMode,
    obs_len: usize,
    pixels: Vec<u8>,
    states: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    finished: Vec<EpisodeSummary>,
    action_space: Space,
    threads: usize,
    /// The worker pool when `threads > 1` (kept between steps: spawning threads every step
    /// would cost more than a state step itself).
    #[cfg(not(target_arch = "wasm32"))]
    pool: Option<rayon::ThreadPool>,
}

impl VecEnv {
    /// Batches `envs` (all with the same observation mode and spaces); environment `i`'s
    /// episode `k` resets with `episode_seed(seed, i, k)`. Resets every environment.
    pub fn new(envs: Vec<TaskEnv>, seed: u64) -> Result<Self, EnvError> {
        let first = envs.first().ok_or(EnvError::BatchSize {
            what: "environments",
            expected: 1,
            got: 0,
        })?;
        let obs_mode = first.obs_mode();
        let (obs_space, action_space) = (first.observation_space(), first.action_space());
        for env in &envs {
            if env.obs_mode() != obs_mode
                || env.observation_space() != obs_space
                || env.action_space() != action_space
            {
                return Err(EnvError::Mismatch(format!(
                    "expected {obs_mode:?} observations in {obs_space} and actions in \
                     {action_space}, got {:?} in {} and {}",
                    env.obs_mode(),
                    env.observation_space(),
                    env.action_space()
                )));
            }
        }
        let n = envs.len();
        let obs_len = obs_space.len();
        let (pixels, states) = match obs_mode {
            ObsMode::Pixels => (vec![0; n * PIXELS_LEN], Vec::new()),
            ObsMode::State => (Vec::new(), vec![0.0; n * obs_len]),
        };
        let mut batch = VecEnv {
            slots: envs
                .into_iter()
                .enumerate()
                .map(|(index, env)| Slot {
                    env,
                    index: index as u64,
                    episode: 0,
                    seed: 0,
                    outcome: StepOutcome::default(),
                })
                .collect(),
            base_seed: seed,
            obs_mode,
            obs_len,
            pixels,
            states,
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            finished: Vec::new(),
            action_space,
            threads: 1,
            #[cfg(not(target_arch = "wasm32"))]
            pool: None,
        };
        batch.reset();
        Ok(batch)
    }

    /// Restarts every environment's seed stream and episode.
    pub fn reset(&mut self) {
        let base_seed = self.base_seed;
        for slot in &mut self.slots {
            slot.episode = 0;
            slot.seed = episode_seed(base_seed, slot.index, 0);
            slot.env.reset(slot.seed);
        }
        for i in 0..self.slots.len() {
            self.copy_obs(i);
        }
        self.rewards.fill(0.0);
        self.terminated.fill(false);
        self.truncated.fill(false);
        self.finished.clear();
    }

    /// Steps environments on up to `threads` threads (1 on wasm, where there are none). A
    /// pool that cannot be started leaves the batch on one thread.
    pub fn set_threads(&mut self, threads: usize) {
        let threads = threads.clamp(1, self.slots.len());
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.pool = (threads > 1)
                .then(|| {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .ok()
                })
                .flatten();
            self.threads = self.pool.as_ref().map_or(1, |p| p.current_num_threads());
        }
        #[cfg(target_arch = "wasm32")]
        {
            let _ = threads;
            self.threads = 1;
        }
    }

    /// How many threads a step uses.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Steps every environment with its action (`actions[i]` for environment `i`). All actions
    /// are checked first: one bad action is an error and no environment moves.
    pub fn step(&mut self, actions: &[Action]) -> Result<(), EnvError> {
        if actions.len() != self.slots.len() {
            return Err(EnvError::BatchSize {
                what: "actions",
                expected: self.slots.len(),
                got: actions.len(),
            });
        }
        for action in actions {
            self.action_space.check(action)?;
        }
        self.step_all(actions);
        for i in 0..self.slots.len() {
            let outcome = self.slots[i].outcome;
            self.rewards[i] = outcome.reward;
            self.terminated[i] = outcome.terminated;
            self.truncated[i] = outcome.truncated;
            if let Some(summary) = outcome.finished {
                self.finished.push(summary);
            }
            self.copy_obs(i);
        }
        Ok(())
    }

    /// Steps every slot, on the pool when there is one.
    fn step_all(&mut self, actions: &[Action]) {
        let base_seed = self.base_seed;
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(pool) = &self.pool {
            use rayon::prelude::*;
            let chunk = self.slots.len().div_ceil(self.threads);
            let slots = &mut self.slots;
            pool.install(|| {
                slots
                    .par_chunks_mut(chunk)
                    .zip(actions.par_chunks(chunk))
                    .for_each(|(slots, actions)| {
                        for (slot, action) in slots.iter_mut().zip(actions) {
                            step_slot(slot, action, base_seed);
                        }
                    });
            });
            return;
        }
        for (slot, action) in self.slots.iter_mut().zip(actions) {
            step_slot(slot, action, base_seed);
        }
    }

    fn copy_obs(&mut self, i: usize) {
        let len = self.obs_len;
        match self.slots[i].env.observation() {
            Obs::Pixels(p) => self.pixels[i * len..(i + 1) * len].copy_from_slice(p),
            Obs::State(f) => self.states[i * len..(i + 1) * len].copy_from_slice(f),
        }
    }

    /// How many environments there are.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether the batch is empty (never: `new` rejects that).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The observation mode every environment shares.
    pub fn obs_mode(&self) -> ObsMode {
        self.obs_mode
    }

    /// The length of one environment's observation.
    pub fn obs_len(&self) -> usize {
        self.obs_len
    }

    /// All pixel observations, environment after environment (empty in state mode).
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// All state observations, environment after environment (empty in pixels mode).
    pub fn states(&self) -> &[f32] {
        &self.states
    }

    /// The last step's rewards.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Which environments' episodes terminated at the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// Which environments' episodes were truncated at the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// The episodes finished since the last call, in the order they finished.
    pub fn drain_finished(&mut self) -> std::vec::Drain<'_, EpisodeSummary> {
        self.finished.drain(..)
    }

    /// Environment `i`.
    pub fn env(&self, i: usize) -> Option<&TaskEnv> {
        self.slots.get(i).map(|s| &s.env)
    }

    /// Environment `i`, mutably (to change its task source or specs between episodes).
    pub fn env_mut(&mut self, i: usize) -> Option<&mut TaskEnv> {
        self.slots.get_mut(i).map(|s| &mut s.env)
    }

    /// Every environment, in order.
    pub fn envs(&self) -> impl Iterator<Item = &TaskEnv> {
        self.slots.iter().map(|s| &s.env)
    }

    /// Every environment, mutably.
    pub fn envs_mut(&mut self) -> impl Iterator<Item = &mut TaskEnv> {
        self.slots.iter_mut().map(|s| &mut s.env)
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct StepOutcome {
    reward: f32,
    terminated: bool,
    truncated: bool,
    finished: Option<EpisodeSummary>,
}

/// Steps one environment (its action already checked), records the outcome in its slot, and
/// resets it with the next seed of its stream when its episode ends.
fn step_slot(slot: &mut Slot, action: &Action, base_seed: u64) {
    slot.outcome = match slot.env.step(action) {
        Ok(step) => StepOutcome {
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            finished: (step.terminated || step.truncated).then_some(EpisodeSummary {
                env: slot.index as usize,
                seed: slot.seed,
                episode_return: step.info.episode_return,
                length: step.info.episode_length,
                success: step.info.status == siams_ltl::Status::True,
            }),
        },
        // Unreachable: the action was checked and a finished episode is always reset below.
        Err(_) => StepOutcome::default(),
    };
    if slot.outcome.finished.is_some() {
        slot.episode += 1;
        slot.seed = episode_seed(base_seed, slot.index, slot.episode);
        slot.env.reset(slot.seed);
    }
}
