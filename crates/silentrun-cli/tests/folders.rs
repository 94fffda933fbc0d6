//! Output folders that cannot lie: written whole, locked, resumable after SIGKILL,
//! refused by every reader when incomplete.

mod common;
use common::{short_scenario, silentrun};

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn ok(args: &[&str]) {
    let out = silentrun(args);
    assert!(out.status.success(), "silentrun {args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

fn fails(args: &[&str]) -> String {
    let out = silentrun(args);
    assert!(!out.status.success(), "silentrun {args:?} should have failed");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Every file under `dir` with its bytes, relative paths sorted.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let files = silentrun::output::list_files(dir, &|_| false).unwrap();
    files.into_iter().map(|f| (f.clone(), std::fs::read(dir.join(&f)).unwrap())).collect()
}

/// Names in `dir` that are not `keep`: leftovers of a writer (staging, lock, temporary files).
fn leftovers(dir: &Path, keep: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect();
    names.sort();
    names
}

#[test]
fn a_killed_compare_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let whole = dir.path().join("whole");
    let started = Instant::now();
    ok(&["compare", s, "--runs", "20", "--out", whole.to_str().unwrap()]);
    let duration = started.elapsed();

    // Kill at moments drawn uniformly over the uninterrupted duration (a fixed generator: the
    // moments are not chosen by hand), resuming each time, until it completes.
    let target = dir.path().join("killed");
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut kills = 0;
    for _ in 0..40 {
        if kills >= 6 {
            break;
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_silentrun"))
            .args(["compare", s, "--runs", "20", "--resume", "--out", target.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(duration.mul_f64(0.05 + 0.9 * uniform()));
        match child.try_wait().unwrap() {
            Some(status) => {
                assert!(status.success(), "an attempt failed");
                // Finished before the kill: start over to try another moment.
                std::fs::remove_dir_all(&target).unwrap();
            }
            None => {
                child.kill().unwrap(); // SIGKILL
                child.wait().unwrap();
                kills += 1;
            }
        }
    }
    assert!(kills >= 5, "only {kills} attempts were killed before they finished");
    // Nothing was written into the target by a killed attempt.
    assert!(!target.exists() || std::fs::read_dir(&target).unwrap().next().is_none());
    ok(&["compare", s, "--runs", "20", "--resume", "--out", target.to_str().unwrap()]);
    assert_eq!(contents(&whole), contents(&target), "the resumed folder differs from an uninterrupted one");
    assert_eq!(leftovers(dir.path(), &["short.toml", "whole", "killed"]), Vec::<String>::new());
    let tmp: Vec<_> = contents(&target).into_iter().map(|(f, _)| f).filter(|f| f.contains(".tmp")).collect();
    assert!(tmp.is_empty(), "temporary files left: {tmp:?}");

    // A resume of another experiment is refused, not mixed in.
    let other = dir.path().join("other");
    let mut child = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .args(["compare", s, "--runs", "20", "--out", other.to_str().unwrap()])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(duration.mul_f64(0.5));
    let finished = child.try_wait().unwrap().is_some();
    child.kill().ok();
    child.wait().unwrap();
    if !finished {
        let err = fails(&["compare", s, "--runs", "20", "--seed", "9", "--resume", "--out", other.to_str().unwrap()]);
        assert!(err.contains("different experiment"), "{err}");
    }
}

#[test]
fn an_existing_folder_is_refused_or_replaced_whole_and_two_writers_never_mix() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    ok(&["run", s, "--out", o, "--replay"]);
    assert!(out.join("replay.html").is_file());
    let err = fails(&["run", s, "--out", o]);
    assert!(err.contains("not empty") && err.contains("--force"), "{err}");
    // --force replaces it whole: the replay of the earlier run is gone.
    ok(&["run", s, "--out", o, "--force", "--seed", "2"]);
    assert!(!out.join("replay.html").exists(), "a stale file of the earlier run survived");
    assert!(out.join("manifest.json").is_file());

    // Two writers of one folder: the second is refused while the first holds it.
    let target = dir.path().join("cmp");
    let t = target.to_str().unwrap();
    let mut first = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .args(["compare", s, "--runs", "20", "--out", t])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let lock = dir.path().join(".cmp.lock");
    let waited = Instant::now();
    while !lock.exists() && waited.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = silentrun(&["compare", s, "--runs", "3", "--force", "--out", t]);
    let first_ok = first.wait().unwrap().success();
    assert!(first_ok, "the first writer failed");
    if !second.status.success() {
        let err = String::from_utf8_lossy(&second.stderr);
        assert!(err.contains("another silentrun command is writing"), "{err}");
    }
    // Whichever order they ran in, the folder is one whole compare, never a mix.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(target.join("compare.json")).unwrap()).unwrap();
    let runs = report["runs"].as_u64().unwrap() as usize;
    let scenarios = std::fs::read_dir(target.join("scenarios")).unwrap().count();
    assert_eq!(scenarios, runs, "the folder mixes two compares");
}

#[test]
fn readers_refuse_a_folder_cut_short() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    ok(&["run", scenario.to_str().unwrap(), "--out", o]);
    let csv = out.join("trajectories.csv");
    let text = std::fs::read(&csv).unwrap();
    std::fs::write(&csv, &text[..text.len() / 2]).unwrap();
    let err = fails(&["plot", o]);
    assert!(err.contains("trajectories.csv is") && err.contains("its manifest says"), "{err}");
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    let err = fails(&["plot", o]);
    assert!(err.contains("no manifest.json"), "{err}");
}
