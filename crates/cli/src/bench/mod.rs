//! `siams bench …`: seeded, single-purpose speed measurements printed as JSON lines.
//!
//! Every measurement runs a short warm-up, then its operation in batches for about `seconds`
//! of wall-clock time; rates are operations per timed second.

pub mod conv;
pub mod env;
pub mod ltl;
pub mod train;

use std::time::{Duration, Instant};

use anyhow::Result;

use crate::output::bad_input;

/// The warm-up before each measurement, as a fraction of its duration.
pub const WARMUP_FRACTION: f64 = 0.1;

/// The default duration of one measurement, in seconds.
pub const DEFAULT_SECONDS: f64 = 1.0;

/// The longest measurement `--seconds` may ask for.
pub const MAX_SECONDS: f64 = 3600.0;

/// Settings every benchmark shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchConfig {
    /// Wall-clock seconds per measurement, after the warm-up.
    pub seconds: f64,
    /// The seed of every measurement's RNG.
    pub seed: u64,
}

impl Default for BenchConfig {
    fn default() -> Self {
        BenchConfig {
            seconds: DEFAULT_SECONDS,
            seed: 0,
        }
    }
}

impl BenchConfig {
    /// Refuses durations that are not in `(0, MAX_SECONDS]`.
    pub fn check(&self) -> Result<()> {
        if self.seconds > 0.0 && self.seconds <= MAX_SECONDS {
            Ok(())
        } else {
            Err(bad_input(format!(
                "--seconds must be a number above 0 and at most {MAX_SECONDS}, got {}",
                self.seconds
            )))
        }
    }
}

/// Runs `batch` for a warm-up, then until `seconds` of wall-clock time have passed (at least
/// once); returns the operations it counted and the time it reported as timed.
pub fn measure(
    seconds: f64,
    mut batch: impl FnMut() -> Result<(u64, Duration)>,
) -> Result<(u64, Duration)> {
    let warm_up = Duration::from_secs_f64(seconds * WARMUP_FRACTION);
    let start = Instant::now();
    while start.elapsed() < warm_up {
        batch()?;
    }
    let duration = Duration::from_secs_f64(seconds);
    let start = Instant::now();
    let (mut operations, mut timed) = (0, Duration::ZERO);
    loop {
        let (n, t) = batch()?;
        operations += n;
        timed += t;
        if start.elapsed() >= duration {
            return Ok((operations, timed));
        }
    }
}

/// Operations per second, rounded.
pub fn rate(operations: u64, timed: Duration) -> u64 {
    (operations as f64 / timed.as_secs_f64().max(1e-9)).round() as u64
}

/// `n` with `,` between groups of three digits.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_separators() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(1234567), "1,234,567");
    }

    #[test]
    fn bad_durations_are_refused() {
        for seconds in [0.0, -1.0, f64::NAN, f64::INFINITY, MAX_SECONDS * 2.0] {
            assert!(
                BenchConfig { seconds, seed: 0 }.check().is_err(),
                "{seconds}"
            );
        }
        assert!(BenchConfig::default().check().is_ok());
    }
}
