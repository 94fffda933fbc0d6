//! The `silentrun` command as a user runs it.

mod common;
use common::{short_scenario, silentrun};

use std::path::{Path, PathBuf};
use std::process::Command;

fn ok(args: &[&str]) -> String {
    let out = silentrun(args);
    assert!(out.status.success(), "silentrun {args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Runs the independent check on a run folder: (passed, its output).
fn verify(dir: &Path) -> (bool, String) {
    let v = Command::new("python3")
        .arg(repo_root().join("scripts/verify_metrics.py"))
        .arg(dir)
        .output()
        .expect("python3 is needed to run scripts/verify_metrics.py (the independent check)");
    (v.status.success(), format!("{}{}", String::from_utf8_lossy(&v.stdout), String::from_utf8_lossy(&v.stderr)))
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn run_writes_every_output_and_an_independent_script_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let stdout = ok(&["run", "--out", out.to_str().unwrap()]);
    assert!(stdout.contains("exposure per vehicle"), "{stdout}");
    for f in ["trajectories.csv", "sensors.csv", "obstacles.csv", "metrics.json", "scenario.resolved.toml"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let header = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    assert!(header.starts_with(silentrun::output::csv_rows::TRAJECTORY_HEADER));
    let (agree, text) = verify(&out);
    assert!(agree && text.contains("all metrics agree"), "{text}");

    // The resolved scenario reruns the same simulation, byte for byte.
    let again = dir.path().join("again");
    ok(&["run", out.join("scenario.resolved.toml").to_str().unwrap(), "--out", again.to_str().unwrap()]);
    for f in ["trajectories.csv", "sensors.csv", "obstacles.csv"] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(again.join(f)).unwrap(), "{f}");
    }
}

/// `compare --optimal` solves its references in parallel over runs and
/// vehicles (with the free-end tables and any re-solve at h/2 in the same
/// sweep): the folder is the same bytes on 1 thread and on 2.
#[test]
fn compare_optimal_same_bytes_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let common = ["--runs", "3", "--seed", "4", "--strategies", "potential-field,guided", "--optimal", "--quiet"];
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (jobs, out) in [("1", &a), ("2", &b)] {
        let mut args = vec!["compare", s, "--jobs", jobs, "--out", out.to_str().unwrap()];
        args.extend(common);
        ok(&args);
    }
    for f in ["compare.json", "compare.md", "optimal.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn same_seed_same_bytes_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let s = scenario.to_str().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    ok(&["compare", s, "--runs", "4", "--seed", "9", "--jobs", "1", "--out", a.to_str().unwrap()]);
    ok(&["compare", s, "--runs", "4", "--seed", "9", "--jobs", "2", "--out", b.to_str().unwrap()]);
    assert_eq!(std::fs::read(a.join("compare.json")).unwrap(), std::fs::read(b.join("compare.json")).unwrap());
    assert_eq!(std::fs::read(a.join("compare.md")).unwrap(), std::fs::read(b.join("compare.md")).unwrap());
    for r in 0..4 {
        let name = format!("scenarios/run-{r:03}.resolved.toml");
        assert_eq!(std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap(), "{name}");
    }
    // compare's run 2 replays with `run --run-index 2` on its resolved scenario.
    let replay = dir.path().join("replay");
    let run2 = a.join("scenarios/run-002.resolved.toml");
    let r2 = run2.to_str().unwrap();
    ok(&["run", r2, "--run-index", "2", "--strategy", "minimum-energy", "--out", replay.to_str().unwrap()]);
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("compare.json")).unwrap()).unwrap();
    let metrics: serde_json::Value =
        serde_json::from_slice(&std::fs::read(replay.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(report["per_run"][2]["outcomes"][1]["fleet"], metrics["fleet"]);
    let (a, b) = (dir.path().join("run-a"), dir.path().join("run-b"));
    ok(&["run", s, "--seed", "9", "--out", a.to_str().unwrap()]);
    ok(&["run", s, "--seed", "9", "--out", b.to_str().unwrap()]);
    assert_eq!(std::fs::read(a.join("metrics.json")).unwrap(), std::fs::read(b.join("metrics.json")).unwrap());
    // A different seed draws a different scenario.
    ok(&["run", s, "--seed", "10", "--force", "--out", b.to_str().unwrap()]);
    assert_ne!(std::fs::read(a.join("metrics.json")).unwrap(), std::fs::read(b.join("metrics.json")).unwrap());
}

#[test]
fn bad_scenario_fails_clearly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[region]\nwidth_km = 10.0\nheight_km = 10.0\n[time]\nend_s = -5.0\n[[vehicles.list]]\nstart_km = [1.0, 1.0]\ngoal_km = [2.0, 2.0]\n").unwrap();
    let out_dir = dir.path().join("out");
    let out = silentrun(&["run", bad.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml") && err.contains("time.end_s"), "{err}");
    assert!(!out_dir.exists(), "no output folder for a rejected scenario");

    let missing = silentrun(&["compare", "/no/such/scenario.toml"]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/no/such/scenario.toml"));
}

#[test]
fn scenario_command_writes_an_editable_default_and_keeps_existing_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("my.toml");
    ok(&["scenario", "--out", p.to_str().unwrap()]);
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("# silentrun scenario") && text.contains("width_km = 90.0"));
    std::fs::write(&p, "mine").unwrap();
    let refused = silentrun(&["scenario", "--out", p.to_str().unwrap()]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "mine", "an existing file is never overwritten silently");
    ok(&["scenario", "--out", p.to_str().unwrap(), "--force"]);
    assert_eq!(std::fs::read_to_string(&p).unwrap(), text);
    assert_eq!(ok(&["scenario"]), text);
}

#[test]
fn help_shows_examples() {
    for cmd in ["run", "compare", "scenario", "bench"] {
        let help = ok(&[cmd, "--help"]);
        assert!(help.contains("Example"), "{cmd}: {help}");
    }
}

#[test]
fn bench_times_the_references_and_names_its_suites() {
    let out = ok(&["bench", "--suite", "references", "--runs", "1", "--repeat", "1", "--jobs", "1", "--quiet"]);
    assert!(out.contains("runs 0..1 (5 vehicles") && out.contains("labels expanded at h"), "{out}");
    // Every vehicle of run 0 has its optimum: the labels and the exposure summed over them are positive.
    let number_after = |key: &str| -> f64 {
        let rest = &out[out.find(key).unwrap_or_else(|| panic!("{key} in {out}")) + key.len()..];
        rest.split_whitespace().next().unwrap().trim_matches(|c: char| !c.is_ascii_digit() && c != '.').parse().unwrap()
    };
    assert!(number_after("labels expanded at h:") > 0.0, "{out}");
    assert!(number_after("exposure summed over the optima:") > 0.0, "{out}");
    let unknown = silentrun(&["bench", "--suite", "nope"]);
    assert!(!unknown.status.success());
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("references"), "the error lists the suites");
}

