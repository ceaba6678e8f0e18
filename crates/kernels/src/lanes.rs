//! A register-blocked matrix product over 4-wide lanes: the page's convolution products.
//!
//! In the page it runs the convolution's products about 6 % faster than gemm's simd128
//! kernel (A/B in the same minutes, `docs/results/bench/page-ab-2026-12-21`; timed alone both
//! reach 16–39 GFLOP/s), and its arithmetic is the same on every target. The linear layers'
//! small products stay gemm's: there this kernel was slower. This kernel packs `a` into
//! blocks of 4 rows and `b` into panels of 8 columns (zero-padded, so any shape and stride
//! works) and keeps the 4×8 block's eight accumulators in registers. It is generic over the
//! lane type: wasm's `v128` in the page, `[f32; 4]` in native tests — the same multiplies and
//! adds in the same order, so the native tests cover the page's arithmetic, and in wasm the
//! tests check that `v128` gives `[f32; 4]`'s bits. Natively gemm's AVX2 kernels stay
//! ([`crate::matmul::matmul`]).

use std::cell::RefCell;

use crate::mat_ref::MatRef;

/// Rows of a block.
const MR: usize = 4;
/// Columns of a panel: two lanes.
const NR: usize = 8;

/// Four `f32` lanes: what the kernel needs of a SIMD register.
pub trait Lanes: Copy {
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// The first four values of `s`.
    fn load(s: &[f32]) -> Self;
    /// Writes the lanes to the first four values of `s`.
    fn store(self, s: &mut [f32]);
    /// `self + a · b`, lane by lane, rounded after the multiply and after the add.
    fn mul_add(self, a: Self, b: Self) -> Self;
}

// Every lane method is `#[inline(always)]`: the kernel is instantiated in other crates
// (siams-policy), where LLVM did not inline them without it, even under fat LTO, and the
// block ran ten times slower (`docs/results/bench/page-ab-2026-12-21`).
impl Lanes for [f32; 4] {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        [v; 4]
    }

    #[inline(always)]
    fn load(s: &[f32]) -> Self {
        [s[0], s[1], s[2], s[3]]
    }

    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        s[..4].copy_from_slice(&self);
    }

    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        std::array::from_fn(|i| self[i] + a[i] * b[i])
    }
}

#[cfg(target_arch = "wasm32")]
impl Lanes for core::arch::wasm32::v128 {
    #[inline(always)]
    fn splat(v: f32) -> Self {
        core::arch::wasm32::f32x4_splat(v)
    }

    #[inline(always)]
    fn load(s: &[f32]) -> Self {
        assert!(s.len() >= 4, "load: four values");
        // SAFETY: the slice holds at least four floats; wasm loads need no alignment.
        unsafe { core::arch::wasm32::v128_load(s.as_ptr().cast()) }
    }

    #[inline(always)]
    fn store(self, s: &mut [f32]) {
        assert!(s.len() >= 4, "store: four values");
        // SAFETY: as in `load`, and `s` is borrowed mutably.
        unsafe { core::arch::wasm32::v128_store(s.as_mut_ptr().cast(), self) }
    }

    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        use core::arch::wasm32::{f32x4_add, f32x4_mul};
        f32x4_add(self, f32x4_mul(a, b))
    }
}

