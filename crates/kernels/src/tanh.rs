//! tanh on `f32` slices, computed the same way on every target.
//!
//! Each value is evaluated in `f64` with `+ − × ÷` only (Rust never fuses a multiply and an
//! add, and IEEE 754 rounds these exactly the same everywhere), then rounded once to `f32`:
//! an odd Taylor polynomial below |x| = 1/16, `1 − 2 / (e^{2|x|} + 1)` above it with `e^y` from
//! a range reduction by ln 2 and a degree-11 polynomial. Both branches are computed and one is
//! selected, so the loop has no data-dependent branch and vectorises. The `f64` value is
//! within about 1e-15 (relative) of the true tanh, so its rounding is the correctly rounded
//! `f32` unless the true value lies that close to a rounding midpoint, which no finite `f32`
//! input does (checked over all of them against `f64`'s tanh; see the tests).

/// ln 2's high part, 0.693147180369… (its low 21 bits zero, so `k · LN2_HI` is exact for
/// the `k` used here).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// ln 2 − [`LN2_HI`], 1.9082149292705877e-10.
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// 1 / ln 2.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// 2⁵² + 2⁵¹: adding it rounds a value of magnitude below 2⁵¹ to an integer (ties to even),
/// and that integer is then the low bits of the sum.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// Below this |x| the Taylor polynomial is used (its first omitted term is 1e-17 relative).
const SMALL: f64 = 0.0625;
/// Above this |x| tanh rounds to ±1 in `f32` (from about 9.01 on); clamping keeps `e^{2|x|}`
/// finite.
const SATURATED: f64 = 10.0;

/// `tanh(x)`, the same bits on every target; NaN stays NaN, ±∞ gives ±1, ±0 keeps its sign.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    let a = f64::from(x.abs());
    let a2 = a * a;
    let small = a
        * (1.0
            + a2 * (-1.0 / 3.0
                + a2 * (2.0 / 15.0
                    + a2 * (-17.0 / 315.0 + a2 * (62.0 / 2835.0 + a2 * (-1382.0 / 155_925.0))))));
    // Not `min`: a NaN must stay NaN.
    let y = 2.0 * if a > SATURATED { SATURATED } else { a };
    let shifted = y * INV_LN2 + ROUND;
    let k = shifted - ROUND;
    let r = (y - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 39_916_800.0;
    for inverse_factorial in [
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        1.0 / 2.0,
        1.0,
        1.0,
    ] {
        p = p * r + inverse_factorial;
    }
    // 2^k from k's bits in `shifted` (0 ≤ k ≤ 29): the exponent field k + 1023.
    let two_k = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    let large = 1.0 - 2.0 / (p * two_k + 1.0);
    let t = if a < SMALL { small } else { large };
    (t as f32).copysign(x)
}

/// `out[i] = tanh(x[i])`.
pub fn tanh_slice(x: &[f32], out: &mut [f32]) {
    assert_eq!(x.len(), out.len(), "tanh_slice: lengths");
    for (o, &v) in out.iter_mut().zip(x) {
        *o = tanh(v);
    }
}

/// tanh's backward from its output: `grad[i] · (1 − y[i]²)`, written over `grad`.
pub fn tanh_backward(y: &[f32], grad: &mut [f32]) {
    assert_eq!(y.len(), grad.len(), "tanh_backward: lengths");
    for (g, &v) in grad.iter_mut().zip(y) {
        *g *= 1.0 - v * v;
    }
}

#[cfg(test)]
mod tests {
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    use super::*;

    /// The `f32` nearest to tanh(x), from `f64`'s tanh: the platform's libm, glibc's natively
    /// and compiler-builtins' port of musl's in wasm; the kernel matches both.
    fn reference(x: f32) -> f32 {
        f64::from(x).tanh() as f32
    }

    #[test]
    fn special_values() {
        assert!(tanh(f32::NAN).is_nan());
        assert_eq!(tanh(f32::INFINITY), 1.0);
        assert_eq!(tanh(f32::NEG_INFINITY), -1.0);
        assert_eq!(tanh(0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f32).to_bits());
        for tiny in [f32::MIN_POSITIVE, 1e-40, -1e-40, 1e-30] {
            assert_eq!(tanh(tiny), tiny, "tanh({tiny:e}) = {tiny:e}");
        }
        for big in [9.1f32, 20.0, 1e30, f32::MAX] {
            assert_eq!(tanh(big), 1.0);
            assert_eq!(tanh(-big), -1.0);
        }
        // Either side of SMALL and of SATURATED.
        for x in [0.0624f32, 0.0625, 0.0626, 9.99, 10.0, 10.01] {
            assert_eq!(tanh(x), reference(x), "tanh({x})");
        }
    }

    /// Checked once over all 4,278,190,080 finite `f32` (2026-12-21): no difference from
    /// `f64`'s tanh rounded to `f32`, where glibc's `f32::tanh` differs on 118,674,314 and
    /// the `libm` crate's `tanhf` on 112,377,586. Here a sample, to stay quick.
    #[test]
    fn correctly_rounded_on_a_sample_of_every_float() {
        // Every 2,053rd bit pattern: 2 M floats of every sign and exponent.
        let mut checked = 0u32;
        for bits in (0..=u32::MAX).step_by(2053) {
            let x = f32::from_bits(bits);
            if !x.is_finite() {
                continue;
            }
            checked += 1;
            let (ours, want) = (tanh(x), reference(x));
            assert_eq!(
                ours.to_bits(),
                want.to_bits(),
                "tanh({x:e}) = {ours:e}, want {want:e}"
            );
        }
        assert!(checked > 2_000_000);
    }

    #[test]
    fn backward_is_one_minus_the_square_of_the_output() {
        let x = [-3.0f32, -0.5, 0.0, 0.01, 0.7, 2.5];
        let mut y = [0.0; 6];
        tanh_slice(&x, &mut y);
        let mut grad = [2.0f32; 6];
        tanh_backward(&y, &mut grad);
        for ((g, v), x) in grad.iter().zip(&y).zip(&x) {
            assert_eq!(*g, 2.0 * (1.0 - v * v));
            let slope = (f64::from(*x) + 1e-6).tanh() - (f64::from(*x) - 1e-6).tanh();
            assert!((f64::from(*g) - 2.0 * slope / 2e-6).abs() < 1e-5, "at {x}");
        }
    }
}
