//! Which tasks a curriculum test runs: every task of the levels it covers, or a sample of
//! them ([`TestConfig::tasks_per_level`](crate::TestConfig::tasks_per_level)) drawn as
//! [`TestSampling`] says. Pooled sampling makes every task of the covered levels equally
//! likely to be tested, so the test's mean success estimates the paper's mean over all of
//! them without bias.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::TestSampling;

/// How many tasks a test of `levels` (first and last, 1-based, inclusive) runs, for levels of
/// `sizes` tasks each: [`test_tasks`]' count.
pub(crate) fn test_size(
    sizes: &[usize],
    levels: (usize, usize),
    per_level: Option<usize>,
    sampling: TestSampling,
) -> usize {
    let active = &sizes[levels.0 - 1..levels.1];
    match (per_level, sampling) {
        (None, _) => active.iter().sum(),
        (Some(n), TestSampling::PerLevel) => active.iter().map(|&len| n.min(len)).sum(),
        (Some(n), TestSampling::Pooled) => n.saturating_mul(active.len()).min(active.iter().sum()),
    }
}

/// The tasks a curriculum test runs, as `(level, index in the level)` in curriculum order,
/// for levels of `sizes` tasks each and the active `levels` (first and last, 1-based,
/// inclusive): every task of those levels, or with `per_level` a sample drawn from `rng` as
/// `sampling` says ([`TestSampling`]: `per_level × levels` from all of them, or `per_level`
/// from each).
pub(crate) fn test_tasks(
    sizes: &[usize],
    levels: (usize, usize),
    per_level: Option<usize>,
    sampling: TestSampling,
    rng: &mut ChaCha8Rng,
) -> Vec<(usize, usize)> {
    let range = levels.0..=levels.1;
    let all = || {
        range
            .clone()
            .flat_map(|l| (0..sizes[l - 1]).map(move |t| (l, t)))
    };
    match (per_level, sampling) {
        (None, _) => all().collect(),
        (Some(n), TestSampling::PerLevel) => range
            .clone()
            .flat_map(|l| {
                sample_tasks(sizes[l - 1], Some(n), rng)
                    .into_iter()
                    .map(move |t| (l, t))
            })
            .collect(),
        (Some(_), TestSampling::Pooled) => {
            let pool: Vec<(usize, usize)> = all().collect();
            let count = test_size(sizes, levels, per_level, sampling);
            sample_tasks(pool.len(), Some(count), rng)
                .into_iter()
                .map(|i| pool[i])
                .collect()
        }
    }
}