thread_local! {
    /// The packed `a` and the packed panel of `b`, kept between calls.
    static PACKED: RefCell<(Vec<f32>, Vec<f32>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// `dst = a · b`, or `dst += a · b` when `accumulate`; `dst` is row-major `a.rows × b.cols`
/// and the shapes are already checked ([`crate::matmul::matmul`]).
pub fn matmul<L: Lanes>(dst: &mut [f32], a: MatRef<'_>, b: MatRef<'_>, accumulate: bool) {
    let (m, k, n) = (a.rows(), a.cols(), b.cols());
    PACKED.with_borrow_mut(|(packed_a, panel)| {
        pack_rows(a, packed_a);
        panel.resize(k * NR, 0.0);
        for j0 in (0..n).step_by(NR) {
            let cols = NR.min(n - j0);
            pack_columns(b, j0, cols, panel);
            for (block, i0) in packed_a.chunks_exact(k * MR).zip((0..m).step_by(MR)) {
                let acc = block_product::<L>(block, panel);
                let mut values = [0.0f32; MR * NR];
                for (row, lanes) in values.chunks_exact_mut(NR).zip(&acc) {
                    lanes[0].store(&mut row[..4]);
                    lanes[1].store(&mut row[4..]);
                }
                for (r, row) in values.chunks_exact(NR).take(m - i0).enumerate() {
                    let out = &mut dst[(i0 + r) * n + j0..][..cols];
                    if accumulate {
                        out.iter_mut().zip(row).for_each(|(o, v)| *o += v);
                    } else {
                        out.copy_from_slice(&row[..cols]);
                    }
                }
            }
        }
    });
}

/// The 4×8 block `Σ_k a_k ⊗ b_k` of a packed 4-row block (`k × 4`) and panel (`k × 8`).
#[inline(always)]
fn block_product<L: Lanes>(block: &[f32], panel: &[f32]) -> [[L; 2]; MR] {
    let mut acc = [[L::splat(0.0); 2]; MR];
    for (ak, bk) in block.chunks_exact(MR).zip(panel.chunks_exact(NR)) {
        let (b0, b1) = (L::load(&bk[..4]), L::load(&bk[4..]));
        for (row, &av) in acc.iter_mut().zip(ak) {
            let av = L::splat(av);
            row[0] = row[0].mul_add(av, b0);
            row[1] = row[1].mul_add(av, b1);
        }
    }
    acc
}

/// `a` as blocks of 4 rows, each `k × 4` (element `(kk, r)` is `a(i0 + r, kk)`), the last
/// block padded with zero rows.
fn pack_rows(a: MatRef<'_>, out: &mut Vec<f32>) {
    let (m, k) = (a.rows(), a.cols());
    out.clear();
    out.resize(m.div_ceil(MR) * k * MR, 0.0);
    for (block, i0) in out.chunks_exact_mut(k * MR).zip((0..m).step_by(MR)) {
        let rows = MR.min(m - i0);
        for (kk, lanes) in block.chunks_exact_mut(MR).enumerate() {
            a.copy_column(i0, kk, &mut lanes[..rows]);
        }
    }
}

/// Columns `j0 .. j0 + cols` of `b` as a `k × 8` panel, zero beyond `cols`.
fn pack_columns(b: MatRef<'_>, j0: usize, cols: usize, panel: &mut [f32]) {
    for (kk, row) in panel.chunks_exact_mut(NR).enumerate() {
        b.copy_row(kk, j0, &mut row[..cols]);
        row[cols..].fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    use super::*;

    /// `a · b` by the definition, in `f64`.
    fn reference(a: MatRef<'_>, b: MatRef<'_>) -> Vec<f64> {
        let (m, k, n) = (a.rows(), a.cols(), b.cols());
        let mut out = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                out[i * n + j] = (0..k)
                    .map(|l| f64::from(a.at(i, l)) * f64::from(b.at(l, j)))
                    .sum();
            }
        }
        out
    }

    fn values(len: usize, salt: f32) -> Vec<f32> {
        (0..len).map(|i| (i as f32 * 0.37 + salt).sin()).collect()
    }

    fn assert_close(got: &[f32], want: &[f64], k: usize, what: &str) {
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let tolerance = 1e-6 * (k as f64 + 1.0) * w.abs().max(1.0);
            assert!(
                (f64::from(*g) - w).abs() <= tolerance,
                "{what}[{i}]: {g} vs {w}"
            );
        }
    }

    #[test]
    fn products_match_the_definition_for_every_edge_shape_and_view() {
        // The convolution's shapes (forward, both backward products) and ragged edges.
        let shapes = [
            (32, 75, 1064),
            (75, 32, 35),
            (32, 35, 512),
            (1, 1, 1),
            (3, 5, 7),
            (4, 9, 8),
            (5, 1, 9),
            (6, 13, 17),
        ];
        for (m, k, n) in shapes {
            let (a_data, b_data) = (values(m * k, 0.1), values(k * n, 0.7));
            // Plain, both transposed, and the convolution's backward pairs (`g · colᵀ`,
            // `Wᵀ · g`).
            let (a_plain, a_t) = (
                MatRef::row_major(&a_data, m, k),
                MatRef::transposed(&a_data, m, k),
            );
            let (b_plain, b_t) = (
                MatRef::row_major(&b_data, k, n),
                MatRef::transposed(&b_data, k, n),
            );
            let views = [
                (a_plain, b_plain),
                (a_t, b_t),
                (a_plain, b_t),
                (a_t, b_plain),
            ];
            for (v, (a, b)) in views.into_iter().enumerate() {
                let want = reference(a, b);
                let mut dst = vec![f32::NAN; m * n];
                matmul::<[f32; 4]>(&mut dst, a, b, false);
                assert_close(&dst, &want, k, &format!("{m}×{k}×{n}, views {v}"));
                let start = values(m * n, 2.0);
                let mut acc = start.clone();
                matmul::<[f32; 4]>(&mut acc, a, b, true);
                let want_acc: Vec<f64> = want
                    .iter()
                    .zip(&start)
                    .map(|(w, s)| w + f64::from(*s))
                    .collect();
                assert_close(&acc, &want_acc, k, &format!("{m}×{k}×{n}, views {v}, +="));
            }
        }
    }

    #[test]
    fn leaves_the_rest_of_the_destination_alone_and_repeats_exactly() {
        let (m, k, n) = (5, 6, 11);
        let (a_data, b_data) = (values(m * k, 0.3), values(k * n, 0.9));
        let (a, b) = (
            MatRef::row_major(&a_data, m, k),
            MatRef::row_major(&b_data, k, n),
        );
        let mut dst = vec![7.0f32; m * n + 3];
        matmul::<[f32; 4]>(&mut dst, a, b, false);
        assert_eq!(dst[m * n..], [7.0; 3]);
        let first = dst.clone();
        // A larger product in between reuses the packing buffers.
        let big = values(40 * 40, 0.0);
        let mut other = vec![0.0; 40 * 40];
        let sq = MatRef::row_major(&big, 40, 40);
        matmul::<[f32; 4]>(&mut other, sq, sq, false);
        matmul::<[f32; 4]>(&mut dst, a, b, false);
        assert_eq!(dst, first);
    }

    /// In wasm, the page's `v128` lanes give the bits of the `[f32; 4]` lanes that the native
    /// tests check: the same multiplies and adds in the same order.
    #[cfg(target_arch = "wasm32")]
    #[test]
    fn simd128_lanes_give_the_portable_lanes_bits() {
        use core::arch::wasm32::v128;
        for (m, k, n) in [(32, 75, 1064), (75, 32, 35), (6, 13, 17), (1, 1, 1)] {
            let (a_data, b_data) = (values(m * k, 0.2), values(k * n, 0.5));
            let (a, b) = (
                MatRef::transposed(&a_data, m, k),
                MatRef::row_major(&b_data, k, n),
            );
            let start = values(m * n, 1.0);
            for accumulate in [false, true] {
                let (mut simd, mut portable) = (start.clone(), start.clone());
                matmul::<v128>(&mut simd, a, b, accumulate);
                matmul::<[f32; 4]>(&mut portable, a, b, accumulate);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&simd), bits(&portable), "{m}×{k}×{n}, += {accumulate}");
            }
        }
    }
}
