//! The CNN's convolution + ReLU, with an implementation of its own for the CPU backend.
//!
//! burn-flex's conv2d has no backward of its own: burn's generic one computes the input
//! gradient as a transposed convolution and the weight gradient as a convolution with the
//! output gradient as its kernel, which made a pixel PPO update 2–3× slower than PyTorch's on
//! the same CPU. On the Flex backend (natively and in wasm) [`conv2d_relu`] runs the
//! im2col formulation instead ([`im2col`]): one matrix product per sample forward, two
//! backward, fused with the bias and the ReLU. Every other backend (WebGPU, wgpu), and any
//! layer it does not cover (padding, dilation, groups, no bias, not `f32`), uses burn's
//! `Conv2d::forward` and `relu`. [`ConvImpl::Burn`] forces burn's path everywhere, to compare.

mod flex;
pub mod im2col;

use burn::backend::Dispatch;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::Conv2d;
use burn::tensor::activation::relu;
use burn::tensor::{DType, Device, Tensor};
use serde::{Deserialize, Serialize};

use self::flex::ConvReluBackend;

/// Which convolution the CNN runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConvImpl {
    /// siams's im2col convolution on the CPU backend where it applies, burn's elsewhere.
    #[default]
    Auto,
    /// burn's `Conv2d::forward` then `relu`, on every backend.
    Burn,
}

impl ConvImpl {
    /// Every choice, in a stable order (for benchmarks and tests).
    pub const ALL: [ConvImpl; 2] = [ConvImpl::Auto, ConvImpl::Burn];

    /// The name used in configs and benchmark output.
    pub fn name(self) -> &'static str {
        match self {
            ConvImpl::Auto => "auto",
            ConvImpl::Burn => "burn",
        }
    }
}

/// `relu(conv(x))` for one layer, by `imp` (see the module docs).
pub fn conv2d_relu(conv: &Conv2d, x: Tensor<4>, imp: ConvImpl) -> Tensor<4> {
    let weight = conv.weight.val();
    if imp == ConvImpl::Auto && im2col_applies(conv, &weight, &x) {
        let bias = conv.bias.as_ref().expect("checked").val();
        Tensor::from_dispatch(<Dispatch as ConvReluBackend>::conv2d_relu(
            x.into_dispatch(),
            weight.into_dispatch(),
            bias.into_dispatch(),
            conv.stride[0],
            conv.stride[1],
        ))
    } else {
        relu(conv.forward(x))
    }
}

/// Whether the im2col convolution covers this layer and input: the Flex backend (with or
/// without autodiff), `f32`, valid padding, unit dilation, one group, a bias, and a kernel
/// that fits the input.
fn im2col_applies(conv: &Conv2d, weight: &Tensor<4>, x: &Tensor<4>) -> bool {
    let [_, _, h, w] = x.dims();
    let [_, _, kh, kw] = weight.dims();
    x.device().inner() == Device::flex()
        && x.dtype() == DType::F32
        && weight.dtype() == DType::F32
        && matches!(conv.padding, PaddingConfig2d::Valid)
        && conv.dilation == [1, 1]
        && conv.groups == 1
        && conv.bias.is_some()
        && kh <= h
        && kw <= w
        && conv.stride.iter().all(|&s| s > 0)
}

#[cfg(test)]
mod tests {
    use burn::nn::conv::Conv2dConfig;
    use burn::tensor::{Distribution, Tensor};

    use super::*;

    /// Every parameter's and the input's gradient of `Σ relu(conv(x)) ⊙ r`, and the output.
    fn run(conv: &Conv2d, x: &Tensor<4>, r: &Tensor<4>, imp: ConvImpl) -> [Vec<f32>; 4] {
        let x = x.clone().require_grad();
        let out = conv2d_relu(conv, x.clone(), imp);
        let grads = (out.clone() * r.clone()).sum().backward();
        let read = |t: Tensor<1>| t.into_data().try_to_vec::<f32>().unwrap();
        [
            read(out.flatten(0, 3)),
            read(x.grad(&grads).unwrap().flatten(0, 3)),
            read(conv.weight.val().grad(&grads).unwrap().flatten(0, 3)),
            read(conv.bias.as_ref().unwrap().val().grad(&grads).unwrap()),
        ]
    }

    fn assert_close(a: &[f32], b: &[f32], what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: lengths");
        let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-5 * scale,
                "{what}[{i}]: {x} (im2col) vs {y} (burn)"
            );
        }
    }

    #[test]
    fn im2col_equals_burns_conv_forward_and_backward_for_many_shapes() {
        let device = Device::flex().autodiff();
        // (batch, c_in, h, w, c_out, kernel, stride): the policy's three layers and odd ones.
        let cases = [
            (3, 3, 60, 80, 32, [5, 5], [2, 2]),
            (2, 32, 28, 38, 32, [5, 5], [2, 2]),
            (9, 32, 12, 17, 32, [4, 4], [2, 2]),
            (1, 1, 5, 5, 1, [5, 5], [1, 1]),
            (17, 2, 7, 9, 3, [2, 3], [3, 1]),
            (5, 4, 6, 11, 6, [1, 1], [1, 2]),
        ];
        for (batch, cin, h, w, cout, kernel, stride) in cases {
            let conv = Conv2dConfig::new([cin, cout], kernel)
                .with_stride(stride)
                .init(&device);
            let x = Tensor::random([batch, cin, h, w], Distribution::Normal(0.0, 1.0), &device);
            let [_, _, oh, ow] = conv.forward(x.clone()).dims();
            let r = Tensor::random(
                [batch, cout, oh, ow],
                Distribution::Normal(0.0, 1.0),
                &device,
            );
            let ours = run(&conv, &x, &r, ConvImpl::Auto);
            let burns = run(&conv, &x, &r, ConvImpl::Burn);
            let case =
                format!("{batch}×{cin}×{h}×{w} → {cout}, kernel {kernel:?}, stride {stride:?}");
            for (what, (a, b)) in ["output", "∂x", "∂W", "∂b"]
                .iter()
                .zip(ours.iter().zip(&burns))
            {
                assert_close(a, b, &format!("{case}: {what}"));
            }
        }
    }

    #[test]
    fn the_same_on_one_and_several_threads() {
        let device = Device::flex().autodiff();
        let conv = Conv2dConfig::new([3, 8], [5, 5])
            .with_stride([2, 2])
            .init(&device);
        let x = Tensor::random([21, 3, 20, 24], Distribution::Normal(0.0, 1.0), &device);
        let r = Tensor::random([21, 8, 8, 10], Distribution::Normal(0.0, 1.0), &device);
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(&conv, &x, &r, ConvImpl::Auto))
        };
        assert_eq!(on(1), on(2));
    }

    #[test]
    fn layers_it_does_not_cover_fall_back_to_burn() {
        let device = Device::flex();
        let padded = Conv2dConfig::new([2, 3], [3, 3])
            .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
            .init(&device);
        let x = Tensor::<4>::random([2, 2, 6, 6], Distribution::Normal(0.0, 1.0), &device);
        assert!(!im2col_applies(&padded, &padded.weight.val(), &x));
        let out = conv2d_relu(&padded, x.clone(), ConvImpl::Auto);
        assert_eq!(out.dims(), [2, 3, 6, 6]);
        let no_bias = Conv2dConfig::new([2, 3], [3, 3])
            .with_bias(false)
            .init(&device);
        assert!(!im2col_applies(&no_bias, &no_bias.weight.val(), &x));
        let plain = Conv2dConfig::new([2, 3], [3, 3]).init(&device);
        assert!(im2col_applies(&plain, &plain.weight.val(), &x));
    }
}
