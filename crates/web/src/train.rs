//! The training panel's session: a [`Trainer`] stepped by the page's Web Worker
//! (`web/train-worker.js`), with the backend it runs on and the data behind the panel's
//! charts and curriculum heatmap.
//!
//! The worker owns one [`TrainSession`]; the page talks to it with messages and gets plain
//! objects back ([`Progress`], [`SessionInfo`], [`Heatmap`]). Choosing the device is the wasm
//! wrapper's job (WebGPU when the browser has it, else `Device::flex()`); everything here is
//! plain Rust and tested natively.

use std::collections::HashMap;

use burn::tensor::Device;
use serde::Serialize;
use siams_train::{TrainConfig, Trainer, UpdateMetrics};

use crate::WebError;

/// Which backend a session trains on, as the panel shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Backend {
    /// `webgpu` or `cpu`.
    pub kind: &'static str,
    /// What the panel shows, e.g. "WebGPU (SwiftShader Device)" or "CPU (burn flex)".
    pub label: String,
    /// Why the CPU is used when WebGPU was asked for (`None` otherwise).
    pub fallback_reason: Option<String>,
}

impl Backend {
    /// burn's CPU backend, with the reason WebGPU is not used (if it was asked for).
    pub fn cpu(fallback_reason: Option<String>) -> Backend {
        Backend {
            kind: "cpu",
            label: "CPU (burn flex)".to_owned(),
            fallback_reason,
        }
    }

    /// burn's wgpu backend on the browser's WebGPU adapter `adapter`.
    pub fn webgpu(adapter: &str) -> Backend {
        let label = if adapter.is_empty() {
            "WebGPU".to_owned()
        } else {
            format!("WebGPU ({adapter})")
        };
        Backend {
            kind: "webgpu",
            label,
            fallback_reason: None,
        }
    }
}

/// What one [`TrainSession::step`] reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Progress {
    /// The update's metrics (CleanRL's names; `tests` on test updates).
    pub metrics: UpdateMetrics,
    /// Whether the run reached its step budget.
    pub done: bool,
    /// Why the run's helper workers were let go during this update (one failed: their shards
    /// are computed by the training worker from now on, to the same numbers); `null` if not.
    pub helpers_lost: Option<String>,
}

/// A curriculum task, as the heatmap's row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeatTask {
    /// The formula, in Spot syntax.
    pub task: String,
    /// Its level (number of symbols).
    pub level: usize,
}

/// One test, as the heatmap's column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeatTest {
    /// Updates done when it ran.
    pub update: u64,
    /// Environment steps done when it ran.
    pub env_steps: u64,
    /// The level it tested.
    pub level: usize,
    /// Per row of [`Heatmap::tasks`]: the task's success, `null` where it was not tested.
    pub success: Vec<Option<f32>>,
}

/// The paper's Fig. 5: every curriculum task × every test, brightness = success rate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Heatmap {
    /// The rows, level by level.
    pub tasks: Vec<HeatTask>,
    /// The columns, oldest first.
    pub tests: Vec<HeatTest>,
    /// How many tasks per level each test samples (`null`: all of them, as the paper), drawn
    /// from all the tested levels' tasks alike. The project samples nav2's tests (see
    /// `TestConfig::tasks_per_level` and `TestSampling`), so most of its cells stay blank.
    pub tasks_per_level: Option<usize>,
}

/// Where a session stands.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SessionInfo {
    /// The run's configuration.
    pub config: TrainConfig,
    /// The backend it trains on.
    pub backend: Backend,
    /// Updates done.
    pub updates: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// The curriculum level.
    pub level: usize,
    /// The scenario's highest level.
    pub max_level: usize,
}

/// The run the page's training form describes before anything in it is changed, for the
/// scenario named `scenario`: [`TrainConfig::default()`] for it with every scenario default
/// resolved (its step budget, entropy bonus and FiLM layers, [`TrainConfig::resolved`]), on the
/// `state` observation — the page's one choice of its own, since pixels train at a few hundred
/// steps a second on a CPU. The form's fields and selects are filled from it
/// (web/train-form.js), so no default of a config is written in the page.
pub fn form_defaults(scenario: &str) -> Result<TrainConfig, WebError> {
    let scenario: siams_env::Scenario = scenario.parse()?;
    Ok(TrainConfig {
        scenario,
        obs: siams_env::ObsMode::State,
        ..TrainConfig::default()
    }
    .resolved())
}

/// One training run in the page.
pub struct TrainSession {
    trainer: Trainer,
    backend: Backend,
    /// The heatmap's rows, level by level.
    rows: Vec<HeatTask>,
    /// Per level (index = level), each task's row: a test's column is filled in one pass
    /// over the tasks it ran.
    row_of: Vec<HashMap<String, usize>>,
}

