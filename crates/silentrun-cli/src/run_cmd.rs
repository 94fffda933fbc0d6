//! `silentrun run` and `silentrun compare`: simulate, write the folders
//! through the library's output layer, print what happened.

use crate::args::{CompareArgs, Overrides, RunArgs};
use crate::feedback::Phase;
use crate::interrupt::{self, Watched};
use crate::plot_cmd;
use anyhow::{Context, Result};
use silentrun::currents::build::{BuiltCurrent, build_current};
use silentrun::currents::trainbr::{EpochRecord, TrainbrOptions};
use silentrun::currents::{CurrentModelKind, CurrentsSpec};
use silentrun::experiment::{
    CompareReport, ReferenceStore, RunStore, compare_resumable, optimal_gaps_resumable, optimal_ticks, strategies_named,
};
use silentrun::figures::FigureOptions;
use silentrun::metrics::Outcome;
use silentrun::optimal::reference::ReferenceOptions;
use silentrun::output::{CompareOutput, Existing, PROGRESS_DIR, ProgressStore, RunOutput, StagedFolder};
use silentrun::planner::Strategy;
use silentrun::registry::Registry;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec, resolve_named};
use silentrun::sim::{RunOutcome, World};
use std::path::{Path, PathBuf};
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
    let current = build_current_shown(&spec, &file)?;
    let extras = Extras { replay: a.replay, plots: a.plots };
    // On a worker of the pool, not beside it: the simulation then holds one of
    // the pool's threads and the records are made on the others, instead of a
    // third thread contending for the cores with them.
    let path = staged.path().to_path_buf();
    pool(None)?.install(|| write_run(&spec, &file, &current, a.run_index, &path, &a.out, extras, true))?;
    Ok(staged.commit()?)
}

/// Opens the staged output folder of `out`: locked against other writers, refused when it
/// exists and is not empty unless `force` (then replaced whole once the new one is complete),
/// and removed if the command is interrupted.
pub fn stage(out: &Path, force: bool) -> Result<Watched> {
    let folder = StagedFolder::begin(out, if force { Existing::Replace } else { Existing::Refuse })?;
    Ok(interrupt::watch(folder, None))
}

/// The scenario's current field, with progress while the network is trained.
pub fn build_current_shown(spec: &ScenarioSpec, file: &str) -> Result<BuiltCurrent> {
    let fits =
        matches!(&spec.currents, CurrentsSpec::File { model: CurrentModelKind::Network, network_file: None, .. });
    let phase = fits.then(|| Phase::new("currents fit (trainbr)", TrainbrOptions::default().epochs as u64, "epochs"));
    let mut tick = |r: &EpochRecord| {
        if let Some(p) = &phase {
            p.set(r.epoch as u64, "");
        }
    };
    let built = build_current(&spec.currents, &spec.current_domain(), file, &mut tick)?;
    if let Some(p) = phase {
        p.finish();
    }
    Ok(built)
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
    let mut progress = RunProgress::new(&world, verbose);
    let simulated = RunOutput::simulate(world, strategy, run_index, file, &mut progress);
    progress.finish();
    let (run, outcome) = simulated?;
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

/// A run's progress, one unit per planner step (nothing for the runs a compare replays).
struct RunProgress(Option<Phase>);

impl RunProgress {
    fn new(world: &World, show: bool) -> Self {
        let label = format!("run ({} vehicles)", world.vehicles.len());
        Self(show.then(|| Phase::new(&label, world.steps as u64, "steps")))
    }

    fn finish(self) {
        if let Some(p) = self.0 {
            p.finish();
        }
    }
}

impl silentrun::sim::Observer for RunProgress {
    fn stepped(&mut self, _: &silentrun::sim::Stepped<'_>) {
        if let Some(p) = &self.0 {
            p.inc(1);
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

/// Runs the compare on a pool of `jobs` threads, with progress when `show_progress`.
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
    let total = silentrun::experiment::simulation_count(spec, runs, strategies.len());
    let phase = show_progress.then(|| Phase::new("compare", total as u64, "simulations"));
    let tick = || {
        if let Some(p) = &phase {
            p.inc(1);
        }
    };
    let registry = Registry::builtin();
    let report = pool(jobs)?.install(|| compare_resumable(&registry, spec, file, runs, strategies, &tick, store))?;
    if let Some(p) = phase {
        p.finish();
    }
    Ok(report)
}

/// What a compare's kept simulations belong to (the progress store's
/// experiment): a resume, a shard or a merge must be the same experiment.
pub fn experiment_text(runs: usize, strategies: &[Arc<dyn Strategy>], optimal: bool, spec: &ScenarioSpec) -> String {
    let names: Vec<&str> = strategies.iter().map(|s| s.name()).collect();
    format!("# runs = {runs}, strategies = {}, optimal = {optimal}\n{}", names.join(","), spec.to_toml())
}

/// `silentrun compare`.
pub fn compare(a: &CompareArgs) -> Result<()> {
    match a.shard {
        Some(shard) => crate::shard_cmd::compute_shard(a, shard),
        None => compare_from(a, &[]),
    }
}

/// The compare of `a`; with `shards` (folders of `compare --shard`), every
/// simulation and reference is taken from them and none is computed.
pub fn compare_from(a: &CompareArgs, shards: &[PathBuf]) -> Result<()> {
    let (spec, file) = load_with(&a.scenario)?;
    let strategies = strategies_named(&Registry::builtin(), &a.strategies, &file)?;
    anyhow::ensure!(a.runs >= 1, "--runs must be at least 1");
    if a.optimal {
        // Refuse references that cannot fit before the simulations run.
        silentrun::experiment::check_optimal_request(&spec, ReferenceOptions::default())?;
    }
    let existing = if a.force { Existing::Replace } else { Existing::Refuse };
    // Finished simulations are kept in the staging folder as they complete: a killed compare
    // resumes with --resume and gives the same bytes as one that was never interrupted.
    let staged =
        if a.resume { StagedFolder::resume(&a.out, existing)? } else { StagedFolder::begin(&a.out, existing)? };
    let staged = interrupt::watch(staged, Some("run the same command with --resume to finish it".into()));
    let out = staged.path().to_path_buf();
    clear_except_progress(&out)?;
    let experiment = experiment_text(a.runs, &strategies, a.optimal, &spec);
    crate::shard_cmd::gather(shards, &out.join(PROGRESS_DIR), &experiment)?;
    let store = ProgressStore::open(&out.join(PROGRESS_DIR), &experiment)?;
    // A merge computes nothing: what the shards do not hold is an error, not a simulation.
    let kept = crate::shard_cmd::Kept(&store);
    let (runs_store, references): (&dyn RunStore, &dyn ReferenceStore) =
        if shards.is_empty() { (&store, &store) } else { (&kept, &kept) };
    let report = run_compare(&spec, &file, a.runs, &strategies, a.jobs, true, runs_store)?;
    let optimal = if a.optimal {
        let options = ReferenceOptions::default();
        let phase = Phase::new("optimal references", optimal_ticks(&report) as u64, "references");
        let tick = || phase.inc(1);
        let solved =
            pool(a.jobs)?.install(|| optimal_gaps_resumable(&spec, &file, &report, options, &tick, references))?;
        phase.finish();
        Some(solved)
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
pub(crate) fn clear_except_progress(stage: &Path) -> Result<()> {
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
