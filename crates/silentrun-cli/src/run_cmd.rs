//! `silentrun run` and `silentrun compare`: simulate, write the folders
//! through the library's output layer, print what happened.

use crate::args::{CompareArgs, Overrides, RunArgs};
use crate::plot_cmd;
use anyhow::{Context, Result};
use silentrun::currents::build::{BuiltCurrent, build_current};
use silentrun::experiment::{CompareReport, compare_in, optimal_gaps, strategies_named};
use silentrun::figures::FigureOptions;
use silentrun::metrics::Outcome;
use silentrun::optimal::reference::ReferenceOptions;
use silentrun::output::{CompareOutput, RunOutput};
use silentrun::planner::Strategy;
use silentrun::registry::Registry;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec, resolve_named};
use silentrun::sim::{RunOutcome, TrajectoryLog, World, simulate};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Arc;

/// The scenario file (or the built-in default) and its name for messages.
pub fn load(scenario: Option<&Path>) -> Result<(ScenarioSpec, String)> {
    match scenario {
        Some(p) => Ok((ScenarioSpec::load(p)?, p.display().to_string())),
        None => Ok((ScenarioSpec::paper_default(), DEFAULT_SCENARIO_NAME.to_string())),
    }
}

/// The scenario with the command line's seed and vehicle model.
pub fn load_with(o: &Overrides) -> Result<(ScenarioSpec, String)> {
    let (mut spec, file) = load(o.scenario.as_deref())?;
    if let Some(s) = o.seed {
        spec.seed = s;
    }
    if let Some(v) = &o.vehicle {
        spec.vehicles.vehicle = v.clone();
    }
    if o.paper_terms {
        spec.planner.use_paper_terms_only();
    }
    Ok((spec, file))
}

/// A worker pool of `jobs` threads (all cores by default).
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        anyhow::ensure!(j >= 1, "--jobs must be at least 1");
        b = b.num_threads(j);
    }
    b.build().context("cannot start the worker threads")
}

/// What a run folder holds besides its data files.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras {
    /// DIR/replay.html.
    pub replay: bool,
    /// DIR/figures/.
    pub plots: bool,
}

/// `silentrun run`.
pub fn run(a: &RunArgs) -> Result<()> {
    let (mut spec, file) = load_with(&a.scenario)?;
    if let Some(s) = &a.strategy {
        spec.planner.strategy = s.clone();
    }
    let current = build_current(&spec.currents, &spec.current_domain(), &file, &mut |_| {})?;
    let extras = Extras { replay: a.replay, plots: a.plots };
    write_run(&spec, &file, &current, a.run_index, &a.out, extras, true).map(|_| ())
}

/// Simulates run `run_index` of `spec` (with its strategy) in the built `current` and writes the
/// run folder `out` (data files, and the replay and figures when asked); `verbose` prints the
/// run's summary.
pub fn write_run(
    spec: &ScenarioSpec,
    file: &str,
    current: &BuiltCurrent,
    run_index: u64,
    out: &Path,
    extras: Extras,
    verbose: bool,
) -> Result<RunOutcome> {
    let explicit = resolve_named(spec, run_index, file)?;
    let world = World::build_with(&explicit, current.field.clone())?;
    let strategy = world.strategy_in(&Registry::builtin())?;
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, strategy.as_ref(), run_index, &mut log)?;
    let run = RunOutput::from_simulation(world, strategy, &log.rows, &outcome, file, run_index)?;
    run.write(out)?;
    if verbose {
        print_run(&outcome, file, spec.seed, &current.notes, out);
    } else {
        let with = if extras.replay { " (with replay.html)" } else { "" };
        println!("  run {run_index}, {}: {}{with}", outcome.strategy, out.display());
    }
    if extras.replay {
        plot_cmd::write_replay(out, &run)?;
    }
    if extras.plots {
        plot_cmd::after_run(out, &run, &FigureOptions::default(), verbose)?;
    }
    Ok(outcome)
}

