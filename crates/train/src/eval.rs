//! Running whole episodes with a fixed policy: the curriculum's tests and [`evaluate`].
//!
//! Episodes run side by side (up to `parallel` at once, one batched forward per step); each
//! has its own task and seed, so the outcome of an episode does not depend on which others
//! ran beside it except through the action noise, which is drawn from the caller's RNG in
//! slot order.
//!
//! **Actions**: sampled from the policy by default, as LTL2Action evaluates
//! (`argmax=False`); `greedy` takes the most likely action (the mean for Gaussian heads).

use std::collections::HashMap;

use burn::tensor::Device;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use siams_env::{Env, ObsMode, TaskEnv, episode_seed};
use siams_ltl::{Formula, Status};
use siams_policy::ActorCritic;
use siams_spec::{SPEC_DIM, SymbolSpec};

use crate::batch::{HostBatch, HostObs, Pool, TaskSpace};
use crate::rollout::{HostActions, read_batch};
use crate::{TrainConfig, TrainError};

/// Which specs the episodes use.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecChoice {
    /// Every spec drawn uniformly from the ranges at each reset (as the paper tests).
    #[default]
    Sampled,
    /// These specs, by proposition name; the others keep the world's defaults.
    Given(Vec<(String, SymbolSpec)>),
}

/// What [`evaluate`](crate::evaluate) runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// The task formulas, in Spot syntax (empty: every curriculum task of the scenario).
    pub tasks: Vec<String>,
    /// The specs.
    pub specs: SpecChoice,
    /// Episodes per task (50, as the paper's Table 1).
    pub episodes: usize,
    /// Task `i`'s episode `k` resets with `episode_seed(seed, i, k)`.
    pub seed: u64,
    /// Act greedily instead of sampling.
    pub greedy: bool,
    /// Episodes run side by side.
    pub parallel: usize,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig {
            tasks: Vec::new(),
            specs: SpecChoice::Sampled,
            episodes: 50,
            seed: 1,
            greedy: false,
            parallel: 64,
        }
    }
}

/// One task's evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskEval {
    /// The task, as given.
    pub task: String,
    /// Episodes run.
    pub episodes: usize,
    /// The fraction that succeeded (the formula became true).
    pub success_rate: f32,
    /// The mean undiscounted return.
    pub mean_return: f32,
    /// The mean episode length in steps.
    pub mean_length: f32,
}

/// What [`evaluate`](crate::evaluate) found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Per task, in the order given.
    pub tasks: Vec<TaskEval>,
    /// The mean success rate over the tasks.
    pub mean_success: f32,
}

/// One episode to run.
#[derive(Clone, Debug)]
pub(crate) struct EpisodeJob {
    /// The task formula (Spot syntax).
    pub task: String,
    /// The reset seed.
    pub seed: u64,
}

/// How an episode went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EpisodeOutcome {
    pub success: bool,
    pub episode_return: f32,
    pub length: u32,
}

/// How a run's episodes act.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RunSettings<'a> {
    /// Their specs.
    pub specs: &'a SpecChoice,
    /// Greedy or sampled actions.
    pub greedy: bool,
    /// Episodes side by side.
    pub parallel: usize,
}

/// A pool of environments that run given episodes.
#[derive(Default)]
pub(crate) struct EpisodeRunner {
    envs: Vec<TaskEnv>,
    /// Per environment: task text → its formula in that environment's store.
    parsed: Vec<HashMap<String, Formula>>,
}

/// The policy, its device (without autodiff) and the shared task space, borrowed for a run.
pub(crate) struct Actor<'a> {
    pub model: &'a ActorCritic,
    pub device: &'a Device,
    pub space: &'a mut TaskSpace,
}

impl EpisodeRunner {
    fn ensure(&mut self, config: &TrainConfig, n: usize) -> Result<(), TrainError> {
        while self.envs.len() < n {
            self.envs.push(config.make_env()?);
            self.parsed.push(HashMap::new());
        }
        Ok(())
    }

    fn start(
        &mut self,
        slot: usize,
        job: &EpisodeJob,
        specs: &SpecChoice,
    ) -> Result<(), TrainError> {
        let env = &mut self.envs[slot];
        let formula = match self.parsed[slot].get(&job.task) {
            Some(&f) => f,
            None => {
                let f = env.set_formula(&job.task)?;
                self.parsed[slot].insert(job.task.clone(), f);
                f
            }
        };
        env.set_task_source(siams_env::TaskSource::Fixed(formula));
        match specs {
            SpecChoice::Sampled => env.set_spec_sampling(true),
            SpecChoice::Given(given) => {
                env.set_spec_sampling(false);
                for (prop, spec) in given {
                    env.set_spec(prop, *spec)?;
                }
            }
        }
        env.reset(job.seed);
        Ok(())
    }

