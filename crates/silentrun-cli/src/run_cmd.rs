//! `silentrun run` and `silentrun compare`: simulate, write the folders
//! through the library's output layer, print what happened.

use crate::args::{CompareArgs, Overrides, RunArgs};
use crate::plot_cmd;
use anyhow::{Context, Result};
use silentrun::currents::build::{BuiltCurrent, build_current};
use silentrun::experiment::{CompareReport, RunStore, compare_resumable, optimal_gaps, strategies_named};
use silentrun::figures::FigureOptions;
use silentrun::metrics::Outcome;
use silentrun::optimal::reference::ReferenceOptions;
use silentrun::output::{CompareOutput, Existing, PROGRESS_DIR, ProgressStore, RunOutput, StagedFolder};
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
    let staged = stage(&a.out, a.force)?;
    let current = build_current(&spec.currents, &spec.current_domain(), &file, &mut |_| {})?;
    let extras = Extras { replay: a.replay, plots: a.plots };
    write_run(&spec, &file, &current, a.run_index, staged.path(), &a.out, extras, true)?;
    Ok(staged.commit()?)
}

/// Opens the staged output folder of `out`: locked against other writers, refused when it
/// exists and is not empty unless `force` (then replaced whole once the new one is complete).
pub fn stage(out: &Path, force: bool) -> Result<StagedFolder> {
    Ok(StagedFolder::begin(out, if force { Existing::Replace } else { Existing::Refuse })?)
}

/// Simulates run `run_index` of `spec` (with its strategy) in the built `current` and writes the
/// run folder `out` (data files, and the replay and figures when asked), which will be `shown`
/// once its staging folder is committed; `verbose` prints the run's summary.
#[allow(clippy::too_many_arguments)]
pub fn write_run(
    spec: &ScenarioSpec,
    file: &str,
    current: &BuiltCurrent,
    run_index: u64,
    out: &Path,
    shown: &Path,
    extras: Extras,
    verbose: bool,
) -> Result<RunOutcome> {
    let explicit = resolve_named(spec, run_index, file)?;
    let world = World::build_with(&explicit, current.field.clone())?;
    let strategy = world.strategy_in(&Registry::builtin())?;
    let mut log = TrajectoryLog::default();
    let mut progress = RunProgress::new(&world, verbose);
    let outcome = simulate(&world, strategy.as_ref(), run_index, &mut (&mut log, &mut progress));
    progress.finish();
    let outcome = outcome?;
    let run = RunOutput::from_simulation(world, strategy, &log.rows, &outcome, file, run_index)?;
    run.write(out)?;
    if verbose {
        print_run(&outcome, file, spec.seed, &current.notes, shown);
    } else {
        let with = if extras.replay { " (with replay.html)" } else { "" };
        println!("  run {run_index}, {}: {}{with}", outcome.strategy, shown.display());
    }
    if extras.replay {
        plot_cmd::write_replay(out, &run)?;
    }
    if extras.plots {
        plot_cmd::after_run(out, shown, &run, &FigureOptions::default(), verbose)?;
    }
    Ok(outcome)
}

/// A run's progress: a bar on a terminal; otherwise a line every tenth of the run when the run
/// is long enough to wonder (more than 10⁷ vehicle-steps), so a long run is never silent.
struct RunProgress {
    bar: Option<indicatif::ProgressBar>,
    lines: bool,
    t0: f64,
    span: f64,
    next_tenth: u32,
}

