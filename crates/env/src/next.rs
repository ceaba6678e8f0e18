//! The *next symbol* of a formula: the one proposition whose spec enters the spec encoder.
//!
//! The paper feeds "the next symbol's specification" to the FiLM encoder but only uses chains
//! `F(p1 ∧ F(p2 ∧ …))`, whose next symbol is plainly `p1`. For a general formula siams defines
//! it by progression, so it is exact for chains and meaningful for everything else:
//!
//! > The next symbol of φ is the proposition p, among the scenario's, such that a step where
//! > p alone holds progresses φ to a formula that is neither φ itself nor `false`. When several
//! > qualify, the one whose progression is `true` wins, then the one whose progression is
//! > smallest (fewest nodes), then the one listed first in the scenario. When none qualifies
//! > (φ is `true` or `false`, or it needs several propositions at once, as `F(a ∧ b)`), there is
//! > no next symbol.
//!
//! Examples: `F(a ∧ F b)` → `a`; `F a ∧ F b` → `a` (tie broken by order); `¬a U b` → `b`
//! (a alone gives `false`); `F b ∨ F(a ∧ F c)` → `b` (its progression is `true`);
//! `G ¬a` → none.

use siams_ltl::{Formula, ProgressionCache, Prop, PropSet, Status, Store};

/// The index (into `props`) of the next symbol of `formula`, as the module docs define it.
pub fn next_symbol(
    store: &mut Store,
    cache: &mut ProgressionCache,
    formula: Formula,
    props: &[Prop],
) -> Option<usize> {
    if store.status(formula) != Status::Pending {
        return None;
    }
    let mut best: Option<(usize, (u8, usize))> = None;
    for (index, &prop) in props.iter().enumerate() {
        let mut sigma = PropSet::EMPTY;
        sigma.insert(prop);
        let progressed = cache.progress(store, formula, &sigma);
        let rank = match store.status(progressed) {
            Status::False => continue,
            Status::True => (0, 0),
            Status::Pending if progressed == formula => continue,
            Status::Pending => (1, store.size(progressed)),
        };
        if best.is_none_or(|(_, r)| rank < r) {
            best = Some((index, rank));
        }
    }
    best.map(|(index, _)| index)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn next_of(text: &str) -> Option<&'static str> {
        let names = ["a", "b", "c"];
        let mut store = Store::new();
        let props: Vec<Prop> = names.iter().map(|n| store.prop(n).unwrap()).collect();
        let formula = store.parse(text).unwrap();
        let mut cache = ProgressionCache::new();
        next_symbol(&mut store, &mut cache, formula, &props).map(|i| names[i])
    }

    #[test]
    fn a_chain_starts_with_its_first_step() {
        assert_eq!(next_of("F(a & F(b & F c))"), Some("a"));
        assert_eq!(next_of("F(c & F a)"), Some("c"));
        assert_eq!(next_of("F b"), Some("b"));
    }

    #[test]
    fn ties_go_to_the_scenario_order_and_true_wins() {
        assert_eq!(next_of("F a & F b"), Some("a"));
        assert_eq!(next_of("F c & F b"), Some("b"));
        assert_eq!(next_of("F(a & F c) | F b"), Some("b"));
    }

    #[test]
    fn symbols_that_falsify_or_do_nothing_are_skipped() {
        assert_eq!(next_of("!a U b"), Some("b"));
        assert_eq!(next_of("G !a"), None);
        assert_eq!(next_of("F(a & b)"), None);
        assert_eq!(next_of("true"), None);
        assert_eq!(next_of("false"), None);
    }
}
