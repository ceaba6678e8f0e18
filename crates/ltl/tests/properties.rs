//! Property tests of the LTL engine over random formulas and traces: progression agrees with the
//! independent trace semantics, printing round-trips, NNF preserves meaning, canonical form is
//! idempotent and store-independent.

use proptest::prelude::*;
use siams_ltl::semantics::{Verdict, lasso_holds, prefix_verdict};
use siams_ltl::{
    BinaryOp, Formula, MAX_NESTING, NaryOp, ProgressionCache, PropSet, Store, UnaryOp, View,
};

const PROPS: [&str; 3] = ["a", "b", "c"];

#[derive(Clone, Debug)]
enum Ast {
    True,
    False,
    Atom(usize),
    Unary(UnaryOp, Box<Ast>),
    Binary(BinaryOp, Box<Ast>, Box<Ast>),
    Nary(NaryOp, Vec<Ast>),
}

fn ast() -> impl Strategy<Value = Ast> {
    let leaf = prop_oneof![
        1 => Just(Ast::True),
        1 => Just(Ast::False),
        8 => (0..PROPS.len()).prop_map(Ast::Atom),
    ];
    leaf.prop_recursive(5, 32, 3, |inner| {
        let unary = prop_oneof![
            Just(UnaryOp::Not),
            Just(UnaryOp::Next),
            Just(UnaryOp::Eventually),
            Just(UnaryOp::Always),
        ];
        let binary = prop_oneof![
            Just(BinaryOp::Until),
            Just(BinaryOp::Release),
            Just(BinaryOp::WeakUntil),
            Just(BinaryOp::StrongRelease),
            Just(BinaryOp::Implies),
            Just(BinaryOp::Equiv),
            Just(BinaryOp::Xor),
        ];
        let nary = prop_oneof![Just(NaryOp::And), Just(NaryOp::Or)];
        prop_oneof![
            (unary, inner.clone()).prop_map(|(op, a)| Ast::Unary(op, Box::new(a))),
            (binary, inner.clone(), inner.clone()).prop_map(|(op, a, b)| Ast::Binary(
                op,
                Box::new(a),
                Box::new(b)
            )),
            (nary, prop::collection::vec(inner, 2..4)).prop_map(|(op, v)| Ast::Nary(op, v)),
        ]
    })
}

fn build(store: &mut Store, ast: &Ast) -> Formula {
    match ast {
        Ast::True => store.tt(),
        Ast::False => store.ff(),
        Ast::Atom(i) => store.atom_named(PROPS[*i]).unwrap(),
        Ast::Unary(op, a) => {
            let a = build(store, a);
            store.unary(*op, a)
        }
        Ast::Binary(op, a, b) => {
            let (a, b) = (build(store, a), build(store, b));
            store.binary(*op, a, b)
        }
        Ast::Nary(op, v) => {
            let ops: Vec<_> = v.iter().map(|x| build(store, x)).collect();
            store.nary(*op, &ops)
        }
    }
}

/// A trace step as a bit mask over `PROPS`.
fn steps(max: usize) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(0u8..(1 << PROPS.len()), 0..max)
}

fn to_sets(store: &mut Store, masks: &[u8]) -> Vec<PropSet> {
    let props: Vec<_> = PROPS.iter().map(|p| store.prop(p).unwrap()).collect();
    masks
        .iter()
        .map(|m| {
            (0..PROPS.len())
                .filter(|i| m & (1 << i) != 0)
                .map(|i| props[i])
                .collect()
        })
        .collect()
}

fn progress_all(store: &mut Store, f: Formula, trace: &[PropSet]) -> Formula {
    trace.iter().fold(f, |g, s| store.progress(g, s))
}

