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
            .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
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
                // The target is filled only by the rename that completes a compare: a
                // filled one finished in the moment before the kill (its exit came later).
                if std::fs::read_dir(&target).is_ok_and(|mut d| d.next().is_some()) {
                    std::fs::remove_dir_all(&target).unwrap();
                } else {
                    kills += 1;
                }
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
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(["compare", s, "--runs", "20", "--out", other.to_str().unwrap()])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(duration.mul_f64(0.5));
    child.kill().ok();
    child.wait().unwrap();
    // Finished before the kill (the target is only filled, by a rename, once the
    // compare is complete): nothing was left to resume.
    let finished = std::fs::read_dir(&other).is_ok_and(|mut d| d.next().is_some());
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
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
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

/// Waits (at most two minutes) until `ready()` holds; false if the child exits first.
fn wait_for(child: &mut std::process::Child, ready: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if ready() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

fn interrupt(child: &std::process::Child) {
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: sends a signal to our own child process; no memory is touched.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
}

#[test]
fn ctrl_c_keeps_what_resume_finishes_and_removes_what_it_cannot() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let whole = dir.path().join("whole");
    ok(&["compare", s, "--runs", "20", "--optimal", "--out", whole.to_str().unwrap()]);

    // A compare interrupted once some simulations are kept: status 130, the user told how to
    // resume, the kept work resumed to the bytes of an uninterrupted compare.
    let target = dir.path().join("stopped");
    let progress = dir.path().join(".stopped.partial").join("progress");
    let mut child = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(["compare", s, "--runs", "20", "--optimal", "--out", target.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let kept = || std::fs::read_dir(&progress).map(|d| d.count() >= 3).unwrap_or(false);
    assert!(wait_for(&mut child, kept), "the compare finished before it kept three files");
    interrupt(&child);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted") && err.contains("--resume"), "{err}");
    assert!(!target.exists(), "an interrupted compare wrote its target");
    assert_eq!(leftovers(dir.path(), &["short.toml", "whole"]), vec![".stopped.partial".to_string()]);
    ok(&["compare", s, "--runs", "20", "--optimal", "--resume", "--out", target.to_str().unwrap()]);
    assert_eq!(contents(&whole), contents(&target), "the resumed folder differs from an uninterrupted one");
    assert_eq!(leftovers(dir.path(), &["short.toml", "whole", "stopped"]), Vec::<String>::new());

    // A command that cannot resume leaves nothing behind.
    let target = dir.path().join("optimal");
    let stage = dir.path().join(".optimal.partial");
    let mut child = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(["optimal", "--out", target.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for(&mut child, || stage.exists()), "optimal finished before it started writing");
    interrupt(&child);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("nothing was written"), "{err}");
    assert_eq!(leftovers(dir.path(), &["short.toml", "whole", "stopped"]), Vec::<String>::new());
}

#[test]
fn progress_goes_to_stderr_and_quiet_silences_it() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let shown = silentrun(&["compare", s, "--runs", "2", "--out", dir.path().join("a").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&shown.stderr);
    assert!(shown.status.success() && err.contains("silentrun compare: 8 simulations"), "{err}");
    let quiet = silentrun(&["compare", s, "--runs", "2", "--quiet", "--out", dir.path().join("b").to_str().unwrap()]);
    assert!(quiet.status.success());
    assert_eq!(String::from_utf8_lossy(&quiet.stderr), "", "--quiet printed progress");
    // Progress never changes the results.
    assert_eq!(contents(&dir.path().join("a")), contents(&dir.path().join("b")));
}

#[test]
fn a_command_that_fails_leaves_nothing_beside_its_target() {
    let dir = tempfile::tempdir().unwrap();
    // Valid TOML, but data times that do not cover [t0, tf]: refused once the output is staged.
    let text = silentrun::scenario::DEFAULT_SCENARIO_TOML.replace("end_s = 21600.0", "end_s = 172800.0");
    let scenario = dir.path().join("late.toml");
    std::fs::write(&scenario, text).unwrap();
    let s = scenario.to_str().unwrap();
    for (command, out) in [("run", "r"), ("compare", "c"), ("optimal", "o")] {
        let target = dir.path().join(out);
        let err = fails(&[command, s, "--out", target.to_str().unwrap()]);
        assert!(err.contains("late.toml"), "{command}: {err}");
        assert_eq!(leftovers(dir.path(), &["late.toml"]), Vec::<String>::new(), "{command}: {err}");
    }
}
