//! `siams bench train`: how fast the policy runs and trains.
//!
//! `ppo_update`: samples per second of one full PPO update — the default batch of 2048 samples
//! (16 environments × 128 steps), 4 epochs of minibatches of 256 — divided into 2048: SIAMS on
//! navigation scenario 1 with the symbol curriculum, for pixels and states. Only the update
//! is timed (its rollout and the curriculum tests are not; tests are off).
//!
//! Pixels are measured with each convolution ([`ConvImpl`]: siams's im2col and burn's
//! conv2d), states once (they have no convolution).
//!
//! `forward`: observations per second through one policy forward without gradients, at batch
//! sizes [`FORWARD_BATCHES`], for pixels and states. Each timed forward builds the batch's
//! input from host buffers through the trainer's own path ([`TaskSpace::input`]: observation
//! tensors, spec vectors, one-hot next symbols and the deduplicated formula graphs), runs the
//! network, and reads the action distribution and value back, as a rollout step does. The observations are real ones from navigation resets, and the
//! formulas are drawn from navigation scenario 1's curriculum (all levels), seeded.

use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use burn::tensor::Device;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use siams_env::{Env, Obs as EnvObs, ObsMode, TaskSource};
use siams_ltl::Formula;
use siams_policy::{ActorCritic, ConvImpl, DistParams, Method};
use siams_train::{HostBatch, HostObs, TaskSpace, TestConfig, TrainConfig, Trainer};

use super::{BenchConfig, measure, rate, thousands};
use crate::device::DeviceArg;

/// The batch sizes of the `forward` measurements.
pub const FORWARD_BATCHES: [usize; 3] = [1, 16, 256];

/// One measurement, printed by `--json` as `{"bench": "train", "what": "forward", "method",
/// "obs", "conv", "device", "batch", "threads", "per_s"}` or `{"bench": "train", "what":
/// "ppo_update", "method", "obs", "conv", "device", "threads", "samples_per_s"}`.
#[derive(Clone, Debug, Serialize)]
pub struct TrainMeasurement {
    /// Which benchmark: `"train"`.
    pub bench: &'static str,
    /// What was timed: `"forward"` or `"ppo_update"`.
    pub what: &'static str,
    /// The policy's method.
    pub method: Method,
    /// The observation mode.
    pub obs: ObsMode,
    /// The convolution the pixel CNN ran (`auto` for states, which have none).
    pub conv: ConvImpl,
    /// Where the policy ran (`--device`).
    pub device: &'static str,
    /// The forward's batch size (not printed for `ppo_update`, whose batch is 2048).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batch: Option<usize>,
    /// Threads the backend may use.
    pub threads: usize,
    /// Forward: observations per timed second, rounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub per_s: Option<u64>,
    /// PPO update: samples per timed second, rounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples_per_s: Option<u64>,
    /// Observations timed.
    #[serde(skip)]
    pub samples: u64,
    /// The time spent on them.
    #[serde(skip)]
    pub timed: Duration,
}

/// Runs every measurement of `siams bench train` on `device`.
pub fn run_train(config: &BenchConfig, device: DeviceArg) -> Result<Vec<TrainMeasurement>> {
    run_with(config, device, &[ObsMode::Pixels, ObsMode::State])
}

