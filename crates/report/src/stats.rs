//! Summary statistics over seeds and two significance tests of a difference in success.
//!
//! - [`welch_t_test`]: Welch's unequal-variance t-test over per-seed values (one success rate
//!   per seed and method: 3 values a side in the paper's setting).
//! - [`pooled_episode_test`]: Welch's t-test over pooled episode outcomes: every evaluation
//!   episode of every seed and task is one 0/1 value (failure/success), given as counts.
//!
//! The paper's tables mark differences with stars from "a t-test" and do not say which test,
//! over which samples. Its stars do not follow from a test over its 3 seeds with its own means
//! and spreads (nav1: CARE 0.88 ± 0.13 against SIAMS 0.96 ± 0.05 gives Welch's p ≈ 0.40, yet is
//! starred), so both are offered; neither is known to be the paper's.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::error::{ReportError, check_finite};

/// Size, mean and sample standard deviation of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (divides by n − 1); 0 when n = 1.
    pub std: f64,
}

impl Summary {
    /// Summarises `values`. Errors on an empty slice or a non-finite value.
    pub fn of(values: &[f64]) -> Result<Self, ReportError> {
        Self::named("values", values)
    }

    fn named(what: &str, values: &[f64]) -> Result<Self, ReportError> {
        if values.is_empty() {
            return Err(ReportError::empty(what));
        }
        check_finite(|| what.to_string(), values.iter().copied())?;
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = sample_variance(values, mean);
        Ok(Self {
            n,
            mean,
            std: var.sqrt(),
        })
    }

    /// Standard error of the mean, `std / √n`.
    pub fn sem(&self) -> f64 {
        self.std / (self.n as f64).sqrt()
    }
}

/// Two-pass sample variance (n − 1 in the denominator); 0 for one value.
fn sample_variance(values: &[f64], mean: f64) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    ss / (values.len() - 1) as f64
}

/// The result of Welch's t-test of `mean(a) = mean(b)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WelchTest {
    /// The t statistic, `(mean(a) − mean(b)) / √(s_a²/n_a + s_b²/n_b)`: positive when `a`'s mean
    /// is larger.
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub dof: f64,
    /// Two-sided p-value, `2 · P(T > |t|)` for T ~ Student's t with `dof` degrees of freedom.
    pub p_two_sided: f64,
}

/// Welch's unequal-variance t-test of `a` against `b`.
///
/// Both samples need at least 2 finite values. When both sample variances are zero the
/// statistic is degenerate: equal means give `t = 0`, `p = 1`; different means give
/// `t = ±∞` (the sign of `mean(a) − mean(b)`) and `p = 0`. In both cases `dof` is reported as
/// `n_a + n_b − 2`. When only one variance is zero the test is ordinary (`dof = n − 1` of the
/// other sample).
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Result<WelchTest, ReportError> {
    for (what, sample) in [("sample a", a), ("sample b", b)] {
        if sample.len() < 2 {
            return Err(ReportError::NotEnoughSamples {
                what: what.to_string(),
                found: sample.len(),
                needed: 2,
            });
        }
    }
    let sa = Summary::named("sample a", a)?;
    let sb = Summary::named("sample b", b)?;
    welch_from_moments(
        (sa.n as f64, sa.mean, sa.std * sa.std),
        (sb.n as f64, sb.mean, sb.std * sb.std),
    )
}

/// How many evaluation episodes ran and how many of them succeeded, pooled over whatever the
/// caller pools (seeds, tasks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SuccessCounts {
    /// Episodes run.
    pub episodes: u64,
    /// Episodes that succeeded (at most `episodes`).
    pub successes: u64,
}

impl SuccessCounts {
    /// The success rate `successes / episodes` (NaN for no episode).
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.episodes as f64
    }
}

