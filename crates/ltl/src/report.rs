//! The formula report: what `siams ltl parse` prints and what the page's analysis shows, one
//! type for both — the canonical formula, its prefix form, the co-safety verdict with its
//! reason, size, depth and propositions — and the report of a formula that does not parse,
//! with its offsets for Rust (bytes) and for JS (UTF-16 code units).
//!
//! ```
//! use siams_ltl::Store;
//! use siams_ltl::report::{FormulaReport, ReportLimits};
//!
//! let mut store = Store::new();
//! let f = store.parse("<>(b && F a)").unwrap();
//! let r = FormulaReport::of(&mut store, f, &ReportLimits::NONE);
//! assert_eq!(r.formula, "F(b & F a)");
//! assert_eq!(r.prefix.as_deref(), Some(r#"["eventually", ["and", "b", ["eventually", "a"]]]"#));
//! assert!(r.co_safe);
//! assert_eq!(r.propositions, ["b", "a"]);
//! ```

use serde::Serialize;

use crate::{Formula, ParseError, Store};

/// How much text a report may hold: the page caps both so that a huge formula never freezes
/// it; the command line prints everything ([`ReportLimits::NONE`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReportLimits {
    /// The most bytes of the canonical formula (longer text is cut with a trailing `…`).
    pub text_bytes: usize,
    /// The largest formula (in nodes) whose prefix form is printed; larger ones get none.
    pub prefix_size: usize,
}

impl ReportLimits {
    /// No limits.
    pub const NONE: ReportLimits = ReportLimits {
        text_bytes: usize::MAX,
        prefix_size: usize::MAX,
    };
}

/// A formula that parsed, described.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FormulaReport {
    /// The canonical formula in Spot syntax (cut at [`ReportLimits::text_bytes`]).
    pub formula: String,
    /// The canonical formula in LTL2Action's prefix form, a JSON text that both parsers read
    /// back; `null` above [`ReportLimits::prefix_size`] nodes.
    pub prefix: Option<String>,
    /// Whether the formula is syntactically co-safe (every satisfying trace has a finite good
    /// prefix, so progression can reach `true`).
    pub co_safe: bool,
    /// Why it is or is not co-safe, for a person.
    pub co_safe_reason: String,
    /// Operator and proposition occurrences in the formula's tree.
    pub size: usize,
    /// How deeply operators nest.
    pub depth: usize,
    /// The propositions the formula mentions, in the store's order (the order of first
    /// appearance in the input, for a formula parsed into a fresh store).
    pub propositions: Vec<String>,
}

/// Why a co-safe formula is co-safe, in words.
pub const CO_SAFE_REASON: &str = "syntactically co-safe: its negation normal form uses only \
    true, false, p, !p, &, |, X, F, U and M, so every satisfying trace has a finite good prefix \
    and progression can reach true";

impl FormulaReport {
    /// The report of `f` (in `store`), within `limits`.
    pub fn of(store: &mut Store, f: Formula, limits: &ReportLimits) -> FormulaReport {
        let size = store.size(f);
        let (co_safe, co_safe_reason) = match store.is_co_safe(f) {
            Ok(()) => (true, CO_SAFE_REASON.to_owned()),
            // `explain` quotes a bounded excerpt of the offending subformula.
            Err(why) => (false, why.explain(store)),
        };
        FormulaReport {
            formula: store.display_limited(f, limits.text_bytes),
            prefix: (size <= limits.prefix_size).then(|| store.to_prefix(f)),
            co_safe,
            co_safe_reason,
            size,
            depth: store.depth(f),
            propositions: store.prop_names_of(f),
        }
    }
}

/// A formula that does not parse: what is wrong and where.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ParseErrorReport {
    /// What is wrong, for a person (no position in it).
    pub message: String,
    /// Start of the offending text, a byte offset into the input.
    pub start: usize,
    /// End of the offending text (exclusive), a byte offset; equals `start` at the end of
    /// input.
    pub end: usize,
    /// `start` as a UTF-16 code unit offset (how JS strings index).
    pub start_utf16: usize,
    /// `end` as a UTF-16 code unit offset.
    pub end_utf16: usize,
    /// The 1-based character column where the error starts (0 when the report is of no
    /// place in an input, see [`ParseErrorReport::message_only`]).
    pub column: usize,
}

impl ParseErrorReport {
    /// The report of `err`, an error in `text`.
    pub fn of(text: &str, err: &ParseError) -> ParseErrorReport {
        let start = floor_boundary(text, err.span.start);
        let end = floor_boundary(text, err.span.end.max(start));
        let start_utf16 = text[..start].encode_utf16().count();
        ParseErrorReport {
            message: err.kind.to_string(),
            start,
            end,
            start_utf16,
            end_utf16: start_utf16 + text[start..end].encode_utf16().count(),
            column: text[..start].chars().count() + 1,
        }
    }

    /// A report with a message and no place (e.g. stepping a decided formula).
    pub fn message_only(message: impl Into<String>) -> ParseErrorReport {
        ParseErrorReport {
            message: message.into(),
            start: 0,
            end: 0,
            start_utf16: 0,
            end_utf16: 0,
            column: 0,
        }
    }
}

/// The largest char boundary of `text` at or below `i`.
fn floor_boundary(text: &str, i: usize) -> usize {
    let mut i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_has_every_field() {
        let mut store = Store::new();
        let f = store.parse("F(b & F a) & G c").unwrap();
        let r = FormulaReport::of(&mut store, f, &ReportLimits::NONE);
        assert!(!r.co_safe);
        assert!(r.co_safe_reason.contains("`G`"), "{}", r.co_safe_reason);
        assert_eq!(r.propositions, ["b", "a", "c"]);
        let prefix = r.prefix.unwrap();
        assert_eq!(
            store.parse_any(&prefix),
            Ok(f),
            "the prefix form reads back"
        );
        assert!(r.size > r.depth && r.depth >= 3);
    }

    #[test]
    fn limits_cut_the_text_and_drop_the_prefix() {
        let mut store = Store::new();
        let text = (0..200)
            .map(|i| format!("F p{i}"))
            .collect::<Vec<_>>()
            .join(" & ");
        let f = store.parse(&text).unwrap();
        let limits = ReportLimits {
            text_bytes: 100,
            prefix_size: 50,
        };
        let r = FormulaReport::of(&mut store, f, &limits);
        assert!(r.formula.len() <= 100 + '…'.len_utf8() && r.formula.ends_with('…'));
        assert_eq!(r.prefix, None);
        assert_eq!(r.size, store.size(f));
    }

    #[test]
    fn error_offsets_count_bytes_and_utf16_units() {
        let mut store = Store::new();
        let text = "F(é U";
        let err = store.parse_any(text).unwrap_err();
        let r = ParseErrorReport::of(text, &err);
        // `é` is no proposition: two bytes, one UTF-16 unit.
        assert_eq!((r.start, r.end), (2, 4));
        assert_eq!((r.start_utf16, r.end_utf16, r.column), (2, 3, 3));
        assert_eq!(ParseErrorReport::message_only("no").column, 0);
    }
}
