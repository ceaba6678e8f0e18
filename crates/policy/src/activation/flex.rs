//! [`siams_kernels::tanh`] as a burn backend extension for the Flex CPU backend,
//! with its backward under autodiff (like the convolution's, `conv/flex.rs`). Other backends
//! never reach it: [`super::tanh`] routes them to burn's tanh.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Flex, backend_extension};
use siams_kernels::tanh as kernel;

use crate::flex_data::{contiguous, tensor, values};

/// tanh, elementwise, of a tensor of any rank.
#[backend_extension(Flex, Autodiff)]
pub trait TanhBackend: Backend {
    /// `tanh(x)`, the same bits natively and in wasm.
    fn portable_tanh(x: FloatTensor<Self>) -> FloatTensor<Self>;
}

impl TanhBackend for Flex {
    fn portable_tanh(x: FlexTensor) -> FlexTensor {
        let x = contiguous(x);
        let mut out = vec![0.0; x.layout().num_elements()];
        kernel::tanh_slice(values(&x), &mut out);
        tensor(out, x.layout().shape().clone())
    }
}

/// The backward of [`TanhBackend::portable_tanh`] on Flex: `grad · (1 − y²)`.
#[derive(Debug)]
struct TanhBackward;

impl Backward<Flex, 1> for TanhBackward {
    /// The output.
    type State = FlexTensor;

    fn backward(
        self,
        ops: Ops<Self::State, 1>,
        grads: &mut Gradients,
        _checkpointer: &mut Checkpointer,
    ) {
        let [node] = ops.parents;
        let grad = contiguous(grads.consume::<Flex>(&ops.node));
        if let Some(node) = node {
            let y = ops.state;
            let shape = y.layout().shape().clone();
            let mut dx = values(&grad).to_vec();
            kernel::tanh_backward(values(&y), &mut dx);
            grads.register::<Flex>(node.id, tensor(dx, shape));
        }
    }
}

impl<C: CheckpointStrategy> TanhBackend for Autodiff<Flex, C> {
    fn portable_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        match TanhBackward
            .prepare::<C>([x.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => {
                let out = Flex::portable_tanh(x.primitive().clone());
                prep.finish(out.clone(), out)
            }
            OpsKind::UnTracked(prep) => prep.finish(Flex::portable_tanh(x.into_primitive())),
        }
    }
}
