//! `siams bench ltl`: how fast the LTL engine samples and progresses tasks.
//!
//! For each of LTL2Action's three default samplers ([`Sampler::LTL2ACTION_DEFAULTS`]) and each
//! [`Mode`], one measurement: a short warm-up, then about `seconds` of wall-clock time running
//! the mode in batches. Only the operation being measured is timed (with [`Instant`]); the
//! set-up around it (sampling the formulas to progress, drawing the episode's steps) is not, and
//! the rate is operations per *timed* second. Single-threaded and seeded: every measurement
//! starts from a fresh [`Store`] and `ChaCha8Rng::seed_from_u64(seed)`, so `episode` and
//! `episode_memo` progress the same formulas along the same steps.
//!
//! Propositions are LTL2Action's letter-environment letters `a`..`l` ([`PROPS`]); a random step
//! has no true proposition with probability [`EMPTY_STEP_PROBABILITY`], otherwise exactly one,
//! drawn uniformly.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::Result;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use siams_ltl::sample::Sampler;
use siams_ltl::{Formula, ProgressionCache, Prop, PropSet, Status, Store};

use super::{BenchConfig, measure, rate, thousands};

/// The propositions the benchmark's formulas and steps use: the letters of LTL2Action's letter
/// environment.
pub const PROPS: [&str; 12] = ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l"];

/// The most steps of one benchmark episode (it ends earlier when the task is decided).
pub const EPISODE_STEPS: usize = 75;

/// The probability that a random step has no true proposition.
pub const EMPTY_STEP_PROBABILITY: f64 = 0.5;

/// Formulas sampled (mode `sample`) or progressed (mode `single`) per timed batch.
const BATCH: usize = 256;

/// Episodes per batch (modes `episode` and `episode_memo`).
const EPISODE_BATCH: usize = 16;

/// A measurement's store is replaced by a fresh one (untimed) once it holds this many formulas,
/// so a long measurement's memory stays bounded.
pub const STORE_RESET_AT: usize = 1 << 20;

/// What one measurement times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Sampling a formula.
    Sample,
    /// One progression of a freshly sampled formula through a random step.
    Single,
    /// Progressions along random episodes of up to [`EPISODE_STEPS`] steps, stopping when the
    /// task is decided: the training hot loop, calling [`Store::progress`] directly.
    Episode,
    /// The same episodes through a [`ProgressionCache`] kept for the whole measurement, as the
    /// training wrapper does.
    EpisodeMemo,
}

impl Mode {
    /// Every mode, in the order measured and printed.
    pub const ALL: [Mode; 4] = [Mode::Sample, Mode::Single, Mode::Episode, Mode::EpisodeMemo];

    /// The mode's name, as in the JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Sample => "sample",
            Mode::Single => "single",
            Mode::Episode => "episode",
            Mode::EpisodeMemo => "episode_memo",
        }
    }

    /// What the mode counts, for the table.
    pub fn unit(self) -> &'static str {
        match self {
            Mode::Sample => "formulas/s",
            Mode::Single | Mode::Episode | Mode::EpisodeMemo => "progressions/s",
        }
    }
}

/// One measurement, printed by `--json` as
/// `{"bench": "ltl", "sampler": …, "mode": …, "per_s": …}`.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    /// Which benchmark: `"ltl"`.
    pub bench: &'static str,
    /// The sampler's name, e.g. `"Eventually_1_5_1_4"`.
    pub sampler: String,
    /// What was timed.
    pub mode: Mode,
    /// Operations per timed second, rounded.
    pub per_s: u64,
    /// How many operations were timed.
    #[serde(skip)]
    pub operations: u64,
    /// The time spent in the timed operations.
    #[serde(skip)]
    pub timed: Duration,
}

/// Runs every measurement of `siams bench ltl`: the three default samplers × every [`Mode`].
pub fn run_ltl(config: &BenchConfig) -> Result<Vec<Measurement>> {
    config.check()?;
    let mut out = Vec::new();
    for name in Sampler::LTL2ACTION_DEFAULTS {
        let sampler: Sampler = name.parse()?;
        for mode in Mode::ALL {
            let mut bench = LtlBench::new(sampler, config.seed)?;
            let (operations, timed) = measure(config.seconds, || bench.batch(mode))?;
            let per_s = rate(operations, timed);
            out.push(Measurement {
                bench: "ltl",
                sampler: sampler.to_string(),
                mode,
                per_s,
                operations,
                timed,
            });
        }
    }
    Ok(out)
}

/// The state of one measurement.
struct LtlBench {
    sampler: Sampler,
    store: Store,
    props: Vec<Prop>,
    rng: ChaCha8Rng,
    cache: ProgressionCache,
    formulas: Vec<Formula>,
    steps: Vec<PropSet>,
}

impl LtlBench {
    fn new(sampler: Sampler, seed: u64) -> Result<Self> {
        let mut bench = LtlBench {
            sampler,
            store: Store::new(),
            props: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            cache: ProgressionCache::new(),
            formulas: Vec::with_capacity(BATCH),
            steps: Vec::with_capacity(BATCH.max(EPISODE_STEPS)),
        };
        bench.reset_store()?;
        Ok(bench)
    }

