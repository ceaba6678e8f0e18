//! Interned formulas: the [`Store`], its canonical constructors and read access.
//!
//! Every formula lives in a [`Store`] and is named by a small copyable [`Formula`] id. The store
//! hash-conses: building the same formula twice gives the same id, so equality and hashing of
//! formulas are O(1). The constructors put formulas in a canonical form as they build them:
//!
//! * `∧`/`∨` are n-ary: nested operands are flattened, sorted in a fixed structural order,
//!   duplicates dropped, `true`/`false` folded, `x ∧ ¬x` and `x ∨ ¬x` decided, and operands that
//!   a syntactic implication check ([`Store::implies`]) shows redundant are absorbed, e.g.
//!   `F ψ ∨ F(x ∧ F ψ) → F ψ`;
//! * unary and binary operators fold constants and idempotence (`¬¬a → a`, `F F a → F a`,
//!   `X true → true`, `a U false → false`, `true U b → F b`, …);
//! * `↔` and `xor` order their two operands.
//!
//! The structural order does not depend on the order in which formulas were interned (by kind of
//! operator, then size, then children, then proposition names), so the canonical text
//! of a formula is the same in every store, natively and in wasm.

use std::cmp::Ordering;
use std::fmt;

use hashbrown::{HashMap, HashTable};

/// The largest number of distinct propositions one store can hold (the width of a [`PropSet`]).
pub const MAX_PROPOSITIONS: usize = 256;

/// How many operands an `∧`/`∨` may have for the quadratic absorption pass to run on it.
pub const ABSORPTION_LIMIT: usize = 16;

/// How many steps one syntactic implication check (used by absorption) may take: enough for
/// the long narrow `F`-chains of tasks, bounded for wide formulas.
const IMPLICATION_BUDGET: u32 = 96;

/// A formula's id in its [`Store`]. Copyable; equal ids mean equal (canonical) formulas.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Formula(u32);

impl Formula {
    /// The id as a plain index (stable for the lifetime of its store).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A proposition's id in its [`Store`] (an index below [`MAX_PROPOSITIONS`]).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Prop(u16);

impl Prop {
    /// The proposition's index in its store, below [`MAX_PROPOSITIONS`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A set of propositions as a fixed 256-bit bitset: a truth assignment σ (the propositions true
/// at one step) or the propositions a formula mentions. Copyable and allocation-free.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct PropSet([u64; MAX_PROPOSITIONS / 64]);

impl PropSet {
    /// The empty set.
    pub const EMPTY: PropSet = PropSet([0; MAX_PROPOSITIONS / 64]);

    /// Adds `p`.
    pub fn insert(&mut self, p: Prop) {
        self.0[p.index() / 64] |= 1 << (p.index() % 64);
    }

    /// Removes `p`.
    pub fn remove(&mut self, p: Prop) {
        self.0[p.index() / 64] &= !(1 << (p.index() % 64));
    }

    /// Whether `p` is in the set.
    pub fn contains(&self, p: Prop) -> bool {
        self.0[p.index() / 64] & (1 << (p.index() % 64)) != 0
    }

    /// The propositions in both sets.
    pub fn intersection(&self, other: &PropSet) -> PropSet {
        let mut out = *self;
        for (o, w) in out.0.iter_mut().zip(other.0) {
            *o &= w;
        }
        out
    }

    /// The propositions in either set.
    pub fn union(&self, other: &PropSet) -> PropSet {
        let mut out = *self;
        for (o, w) in out.0.iter_mut().zip(other.0) {
            *o |= w;
        }
        out
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0.iter().all(|&w| w == 0)
    }

    /// How many propositions the set holds.
    pub fn len(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The propositions in increasing index order.
    pub fn iter(&self) -> impl Iterator<Item = Prop> + '_ {
        (0..MAX_PROPOSITIONS)
            .filter(|&i| self.0[i / 64] & (1 << (i % 64)) != 0)
            .map(|i| Prop(i as u16))
    }
}

impl FromIterator<Prop> for PropSet {
    fn from_iter<I: IntoIterator<Item = Prop>>(iter: I) -> Self {
        let mut set = PropSet::EMPTY;
        for p in iter {
            set.insert(p);
        }
        set
    }
}

/// Unary operators.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum UnaryOp {
    /// `¬a` (`!a`, `~a`).
    Not,
    /// `X a`: `a` holds at the next step.
    Next,
    /// `F a`: `a` holds at some step from now on.
    Eventually,
    /// `G a`: `a` holds at every step from now on.
    Always,
}

/// Binary operators.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum BinaryOp {
    /// `a U b`: `b` eventually holds and `a` holds until then.
    Until,
    /// `a R b`: `b` holds up to and including the first step where `a` holds (or forever).
    Release,
    /// `a W b`: weak until, `a U b` or `G a`.
    WeakUntil,
    /// `a M b`: strong release, `a R b` and `F a`.
    StrongRelease,
    /// `a -> b`.
    Implies,
    /// `a <-> b`.
    Equiv,
    /// `a xor b`.
    Xor,
}

