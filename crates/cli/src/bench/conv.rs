//! `siams bench conv`: the pixel CNN's convolution layers one at a time, with each
//! convolution ([`ConvImpl`]).
//!
//! For every layer of the default CNN (`3→32 5×5 /2`, `32→32 5×5 /2`, `32→32 4×4 /2` on an
//! 80×60 image) at batch [`BATCH`] (a PPO minibatch), on 1 and all cores, three timings:
//! - `forward`: conv + bias + ReLU on the CPU device, no gradients (a rollout step);
//! - `weight_grad`: forward and backward of `Σ out ⊙ r` on the autodiff device with the
//!   weight's and bias's gradients only (what layer 1 computes in training: its input is
//!   the observation);
//! - `all_grads`: the same with the input's gradient too (layers 2 and 3).
//!
//! The backward's own cost is `weight_grad − forward` and the input gradient's `all_grads −
//! weight_grad` (the autodiff forward costs about what the plain one does).

use std::time::{Duration, Instant};

use anyhow::Result;
use burn::tensor::{Device, Distribution, Tensor};
use serde::Serialize;
use siams_policy::conv::conv2d_relu;
use siams_policy::{CnnConfig, ConvImpl};

use super::train::thread_counts;
use super::{BenchConfig, measure, rate};

/// Samples per timed batch (the PPO minibatch).
pub const BATCH: usize = 256;

/// What one measurement timed.
pub const WHATS: [&str; 3] = ["forward", "weight_grad", "all_grads"];

/// One measurement, printed by `--json` as `{"bench": "conv", "what", "layer", "conv",
/// "batch", "threads", "samples_per_s", "ms_per_batch"}`.
#[derive(Clone, Debug, Serialize)]
pub struct ConvMeasurement {
    /// Which benchmark: `"conv"`.
    pub bench: &'static str,
    /// `forward`, `weight_grad` or `all_grads` (see the module docs).
    pub what: &'static str,
    /// The layer, 1 to 3.
    pub layer: usize,
    /// The convolution that ran.
    pub conv: ConvImpl,
    /// Samples per batch.
    pub batch: usize,
    /// Threads the backend may use.
    pub threads: usize,
    /// Samples per timed second, rounded.
    pub samples_per_s: u64,
    /// Milliseconds per batch, to 0.01.
    pub ms_per_batch: f64,
}

/// Runs every measurement of `siams bench conv`.
pub fn run_conv(config: &BenchConfig) -> Result<Vec<ConvMeasurement>> {
    run_with(config, BATCH)
}

/// The measurements at `batch` samples (the unit test uses a small one).
fn run_with(config: &BenchConfig, batch: usize) -> Result<Vec<ConvMeasurement>> {
    config.check()?;
    let mut out = Vec::new();
    for threads in thread_counts() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        pool.install(|| -> Result<()> {
            for conv in ConvImpl::ALL {
                for what in WHATS {
                    let grads = what != "forward";
                    let device = if grads {
                        Device::flex().autodiff()
                    } else {
                        Device::flex()
                    };
                    device.seed(config.seed);
                    let cnn_config = CnnConfig {
                        conv,
                        ..CnnConfig::default()
                    };
                    let cnn = cnn_config.init(&device)?;
                    let mut input = cnn.input_shape();
                    for (i, layer) in cnn.convs.iter().enumerate() {
                        let [c, h, w] = input;
                        let [oc, oh, ow] = cnn.layer_shapes()[i];
                        let normal = Distribution::Normal(0.0, 1.0);
                        let x = Tensor::<4>::random([batch, c, h, w], normal, &device);
                        let r = Tensor::<4>::random([batch, oc, oh, ow], normal, &device);
                        let (samples, timed) = measure(config.seconds, || {
                            let start = Instant::now();
                            let x = if what == "all_grads" {
                                x.clone().require_grad()
                            } else {
                                x.clone()
                            };
                            let y = conv2d_relu(layer, x, conv);
                            if grads {
                                std::hint::black_box((y * r.clone()).sum().backward());
                            } else {
                                std::hint::black_box(y);
                            }
                            Ok((batch as u64, start.elapsed()))
                        })?;
                        out.push(ConvMeasurement {
                            bench: "conv",
                            what,
                            layer: i + 1,
                            conv,
                            batch,
                            threads,
                            samples_per_s: rate(samples, timed),
                            ms_per_batch: ms_per_batch(samples, timed, batch),
                        });
                        input = cnn.layer_shapes()[i];
                    }
                }
            }
            Ok(())
        })?;
    }
    Ok(out)
}

/// Milliseconds per batch of `batch` samples, to 0.01.
fn ms_per_batch(samples: u64, timed: Duration, batch: usize) -> f64 {
    let batches = samples as f64 / batch as f64;
    (timed.as_secs_f64() * 1e5 / batches.max(1e-9)).round() / 100.0
}

/// The measurements as a table a person reads.
pub fn table(measurements: &[ConvMeasurement]) -> String {
    let mut out = format!(
        "{:<12} {:>5} {:<5} {:>6} {:>8} {:>12} {:>10}\n",
        "what", "layer", "conv", "batch", "threads", "samples/s", "ms/batch"
    );
    for m in measurements {
        out.push_str(&format!(
            "{:<12} {:>5} {:<5} {:>6} {:>8} {:>12} {:>10.2}\n",
            m.what,
            m.layer,
            m.conv.name(),
            m.batch,
            m.threads,
            super::thousands(m.samples_per_s),
            m.ms_per_batch
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_layer_convolution_and_timing_is_measured() {
        let config = BenchConfig {
            seconds: 0.001,
            seed: 3,
        };
        let measurements = run_with(&config, 2).unwrap();
        let per_thread_count = 3 * ConvImpl::ALL.len() * WHATS.len();
        assert_eq!(measurements.len(), per_thread_count * thread_counts().len());
        for m in &measurements {
            assert!(m.samples_per_s > 0 && m.ms_per_batch >= 0.0, "{m:?}");
            let json = serde_json::to_value(m).unwrap();
            assert_eq!(json["bench"], "conv");
            assert!(["auto", "burn"].contains(&json["conv"].as_str().unwrap()));
        }
        assert_eq!(table(&measurements).lines().count(), measurements.len() + 1);
    }
}
