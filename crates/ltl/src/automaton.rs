//! The progression automaton: the closure of progression from a formula over every assignment
//! of its propositions.
//!
//! States are formulas (the start formula and everything progression reaches from it), edges
//! are labelled with the assignments that lead from one to the other. `true` is the accepting
//! sink, `false` the rejecting one. For a co-safe formula this is a DFA of its good prefixes —
//! the automaton behind the taskable MDP's `cl(Φ)`.

use std::fmt::Write as _;

use hashbrown::HashMap;
use petgraph::graph::{DiGraph, NodeIndex};
use serde::Serialize;

use crate::formula::{Formula, Prop, PropSet, Store};
use crate::print::is_plain_identifier;
use crate::progress::{ProgressionCache, Status};

/// The most propositions an automaton is built for, whatever the limits say: assignments are
/// enumerated as bit masks, and one state alone tries `2^n` of them.
pub const MAX_PROPS: usize = 20;

/// The most (state, assignment) pairs any limit may allow.
pub const MAX_TRANSITIONS: usize = 1 << 24;

/// Size limits for [`ProgressionAutomaton::build`], all checked before the work they bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AutomatonLimits {
    /// The most states to build before giving up.
    pub max_states: usize,
    /// The most propositions (each state has 2^n assignments to try), at most [`MAX_PROPS`].
    pub max_props: usize,
    /// The most (state, assignment) pairs to try, at most [`MAX_TRANSITIONS`]: the work, and
    /// the size of the edges' assignment lists.
    pub max_transitions: usize,
}

impl Default for AutomatonLimits {
    fn default() -> Self {
        AutomatonLimits {
            max_states: 1000,
            max_props: 12,
            max_transitions: 1 << 18,
        }
    }
}

impl AutomatonLimits {
    /// Checks that the limits themselves are within the hard caps.
    pub fn validate(&self) -> Result<(), AutomatonError> {
        if self.max_props > MAX_PROPS {
            return Err(AutomatonError::LimitTooLarge {
                limit: "max_props",
                value: self.max_props,
                max: MAX_PROPS,
            });
        }
        if self.max_transitions > MAX_TRANSITIONS {
            return Err(AutomatonError::LimitTooLarge {
                limit: "max_transitions",
                value: self.max_transitions,
                max: MAX_TRANSITIONS,
            });
        }
        Ok(())
    }
}

/// Why an automaton was not built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AutomatonError {
    /// Progression reaches more states than the limit.
    #[error("the progression automaton has more than {limit} states")]
    TooManyStates {
        /// The limit.
        limit: usize,
    },
    /// The formula has more propositions than the limit.
    #[error("the formula has {count} propositions; the automaton is built for at most {limit}")]
    TooManyPropositions {
        /// Propositions in the formula.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// Building the automaton would try more (state, assignment) pairs than the limit.
    #[error(
        "the progression automaton needs more than {limit} (state, assignment) pairs \
         ({per_state} assignments a state)"
    )]
    TooManyTransitions {
        /// The limit.
        limit: usize,
        /// Assignments tried from each state: `2^n`.
        per_state: usize,
    },
    /// A limit is above its hard cap.
    #[error("{limit} is {value}; it may be at most {max}")]
    LimitTooLarge {
        /// The limit's name.
        limit: &'static str,
        /// The value asked for.
        value: usize,
        /// The hard cap.
        max: usize,
    },
}

/// The progression automaton of one formula.
///
/// ```
/// use siams_ltl::automaton::{AutomatonLimits, ProgressionAutomaton};
/// let mut store = siams_ltl::Store::new();
/// let f = store.parse("F(a & F b)").unwrap();
/// let dfa = ProgressionAutomaton::build(&mut store, f, &AutomatonLimits::default()).unwrap();
/// assert_eq!(dfa.graph.node_count(), 3); // F(a & F b), F b, true
/// ```
#[derive(Clone, Debug)]
pub struct ProgressionAutomaton {
    /// States (formulas) and edges (the assignments taking one state to the next).
    pub graph: DiGraph<Formula, Vec<PropSet>>,
    /// The start state.
    pub initial: NodeIndex,
    /// The formula's propositions, sorted by name: the alphabet.
    pub props: Vec<Prop>,
}

