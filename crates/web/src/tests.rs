//! Native unit tests of the page's API (the wasm wrappers only serialize these results).

use serde_json::{Value, json};
use siams_ltl::Status;

use crate::analysis::{self, MAX_TEXT_BYTES, NodeKind, TreeNode};
use crate::presentation::PRESETS;
use crate::{Session, analyze};

fn count(t: &TreeNode) -> usize {
    1 + t.children.iter().map(count).sum::<usize>()
}

fn has_elided(t: &TreeNode) -> bool {
    t.kind == NodeKind::Elided || t.children.iter().any(has_elided)
}

#[test]
fn analysis_of_a_paper_formula() {
    let a = analyze("<>(read_meter && F check_rust_valve)")
        .ok()
        .unwrap();
    assert!(a.ok);
    assert_eq!(a.report.formula, "F(read_meter & F check_rust_valve)");
    assert_eq!(
        a.report.prefix.as_deref(),
        Some(r#"["eventually", ["and", "read_meter", ["eventually", "check_rust_valve"]]]"#)
    );
    assert!(a.report.co_safe, "{}", a.report.co_safe_reason);
    assert_eq!(a.report.size, 5);
    assert_eq!(a.report.depth, 3);
    assert_eq!(a.report.propositions, ["read_meter", "check_rust_valve"]);
    assert!(!a.tree_truncated);
    let t = &a.tree;
    assert_eq!((t.label.as_str(), t.kind), ("F", NodeKind::Operator));
    assert_eq!(t.title, "eventually");
    let and = &t.children[0];
    assert_eq!(and.label, "&");
    let labels: Vec<_> = and.children.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["read_meter", "F"]);
    assert_eq!(and.children[0].kind, NodeKind::Proposition);
    assert_eq!(count(t), a.report.size);
}

#[test]
fn constants_are_constant_nodes() {
    let a = analyze("true").ok().unwrap();
    assert_eq!(a.tree.kind, NodeKind::Constant);
    assert_eq!(a.tree.label, "true");
    assert!(a.report.propositions.is_empty());
    let a = analyze("a U false").ok().unwrap();
    assert_eq!(a.report.formula, "false");
}

#[test]
fn presets_parse_and_the_safety_one_is_not_co_safe() {
    for (_, p) in PRESETS {
        let a = analyze(p)
            .ok()
            .unwrap_or_else(|| panic!("preset {p} does not parse"));
        assert_eq!(count(&a.tree), a.report.size, "{p}");
        let reparsed = analyze(&a.report.formula).ok().unwrap();
        assert_eq!(reparsed.report.formula, a.report.formula);
    }
    let a = analyze(PRESETS[4].1).ok().unwrap();
    assert!(!a.report.co_safe);
    assert!(
        a.report.co_safe_reason.contains("`G`"),
        "{}",
        a.report.co_safe_reason
    );
    assert!(analyze(PRESETS[3].1).ok().unwrap().report.co_safe);
}

#[test]
fn parse_error_at_the_end_has_an_empty_span() {
    let e = analyze("F (a U").err().unwrap();
    assert!(!e.ok);
    let err = &e.error;
    assert_eq!((err.start, err.end), (6, 6));
    assert_eq!((err.start_utf16, err.end_utf16), (6, 6));
    assert_eq!(err.column, 7);
    assert_eq!(
        err.message,
        "expected a formula after `U`, found the end of the input"
    );
}

#[test]
fn error_offsets_are_converted_to_utf16() {
    // `"éé"` is 6 bytes but 4 UTF-16 units; the emoji is 4 bytes and 2 units.
    let text = "\"éé\" & 😀";
    let e = analyze(text).err().unwrap().error;
    assert_eq!((e.start, e.end), (9, 13));
    assert_eq!(&text[e.start..e.end], "😀");
    assert_eq!((e.start_utf16, e.end_utf16), (7, 9));
    assert_eq!(e.column, 8);
    assert!(e.message.contains('😀'), "{}", e.message);
}

#[test]
fn empty_input_is_an_error_not_a_panic() {
    for text in [
        "",
        "   ",
        "(",
        ")",
        "[",
        "[\"and\"]",
        "F",
        "a b",
        "\"",
        "&&&",
    ] {
        let e = analyze(text)
            .err()
            .unwrap_or_else(|| panic!("{text:?} parsed"));
        assert!(e.error.start <= e.error.end && e.error.end <= text.len());
        assert!(!e.error.message.is_empty());
    }
}