/// Welch's t-test of `rate(a) = rate(b)` over pooled episode outcomes.
///
/// Each side is a sample of `n = episodes` values, `k = successes` of them 1 and the rest 0.
/// The test is exactly [`welch_t_test`] on those 0/1 values, computed from the counts: each
/// side's mean is `k / n` and its sample variance (n − 1 in the denominator) is
/// `k (n − k) / (n (n − 1))`; then `t = (mean_a − mean_b) / √(var_a/n_a + var_b/n_b)`, the
/// Welch–Satterthwaite degrees of freedom, and the two-sided p from Student's t. This treats
/// every episode as independent, whichever seed (policy) and task it came from, so it tests the
/// pooled success rates, not the variation between seeds.
///
/// Each side needs at least 2 episodes and no more successes than episodes. The degenerate
/// cases follow [`welch_t_test`]'s rule: when both variances are zero (each side all successes
/// or all failures) equal rates (e.g. every episode of both succeeded) give `t = 0`, `p = 1`,
/// and different rates (all successes against all failures) give `t = ±∞` and `p = 0`, with
/// `dof = n_a + n_b − 2`; when one side's variance is zero, `dof = n − 1` of the other side.
/// Never NaN (a p below about 1e-300, thousands of episodes far apart, reads 0).
pub fn pooled_episode_test(a: SuccessCounts, b: SuccessCounts) -> Result<WelchTest, ReportError> {
    let mut moments = [(0.0, 0.0, 0.0); 2];
    for (slot, (what, c)) in moments
        .iter_mut()
        .zip([("episodes a", a), ("episodes b", b)])
    {
        if c.episodes < 2 {
            return Err(ReportError::NotEnoughSamples {
                what: what.to_string(),
                found: usize::try_from(c.episodes).unwrap_or(usize::MAX),
                needed: 2,
            });
        }
        if c.successes > c.episodes {
            return Err(ReportError::invalid(format!(
                "{what}: {} successes out of {} episodes",
                c.successes, c.episodes
            )));
        }
        let (n, k) = (c.episodes as f64, c.successes as f64);
        *slot = (n, k / n, k * (n - k) / (n * (n - 1.0)));
    }
    welch_from_moments(moments[0], moments[1])
}

/// Welch's t-test from each side's `(n, mean, sample variance)`, n ≥ 2 and every value finite.
fn welch_from_moments(
    (na, mean_a, var_a): (f64, f64, f64),
    (nb, mean_b, var_b): (f64, f64, f64),
) -> Result<WelchTest, ReportError> {
    let va = var_a / na;
    let vb = var_b / nb;
    let se2 = va + vb;
    let diff = mean_a - mean_b;
    if se2 == 0.0 {
        let dof = na + nb - 2.0;
        return Ok(if diff == 0.0 {
            WelchTest {
                t: 0.0,
                dof,
                p_two_sided: 1.0,
            }
        } else {
            WelchTest {
                t: f64::INFINITY.copysign(diff),
                dof,
                p_two_sided: 0.0,
            }
        });
    }
    let t = diff / se2.sqrt();
    // Welch–Satterthwaite, with the variances scaled by their sum so tiny ones do not underflow.
    let (ra, rb) = (va / se2, vb / se2);
    let dof = 1.0 / (ra * ra / (na - 1.0) + rb * rb / (nb - 1.0));
    let dist = StudentsT::new(0.0, 1.0, dof)
        .map_err(|e| ReportError::Numerical(format!("Student's t with {dof} dof: {e}")))?;
    let p_two_sided = (2.0 * dist.sf(t.abs())).min(1.0);
    Ok(WelchTest {
        t,
        dof,
        p_two_sided,
    })
}

