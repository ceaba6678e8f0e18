//! The curriculum test: the active levels' tasks (for nav2 a fresh sample of them), each
//! played `test.episodes_per_task` times from fresh starts and specs of the test's own stream;
//! the curriculum records the result and applies its rule.

use burn::module::Module;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use siams_env::episode_seed;

use super::{RNG_STREAM, TEST_INDEX_STREAM, TEST_STREAM, Trainer};
use crate::curriculum::TaskResult;
use crate::eval::{Actor, EpisodeJob, RunSettings, SPEC_STREAM, Specs};
use crate::test_sample::{test_size, test_tasks};
use crate::{MAX_EVAL_EPISODES, TrainConfig, TrainError};

impl Trainer {
    /// Runs a curriculum test of the active levels' tasks, records it and applies the
    /// strategy's rule; returns every tested task's success.
    pub(super) async fn test(&mut self) -> Result<Vec<TaskResult>, TrainError> {
        let per_task = self.config.test.episodes_per_task;
        let test_index = self.curriculum.history.len() as u64;
        // Each test has its own stream: fresh starts, specs and task samples every time.
        let base = episode_seed(
            self.config.seed ^ TEST_STREAM,
            TEST_INDEX_STREAM,
            test_index,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(episode_seed(base, RNG_STREAM, 0));
        let (tested, jobs) = self.test_jobs(base, &mut rng);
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

    /// The tasks a test with stream `base` plays, with their levels, and its episodes: the
    /// active levels' tasks (or `rng`'s sample of them), `test.episodes_per_task` episodes
    /// each, seeded by the task's place among all the curriculum's tasks.
    fn test_jobs(
        &self,
        base: u64,
        rng: &mut ChaCha8Rng,
    ) -> (Vec<(String, usize)>, Vec<EpisodeJob>) {
        let per_task = self.config.test.episodes_per_task;
        let mut tested: Vec<(String, usize)> = Vec::new();
        let mut jobs: Vec<EpisodeJob> = Vec::new();
        let sizes: Vec<usize> = self.tasks.iter().map(Vec::len).collect();
        let active = self.curriculum.active_levels();
        let chosen = test_tasks(
            &sizes,
            (*active.start(), *active.end()),
            self.config.test_tasks_per_level(),
            self.config.test.sampling,
            rng,
        );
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
        (tested, jobs)
    }
}

/// The largest curriculum test (every level active) runs at most [`MAX_EVAL_EPISODES`]
/// episodes.
pub(super) fn check_test_size(
    config: &TrainConfig,
    tasks: &[Vec<String>],
) -> Result<(), TrainError> {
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
