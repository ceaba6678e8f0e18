//! The numeric kernels under siams's networks on the CPU backend, on plain `f32` slices.
//!
//! - [`matmul`]: a bounds-checked matrix product over strided views — gemm's kernels natively,
//!   [`lanes`]'s 4×8 block over wasm SIMD in the page.
//! - [`tanh`]: tanh in one `f64` formula of `+ − × ÷`, the correctly rounded `f32` on every
//!   target (the platforms' own tanh differ between native and wasm).
//!
//! siams-policy's backend extensions (the convolution's, tanh's) call these;
//! they have no burn dependency, so `cargo xtask test` also runs their tests in wasm, on the
//! arithmetic the page runs.

pub mod lanes;
mod mat_ref;
pub mod matmul;
pub mod tanh;