/// Significance stars at the paper's thresholds: `"**"` for p < 0.005, `"*"` for p < 0.05, `""`
/// otherwise (NaN included). Which test gave `p` is the caller's to say.
pub fn stars(p: f64) -> &'static str {
    if p < 0.005 {
        "**"
    } else if p < 0.05 {
        "*"
    } else {
        ""
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    // Wikipedia, "Welch's t-test", example 1 family.
    const A: [f64; 10] = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
    const B: [f64; 20] = [
        28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7, 23.2, 17.5, 20.6, 18.0, 23.9,
        21.6, 24.3, 20.4, 23.9, 13.3,
    ];

    #[test]
    fn summary_matches_numpy() {
        // numpy 2 / Python 3.11: np.mean(A), np.std(A, ddof=1).
        let s = Summary::of(&A).unwrap();
        assert_eq!(s.n, 10);
        assert!(close(s.mean, 19.37, 1e-12));
        assert!(close(s.std, 1.2037441588643325, 1e-12));
        let one = Summary::of(&[3.5]).unwrap();
        assert_eq!((one.n, one.mean, one.std), (1, 3.5, 0.0));
    }

    #[test]
    fn summary_rejects_bad_input() {
        assert!(matches!(Summary::of(&[]), Err(ReportError::Empty { .. })));
        let err = Summary::of(&[1.0, f64::NAN]).unwrap_err();
        assert!(
            matches!(err, ReportError::NonFinite { index: 1, .. }),
            "{err}"
        );
    }

    #[test]
    fn welch_matches_scipy_wikipedia_example() {
        // Reference: scipy 1.17.1, scipy.stats.ttest_ind(A, B, equal_var=False) ->
        // statistic -2.225512039969852, pvalue 0.035484530830010394, df 24.524634944257343.
        let w = welch_t_test(&A, &B).unwrap();
        assert!(close(w.t, -2.225512039969852, 1e-6), "{w:?}");
        assert!(close(w.dof, 24.524634944257343, 1e-6), "{w:?}");
        assert!(close(w.p_two_sided, 0.035484530830010394, 1e-6), "{w:?}");
        assert_eq!(stars(w.p_two_sided), "*");
        // Swapping the samples flips t only.
        let s = welch_t_test(&B, &A).unwrap();
        assert!(close(s.t, -w.t, 1e-12) && close(s.p_two_sided, w.p_two_sided, 1e-12));
    }

    #[test]
    fn welch_matches_scipy_three_seeds() {
        // Success rates of two methods over 3 seeds each. Reference: scipy 1.17.1,
        // ttest_ind([0.92, 0.88, 0.95], [0.71, 0.80, 0.64], equal_var=False) ->
        // statistic 3.9562828403747203, pvalue 0.033989786366543, df 2.7396550831218596.
        let w = welch_t_test(&[0.92, 0.88, 0.95], &[0.71, 0.80, 0.64]).unwrap();
        assert!(close(w.t, 3.9562828403747203, 1e-6), "{w:?}");
        assert!(close(w.dof, 2.7396550831218596, 1e-6), "{w:?}");
        assert!(close(w.p_two_sided, 0.033989786366543, 1e-6), "{w:?}");
    }

    #[test]
    fn welch_edge_cases() {
        let err = welch_t_test(&[1.0], &[1.0, 2.0]).unwrap_err();
        assert!(
            matches!(err, ReportError::NotEnoughSamples { found: 1, .. }),
            "{err}"
        );
        assert!(welch_t_test(&[1.0, 2.0], &[]).is_err());
        assert!(welch_t_test(&[1.0, f64::INFINITY], &[1.0, 2.0]).is_err());

        let same = welch_t_test(&[1.0, 1.0, 1.0], &[1.0, 1.0]).unwrap();
        assert_eq!((same.t, same.p_two_sided, same.dof), (0.0, 1.0, 3.0));
        let apart = welch_t_test(&[0.0, 0.0], &[1.0, 1.0, 1.0]).unwrap();
        assert_eq!((apart.t, apart.p_two_sided), (f64::NEG_INFINITY, 0.0));
        // One variance zero: dof is n − 1 of the other sample.
        let one = welch_t_test(&[1.0, 1.0, 1.0], &[0.0, 1.0, 2.0, 3.0]).unwrap();
        assert!(close(one.dof, 3.0, 1e-12), "{one:?}");
        assert!(one.p_two_sided > 0.0 && one.p_two_sided <= 1.0);
    }

    #[test]
    fn welch_over_seeds_matches_hand_computation() {
        // a = [0.96, 0.90, 1.00]: mean 2.86/3 = 0.953333…, deviations 0.006667, −0.053333,
        //   0.046667, squares sum 0.0050667, variance /2 = 0.00253333.
        // b = [0.88, 0.70, 0.95]: mean 2.53/3 = 0.843333…, deviations 0.036667, −0.143333,
        //   0.106667, squares sum 0.0332667, variance /2 = 0.0166333.
        // se² = 0.00253333/3 + 0.0166333/3 = 0.00638889, t = 0.11/√se² = 0.11/0.0799305
        //   = 1.3761951; dof = se⁴ / ((0.00253333/3)²/2 + (0.0166333/3)²/2) = 2.5954070.
        // p = 2·P(T_dof > t) = I_{dof/(dof+t²)}(dof/2, 1/2) (regularized incomplete beta),
        //   evaluated with mpmath.betainc at 30 digits = 0.27546382870474371; scipy 1.17.1
        //   ttest_ind(a, b, equal_var=False) agrees (0.275463828704744, df 2.595406963736915).
        let w = welch_t_test(&[0.96, 0.90, 1.0], &[0.88, 0.70, 0.95]).unwrap();
        assert!(close(w.t, 1.3761951327766934, 1e-9), "{w:?}");
        assert!(close(w.dof, 2.595406963736915, 1e-9), "{w:?}");
        assert!(close(w.p_two_sided, 0.27546382870474371, 1e-9), "{w:?}");
        assert_eq!(stars(w.p_two_sided), "");
    }

    fn counts(episodes: u64, successes: u64) -> SuccessCounts {
        SuccessCounts {
            episodes,
            successes,
        }
    }

    #[test]
    fn pooled_episodes_match_hand_computation() {
        // 144 of 150 against 132 of 150.
        // a: mean 144/150 = 0.96, variance 144·6/(150·149) = 864/22350 = 0.038657718.
        // b: mean 132/150 = 0.88, variance 132·18/(150·149) = 2376/22350 = 0.106308725.
        // se² = (864 + 2376)/(22350·150) = 3240/3352500 = 0.000966443, se = 0.031087663,
        //   t = 0.08/se = 2.5733679.
        // dof = 149·(864 + 2376)² / (864² + 2376²) = 149·10497600/6391872 = 244.70802920.
        // p = I_{dof/(dof+t²)}(dof/2, 1/2) with mpmath.betainc (30 digits) = 0.010661435886342140;
        //   scipy 1.17.1 ttest_ind on the 0/1 arrays (equal_var=False) gives 0.010661435886342167.
        let w = pooled_episode_test(counts(150, 144), counts(150, 132)).unwrap();
        assert!(close(w.t, 2.573_367_875_415_838, 1e-9), "{w:?}");
        assert!(close(w.dof, 244.708_029_197_080_3, 1e-9), "{w:?}");
        assert!(
            close(w.p_two_sided, 0.010_661_435_886_342_14, 1e-9),
            "{w:?}"
        );
        assert_eq!(stars(w.p_two_sided), "*");
        let swapped = pooled_episode_test(counts(150, 132), counts(150, 144)).unwrap();
        assert!(close(swapped.t, -w.t, 1e-12) && close(swapped.p_two_sided, w.p_two_sided, 1e-12));
        assert!(close(counts(150, 144).rate(), 0.96, 1e-15));
    }

    #[test]
    fn pooled_episodes_with_one_side_all_successes() {
        // 150 of 150 (variance 0) against 132 of 150 (variance 2376/22350 = 0.106308725).
        // se² = 0.106308725/150 = 0.000708725, se = 0.026621885, t = 0.12/se = 4.5075694;
        //   dof = n_b − 1 = 149 (the zero side drops out of Welch–Satterthwaite).
        // p = I_{149/(149+t²)}(74.5, 1/2) with mpmath.betainc (30 digits) = 1.3181615461391509e-5;
        //   scipy 1.17.1 on the 0/1 arrays gives 1.3181615461391539e-05, df 149.0.
        let w = pooled_episode_test(counts(150, 150), counts(150, 132)).unwrap();
        assert!(close(w.t, 4.507_569_391_388_425, 1e-9), "{w:?}");
        assert!(close(w.dof, 149.0, 1e-9), "{w:?}");
        assert!(close(w.p_two_sided, 1.3181615461391509e-5, 1e-12), "{w:?}");
        assert!(
            (w.p_two_sided / 1.3181615461391509e-5 - 1.0).abs() < 1e-6,
            "{w:?}"
        );
        assert_eq!(stars(w.p_two_sided), "**");
    }

    #[test]
    fn pooled_episodes_degenerate_cases_follow_the_documented_rule() {
        // Every episode succeeded on both sides: both variances 0, equal rates → t 0, p 1,
        // dof 150 + 150 − 2 = 298. Never NaN.
        let all = pooled_episode_test(counts(150, 150), counts(150, 150)).unwrap();
        assert_eq!((all.t, all.dof, all.p_two_sided), (0.0, 298.0, 1.0));
        let none = pooled_episode_test(counts(20, 0), counts(30, 0)).unwrap();
        assert_eq!((none.t, none.dof, none.p_two_sided), (0.0, 48.0, 1.0));
        // All failures against all successes: t −∞, p 0.
        let apart = pooled_episode_test(counts(150, 0), counts(150, 150)).unwrap();
        assert_eq!((apart.t, apart.p_two_sided), (f64::NEG_INFINITY, 0.0));
        // Too few episodes, or more successes than episodes, are errors.
        let err = pooled_episode_test(counts(1, 1), counts(150, 150)).unwrap_err();
        assert!(
            matches!(err, ReportError::NotEnoughSamples { found: 1, .. }),
            "{err}"
        );
        assert!(pooled_episode_test(counts(150, 150), counts(0, 0)).is_err());
        let err = pooled_episode_test(counts(10, 11), counts(10, 5)).unwrap_err();
        assert!(matches!(err, ReportError::Invalid(_)), "{err}");
    }

    #[test]
    fn pooled_episodes_are_welch_on_the_zero_one_outcomes() {
        let outcomes = |n: usize, k: usize| -> Vec<f64> {
            (0..n).map(|i| if i < k { 1.0 } else { 0.0 }).collect()
        };
        for (na, ka, nb, kb) in [(150, 144, 150, 132), (50, 3, 80, 40), (7, 6, 400, 399)] {
            let pooled =
                pooled_episode_test(counts(na as u64, ka as u64), counts(nb as u64, kb as u64))
                    .unwrap();
            let direct = welch_t_test(&outcomes(na, ka), &outcomes(nb, kb)).unwrap();
            assert!(close(pooled.t, direct.t, 1e-9), "{pooled:?} {direct:?}");
            assert!(close(pooled.dof, direct.dof, 1e-6), "{pooled:?} {direct:?}");
            assert!(
                close(pooled.p_two_sided, direct.p_two_sided, 1e-12),
                "{pooled:?} {direct:?}"
            );
        }
    }

    #[test]
    fn stars_follow_the_paper() {
        assert_eq!(stars(0.001), "**");
        assert_eq!(stars(0.004999), "**");
        assert_eq!(stars(0.005), "*");
        assert_eq!(stars(0.049), "*");
        assert_eq!(stars(0.05), "");
        assert_eq!(stars(f64::NAN), "");
    }
}