/// A serialisable summary of an automaton (for JSON output).
#[derive(Clone, Debug, Serialize)]
pub struct AutomatonDescription {
    /// The start state's id.
    pub initial: usize,
    /// The alphabet.
    pub propositions: Vec<String>,
    /// Every state.
    pub states: Vec<StateDescription>,
    /// Every edge.
    pub edges: Vec<EdgeDescription>,
}

/// One state of an [`AutomatonDescription`].
#[derive(Clone, Debug, Serialize)]
pub struct StateDescription {
    /// The state's id (its index in `states`).
    pub id: usize,
    /// The state's formula in Spot syntax.
    pub formula: String,
    /// `true` (accepting sink), `false` (rejecting sink) or `pending`.
    pub status: Status,
}

/// One edge of an [`AutomatonDescription`].
#[derive(Clone, Debug, Serialize)]
pub struct EdgeDescription {
    /// Source state id.
    pub from: usize,
    /// Target state id.
    pub to: usize,
    /// The assignments taking the edge as a Boolean formula over the alphabet.
    pub guard: String,
    /// The assignments taking the edge, each as the list of its true propositions.
    pub assignments: Vec<Vec<String>>,
}

impl ProgressionAutomaton {
    /// Explores progression from `f` breadth-first over all `2^n` assignments of its `n`
    /// propositions.
    pub fn build(
        store: &mut Store,
        f: Formula,
        limits: &AutomatonLimits,
    ) -> Result<Self, AutomatonError> {
        let mut props: Vec<Prop> = store.props_of(f).iter().collect();
        props.sort_by(|&a, &b| store.prop_name(a).cmp(store.prop_name(b)));
        limits.validate()?;
        if props.len() > limits.max_props {
            return Err(AutomatonError::TooManyPropositions {
                count: props.len(),
                limit: limits.max_props,
            });
        }
        let per_state = 1usize << props.len();
        let too_many_transitions = AutomatonError::TooManyTransitions {
            limit: limits.max_transitions,
            per_state,
        };
        if per_state > limits.max_transitions {
            return Err(too_many_transitions);
        }
        let assignments: Vec<PropSet> = (0..per_state as u32)
            .map(|mask| assignment(&props, mask))
            .collect();
        let mut graph = DiGraph::new();
        let mut index: HashMap<Formula, NodeIndex> = HashMap::new();
        let initial = graph.add_node(f);
        index.insert(f, initial);
        let mut cache = ProgressionCache::new();
        let mut frontier = vec![initial];
        let mut next_frontier = Vec::new();
        let mut tried = 0usize;
        // One state's targets in order of first appearance, each with its assignments, and
        // where each target is in that list.
        let mut targets: Vec<(Formula, Vec<PropSet>)> = Vec::new();
        let mut target_slot: HashMap<Formula, usize> = HashMap::new();
        while !frontier.is_empty() {
            for &state in &frontier {
                tried += per_state;
                if tried > limits.max_transitions {
                    return Err(too_many_transitions);
                }
                let formula = graph[state];
                targets.clear();
                target_slot.clear();
                for sigma in &assignments {
                    let target = cache.progress(store, formula, sigma);
                    let slot = *target_slot.entry(target).or_insert_with(|| {
                        targets.push((target, Vec::new()));
                        targets.len() - 1
                    });
                    targets[slot].1.push(*sigma);
                }
                for (target, list) in targets.drain(..) {
                    let node = match index.get(&target) {
                        Some(&n) => n,
                        None => {
                            if graph.node_count() >= limits.max_states {
                                return Err(AutomatonError::TooManyStates {
                                    limit: limits.max_states,
                                });
                            }
                            let n = graph.add_node(target);
                            index.insert(target, n);
                            next_frontier.push(n);
                            n
                        }
                    };
                    graph.add_edge(state, node, list);
                }
            }
            std::mem::swap(&mut frontier, &mut next_frontier);
            next_frontier.clear();
        }
        Ok(ProgressionAutomaton {
            graph,
            initial,
            props,
        })
    }