/// The measurements, with PPO updates timed for `update_modes` only (a pixel update takes
/// tens of seconds: the unit test skips it).
fn run_with(
    config: &BenchConfig,
    device_arg: DeviceArg,
    update_modes: &[ObsMode],
) -> Result<Vec<TrainMeasurement>> {
    config.check()?;
    let device = device_arg.device()?;
    let mut out = Vec::new();
    for threads in thread_counts() {
        // burn's CPU backend runs its kernels on the current rayon pool.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        pool.install(|| -> Result<()> {
            for (obs, conv) in settings(update_modes) {
                let mut trainer = update_trainer(obs, conv, config.seed, &device)?;
                let (samples, timed) = measure(config.seconds, || {
                    let m = trainer.step_blocking()?;
                    let samples = trainer.config().ppo.batch_size() as u64;
                    Ok((samples, Duration::from_secs_f64(m.update_seconds)))
                })?;
                out.push(TrainMeasurement {
                    bench: "train",
                    what: "ppo_update",
                    method: Method::Siams,
                    obs,
                    conv,
                    device: device_arg.name(),
                    batch: None,
                    threads,
                    per_s: None,
                    samples_per_s: Some(rate(samples, timed)),
                    samples,
                    timed,
                });
            }
            for (obs, conv) in settings(&[ObsMode::Pixels, ObsMode::State]) {
                let mut bench = ForwardBench::new(obs, conv, Method::Siams, config.seed, &device)?;
                for batch in FORWARD_BATCHES {
                    let (samples, timed) = measure(config.seconds, || bench.forward(batch))?;
                    out.push(TrainMeasurement {
                        bench: "train",
                        what: "forward",
                        method: Method::Siams,
                        obs,
                        conv,
                        device: device_arg.name(),
                        batch: Some(batch),
                        threads,
                        per_s: Some(rate(samples, timed)),
                        samples_per_s: None,
                        samples,
                        timed,
                    });
                }
            }
            Ok(())
        })?;
    }
    Ok(out)
}

/// Each observation mode with each convolution it can run.
fn settings(modes: &[ObsMode]) -> Vec<(ObsMode, ConvImpl)> {
    let mut out = Vec::new();
    for &obs in modes {
        match obs {
            ObsMode::Pixels => out.extend(ConvImpl::ALL.map(|conv| (obs, conv))),
            ObsMode::State => out.push((obs, ConvImpl::Auto)),
        }
    }
    out
}

/// A trainer with the default PPO batch and no curriculum tests, for `ppo_update`.
fn update_trainer(obs: ObsMode, conv: ConvImpl, seed: u64, device: &Device) -> Result<Trainer> {
    let config = TrainConfig {
        obs,
        conv,
        seed,
        total_steps: Some(u64::MAX),
        test: TestConfig {
            every_updates: 0,
            ..TestConfig::default()
        },
        ..TrainConfig::default()
    };
    Ok(Trainer::new_on(config, device.clone())?)
}

/// 1, and every core when there are more.
pub fn thread_counts() -> Vec<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores > 1 { vec![1, cores] } else { vec![1] }
}

/// The fixed inputs of the forward measurements: a policy, observations, specs, formulas, and
/// the trainer's own task space that uploads them.
struct ForwardBench {
    device: Device,
    policy: ActorCritic,
    max_symbols: usize,
    space: TaskSpace,
    obs_mode: ObsMode,
    obs_len: usize,
    pixels: Vec<u8>,
    states: Vec<f32>,
    specs: Vec<[f32; siams_spec::SPEC_DIM]>,
    next: Vec<Option<usize>>,
    formulas: Vec<Formula>,
}

