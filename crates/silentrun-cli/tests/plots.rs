//! `run --plots`, `compare --plots` and `silentrun plot DIR` as a user runs them.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn silentrun(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = silentrun(args);
    assert!(out.status.success(), "silentrun {args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn fails(args: &[&str]) -> String {
    let out = silentrun(args);
    assert!(!out.status.success(), "silentrun {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

/// The library's small test scenario (2 vehicles, 3 sensors, 1 obstacle, 1 h at 1 s, a uniform current).
fn small_scenario(dir: &Path) -> PathBuf {
    let text = include_str!("../../silentrun/tests/fixtures/small.toml");
    let p = dir.join("small.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn figures(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect()
}

#[test]
fn run_plots_then_plot_redraws_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = small_scenario(dir.path());
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    let stdout = ok(&["run", scenario.to_str().unwrap(), "--plots", "--out", o]);
    assert!(stdout.contains("figures in") && stdout.contains("paths.png"), "{stdout}");
    let first = figures(&out);
    let names: Vec<&str> = first.keys().map(String::as_str).collect();
    assert_eq!(names.len(), 16, "{names:?}");
    for n in ["currents_t1.00h.png", "potential_v0_t0.10h.svg", "energy_t1.00h.png", "surface_v0_t1.00h.png"] {
        assert!(first.contains_key(n), "{n} missing from {names:?}");
    }
    assert!(first.keys().all(|n| !n.starts_with('.')), "no temporary files are left: {names:?}");

    // The folder alone redraws the same files, byte for byte.
    std::fs::remove_dir_all(out.join("figures")).unwrap();
    let stdout = ok(&["plot", o]);
    assert!(stdout.contains("16 figures"), "{stdout}");
    let second = figures(&out);
    assert_eq!(first.keys().collect::<Vec<_>>(), second.keys().collect::<Vec<_>>());
    for (name, bytes) in &first {
        assert!(bytes == &second[name], "{name} differs between run --plots and plot");
    }

    // Selected kinds, times, vehicle and format.
    let stdout =
        ok(&["plot", o, "--kind", "potential,energy", "--times", "30min,900", "--vehicle", "1", "--format", "svg"]);
    for n in ["potential_v1_t0.50h.svg", "potential_v1_t0.25h.svg", "energy_t0.50h.svg", "energy_t0.25h.svg"] {
        assert!(stdout.contains(n), "{n} not written:\n{stdout}");
    }
    let e = fails(&["plot", o, "--vehicle", "7"]);
    assert!(e.contains("no vehicle 7"), "{e}");
    let e = fails(&["plot", o, "--kind", "heatmap"]);
    assert!(e.contains("--kind") && e.contains("unknown figure kind `heatmap`"), "{e}");
    let e = fails(&["plot", o, "--times", "soon"]);
    assert!(e.contains("--times"), "{e}");
    let e = fails(&["plot", o, "--kind", "compare"]);
    assert!(e.contains("compare.json"), "{e}");
}

#[test]
fn compare_plots_then_plot_redraws_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = small_scenario(dir.path());
    let out = dir.path().join("compare");
    let o = out.to_str().unwrap();
    ok(&["compare", scenario.to_str().unwrap(), "--runs", "2", "--jobs", "1", "--plots", "--replay", "--out", o]);
    let first = figures(&out);
    assert_eq!(first.keys().collect::<Vec<_>>(), ["compare.png", "compare.svg"]);
    std::fs::remove_dir_all(out.join("figures")).unwrap();
    ok(&["plot", o]);
    assert_eq!(figures(&out), first);
    // Run 0 of every strategy as a run folder, with its replay and figures, that `plot` redraws.
    for s in ["potential-field", "minimum-energy", "obstacle-avoidance", "guided"] {
        let run = out.join("runs").join(s);
        assert!(run.join("replay.html").is_file() && run.join("trajectories.csv").is_file(), "{s}");
        let drawn = figures(&run);
        assert_eq!(drawn.len(), 16, "{s}: {:?}", drawn.keys());
        std::fs::remove_dir_all(run.join("figures")).unwrap();
        let replay = std::fs::read(run.join("replay.html")).unwrap();
        std::fs::remove_file(run.join("replay.html")).unwrap();
        ok(&["plot", run.to_str().unwrap(), "--replay"]);
        assert_eq!(figures(&run), drawn, "{s}");
        assert!(std::fs::read(run.join("replay.html")).unwrap() == replay, "{s}: the replay redraws the same bytes");
    }
    let e = fails(&["plot", o, "--replay"]);
    assert!(e.contains("compare folder") && e.contains("runs/potential-field"), "{e}");
    let e = fails(&["plot", o, "--kind", "energy"]);
    assert!(e.contains("compare folder") && e.contains("run folder"), "{e}");
}

#[test]
fn plot_names_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let e = fails(&["plot", dir.path().join("nowhere").to_str().unwrap()]);
    assert!(e.contains("nowhere") && e.contains("no such folder"), "{e}");
    let e = fails(&["plot", dir.path().to_str().unwrap()]);
    assert!(e.contains("no manifest.json") && e.contains("not a complete"), "{e}");

    let scenario = small_scenario(dir.path());
    let out = dir.path().join("run");
    ok(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    std::fs::remove_file(out.join("trajectories.csv")).unwrap();
    let e = fails(&["plot", out.to_str().unwrap()]);
    assert!(e.contains("trajectories.csv is missing") && e.contains("run the command again"), "{e}");
}

/// On the default's currents (2019-01-01 from 06:00 UTC, changing in time), `plot --kind currents`
/// draws the field at each requested time: the title names the data time and the arrows differ.
#[test]
fn the_currents_figure_is_drawn_at_the_requested_times() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = common::short_scenario(dir.path());
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    ok(&["run", scenario.to_str().unwrap(), "--out", o]);
    let stdout = ok(&["plot", o, "--kind", "currents", "--times", "0h,30min", "--format", "svg"]);
    assert!(stdout.contains("2 figures"), "{stdout}");
    let f = figures(&out);
    let text = |name: &str| {
        String::from_utf8(f.get(name).unwrap_or_else(|| panic!("{name}: {:?}", f.keys())).clone()).unwrap()
    };
    let (a, b) = (text("currents_t0.00h.svg"), text("currents_t0.50h.svg"));
    assert!(a.contains("at t = 0.00 h (2019-01-01T06:00:00Z)"), "{}", &a[..a.len().min(3000)]);
    assert!(b.contains("at t = 0.50 h (2019-01-01T06:30:00Z)"), "{}", &b[..b.len().min(3000)]);
    // The arrows (and the shading) are those of each time: most lines differ.
    let differing = a.lines().zip(b.lines()).filter(|(x, y)| x != y).count();
    assert!(differing > a.lines().count() / 4, "{differing} of {} lines differ", a.lines().count());
}