/// The indices of the tasks a test runs among `count`: all of them, or (with `limit` below
/// `count`) `limit` distinct ones drawn uniformly from `rng`, in ascending order.
fn sample_tasks(count: usize, limit: Option<usize>, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut all: Vec<usize> = (0..count).collect();
    let Some(limit) = limit.filter(|&l| l < count) else {
        return all;
    };
    // A partial Fisher–Yates: the first `limit` places get a uniform sample.
    for i in 0..limit {
        let j = rng.random_range(i..count);
        all.swap(i, j);
    }
    all.truncate(limit);
    all.sort_unstable();
    all
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    /// nav2's level sizes.
    fn nav2_sizes() -> Vec<usize> {
        let mut store = siams_ltl::Store::new();
        let c = siams_env::Scenario::Nav2.curriculum(&mut store).unwrap();
        (1..=c.max_level()).map(|l| c.tasks(l).len()).collect()
    }

    /// How often each level's tasks are drawn over `draws` tests of levels 1..=6 with 24 per
    /// level, as shares of all drawn tasks.
    fn level_shares(sampling: TestSampling, draws: usize) -> (Vec<f64>, usize) {
        let sizes = nav2_sizes();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut counts = vec![0usize; sizes.len()];
        let mut per_test = 0;
        for _ in 0..draws {
            let chosen = test_tasks(&sizes, (1, sizes.len()), Some(24), sampling, &mut rng);
            per_test = chosen.len();
            let mut distinct = chosen.clone();
            distinct.dedup();
            assert_eq!(
                distinct.len(),
                chosen.len(),
                "tasks are distinct and in order"
            );
            for (level, t) in chosen {
                assert!(t < sizes[level - 1]);
                counts[level - 1] += 1;
            }
        }
        let total: usize = counts.iter().sum();
        (
            counts.iter().map(|&c| c as f64 / total as f64).collect(),
            per_test,
        )
    }

    /// The pooled sample's expected weights are the tasks' shares: over many draws each level
    /// is drawn in proportion to its task count (nav2: levels 1–2 hold 1.8 % of the tasks),
    /// so the sample's mean is an unbiased estimate of the mean over all tasks.
    #[test]
    fn a_pooled_test_draws_each_level_by_its_share_of_the_tasks() {
        let sizes = nav2_sizes();
        let total: usize = sizes.iter().sum();
        assert_eq!(total, 1956, "{sizes:?}");
        let (shares, per_test) = level_shares(TestSampling::Pooled, 4000);
        assert_eq!(per_test, 24 * 6, "the same cost as 24 per level");
        for (level, (&share, &size)) in shares.iter().zip(&sizes).enumerate() {
            let expected = size as f64 / total as f64;
            assert!(
                (share - expected).abs() < 0.005 + 0.02 * expected,
                "level {}: {share:.4} drawn, {expected:.4} of the tasks",
                level + 1
            );
        }
        // The per-level sample weighs every level alike (each as many as it has, up to 24).
        let (shares, _) = level_shares(TestSampling::PerLevel, 50);
        let tested: Vec<usize> = sizes.iter().map(|&s| s.min(24)).collect();
        let n: usize = tested.iter().sum();
        for (share, t) in shares.iter().zip(&tested) {
            assert!((share - *t as f64 / n as f64).abs() < 1e-9);
        }
    }

    /// Each single task is as likely to be drawn as any other: over many draws of one level
    /// pair, every task's inclusion frequency is near `drawn / tasks`.
    #[test]
    fn every_task_of_a_pooled_test_is_equally_likely() {
        let sizes = [3, 40];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut hits = [vec![0usize; 3], vec![0usize; 40]];
        let draws = 20_000;
        for _ in 0..draws {
            for (level, t) in test_tasks(&sizes, (1, 2), Some(5), TestSampling::Pooled, &mut rng) {
                hits[level - 1][t] += 1;
            }
        }
        let p = 10.0 / 43.0;
        for h in hits.iter().flatten() {
            let f = *h as f64 / draws as f64;
            assert!((f - p).abs() < 0.015, "{f} against {p}");
        }
    }

    #[test]
    fn unsampled_and_small_tests_run_every_task_once() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let sizes = [2, 3, 4];
        for sampling in [TestSampling::Pooled, TestSampling::PerLevel] {
            let every = test_tasks(&sizes, (2, 3), None, sampling, &mut rng);
            assert_eq!(
                every,
                [(2, 0), (2, 1), (2, 2), (3, 0), (3, 1), (3, 2), (3, 3)]
            );
            assert_eq!(test_size(&sizes, (2, 3), None, sampling), 7);
            // A sample as large as the levels is all of them.
            let all = test_tasks(&sizes, (1, 3), Some(4), sampling, &mut rng);
            assert_eq!(all.len(), 9);
            assert_eq!(test_size(&sizes, (1, 3), Some(4), sampling), 9);
        }
        assert_eq!(test_size(&sizes, (1, 3), Some(2), TestSampling::Pooled), 6);
        assert_eq!(
            test_size(&sizes, (1, 3), Some(2), TestSampling::PerLevel),
            6
        );
        assert_eq!(
            test_size(&sizes, (1, 3), Some(3), TestSampling::PerLevel),
            8
        );
        assert_eq!(test_size(&sizes, (1, 3), Some(3), TestSampling::Pooled), 9);
    }
}
