//! Formula analysis for the page: the formula report the CLI prints too
//! (`siams_ltl::report`, within the page's limits) and a capped display tree.

use serde::Serialize;
use siams_ltl::report::{FormulaReport, ParseErrorReport, ReportLimits};
use siams_ltl::{Formula, Operator, Store, View};

/// The most tree nodes [`analyze`] returns; beyond it, subtrees become one [`NodeKind::Elided`]
/// leaf so the page never draws (or freezes on) a huge tree.
pub const MAX_TREE_NODES: usize = 500;

/// The most bytes of formula text the page gets; longer text is cut with a trailing `…`.
pub const MAX_TEXT_BYTES: usize = 100_000;

/// Above this tree size the prefix form is not printed (it would exceed [`MAX_TEXT_BYTES`]).
pub const MAX_PREFIX_SIZE: usize = 10_000;

/// The page's report limits.
pub const PAGE_LIMITS: ReportLimits = ReportLimits {
    text_bytes: MAX_TEXT_BYTES,
    prefix_size: MAX_PREFIX_SIZE,
};

/// What a tree node stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    /// An operator (`F`, `&`, `U`, …); its operands are the children.
    Operator,
    /// A proposition.
    Proposition,
    /// `true` or `false`.
    Constant,
    /// Stands for subtrees left out after [`MAX_TREE_NODES`] nodes.
    Elided,
}

/// One node of the display tree.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct TreeNode {
    /// The text drawn in the node: an operator's Spot symbol, a proposition's name, `true`,
    /// `false`, or `…` for an elided node.
    pub label: String,
    /// A longer name for tooltips: the operator's prefix-form name (`eventually`, `until`, …),
    /// `proposition name`, or how many nodes an elided node stands for.
    pub title: String,
    /// What the node stands for.
    pub kind: NodeKind,
    /// Operands, in canonical order.
    pub children: Vec<TreeNode>,
}

/// A formula that parsed, as the page shows it: the formula report and its tree.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct Analysis {
    /// Always `true` (tells JS which shape it got).
    pub ok: bool,
    /// The report, its fields at the top level: `formula`, `prefix`, `co_safe`,
    /// `co_safe_reason`, `size`, `depth`, `propositions`.
    #[serde(flatten)]
    pub report: FormulaReport,
    /// The formula's tree, capped at [`MAX_TREE_NODES`] nodes.
    pub tree: TreeNode,
    /// Whether the tree was capped.
    pub tree_truncated: bool,
}

/// A formula that did not parse.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct Failure {
    /// Always `false`.
    pub ok: bool,
    /// What went wrong and where.
    pub error: ParseErrorReport,
}

impl Failure {
    /// A failure with no position in the input (e.g. stepping a decided formula).
    pub fn message(message: impl Into<String>) -> Self {
        Failure {
            ok: false,
            error: ParseErrorReport::message_only(message),
        }
    }
}

/// Either an [`Analysis`] or a [`Failure`], serialized as one or the other (`ok` tells them
/// apart).
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
#[serde(untagged)]
pub enum Outcome<T> {
    /// It worked.
    Ok(T),
    /// It did not.
    Err(Failure),
}

impl<T> Outcome<T> {
    /// The success value, if any.
    pub fn ok(self) -> Option<T> {
        match self {
            Outcome::Ok(t) => Some(t),
            Outcome::Err(_) => None,
        }
    }

    /// The failure, if any.
    pub fn err(self) -> Option<Failure> {
        match self {
            Outcome::Ok(_) => None,
            Outcome::Err(f) => Some(f),
        }
    }
}

/// `f` in Spot syntax, cut at [`MAX_TEXT_BYTES`] with a trailing `…`.
pub fn formula_text(store: &Store, f: Formula) -> String {
    store.display_limited(f, MAX_TEXT_BYTES)
}

fn leaf(label: &str, title: String, kind: NodeKind) -> TreeNode {
    TreeNode {
        label: label.to_owned(),
        title,
        kind,
        children: Vec::new(),
    }
}

fn elided(nodes: usize) -> TreeNode {
    let title = if nodes == 1 {
        "1 more node not drawn".to_owned()
    } else {
        format!("{nodes} more nodes not drawn")
    };
    leaf("…", title, NodeKind::Elided)
}

/// Builds `f`'s tree with at most `budget` nodes (counting elided leaves); returns the tree and
/// whether it was cut.
pub fn tree(store: &Store, f: Formula, budget: usize) -> (TreeNode, bool) {
    let mut left = budget.max(2);
    let mut cut = false;
    let t = build(store, f, &mut left, &mut cut);
    (t, cut)
}

fn build(store: &Store, f: Formula, left: &mut usize, cut: &mut bool) -> TreeNode {
    *left = left.saturating_sub(1);
    let (op, children): (Operator, Vec<Formula>) = match store.view(f) {
        View::True => return leaf("true", "constant true".into(), NodeKind::Constant),
        View::False => return leaf("false", "constant false".into(), NodeKind::Constant),
        View::Atom(p) => {
            let name = store.prop_name(p);
            return leaf(name, format!("proposition {name}"), NodeKind::Proposition);
        }
        View::Unary(op, a) => (Operator::Unary(op), vec![a]),
        View::Binary(op, a, b) => (Operator::Binary(op), vec![a, b]),
        View::Nary(op, ops) => (Operator::Nary(op), ops.to_vec()),
    };
    let mut node = TreeNode {
        label: op.spot_symbol().to_owned(),
        title: op.prefix_name().replace('_', " "),
        kind: NodeKind::Operator,
        children: Vec::with_capacity(children.len()),
    };
    for (i, &c) in children.iter().enumerate() {
        // Keep one node for an elided leaf while siblings follow, and give a child with operands
        // room for at least one of them (or its elided leaf), so the cap is never exceeded.
        let reserve = usize::from(i + 1 < children.len());
        let need = reserve + if store.size(c) > 1 { 2 } else { 1 };
        if *left < need {
            let rest = children[i..]
                .iter()
                .fold(0usize, |n, &c| n.saturating_add(store.size(c)));
            *cut = true;
            *left = left.saturating_sub(1);
            node.children.push(elided(rest));
            break;
        }
        *left -= reserve;
        node.children.push(build(store, c, left, cut));
        *left += reserve;
    }
    node
}

/// Analyses `text` (Spot syntax, or LTL2Action prefix form when it starts with `[`) in a fresh
/// store.
///
/// ```
/// let a = siams_web::analyze("<>(a && F b)").ok().unwrap();
/// assert_eq!(a.report.formula, "F(a & F b)");
/// assert!(a.report.co_safe);
/// let e = siams_web::analyze("F (a U").err().unwrap();
/// assert_eq!((e.error.start, e.error.end), (6, 6));
/// ```
pub fn analyze(text: &str) -> Outcome<Analysis> {
    let mut store = Store::new();
    match store.parse_any(text) {
        Ok(f) => Outcome::Ok(analysis_of(&mut store, f)),
        Err(e) => Outcome::Err(Failure {
            ok: false,
            error: ParseErrorReport::of(text, &e),
        }),
    }
}

/// The [`Analysis`] of `f`, already in `store`.
pub fn analysis_of(store: &mut Store, f: Formula) -> Analysis {
    let (tree, tree_truncated) = tree(store, f, MAX_TREE_NODES);
    Analysis {
        ok: true,
        report: FormulaReport::of(store, f, &PAGE_LIMITS),
        tree,
        tree_truncated,
    }
}
