//! A timing diagram of a finite trace: for every subformula ψ of a formula and every step `i`
//! of the trace so far, whether ψ holds from step `i` on — `true` or `false` once the steps so
//! far decide it, `pending` while what comes next can still change it. The cell is the
//! status of ψ progressed through the steps from `i` to now, so each new step progresses only
//! the cells still pending.
//!
//! ```
//! use siams_ltl::{Status, Store, timeline::Timeline};
//! let mut store = Store::new();
//! let f = store.parse("F(a & F b)").unwrap();
//! let mut t = Timeline::new(&store, f);
//! let (a, b) = (store.lookup_prop("a").unwrap(), store.lookup_prop("b").unwrap());
//! t.push(&mut store, &[a].into_iter().collect());
//! t.push(&mut store, &[b].into_iter().collect());
//! // The whole formula: pending after {a}, true from step 0 once {b} follows.
//! let whole = t.rows().iter().position(|&r| r == f).unwrap();
//! assert_eq!(t.cells(whole), [Status::True, Status::Pending]);
//! ```

use hashbrown::HashSet;

use crate::formula::{Formula, PropSet, Store, View};
use crate::progress::{ProgressionCache, Status};

/// The timing diagram of one formula over a growing trace.
#[derive(Clone, Debug)]
pub struct Timeline {
    /// The rows: the formula's propositions in order of first appearance, then its other
    /// subformulas, operands before their operators (the formula itself last).
    rows: Vec<Formula>,
    /// For each row, for each step: the row's formula progressed from that step to now.
    open: Vec<Vec<Formula>>,
    /// For each row, for each step: the status of `open`'s formula.
    cells: Vec<Vec<Status>>,
    cache: ProgressionCache,
}

impl Timeline {
    /// An empty diagram (no steps yet) of `f`'s subformulas.
    pub fn new(store: &Store, f: Formula) -> Self {
        let mut atoms = Vec::new();
        let mut others = Vec::new();
        let mut seen = HashSet::new();
        collect(store, f, &mut seen, &mut atoms, &mut others);
        let rows: Vec<Formula> = atoms.into_iter().chain(others).collect();
        Timeline {
            open: vec![Vec::new(); rows.len()],
            cells: vec![Vec::new(); rows.len()],
            rows,
            cache: ProgressionCache::new(),
        }
    }

    /// The rows' formulas (see [`Timeline`]'s field order).
    pub fn rows(&self) -> &[Formula] {
        &self.rows
    }

    /// How many steps the trace has.
    pub fn steps(&self) -> usize {
        self.cells.first().map_or(0, Vec::len)
    }

    /// Row `row`'s cells, one per step, oldest first.
    pub fn cells(&self, row: usize) -> &[Status] {
        &self.cells[row]
    }

    /// Adds a step where exactly `sigma` holds: every row gets a cell for it, and every
    /// pending cell is progressed through it.
    pub fn push(&mut self, store: &mut Store, sigma: &PropSet) {
        for (r, &formula) in self.rows.iter().enumerate() {
            self.open[r].push(formula);
            self.cells[r].push(Status::Pending);
            for (open, cell) in self.open[r].iter_mut().zip(self.cells[r].iter_mut()) {
                if *cell == Status::Pending {
                    *open = self.cache.progress(store, *open, sigma);
                    *cell = store.status(*open);
                }
            }
        }
    }
}

/// Post-order: operands before operators, each subformula once; atoms apart.
fn collect(
    store: &Store,
    f: Formula,
    seen: &mut HashSet<Formula>,
    atoms: &mut Vec<Formula>,
    others: &mut Vec<Formula>,
) {
    if !seen.insert(f) {
        return;
    }
    match store.view(f) {
        View::True | View::False => others.push(f),
        View::Atom(_) => atoms.push(f),
        View::Unary(_, a) => {
            collect(store, a, seen, atoms, others);
            others.push(f);
        }
        View::Binary(_, a, b) => {
            collect(store, a, seen, atoms, others);
            collect(store, b, seen, atoms, others);
            others.push(f);
        }
        View::Nary(_, operands) => {
            for &o in operands {
                collect(store, o, seen, atoms, others);
            }
            others.push(f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::semantics::{Verdict, prefix_verdict};

    fn set(store: &Store, names: &[&str]) -> PropSet {
        names
            .iter()
            .map(|n| store.lookup_prop(n).unwrap())
            .collect()
    }

    #[test]
    fn rows_are_propositions_then_operands_before_operators() {
        let mut store = Store::new();
        let f = store.parse("!a U (b & F a)").unwrap();
        let t = Timeline::new(&store, f);
        let names: Vec<String> = t
            .rows()
            .iter()
            .map(|&r| store.display(r).to_string())
            .collect();
        assert_eq!(names, ["a", "b", "!a", "F a", "b & F a", "!a U (b & F a)"]);
        assert_eq!(t.steps(), 0);
    }

    #[test]
    fn cells_are_decided_as_the_steps_decide_them() {
        let mut store = Store::new();
        let f = store.parse("!a U b").unwrap();
        let mut t = Timeline::new(&store, f);
        for step in [&[][..], &["a"], &["b"]] {
            let sigma = set(&store, step);
            t.push(&mut store, &sigma);
        }
        let row = |text: &str| {
            t.rows()
                .iter()
                .position(|&r| store.display(r).to_string() == text)
                .unwrap()
        };
        use Status::{False as F, True as T};
        assert_eq!(t.cells(row("a")), [F, T, F]);
        assert_eq!(t.cells(row("b")), [F, F, T]);
        // From step 0, a came before b: violated; from step 1 too; from step 2, b at once.
        assert_eq!(t.cells(row("!a U b")), [F, F, T]);
    }

    /// Every cell agrees with the finite-trace verdict of the row's formula on the trace from
    /// that step.
    #[test]
    fn cells_agree_with_the_verdict_on_each_suffix() {
        let mut store = Store::new();
        let f = store
            .parse("F(a & X b) | (G !c & (a U c)) | (b R a)")
            .unwrap();
        let mut t = Timeline::new(&store, f);
        let steps: [&[&str]; 6] = [&["a"], &["a", "c"], &[], &["b"], &["a", "b"], &["c"]];
        let trace: Vec<PropSet> = steps.iter().map(|s| set(&store, s)).collect();
        for sigma in &trace {
            t.push(&mut store, sigma);
        }
        let mut decided = 0;
        for (r, &row) in t.rows().iter().enumerate() {
            for (i, &cell) in t.cells(r).iter().enumerate() {
                let verdict = match prefix_verdict(&store, row, &trace[i..]) {
                    Verdict::Good => Status::True,
                    Verdict::Bad => Status::False,
                    Verdict::Undecided => Status::Pending,
                };
                // Each is sound and may leave a decided formula pending; where both decide,
                // they agree.
                if cell != Status::Pending && verdict != Status::Pending {
                    assert_eq!(cell, verdict, "{} from step {i}", store.display(row));
                    decided += 1;
                }
            }
        }
        assert!(decided > 20, "{decided} cells compared");
    }
}