/// Rebuilds `f` from its parts through the canonical constructors.
fn rebuild(store: &mut Store, f: Formula) -> Formula {
    match store.view(f) {
        View::True | View::False | View::Atom(_) => f,
        View::Unary(op, a) => {
            let a = rebuild(store, a);
            store.unary(op, a)
        }
        View::Binary(op, a, b) => {
            let (a, b) = (rebuild(store, a), rebuild(store, b));
            store.binary(op, a, b)
        }
        View::Nary(op, ops) => {
            let ops = ops.to_vec();
            let ops: Vec<_> = ops.into_iter().map(|o| rebuild(store, o)).collect();
            store.nary(op, &ops)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// The progression theorem: u·w ⊨ φ iff w ⊨ prog(u, φ), checked exactly on lassos w.
    #[test]
    fn progression_agrees_with_lasso_semantics(
        ast in ast(), u in steps(5), prefix in steps(3), cycle in prop::collection::vec(0u8..8, 1..4)
    ) {
        let mut store = Store::new();
        let f = build(&mut store, &ast);
        let (u, prefix, cycle) = (to_sets(&mut store, &u), to_sets(&mut store, &prefix), to_sets(&mut store, &cycle));
        let g = progress_all(&mut store, f, &u);
        let whole: Vec<PropSet> = u.iter().chain(&prefix).copied().collect();
        prop_assert_eq!(
            lasso_holds(&store, f, &whole, &cycle),
            lasso_holds(&store, g, &prefix, &cycle),
            "{} after {:?} is {}", store.display(f), u, store.display(g)
        );
    }

    /// Progression decides at least whatever the three-valued prefix semantics decides, and never
    /// contradicts it.
    #[test]
    fn progression_agrees_with_prefix_verdicts(ast in ast(), u in steps(6)) {
        let mut store = Store::new();
        let f = build(&mut store, &ast);
        let u = to_sets(&mut store, &u);
        let g = progress_all(&mut store, f, &u);
        let verdict = prefix_verdict(&store, f, &u);
        let shown = format!("{} after {:?} is {}", store.display(f), u, store.display(g));
        match verdict {
            Verdict::Good => prop_assert_eq!(g, store.tt(), "{}", shown),
            Verdict::Bad => prop_assert_eq!(g, store.ff(), "{}", shown),
            Verdict::Undecided => {}
        }
        if g == store.tt() { prop_assert_ne!(verdict, Verdict::Bad, "{}", shown); }
        if g == store.ff() { prop_assert_ne!(verdict, Verdict::Good, "{}", shown); }
    }

    /// Printing in either syntax re-parses to the same id.
    #[test]
    fn printing_round_trips(ast in ast()) {
        let mut store = Store::new();
        let f = build(&mut store, &ast);
        let text = store.display(f).to_string();
        prop_assert_eq!(store.parse(&text), Ok(f), "{}", text);
        let prefix = store.to_prefix(f);
        prop_assert_eq!(store.parse_prefix(&prefix), Ok(f), "{}", prefix);
    }

    /// NNF preserves meaning on every lasso and is idempotent.
    #[test]
    fn nnf_preserves_meaning(ast in ast(), prefix in steps(3), cycle in prop::collection::vec(0u8..8, 1..4)) {
        let mut store = Store::new();
        let f = build(&mut store, &ast);
        let n = store.nnf(f);
        let (prefix, cycle) = (to_sets(&mut store, &prefix), to_sets(&mut store, &cycle));
        prop_assert_eq!(lasso_holds(&store, f, &prefix, &cycle), lasso_holds(&store, n, &prefix, &cycle),
            "{} vs {}", store.display(f), store.display(n));
        prop_assert_eq!(store.nnf(n), n);
    }

    /// Canonical form is idempotent and does not depend on the store's history.
    #[test]
    fn canonical_form_is_idempotent_and_store_independent(ast in ast()) {
        let mut store = Store::new();
        let f = build(&mut store, &ast);
        prop_assert_eq!(rebuild(&mut store, f), f);
        let mut other = Store::new();
        for p in PROPS.iter().rev() {
            other.prop(p).unwrap();
        }
        other.parse("G(c U b) | X a").unwrap();
        let g = build(&mut other, &ast);
        prop_assert_eq!(store.display(f).to_string(), other.display(g).to_string());
    }

    /// The memoised path gives the same formulas as direct progression.
    #[test]
    fn memoised_progression_agrees(ast in ast(), u in steps(8)) {
        let mut store = Store::new();
        let mut cache = ProgressionCache::new();
        let f = build(&mut store, &ast);
        let u = to_sets(&mut store, &u);
        let (mut direct, mut memo) = (f, f);
        for s in &u {
            direct = store.progress(direct, s);
            memo = cache.progress(&mut store, memo, s);
            prop_assert_eq!(direct, memo);
        }
    }
}

proptest! {
    // Each case is a formula of up to ~38,000 nodes: a few dozen cover the shapes.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// At the limits: a spine of operators as deep as the parser allows, with wide
    /// conjunctions and disjunctions over up to 256 propositions along it, prints and
    /// re-parses to the same id in both syntaxes.
    #[test]
    fn printing_round_trips_at_the_depth_and_width_limits(
        spine in prop::collection::vec((0u8..12, 2usize..300, 0usize..256), 100..=MAX_NESTING)
    ) {
        let mut store = Store::new();
        let atom = |store: &mut Store, i: usize| store.atom_named(&format!("p{i}")).unwrap();
        let mut f = atom(&mut store, 0);
        for (kind, width, name) in spine {
            let other = atom(&mut store, name);
            let g = match kind {
                0 => store.unary(UnaryOp::Not, f),
                1 => store.unary(UnaryOp::Next, f),
                2 => store.unary(UnaryOp::Eventually, f),
                3 => store.unary(UnaryOp::Always, f),
                4 => store.binary(BinaryOp::Until, f, other),
                5 => store.binary(BinaryOp::Release, other, f),
                6 => store.binary(BinaryOp::Xor, f, other),
                7 => store.binary(BinaryOp::Implies, other, f),
                8 => store.binary(BinaryOp::WeakUntil, f, other),
                _ => {
                    let op = if kind == 9 { NaryOp::And } else { NaryOp::Or };
                    let mut operands = vec![f];
                    operands.extend((0..width).map(|k| {
                        let a = atom(&mut store, (name + k) % 256);
                        if k % 3 == 0 { store.unary(UnaryOp::Next, a) } else { a }
                    }));
                    store.nary(op, &operands)
                }
            };
            if store.depth(g) > MAX_NESTING {
                break;
            }
            f = g;
        }
        let text = store.display(f).to_string();
        prop_assert_eq!(store.parse(&text), Ok(f));
        let prefix = store.to_prefix(f);
        prop_assert_eq!(store.parse_prefix(&prefix), Ok(f));
        prop_assert_eq!(store.parse_any(&prefix), Ok(f));
    }
}
