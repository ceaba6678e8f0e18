//! The progression playground: one formula, progressed one step at a time through sets of true
//! propositions, with its history.

use serde::Serialize;
use siams_ltl::report::ParseErrorReport;
use siams_ltl::{Formula, PropSet, Status, Store};

use crate::analysis::{self, Analysis, Failure, Outcome};
use crate::automaton::{AutomatonView, automaton_view};

/// Where the playground's formula stands after a step.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct StepResult {
    /// Always `true`.
    pub ok: bool,
    /// The progressed formula in Spot syntax.
    pub formula: String,
    /// `true`, `false` or `pending`.
    pub status: Status,
    /// How many steps have been taken since the formula was set (or reset).
    pub step: usize,
    /// The progressed formula's tree size.
    pub size: usize,
}

/// One step of the history.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct HistoryEntry {
    /// The step's number, from 1.
    pub step: usize,
    /// The formula's propositions that were true at this step, in the formula's order.
    pub true_props: Vec<String>,
    /// The formula after this step, in Spot syntax.
    pub formula: String,
    /// Its status.
    pub status: Status,
}

/// The playground's state, plain Rust (the wasm `Playground` wraps it).
///
/// ```
/// use siams_ltl::Status;
/// let mut s = siams_web::Session::new();
/// assert!(s.set_formula("F(a & F b)").ok().is_some());
/// s.step(&["a"]);
/// let r = s.step(&["b"]).ok().unwrap();
/// assert_eq!(r.status, Status::True);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Session {
    /// A fresh store per formula: a store holds at most 256 propositions and live typing would
    /// intern every prefix of every identifier typed.
    store: Store,
    /// The formula as set, or `None` before the first valid one.
    start: Option<Formula>,
    /// The formula now.
    current: Option<Formula>,
    history: Vec<HistoryEntry>,
}

impl Session {
    /// A playground with no formula yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the formula from `text` (either syntax) and clears the history. On a parse error
    /// nothing changes.
    pub fn set_formula(&mut self, text: &str) -> Outcome<Analysis> {
        let mut store = Store::new();
        match store.parse_any(text) {
            Ok(f) => {
                let a = analysis::analysis_of(&mut store, f);
                self.store = store;
                self.start = Some(f);
                self.current = Some(f);
                self.history.clear();
                Outcome::Ok(a)
            }
            Err(e) => Outcome::Err(Failure {
                ok: false,
                error: ParseErrorReport::of(text, &e),
            }),
        }
    }

    /// Progresses the formula through one step where exactly `true_props` hold (names the
    /// formula does not mention are ignored: they cannot change it). Stepping before a formula
    /// is set, or after it is decided, is an error and changes nothing.
    pub fn step<S: AsRef<str>>(&mut self, true_props: &[S]) -> Outcome<StepResult> {
        let Some(f) = self.current else {
            return Outcome::Err(Failure::message("no formula to progress: enter one first"));
        };
        let status = self.store.status(f);
        if status != Status::Pending {
            return Outcome::Err(Failure::message(format!(
                "the formula is already {}: reset to progress it again",
                status.as_str()
            )));
        }
        let mentioned = self
            .start
            .map(|s| self.store.props_of(s))
            .unwrap_or_default();
        let mut sigma = PropSet::EMPTY;
        for name in true_props {
            if let Some(p) = self.store.lookup_prop(name.as_ref())
                && mentioned.contains(p)
            {
                sigma.insert(p);
            }
        }
        let next = self.store.progress(f, &sigma);
        self.current = Some(next);
        let entry = HistoryEntry {
            step: self.history.len() + 1,
            true_props: sigma
                .iter()
                .map(|p| self.store.prop_name(p).to_owned())
                .collect(),
            formula: analysis::formula_text(&self.store, next),
            status: self.store.status(next),
        };
        let result = StepResult {
            ok: true,
            formula: entry.formula.clone(),
            status: entry.status,
            step: entry.step,
            size: self.store.size(next),
        };
        self.history.push(entry);
        Outcome::Ok(result)
    }

    /// Goes back to the formula as set, clearing the history.
    pub fn reset(&mut self) {
        self.current = self.start;
        self.history.clear();
    }

    /// Where the formula stands now (step 0 right after setting or resetting), or an error
    /// before a formula is set.
    pub fn current(&self) -> Outcome<StepResult> {
        match self.current {
            Some(f) => Outcome::Ok(StepResult {
                ok: true,
                formula: analysis::formula_text(&self.store, f),
                status: self.store.status(f),
                step: self.history.len(),
                size: self.store.size(f),
            }),
            None => Outcome::Err(Failure::message("no formula yet")),
        }
    }

    /// The steps taken since the formula was set or reset.
    pub fn history(&self) -> &[HistoryEntry] {
        &self.history
    }

    /// The progression automaton of the formula as set, laid out for drawing (a note instead
    /// when it is too big), or `None` before a formula is set.
    pub fn automaton(&mut self) -> Option<AutomatonView> {
        let start = self.start?;
        Some(automaton_view(&mut self.store, start))
    }

    /// The formula's propositions, in order of first appearance in its text.
    pub fn propositions(&self) -> Vec<String> {
        match self.start {
            Some(f) => self.store.prop_names_of(f),
            None => Vec::new(),
        }
    }
}
