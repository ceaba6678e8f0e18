//! The one error type of the crate.

use crate::{AnchorKind, SpecKind};

/// Why a spec, an anchor, a range set or a mapping change was rejected.
///
/// Every variant names the field it is about, so a page can put the message beside the control
/// that produced it. A rejected change never alters anything (see [`crate::SpecMapping`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    /// A spec was given as a list of numbers of the wrong length for its kind.
    #[error("a {kind} spec has {expected} values ({fields}), got {got}")]
    FieldCount {
        /// The spec's kind.
        kind: SpecKind,
        /// How many values that kind has.
        expected: usize,
        /// Their names, in order.
        fields: &'static str,
        /// How many were given.
        got: usize,
    },
    /// A spec field is NaN or infinite.
    #[error("{field} is not a finite number (NaN or infinite)")]
    NonFinite {
        /// The field's name, e.g. `"d"` or `"theta_deg"`.
        field: &'static str,
    },
    /// A spec field lies outside its closed range `[min, max]`.
    #[error("{field} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The field's name, e.g. `"d"`.
        field: &'static str,
        /// The offending value.
        value: f32,
        /// The range's lower bound.
        min: f32,
        /// The range's upper bound.
        max: f32,
    },
    /// The spec's kind needs another kind of anchor (an area or reach spec needs a planar
    /// anchor, a cone spec a spatial one).
    #[error("a {spec} spec needs a {needed} anchor, but the symbol's anchor is {found}")]
    KindMismatch {
        /// The spec's kind.
        spec: SpecKind,
        /// The anchor kind that spec needs.
        needed: AnchorKind,
        /// The anchor kind it was given.
        found: AnchorKind,
    },
    /// An anchor vector is NaN/infinite, zero where a direction is needed, or (for a spatial
    /// anchor's `reference`) parallel to the axis.
    #[error("anchor {field} is degenerate: {reason}")]
    DegenerateAnchor {
        /// The anchor field, e.g. `"normal"`, `"axis"`, `"reference"`.
        field: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A range in [`crate::SpecRanges`] is unusable: a bound is not finite, `min > max`, or a
    /// length's range goes below 0.
    #[error("range {field} = [{min}, {max}] is invalid: {reason}")]
    InvalidRange {
        /// The range's path, e.g. `"area.d"`.
        field: &'static str,
        /// The range's lower bound.
        min: f32,
        /// The range's upper bound.
        max: f32,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A mapping change named a proposition the mapping has no binding for.
    #[error("proposition #{index} has no binding in this mapping")]
    UnknownProp {
        /// The proposition's index ([`siams_ltl::Prop::index`]).
        index: usize,
    },
    /// Two bindings name the same proposition (give each spec its own proposition; two
    /// propositions may share one anchor).
    #[error("proposition #{index} is bound twice; each proposition gets one binding")]
    DuplicateProp {
        /// The proposition's index ([`siams_ltl::Prop::index`]).
        index: usize,
    },
}
