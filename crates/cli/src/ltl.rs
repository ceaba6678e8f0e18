//! `siams ltl …`: parse, progress, build the progression automaton of, and sample LTL formulas.
//!
//! Every subcommand reads formulas in Spot syntax or LTL2Action's prefix form (JSON arrays,
//! recognised by a leading `[`), prints to the writer it is given, and reports input it cannot
//! use as a [`BadInput`](crate::output::BadInput) error (exit status 2).

use std::collections::BTreeSet;
use std::io::Write;

use anyhow::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use siams_ltl::automaton::{AutomatonError, AutomatonLimits, ProgressionAutomaton};
use siams_ltl::parse::RESERVED_NAMES;
use siams_ltl::report::{FormulaReport, ParseErrorReport, ReportLimits};
use siams_ltl::sample::Sampler;
use siams_ltl::{Formula, ParseError, PropSet, Status, Store};

use crate::output::{bad_input, with_caret, write_json_line};
use crate::trace::parse_trace;

/// What `siams ltl parse` prints for a formula that does not parse.
#[derive(Debug, Serialize)]
pub struct ParseFailure {
    /// The error (the page shows the same report).
    pub error: ParseErrorReport,
}

/// One step of a [`ProgressReport`].
#[derive(Debug, Serialize)]
pub struct StepReport {
    /// The step's 1-based number.
    pub step: usize,
    /// The propositions true at the step, sorted by name, each once.
    #[serde(rename = "true")]
    pub true_props: Vec<String>,
    /// The formula after progressing through the step, in Spot syntax.
    pub formula: String,
    /// Where that formula stands.
    pub status: Status,
}

/// What `siams ltl progress` prints.
#[derive(Debug, Serialize)]
pub struct ProgressReport {
    /// The canonical input formula in Spot syntax.
    pub formula: String,
    /// The steps taken: progression stops after the step that decides the formula.
    pub steps: Vec<StepReport>,
    /// Where the formula stands after the last step taken.
    pub status: Status,
    /// The step after which the formula was decided (`0` when it was decided before any step),
    /// or `null` when it is still pending after the whole trace.
    pub stopped_at: Option<usize>,
    /// How many steps the trace has (more than `steps` holds when progression stopped early).
    pub trace_steps: usize,
    /// Propositions named in the trace that the formula never mentions (sorted): harmless,
    /// but often a typo.
    pub unknown_propositions: Vec<String>,
}

/// Parses `text` (Spot syntax or prefix form) into `store`, turning a parse error into a
/// [`BadInput`](crate::output::BadInput) with a caret line under the offending span.
fn parse_formula(store: &mut Store, text: &str) -> Result<Formula> {
    store.parse_any(text).map_err(|e| formula_error(text, &e))
}

fn formula_error(text: &str, e: &ParseError) -> anyhow::Error {
    bad_input(with_caret(
        &format!("invalid formula: {}", e.kind),
        text,
        e.span.clone(),
    ))
}

/// The names of `props`, sorted.
fn sorted_names(store: &Store, props: &PropSet) -> Vec<String> {
    let mut names: Vec<String> = props
        .iter()
        .map(|p| store.prop_name(p).to_owned())
        .collect();
    names.sort();
    names
}

/// `siams ltl parse FORMULA`: the formula's [`FormulaReport`] as one JSON object (the page's
/// analysis shows the same report); on a parse error a JSON `{"error": …}` object on `out`
/// and a [`BadInput`](crate::output::BadInput) error.
pub fn parse(text: &str, out: &mut dyn Write) -> Result<()> {
    let mut store = Store::new();
    match store.parse_any(text) {
        Ok(f) => write_json_line(out, &FormulaReport::of(&mut store, f, &ReportLimits::NONE)),
        Err(e) => {
            write_json_line(
                out,
                &ParseFailure {
                    error: ParseErrorReport::of(text, &e),
                },
            )?;
            Err(formula_error(text, &e))
        }
    }
}

/// Progresses `text` along the trace `trace_text` (see [`crate::trace`] for its syntax),
/// stopping after the step that decides it.
pub fn progress_report(text: &str, trace_text: &str) -> Result<ProgressReport> {
    let mut store = Store::new();
    let f = parse_formula(&mut store, text)?;
    let trace = parse_trace(trace_text).map_err(|e| {
        let headline = format!("invalid --trace: {e}");
        bad_input(match e.span() {
            Some(span) => with_caret(&headline, trace_text, span),
            None => headline,
        })
    })?;
    let mentioned = store.props_of(f);
    let mut unknown = BTreeSet::new();
    let mut sigmas = Vec::with_capacity(trace.len());
    for step in &trace {
        let mut sigma = PropSet::EMPTY;
        for name in step {
            let p = store
                .prop(name)
                .map_err(|e| bad_input(format!("--trace: {e}")))?;
            if !mentioned.contains(p) {
                unknown.insert(name.clone());
            }
            sigma.insert(p);
        }
        sigmas.push(sigma);
    }
    let mut current = f;
    let mut steps = Vec::new();
    let mut stopped_at = (store.status(f) != Status::Pending).then_some(0);
    if stopped_at.is_none() {
        for (i, sigma) in sigmas.iter().enumerate() {
            current = store.progress(current, sigma);
            let status = store.status(current);
            steps.push(StepReport {
                step: i + 1,
                true_props: sorted_names(&store, sigma),
                formula: store.display(current).to_string(),
                status,
            });
            if status != Status::Pending {
                stopped_at = Some(i + 1);
                break;
            }
        }
    }
    Ok(ProgressReport {
        formula: store.display(f).to_string(),
        steps,
        status: store.status(current),
        stopped_at,
        trace_steps: trace.len(),
        unknown_propositions: unknown.into_iter().collect(),
    })
}

