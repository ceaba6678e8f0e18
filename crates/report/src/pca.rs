//! Principal component analysis of embeddings (the paper's Fig. 6), by SVD of the centred data.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::error::{ReportError, check_finite};

/// A fitted PCA: the data's mean and its first `k` principal directions.
///
/// Signs are fixed so results are reproducible: in each component the entry of largest
/// magnitude (the first such, on ties) is positive.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pca {
    mean: Vec<f32>,
    components: Vec<Vec<f32>>,
    explained_variance: Vec<f32>,
    explained_variance_ratio: Vec<f32>,
}

impl Pca {
    /// Fits `k` components to `rows` (one observation per row, all rows the same width).
    ///
    /// Errors: fewer than 2 rows, ragged rows, a non-finite value, `k = 0`,
    /// `k > min(rows, width)`, or data with zero variance.
    pub fn fit(rows: &[Vec<f32>], k: usize) -> Result<Self, ReportError> {
        let width = rows.first().map_or(0, Vec::len);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != width {
                return Err(ReportError::LengthMismatch {
                    what: format!("row {i}"),
                    expected: width,
                    found: row.len(),
                });
            }
        }
        let flat: Vec<f32> = rows.iter().flatten().copied().collect();
        Self::fit_flat(&flat, width, k)
    }

    /// Fits `k` components to row-major `data` whose rows are `width` values long.
    pub fn fit_flat(data: &[f32], width: usize, k: usize) -> Result<Self, ReportError> {
        if data.is_empty() {
            return Err(ReportError::empty("PCA data"));
        }
        if width == 0 {
            return Err(ReportError::invalid("PCA rows have width 0"));
        }
        if !data.len().is_multiple_of(width) {
            return Err(ReportError::invalid(format!(
                "PCA data has {} values, not a multiple of the width {width}",
                data.len()
            )));
        }
        let n = data.len() / width;
        if n < 2 {
            return Err(ReportError::NotEnoughSamples {
                what: "PCA data".into(),
                found: n,
                needed: 2,
            });
        }
        if k == 0 {
            return Err(ReportError::invalid("PCA needs k ≥ 1 components"));
        }
        if k > n.min(width) {
            return Err(ReportError::invalid(format!(
                "PCA k = {k} exceeds min(rows = {n}, width = {width})"
            )));
        }
        check_finite(|| "PCA data".into(), data.iter().map(|&v| f64::from(v)))?;

        let mut x = DMatrix::<f64>::from_row_iterator(n, width, data.iter().map(|&v| f64::from(v)));
        let mean: Vec<f64> = (0..width).map(|j| x.column(j).mean()).collect();
        for (j, m) in mean.iter().enumerate() {
            x.column_mut(j).add_scalar_mut(-m);
        }
        let total: f64 = x.iter().map(|v| v * v).sum();
        if total <= 0.0 {
            return Err(ReportError::invalid(
                "PCA data has zero variance (all rows equal)",
            ));
        }
        let max_niter = 1000 * n.min(width) + 1000;
        // `try_svd` sorts the singular values in descending order.
        let svd = x
            .try_svd(false, true, f64::EPSILON, max_niter)
            .ok_or_else(|| ReportError::Numerical("the SVD did not converge".into()))?;
        let v_t = svd
            .v_t
            .ok_or_else(|| ReportError::Numerical("the SVD returned no V".into()))?;

        let mut components = Vec::with_capacity(k);
        let mut explained_variance = Vec::with_capacity(k);
        let mut explained_variance_ratio = Vec::with_capacity(k);
        for c in 0..k {
            let mut comp: Vec<f64> = v_t.row(c).iter().copied().collect();
            let mut big = 0;
            for (j, v) in comp.iter().enumerate() {
                if v.abs() > comp[big].abs() {
                    big = j;
                }
            }
            if comp[big] < 0.0 {
                comp.iter_mut().for_each(|v| *v = -*v);
            }
            let s2 = svd.singular_values[c] * svd.singular_values[c];
            components.push(comp.iter().map(|&v| v as f32).collect());
            explained_variance.push((s2 / (n - 1) as f64) as f32);
            explained_variance_ratio.push((s2 / total) as f32);
        }
        Ok(Self {
            mean: mean.iter().map(|&v| v as f32).collect(),
            components,
            explained_variance,
            explained_variance_ratio,
        })
    }

    /// The data's mean (length `d`, the row width).
    pub fn mean(&self) -> &[f32] {
        &self.mean
    }

    /// The `k` unit-length principal directions, each of length `d`, by decreasing variance.
    pub fn components(&self) -> &[Vec<f32>] {
        &self.components
    }

    /// The variance of the data along each component (divided by n − 1).
    pub fn explained_variance(&self) -> &[f32] {
        &self.explained_variance
    }

    /// The fraction of the total variance along each component (`k` values, summing to ≤ 1).
    pub fn explained_variance_ratio(&self) -> &[f32] {
        &self.explained_variance_ratio
    }

    /// Number of components kept.
    pub fn k(&self) -> usize {
        self.components.len()
    }

    /// Width of the rows the PCA was fitted to.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Coordinates of `row` along the `k` components (after subtracting the mean).
    pub fn project(&self, row: &[f32]) -> Result<Vec<f32>, ReportError> {
        if row.len() != self.dim() {
            return Err(ReportError::LengthMismatch {
                what: "projected row".into(),
                expected: self.dim(),
                found: row.len(),
            });
        }
        check_finite(|| "projected row".into(), row.iter().map(|&v| f64::from(v)))?;
        Ok(self
            .components
            .iter()
            .map(|comp| {
                comp.iter()
                    .zip(row.iter().zip(&self.mean))
                    .map(|(&c, (&x, &m))| f64::from(c) * (f64::from(x) - f64::from(m)))
                    .sum::<f64>() as f32
            })
            .collect())
    }

    /// [`Pca::project`] for every row.
    pub fn transform(&self, rows: &[Vec<f32>]) -> Result<Vec<Vec<f32>>, ReportError> {
        rows.iter().map(|r| self.project(r)).collect()
    }

    /// The first three coordinates of every row, for a 3-D scatter; missing components (k < 3)
    /// are 0.
    pub fn transform3(&self, rows: &[Vec<f32>]) -> Result<Vec<[f32; 3]>, ReportError> {
        rows.iter()
            .map(|r| {
                let p = self.project(r)?;
                let mut out = [0.0; 3];
                for (o, v) in out.iter_mut().zip(p) {
                    *o = v;
                }
                Ok(out)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64 with Box–Muller: a deterministic normal sampler without dependencies.
    struct Rng(u64);
    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn uniform(&mut self) -> f64 {
            ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    #[test]
    fn recovers_a_planted_subspace() {
        let (n, d) = (500, 20);
        let mut rng = Rng(7);
        // A fixed orthonormal 3 × 20 basis: QR of a random 20 × 3 matrix.
        let g = DMatrix::<f64>::from_fn(d, 3, |_, _| rng.normal());
        let q = g.qr().q(); // 20 × 3, orthonormal columns
        let offset: Vec<f64> = (0..d).map(|j| j as f64 * 0.1).collect();
        let rows: Vec<Vec<f32>> = (0..n)
            .map(|_| {
                let z = [rng.normal() * 3.0, rng.normal() * 2.0, rng.normal()];
                (0..d)
                    .map(|j| {
                        let s: f64 = (0..3).map(|c| z[c] * q[(j, c)]).sum();
                        (s + offset[j] + 1e-3 * rng.normal()) as f32
                    })
                    .collect()
            })
            .collect();
        let pca = Pca::fit(&rows, 3).unwrap();
        let ratio: f32 = pca.explained_variance_ratio().iter().sum();
        assert!(ratio > 0.99, "{ratio}");
        let r = pca.explained_variance_ratio();
        assert!(r[0] >= r[1] && r[1] >= r[2], "{r:?}");
        for (j, m) in pca.mean().iter().enumerate() {
            assert!((f64::from(*m) - offset[j]).abs() < 0.5, "mean {j}: {m}");
        }
        // Each planted direction lies in the recovered span: ‖b − CᵀC b‖ is tiny.
        for c in 0..3 {
            let b: Vec<f64> = (0..d).map(|j| q[(j, c)]).collect();
            let mut resid = b.clone();
            for comp in pca.components() {
                let dot: f64 = comp.iter().zip(&b).map(|(&x, y)| f64::from(x) * y).sum();
                for (r, &x) in resid.iter_mut().zip(comp) {
                    *r -= dot * f64::from(x);
                }
            }
            let norm = resid.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(norm < 1e-3, "planted direction {c}: residual {norm}");
        }
        // Components are orthonormal.
        for a in pca.components() {
            for b in pca.components() {
                let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-5);
            }
        }
        // Same input, same output.
        assert_eq!(pca, Pca::fit(&rows, 3).unwrap());
        let t = pca.transform3(&rows).unwrap();
        assert_eq!(t.len(), n);
    }

    #[test]
    fn points_on_a_line() {
        let rows: Vec<Vec<f32>> = (0..5).map(|i| vec![i as f32, 2.0 * i as f32]).collect();
        let pca = Pca::fit(&rows, 1).unwrap();
        let s = 5f32.sqrt();
        let c = &pca.components()[0];
        assert!(
            (c[0] - 1.0 / s).abs() < 1e-6 && (c[1] - 2.0 / s).abs() < 1e-6,
            "{c:?}"
        );
        assert!((pca.explained_variance_ratio()[0] - 1.0).abs() < 1e-6);
        assert_eq!(pca.mean(), &[2.0, 4.0]);
        // The mean projects to 0, (4, 8) to 2·√5.
        assert!(pca.project(&[2.0, 4.0]).unwrap()[0].abs() < 1e-6);
        assert!((pca.project(&[4.0, 8.0]).unwrap()[0] - 2.0 * s).abs() < 1e-5);
        // The flat form agrees, and k = 2 pads transform3 with a zero.
        let flat: Vec<f32> = rows.iter().flatten().copied().collect();
        assert_eq!(Pca::fit_flat(&flat, 2, 1).unwrap(), pca);
        let p3 = Pca::fit(&rows, 2).unwrap().transform3(&rows).unwrap();
        assert_eq!(p3[0][2], 0.0);
    }

    #[test]
    fn rejects_bad_input() {
        let rows = vec![vec![1.0, 2.0], vec![3.0, 5.0], vec![0.0, 1.0]];
        assert!(Pca::fit(&rows, 0).is_err());
        assert!(Pca::fit(&rows, 3).is_err()); // k > d
        assert!(matches!(Pca::fit(&[], 1), Err(ReportError::Empty { .. })));
        let ragged = vec![vec![1.0, 2.0], vec![3.0]];
        assert!(matches!(
            Pca::fit(&ragged, 1),
            Err(ReportError::LengthMismatch {
                expected: 2,
                found: 1,
                ..
            })
        ));
        assert!(Pca::fit(&[vec![1.0, 2.0]], 1).is_err()); // one row
        assert!(Pca::fit(&[vec![1.0, f32::NAN], vec![0.0, 0.0]], 1).is_err());
        assert!(Pca::fit(&[vec![1.0, 1.0], vec![1.0, 1.0]], 1).is_err()); // zero variance
        assert!(Pca::fit_flat(&[1.0, 2.0, 3.0], 2, 1).is_err());
        let pca = Pca::fit(&rows, 1).unwrap();
        assert!(pca.project(&[1.0]).is_err());
        assert!(pca.project(&[1.0, f32::INFINITY]).is_err());
    }
}