impl TrainSession {
    /// A new run of `config` (a [`TrainConfig`] as JSON; missing fields take their defaults)
    /// on `device`. An unknown field or a bad value is an error naming it.
    pub fn new(config: &str, device: Device, backend: Backend) -> Result<TrainSession, WebError> {
        let config: TrainConfig = siams_train::json::from_str(config)?;
        let trainer = Trainer::new_on(config, device)?;
        Ok(TrainSession::of(trainer, backend))
    }

    /// A session of `trainer`, with the heatmap's rows indexed.
    fn of(trainer: Trainer, backend: Backend) -> TrainSession {
        let max_level = trainer.curriculum().max_level;
        let mut rows = Vec::new();
        let mut row_of = vec![HashMap::new(); max_level + 1];
        for (level, index) in row_of.iter_mut().enumerate().skip(1) {
            for task in trainer.tasks(level) {
                index.insert(task.clone(), rows.len());
                rows.push(HeatTask {
                    task: task.clone(),
                    level,
                });
            }
        }
        TrainSession {
            trainer,
            backend,
            rows,
            row_of,
        }
    }

    /// A run resumed from [`TrainSession::checkpoint`]'s bytes (a file the page saved) on
    /// `device`. A truncated, altered or mismatched file is an error saying what is wrong.
    pub fn from_checkpoint(
        bytes: &[u8],
        device: Device,
        backend: Backend,
    ) -> Result<TrainSession, WebError> {
        let trainer = Trainer::from_checkpoint_on(bytes, device)?;
        Ok(TrainSession::of(trainer, backend))
    }

    /// One rollout and PPO update (and a curriculum test when due). After the step budget
    /// it is an error: raise it with [`TrainSession::set_total_steps`].
    pub async fn step(&mut self) -> Result<Progress, WebError> {
        if self.trainer.done() {
            return Err(WebError::BudgetReached(self.trainer.config().step_budget()));
        }
        let metrics = self.trainer.step().await?;
        Ok(Progress {
            metrics,
            done: self.trainer.done(),
            helpers_lost: self.trainer.take_pool_failure(),
        })
    }

    /// Computes the minibatches' shards `1..` in `pool`'s helper workers from now on.
    pub fn set_shard_pool(&mut self, pool: Box<dyn siams_train::ShardPool>) {
        self.trainer.set_shard_pool(pool);
    }

    /// Changes the step budget (a run that reached it can go on).
    pub fn set_total_steps(&mut self, total_steps: u64) {
        self.trainer.set_total_steps(total_steps);
    }

    /// The whole training state as checkpoint bytes (what "Save" downloads, and what the world
    /// view's policy loads).
    pub async fn checkpoint(&self) -> Result<Vec<u8>, WebError> {
        Ok(self.trainer.checkpoint().await?)
    }

    /// Where the run stands.
    pub fn info(&self) -> SessionInfo {
        let c = self.trainer.curriculum();
        SessionInfo {
            config: self.trainer.config().clone(),
            backend: self.backend.clone(),
            updates: self.trainer.updates(),
            env_steps: self.trainer.env_steps(),
            level: c.level,
            max_level: c.max_level,
        }
    }

    /// Every task × every test so far (a resumed run keeps its tests).
    pub fn heatmap(&self) -> Heatmap {
        Heatmap {
            tasks: self.rows.clone(),
            tests: self.heat_tests_from(0),
            tasks_per_level: self.trainer.config().test_tasks_per_level(),
        }
    }

    /// The heatmap's columns of the tests from the `first` on (what a page that has the first
    /// `first` columns lacks), each filled in one pass over the tasks the test ran.
    pub fn heat_tests_from(&self, first: usize) -> Vec<HeatTest> {
        let history = &self.trainer.curriculum().history;
        history
            .get(first..)
            .unwrap_or_default()
            .iter()
            .map(|record| {
                let mut success = vec![None; self.rows.len()];
                for r in &record.tasks {
                    if let Some(&row) = self
                        .row_of
                        .get(r.level)
                        .and_then(|index| index.get(&r.task))
                    {
                        success[row] = Some(r.success);
                    }
                }
                HeatTest {
                    update: record.update,
                    env_steps: record.env_steps,
                    level: record.level,
                    success,
                }
            })
            .collect()
    }

    /// How many tests the run has had (the heatmap's columns).
    pub fn heat_test_count(&self) -> usize {
        self.trainer.curriculum().history.len()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use siams_train::block_on;

    /// A small state run whose second update tests the curriculum.
    pub(crate) const TINY: &str = r#"{"obs": "state", "seed": 2, "total_steps": 48,
        "ppo": {"envs": 2, "steps": 8, "minibatch_size": 8, "epochs": 1},
        "test": {"episodes_per_task": 1, "every_updates": 2, "parallel": 4}}"#;

    fn cpu() -> (Device, Backend) {
        (Device::flex(), Backend::cpu(None))
    }

