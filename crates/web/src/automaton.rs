//! The progression automaton of a formula, laid out for the page: states are the formulas
//! progression reaches, edges the guards that take one to the next (siams-ltl's
//! [`ProgressionAutomaton`]). The layout is layered: a state's column is its distance from the
//! start (the `true` and `false` sinks share a last column), its row its place in that column.
//! Big automata are not drawn, with a note that says
//! which limit they passed.

use serde::Serialize;
use siams_ltl::automaton::{AutomatonError, AutomatonLimits, ProgressionAutomaton};
use siams_ltl::{Formula, Status, Store};

/// The most states the page draws.
pub const MAX_DRAWN_STATES: usize = 24;
/// The most propositions whose automaton the page builds (2^8 assignments a state).
pub const MAX_DRAWN_PROPS: usize = 8;

/// One drawn state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateView {
    /// The state's formula (Spot syntax, as the playground and the world print it).
    pub formula: String,
    /// `true` (accepting sink), `false` (rejecting sink) or `pending`.
    pub status: Status,
    /// Its column: the fewest steps from the start.
    pub column: usize,
    /// Its row within the column (0 at the top).
    pub row: usize,
}

/// One drawn edge.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeView {
    /// The source state's index in `states`.
    pub from: usize,
    /// The target state's index.
    pub to: usize,
    /// The assignments that take it, as a Boolean formula over the propositions.
    pub guard: String,
}

/// The automaton to draw, or why it is not drawn (`note`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AutomatonView {
    /// The states (the start first); empty when not drawn.
    pub states: Vec<StateView>,
    /// The edges between them.
    pub edges: Vec<EdgeView>,
    /// How many columns and the most rows of any column.
    pub columns: usize,
    /// The most rows of any column.
    pub rows: usize,
    /// Why it is not drawn, when it is not.
    pub note: Option<String>,
}

/// The automaton of `f`, laid out, or a note when it has more than [`MAX_DRAWN_STATES`]
/// states or [`MAX_DRAWN_PROPS`] propositions.
pub fn automaton_view(store: &mut Store, f: Formula) -> AutomatonView {
    let limits = AutomatonLimits {
        max_states: MAX_DRAWN_STATES,
        max_props: MAX_DRAWN_PROPS,
        ..AutomatonLimits::default()
    };
    let dfa = match ProgressionAutomaton::build(store, f, &limits) {
        Ok(dfa) => dfa,
        Err(e) => return not_drawn(&e),
    };
    let d = dfa.describe(store);
    // Columns by breadth-first distance from the start (describe's ids are graph indices).
    let n = d.states.len();
    let mut column = vec![usize::MAX; n];
    column[d.initial] = 0;
    let mut queue = std::collections::VecDeque::from([d.initial]);
    while let Some(s) = queue.pop_front() {
        for e in d.edges.iter().filter(|e| e.from == s) {
            if column[e.to] == usize::MAX {
                column[e.to] = column[s] + 1;
                queue.push_back(e.to);
            }
        }
    }
    // The sinks (`true`, `false`) get a last column of their own, so every edge into them
    // points right.
    let is_sink = |s: usize| d.states[s].status != Status::Pending && s != d.initial;
    let last = (0..n)
        .filter(|&s| !is_sink(s))
        .map(|s| column[s])
        .max()
        .unwrap_or(0)
        + 1;
    for (s, c) in column.iter_mut().enumerate() {
        if is_sink(s) {
            *c = last;
        }
    }
    // The start first, then by column; rows in order of discovery within a column.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&s| (column[s], s != d.initial, s));
    let mut position = vec![0; n];
    let mut rows_of = vec![0usize; order.last().map_or(0, |&s| column[s] + 1)];
    let states = order
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            position[s] = i;
            let row = rows_of[column[s]];
            rows_of[column[s]] += 1;
            StateView {
                formula: d.states[s].formula.clone(),
                status: d.states[s].status,
                column: column[s],
                row,
            }
        })
        .collect();
    let edges = d
        .edges
        .iter()
        .map(|e| EdgeView {
            from: position[e.from],
            to: position[e.to],
            guard: e.guard.clone(),
        })
        .collect();
    AutomatonView {
        states,
        edges,
        columns: rows_of.len(),
        rows: rows_of.iter().copied().max().unwrap_or(0),
        note: None,
    }
}

/// The view of an automaton too big to draw.
fn not_drawn(error: &AutomatonError) -> AutomatonView {
    let why = match error {
        AutomatonError::TooManyStates { .. } => {
            format!("it has more than {MAX_DRAWN_STATES} states")
        }
        AutomatonError::TooManyPropositions { count, .. } => format!(
            "its {count} propositions make 2^{count} assignments a state (the page draws up \
             to {MAX_DRAWN_PROPS} propositions)"
        ),
        other => other.to_string(),
    };
    AutomatonView {
        states: Vec::new(),
        edges: Vec::new(),
        columns: 0,
        rows: 0,
        note: Some(format!(
            "The automaton is not drawn: {why}. `siams ltl dfa` prints it whole."
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(text: &str) -> AutomatonView {
        let mut store = Store::new();
        let f = store.parse(text).unwrap();
        automaton_view(&mut store, f)
    }

    #[test]
    fn a_sequence_is_a_chain_of_columns_ending_in_true() {
        let v = view("F(a & F b)");
        let formulas: Vec<&str> = v.states.iter().map(|s| s.formula.as_str()).collect();
        assert_eq!(formulas, ["F(a & F b)", "F b", "true"]);
        assert_eq!(
            v.states
                .iter()
                .map(|s| (s.column, s.row))
                .collect::<Vec<_>>(),
            [(0, 0), (1, 0), (2, 0)]
        );
        assert_eq!((v.columns, v.rows), (3, 1));
        assert_eq!(v.states[2].status, Status::True);
        assert!(
            v.edges
                .iter()
                .any(|e| (e.from, e.to, e.guard.as_str()) == (0, 1, "a & !b"))
        );
        assert!(
            v.edges
                .iter()
                .any(|e| e.from == 2 && e.to == 2 && e.guard == "true")
        );
        assert_eq!(v.note, None);
    }

    #[test]
    fn until_branches_into_both_sinks_in_one_column() {
        let v = view("!a U b");
        assert_eq!(v.states[0].formula, "!a U b");
        let sinks: Vec<_> = v.states.iter().filter(|s| s.column == 1).collect();
        assert_eq!(sinks.len(), 2);
        assert_eq!(v.rows, 2);
        assert!(sinks.iter().any(|s| s.status == Status::True));
        assert!(sinks.iter().any(|s| s.status == Status::False));
    }

    #[test]
    fn an_automaton_past_a_limit_is_a_note_naming_it() {
        let props: Vec<String> = (0..9).map(|i| format!("F p{i}")).collect();
        let v = view(&props.join(" & "));
        assert!(v.states.is_empty());
        assert!(v.note.unwrap().contains("9 propositions"));
        let v = view("F p0 & F p1 & F p2 & F p3 & F p4 & F p5");
        assert!(v.note.unwrap().contains("more than 24 states"));
    }
}