fn print_run(outcome: &RunOutcome, file: &str, seed: u64, notes: &[String], out: &Path) {
    let f = &outcome.fleet;
    println!("silentrun run: {} on {} (seed {})", outcome.strategy, file, seed);
    for note in notes {
        println!("  {note}");
    }
    println!("  vehicles {}  arrived {}  detected {}", outcome.vehicles.len(), f.arrivals, f.detections);
    println!(
        "  exposure per vehicle {:.0} E·m   fleet power {:.4} km²/s ({:.0} m²/s)",
        f.exposure_mean_e_m, f.power_paper_km2_per_s, f.power_total_m2_per_s
    );
    println!(
        "  collisions {}  obstacle entries {}  exits from S {}  escapes {}",
        f.collisions, f.obstacle_entries, f.boundary_exits, f.local_minimum_escapes
    );
    for v in &outcome.vehicles {
        let how = match &v.outcome {
            Outcome::Arrived => format!("arrived at {:.2} h", v.arrival_time_s.unwrap_or(0.0) / 3600.0),
            Outcome::TimeLimit { reason } => format!("did not arrive: {reason}"),
            Outcome::NoGoal => "no goal".to_string(),
        };
        let detected = match v.detection_time_s {
            Some(t) if v.detected => format!(", detected at {:.2} h", t / 3600.0),
            _ => String::new(),
        };
        println!(
            "  vehicle {}: exposure {:.0} E·m, path {:.1} km, {how}{detected}",
            v.vehicle,
            v.exposure_e_m,
            v.path_length_m / 1000.0
        );
    }
    println!("  outputs in {}", out.display());
}

/// Runs the compare on a pool of `jobs` threads, with a progress bar on a terminal when `show_progress`.
pub fn run_compare(
    spec: &ScenarioSpec,
    file: &str,
    runs: usize,
    strategies: &[Arc<dyn Strategy>],
    jobs: Option<usize>,
    show_progress: bool,
) -> Result<CompareReport> {
    anyhow::ensure!(runs >= 1, "--runs must be at least 1");
    let bar = (show_progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new((runs * strategies.len()) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} compare [{bar:30}] {pos}/{len} simulations, {eta} left")
                .expect("valid template")
                .progress_chars("=> "),
        );
        b
    });
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let registry = Registry::builtin();
    let report = pool(jobs)?.install(|| compare_in(&registry, spec, file, runs, strategies, &tick))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(report)
}

/// `silentrun compare`.
pub fn compare(a: &CompareArgs) -> Result<()> {
    let (spec, file) = load_with(&a.scenario)?;
    let strategies = strategies_named(&Registry::builtin(), &a.strategies, &file)?;
    let report = run_compare(&spec, &file, a.runs, &strategies, a.jobs, true)?;
    let optimal = if a.optimal {
        let options = ReferenceOptions::default();
        Some(pool(a.jobs)?.install(|| optimal_gaps(&spec, &file, &report, options))?)
    } else {
        None
    };
    let folder = CompareOutput::new(spec.clone(), report, optimal);
    folder.write(&a.out)?;
    for note in &folder.report.currents {
        println!("{note}");
    }
    println!("{}", folder.markdown());
    println!("outputs in {}", a.out.display());
    if a.plots {
        plot_cmd::after_compare(&a.out, &FigureOptions::default())?;
    }
    if a.plots || a.replay {
        // Run 0 again with its trajectories recorded (the same simulation: same draws and streams,
        // the current field built once, as compare does).
        let current = build_current(&spec.currents, &spec.current_domain(), &file, &mut |_| {})?;
        let extras = Extras { replay: a.replay, plots: a.plots };
        for (s, summary) in folder.report.strategies.iter().zip(&folder.report.per_run[0].outcomes) {
            let dir = a.out.join("runs").join(s);
            let mut with = spec.clone();
            with.planner.strategy = s.clone();
            let again = write_run(&with, &file, &current, 0, &dir, extras, false)?;
            anyhow::ensure!(
                again.fleet == summary.fleet,
                "internal error: run 0 of {s} gave different metrics when replayed; please report it"
            );
        }
    }
    Ok(())
}
