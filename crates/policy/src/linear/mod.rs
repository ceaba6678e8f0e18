//! The networks' matrix products and linear layers, with an implementation of their own on the
//! CPU backend.
//!
//! burn-flex's products are gemm's, whose wasm kernel ran at 7–14 % of what wasm SIMD allows
//! (`docs/results/bench/wasm-gemm-2026-12-21`): it was the largest share of the page's time on
//! `state` observations. On the Flex backend (natively and in wasm) [`matmul`] runs
//! [`siams_kernels::matmul`] instead — gemm natively, siams's 4×8 block over simd128 in wasm —
//! forward and, under autodiff, for both gradients (`∂a = g · bᵀ`, `∂b = aᵀ · g`) without
//! copying a transpose. [`linear`] is a `Linear` layer through it, the bias added by burn.
//! Every other backend (WebGPU, wgpu), and any tensor that is not `f32`, uses burn's.

mod flex;

use burn::backend::Dispatch;
use burn::nn::Linear;
use burn::tensor::{DType, Device, Tensor};

use self::flex::ProductBackend;

/// `a · b` for `a` `[m, k]` and `b` `[k, n]` (see the module docs for how).
///
/// # Panics
/// If the inner dimensions differ (as burn's `matmul` does).
pub fn matmul(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    let ([m, k], [k2, n]) = (a.dims(), b.dims());
    assert_eq!(k, k2, "matmul: [{m}, {k}] times [{k2}, {n}]");
    if is_flex_f32(&a) && is_flex_f32(&b) {
        Tensor::from_dispatch(<Dispatch as ProductBackend>::product(
            a.into_dispatch(),
            b.into_dispatch(),
        ))
    } else {
        a.matmul(b)
    }
}

/// `layer(x)` for `x` `[..., d_input]`: `x · W + b` by [`matmul`] on its rows.
///
/// # Panics
/// If `x`'s last dimension is not the layer's input width (as `Linear::forward` does).
pub fn linear<const D: usize>(layer: &Linear, x: Tensor<D>) -> Tensor<D> {
    let weight = layer.weight.val();
    let [d_in, d_out] = weight.dims();
    if D < 2 || !is_flex_f32(&x) {
        return layer.forward(x);
    }
    let mut dims = x.dims();
    assert_eq!(
        dims[D - 1],
        d_in,
        "linear: input {dims:?}, the layer takes {d_in} values"
    );
    let rows = dims[..D - 1].iter().product();
    let out = matmul(x.reshape([rows, d_in]), weight);
    let out = match &layer.bias {
        Some(bias) => out + bias.val().unsqueeze(),
        None => out,
    };
    dims[D - 1] = d_out;
    out.reshape(dims)
}

/// Whether `t` lives on the Flex device (with or without autodiff) and holds `f32`.
fn is_flex_f32<const D: usize>(t: &Tensor<D>) -> bool {
    t.device().inner() == Device::flex() && t.dtype() == DType::F32
}

#[cfg(test)]
mod tests {
    use burn::nn::LinearConfig;
    use burn::tensor::{Distribution, Tensor};

    use super::*;

    fn read<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    fn assert_close(a: &[f32], b: &[f32], what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: lengths");
        let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-5 * scale,
                "{what}[{i}]: {x} (siams) vs {y} (burn)"
            );
        }
    }

    #[test]
    fn products_equal_burns_forward_and_both_gradients() {
        let device = Device::flex().autodiff();
        // The networks' shapes (a minibatch through the MLP, the GNN's fused product, the
        // critic's one output) and ragged ones.
        for (m, k, n) in [
            (256, 64, 64),
            (37, 64, 128),
            (64, 64, 1),
            (1, 1, 1),
            (5, 3, 9),
        ] {
            let a = Tensor::<2>::random([m, k], Distribution::Normal(0.0, 1.0), &device);
            let b = Tensor::<2>::random([k, n], Distribution::Normal(0.0, 1.0), &device);
            let r = Tensor::<2>::random([m, n], Distribution::Normal(0.0, 1.0), &device);
            let run = |f: fn(Tensor<2>, Tensor<2>) -> Tensor<2>| {
                let (a, b) = (a.clone().require_grad(), b.clone().require_grad());
                let out = f(a.clone(), b.clone());
                let grads = (out.clone() * r.clone()).sum().backward();
                [
                    read(out),
                    read(a.grad(&grads).unwrap()),
                    read(b.grad(&grads).unwrap()),
                ]
            };
            let ours = run(matmul);
            let burns = run(|a, b| a.matmul(b));
            for (what, (x, y)) in ["a·b", "∂a", "∂b"].iter().zip(ours.iter().zip(&burns)) {
                assert_close(x, y, &format!("{m}×{k}×{n}: {what}"));
            }
        }
    }

    #[test]
    fn products_of_views_and_without_autodiff() {
        let device = Device::flex();
        let a = Tensor::<2>::random([6, 4], Distribution::Normal(0.0, 1.0), &device);
        let b = Tensor::<2>::random([9, 6], Distribution::Normal(0.0, 1.0), &device);
        // Transposed (strided) operands are read as they are.
        let ours = read(matmul(a.clone().transpose(), b.clone().transpose()));
        assert_close(&ours, &read(a.transpose().matmul(b.transpose())), "aᵀ·bᵀ");
    }

    #[test]
    fn linear_layers_equal_burns_for_every_rank_with_and_without_bias() {
        let device = Device::flex().autodiff();
        for bias in [true, false] {
            let layer = LinearConfig::new(7, 5).with_bias(bias).init(&device);
            let x = Tensor::<3>::random([3, 4, 7], Distribution::Normal(0.0, 1.0), &device)
                .require_grad();
            let r = Tensor::<3>::random([3, 4, 5], Distribution::Normal(0.0, 1.0), &device);
            let run = |out: Tensor<3>| {
                let grads = (out.clone() * r.clone()).sum().backward();
                let mut all = vec![read(out), read(x.grad(&grads).unwrap())];
                all.push(read(layer.weight.val().grad(&grads).unwrap()));
                if let Some(b) = &layer.bias {
                    all.push(read(b.val().grad(&grads).unwrap()));
                }
                all
            };
            let ours = run(linear(&layer, x.clone()));
            let burns = run(layer.forward(x.clone()));
            for (i, (p, q)) in ours.iter().zip(&burns).enumerate() {
                assert_close(p, q, &format!("bias {bias}, output/gradient {i}"));
            }
        }
        let layer = LinearConfig::new(3, 2).init(&device);
        let one = Tensor::<1>::from_floats([0.5, -1.0, 2.0], &device);
        assert_eq!(
            read(linear(&layer, one.clone())),
            read(layer.forward(one)),
            "rank 1 is burn's own"
        );
    }

    #[test]
    #[should_panic(expected = "the layer takes 7 values")]
    fn a_wrong_input_width_is_refused() {
        let device = Device::flex();
        let layer = LinearConfig::new(7, 5).init(&device);
        linear(&layer, Tensor::<2>::zeros([2, 6], &device));
    }
}
