//! The task encoder: LTL2Action's `RGCN_8x32_ROOT_SHARED` graph network over formula graphs.
//!
//! ```text
//! h0 = Linear(vocab → 32)(x)
//! repeat 8 times, one shared relational conv:
//!     h[v] = tanh( Σ_kind Σ_{(u → v) of kind} W_kind · [h, h0][u] + b )
//! embedding = Linear(32 → 32)(h[root])
//! ```
//!
//! Four weight matrices `W_kind: 64 → 32` (edge kinds self, arg, arg1, arg2), one bias, sum
//! aggregation into the destination, no normalisation: DGL's `RelGraphConv` as LTL2Action uses
//! it. Initialisation follows DGL too (Xavier-uniform with ReLU gain, zero bias).
//!
//! The pass is batched over the distinct graphs of a [`GraphBatch`] (their nodes concatenated)
//! and fused over edge kinds: `Y = [h, h0] · [W_self | W_arg | W_arg1 | W_arg2]` is one
//! `[N, 4·32]` matmul, reshaped to `[4N, 32]` so row `4u + kind` is `W_kind · [h, h0][u]`;
//! one `select` gathers each edge's message by `message_src = 4·src + kind`, and one
//! `select_assign(0, message_dst, messages, IndexingUpdateOp::Add)` sums the messages into
//! their destination rows (burn's `select_assign` with `Add` accumulates duplicate indices,
//! and its backward is a `select` of the output gradient). The root rows are read with
//! `select(0, roots)`, and samples get their graph's embedding with
//! `select(0, sample_graph)`, so each distinct formula is encoded once per batch.

use burn::module::{Module, Param};
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::tensor::{Device, IndexingUpdateOp, Tensor};
use serde::{Deserialize, Serialize};

use crate::activation::tanh;
use crate::input::{EDGE_KINDS, GraphBatch};

/// The GNN's layout; the defaults are LTL2Action's `RGCN_8x32_ROOT_SHARED`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GnnConfig {
    /// Width of the node states (32).
    pub hidden: usize,
    /// How many times the shared relational conv runs (8).
    pub rounds: usize,
    /// Width of the task embedding after the readout layer (32).
    pub output: usize,
}

impl Default for GnnConfig {
    fn default() -> Self {
        GnnConfig {
            hidden: 32,
            rounds: 8,
            output: 32,
        }
    }
}

impl GnnConfig {
    /// Builds the encoder for node features of width `vocab` on `device`.
    pub fn init(&self, vocab: usize, device: &Device) -> GnnEncoder {
        let h = self.hidden;
        let conv_weight = Initializer::XavierUniform {
            gain: std::f64::consts::SQRT_2,
        }
        .init_with([EDGE_KINDS.len(), 2 * h, h], Some(2 * h), Some(h), device);
        let conv_bias = Initializer::Zeros.init([h], device);
        GnnEncoder {
            input: LinearConfig::new(vocab, h).init(device),
            conv_weight,
            conv_bias,
            readout: LinearConfig::new(h, self.output).init(device),
            rounds: self.rounds,
            vocab,
        }
    }
}

/// The relational graph network (see the module docs).
#[derive(Module, Debug)]
pub struct GnnEncoder {
    /// `Linear(vocab → hidden)`: the node features' embedding `h0`.
    pub input: Linear,
    /// The shared conv's weights, one `[2·hidden, hidden]` matrix per edge kind:
    /// `[4, 2·hidden, hidden]` in [`EDGE_KINDS`] order.
    pub conv_weight: Param<Tensor<3>>,
    /// The shared conv's bias `[hidden]`.
    pub conv_bias: Param<Tensor<1>>,
    /// `Linear(hidden → output)` applied to the root node's state.
    pub readout: Linear,
    /// Rounds of message passing.
    #[module(skip)]
    rounds: usize,
    /// The node feature width it reads.
    #[module(skip)]
    vocab: usize,
}

impl GnnEncoder {
    /// The node feature width it reads.
    pub fn vocab_len(&self) -> usize {
        self.vocab
    }

    /// The embedding width.
    pub fn output_len(&self) -> usize {
        self.readout.weight.dims()[1]
    }

    /// One embedding per distinct graph, `[G, output]`.
    pub fn forward_graphs(&self, graphs: &GraphBatch) -> Tensor<2> {
        let [kinds, two_h, h] = self.conv_weight.dims();
        let nodes = graphs.nodes();
        // [2h, kinds·h]: column kind·h + j is W_kind's column j.
        let w = self
            .conv_weight
            .val()
            .swap_dims(0, 1)
            .reshape([two_h, kinds * h]);
        let bias = self.conv_bias.val().reshape([1, h]);
        let device = graphs.features.device();
        let h0 = self.input.forward(graphs.features.clone());
        let mut state = h0.clone();
        for _ in 0..self.rounds {
            let x = Tensor::cat(vec![state, h0.clone()], 1);
            let per_kind = x.matmul(w.clone()).reshape([nodes * kinds, h]);
            let messages = per_kind.select(0, graphs.message_src.clone());
            let summed = Tensor::<2>::zeros([nodes, h], &device).select_assign(
                0,
                graphs.message_dst.clone(),
                messages,
                IndexingUpdateOp::Add,
            );
            state = tanh(summed + bias.clone());
        }
        let roots = state.select(0, graphs.roots.clone());
        self.readout.forward(roots)
    }

