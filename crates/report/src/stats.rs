//! Summary statistics over seeds and Welch's unequal-variance t-test, as in the paper's tables.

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
    let (na, nb) = (sa.n as f64, sb.n as f64);
    let va = sa.std * sa.std / na;
    let vb = sb.std * sb.std / nb;
    let se2 = va + vb;
    let diff = sa.mean - sb.mean;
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

/// Significance stars, the paper's convention: `"**"` for p < 0.005, `"*"` for p < 0.05, `""`
/// otherwise (NaN included).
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
    fn stars_follow_the_paper() {
        assert_eq!(stars(0.001), "**");
        assert_eq!(stars(0.004999), "**");
        assert_eq!(stars(0.005), "*");
        assert_eq!(stars(0.049), "*");
        assert_eq!(stars(0.05), "");
        assert_eq!(stars(f64::NAN), "");
    }
}
