//! `siams bench env`: environment steps per second, rendering and the taskable wrapper
//! included.
//!
//! For each world (`nav`, `arm`) and observation mode (`pixels`, `state`), a [`VecEnv`] of
//! 1 environment on 1 thread, of [`BATCH_ENVS`] environments on 1 thread, and of
//! [`BATCH_ENVS`] on every core, steps under a uniformly random policy with auto-reset. Each
//! environment runs the task [`NAV_TASK`] or [`ARM_TASK`] with specs sampled at every reset, as
//! in training. The random actions of a batch are drawn before its timed part; the rate is
//! environment steps (one per environment per batch step) per timed second.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::Result;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use siams_env::{Action, ObsMode, Scenario, Space, TaskEnv, VecEnv};

use super::{BenchConfig, measure, rate, thousands};

/// The navigation task every benchmark environment runs.
pub const NAV_TASK: &str = "F(reach_redbox & F check_letter_left)";
/// The arm task every benchmark environment runs.
pub const ARM_TASK: &str = "F(read_meter & F check_rust_valve)";
/// The number of environments of the batched measurements.
pub const BATCH_ENVS: usize = 16;
/// Batch steps per timed batch.
const STEPS_PER_BATCH: usize = 32;

/// One measurement, printed by `--json` as
/// `{"bench": "env", "env", "obs", "envs", "threads", "steps_per_s"}`.
#[derive(Clone, Debug, Serialize)]
pub struct EnvMeasurement {
    /// Which benchmark: `"env"`.
    pub bench: &'static str,
    /// The world: `"nav"` or `"arm"`.
    pub env: &'static str,
    /// The observation mode.
    pub obs: ObsMode,
    /// How many environments stepped together.
    pub envs: usize,
    /// How many threads stepped them.
    pub threads: usize,
    /// Environment steps per timed second, rounded.
    pub steps_per_s: u64,
    /// How many environment steps were timed.
    #[serde(skip)]
    pub steps: u64,
    /// The time spent in them.
    #[serde(skip)]
    pub timed: Duration,
}

/// The batch shapes measured: `(environments, threads)`.
pub fn shapes() -> Vec<(usize, usize)> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut shapes = vec![(1, 1), (BATCH_ENVS, 1)];
    if cores > 1 {
        shapes.push((BATCH_ENVS, cores.min(BATCH_ENVS)));
    }
    shapes
}

/// Runs every measurement of `siams bench env`.
pub fn run_env(config: &BenchConfig) -> Result<Vec<EnvMeasurement>> {
    config.check()?;
    let mut out = Vec::new();
    for (env, scenario, task) in [
        ("nav", Scenario::Nav1, NAV_TASK),
        ("arm", Scenario::Arm, ARM_TASK),
    ] {
        for obs in [ObsMode::Pixels, ObsMode::State] {
            for (envs, threads) in shapes() {
                let mut batch = batch(scenario, task, obs, envs, config.seed)?;
                batch.set_threads(threads);
                let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
                let space = batch
                    .env(0)
                    .map(|e| e.world().action_space())
                    .unwrap_or(Space::Discrete { n: 1 });
                let mut actions = vec![Action::Discrete(0); envs * STEPS_PER_BATCH];
                let (steps, timed) = measure(config.seconds, || {
                    for action in &mut actions {
                        *action = random_action(&space, &mut rng);
                    }
                    let start = Instant::now();
                    for step in actions.chunks(envs) {
                        batch.step(step)?;
                    }
                    black_box(batch.rewards());
                    Ok(((envs * STEPS_PER_BATCH) as u64, start.elapsed()))
                })?;
                out.push(EnvMeasurement {
                    bench: "env",
                    env,
                    obs,
                    envs,
                    threads: batch.threads(),
                    steps_per_s: rate(steps, timed),
                    steps,
                    timed,
                });
            }
        }
    }
    Ok(out)
}

/// `envs` environments of `scenario` running `task` with sampled specs.
fn batch(scenario: Scenario, task: &str, obs: ObsMode, envs: usize, seed: u64) -> Result<VecEnv> {
    let mut list = Vec::with_capacity(envs);
    for _ in 0..envs {
        let mut e = TaskEnv::new(scenario, obs)?;
        e.set_formula(task)?;
        e.set_spec_sampling(true);
        list.push(e);
    }
    Ok(VecEnv::new(list, seed)?)
}

/// A uniformly random action of `space`.
fn random_action(space: &Space, rng: &mut ChaCha8Rng) -> Action {
    match space {
        Space::Discrete { n } => Action::Discrete(rng.random_range(0..*n)),
        Space::Box { low, high, .. } => Action::Continuous(std::array::from_fn(|_| {
            siams_spec::uniform(rng, *low, *high)
        })),
    }
}

/// The measurements as a table a person reads.
pub fn table(measurements: &[EnvMeasurement]) -> String {
    let mut out = format!(
        "{:<5} {:<9} {:>5} {:>8} {:>14} {:>12} {:>10}\n",
        "env", "obs", "envs", "threads", "steps/s", "steps", "timed"
    );
    for m in measurements {
        out.push_str(&format!(
            "{:<5} {:<9} {:>5} {:>8} {:>14} {:>12} {:>8.3} s\n",
            m.env,
            format!("{:?}", m.obs).to_lowercase(),
            m.envs,
            m.threads,
            thousands(m.steps_per_s),
            thousands(m.steps),
            m.timed.as_secs_f64()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_world_mode_and_shape_is_measured() {
        let config = BenchConfig {
            seconds: 0.002,
            seed: 1,
        };
        let measurements = run_env(&config).unwrap();
        assert_eq!(measurements.len(), 2 * 2 * shapes().len());
        for m in &measurements {
            assert!(m.steps > 0 && m.steps_per_s > 0, "{m:?}");
            let json = serde_json::to_value(m).unwrap();
            let keys: Vec<&str> = json.as_object().unwrap().keys().map(|k| &**k).collect();
            assert_eq!(
                keys,
                ["bench", "env", "envs", "obs", "steps_per_s", "threads"]
            );
            assert_eq!(json["bench"], "env");
            assert!(json["obs"] == "pixels" || json["obs"] == "state");
        }
        assert_eq!(table(&measurements).lines().count(), measurements.len() + 1);
    }
}