/// `siams ltl progress FORMULA --trace TRACE`: the [`ProgressReport`] as one JSON object.
pub fn progress(text: &str, trace_text: &str, out: &mut dyn Write) -> Result<()> {
    write_json_line(out, &progress_report(text, trace_text)?)
}

/// `siams ltl dfa FORMULA`: the progression automaton as JSON, or Graphviz dot with `dot`.
pub fn dfa(text: &str, limits: &AutomatonLimits, dot: bool, out: &mut dyn Write) -> Result<()> {
    let mut store = Store::new();
    let f = parse_formula(&mut store, text)?;
    let automaton = ProgressionAutomaton::build(&mut store, f, limits).map_err(|e| {
        let raise = |flag: &str| bad_input(format!("{e}; raise the limit with {flag}"));
        match e {
            AutomatonError::TooManyStates { .. } => raise("--max-states"),
            AutomatonError::TooManyPropositions { .. } => raise("--max-props"),
            AutomatonError::TooManyTransitions { .. } => raise("--max-transitions"),
            AutomatonError::LimitTooLarge { limit, value, max } => bad_input(format!(
                "--{} is {value}; it may be at most {max}",
                limit.replace('_', "-")
            )),
        }
    })?;
    if dot {
        out.write_all(automaton.to_dot(&store).as_bytes())?;
        Ok(())
    } else {
        write_json_line(out, &automaton.describe(&store))
    }
}

/// `siams ltl sample`: `n` formulas drawn by `sampler` over `props` from
/// `ChaCha8Rng::seed_from_u64(seed)`, one per line, in Spot syntax or (with `prefix`) in
/// prefix form.
pub fn sample(
    sampler: &Sampler,
    props: &[String],
    n: usize,
    seed: u64,
    prefix: bool,
    out: &mut dyn Write,
) -> Result<()> {
    let mut store = Store::new();
    let mut ids = Vec::with_capacity(props.len());
    for name in props {
        let name = name.trim();
        if name.is_empty() {
            return Err(bad_input("--props: empty proposition name"));
        }
        if RESERVED_NAMES.contains(&name) {
            return Err(bad_input(format!(
                "--props: `{name}` is a constant, so it cannot name a proposition"
            )));
        }
        let id = store
            .prop(name)
            .map_err(|e| bad_input(format!("--props: {e}")))?;
        if ids.contains(&id) {
            return Err(bad_input(format!("--props: `{name}` is listed twice")));
        }
        ids.push(id);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n {
        let f = sampler
            .sample(&mut store, &ids, &mut rng)
            .map_err(|e| bad_input(format!("cannot sample: {e}")))?;
        if prefix {
            writeln!(out, "{}", store.to_prefix(f))?;
        } else {
            writeln!(out, "{}", store.display(f))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_stops_when_decided() {
        let report = progress_report("F(a & F b)", "c;a;b;a").unwrap();
        assert_eq!(report.status, Status::True);
        assert_eq!(report.stopped_at, Some(3));
        assert_eq!(report.steps.len(), 3);
        assert_eq!(report.trace_steps, 4);
        assert_eq!(report.unknown_propositions, ["c"]);
        assert_eq!(report.steps[1].formula, "F b");
    }

    #[test]
    fn progress_of_a_decided_formula_takes_no_step() {
        let report = progress_report("a | !a", "a").unwrap();
        assert_eq!(report.status, Status::True);
        assert_eq!(report.stopped_at, Some(0));
        assert!(report.steps.is_empty());
    }

    #[test]
    fn pending_after_the_trace() {
        let report = progress_report("G a", "a;a").unwrap();
        assert_eq!(report.status, Status::Pending);
        assert_eq!(report.stopped_at, None);
        assert_eq!(report.steps.len(), 2);
    }

    #[test]
    fn sampling_is_deterministic() {
        let sampler: Sampler = "Eventually_1_5_1_4".parse().unwrap();
        let props: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        let run = |seed| {
            let mut out = Vec::new();
            sample(&sampler, &props, 5, seed, false, &mut out).unwrap();
            String::from_utf8(out).unwrap()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        assert_eq!(run(7).lines().count(), 5);
    }
}