    /// One embedding per sample, `[B, output]` (each sample's graph's row).
    pub fn forward(&self, graphs: &GraphBatch) -> Tensor<2> {
        self.forward_graphs(graphs)
            .select(0, graphs.sample_graph.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use siams_ltl::graph::{FormulaGraph, Vocabulary};
    use siams_ltl::{Formula, Store};

    fn setup() -> (Store, Vocabulary) {
        let mut store = Store::new();
        let props = ["a", "b", "c", "d"]
            .iter()
            .map(|n| store.prop(n).unwrap())
            .collect();
        (store, Vocabulary::new(props, 8).unwrap())
    }

    /// A plain per-edge implementation of the same conv on one graph, for reference.
    fn reference(gnn: &GnnEncoder, store: &Store, vocab: &Vocabulary, f: Formula) -> Vec<f32> {
        let device = Device::flex();
        let graph = FormulaGraph::new(store, f).unwrap();
        let n = graph.node_count();
        let x = Tensor::<2>::from_data(
            burn::tensor::TensorData::new(vocab.encode(store, &graph).unwrap(), [n, vocab.len()]),
            &device,
        );
        let h0 = gnn.input.forward(x);
        let w = gnn.conv_weight.val();
        let [_, two_h, hid] = w.dims();
        let mut h = h0.clone();
        for _ in 0..gnn.rounds {
            let x = Tensor::cat(vec![h, h0.clone()], 1);
            let mut acc = Tensor::<2>::zeros([n, hid], &device);
            for (src, dst, kind) in graph.edges() {
                let wk = w
                    .clone()
                    .slice([kind as usize..kind as usize + 1, 0..two_h, 0..hid])
                    .reshape([two_h, hid]);
                let msg = x.clone().slice([src..src + 1, 0..two_h]).matmul(wk);
                let row = acc.clone().slice([dst..dst + 1, 0..hid]) + msg;
                acc = acc.slice_assign([dst..dst + 1, 0..hid], row);
            }
            h = tanh(acc + gnn.conv_bias.val().reshape([1, hid]));
        }
        let root = h.slice([0..1, 0..hid]);
        gnn.readout
            .forward(root)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
    }

    #[test]
    fn batched_embeddings_equal_unbatched_ones() {
        let device = Device::flex();
        let (mut store, vocab) = setup();
        let gnn = GnnConfig::default().init(vocab.len(), &device);
        let texts = [
            "F(a & F b)",
            "!a U (c & (!b U d))",
            "a",
            "F(a | b) & F(c & F d)",
        ];
        let formulas: Vec<_> = texts.iter().map(|t| store.parse(t).unwrap()).collect();
        // Different sizes in one batch, repeated samples.
        let samples = [
            formulas[0],
            formulas[1],
            formulas[0],
            formulas[2],
            formulas[3],
            formulas[1],
        ];
        let batch = GraphBatch::build(&store, &vocab, &samples, &device).unwrap();
        assert_eq!(batch.graphs(), 4);
        let out = gnn.forward(&batch);
        assert_eq!(out.dims(), [6, 32]);
        let rows = out.into_data().try_to_vec::<f32>().unwrap();
        for (i, f) in samples.iter().enumerate() {
            let alone = GraphBatch::build(&store, &vocab, &[*f], &device).unwrap();
            let single = gnn.forward(&alone).into_data().try_to_vec::<f32>().unwrap();
            let by_edge = reference(&gnn, &store, &vocab, *f);
            for j in 0..32 {
                let b = rows[i * 32 + j];
                assert!(
                    (b - single[j]).abs() < 1e-5,
                    "sample {i} dim {j}: {b} vs {}",
                    single[j]
                );
                assert!(
                    (b - by_edge[j]).abs() < 1e-5,
                    "sample {i} dim {j}: {b} vs {}",
                    by_edge[j]
                );
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

        /// Whatever the samples' order and repetition, a sample's embedding is its formula's
        /// embedding computed alone, and each distinct formula is one graph.
        #[test]
        fn any_minibatch_embeds_like_each_formula_alone(
            picks in proptest::collection::vec(0usize..5, 1..12)
        ) {
            let device = Device::flex();
            let (mut store, vocab) = setup();
            let texts = ["F(a & F(b & F c))", "a U b", "G !d & F(c | a)", "X a", "true"];
            let pool: Vec<Formula> = texts.iter().map(|t| store.parse(t).unwrap()).collect();
            let gnn = GnnConfig { rounds: 3, ..GnnConfig::default() }.init(vocab.len(), &device);
            let samples: Vec<Formula> = picks.iter().map(|&i| pool[i]).collect();
            let batch = GraphBatch::build(&store, &vocab, &samples, &device).unwrap();
            let mut distinct = picks.clone();
            distinct.sort_unstable();
            distinct.dedup();
            proptest::prop_assert_eq!(batch.graphs(), distinct.len());
            let rows = gnn.forward(&batch).into_data().try_to_vec::<f32>().unwrap();
            for (i, f) in samples.iter().enumerate() {
                let alone = GraphBatch::build(&store, &vocab, &[*f], &device).unwrap();
                let one = gnn.forward(&alone).into_data().try_to_vec::<f32>().unwrap();
                for j in 0..32 {
                    proptest::prop_assert!((rows[i * 32 + j] - one[j]).abs() < 1e-5);
                }
            }
        }
    }
}
