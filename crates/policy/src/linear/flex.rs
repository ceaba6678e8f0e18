//! [`siams_kernels::matmul`] as a burn backend extension for the Flex CPU backend, with both
//! gradients under autodiff (like the convolution's, `conv/flex.rs`). Other backends never
//! reach it: [`super::matmul`] routes them to burn's matmul.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Flex, backend_extension};
use siams_kernels::matmul::{MatRef, matmul};

use crate::flex_data::{contiguous, tensor, values};

/// The product of two matrices.
#[backend_extension(Flex, Autodiff)]
pub trait ProductBackend: Backend {
    /// `a · b` for `a` `[m, k]` and `b` `[k, n]` (already checked by the caller).
    fn product(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self>;
}

/// The `[rows, cols]` of a matrix.
fn dims(t: &FlexTensor) -> [usize; 2] {
    let shape = t.layout().shape();
    [shape[0], shape[1]]
}

impl ProductBackend for Flex {
    fn product(a: FlexTensor, b: FlexTensor) -> FlexTensor {
        let (a, b) = (contiguous(a), contiguous(b));
        let ([m, k], [_, n]) = (dims(&a), dims(&b));
        let mut out = vec![0.0; m * n];
        matmul(
            &mut out,
            MatRef::row_major(values(&a), m, k),
            MatRef::row_major(values(&b), k, n),
            false,
        );
        tensor(out, [m, n])
    }
}

/// The backward of [`ProductBackend::product`] on Flex: `∂a = g · bᵀ`, `∂b = aᵀ · g`, each
/// read through a transposed view.
#[derive(Debug)]
struct ProductBackward;

impl Backward<Flex, 2> for ProductBackward {
    /// Both operands, contiguous.
    type State = (FlexTensor, FlexTensor);

    fn backward(
        self,
        ops: Ops<Self::State, 2>,
        grads: &mut Gradients,
        _checkpointer: &mut Checkpointer,
    ) {
        let [node_a, node_b] = ops.parents;
        let grad = contiguous(grads.consume::<Flex>(&ops.node));
        let (a, b) = ops.state;
        let ([m, k], [_, n]) = (dims(&a), dims(&b));
        let g = MatRef::row_major(values(&grad), m, n);
        if let Some(node) = node_a {
            let mut da = vec![0.0; m * k];
            matmul(&mut da, g, MatRef::transposed(values(&b), n, k), false);
            grads.register::<Flex>(node.id, tensor(da, [m, k]));
        }
        if let Some(node) = node_b {
            let mut db = vec![0.0; k * n];
            matmul(&mut db, MatRef::transposed(values(&a), k, m), g, false);
            grads.register::<Flex>(node.id, tensor(db, [k, n]));
        }
    }
}

impl<C: CheckpointStrategy> ProductBackend for Autodiff<Flex, C> {
    fn product(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self> {
        match ProductBackward
            .prepare::<C>([a.node(), b.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => {
                let ap = contiguous(a.primitive().clone());
                let bp = contiguous(b.primitive().clone());
                let out = Flex::product(ap.clone(), bp.clone());
                prep.finish((ap, bp), out)
            }
            OpsKind::UnTracked(prep) => {
                prep.finish(Flex::product(a.into_primitive(), b.into_primitive()))
            }
        }
    }
}
