//! ARCHITECTURE.md's crate table against the manifests: for every row whose package is in this
//! workspace, the internal crates its "depends on" column names are exactly those the package
//! depends on (normal, dev and build dependencies, from `cargo metadata`). A dependency added or
//! dropped without the map changing fails here.

mod common;

use std::collections::{BTreeMap, BTreeSet};

/// The workspace's packages by name, each with the internal packages it depends on.
fn workspace_graph() -> BTreeMap<String, BTreeSet<String>> {
    let packages = common::workspace_packages();
    let names: BTreeSet<String> = packages
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_owned())
        .collect();
    packages
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d["name"].as_str().unwrap().to_owned())
                .filter(|d| names.contains(d))
                .collect();
            (p["name"].as_str().unwrap().to_owned(), deps)
        })
        .collect()
}

/// A crate's name in the table's "depends on" column: `siams-ltl` is `ltl`.
fn short(package: &str) -> &str {
    package.strip_prefix("siams-").unwrap_or(package)
}

/// The crate table's rows: (package column, depends-on column).
fn table_rows(text: &str) -> Vec<(String, String)> {
    let start = text
        .find("| folder | package | owns | depends on |")
        .expect("ARCHITECTURE.md has the crate table");
    text[start..]
        .lines()
        .skip(2)
        .take_while(|line| line.starts_with('|'))
        .map(|line| {
            let cells: Vec<&str> = line.trim_matches('|').split(" | ").collect();
            assert_eq!(cells.len(), 4, "a row of four cells: {line}");
            (cells[1].trim().to_owned(), cells[3].trim().to_owned())
        })
        .collect()
}

/// The package a row's package cell names (`siams-cli (bin `siams`)`, ``root package `siams` ``),
/// if it is one of the workspace's.
fn row_package<'a>(
    cell: &str,
    graph: &'a BTreeMap<String, BTreeSet<String>>,
) -> Option<&'a String> {
    let words: Vec<&str> = cell
        .split(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
        .filter(|w| !w.is_empty())
        .collect();
    let first = if cell.starts_with("root package") {
        words.get(2)
    } else {
        words.first()
    };
    first.and_then(|name| graph.keys().find(|k| k.as_str() == *name))
}

#[test]
fn the_crate_table_names_each_packages_internal_dependencies() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ARCHITECTURE.md")).unwrap();
    let graph = workspace_graph();
    let internal: BTreeSet<&str> = graph.keys().map(|k| short(k)).collect();
    let mut seen = BTreeSet::new();
    for (package_cell, depends) in table_rows(&text) {
        let Some(package) = row_package(&package_cell, &graph) else {
            continue;
        };
        let named: BTreeSet<&str> = depends
            .split(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
            .filter(|w| internal.contains(w))
            .collect();
        let actual: BTreeSet<&str> = graph[package].iter().map(|d| short(d)).collect();
        assert_eq!(
            named, actual,
            "ARCHITECTURE.md's row for {package} names {named:?}; its manifest has {actual:?}"
        );
        seen.insert(package.clone());
    }
    let missing: Vec<&String> = graph.keys().filter(|k| !seen.contains(*k)).collect();
    assert!(missing.is_empty(), "packages without a row: {missing:?}");
}