/// The REMUS 100 suite ends with the dynamics' cost as a ratio to kinematic
/// vehicles on the same compare (one timed in turn with the other).
#[test]
fn bench_remus_reports_its_ratio_to_kinematic_vehicles() {
    let out = ok(&["bench", "--suite", "remus", "--runs", "1", "--repeat", "1", "--jobs", "1", "--quiet"]);
    let key = "REMUS 100 / kinematic ";
    let rest = &out[out.find(key).unwrap_or_else(|| panic!("{key} in {out}")) + key.len()..];
    let ratio: f64 = rest.split('×').next().unwrap().trim().parse().unwrap_or_else(|e| panic!("{e}: {out}"));
    // REMUS 100 integrates 40 model evaluations a step where the kinematic model takes one arc.
    assert!(ratio.is_finite() && ratio > 1.0, "{out}");
}

#[test]
fn sweep_writes_the_grid_the_csv_and_the_pareto_figure() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let out = dir.path().join("sweep");
    let stdout = ok(&[
        "sweep",
        scenario.to_str().unwrap(),
        "--set",
        "planner.w_exposure=300,1000",
        "--set",
        "planner.goal_gain=lin:0.5:1:2",
        "--runs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.contains("4 points"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("point,strategy,arrival_rate,"), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + 4 * 2, "4 points × 2 strategies:\n{csv}");
    assert!(lines.iter().any(|l| l.contains("planner.w_exposure=1000;planner.goal_gain=0.5,potential-field")));
    let front = lines[1..].iter().filter(|l| l.contains(",potential-field,") && l.ends_with(",1")).count();
    assert!(front >= 1, "at least one point is on the front:\n{csv}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(report["points"].as_array().unwrap().len(), 4);
    for ext in ["png", "svg"] {
        assert!(out.join("figures").join(format!("sweep.{ext}")).is_file());
    }
    // A path that names no field is refused before anything runs.
    let bad = silentrun(&[
        "sweep",
        scenario.to_str().unwrap(),
        "--set",
        "planner.w_typo=1,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("w_typo"));
}

#[test]
fn paper_terms_switch_every_addition_off_and_the_folder_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let out = dir.path().join("paper");
    let args = ["compare", scenario.to_str().unwrap(), "--runs", "1", "--strategies", "potential-field"];
    ok(&[&args[..], &["--paper-terms", "--out", out.to_str().unwrap()]].concat());
    // The scenario the compare drew from is the paper's method: a rerun of it is the same experiment.
    let drawn = silentrun::scenario::ScenarioSpec::load(&out.join("scenario.toml")).unwrap();
    assert_eq!(drawn.planner.potential_field, silentrun::planner::PotentialFieldSpec::PAPER);
    assert_eq!(drawn.planner.local_minima.escape, silentrun::planner::local_minima::EscapeMode::RandomWalk);
    // Without the flag the additions stay on.
    let with = dir.path().join("with");
    ok(&[&args[..], &["--out", with.to_str().unwrap()]].concat());
    let drawn = silentrun::scenario::ScenarioSpec::load(&with.join("scenario.toml")).unwrap();
    assert_ne!(drawn.planner.potential_field, silentrun::planner::PotentialFieldSpec::PAPER);
}

#[test]
fn the_independent_check_agrees_on_remus_runs_and_fails_on_a_tampered_metric() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let out = dir.path().join("remus");
    ok(&["run", scenario.to_str().unwrap(), "--vehicle", "remus100", "--out", out.to_str().unwrap()]);
    let (agree, text) = verify(&out);
    assert!(agree && text.contains("all metrics agree"), "{text}");
    // One power figure changed in its 7th significant digit is a failure.
    let path = out.join("metrics.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let p = &mut m["vehicles"][0]["power_m2_per_s"];
    *p = serde_json::json!(p.as_f64().unwrap() * (1.0 + 1e-5));
    std::fs::write(&path, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let (agree, text) = verify(&out);
    assert!(!agree, "a tampered power must fail the check:\n{text}");
}

#[test]
fn impossible_requests_are_refused_with_the_estimate_and_the_fix() {
    // A grid of 90 km x 82.5 km at 1 mm would need petabytes: refused before allocating.
    let dir = tempfile::tempdir().unwrap();
    let out = silentrun(&["breach", "--resolution-m", "0.001", "--out", dir.path().join("b").to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--resolution-m") && err.contains("4.0 GiB") && err.contains("nodes"), "{err}");
    assert!(err.contains("give --resolution-m >="), "{err}");
    let out = silentrun(&["optimal", "--resolution-m", "0.01", "--out", dir.path().join("o").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("4.0 GiB"), "{}", String::from_utf8_lossy(&out.stderr));
    // The REMUS 100 manoeuvres: a sub-step past the stability limit, a speed past the top speed.
    for (flag, value, needle) in [
        ("--sub-step", "0.3", "stability limit"),
        ("--speed", "1000", "top speed"),
        ("--rpm", "1e9", "propeller limit"),
    ] {
        let out = silentrun(&["vehicle", flag, value]);
        assert!(!out.status.success(), "{flag} {value} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag) && err.contains(needle) && err.contains("give e.g."), "{err}");
    }
    // Each strategy once.
    let out = silentrun(&["compare", "--runs", "1", "--strategies", "guided,guided"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("listed twice"));
}

#[test]
fn a_network_with_tidal_inputs_runs_and_the_independent_check_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_scenario(dir.path());
    let text = std::fs::read_to_string(&scenario).unwrap();
    let text: Vec<String> =
        text.lines()
            .map(|l| {
                if l.starts_with("model = ") {
                    "model = \"network\"\ntidal_inputs = true".into()
                } else {
                    l.to_string()
                }
            })
            .collect();
    assert!(text.iter().any(|l| l.contains("tidal_inputs")), "the default names its current model");
    let text = text.join("\n") + "\n";
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("tidal");
    let stdout = ok(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(stdout.contains("and tidal inputs (M2, K1)"), "{stdout}");
    let currents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("currents.json")).unwrap()).unwrap();
    assert_eq!(currents["model"], "network");
    assert_eq!(currents["tidal_periods_s"].as_array().map(Vec::len), Some(2), "{currents}");
    assert_eq!(currents["network"]["n_in"], 7);
    let (agree, text) = verify(&out);
    assert!(agree && text.contains("all metrics agree"), "{text}");
}

#[test]
fn completions_cover_every_command_for_every_shell() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let script = ok(&["completions", shell]);
        for command in ["compare", "optimal", "breach", "sweep", "merge", "currents", "schema", "man"] {
            assert!(script.contains(command), "{shell} completions lack `{command}`");
        }
        // fish spells options `-l runs`, the others `--runs`.
        assert!(script.contains("runs") && script.contains("seed"), "{shell} completions lack compare's options");
    }
    let refused = silentrun(&["completions", "tcsh"]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("bash"), "the error lists the shells");
}

#[test]
fn man_pages_describe_every_command_and_keep_existing_pages() {
    let page = ok(&["man"]);
    assert!(page.contains(".TH silentrun 1"), "{page}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("man1");
    let o = out.to_str().unwrap();
    ok(&["man", "--out", o]);
    for name in ["silentrun", "silentrun-run", "silentrun-compare", "silentrun-currents-fit", "silentrun-schema"] {
        let text =
            std::fs::read_to_string(out.join(format!("{name}.1"))).unwrap_or_else(|_| panic!("{name}.1 missing"));
        assert!(text.contains(&format!(".TH {name} 1")), "{name}.1 is not its page");
    }
    let compare = std::fs::read_to_string(out.join("silentrun-compare.1")).unwrap();
    assert!(compare.contains("runs") && compare.contains("optimal"), "compare's options are documented");
    std::fs::write(out.join("silentrun-run.1"), "mine").unwrap();
    let again = silentrun(&["man", "--out", o]);
    assert!(!again.status.success(), "an existing page is replaced only with --force");
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(out.join("silentrun-run.1")).unwrap(), "mine");
    ok(&["man", "--out", o, "--force"]);
    assert!(std::fs::read_to_string(out.join("silentrun-run.1")).unwrap().contains(".TH silentrun-run 1"));
}

/// Runs `silentrun args` with the environment `env` (a name with None is removed).
fn run_with(args: &[&str], env: &[(&str, Option<&Path>)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_silentrun"));
    for (name, value) in env {
        match value {
            Some(v) => c.env(name, v),
            None => c.env_remove(name),
        };
    }
    let out = c.args(args).output().expect("the binary runs");
    assert!(out.status.success(), "silentrun {args:?} failed:\n{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The currents cache: a cold run stores the prepared grid, a warm run reads it, and both give
/// the bytes of a run that prepares afresh (`--no-cache`), printed notes included.
#[test]
fn a_warm_currents_cache_gives_the_same_bytes_as_no_cache() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let env = [("SILENTRUN_CACHE_DIR", Some(cache.as_path())), ("SILENTRUN_NO_CACHE", None)];
    let folder = |name: &str| dir.path().join(name);
    let fresh = run_with(&["run", "--quiet", "--no-cache", "--out", folder("fresh").to_str().unwrap()], &env);
    assert!(!cache.exists(), "--no-cache keeps nothing");
    let cold = run_with(&["run", "--quiet", "--out", folder("cold").to_str().unwrap()], &env);
    let entries: Vec<_> = std::fs::read_dir(&cache).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    let warm = run_with(&["run", "--quiet", "--out", folder("warm").to_str().unwrap()], &env);
    let text = |o: &std::process::Output, name: &str| String::from_utf8_lossy(&o.stdout).replace(name, "DIR");
    for (name, out) in [("cold", &cold), ("warm", &warm)] {
        assert_eq!(
            text(out, &folder(name).display().to_string()),
            text(&fresh, &folder("fresh").display().to_string())
        );
        for f in silentrun::output::RUN_FILES.iter().chain(&["run.geojson"]) {
            let a = std::fs::read(folder("fresh").join(f)).unwrap();
            assert!(a == std::fs::read(folder(name).join(f)).unwrap(), "{name}: {f} differs");
        }
    }
}

/// Without a usable home (unset, or read-only) a run works as without a cache.
#[test]
fn no_home_or_a_read_only_home_is_no_cache() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let unset = [("SILENTRUN_CACHE_DIR", None), ("XDG_CACHE_HOME", None), ("HOME", None)];
    run_with(&["run", "--quiet", "--force", "--out", out.to_str().unwrap()], &unset);
    let home = dir.path().join("home");
    std::fs::create_dir(&home).unwrap();
    let mut perms = std::fs::metadata(&home).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&home, perms).unwrap();
    let read_only = [("SILENTRUN_CACHE_DIR", None), ("XDG_CACHE_HOME", None), ("HOME", Some(home.as_path()))];
    run_with(&["run", "--quiet", "--force", "--out", out.to_str().unwrap()], &read_only);
    assert!(out.join("trajectories.csv").is_file());
}
