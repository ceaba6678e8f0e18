//! End to end over the LTL engine: every curriculum task of every scenario is accomplished by
//! meeting its symbols in chain order, not by meeting them in reverse, and its graph and
//! progression automaton are what the task encoder and the taskable MDP expect.

use siams::ltl::automaton::{AutomatonLimits, ProgressionAutomaton};
use siams::ltl::graph::{FormulaGraph, Vocabulary};
use siams::ltl::{ProgressionCache, Prop, PropSet, Status, Store};
use siams_env::Scenario;

/// The scenario's propositions, interned in `store` in scenario order.
fn props_of(scenario: Scenario, store: &mut Store) -> Vec<Prop> {
    scenario
        .propositions()
        .iter()
        .map(|p| store.prop(p).unwrap())
        .collect()
}

#[test]
fn curriculum_tasks_are_accomplished_in_chain_order_only() {
    for scenario in Scenario::ALL {
        let mut store = Store::new();
        let mut cache = ProgressionCache::new();
        let curriculum = scenario.curriculum(&mut store).unwrap();
        let props = props_of(scenario, &mut store);
        for level in 1..=curriculum.max_level() {
            for task in curriculum.tasks(level) {
                let step = |i: usize| -> PropSet { [props[i]].into_iter().collect() };
                let mut f = task.formula;
                for (k, &i) in task.symbols.iter().enumerate() {
                    assert_eq!(store.status(f), Status::Pending);
                    // A step where nothing holds changes nothing.
                    assert_eq!(cache.progress(&mut store, f, &PropSet::EMPTY), f);
                    f = cache.progress(&mut store, f, &step(i));
                    assert!(store.size(f) < store.size(task.formula), "step {k}");
                }
                assert_eq!(
                    store.status(f),
                    Status::True,
                    "{}",
                    store.display(task.formula)
                );
                if level > 1 {
                    let mut g = task.formula;
                    for &i in task.symbols.iter().rev() {
                        g = cache.progress(&mut store, g, &step(i));
                    }
                    assert_eq!(store.status(g), Status::Pending);
                }
            }
        }
    }
}

#[test]
fn scenario_two_checks_each_letter_twice_under_distinct_propositions() {
    let scenario = Scenario::Nav2;
    let letters: Vec<_> = scenario
        .symbols()
        .into_iter()
        .filter(|s| s.symbol == "check_letter_left")
        .map(|s| s.proposition)
        .collect();
    assert_eq!(letters, ["check_letter_left_1", "check_letter_left_2"]);
    let mut store = Store::new();
    let curriculum = scenario.curriculum(&mut store).unwrap();
    let both = curriculum
        .tasks(2)
        .iter()
        .find(|t| {
            let text = store.display(t.formula).to_string();
            text == "F(check_letter_left_1 & F check_letter_left_2)"
        })
        .expect("the chain of both left-letter checks is a level-2 task");
    assert_eq!(both.symbols.len(), 2);
}

#[test]
fn task_graphs_fit_one_vocabulary_and_automata_are_chains() {
    let scenario = Scenario::Nav1;
    let mut store = Store::new();
    let curriculum = scenario.curriculum(&mut store).unwrap();
    let props = props_of(scenario, &mut store);
    let vocab = Vocabulary::new(props, 12).unwrap();
    for level in 1..=curriculum.max_level() {
        for task in curriculum.tasks(level) {
            let graph = FormulaGraph::new(&store, task.formula).unwrap();
            // n eventually nodes, n - 1 and nodes, n propositions.
            assert_eq!(graph.node_count(), 3 * level - 1);
            let x = vocab.encode(&store, &graph).unwrap();
            assert_eq!(x.len(), graph.node_count() * vocab.len());
            let dfa =
                ProgressionAutomaton::build(&mut store, task.formula, &AutomatonLimits::default())
                    .unwrap();
            assert_eq!(dfa.graph.node_count(), level + 1);
        }
    }
}
