//! No cycle among a crate's modules: for every package of the workspace, the graph whose
//! nodes are the crate root's modules (a module's submodules folded into it) and whose edges
//! are the `crate::…` paths a module's files name has no cycle. A name re-exported at the
//! crate root (`pub use trainer::Trainer;`) counts as the module that defines it. A cycle
//! fails here with the modules that form it, so a change that ties two modules together has to
//! untie them (a shared item in a module of its own) instead.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Each workspace package's name and its `src` folder.
fn package_sources() -> Vec<(String, PathBuf)> {
    common::workspace_packages()
        .iter()
        .map(|p| {
            let manifest = PathBuf::from(p["manifest_path"].as_str().unwrap());
            let src = manifest.parent().unwrap().join("src");
            (p["name"].as_str().unwrap().to_owned(), src)
        })
        .filter(|(_, src)| src.is_dir())
        .collect()
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// `text` without its `//` comments (doc comments included: an intra-doc link is no
/// dependency).
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|line| line.find("//").map_or(line, |i| &line[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The identifiers in `text`.
fn identifiers(text: &str) -> Vec<&str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| w.starts_with(|c: char| c.is_alphabetic() || c == '_'))
        .collect()
}

/// The names each `crate::` path in `text` starts with, and every name inside a
/// `crate::{…}` group.
fn crate_paths(text: &str) -> Vec<&str> {
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        let preceded_by_word = rest[..i]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_');
        rest = &rest[i + "crate::".len()..];
        if preceded_by_word {
            continue; // `siams_crate::…` or similar: not this crate
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let end = group
                .char_indices()
                .find(|&(_, c)| {
                    depth += match c {
                        '{' => 1,
                        '}' => -1,
                        _ => 0,
                    };
                    depth == 0
                })
                .map_or(group.len(), |(k, _)| k);
            names.extend(identifiers(&group[..end]));
        } else if let Some(name) = identifiers(rest).first() {
            names.push(name);
        }
    }
    names
}

/// The crate root's modules (files `NAME.rs` and folders `NAME/` beside the root), each with
/// its files.
fn modules(src: &Path) -> BTreeMap<String, Vec<PathBuf>> {
    let mut modules: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for file in rust_files(src) {
        let relative = file.strip_prefix(src).unwrap();
        let first = relative
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let name = first.trim_end_matches(".rs").to_owned();
        if relative.components().count() == 1 && (name == "lib" || name == "main") {
            continue;
        }
        modules.entry(name).or_default().push(file);
    }
    modules
}

/// The names the crate root re-exports, each with the module it comes from
/// (`pub use eval::{EvalConfig, evaluate};`).
fn re_exports(root: &str, modules: &BTreeMap<String, Vec<PathBuf>>) -> BTreeMap<String, String> {
    let mut names = BTreeMap::new();
    for statement in without_comments(root).split(';') {
        let statement = statement.trim();
        let Some(path) = statement
            .strip_prefix("pub use ")
            .or_else(|| statement.strip_prefix("pub(crate) use "))
        else {
            continue;
        };
        let words = identifiers(path);
        if let Some((&module, items)) = words.split_first()
            && modules.contains_key(module)
        {
            for &item in items {
                names
                    .entry(item.to_owned())
                    .or_insert_with(|| module.to_owned());
            }
        }
    }
    names
}

/// The module graph of the crate in `src`: each module with the modules it names.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let modules = modules(src);
    let root = ["lib.rs", "main.rs"]
        .iter()
        .filter_map(|f| fs::read_to_string(src.join(f)).ok())
        .collect::<Vec<_>>()
        .join("\n");
    let exported = re_exports(&root, &modules);
    modules
        .iter()
        .map(|(name, files)| {
            let mut named = BTreeSet::new();
            for file in files {
                let text = without_comments(&fs::read_to_string(file).unwrap());
                for word in crate_paths(&text) {
                    let target = if modules.contains_key(word) {
                        Some(word.to_owned())
                    } else {
                        exported.get(word).cloned()
                    };
                    named.extend(target.filter(|t| t != name));
                }
            }
            (name.clone(), named)
        })
        .collect()
}

/// A cycle of `graph` as the modules along it (first repeated last), if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    /// Depth-first search from `node`; `path` holds the modules on the current path.
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_owned());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_owned());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

#[test]
fn no_crate_has_a_cycle_among_its_modules() {
    let mut cycles = Vec::new();
    for (package, src) in package_sources() {
        if let Some(cycle) = find_cycle(&module_graph(&src)) {
            cycles.push(format!("{package}: {}", cycle.join(" → ")));
        }
    }
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_graph_sees_paths_groups_and_re_exports() {
    let text = "use crate::{a::X, b};\nfn f() { crate::c::g(); other_crate::d(); }";
    assert_eq!(crate_paths(text), ["a", "X", "b", "c"]);
    let modules: BTreeMap<String, Vec<PathBuf>> = [("eval", vec![]), ("trainer", vec![])]
        .map(|(m, f)| (m.to_owned(), f))
        .into();
    let exported = re_exports(
        "pub use eval::{EvalConfig, evaluate};\npub use trainer::Trainer;",
        &modules,
    );
    assert_eq!(exported["evaluate"], "eval");
    assert_eq!(exported["Trainer"], "trainer");
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .map(|(m, to)| (m.to_owned(), to.into_iter().map(str::to_owned).collect()))
    .into();
    assert_eq!(find_cycle(&graph).unwrap(), ["a", "b", "c", "a"]);
    let mut acyclic = graph.clone();
    acyclic.get_mut("c").unwrap().clear();
    assert_eq!(find_cycle(&acyclic), None);
}
