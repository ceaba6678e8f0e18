//! The world view's trace grid: a timing diagram of the episode so far — one row per
//! subformula of the task (its propositions first, the task last), one column per step, each
//! cell `true`, `false` or `pending` for "the row's formula holds from this step on"
//! (siams-ltl's [`Timeline`]). It keeps a store of its own, so the environment's is never
//! touched.

use serde::Serialize;
use siams_ltl::timeline::Timeline;
use siams_ltl::{Formula, PropSet, Status, Store};

/// The most rows the grid shows (the task's propositions and its largest subformulas).
pub const MAX_TRACE_ROWS: usize = 12;
/// The most steps the grid shows (the latest).
pub const MAX_TRACE_STEPS: usize = 80;

/// The episode's timing diagram.
#[derive(Clone, Debug)]
pub struct EpisodeTrace {
    store: Store,
    timeline: Timeline,
}

/// What the page draws of an [`EpisodeTrace`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TraceView {
    /// The rows' formulas (Spot syntax).
    pub rows: Vec<String>,
    /// Per row, one character per step shown: `T` true, `F` false, `.` pending.
    pub cells: Vec<String>,
    /// The first step shown (0-based; the latest [`MAX_TRACE_STEPS`] are).
    pub first_step: usize,
    /// How many steps the episode has taken.
    pub steps: usize,
    /// How many subformulas are left out (beyond [`MAX_TRACE_ROWS`]).
    pub rows_left_out: usize,
}

impl EpisodeTrace {
    /// An empty trace of `task` (a formula of `env_store`).
    pub fn new(env_store: &Store, task: Formula) -> Self {
        let mut store = Store::new();
        // Importing a formula of a valid store only fails past the proposition limit, which
        // both stores share: an empty trace of `true` stands in.
        let task = store.import(env_store, task).unwrap_or_else(|_| store.tt());
        EpisodeTrace {
            timeline: Timeline::new(&store, task),
            store,
        }
    }

    /// Adds a step where exactly `symbols` (propositions of `env_store`) held.
    pub fn push(&mut self, env_store: &Store, symbols: &PropSet) {
        let sigma: PropSet = symbols
            .iter()
            .filter_map(|p| self.store.lookup_prop(env_store.prop_name(p)))
            .collect();
        self.timeline.push(&mut self.store, &sigma);
    }

    /// The rows and latest columns to draw.
    pub fn view(&self) -> TraceView {
        let rows = self.timeline.rows();
        let atoms = rows
            .iter()
            .take_while(|&&r| matches!(self.store.view(r), siams_ltl::View::Atom(_)))
            .count();
        // The propositions, then the largest subformulas (the task last) that fit.
        let room = MAX_TRACE_ROWS.saturating_sub(atoms.min(MAX_TRACE_ROWS));
        let shown: Vec<usize> = (0..atoms.min(MAX_TRACE_ROWS))
            .chain(
                (atoms..rows.len())
                    .rev()
                    .take(room)
                    .collect::<Vec<_>>()
                    .into_iter()
                    .rev(),
            )
            .collect();
        let steps = self.timeline.steps();
        let first_step = steps.saturating_sub(MAX_TRACE_STEPS);
        TraceView {
            rows: shown
                .iter()
                .map(|&r| self.store.display(rows[r]).to_string())
                .collect(),
            cells: shown
                .iter()
                .map(|&r| {
                    self.timeline.cells(r)[first_step..]
                        .iter()
                        .map(|s| match s {
                            Status::True => 'T',
                            Status::False => 'F',
                            Status::Pending => '.',
                        })
                        .collect()
                })
                .collect(),
            first_step,
            steps,
            rows_left_out: rows.len() - shown.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_shows_the_propositions_and_the_task_over_the_latest_steps() {
        let mut env = Store::new();
        let task = env.parse("F(a & F b)").unwrap();
        let mut trace = EpisodeTrace::new(&env, task);
        let a: PropSet = [env.lookup_prop("a").unwrap()].into_iter().collect();
        let b: PropSet = [env.lookup_prop("b").unwrap()].into_iter().collect();
        trace.push(&env, &a);
        trace.push(&env, &PropSet::EMPTY);
        trace.push(&env, &b);
        let v = trace.view();
        assert_eq!(v.rows, ["a", "b", "F b", "a & F b", "F(a & F b)"]);
        assert_eq!(v.cells[0], "TFF");
        assert_eq!(v.cells[1], "FFT");
        assert_eq!(v.cells[2], "TTT");
        assert_eq!(v.cells[3], "TFF");
        assert_eq!(
            v.cells[4], "T..",
            "from steps 1 and 2 on, a is still to come"
        );
        assert_eq!((v.first_step, v.steps, v.rows_left_out), (0, 3, 0));

        for _ in 0..100 {
            trace.push(&env, &PropSet::EMPTY);
        }
        let v = trace.view();
        assert_eq!((v.first_step, v.steps), (103 - MAX_TRACE_STEPS, 103));
        assert!(v.cells.iter().all(|c| c.len() == MAX_TRACE_STEPS));
    }

    #[test]
    fn a_wide_task_keeps_its_propositions_and_its_largest_subformulas() {
        let mut env = Store::new();
        let task = env.parse("F(a & F(b & F(c & F(d & F(e & F f)))))").unwrap();
        let v = EpisodeTrace::new(&env, task).view();
        assert_eq!(v.rows.len(), MAX_TRACE_ROWS);
        assert_eq!(&v.rows[..6], ["a", "b", "c", "d", "e", "f"]);
        assert_eq!(
            v.rows.last().unwrap(),
            "F(a & F(b & F(c & F(d & F(e & F f)))))"
        );
        assert_eq!(v.rows_left_out, 11 - 6);
    }
}