impl ForwardBench {
    fn new(
        obs_mode: ObsMode,
        conv: ConvImpl,
        method: Method,
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        let batch = *FORWARD_BATCHES.iter().max().unwrap_or(&1);
        let train = TrainConfig {
            obs: obs_mode,
            conv,
            method,
            ..TrainConfig::default()
        };
        let scenario = train.scenario;
        let mut env = train.make_env()?;
        env.set_task_source(TaskSource::Curriculum {
            level: scenario.max_level(),
        });
        let mut space = TaskSpace::new(&train)?;
        let curriculum = scenario.curriculum(&mut space.store)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut pixels, mut states, mut specs, mut next, mut formulas) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for i in 0..batch {
            match env.reset(seed.wrapping_add(i as u64)) {
                EnvObs::Pixels(p) => pixels.extend_from_slice(p),
                EnvObs::State(f) => states.extend_from_slice(f),
            }
            specs.push(env.next_spec_vector());
            let task = curriculum.sample(scenario.max_level(), &mut rng);
            next.push(task.symbols.first().copied());
            formulas.push(task.formula);
        }
        let config = train.policy_config()?;
        let device = device.clone();
        let policy = config.init(&device)?;
        Ok(ForwardBench {
            device,
            policy,
            max_symbols: config.max_symbols,
            space,
            obs_mode,
            obs_len: env.observation_space().len(),
            pixels,
            states,
            specs,
            next,
            formulas,
        })
    }

    /// One timed forward of the first `batch` samples: `(batch, elapsed)`.
    fn forward(&mut self, batch: usize) -> Result<(u64, Duration)> {
        let start = Instant::now();
        let obs = match self.obs_mode {
            ObsMode::Pixels => HostObs::Pixels(&self.pixels[..batch * siams_env::PIXELS_LEN]),
            ObsMode::State => HostObs::State(&self.states[..batch * self.obs_len], self.obs_len),
        };
        let host = HostBatch {
            obs,
            specs: &self.specs[..batch],
            next: &self.next[..batch],
            formulas: &self.formulas[..batch],
        };
        let input = self.space.input(&host, self.max_symbols, &self.device)?;
        let out = self.policy.forward(&input)?;
        let DistParams::Categorical { logits } = out.dist else {
            return Err(anyhow!("the navigation policy has a categorical head"));
        };
        // Reading the results back makes the timing include the whole computation.
        let read = logits.into_data().num_elements() + out.value.into_data().num_elements();
        std::hint::black_box(read);
        Ok((batch as u64, start.elapsed()))
    }
}

/// The measurements as a table a person reads.
pub fn table(measurements: &[TrainMeasurement]) -> String {
    let mut out = format!(
        "{:<10} {:<7} {:<7} {:<5} {:<8} {:>6} {:>8} {:>14} {:>10} {:>10}\n",
        "what",
        "method",
        "obs",
        "conv",
        "device",
        "batch",
        "threads",
        "samples/s",
        "samples",
        "timed"
    );
    for m in measurements {
        out.push_str(&format!(
            "{:<10} {:<7} {:<7} {:<5} {:<8} {:>6} {:>8} {:>14} {:>10} {:>8.3} s\n",
            m.what,
            format!("{:?}", m.method).to_lowercase(),
            format!("{:?}", m.obs).to_lowercase(),
            m.conv.name(),
            m.device,
            m.batch.map_or_else(|| "2048".to_owned(), |b| b.to_string()),
            m.threads,
            thousands(m.per_s.or(m.samples_per_s).unwrap_or(0)),
            thousands(m.samples),
            m.timed.as_secs_f64()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn updates_and_forwards_are_measured_for_both_observations_and_thread_counts() {
        let config = BenchConfig {
            seconds: 0.001,
            seed: 2,
        };
        let measurements = run_with(&config, DeviceArg::Cpu, &[ObsMode::State]).unwrap();
        // One update (state) and forwards for pixels with both convolutions and for states.
        let per_thread_count = 1 + 3 * FORWARD_BATCHES.len();
        assert_eq!(measurements.len(), per_thread_count * thread_counts().len());
        for m in &measurements {
            let json = serde_json::to_value(m).unwrap();
            assert_eq!(json["bench"], "train");
            assert_eq!(json["method"], "siams");
            let keys: Vec<&str> = json.as_object().unwrap().keys().map(|k| &**k).collect();
            if m.what == "forward" {
                assert!(
                    m.samples >= m.batch.unwrap() as u64 && m.per_s > Some(0),
                    "{m:?}"
                );
                assert_eq!(
                    keys,
                    [
                        "batch", "bench", "conv", "device", "method", "obs", "per_s", "threads",
                        "what"
                    ]
                );
            } else {
                assert_eq!(m.what, "ppo_update");
                assert!(m.samples >= 2048 && m.samples_per_s > Some(0), "{m:?}");
                assert_eq!(
                    keys,
                    [
                        "bench",
                        "conv",
                        "device",
                        "method",
                        "obs",
                        "samples_per_s",
                        "threads",
                        "what"
                    ]
                );
            }
        }
        assert_eq!(table(&measurements).lines().count(), measurements.len() + 1);
    }
}
