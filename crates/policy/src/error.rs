//! The crate's error type.

use siams_ltl::graph::GraphError;

/// Everything that can go wrong building inputs or running a policy.
///
/// Every variant carries enough to act on: the tensor's name and the shape the network expects,
/// or the formula/proposition that did not fit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// A formula's graph has more nodes than the GNN accepts.
    #[error("the graph of formula `{formula}` has more than {limit} nodes")]
    GraphTooLarge {
        /// The formula, printed.
        formula: String,
        /// The node limit.
        limit: usize,
    },
    /// A formula uses a proposition the vocabulary has no slot for.
    #[error("proposition `{proposition}` of formula `{formula}` is not in the vocabulary")]
    UnknownProposition {
        /// The formula, printed.
        formula: String,
        /// The proposition's name.
        proposition: String,
    },
    /// A tensor has the wrong shape.
    #[error("`{tensor}` has shape {actual:?}, expected {expected}")]
    Shape {
        /// Which tensor.
        tensor: &'static str,
        /// The shape it has.
        actual: Vec<usize>,
        /// The shape the network expects, written out (e.g. `[B, 3, 60, 80]`).
        expected: String,
    },
    /// A batch with no samples.
    #[error("the batch is empty: `{what}` needs at least one sample")]
    EmptyBatch {
        /// What was asked for.
        what: &'static str,
    },
    /// A next-symbol index is past the one-hot width.
    #[error(
        "next symbol {index} of sample {sample} does not fit a one-hot of {max_symbols} symbols"
    )]
    SymbolOutOfRange {
        /// The sample.
        sample: usize,
        /// The symbol index.
        index: usize,
        /// The one-hot width.
        max_symbols: usize,
    },
    /// The input does not match the policy's configuration (e.g. pixels for a state policy).
    #[error("input does not match the policy: {0}")]
    Mismatch(String),
    /// A configuration that cannot be built.
    #[error("invalid policy configuration: {0}")]
    Config(String),
}

impl PolicyError {
    /// Maps a graph error for `formula` (already printed).
    pub(crate) fn from_graph(err: GraphError, formula: String) -> Self {
        match err {
            GraphError::TooLarge { limit } => PolicyError::GraphTooLarge { formula, limit },
            GraphError::UnknownProposition(proposition) => PolicyError::UnknownProposition {
                formula,
                proposition,
            },
            GraphError::TooManyPropositions { given, slots } => PolicyError::Config(format!(
                "{given} propositions do not fit a vocabulary with {slots} slots"
            )),
        }
    }
}

/// Checks that `actual` matches `expected`, where `None` entries match anything.
pub(crate) fn check_shape(
    tensor: &'static str,
    actual: &[usize],
    expected: &[Option<usize>],
    written: impl FnOnce() -> String,
) -> Result<(), PolicyError> {
    let ok = actual.len() == expected.len()
        && actual
            .iter()
            .zip(expected)
            .all(|(a, e)| e.is_none_or(|e| e == *a));
    if ok {
        Ok(())
    } else {
        Err(PolicyError::Shape {
            tensor,
            actual: actual.to_vec(),
            expected: written(),
        })
    }
}