    #[test]
    fn the_forms_defaults_are_the_configs_on_state() {
        for scenario in siams_env::Scenario::ALL {
            let defaults = form_defaults(scenario.name()).unwrap();
            let config = TrainConfig {
                scenario,
                ..TrainConfig::default()
            };
            assert_eq!(defaults.obs, siams_env::ObsMode::State);
            assert_eq!(defaults.seed, config.seed);
            assert_eq!(defaults.ppo.envs, config.ppo.envs);
            assert_eq!(defaults.total_steps, Some(scenario.paper_steps()));
            assert_eq!(defaults.ppo.entropy_coef, Some(config.entropy_coef()));
            defaults.validate().unwrap();
        }
        let err = form_defaults("nav9").unwrap_err();
        assert!(matches!(err, WebError::Env(_)), "{err}");
        assert!(err.to_string().contains("nav9"), "{err}");
    }

    #[test]
    fn steps_report_metrics_and_fill_the_heatmap() {
        let (device, backend) = cpu();
        let mut s = TrainSession::new(TINY, device, backend).unwrap();
        let h = s.heatmap();
        assert!(h.tests.is_empty());
        assert_eq!(h.tasks_per_level, None, "nav1 tests every task");
        assert!(h.tasks.iter().any(|t| t.level == 1) && h.tasks.iter().any(|t| t.level == 2));
        let first = block_on(s.step()).unwrap();
        assert_eq!((first.metrics.update, first.done), (1, false));
        let second = block_on(s.step()).unwrap();
        assert!(second.metrics.tests.is_some());
        let h = s.heatmap();
        assert_eq!(h.tests.len(), 1);
        // The page gets each new column once: the columns from n on are the heatmap's.
        assert_eq!(s.heat_test_count(), 1);
        assert_eq!(s.heat_tests_from(0), h.tests);
        assert!(s.heat_tests_from(1).is_empty());
        assert!(s.heat_tests_from(5).is_empty(), "past the end: none");
        let column = &h.tests[0];
        assert_eq!(column.success.len(), h.tasks.len());
        // Level 1 is tested, the levels above are not.
        for (row, cell) in h.tasks.iter().zip(&column.success) {
            assert_eq!(cell.is_some(), row.level == 1, "{row:?}");
        }
        let info = s.info();
        assert_eq!((info.updates, info.env_steps, info.level), (2, 32, 1));
        assert_eq!(info.backend.kind, "cpu");
    }

    #[test]
    fn the_budget_ends_a_run_until_it_is_raised() {
        let (device, backend) = cpu();
        let mut s = TrainSession::new(TINY, device, backend).unwrap();
        for _ in 0..3 {
            block_on(s.step()).unwrap();
        }
        let err = block_on(s.step()).unwrap_err();
        assert!(matches!(err, WebError::BudgetReached(48)), "{err}");
        assert!(err.to_string().contains("48 steps"), "{err}");
        s.set_total_steps(64);
        assert!(block_on(s.step()).unwrap().done);
    }

    #[test]
    fn checkpoints_resume_with_their_tests_and_bad_files_are_errors() {
        let (device, backend) = cpu();
        let mut s = TrainSession::new(TINY, device, backend).unwrap();
        block_on(s.step()).unwrap();
        block_on(s.step()).unwrap();
        let bytes = block_on(s.checkpoint()).unwrap();
        let (device, backend) = cpu();
        let resumed = TrainSession::from_checkpoint(&bytes, device, backend).unwrap();
        assert_eq!(resumed.info().updates, 2);
        assert_eq!(resumed.heatmap(), s.heatmap());
        let (device, backend) = cpu();
        let err = TrainSession::from_checkpoint(&bytes[..bytes.len() / 2], device, backend)
            .err()
            .unwrap();
        assert!(matches!(err, WebError::Train(_)), "{err}");
        let err = err.to_string();
        assert!(err.contains("truncated") || err.contains("ends"), "{err}");
    }

    #[test]
    fn bad_configurations_name_the_field() {
        let bad = |json: &str| {
            let (device, backend) = cpu();
            TrainSession::new(json, device, backend)
                .err()
                .unwrap()
                .to_string()
        };
        assert!(bad(r#"{"ppo": {"envs": 0}}"#).contains("ppo.envs"));
        assert!(bad(r#"{"methd": "care"}"#).contains("methd"));
        assert!(bad("not json").contains("configuration"));
    }

    #[test]
    fn backends_say_what_they_are() {
        assert_eq!(Backend::webgpu("SwiftShader").label, "WebGPU (SwiftShader)");
        let cpu = Backend::cpu(Some("no adapter".into()));
        assert_eq!(
            (cpu.kind, cpu.fallback_reason.as_deref()),
            ("cpu", Some("no adapter"))
        );
    }
}