    /// Runs every job to its end; outcomes in job order.
    pub async fn run(
        &mut self,
        config: &TrainConfig,
        actor: Actor<'_>,
        jobs: &[EpisodeJob],
        settings: RunSettings<'_>,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<EpisodeOutcome>, TrainError> {
        let Actor {
            model,
            device,
            space,
        } = actor;
        let RunSettings {
            specs,
            greedy,
            parallel,
        } = settings;
        let width = parallel.clamp(1, jobs.len().max(1));
        self.ensure(config, width)?;
        let mut outcomes: Vec<Option<EpisodeOutcome>> = vec![None; jobs.len()];
        let mut slots: Vec<Option<usize>> = vec![None; width];
        let mut next_job = 0;
        for s in 0..width {
            if next_job < jobs.len() {
                self.begin(&mut slots, s, next_job, jobs, specs)?;
                next_job += 1;
            }
        }
        let slot_ids: Vec<usize> = (0..width).collect();
        let obs_len = self.envs[0].observation_space().len();
        let max_symbols = model.config().max_symbols;
        let mut pixels: Vec<u8> = Vec::new();
        let mut features: Vec<f32> = Vec::new();
        let mut spec_rows: Vec<[f32; SPEC_DIM]> = Vec::new();
        let mut next: Vec<Option<usize>> = Vec::new();
        let mut formulas: Vec<Formula> = Vec::new();
        let mut active: Vec<usize> = Vec::new();
        while slots.iter().any(Option::is_some) {
            active.clear();
            active.extend(slot_ids.iter().copied().filter(|&s| slots[s].is_some()));
            pixels.clear();
            features.clear();
            spec_rows.clear();
            next.clear();
            formulas.clear();
            for &s in &active {
                let env = &self.envs[s];
                match env.observation() {
                    siams_env::Obs::Pixels(p) => pixels.extend_from_slice(p),
                    siams_env::Obs::Features(f) => features.extend_from_slice(f),
                }
                spec_rows.push(env.next_spec_vector());
                next.push(env.next_symbol());
                formulas.push(space.shared(Pool::Test, s, env, env.formula())?);
            }
            let obs = match config.obs {
                ObsMode::Pixels => HostObs::Pixels(&pixels),
                ObsMode::Features => HostObs::Features(&features, obs_len),
            };
            let input = space.input(
                &HostBatch {
                    obs,
                    specs: &spec_rows,
                    next: &next,
                    formulas: &formulas,
                },
                max_symbols,
                device,
            )?;
            let actions = choose_actions(model, &input, greedy, rng, device).await?;
            for (row, &s) in active.iter().enumerate() {
                let env = &mut self.envs[s];
                let action = env.action_space().clip(&actions.action(row));
                let step = env.step(&action)?;
                if step.terminated || step.truncated {
                    let outcome = EpisodeOutcome {
                        success: step.info.status == Status::True,
                        episode_return: step.info.episode_return,
                        length: step.info.episode_length,
                    };
                    if let Some(job) = slots[s] {
                        outcomes[job] = Some(outcome);
                    }
                    slots[s] = None;
                    if next_job < jobs.len() {
                        self.begin(&mut slots, s, next_job, jobs, specs)?;
                        next_job += 1;
                    }
                }
            }
        }
        Ok(outcomes
            .into_iter()
            .map(|o| {
                o.unwrap_or(EpisodeOutcome {
                    success: false,
                    episode_return: 0.0,
                    length: 0,
                })
            })
            .collect())
    }

    /// Starts job `job` in slot `s`.
    fn begin(
        &mut self,
        slots: &mut [Option<usize>],
        s: usize,
        job: usize,
        jobs: &[EpisodeJob],
        specs: &SpecChoice,
    ) -> Result<(), TrainError> {
        self.start(s, &jobs[job], specs)?;
        slots[s] = Some(job);
        Ok(())
    }
}

/// The actions `model` takes on `input` (on `device`): the most likely ones when `greedy`,
/// else sampled with noise from `rng`; read back in one async transaction.
pub(crate) async fn choose_actions(
    model: &ActorCritic,
    input: &siams_policy::PolicyInput,
    greedy: bool,
    rng: &mut ChaCha8Rng,
    device: &Device,
) -> Result<HostActions, TrainError> {
    let out = model.forward(input)?;
    let actions = if greedy {
        out.dist.mode()
    } else {
        out.dist.sample(out.dist.draw_noise(rng, device))?
    };
    Ok(read_batch(actions, Vec::new()).await?.0)
}

/// Aggregates per-episode outcomes into per-task numbers (`per_task` episodes each, tasks in
/// order).
pub(crate) fn summarise(
    tasks: &[String],
    outcomes: &[EpisodeOutcome],
    per_task: usize,
) -> EvalReport {
    let tasks: Vec<TaskEval> = tasks
        .iter()
        .enumerate()
        .map(|(i, task)| {
            let chunk = &outcomes[i * per_task..(i + 1) * per_task];
            let n = chunk.len().max(1) as f32;
            TaskEval {
                task: task.clone(),
                episodes: chunk.len(),
                success_rate: chunk.iter().filter(|o| o.success).count() as f32 / n,
                mean_return: chunk.iter().map(|o| o.episode_return).sum::<f32>() / n,
                mean_length: chunk.iter().map(|o| o.length as f32).sum::<f32>() / n,
            }
        })
        .collect();
    let mean_success = if tasks.is_empty() {
        0.0
    } else {
        tasks.iter().map(|t| t.success_rate).sum::<f32>() / tasks.len() as f32
    };
    EvalReport {
        tasks,
        mean_success,
    }
}

/// The jobs for `per_task` episodes of each task: task `i`'s episode `k` resets with
/// `episode_seed(seed, i, k)`.
pub(crate) fn jobs_for(tasks: &[String], per_task: usize, seed: u64) -> Vec<EpisodeJob> {
    let mut jobs = Vec::with_capacity(tasks.len() * per_task);
    for (i, task) in tasks.iter().enumerate() {
        for k in 0..per_task {
            jobs.push(EpisodeJob {
                task: task.clone(),
                seed: episode_seed(seed, i as u64, k as u64),
            });
        }
    }
    jobs
}
