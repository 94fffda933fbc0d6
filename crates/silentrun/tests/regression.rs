//! Regression guard of the outputs' bytes: a small compare written as a
//! compare folder (with its figure), and run 0 of every strategy as a run
//! folder with all its figures and its replay, hashed file by file (SHA-256)
//! and compared with the list checked in at `tests/fixtures/regression.sha256`.
//!
//! This is a regression test, not a check of correctness: it fails on any
//! change of any byte. When a change is deliberate, regenerate the list with
//! `SILENTRUN_BLESS=1 cargo test -p silentrun --test regression` and say in
//! the commit why the outputs changed.

use sha2::{Digest, Sha256};
use silentrun::experiment::compare;
use silentrun::figures::{FIGURES_DIR, FigureOptions, render_compare, render_run, write_figures};
use silentrun::output::{CompareOutput, RunOutput, write_atomic};
use silentrun::registry::Registry;
use silentrun::replay::{ReplayOptions, replay_html};
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{TrajectoryLog, World, simulate};
use std::collections::BTreeMap;
use std::path::Path;

const FILE: &str = "small.toml";

/// Writes every output of the small compare under `dir`.
fn write_outputs(dir: &Path) {
    let spec = ScenarioSpec::from_toml_str(include_str!("fixtures/small.toml"), FILE).unwrap();
    let report = compare(&spec, FILE, 2, &|| {}).unwrap();
    let folder = CompareOutput::new(spec.clone(), report, None);
    folder.write(dir).unwrap();
    let opts = FigureOptions::default();
    write_figures(&dir.join(FIGURES_DIR), &render_compare(&folder, &opts).unwrap()).unwrap();
    for strategy in Registry::builtin().strategies() {
        let world = World::build(&resolve_named(&spec, 0, FILE).unwrap()).unwrap();
        let mut log = TrajectoryLog::default();
        let outcome = simulate(&world, strategy.as_ref(), 0, &mut log).unwrap();
        let run = RunOutput::from_simulation(world, strategy.clone(), &log.rows, &outcome, FILE, 0).unwrap();
        let out = dir.join("runs").join(strategy.name());
        run.write(&out).unwrap();
        write_figures(&out.join(FIGURES_DIR), &render_run(&run, &opts).unwrap()).unwrap();
        let html = replay_html(&run.world, &run.rows(), &outcome, &ReplayOptions::default()).unwrap();
        write_atomic(&out.join("replay.html"), html.as_bytes()).unwrap();
    }
}

/// Relative path → SHA-256 of every file under `dir`.
fn digests(dir: &Path, base: &Path, out: &mut BTreeMap<String, String>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            digests(&p, base, out);
        } else {
            let hash = Sha256::digest(std::fs::read(&p).unwrap());
            let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
            out.insert(p.strip_prefix(base).unwrap().display().to_string(), hex);
        }
    }
}

#[test]
fn the_outputs_of_a_small_compare_are_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    write_outputs(dir.path());
    let mut now = BTreeMap::new();
    digests(dir.path(), dir.path(), &mut now);
    assert!(now.len() > 60, "{} files written", now.len());
    let list = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/regression.sha256");
    if std::env::var_os("SILENTRUN_BLESS").is_some() {
        let text: String = now.iter().map(|(p, h)| format!("{h}  {p}\n")).collect();
        std::fs::write(&list, text).unwrap();
        return;
    }
    let saved: BTreeMap<String, String> = std::fs::read_to_string(&list)
        .expect("tests/fixtures/regression.sha256 (create it with SILENTRUN_BLESS=1)")
        .lines()
        .filter_map(|l| l.split_once("  ").map(|(h, p)| (p.to_string(), h.to_string())))
        .collect();
    let mut changes = Vec::new();
    for (p, h) in &now {
        match saved.get(p) {
            None => changes.push(format!("new file {p}")),
            Some(s) if s != h => changes.push(format!("changed {p}")),
            _ => {}
        }
    }
    changes.extend(saved.keys().filter(|p| !now.contains_key(*p)).map(|p| format!("no longer written: {p}")));
    assert!(
        changes.is_empty(),
        "the outputs changed ({} files):\n  {}\nIf deliberate: SILENTRUN_BLESS=1 cargo test -p silentrun --test regression",
        changes.len(),
        changes.join("\n  ")
    );
}