    /// The guard of an edge as a compact Boolean formula over the alphabet (a greedy cover by
    /// cubes for up to 6 propositions, the list of minterms beyond).
    pub fn guard(&self, store: &Store, assignments: &[PropSet]) -> String {
        let n = self.props.len();
        let masks: Vec<u32> = assignments.iter().map(|s| self.mask_of(s)).collect();
        if masks.len() == 1usize << n {
            return "true".to_owned();
        }
        let cubes = if n <= 6 {
            cube_cover(n, &masks)
        } else {
            masks.iter().map(|&m| (((1u32 << n) - 1), m)).collect()
        };
        let literal = |i: usize, positive: bool| {
            let name = store.prop_name(self.props[i]);
            let name = if is_plain_identifier(name) {
                name.to_owned()
            } else {
                format!("\"{}\"", name.replace('\\', "\\\\").replace('"', "\\\""))
            };
            if positive { name } else { format!("!{name}") }
        };
        let terms: Vec<String> = cubes
            .iter()
            .map(|&(care, value)| {
                let lits: Vec<String> = (0..n)
                    .filter(|i| care & (1 << i) != 0)
                    .map(|i| literal(i, value & (1 << i) != 0))
                    .collect();
                if lits.is_empty() {
                    "true".to_owned()
                } else if cubes.len() > 1 && lits.len() > 1 {
                    format!("({})", lits.join(" & "))
                } else {
                    lits.join(" & ")
                }
            })
            .collect();
        terms.join(" | ")
    }

    fn mask_of(&self, sigma: &PropSet) -> u32 {
        self.props
            .iter()
            .enumerate()
            .filter(|(_, p)| sigma.contains(**p))
            .fold(0, |m, (i, _)| m | (1 << i))
    }

