//! The shape of the code, checked: no `use` cycle between the library's
//! top-level modules, short functions in the simulator, a thin `main.rs`.
//!
//! The module graph is read from the sources: module A depends on B when a
//! line of A's code (not a comment) names `crate::B`. Test modules
//! (`#[cfg(test)]` to the end of a file, and `tests.rs` files) may reach across.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// A file without its test module.
fn non_test(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    match text.find("#[cfg(test)]") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// The code of a file without its test module and its comments (a doc link
/// to another module is no dependency).
fn code(path: &Path) -> String {
    non_test(path).lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// Top-level module → the top-level modules it names.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = src();
    let mut modules: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for p in rust_files(&root) {
        let rel = p.strip_prefix(&root).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if top != "lib" && !p.ends_with("tests.rs") {
            modules.entry(top).or_default().push(p);
        }
    }
    let names: BTreeSet<String> = modules.keys().cloned().collect();
    modules
        .iter()
        .map(|(m, files)| {
            let mut deps = BTreeSet::new();
            for f in files {
                let text = code(f);
                for (i, _) in text.match_indices("crate::") {
                    let name: String =
                        text[i + 7..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    if names.contains(&name) && &name != m {
                        deps.insert(name);
                    }
                }
            }
            (m.clone(), deps)
        })
        .collect()
}

#[test]
fn the_top_level_modules_form_no_cycle() {
    let graph = module_graph();
    assert!(graph.len() > 10 && graph["sim"].contains("planner"), "the graph was read: {graph:?}");
    // Depth-first search for a back edge; report the cycle it closes.
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(m.to_string(), 1);
        path.push(m.to_string());
        for d in &graph[m] {
            match state.get(d.as_str()) {
                Some(1) => {
                    let start = path.iter().position(|p| p == d).unwrap();
                    let mut cycle = path[start..].to_vec();
                    cycle.push(d.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(d, graph, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        if !state.contains_key(m.as_str()) {
            if let Some(cycle) = visit(m, &graph, &mut state, &mut Vec::new()) {
                panic!("module cycle: {}", cycle.join(" → "));
            }
        }
    }
}

/// `(file, first line, lines)` of every function in `text`: from its `fn`
/// line to the closing brace at the same indentation.
fn function_lengths(file: &str, text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let body = l.trim_start();
        let indent = l.len() - body.len();
        let is_fn = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn "].iter().any(|p| body.starts_with(p));
        if !is_fn || body.ends_with(';') {
            continue;
        }
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(end) = lines[i + 1..].iter().position(|x| *x == close || x.starts_with(&format!("{close} "))) {
            out.push((file.to_string(), i + 1, end + 2));
        }
    }
    out
}

#[test]
fn no_function_in_the_simulator_is_longer_than_a_screen() {
    let mut all = Vec::new();
    for p in rust_files(&src().join("sim")) {
        all.extend(function_lengths(&p.display().to_string(), &non_test(&p)));
    }
    assert!(all.len() > 10, "functions were found: {all:?}");
    let long: Vec<_> = all.iter().filter(|(_, _, n)| *n > 80).collect();
    assert!(long.is_empty(), "functions over 80 lines in sim/: {long:?}");
}

#[test]
fn the_binary_main_is_argument_parsing_and_dispatch() {
    let main = Path::new(env!("CARGO_MANIFEST_DIR")).join("../silentrun-cli/src/main.rs");
    let n = std::fs::read_to_string(&main).unwrap().lines().count();
    assert!(n < 250, "{} has {n} lines", main.display());
}
