//! A bounds-checked, single-threaded matrix product over `f32` slices: the `gemm` crate's
//! kernels natively, [`crate::lanes`] in wasm (callers parallelise over samples themselves).

pub use crate::mat_ref::MatRef;

/// `dst = a · b`, or `dst += a · b` when `accumulate`; `dst` is row-major `a.rows × b.cols`.
/// gemm's kernels natively; [`crate::lanes`]'s in wasm (a few per cent ahead of gemm's
/// simd128 kernel on the convolution's products in the page).
///
/// # Panics
/// If the shapes do not chain or `dst` is shorter than the product.
pub fn matmul(dst: &mut [f32], a: MatRef<'_>, b: MatRef<'_>, accumulate: bool) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(b.rows, k, "matmul: {m}×{k} times {}×{n}", b.rows);
    assert!(
        dst.len() >= m * n,
        "matmul: the product is {m}×{n}, the destination holds {}",
        dst.len()
    );
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    #[cfg(target_arch = "wasm32")]
    crate::lanes::matmul::<core::arch::wasm32::v128>(dst, a, b, accumulate);
    #[cfg(not(target_arch = "wasm32"))]
    gemm_product(dst, a, b, accumulate);
}

/// [`matmul`] by gemm's kernels, on every target (natively [`matmul`] is this; the
/// benchmark in `docs/results/bench/wasm-gemm-2026-12-21/wasm-matmul-bench` calls it in wasm). The shapes are checked and
/// none is empty.
pub fn gemm_product(dst: &mut [f32], a: MatRef<'_>, b: MatRef<'_>, accumulate: bool) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert!(
        b.rows == k && dst.len() >= m * n,
        "gemm_product: unchecked shapes"
    );
    // SAFETY: every index the kernel reads or writes lies inside its slice: `MatRef` checked
    // the last element of `a` and `b` at construction, `dst` holds `m · n` row-major elements
    // (checked above), the strides are non-negative, and `dst` is borrowed mutably, so it
    // aliases neither input.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.data.as_ptr(),
            a.col_stride as isize,
            a.row_stride as isize,
            b.data.as_ptr(),
            b.col_stride as isize,
            b.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    use super::*;

    fn naive(a: &[f32], m: usize, k: usize, b: &[f32], n: usize) -> Vec<f32> {
        let mut out = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                out[i * n + j] = (0..k).map(|l| a[i * k + l] * b[l * n + j]).sum();
            }
        }
        out
    }

    #[test]
    fn products_match_the_definition_plain_transposed_and_accumulated() {
        let (m, k, n) = (5, 7, 3);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.91).cos()).collect();
        let expect = naive(&a, m, k, &b, n);

        let mut dst = vec![f32::NAN; m * n];
        matmul(
            &mut dst,
            MatRef::row_major(&a, m, k),
            MatRef::row_major(&b, k, n),
            false,
        );
        for (x, y) in dst.iter().zip(&expect) {
            assert!((x - y).abs() < 1e-5, "{x} vs {y}");
        }

        // bᵀ stored row-major as n × k, read back transposed.
        let bt: Vec<f32> = (0..n * k).map(|i| b[(i % k) * n + i / k]).collect();
        let mut acc = expect.clone();
        matmul(
            &mut acc,
            MatRef::row_major(&a, m, k),
            MatRef::transposed(&bt, k, n),
            true,
        );
        for (x, y) in acc.iter().zip(&expect) {
            assert!((x - 2.0 * y).abs() < 1e-5, "{x} vs 2·{y}");
        }
    }

    #[test]
    fn row_and_column_segments_of_plain_and_transposed_views() {
        let data: Vec<f32> = (0..12).map(|i| i as f32).collect();
        for view in [
            MatRef::row_major(&data, 3, 4),
            MatRef::transposed(&data, 3, 4),
            MatRef::strided(&data, 2, 3, 5, 2),
        ] {
            for i in 0..view.rows() {
                for j0 in 0..view.cols() {
                    let mut row = vec![f32::NAN; view.cols() - j0];
                    view.copy_row(i, j0, &mut row);
                    let want: Vec<f32> = (j0..view.cols()).map(|j| view.at(i, j)).collect();
                    assert_eq!(row, want, "row {i} from {j0}");
                }
            }
            for j in 0..view.cols() {
                for i0 in 0..view.rows() {
                    let mut column = vec![f32::NAN; view.rows() - i0];
                    view.copy_column(i0, j, &mut column);
                    let want: Vec<f32> = (i0..view.rows()).map(|i| view.at(i, j)).collect();
                    assert_eq!(column, want, "column {j} from {i0}");
                }
            }
        }
    }

    // Natively only: wasm32-unknown-unknown aborts on a panic, so it cannot be caught there.
    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    #[should_panic(expected = "needs 15 elements")]
    fn a_view_past_its_slice_is_refused() {
        MatRef::row_major(&[0.0; 12], 3, 5);
    }
}