/// N-ary (associative, commutative) operators.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum NaryOp {
    /// Conjunction `a & b & …`.
    And,
    /// Disjunction `a | b | …`.
    Or,
}

/// Any operator, for vocabularies and messages.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Operator {
    /// A unary operator.
    Unary(UnaryOp),
    /// A binary operator.
    Binary(BinaryOp),
    /// An n-ary operator.
    Nary(NaryOp),
}

impl Operator {
    /// Every operator, in the fixed order vocabularies use.
    pub const ALL: [Operator; 13] = [
        Operator::Unary(UnaryOp::Not),
        Operator::Unary(UnaryOp::Next),
        Operator::Unary(UnaryOp::Eventually),
        Operator::Unary(UnaryOp::Always),
        Operator::Nary(NaryOp::And),
        Operator::Nary(NaryOp::Or),
        Operator::Binary(BinaryOp::Until),
        Operator::Binary(BinaryOp::Release),
        Operator::Binary(BinaryOp::WeakUntil),
        Operator::Binary(BinaryOp::StrongRelease),
        Operator::Binary(BinaryOp::Implies),
        Operator::Binary(BinaryOp::Equiv),
        Operator::Binary(BinaryOp::Xor),
    ];

    /// The operator's name in LTL2Action's prefix form (`"eventually"`, `"until"`, …).
    pub fn prefix_name(self) -> &'static str {
        match self {
            Operator::Unary(UnaryOp::Not) => "not",
            Operator::Unary(UnaryOp::Next) => "next",
            Operator::Unary(UnaryOp::Eventually) => "eventually",
            Operator::Unary(UnaryOp::Always) => "always",
            Operator::Nary(NaryOp::And) => "and",
            Operator::Nary(NaryOp::Or) => "or",
            Operator::Binary(BinaryOp::Until) => "until",
            Operator::Binary(BinaryOp::Release) => "release",
            Operator::Binary(BinaryOp::WeakUntil) => "weak_until",
            Operator::Binary(BinaryOp::StrongRelease) => "strong_release",
            Operator::Binary(BinaryOp::Implies) => "implies",
            Operator::Binary(BinaryOp::Equiv) => "equiv",
            Operator::Binary(BinaryOp::Xor) => "xor",
        }
    }

    /// The operator's symbol in Spot's syntax (`"F"`, `"U"`, `"&"`, …).
    pub fn spot_symbol(self) -> &'static str {
        match self {
            Operator::Unary(UnaryOp::Not) => "!",
            Operator::Unary(UnaryOp::Next) => "X",
            Operator::Unary(UnaryOp::Eventually) => "F",
            Operator::Unary(UnaryOp::Always) => "G",
            Operator::Nary(NaryOp::And) => "&",
            Operator::Nary(NaryOp::Or) => "|",
            Operator::Binary(BinaryOp::Until) => "U",
            Operator::Binary(BinaryOp::Release) => "R",
            Operator::Binary(BinaryOp::WeakUntil) => "W",
            Operator::Binary(BinaryOp::StrongRelease) => "M",
            Operator::Binary(BinaryOp::Implies) => "->",
            Operator::Binary(BinaryOp::Equiv) => "<->",
            Operator::Binary(BinaryOp::Xor) => "xor",
        }
    }
}

impl fmt::Display for Operator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.spot_symbol())
    }
}

/// One level of a formula, as [`Store::view`] shows it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum View<'a> {
    /// The constant `true`.
    True,
    /// The constant `false`.
    False,
    /// A proposition.
    Atom(Prop),
    /// A unary operator and its operand.
    Unary(UnaryOp, Formula),
    /// A binary operator and its two operands.
    Binary(BinaryOp, Formula, Formula),
    /// An n-ary operator and its (at least two, canonically ordered) operands.
    Nary(NaryOp, &'a [Formula]),
}

/// Names that are constants in one syntax or the other (Spot's `true`/`false`, LTL2Action's
/// `True`/`False`), so no proposition may have them.
pub const RESERVED_NAMES: [&str; 4] = ["true", "false", "True", "False"];

/// Why [`Store::prop`] refused a proposition.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PropositionError {
    /// The store already holds [`MAX_PROPOSITIONS`] distinct propositions.
    #[error("too many distinct propositions: a store holds at most {MAX_PROPOSITIONS}")]
    TooMany,
    /// The name is empty.
    #[error("a proposition needs a name")]
    Empty,
    /// The name is one of the [`RESERVED_NAMES`].
    #[error("`{0}` is a constant, so it cannot name a proposition")]
    Reserved(String),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum Node {
    True,
    False,
    Atom(Prop),
    Unary(UnaryOp, Formula),
    Binary(BinaryOp, Formula, Formula),
    /// Operands are `operands[start..start + len]`.
    Nary(NaryOp, u32, u32),
}