    /// A fresh store with the propositions interned (and the cache, which belongs to the old
    /// store, emptied).
    fn reset_store(&mut self) -> Result<()> {
        self.store = Store::new();
        self.cache.clear();
        self.props = PROPS
            .iter()
            .map(|name| self.store.prop(name))
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// A random step: nothing true with probability [`EMPTY_STEP_PROBABILITY`], else one
    /// proposition drawn uniformly.
    fn random_step(&mut self) -> PropSet {
        let mut sigma = PropSet::EMPTY;
        if !self.rng.random_bool(EMPTY_STEP_PROBABILITY) {
            sigma.insert(self.props[self.rng.random_range(0..self.props.len())]);
        }
        sigma
    }

    fn sample(&mut self) -> Result<Formula> {
        Ok(self
            .sampler
            .sample(&mut self.store, &self.props, &mut self.rng)?)
    }

    /// One batch of `mode`: how many operations it timed, and how long they took.
    fn batch(&mut self, mode: Mode) -> Result<(u64, Duration)> {
        if self.store.len() >= STORE_RESET_AT {
            self.reset_store()?;
        }
        match mode {
            Mode::Sample => {
                let start = Instant::now();
                for _ in 0..BATCH {
                    black_box(self.sample()?);
                }
                Ok((BATCH as u64, start.elapsed()))
            }
            Mode::Single => {
                self.formulas.clear();
                self.steps.clear();
                for _ in 0..BATCH {
                    let f = self.sample()?;
                    self.formulas.push(f);
                    let sigma = self.random_step();
                    self.steps.push(sigma);
                }
                let start = Instant::now();
                for (&f, sigma) in self.formulas.iter().zip(&self.steps) {
                    black_box(self.store.progress(f, sigma));
                }
                Ok((BATCH as u64, start.elapsed()))
            }
            Mode::Episode | Mode::EpisodeMemo => {
                let memo = mode == Mode::EpisodeMemo;
                let (mut operations, mut timed) = (0, Duration::ZERO);
                for _ in 0..EPISODE_BATCH {
                    let task = self.sample()?;
                    self.steps.clear();
                    for _ in 0..EPISODE_STEPS {
                        let sigma = self.random_step();
                        self.steps.push(sigma);
                    }
                    let start = Instant::now();
                    let mut f = task;
                    for sigma in &self.steps {
                        f = if memo {
                            self.cache.progress(&mut self.store, f, sigma)
                        } else {
                            self.store.progress(f, sigma)
                        };
                        operations += 1;
                        if self.store.status(f) != Status::Pending {
                            break;
                        }
                    }
                    timed += start.elapsed();
                    black_box(f);
                }
                Ok((operations, timed))
            }
        }
    }
}

/// The measurements as a table a person reads.
pub fn table(measurements: &[Measurement]) -> String {
    let mut out = format!(
        "{:<20} {:<13} {:>14} {:<15} {:>12} {:>10}\n",
        "sampler", "mode", "rate", "", "operations", "timed"
    );
    for m in measurements {
        out.push_str(&format!(
            "{:<20} {:<13} {:>14} {:<15} {:>12} {:>8.3} s\n",
            m.sampler,
            m.mode.as_str(),
            thousands(m.per_s),
            m.mode.unit(),
            thousands(m.operations),
            m.timed.as_secs_f64()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sampler_and_mode_is_measured() {
        let config = BenchConfig {
            seconds: 0.002,
            seed: 3,
        };
        let measurements = run_ltl(&config).unwrap();
        assert_eq!(measurements.len(), 12);
        for (i, m) in measurements.iter().enumerate() {
            assert_eq!(m.sampler, Sampler::LTL2ACTION_DEFAULTS[i / 4]);
            assert_eq!(m.mode, Mode::ALL[i % 4]);
            assert!(m.operations > 0 && m.per_s > 0, "{m:?}");
            let json = serde_json::to_value(m).unwrap();
            let keys: Vec<&str> = json.as_object().unwrap().keys().map(|k| &**k).collect();
            assert_eq!(keys.len(), 4, "{json}");
            assert_eq!(json["mode"], m.mode.as_str());
        }
        assert!(table(&measurements).lines().count() == 13);
    }

    #[test]
    fn bad_durations_are_refused() {
        let config = BenchConfig {
            seconds: 0.0,
            seed: 0,
        };
        assert!(run_ltl(&config).is_err());
    }

    #[test]
    fn episodes_stop_when_decided() {
        let sampler: Sampler = "Sequence_2_4".parse().unwrap();
        let mut bench = LtlBench::new(sampler, 1).unwrap();
        let (operations, _) = bench.batch(Mode::Episode).unwrap();
        assert!(operations >= EPISODE_BATCH as u64);
        assert!(operations <= (EPISODE_BATCH * EPISODE_STEPS) as u64);
    }
}