impl RunProgress {
    fn new(world: &World, show: bool) -> Self {
        let span = world.steps as f64 * world.dt;
        let work = world.steps as f64 * world.vehicles.len() as f64;
        let terminal = show && std::io::stderr().is_terminal();
        let bar = terminal.then(|| {
            let b = indicatif::ProgressBar::new(world.steps as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{spinner} run [{bar:30}] {pos}/{len} steps, {eta} left")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b
        });
        let lines = show && !terminal && work > 1e7;
        if lines {
            eprintln!("silentrun run: {} vehicles × {} steps", world.vehicles.len(), world.steps);
        }
        Self { bar, lines, t0: world.t0, span, next_tenth: 1 }
    }

    fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

impl silentrun::sim::Observer for RunProgress {
    fn stepped(&mut self, e: &silentrun::sim::Stepped<'_>) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
        if self.lines && e.t - self.t0 >= self.span * f64::from(self.next_tenth) / 10.0 {
            eprintln!("silentrun run: {} % (t = {:.2} h)", self.next_tenth * 10, e.t / 3600.0);
            self.next_tenth += 1;
        }
    }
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
    store: &dyn RunStore,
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
    let report = pool(jobs)?.install(|| compare_resumable(&registry, spec, file, runs, strategies, &tick, store))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(report)
}

/// `silentrun compare`.
pub fn compare(a: &CompareArgs) -> Result<()> {
    let (spec, file) = load_with(&a.scenario)?;
    let strategies = strategies_named(&Registry::builtin(), &a.strategies, &file)?;
    anyhow::ensure!(a.runs >= 1, "--runs must be at least 1");
    let existing = if a.force { Existing::Replace } else { Existing::Refuse };
    // Finished simulations are kept in the staging folder as they complete: a killed compare
    // resumes with --resume and gives the same bytes as one that was never interrupted.
    let staged =
        if a.resume { StagedFolder::resume(&a.out, existing)? } else { StagedFolder::begin(&a.out, existing)? };
    let out = staged.path().to_path_buf();
    clear_except_progress(&out)?;
    let names: Vec<&str> = strategies.iter().map(|s| s.name()).collect();
    let experiment =
        format!("# runs = {}, strategies = {}, optimal = {}\n{}", a.runs, names.join(","), a.optimal, spec.to_toml());
    let store = ProgressStore::open(&out.join(PROGRESS_DIR), &experiment)?;
    let report = run_compare(&spec, &file, a.runs, &strategies, a.jobs, true, &store)?;
    let optimal = if a.optimal {
        let options = ReferenceOptions::default();
        Some(pool(a.jobs)?.install(|| optimal_gaps(&spec, &file, &report, options))?)
    } else {
        None
    };
    let folder = CompareOutput::new(spec.clone(), report, optimal);
    folder.write(&out)?;
    if a.plots {
        plot_cmd::after_compare(&out, &a.out, &FigureOptions::default())?;
    }
    if a.plots || a.replay {
        // Run 0 again with its trajectories recorded (the same simulation: same draws and streams,
        // the current field built once, as compare does).
        let current = build_current(&spec.currents, &spec.current_domain(), &file, &mut |_| {})?;
        let extras = Extras { replay: a.replay, plots: a.plots };
        for (s, summary) in folder.report.strategies.iter().zip(&folder.report.per_run[0].outcomes) {
            let dir = out.join("runs").join(s);
            let mut with = spec.clone();
            with.planner.strategy = s.clone();
            let shown = a.out.join("runs").join(s);
            let again = write_run(&with, &file, &current, 0, &dir, &shown, extras, false)?;
            anyhow::ensure!(
                again.fleet == summary.fleet,
                "internal error: run 0 of {s} gave different metrics when replayed; please report it"
            );
        }
    }
    std::fs::remove_dir_all(out.join(PROGRESS_DIR))
        .with_context(|| format!("cannot remove {}", out.join(PROGRESS_DIR).display()))?;
    staged.commit()?;
    for note in &folder.report.currents {
        println!("{note}");
    }
    println!("{}", folder.markdown());
    println!("outputs in {}", a.out.display());
    Ok(())
}

/// Removes from a resumed staging folder everything but the kept simulations
/// (files an interrupted attempt was writing are written again).
fn clear_except_progress(stage: &Path) -> Result<()> {
    for entry in std::fs::read_dir(stage).with_context(|| format!("cannot list {}", stage.display()))? {
        let entry = entry?;
        if entry.file_name() == PROGRESS_DIR {
            continue;
        }
        let p = entry.path();
        let removed = if entry.file_type()?.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
        removed.with_context(|| format!("cannot remove {}", p.display()))?;
    }
    Ok(())
}