#[derive(Clone, Debug)]
struct Entry {
    node: Node,
    /// Tree size (number of operator and proposition occurrences), saturating.
    size: u32,
    /// Operator nesting depth (a proposition or constant has depth 0).
    depth: u32,
    /// Propositions the formula mentions.
    props: PropSet,
}

/// The formula store: interns formulas and propositions and hands out [`Formula`] ids.
///
/// ```
/// use siams_ltl::Store;
/// let mut store = Store::new();
/// let a = store.parse("F(a & F b)").unwrap();
/// let b = store.parse("<>(F b && a)").unwrap();
/// assert_eq!(a, b); // same canonical formula, same id
/// ```
#[derive(Clone)]
pub struct Store {
    entries: Vec<Entry>,
    operands: Vec<Formula>,
    index: HashTable<Formula>,
    prop_names: Vec<String>,
    prop_index: HashMap<String, Prop>,
    /// Work stack for building n-ary nodes without allocating (see [`Store::nary_from_stack`]).
    pub(crate) stack: Vec<Formula>,
    scratch: Vec<Formula>,
}

impl Default for Store {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for Store {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Store")
            .field("formulas", &self.entries.len())
            .field("propositions", &self.prop_names)
            .finish()
    }
}

/// A deterministic 64-bit mixing step (splitmix64's finaliser), the same on every platform.
fn mix(h: u64, x: u64) -> u64 {
    let mut z = h ^ x.wrapping_add(0x9e37_79b9_7f4a_7c15).wrapping_add(h << 6);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn node_hash(node: &Node, operands: &[Formula]) -> u64 {
    match *node {
        Node::True => mix(1, 0),
        Node::False => mix(2, 0),
        Node::Atom(p) => mix(3, p.0 as u64),
        Node::Unary(op, a) => mix(mix(4, op as u64), a.0 as u64),
        Node::Binary(op, a, b) => mix(mix(mix(5, op as u64), a.0 as u64), b.0 as u64),
        Node::Nary(op, _, _) => operands
            .iter()
            .fold(mix(6, op as u64), |h, f| mix(h, f.0 as u64)),
    }
}

/// Rank of a node's kind in the structural order.
/// Rank of a node's kind in the structural order: literals, then `∧`/`∨`, then the temporal
/// unary operators, then the binary ones — so a task step such as `(a | b)` comes before the
/// rest of its chain `F …`, as in `F((a | b) & F c)`.
fn kind_rank(node: &Node) -> u32 {
    match *node {
        Node::True => 0,
        Node::False => 1,
        Node::Atom(_) => 2,
        Node::Unary(UnaryOp::Not, _) => 3,
        Node::Nary(op, _, _) => 4 + op as u32,
        Node::Unary(op, _) => 10 + op as u32,
        Node::Binary(op, _, _) => 20 + op as u32,
    }
}

impl Store {
    /// An empty store holding only `true` and `false`.
    pub fn new() -> Self {
        let mut store = Store {
            entries: Vec::new(),
            operands: Vec::new(),
            index: HashTable::new(),
            prop_names: Vec::new(),
            prop_index: HashMap::new(),
            stack: Vec::new(),
            scratch: Vec::new(),
        };
        let t = store.intern(Node::True, &[]);
        let f = store.intern(Node::False, &[]);
        debug_assert_eq!((t, f), (store.tt(), store.ff()));
        store
    }

    /// The constant `true`.
    pub fn tt(&self) -> Formula {
        Formula(0)
    }

    /// The constant `false`.
    pub fn ff(&self) -> Formula {
        Formula(1)
    }

    /// How many distinct formulas the store holds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the store holds only the two constants.
    pub fn is_empty(&self) -> bool {
        self.entries.len() <= 2
    }

    /// Interns the proposition `name` (any non-empty string but the [`RESERVED_NAMES`]),
    /// returning its id.
    pub fn prop(&mut self, name: &str) -> Result<Prop, PropositionError> {
        if let Some(&p) = self.prop_index.get(name) {
            return Ok(p);
        }
        if name.is_empty() {
            return Err(PropositionError::Empty);
        }
        if RESERVED_NAMES.contains(&name) {
            return Err(PropositionError::Reserved(name.to_owned()));
        }
        if self.prop_names.len() >= MAX_PROPOSITIONS {
            return Err(PropositionError::TooMany);
        }
        let p = Prop(self.prop_names.len() as u16);
        self.prop_names.push(name.to_owned());
        self.prop_index.insert(name.to_owned(), p);
        Ok(p)
    }

    /// The id of proposition `name`, if the store has interned it.
    pub fn lookup_prop(&self, name: &str) -> Option<Prop> {
        self.prop_index.get(name).copied()
    }

    /// The name of proposition `p`.
    pub fn prop_name(&self, p: Prop) -> &str {
        &self.prop_names[p.index()]
    }

    /// Every proposition interned so far, in id order.
    pub fn props(&self) -> impl Iterator<Item = Prop> + '_ {
        (0..self.prop_names.len()).map(|i| Prop(i as u16))
    }

    /// The formula that is just proposition `p`.
    pub fn atom(&mut self, p: Prop) -> Formula {
        self.intern(Node::Atom(p), &[])
    }

    /// Interns proposition `name` and returns the formula that is just that proposition.
    pub fn atom_named(&mut self, name: &str) -> Result<Formula, PropositionError> {
        let p = self.prop(name)?;
        Ok(self.atom(p))
    }

    /// One level of formula `f`.
    pub fn view(&self, f: Formula) -> View<'_> {
        match self.entries[f.index()].node {
            Node::True => View::True,
            Node::False => View::False,
            Node::Atom(p) => View::Atom(p),
            Node::Unary(op, a) => View::Unary(op, a),
            Node::Binary(op, a, b) => View::Binary(op, a, b),
            Node::Nary(op, start, len) => {
                View::Nary(op, &self.operands[start as usize..(start + len) as usize])
            }
        }
    }

    /// The number of operator and proposition occurrences in `f` written as a tree
    /// (saturating at `u32::MAX`).
    pub fn size(&self, f: Formula) -> usize {
        self.entries[f.index()].size as usize
    }

    /// How deeply operators nest in `f` (0 for a proposition or constant).
    pub fn depth(&self, f: Formula) -> usize {
        self.entries[f.index()].depth as usize
    }

    /// The propositions `f` mentions.
    pub fn props_of(&self, f: Formula) -> PropSet {
        self.entries[f.index()].props
    }

    /// The names of the propositions `f` mentions, in store order (the order of first
    /// appearance in the input, for a formula parsed into a fresh store).
    pub fn prop_names_of(&self, f: Formula) -> Vec<String> {
        self.props_of(f)
            .iter()
            .map(|p| self.prop_name(p).to_owned())
            .collect()
    }

    fn node(&self, f: Formula) -> Node {
        self.entries[f.index()].node
    }

    fn operand_slice(&self, start: u32, len: u32) -> &[Formula] {
        &self.operands[start as usize..(start + len) as usize]
    }

    /// Looks `node` up (with `operands` for an n-ary node) and interns it when new.
    fn intern(&mut self, node: Node, operands: &[Formula]) -> Formula {
        let hash = node_hash(&node, operands);
        let entries = &self.entries;
        let arena = &self.operands;
        let found = self.index.find(hash, |&id| {
            let other = entries[id.index()].node;
            match (node, other) {
                (Node::Nary(op, _, _), Node::Nary(op2, s, l)) => {
                    op == op2 && &arena[s as usize..(s + l) as usize] == operands
                }
                _ => node == other,
            }
        });
        if let Some(&id) = found {
            return id;
        }
        let stored = match node {
            Node::Nary(op, _, _) => {
                let start = self.operands.len() as u32;
                self.operands.extend_from_slice(operands);
                Node::Nary(op, start, operands.len() as u32)
            }
            other => other,
        };
        let children: &[Formula] = match &stored {
            Node::Unary(_, a) => std::slice::from_ref(a),
            Node::Binary(_, a, b) => &[*a, *b],
            Node::Nary(..) => operands,
            _ => &[],
        };
        let mut size = 1u32;
        let mut depth = 0u32;
        let mut props = PropSet::EMPTY;
        if let Node::Atom(p) = stored {
            props.insert(p);
        }
        for &c in children {
            let e = &self.entries[c.index()];
            size = size.saturating_add(e.size);
            depth = depth.max(e.depth + 1);
            props = props.union(&e.props);
        }
        let id = Formula(self.entries.len() as u32);
        self.entries.push(Entry {
            node: stored,
            size,
            depth,
            props,
        });
        let entries = &self.entries;
        let arena = &self.operands;
        self.index.insert_unique(hash, id, |&other| {
            let e = &entries[other.index()];
            match e.node {
                Node::Nary(_, s, l) => node_hash(&e.node, &arena[s as usize..(s + l) as usize]),
                n => node_hash(&n, &[]),
            }
        });
        id
    }

    /// The store-independent structural order used to sort the operands of `∧`/`∨`: by kind
    /// (propositions, negations, `∧`/`∨`, temporal unary, binary operators), then smaller
    /// formulas first, then by operands, propositions by name.
    pub fn compare(&self, a: Formula, b: Formula) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (ea, eb) = (&self.entries[a.index()], &self.entries[b.index()]);
        kind_rank(&ea.node)
            .cmp(&kind_rank(&eb.node))
            .then_with(|| ea.size.cmp(&eb.size))
            .then_with(|| match (ea.node, eb.node) {
                (Node::Atom(p), Node::Atom(q)) => self.prop_name(p).cmp(self.prop_name(q)),
                (Node::Unary(_, x), Node::Unary(_, y)) => self.compare(x, y),
                (Node::Binary(_, x1, x2), Node::Binary(_, y1, y2)) => {
                    self.compare(x1, y1).then_with(|| self.compare(x2, y2))
                }
                (Node::Nary(_, s1, l1), Node::Nary(_, s2, l2)) => {
                    let (xs, ys) = (self.operand_slice(s1, l1), self.operand_slice(s2, l2));
                    l1.cmp(&l2).then_with(|| {
                        xs.iter()
                            .zip(ys)
                            .map(|(&x, &y)| self.compare(x, y))
                            .find(|o| o.is_ne())
                            .unwrap_or(Ordering::Equal)
                    })
                }
                _ => Ordering::Equal,
            })
    }

    /// `¬a`, folding constants and double negation.
    pub fn not(&mut self, a: Formula) -> Formula {
        match self.node(a) {
            Node::True => self.ff(),
            Node::False => self.tt(),
            Node::Unary(UnaryOp::Not, inner) => inner,
            _ => self.intern(Node::Unary(UnaryOp::Not, a), &[]),
        }
    }

    /// `X a`.
    pub fn next(&mut self, a: Formula) -> Formula {
        self.unary(UnaryOp::Next, a)
    }

    /// `F a`.
    pub fn eventually(&mut self, a: Formula) -> Formula {
        self.unary(UnaryOp::Eventually, a)
    }

    /// `G a`.
    pub fn always(&mut self, a: Formula) -> Formula {
        self.unary(UnaryOp::Always, a)
    }

    /// `op a` in canonical form.
    pub fn unary(&mut self, op: UnaryOp, a: Formula) -> Formula {
        if op == UnaryOp::Not {
            return self.not(a);
        }
        match self.node(a) {
            Node::True | Node::False => a,
            Node::Unary(inner, _) if inner == op && op != UnaryOp::Next => a,
            _ => self.intern(Node::Unary(op, a), &[]),
        }
    }

    /// `a U b`.
    pub fn until(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::Until, a, b)
    }

    /// `a R b`.
    pub fn release(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::Release, a, b)
    }

    /// `a W b`.
    pub fn weak_until(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::WeakUntil, a, b)
    }

    /// `a M b`.
    pub fn strong_release(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::StrongRelease, a, b)
    }

    /// `a -> b`.
    pub fn implies_op(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::Implies, a, b)
    }

    /// `a <-> b`.
    pub fn equiv(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::Equiv, a, b)
    }

    /// `a xor b`.
    pub fn xor(&mut self, a: Formula, b: Formula) -> Formula {
        self.binary(BinaryOp::Xor, a, b)
    }

    /// `a op b` in canonical form.
    pub fn binary(&mut self, op: BinaryOp, a: Formula, b: Formula) -> Formula {
        let (tt, ff) = (self.tt(), self.ff());
        match op {
            BinaryOp::Until => {
                if b == tt || b == ff || a == ff || a == b {
                    return b;
                }
                if a == tt {
                    return self.eventually(b);
                }
            }
            BinaryOp::Release => {
                if b == tt || b == ff || a == tt || a == b {
                    return b;
                }
                if a == ff {
                    return self.always(b);
                }
            }
            BinaryOp::WeakUntil => {
                if b == tt || a == tt {
                    return tt;
                }
                if a == ff || a == b {
                    return b;
                }
                if b == ff {
                    return self.always(a);
                }
            }
            BinaryOp::StrongRelease => {
                if b == ff || a == ff {
                    return ff;
                }
                if a == tt || a == b {
                    return b;
                }
                if b == tt {
                    return self.eventually(a);
                }
            }
            BinaryOp::Implies => {
                if a == ff || b == tt || a == b {
                    return tt;
                }
                if a == tt {
                    return b;
                }
                if b == ff {
                    return self.not(a);
                }
            }
            BinaryOp::Equiv | BinaryOp::Xor => {
                let equiv = op == BinaryOp::Equiv;
                if a == b {
                    return if equiv { tt } else { ff };
                }
                for (c, other) in [(a, b), (b, a)] {
                    if c == tt {
                        return if equiv { other } else { self.not(other) };
                    }
                    if c == ff {
                        return if equiv { self.not(other) } else { other };
                    }
                }
                let (a, b) = if self.compare(a, b).is_le() {
                    (a, b)
                } else {
                    (b, a)
                };
                return self.intern(Node::Binary(op, a, b), &[]);
            }
        }
        self.intern(Node::Binary(op, a, b), &[])
    }

    /// `a ∧ b`.
    pub fn and2(&mut self, a: Formula, b: Formula) -> Formula {
        self.nary(NaryOp::And, &[a, b])
    }

    /// `a ∨ b`.
    pub fn or2(&mut self, a: Formula, b: Formula) -> Formula {
        self.nary(NaryOp::Or, &[a, b])
    }

    /// The conjunction of `operands` (`true` when empty).
    pub fn and(&mut self, operands: &[Formula]) -> Formula {
        self.nary(NaryOp::And, operands)
    }

    /// The disjunction of `operands` (`false` when empty).
    pub fn or(&mut self, operands: &[Formula]) -> Formula {
        self.nary(NaryOp::Or, operands)
    }

    /// `op` over `operands`, in canonical form.
    pub fn nary(&mut self, op: NaryOp, operands: &[Formula]) -> Formula {
        let base = self.stack.len();
        self.stack.extend_from_slice(operands);
        self.nary_from_stack(op, base)
    }

    /// Builds `op` over the formulas pushed on the work stack since `base`, pops them, and
    /// returns the canonical result. Lets recursive builders (the parser, progression) collect
    /// operands without allocating.
    pub(crate) fn nary_from_stack(&mut self, op: NaryOp, base: usize) -> Formula {
        let (unit, zero) = match op {
            NaryOp::And => (self.tt(), self.ff()),
            NaryOp::Or => (self.ff(), self.tt()),
        };
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.clear();
        let mut decided = false;
        for i in base..self.stack.len() {
            let f = self.stack[i];
            if f == zero {
                decided = true;
                break;
            }
            if f == unit {
                continue;
            }
            match self.node(f) {
                Node::Nary(inner, s, l) if inner == op => {
                    scratch.extend_from_slice(self.operand_slice(s, l))
                }
                _ => scratch.push(f),
            }
        }
        self.stack.truncate(base);
        let result = if decided {
            zero
        } else {
            self.canonical_nary(op, &mut scratch, unit, zero)
        };
        self.scratch = scratch;
        result
    }

    fn canonical_nary(
        &mut self,
        op: NaryOp,
        ops: &mut Vec<Formula>,
        unit: Formula,
        zero: Formula,
    ) -> Formula {
        ops.sort_unstable_by(|&a, &b| self.compare(a, b));
        ops.dedup();
        // x ∧ ¬x = false, x ∨ ¬x = true.
        for &f in ops.iter() {
            if let Node::Unary(UnaryOp::Not, inner) = self.node(f)
                && ops.binary_search_by(|&g| self.compare(g, inner)).is_ok()
            {
                return zero;
            }
        }
        if ops.len() <= ABSORPTION_LIMIT {
            self.absorb(op, ops);
        }
        match ops.len() {
            0 => unit,
            1 => ops[0],
            _ => self.intern(Node::Nary(op, 0, 0), ops),
        }
    }

    /// Drops operands made redundant by another one: in a conjunction, an operand implied by
    /// another; in a disjunction, an operand that implies another.
    fn absorb(&self, op: NaryOp, ops: &mut Vec<Formula>) {
        let mut keep = [true; ABSORPTION_LIMIT];
        for i in 0..ops.len() {
            for j in 0..ops.len() {
                if i == j || !keep[j] {
                    continue;
                }
                let redundant = match op {
                    NaryOp::And => self.implies(ops[j], ops[i]),
                    NaryOp::Or => self.implies(ops[i], ops[j]),
                };
                if redundant {
                    keep[i] = false;
                    break;
                }
            }
        }
        let mut k = 0;
        ops.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }

    /// Copies formula `f` of store `from` into this store, structurally, through the canonical
    /// constructors, and returns its id here. Propositions are matched by name (interned here
    /// when new), so the copy prints the same as the original even when the two stores number
    /// their propositions differently. Shared subformulas are copied once; the walk is
    /// iterative, so no formula depth can exhaust the call stack.
    ///
    /// Fails only when this store cannot take another proposition
    /// ([`PropositionError::TooMany`]); this store is then unchanged but for the propositions
    /// and subformulas already copied.
    ///
    /// ```
    /// use siams_ltl::Store;
    /// let mut a = Store::new();
    /// a.prop("x").unwrap(); // shifts the numbering of `a`'s propositions
    /// let f = a.parse("F(y & F(x | z))").unwrap();
    /// let mut b = Store::new();
    /// let g = b.import(&a, f).unwrap();
    /// assert_eq!(b.display(g).to_string(), a.display(f).to_string());
    /// ```
    pub fn import(&mut self, from: &Store, f: Formula) -> Result<Formula, PropositionError> {
        let mut done: HashMap<Formula, Formula> = HashMap::new();
        // (formula, children pushed): post-order with an explicit stack.
        let mut stack: Vec<(Formula, bool)> = vec![(f, false)];
        let mut operands: Vec<Formula> = Vec::new();
        while let Some((g, expanded)) = stack.pop() {
            if done.contains_key(&g) {
                continue;
            }
            let view = from.view(g);
            if !expanded {
                stack.push((g, true));
                match view {
                    View::Unary(_, a) => stack.push((a, false)),
                    View::Binary(_, a, b) => stack.extend([(a, false), (b, false)]),
                    View::Nary(_, ops) => stack.extend(ops.iter().map(|&o| (o, false))),
                    View::True | View::False | View::Atom(_) => {}
                }
                continue;
            }
            let copied = match view {
                View::True => self.tt(),
                View::False => self.ff(),
                View::Atom(p) => {
                    let p = self.prop(from.prop_name(p))?;
                    self.atom(p)
                }
                View::Unary(op, a) => self.unary(op, done[&a]),
                View::Binary(op, a, b) => self.binary(op, done[&a], done[&b]),
                View::Nary(op, ops) => {
                    operands.clear();
                    operands.extend(ops.iter().map(|o| done[o]));
                    self.nary(op, &operands)
                }
            };
            done.insert(g, copied);
        }
        Ok(done[&f])
    }

    /// A sound, incomplete, syntactic check that `a` implies `b` on every trace. Used for
    /// absorption; `false` means "not shown", not "does not imply".
    pub fn implies(&self, a: Formula, b: Formula) -> bool {
        let mut budget = IMPLICATION_BUDGET;
        self.implies_within(a, b, &mut budget)
    }

    fn implies_within(&self, a: Formula, b: Formula, budget: &mut u32) -> bool {
        if a == b || b == self.tt() || a == self.ff() {
            return true;
        }
        if *budget == 0 {
            return false;
        }
        *budget -= 1;
        let d = &mut *budget;
        let (na, nb) = (self.node(a), self.node(b));
        if let Node::Nary(NaryOp::And, s, l) = nb {
            return self
                .operand_slice(s, l)
                .iter()
                .all(|&x| self.implies_within(a, x, d));
        }
        if let Node::Nary(NaryOp::Or, s, l) = na {
            return self
                .operand_slice(s, l)
                .iter()
                .all(|&x| self.implies_within(x, b, d));
        }
        if let Node::Nary(NaryOp::And, s, l) = na
            && self
                .operand_slice(s, l)
                .iter()
                .any(|&x| self.implies_within(x, b, d))
        {
            return true;
        }
        if let Node::Nary(NaryOp::Or, s, l) = nb
            && self
                .operand_slice(s, l)
                .iter()
                .any(|&x| self.implies_within(a, x, d))
        {
            return true;
        }
        // G a1 → a1.
        if let Node::Unary(UnaryOp::Always, a1) = na
            && self.implies_within(a1, b, d)
        {
            return true;
        }
        match (na, nb) {
            (_, Node::Unary(UnaryOp::Eventually, b1)) => {
                self.implies_within(a, b1, d)
                    || match na {
                        // F a1 → F b, X a1 → F b when a1 → F b (F F b = F b, X F b → F b).
                        Node::Unary(UnaryOp::Eventually | UnaryOp::Next, a1) => {
                            self.implies_within(a1, b, d)
                        }
                        // x U y → F y.
                        Node::Binary(BinaryOp::Until | BinaryOp::StrongRelease, _, y) => {
                            self.implies_within(y, b, d)
                        }
                        _ => false,
                    }
            }
            (Node::Unary(UnaryOp::Always, a1), Node::Unary(UnaryOp::Always, b1))
            | (Node::Unary(UnaryOp::Next, a1), Node::Unary(UnaryOp::Next, b1)) => {
                self.implies_within(a1, b1, d)
            }
            (Node::Binary(opa, x1, y1), Node::Binary(opb, x2, y2))
                if opa == opb && matches!(opa, BinaryOp::Until | BinaryOp::WeakUntil) =>
            {
                (self.implies_within(x1, x2, d) && self.implies_within(y1, y2, d))
                    || self.implies_within(a, y2, d)
            }
            // y → x U y, y → x W y.
            (_, Node::Binary(BinaryOp::Until | BinaryOp::WeakUntil, _, y)) => {
                self.implies_within(a, y, d)
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atoms(store: &mut Store) -> (Formula, Formula, Formula) {
        (
            store.atom_named("a").unwrap(),
            store.atom_named("b").unwrap(),
            store.atom_named("c").unwrap(),
        )
    }

    #[test]
    fn interning_gives_equal_ids_for_equal_formulas() {
        let mut s = Store::new();
        let (a, b, _) = atoms(&mut s);
        let x = s.until(a, b);
        let y = s.until(a, b);
        assert_eq!(x, y);
        assert_ne!(x, s.until(b, a));
    }

    #[test]
    fn conjunction_is_flattened_sorted_deduplicated_and_folded() {
        let mut s = Store::new();
        let (a, b, c) = atoms(&mut s);
        let ab = s.and2(b, a);
        let abc = s.and(&[c, ab, a, s.tt()]);
        assert_eq!(s.view(abc), View::Nary(NaryOp::And, &[a, b, c]));
        assert_eq!(s.and(&[a, s.ff()]), s.ff());
        assert_eq!(s.and(&[]), s.tt());
        assert_eq!(s.or(&[]), s.ff());
        assert_eq!(s.and(&[a, a]), a);
    }

    #[test]
    fn complementary_operands_decide_the_connective() {
        let mut s = Store::new();
        let (a, b, _) = atoms(&mut s);
        let na = s.not(a);
        assert_eq!(s.and(&[a, b, na]), s.ff());
        assert_eq!(s.or(&[na, b, a]), s.tt());
    }

    #[test]
    fn eventually_absorption() {
        let mut s = Store::new();
        let (a, b, _) = atoms(&mut s);
        let fb = s.eventually(b);
        let a_fb = s.and2(a, fb);
        let f_a_fb = s.eventually(a_fb);
        assert_eq!(s.or2(fb, f_a_fb), fb);
        assert_eq!(s.and2(fb, f_a_fb), f_a_fb);
    }

    #[test]
    fn order_does_not_depend_on_interning_order() {
        let mut s1 = Store::new();
        let mut s2 = Store::new();
        let b2 = s2.atom_named("b").unwrap();
        let a2 = s2.atom_named("a").unwrap();
        let (a1, b1, _) = atoms(&mut s1);
        let x1 = s1.or2(b1, a1);
        let x2 = s2.or2(b2, a2);
        let names = |s: &Store, f: Formula| match s.view(f) {
            View::Nary(_, ops) => ops
                .iter()
                .map(|&o| match s.view(o) {
                    View::Atom(p) => s.prop_name(p).to_owned(),
                    _ => unreachable!(),
                })
                .collect::<Vec<_>>(),
            _ => unreachable!(),
        };
        assert_eq!(names(&s1, x1), names(&s2, x2));
    }

    #[test]
    fn temporal_constant_folding() {
        let mut s = Store::new();
        let (a, b, _) = atoms(&mut s);
        let (t, f) = (s.tt(), s.ff());
        assert_eq!(s.next(t), t);
        assert_eq!(s.eventually(f), f);
        let fa = s.eventually(a);
        assert_eq!(s.eventually(fa), fa);
        assert_eq!(s.until(t, b), s.eventually(b));
        assert_eq!(s.until(a, f), f);
        assert_eq!(s.release(f, b), s.always(b));
        assert_eq!(s.weak_until(a, f), s.always(a));
        assert_eq!(s.strong_release(a, t), s.eventually(a));
        let na = s.not(a);
        assert_eq!(s.not(na), a);
        assert_eq!(s.implies_op(a, f), na);
        assert_eq!(s.equiv(a, b), s.equiv(b, a));
        assert_eq!(s.xor(a, a), f);
    }

    #[test]
    fn import_copies_between_differently_numbered_stores() {
        let mut from = Store::new();
        from.prop("zz").unwrap();
        from.prop("b").unwrap();
        let texts = [
            "F(a & F(b & F c))",
            "!b U (c & (!a U d))",
            "G(a -> X b) & (c R d) & (a <-> c) & (b xor d)",
            "(a W b) | (c M d) | F(a | b)",
            "true",
            "false",
        ];
        let mut to = Store::new();
        to.prop("d").unwrap();
        for text in texts {
            let f = from.parse(text).unwrap();
            let g = to.import(&from, f).unwrap();
            assert_eq!(
                to.display(g).to_string(),
                from.display(f).to_string(),
                "{text}"
            );
            // Importing again, or parsing the text here, gives the same id.
            assert_eq!(to.import(&from, f).unwrap(), g);
            assert_eq!(to.parse(text).unwrap(), g, "{text}");
            assert_eq!(to.size(g), from.size(f));
        }
        // A deep formula imports without recursion.
        let mut deep = from.atom_named("a").unwrap();
        for i in 0..120 {
            deep = if i % 2 == 0 {
                from.eventually(deep)
            } else {
                from.next(deep)
            };
        }
        let g = to.import(&from, deep).unwrap();
        assert_eq!(to.depth(g), from.depth(deep));
    }

    #[test]
    fn proposition_limit_is_an_error() {
        let mut s = Store::new();
        for i in 0..MAX_PROPOSITIONS {
            s.prop(&format!("p{i}")).unwrap();
        }
        assert_eq!(s.prop("one_too_many"), Err(PropositionError::TooMany));
        assert!(s.prop("p0").is_ok());
        assert_eq!(s.prop(""), Err(PropositionError::Empty));
        assert_eq!(
            s.prop("True"),
            Err(PropositionError::Reserved("True".into()))
        );
    }

    #[test]
    fn propset_operations() {
        let mut set = PropSet::EMPTY;
        set.insert(Prop(3));
        set.insert(Prop(200));
        assert!(set.contains(Prop(200)) && !set.contains(Prop(4)));
        assert_eq!(set.len(), 2);
        assert_eq!(set.iter().collect::<Vec<_>>(), vec![Prop(3), Prop(200)]);
        set.remove(Prop(3));
        assert_eq!(set.len(), 1);
    }
}
