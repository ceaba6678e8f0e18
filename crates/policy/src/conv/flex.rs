//! The im2col convolution as a burn backend extension for the Flex CPU backend, with its own
//! backward under autodiff (burn 0.22.1's `backend_extension`; see DESIGN.md's toolchain
//! facts). Other backends never reach it: [`super::conv2d_relu`] routes them to burn's conv2d.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Flex, backend_extension};

use super::im2col::{self, ConvGeometry};
use crate::flex_data::{contiguous, tensor, values};

/// `relu(conv2d(x, weight, stride) + bias)`, valid padding, as one operation.
#[backend_extension(Flex, Autodiff)]
pub trait ConvReluBackend: Backend {
    /// `x` `[B, C_in, H, W]`, `weight` `[C_out, C_in, k_h, k_w]`, `bias` `[C_out]`; returns
    /// `[B, C_out, H_out, W_out]`.
    fn conv2d_relu(
        x: FloatTensor<Self>,
        weight: FloatTensor<Self>,
        bias: FloatTensor<Self>,
        stride_h: usize,
        stride_w: usize,
    ) -> FloatTensor<Self>;
}

/// The geometry of `x` and `weight` (already checked by the caller).
fn geometry(x: &FlexTensor, weight: &FlexTensor, stride: [usize; 2]) -> ConvGeometry {
    let xs = x.layout().shape();
    let ws = weight.layout().shape();
    ConvGeometry {
        batch: xs[0],
        in_channels: xs[1],
        input: [xs[2], xs[3]],
        out_channels: ws[0],
        kernel: [ws[2], ws[3]],
        stride,
    }
}

impl ConvReluBackend for Flex {
    fn conv2d_relu(
        x: FlexTensor,
        weight: FlexTensor,
        bias: FlexTensor,
        stride_h: usize,
        stride_w: usize,
    ) -> FlexTensor {
        let (x, weight, bias) = (contiguous(x), contiguous(weight), contiguous(bias));
        let g = geometry(&x, &weight, [stride_h, stride_w]);
        let out = im2col::forward(&g, values(&x), values(&weight), values(&bias));
        let [oh, ow] = g.output().expect("checked geometry");
        tensor(out, [g.batch, g.out_channels, oh, ow])
    }
}

/// The backward of [`ConvReluBackend::conv2d_relu`] on Flex.
#[derive(Debug)]
struct ConvReluBackward {
    stride: [usize; 2],
}

impl Backward<Flex, 3> for ConvReluBackward {
    /// The input, the weight and the output (whose sign is ReLU's mask).
    type State = (FlexTensor, FlexTensor, FlexTensor);

    fn backward(
        self,
        ops: Ops<Self::State, 3>,
        grads: &mut Gradients,
        _checkpointer: &mut Checkpointer,
    ) {
        let [node_x, node_w, node_b] = ops.parents;
        let grad = contiguous(grads.consume::<Flex>(&ops.node));
        let (x, weight, output) = ops.state;
        let g = geometry(&x, &weight, self.stride);
        let result = im2col::backward(
            &g,
            values(&x),
            values(&weight),
            values(&output),
            values(&grad),
            node_x.is_some(),
        );
        if let (Some(node), Some(dx)) = (node_x, result.input) {
            let shape = x.layout().shape().clone();
            grads.register::<Flex>(node.id, tensor(dx, shape));
        }
        if let Some(node) = node_w {
            let shape = weight.layout().shape().clone();
            grads.register::<Flex>(node.id, tensor(result.weight, shape));
        }
        if let Some(node) = node_b {
            grads.register::<Flex>(node.id, tensor(result.bias, [g.out_channels]));
        }
    }
}

impl<C: CheckpointStrategy> ConvReluBackend for Autodiff<Flex, C> {
    fn conv2d_relu(
        x: FloatTensor<Self>,
        weight: FloatTensor<Self>,
        bias: FloatTensor<Self>,
        stride_h: usize,
        stride_w: usize,
    ) -> FloatTensor<Self> {
        let backward = ConvReluBackward {
            stride: [stride_h, stride_w],
        };
        match backward
            .prepare::<C>([x.node(), weight.node(), bias.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => {
                let xp = contiguous(x.primitive().clone());
                let wp = contiguous(weight.primitive().clone());
                let out = Flex::conv2d_relu(
                    xp.clone(),
                    wp.clone(),
                    bias.into_primitive(),
                    stride_h,
                    stride_w,
                );
                prep.finish((xp, wp, out.clone()), out)
            }
            OpsKind::UnTracked(prep) => prep.finish(Flex::conv2d_relu(
                x.into_primitive(),
                weight.into_primitive(),
                bias.into_primitive(),
                stride_h,
                stride_w,
            )),
        }
    }
}