#[test]
fn wide_trees_are_capped() {
    let text: Vec<String> = (0..200).map(|i| format!("X X p{i}")).collect();
    let a = analyze(&text.join(" & ")).ok().unwrap();
    assert_eq!(a.report.size, 601);
    assert!(a.tree_truncated);
    assert!(count(&a.tree) <= analysis::MAX_TREE_NODES);
    assert!(has_elided(&a.tree));
    let last = a.tree.children.last().unwrap();
    assert_eq!(last.kind, NodeKind::Elided);
    assert!(
        last.title.ends_with("more nodes not drawn"),
        "{}",
        last.title
    );
}

#[test]
fn every_budget_is_respected_and_small_trees_are_whole() {
    let formulas = [
        "F(a & F(b & F(c & F d)))",
        "(a | b | c | d) U (e & f & G g)",
        "a",
        "X X X X a",
        "(a U b) & (c R d) & (e W f) & (g M h) & (i -> j) & (k <-> l) & (m xor n)",
    ];
    for text in formulas {
        let mut store = siams_ltl::Store::new();
        let f = store.parse(text).unwrap();
        let size = store.size(f);
        for budget in 2..size + 3 {
            let (t, cut) = analysis::tree(&store, f, budget);
            let n = count(&t);
            assert!(n <= budget, "{text}: {n} nodes for budget {budget}");
            assert_eq!(cut, has_elided(&t), "{text} at {budget}");
            assert_eq!(cut, budget < size, "{text} at {budget}");
            if !cut {
                assert_eq!(n, size);
            }
        }
    }
}

#[test]
fn deep_trees_are_capped() {
    // 300 nested F(p & …), deeper than the parser allows, as progression could build it.
    let mut store = siams_ltl::Store::new();
    let mut f = store.atom_named("q").unwrap();
    for i in 0..300 {
        let p = store.atom_named(&format!("p{}", i % 50)).unwrap();
        let and = store.and2(p, f);
        f = store.eventually(and);
    }
    let a = analysis::analysis_of(&mut store, f);
    assert_eq!(a.report.size, 901);
    assert!(a.tree_truncated);
    assert!(count(&a.tree) <= analysis::MAX_TREE_NODES);
}

#[test]
fn long_text_is_cut() {
    let mut store = siams_ltl::Store::new();
    let atoms: Vec<_> = (0..250)
        .map(|i| {
            store
                .atom_named(&format!("p{i}_{}", "x".repeat(500)))
                .unwrap()
        })
        .collect();
    let f = store.and(&atoms);
    let text = analysis::formula_text(&store, f);
    assert!(text.len() <= MAX_TEXT_BYTES + '…'.len_utf8());
    assert!(text.ends_with('…'));
    // The prefix form is not cut: it is printed whole up to MAX_PREFIX_SIZE nodes.
    let prefix = analysis::analysis_of(&mut store, f).report.prefix.unwrap();
    assert!(prefix.len() > MAX_TEXT_BYTES);
    assert_eq!(analysis::formula_text(&store, atoms[0]).len(), 503);
}

