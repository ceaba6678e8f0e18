//! Timed matrix products, exported to JavaScript as plain functions (no bindings): each
//! returns the checksum of its last product, so nothing is optimised away; the caller times
//! the call. Natively `src/bin/native.rs` calls the same functions.

use siams_kernels::lanes;
use siams_kernels::matmul::{self, MatRef};

/// `reps` products `(m × k) · (k × n)` by gemm (`kernel` 0) or by the 4-lane kernel (any
/// other), with the operands viewed as the convolution views them (`views`: 0 both row-major,
/// its forward `W · col`; 1 `b` transposed, its weight gradient `g · colᵀ`; 2 `a` transposed,
/// its input gradient `Wᵀ · g`); returns the sum of the last product.
#[unsafe(no_mangle)]
pub extern "C" fn products(
    kernel: u32,
    views: u32,
    m: usize,
    k: usize,
    n: usize,
    reps: usize,
) -> f32 {
    let values = |len: usize| -> Vec<f32> {
        (0..len)
            .map(|i| ((i * 7919) % 1000) as f32 / 1000.0 - 0.5)
            .collect()
    };
    let (a, b, mut c) = (values(m * k), values(k * n), vec![0.0f32; m * n]);
    let a = if views == 2 {
        MatRef::transposed(&a, m, k)
    } else {
        MatRef::row_major(&a, m, k)
    };
    let b = if views == 1 {
        MatRef::transposed(&b, k, n)
    } else {
        MatRef::row_major(&b, k, n)
    };
    for _ in 0..reps {
        if kernel == 0 {
            matmul::gemm_product(&mut c, a, b, false);
        } else {
            lanes_product(&mut c, a, b);
        }
    }
    c.iter().sum()
}

#[cfg(target_arch = "wasm32")]
fn lanes_product(c: &mut [f32], a: MatRef<'_>, b: MatRef<'_>) {
    lanes::matmul::<core::arch::wasm32::v128>(c, a, b, false);
}

#[cfg(not(target_arch = "wasm32"))]
fn lanes_product(c: &mut [f32], a: MatRef<'_>, b: MatRef<'_>) {
    lanes::matmul::<[f32; 4]>(c, a, b, false);
}

/// The arithmetic limit: `rounds` rounds of 12 independent 4-wide multiply-then-add chains
/// (8 flops each); returns a lane of their sum.
#[cfg(target_arch = "wasm32")]
#[unsafe(no_mangle)]
pub extern "C" fn peak(rounds: usize, seed: f32) -> f32 {
    use core::arch::wasm32::{f32x4_add, f32x4_extract_lane, f32x4_mul, f32x4_splat};
    let scale = f32x4_splat(0.999);
    let xs: [_; 12] = std::array::from_fn(|j| f32x4_splat(seed + j as f32));
    let mut acc = [f32x4_splat(0.0); 12];
    for _ in 0..rounds {
        for (a, x) in acc.iter_mut().zip(&xs) {
            *a = f32x4_add(*a, f32x4_mul(*x, scale));
        }
    }
    let sum = acc.iter().fold(f32x4_splat(0.0), |s, a| f32x4_add(s, *a));
    f32x4_extract_lane::<0>(sum)
}