    /// A serialisable summary: states with their formulas and status, edges with guards.
    pub fn describe(&self, store: &Store) -> AutomatonDescription {
        let states = self
            .graph
            .node_indices()
            .map(|n| StateDescription {
                id: n.index(),
                formula: store.display(self.graph[n]).to_string(),
                status: store.status(self.graph[n]),
            })
            .collect();
        let edges = self
            .graph
            .raw_edges()
            .iter()
            .map(|e| EdgeDescription {
                from: e.source().index(),
                to: e.target().index(),
                guard: self.guard(store, &e.weight),
                assignments: e
                    .weight
                    .iter()
                    .map(|s| {
                        self.props
                            .iter()
                            .filter(|p| s.contains(**p))
                            .map(|&p| store.prop_name(p).to_owned())
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        AutomatonDescription {
            initial: self.initial.index(),
            propositions: self
                .props
                .iter()
                .map(|&p| store.prop_name(p).to_owned())
                .collect(),
            states,
            edges,
        }
    }

    /// The automaton in Graphviz dot: the accepting sink drawn as a double circle, the
    /// rejecting one in grey, the start state marked by an arrow.
    pub fn to_dot(&self, store: &Store) -> String {
        let escape = |s: &str| s.replace('\\', "\\\\").replace('"', "\\\"");
        let mut out =
            String::from("digraph progression {\n  rankdir=LR;\n  node [shape=circle];\n");
        out.push_str("  start [shape=point];\n");
        for n in self.graph.node_indices() {
            let f = self.graph[n];
            let style = match store.status(f) {
                Status::True => ", shape=doublecircle, color=darkgreen",
                Status::False => ", color=gray, fontcolor=gray",
                Status::Pending => "",
            };
            let _ = writeln!(
                out,
                "  s{} [label=\"{}\"{style}];",
                n.index(),
                escape(&store.display(f).to_string())
            );
        }
        let _ = writeln!(out, "  start -> s{};", self.initial.index());
        for e in self.graph.raw_edges() {
            let _ = writeln!(
                out,
                "  s{} -> s{} [label=\"{}\"];",
                e.source().index(),
                e.target().index(),
                escape(&self.guard(store, &e.weight))
            );
        }
        out.push_str("}\n");
        out
    }
}

fn assignment(props: &[Prop], mask: u32) -> PropSet {
    props
        .iter()
        .enumerate()
        .filter(|(i, _)| mask & (1 << i) != 0)
        .map(|(_, &p)| p)
        .collect()
}

/// A greedy cover of the minterms `masks` over `n` variables by cubes `(care, value)`:
/// every cube contained in the set, largest first, taken while it covers something new.
fn cube_cover(n: usize, masks: &[u32]) -> Vec<(u32, u32)> {
    let full = 1usize << n;
    let mut member = vec![false; full];
    for &m in masks {
        member[m as usize] = true;
    }
    // Every cube: each variable is 0, 1 or free (base-3 digits).
    let mut cubes: Vec<(u32, u32)> = Vec::new();
    for code in 0..3usize.pow(n as u32) {
        let (mut care, mut value, mut c) = (0u32, 0u32, code);
        for i in 0..n {
            match c % 3 {
                0 => care |= 1 << i,
                1 => {
                    care |= 1 << i;
                    value |= 1 << i;
                }
                _ => {}
            }
            c /= 3;
        }
        let contained = (0..full as u32)
            .filter(|m| m & care == value)
            .all(|m| member[m as usize]);
        if contained {
            cubes.push((care, value));
        }
    }
    cubes.sort_by_key(|&(care, value)| (care.count_ones(), care, value));
    let mut covered = vec![false; full];
    let mut chosen = Vec::new();
    for (care, value) in cubes {
        let new = (0..full as u32).any(|m| m & care == value && !covered[m as usize]);
        if new {
            for m in 0..full as u32 {
                if m & care == value {
                    covered[m as usize] = true;
                }
            }
            chosen.push((care, value));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    fn build(text: &str) -> (Store, ProgressionAutomaton) {
        let mut s = Store::new();
        let f = s.parse(text).unwrap();
        let a = ProgressionAutomaton::build(&mut s, f, &AutomatonLimits::default()).unwrap();
        (s, a)
    }

    #[test]
    fn eventually_chain_has_one_state_per_remaining_symbol() {
        let (s, a) = build("F(a & F(b & F c))");
        let d = a.describe(&s);
        let formulas: Vec<_> = d.states.iter().map(|st| st.formula.as_str()).collect();
        assert_eq!(formulas.len(), 4);
        assert!(formulas.contains(&"F(b & F c)"));
        assert!(formulas.contains(&"F c"));
        assert!(formulas.contains(&"true"));
        let from_initial: Vec<_> = d.edges.iter().filter(|e| e.from == d.initial).collect();
        let mut guards: Vec<_> = from_initial.iter().map(|e| e.guard.as_str()).collect();
        guards.sort();
        assert_eq!(guards, ["!a", "a & !b", "a & b & !c", "a & b & c"]);
        let total: usize = from_initial.iter().map(|e| e.assignments.len()).sum();
        assert_eq!(total, 8);
    }

    #[test]
    fn long_chains_stay_chains() {
        // Meeting several symbols at once must absorb the whole rest of the chain.
        let (_, a) = build("F(a & F(b & F(c & F(d & F(e & F f)))))");
        assert_eq!(a.graph.node_count(), 7);
    }

    #[test]
    fn sinks_and_dot() {
        let (s, a) = build("!a U b");
        let d = a.describe(&s);
        assert!(d.states.iter().any(|st| st.status == Status::True));
        assert!(d.states.iter().any(|st| st.status == Status::False));
        let dot = a.to_dot(&s);
        assert!(dot.starts_with("digraph progression {"));
        assert!(dot.contains("doublecircle"));
        assert!(dot.contains("label=\"!a U b\""));
    }

    #[test]
    fn limits_are_errors() {
        let mut s = Store::new();
        let f = s.parse("F(a & F(b & F(c & F d)))").unwrap();
        let small = AutomatonLimits {
            max_states: 3,
            ..AutomatonLimits::default()
        };
        assert_eq!(
            ProgressionAutomaton::build(&mut s, f, &small).unwrap_err(),
            AutomatonError::TooManyStates { limit: 3 }
        );
        let few = AutomatonLimits {
            max_states: 100,
            max_props: 2,
            ..AutomatonLimits::default()
        };
        assert!(matches!(
            ProgressionAutomaton::build(&mut s, f, &few),
            Err(AutomatonError::TooManyPropositions { count: 4, limit: 2 })
        ));
    }

    fn eventually_each(n: usize) -> String {
        (0..n)
            .map(|i| format!("F p{i}"))
            .collect::<Vec<_>>()
            .join(" & ")
    }

    #[test]
    fn thirty_two_propositions_are_refused_not_wrapped_into_a_true_loop() {
        // `1u32 << 32` once wrapped to one assignment: a one-state automaton, a `true` loop.
        let mut s = Store::new();
        let conj = (0..32)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" & ");
        let f = s.parse(&format!("F({conj})")).unwrap();
        for max_props in [31, 32, 64] {
            let limits = AutomatonLimits {
                max_props,
                ..AutomatonLimits::default()
            };
            assert_eq!(
                ProgressionAutomaton::build(&mut s, f, &limits).unwrap_err(),
                AutomatonError::LimitTooLarge {
                    limit: "max_props",
                    value: max_props,
                    max: MAX_PROPS
                }
            );
        }
    }

    #[test]
    fn twenty_eventualities_are_refused_before_the_work_not_after_a_minute() {
        let mut s = Store::new();
        let f = s.parse(&eventually_each(20)).unwrap();
        let limits = AutomatonLimits {
            max_props: 20,
            ..AutomatonLimits::default()
        };
        assert_eq!(
            ProgressionAutomaton::build(&mut s, f, &limits).unwrap_err(),
            AutomatonError::TooManyTransitions {
                limit: 1 << 18,
                per_state: 1 << 20
            }
        );
    }

    #[test]
    fn twelve_eventualities_with_a_huge_state_limit_stop_at_the_transition_limit() {
        // 4,096 states of 4,096 assignments each once took 8.6 GB and printed 1.75 GB.
        let mut s = Store::new();
        let f = s.parse(&eventually_each(12)).unwrap();
        let limits = AutomatonLimits {
            max_states: 100_000,
            ..AutomatonLimits::default()
        };
        assert!(matches!(
            ProgressionAutomaton::build(&mut s, f, &limits),
            Err(AutomatonError::TooManyTransitions { .. })
        ));
        let above_cap = AutomatonLimits {
            max_transitions: MAX_TRANSITIONS + 1,
            ..limits
        };
        assert!(matches!(
            ProgressionAutomaton::build(&mut s, f, &above_cap),
            Err(AutomatonError::LimitTooLarge {
                limit: "max_transitions",
                ..
            })
        ));
    }

    #[test]
    fn the_transition_limit_allows_exactly_what_it_says() {
        // F a & F b: 4 states ({a,b} pending, F a, F b, true) of 4 assignments each.
        let mut s = Store::new();
        let f = s.parse(&eventually_each(2)).unwrap();
        let exact = AutomatonLimits {
            max_transitions: 16,
            ..AutomatonLimits::default()
        };
        let a = ProgressionAutomaton::build(&mut s, f, &exact).unwrap();
        assert_eq!(a.graph.node_count(), 4);
        let short = AutomatonLimits {
            max_transitions: 15,
            ..exact
        };
        assert!(ProgressionAutomaton::build(&mut s, f, &short).is_err());
    }
}