#[test]
fn the_result_shapes_js_sees() {
    let ok = serde_json::to_value(analyze("a U b")).unwrap();
    assert_eq!(ok["ok"], json!(true));
    assert_eq!(ok["formula"], json!("a U b"));
    assert_eq!(ok["prefix"], json!(r#"["until", "a", "b"]"#));
    assert_eq!(ok["co_safe"], json!(true));
    assert_eq!(ok["propositions"], json!(["a", "b"]));
    assert_eq!(
        ok["tree"],
        json!({
            "label": "U", "title": "until", "kind": "operator", "children": [
                {"label": "a", "title": "proposition a", "kind": "proposition", "children": []},
                {"label": "b", "title": "proposition b", "kind": "proposition", "children": []},
            ]
        })
    );
    let err = serde_json::to_value(analyze("a U")).unwrap();
    assert_eq!(
        err,
        json!({"ok": false, "error": {
            "message": "expected a formula after `U`, found the end of the input",
            "start": 3, "end": 3, "start_utf16": 3, "end_utf16": 3, "column": 4,
        }})
    );
    let mut s = Session::new();
    s.set_formula("F a");
    let step = serde_json::to_value(s.step(&["a"])).unwrap();
    assert_eq!(
        step,
        json!({"ok": true, "formula": "true", "status": "true", "step": 1, "size": 1})
    );
    let history = serde_json::to_value(s.history()).unwrap();
    assert_eq!(
        history,
        json!([{"step": 1, "true_props": ["a"], "formula": "true", "status": "true"}])
    );
    let again: Value = serde_json::to_value(s.step(&["a"])).unwrap();
    assert_eq!(again["ok"], json!(false));
}

#[test]
fn progressing_a_sequence_reaches_true() {
    let mut s = Session::new();
    assert!(s.set_formula("F(a & F b)").ok().is_some());
    assert_eq!(s.propositions(), ["a", "b"]);
    let r = s.step(&["a"]).ok().unwrap();
    assert_eq!(
        (r.formula.as_str(), r.status, r.step),
        ("F b", Status::Pending, 1)
    );
    let r = s.step(&["b"]).ok().unwrap();
    assert_eq!(
        (r.formula.as_str(), r.status, r.step),
        ("true", Status::True, 2)
    );
    let h = s.history();
    assert_eq!(h.len(), 2);
    assert_eq!(h[0].true_props, ["a"]);
    assert_eq!(h[1].formula, "true");
}

#[test]
fn stepping_a_decided_formula_is_an_error_and_changes_nothing() {
    let mut s = Session::new();
    s.set_formula("!b U a");
    let r = s.step(&["b"]).ok().unwrap();
    assert_eq!(r.status, Status::False);
    let e = s.step(&["a"]).err().unwrap();
    assert!(
        e.error.message.contains("already false"),
        "{}",
        e.error.message
    );
    assert_eq!(s.history().len(), 1);
    s.reset();
    assert!(s.history().is_empty());
    let r = s.step(&["a"]).ok().unwrap();
    assert_eq!(r.status, Status::True);
}

#[test]
fn stepping_without_a_formula_is_an_error() {
    let mut s = Session::new();
    assert!(s.step(&["a"]).err().is_some());
    assert!(s.current().err().is_some());
    assert!(s.propositions().is_empty());
    s.reset();
    assert!(s.history().is_empty());
}

#[test]
fn a_bad_formula_keeps_the_old_one_and_its_history() {
    let mut s = Session::new();
    s.set_formula("F(a & F b)");
    s.step(&["a"]);
    assert!(s.set_formula("F (a U").err().is_some());
    assert_eq!(s.history().len(), 1);
    assert_eq!(s.current().ok().unwrap().formula, "F b");
    assert!(s.set_formula("G c").ok().is_some());
    assert!(s.history().is_empty());
    assert_eq!(s.propositions(), ["c"]);
}

#[test]
fn unknown_and_repeated_names_are_ignored() {
    let mut s = Session::new();
    s.set_formula("F(a & F b)");
    let r = s.step(&["zzz", "a", "a", ""]).ok().unwrap();
    assert_eq!(r.formula, "F b");
    assert_eq!(s.history()[0].true_props, ["a"]);
}

#[test]
fn live_typing_never_exhausts_a_store() {
    // Each set_formula uses a fresh store, so typing 300 distinct names one after another works.
    let mut s = Session::new();
    for i in 0..300 {
        assert!(
            s.set_formula(&format!("F name{i}")).ok().is_some(),
            "at {i}"
        );
    }
    assert_eq!(s.propositions(), ["name299"]);
}

#[test]
fn too_many_propositions_is_a_parse_error() {
    let names: Vec<String> = (0..300).map(|i| format!("p{i}")).collect();
    let text = names.join(" | ");
    let e = analyze(&text).err().unwrap().error;
    assert!(e.message.contains("too many"), "{}", e.message);
}

#[test]
fn prefix_form_input_is_accepted() {
    let a = analyze(PRESETS[5].1).ok().unwrap();
    assert_eq!(
        a.report.formula,
        "F reach_redbox & (!check_letter_left U reach_bluebox)"
    );
}

#[test]
fn the_scenario_choices_are_every_scenario_once_with_its_own_label() {
    let choices = crate::presentation::scenario_choices();
    assert_eq!(choices.len(), siams_env::Scenario::ALL.len());
    for (choice, scenario) in choices.iter().zip(siams_env::Scenario::ALL) {
        assert_eq!(
            choice.name.parse::<siams_env::Scenario>().unwrap(),
            scenario
        );
    }
    let labels: std::collections::BTreeSet<_> = choices.iter().map(|c| c.label).collect();
    assert_eq!(
        labels.len(),
        choices.len(),
        "labels tell the scenarios apart"
    );
}

#[test]
fn the_pages_success_colours_are_the_figures() {
    let colours = crate::presentation::success_colours();
    assert_eq!(colours.ramp.len(), crate::presentation::SUCCESS_STEPS);
    assert_eq!(
        colours.ramp[0],
        siams_report::value_ramp(0.0).unwrap().hex()
    );
    assert_eq!(colours.ramp[255], "#fde725");
    assert_eq!(
        colours.ramp[128],
        siams_report::success_colour(Some(128.0 / 255.0))
            .unwrap()
            .hex()
    );
    assert_eq!(colours.untested, siams_report::UNTESTED.hex());
}
