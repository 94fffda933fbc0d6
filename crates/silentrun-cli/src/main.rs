//! `silentrun`: the command-line front end. A thin layer over the library:
//! it parses arguments, loads scenarios, calls the library and writes files.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use silentrun::experiment::{CompareReport, compare_strategies};
use silentrun::io::{obstacles_csv, sensors_csv, trajectories_csv, write_atomic};
use silentrun::planner::Strategy;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, ScenarioSpec, VehicleKind, resolve_named};
use silentrun::sim::{TrajectoryLog, World, simulate};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod bench;
mod currents_cmd;
mod optimal_cmd;
mod plot_cmd;
mod vehicle_cmd;

#[derive(Parser)]
#[command(
    name = "silentrun",
    version,
    about = "Minimum-exposure paths for vehicle fleets crossing mobile sensor networks"
)]
#[command(
    after_help = "Examples:\n  silentrun compare                 # Table I on the built-in default scenario\n  silentrun run --out out/run       # one simulation, CSV and JSON outputs\n  silentrun scenario --out my.toml  # write the default scenario to edit"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one scenario with one strategy and write trajectories and metrics.
    #[command(after_help = "Example:\n  silentrun run my.toml --strategy minimum-energy --seed 7 --out out/me\n\n\
        Writes DIR/trajectories.csv, sensors.csv, obstacles.csv, metrics.json and scenario.resolved.toml\n\
        (and DIR/replay.html with --replay).")]
    Run {
        /// Scenario file (TOML); the built-in default when omitted.
        scenario: Option<PathBuf>,
        /// Strategy: potential-field, minimum-energy, obstacle-avoidance or guided (default: the scenario's).
        #[arg(long)]
        strategy: Option<Strategy>,
        /// Vehicle model: kinematic or remus100 (default: the scenario's).
        #[arg(long)]
        vehicle: Option<VehicleKind>,
        /// Seed of every random draw (default: the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder (created if missing; files in it are replaced atomically).
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// Index of the random streams (scenario draws, noise, escapes); `compare` uses 0..R-1,
        /// so `--run-index 3` on compare's scenarios/run-003.resolved.toml replays its run 3.
        #[arg(long, default_value_t = 0)]
        run_index: u64,
        /// Also write DIR/replay.html: an interactive, self-contained replay of the run (open it in a browser).
        #[arg(long)]
        replay: bool,
        /// Also draw every figure (PNG and SVG) into DIR/figures/, as `silentrun plot DIR` would.
        #[arg(long)]
        plots: bool,
    },
    /// The Table I experiment: R random scenarios × every strategy, mean ± std.
    #[command(after_help = "Example:\n  silentrun compare --runs 20 --seed 1 --jobs 2 --out out/compare\n\n\
        Results do not depend on --jobs. Writes DIR/compare.json, compare.md, scenario.toml and\n\
        scenarios/run-NNN.resolved.toml (the explicit scenario of each run; `silentrun run` reruns it).")]
    Compare {
        /// Scenario file (TOML); the built-in default when omitted.
        scenario: Option<PathBuf>,
        /// Number of random scenarios R (the paper: 5).
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Vehicle model: kinematic or remus100 (default: the scenario's).
        #[arg(long)]
        vehicle: Option<VehicleKind>,
        /// Also compute each vehicle's optimal path and every strategy's gap to it.
        #[arg(long)]
        optimal: bool,
        /// Strategies to compare, comma-separated (default: all, Table I's three then guided).
        #[arg(long, value_delimiter = ',')]
        strategies: Vec<Strategy>,
        /// Also write run 0 of every strategy as a full run folder DIR/runs/STRATEGY/ with its replay.html.
        #[arg(long)]
        replay: bool,
        /// Seed of every random draw (default: the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Output folder.
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
        /// Also draw the comparison figure (PNG and SVG) into DIR/figures/, and run 0 of every
        /// strategy as a run folder DIR/runs/STRATEGY/ with all its figures.
        #[arg(long)]
        plots: bool,
    },
    /// Each vehicle's globally optimal minimum-exposure path beside every strategy's exposure.
    #[command(
        after_help = "Example:\n  silentrun optimal --seed 1 --out out/optimal\n\n        Writes DIR/optimal.json and optimal_paths.csv (vehicle, t_s, x_m, y_m)."
    )]
    Optimal {
        /// Scenario file (TOML); the built-in default when omitted.
        scenario: Option<PathBuf>,
        /// Only this vehicle.
        #[arg(long)]
        vehicle: Option<usize>,
        /// Seed of every random draw (default: the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Index of the random streams (a compare run).
        #[arg(long, default_value_t = 0)]
        run_index: u64,
        /// Grid spacing of the space-time solver, m.
        #[arg(long, default_value_t = 500.0)]
        resolution_m: f64,
        /// Local refinement sweeps of the optimal path on the continuous field.
        #[arg(long, default_value_t = 5)]
        refine: usize,
        /// Output folder.
        #[arg(long, default_value = "out/optimal")]
        out: PathBuf,
    },
    /// The network's worst-case coverage: least-exposure crossing and maximal breach path.
    #[command(
        after_help = "Example:\n  silentrun breach --from west --to east --at 7200 --out out/breach\n\n        Writes DIR/breach.json and breach_paths.csv (path, x_m, y_m)."
    )]
    Breach {
        /// Scenario file (TOML); the built-in default when omitted.
        scenario: Option<PathBuf>,
        /// Side the crossing starts from: west, east, south or north.
        #[arg(long, default_value = "west")]
        from: silentrun::optimal::breach::Side,
        /// Opposite side it must reach.
        #[arg(long, default_value = "east")]
        to: silentrun::optimal::breach::Side,
        /// Time of the sensor positions, s (default t0).
        #[arg(long)]
        at: Option<f64>,
        /// Seed of every random draw (default: the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Grid spacing, m.
        #[arg(long, default_value_t = 250.0)]
        resolution_m: f64,
        /// Output folder.
        #[arg(long, default_value = "out/breach")]
        out: PathBuf,
    },
    /// Draw publication figures (PNG, SVG) from a `run` or `compare` output folder alone.
    #[command(after_help = "Examples:\n  silentrun plot out/run                       # every figure of a run\n  \
        silentrun plot out/run --kind potential,energy --times 0.5h,3h --vehicle 2\n  \
        silentrun plot out/compare                   # the Table I comparison\n\n\
        Kinds: currents (Fig. 1), potential (Fig. 2), energy (Fig. 3a-c), paths (Fig. 3d), surface (Fig. 4),\n\
        timeseries, compare (from a compare folder), or all. Without --times, potential and energy are drawn\n\
        at 0.1, 2.5 and 4 h, currents and surface at 4 h (clipped to the run). Writes DIR/figures/.")]
    Plot {
        /// The --out folder of `silentrun run` or `silentrun compare`.
        dir: PathBuf,
        /// Figure kinds, comma-separated: currents, potential, energy, paths, surface, timeseries, compare or all.
        #[arg(long, default_value = "all")]
        kind: String,
        /// Times of the time-dependent figures, comma-separated: 2.5h, 30min, 900s or seconds.
        #[arg(long)]
        times: Option<String>,
        /// The vehicle whose potential U is drawn.
        #[arg(long, default_value_t = 0)]
        vehicle: usize,
        /// Image formats, comma-separated: png, svg.
        #[arg(long, default_value = "png,svg")]
        format: String,
        /// Image width, px (text is sized for 1200).
        #[arg(long, default_value_t = 1200)]
        width: u32,
        /// Also rewrite DIR/replay.html from a run folder's files.
        #[arg(long)]
        replay: bool,
    },
    /// Write the built-in default scenario as commented TOML, to edit.
    #[command(after_help = "Example:\n  silentrun scenario --out my.toml && silentrun run my.toml")]
    Scenario {
        /// Target file (standard output when omitted). An existing file is kept unless --force.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Real ocean currents: inspect data files, fit the paper's network, sample a source.
    Currents {
        #[command(subcommand)]
        command: currents_cmd::CurrentsCommand,
    },
    /// Standard manoeuvres of the REMUS 100 model: speed law, turning circle, step response, currents.
    #[command(after_help = "Example:\n  silentrun vehicle --rpm 1500 --rudder 10")]
    Vehicle {
        /// Propeller speed of the turning circle, rpm.
        #[arg(long, default_value_t = 1500.0)]
        rpm: f64,
        /// Rudder angle of the turning circle, degrees (positive turns to port).
        #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
        rudder: f64,
        /// Ground speed of the closed-loop runs, m/s.
        #[arg(long, default_value_t = 2.0)]
        speed: f64,
        /// RK4 sub-step, s.
        #[arg(long, default_value_t = 0.05)]
        sub_step: f64,
    },
    /// Time the default `compare` (vehicle-steps per second) and the current models.
    #[command(after_help = "Example:\n  silentrun bench --runs 5 --repeat 5\n  silentrun bench --suite currents")]
    Bench {
        /// What to time: compare, remus (compare with REMUS 100 vehicles), currents, eikonal or all.
        #[arg(long, default_value = "all")]
        suite: String,
        /// Runs per compare.
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// How many times to time it.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
    },
}

fn load(scenario: Option<&Path>) -> Result<(ScenarioSpec, String)> {
    match scenario {
        Some(p) => Ok((ScenarioSpec::load(p)?, p.display().to_string())),
        None => Ok((ScenarioSpec::paper_default(), DEFAULT_SCENARIO_NAME.to_string())),
    }
}

fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        anyhow::ensure!(j >= 1, "--jobs must be at least 1");
        b = b.num_threads(j);
    }
    b.build().context("cannot start the worker threads")
}

fn create_dir(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create the output folder {}", out.display()))
}

/// What `run` and `compare` may override in a scenario.
struct Overrides {
    seed: Option<u64>,
    strategy: Option<Strategy>,
    vehicle: Option<VehicleKind>,
}

fn load_with(scenario: Option<&Path>, o: &Overrides) -> Result<(ScenarioSpec, String)> {
    let (mut spec, file) = load(scenario)?;
    if let Some(s) = o.seed {
        spec.seed = s;
    }
    if let Some(s) = o.strategy {
        spec.planner.strategy = s;
    }
    if let Some(v) = o.vehicle {
        spec.vehicles.vehicle = v;
    }
    Ok((spec, file))
}

/// What a run folder holds besides its data files.
#[derive(Debug, Clone, Copy, Default)]
struct Extras {
    /// DIR/replay.html.
    replay: bool,
    /// DIR/figures/.
    plots: bool,
}

fn cmd_run(scenario: Option<&Path>, o: &Overrides, out: &Path, run_index: u64, extras: Extras) -> Result<()> {
    let (spec, file) = load_with(scenario, o)?;
    let current = silentrun::currents::build::build_current(&spec, &file, &mut |_| {})?;
    write_run(&spec, &file, &current, run_index, out, extras, true).map(|_| ())
}

/// Simulates run `run_index` of `spec` (with its strategy) in the built `current` and writes the
/// run folder `out` (data files, and the replay and figures when asked); `verbose` prints the
/// run's summary.
fn write_run(
    spec: &ScenarioSpec,
    file: &str,
    current: &silentrun::currents::build::BuiltCurrent,
    run_index: u64,
    out: &Path,
    extras: Extras,
    verbose: bool,
) -> Result<silentrun::sim::RunOutcome> {
    let strategy = spec.planner.strategy;
    let explicit = resolve_named(spec, run_index, file)?;
    let world = World::build_with(&explicit, current.field.clone())?;
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, strategy, run_index, &mut log);
    create_dir(out)?;
    write_atomic(&out.join("trajectories.csv"), trajectories_csv(&log.rows).as_bytes())?;
    write_atomic(&out.join("sensors.csv"), sensors_csv(&world).as_bytes())?;
    write_atomic(&out.join("obstacles.csv"), obstacles_csv(&world).as_bytes())?;
    let metrics = serde_json::json!({
        "scenario": file,
        "seed": spec.seed,
        "run": run_index,
        "strategy": outcome.strategy,
        "time_step_s": world.dt,
        "detection_threshold": world.threshold,
        "exposure_cap": if world.exposure_cap.is_finite() { Some(world.exposure_cap) } else { None },
        "fleet": outcome.fleet,
        "vehicles": outcome.vehicles,
    });
    write_atomic(&out.join("metrics.json"), (serde_json::to_string_pretty(&metrics)? + "\n").as_bytes())?;
    write_atomic(&out.join("scenario.resolved.toml"), explicit.spec().to_toml().as_bytes())?;
    let f = &outcome.fleet;
    if !verbose {
        println!(
            "  run {run_index}, {strategy}: {}{}",
            out.display(),
            if extras.replay { " (with replay.html)" } else { "" }
        );
    }
    if verbose {
        println!("silentrun run: {} on {} (seed {})", outcome.strategy, file, spec.seed);
        for note in &current.notes {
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
                silentrun::metrics::Outcome::Arrived => {
                    format!("arrived at {:.2} h", v.arrival_time_s.unwrap_or(0.0) / 3600.0)
                }
                silentrun::metrics::Outcome::TimeLimit { reason } => format!("did not arrive: {reason}"),
                silentrun::metrics::Outcome::NoGoal => "no goal".to_string(),
            };
            println!(
                "  vehicle {}: exposure {:.0} E·m, path {:.1} km, {}{}",
                v.vehicle,
                v.exposure_e_m,
                v.path_length_m / 1000.0,
                how,
                if v.detected {
                    format!(", detected at {:.2} h", v.detection_time_s.unwrap_or(0.0) / 3600.0)
                } else {
                    String::new()
                }
            );
        }
        println!("  outputs in {}", out.display());
    }
    if extras.plots || extras.replay {
        // The replay and the figures show the rows as saved (through the CSV text), so that
        // `silentrun plot DIR [--replay]` redraws the same bytes from the folder.
        let run = silentrun::output::RunOutput::from_run(world, &log.rows, &outcome, file, run_index)?;
        if extras.replay {
            plot_cmd::write_replay(out, &run)?;
        }
        if extras.plots {
            plot_cmd::after_run(out, &run, &silentrun::figures::FigureOptions::default(), verbose)?;
        }
    }
    Ok(outcome)
}

fn run_compare(
    spec: &ScenarioSpec,
    file: &str,
    runs: usize,
    strategies: &[Strategy],
    jobs: Option<usize>,
    show_progress: bool,
) -> Result<CompareReport> {
    anyhow::ensure!(runs >= 1, "--runs must be at least 1");
    let bar = if show_progress && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new((runs * strategies.len()) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} compare [{bar:30}] {pos}/{len} simulations, {eta} left")
                .expect("valid template")
                .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let report = pool(jobs)?.install(|| compare_strategies(spec, file, runs, strategies, &tick))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(report)
}

/// How `compare` runs and what it writes.
struct CompareOptions<'a> {
    runs: usize,
    strategies: &'a [Strategy],
    optimal: bool,
    jobs: Option<usize>,
    /// Run 0 of every strategy as a run folder with these extras (figures also draw the compare figure).
    extras: Extras,
}

fn cmd_compare(scenario: Option<&Path>, o: &Overrides, c: &CompareOptions<'_>, out: &Path) -> Result<()> {
    let (spec, file) = load_with(scenario, o)?;
    let (runs, jobs, optimal) = (c.runs, c.jobs, c.optimal);
    let report = run_compare(&spec, &file, runs, c.strategies, jobs, true)?;
    let optimum = if optimal {
        let options = silentrun::optimal::reference::ReferenceOptions::default();
        Some(pool(jobs)?.install(|| silentrun::experiment::optimal_gaps(&spec, &file, &report, options))?)
    } else {
        None
    };
    create_dir(out)?;
    write_atomic(&out.join("compare.json"), (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
    for note in &report.currents {
        println!("{note}");
    }
    let mut md = report.to_markdown();
    if let Some(opt) = &optimum {
        md += &opt.to_markdown();
        write_atomic(&out.join("optimal.json"), (serde_json::to_string_pretty(opt)? + "\n").as_bytes())?;
    }
    write_atomic(&out.join("compare.md"), md.as_bytes())?;
    write_atomic(&out.join("scenario.toml"), spec.to_toml().as_bytes())?;
    let runs_dir = out.join("scenarios");
    create_dir(&runs_dir)?;
    for (r, s) in report.scenarios.iter().enumerate() {
        write_atomic(&runs_dir.join(format!("run-{r:03}.resolved.toml")), s.to_toml().as_bytes())?;
    }
    println!("{md}");
    println!("outputs in {}", out.display());
    if c.extras.plots {
        plot_cmd::after_compare(out, &silentrun::figures::FigureOptions::default())?;
    }
    if c.extras.plots || c.extras.replay {
        // Run 0 again with its trajectories recorded (the same simulation: same draws and streams,
        // the current field built once, as compare does).
        let current = silentrun::currents::build::build_current(&spec, &file, &mut |_| {})?;
        for (s, summary) in report.strategies.iter().zip(&report.per_run[0].outcomes) {
            let dir = out.join("runs").join(s.name());
            let mut with = spec.clone();
            with.planner.strategy = *s;
            let again = write_run(&with, &file, &current, 0, &dir, c.extras, false)?;
            anyhow::ensure!(
                again.fleet == summary.fleet,
                "internal error: run 0 of {s} gave different metrics when replayed; please report it"
            );
        }
    }
    Ok(())
}

fn cmd_optimal(
    scenario: Option<&Path>,
    vehicle: Option<usize>,
    seed: Option<u64>,
    run_index: u64,
    resolution_m: f64,
    refine: usize,
    out: &Path,
) -> Result<()> {
    anyhow::ensure!(resolution_m > 0.0 && resolution_m.is_finite(), "--resolution-m must be positive");
    let (spec, file) = load_with(scenario, &Overrides { seed, strategy: None, vehicle: None })?;
    let explicit = resolve_named(&spec, run_index, &file)?;
    let current = silentrun::currents::build::build_current(explicit.spec(), &file, &mut |_| {})?;
    let world = World::build_with(&explicit, current.field)?;
    let options = silentrun::optimal::reference::ReferenceOptions { h: resolution_m, refine_sweeps: refine };
    optimal_cmd::run(&world, run_index, vehicle, options, out)
}

fn cmd_breach(
    scenario: Option<&Path>,
    from: silentrun::optimal::breach::Side,
    to: silentrun::optimal::breach::Side,
    at: Option<f64>,
    seed: Option<u64>,
    resolution_m: f64,
    out: &Path,
) -> Result<()> {
    anyhow::ensure!(from != to, "--from and --to must be different sides");
    anyhow::ensure!(resolution_m > 0.0 && resolution_m.is_finite(), "--resolution-m must be positive");
    let (spec, file) = load_with(scenario, &Overrides { seed, strategy: None, vehicle: None })?;
    let explicit = resolve_named(&spec, 0, &file)?;
    // Breach analysis needs no currents: a still field keeps it cheap.
    let world = World::build_with(&explicit, std::sync::Arc::new(silentrun::currents::NoCurrent))?;
    let at = at.unwrap_or(world.t0);
    let r = silentrun::optimal::breach::analyse(&world, from, to, at, resolution_m)
        .with_context(|| format!("no crossing from {from:?} to {to:?} avoids the obstacles"))?;
    println!("silentrun breach: {file}, sensors frozen at t = {at} s, grid {resolution_m} m, {from:?} → {to:?}");
    println!(
        "  least exposure of any crossing: {:.1} E·m (grid value {:.1}), path {:.1} km",
        r.least_exposure_e_m,
        r.least_exposure_grid_e_m,
        silentrun::optimal::fmm::path_length(&r.least_exposure_path) / 1000.0
    );
    println!(
        "  maximal breach: every crossing comes within {:.0} m of a sensor; the best path keeps that distance",
        r.breach_distance_m
    );
    create_dir(out)?;
    write_atomic(&out.join("breach.json"), (serde_json::to_string_pretty(&r)? + "\n").as_bytes())?;
    let mut csv = String::from("path,x_m,y_m\n");
    for (name, p) in [("least-exposure", &r.least_exposure_path), ("maximal-breach", &r.breach_path)] {
        for q in p {
            csv.push_str(&format!("{name},{:.3},{:.3}\n", q.x, q.y));
        }
    }
    write_atomic(&out.join("breach_paths.csv"), csv.as_bytes())?;
    println!("  outputs in {}", out.display());
    Ok(())
}

fn cmd_scenario(out: Option<&Path>, force: bool) -> Result<()> {
    match out {
        None => print!("{DEFAULT_SCENARIO_TOML}"),
        Some(p) => {
            anyhow::ensure!(force || !p.exists(), "{} exists; pass --force to replace it", p.display());
            write_atomic(p, DEFAULT_SCENARIO_TOML.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn cmd_bench(suite: &str, runs: usize, repeat: usize, jobs: Option<usize>) -> Result<()> {
    match suite {
        "compare" => bench_compare(runs, repeat, jobs, VehicleKind::Kinematic),
        "remus" => bench_compare(runs, repeat, jobs, VehicleKind::Remus100),
        "currents" => bench::currents(),
        "eikonal" => bench::eikonal(2048),
        "all" => bench_compare(runs, repeat, jobs, VehicleKind::Kinematic)
            .and_then(|_| bench_compare(runs, repeat, jobs, VehicleKind::Remus100))
            .and_then(|_| bench::currents())
            .and_then(|_| bench::eikonal(2048)),
        other => anyhow::bail!("--suite {other}: use compare, remus, currents, eikonal or all"),
    }
}

/// Times the default compare twice: Table I's three strategies (the paper's
/// experiment), then every strategy (guided adds its space–time plans).
fn bench_compare(runs: usize, repeat: usize, jobs: Option<usize>, vehicle: VehicleKind) -> Result<()> {
    bench_compare_of(runs, repeat, jobs, vehicle, &Strategy::ALL[..3], "Table I's three strategies")?;
    bench_compare_of(runs, repeat, jobs, vehicle, &Strategy::ALL, "every strategy, guided included")
}

fn bench_compare_of(
    runs: usize,
    repeat: usize,
    jobs: Option<usize>,
    vehicle: VehicleKind,
    strategies: &[Strategy],
    what: &str,
) -> Result<()> {
    let mut spec = ScenarioSpec::paper_default();
    spec.vehicles.vehicle = vehicle;
    let mut times = Vec::new();
    let mut steps = 0;
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        let report = run_compare(&spec, DEFAULT_SCENARIO_NAME, runs, strategies, jobs, false)?;
        times.push(start.elapsed().as_secs_f64());
        steps = report.vehicle_steps;
    }
    times.sort_by(f64::total_cmp);
    let best = times[0];
    let median = times[times.len() / 2];
    let threads = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    println!(
        "silentrun bench: default compare --runs {runs}, {what} ({vehicle:?} vehicles), {threads} threads, {} repeats",
        times.len()
    );
    println!("  vehicle-steps per compare: {steps}");
    println!("  wall time: best {best:.3} s, median {median:.3} s");
    println!(
        "  throughput: {:.2e} vehicle-steps/s (best), {:.2e} (median)",
        steps as f64 / best,
        steps as f64 / median
    );
    Ok(())
}

/// `silentrun … | head` closes stdout early: stop quietly, as other command-line
/// tools do, instead of printing a panic (println! panics on a closed pipe).
fn quiet_on_closed_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run { scenario, strategy, vehicle, seed, out, run_index, replay, plots } => {
            let o = Overrides { seed: *seed, strategy: *strategy, vehicle: *vehicle };
            cmd_run(scenario.as_deref(), &o, out, *run_index, Extras { replay: *replay, plots: *plots })
        }
        Command::Compare { scenario, runs, vehicle, optimal, strategies, replay, seed, jobs, out, plots } => {
            let o = Overrides { seed: *seed, strategy: None, vehicle: *vehicle };
            let strategies = if strategies.is_empty() { Strategy::ALL.to_vec() } else { strategies.clone() };
            let extras = Extras { replay: *replay, plots: *plots };
            let c = CompareOptions { runs: *runs, strategies: &strategies, optimal: *optimal, jobs: *jobs, extras };
            cmd_compare(scenario.as_deref(), &o, &c, out)
        }
        Command::Plot { dir, kind, times, vehicle, format, width, replay } => {
            plot_cmd::options(kind, times.as_deref(), *vehicle, format, *width)
                .and_then(|opts| plot_cmd::run(dir, &opts, *replay))
        }
        Command::Scenario { out, force } => cmd_scenario(out.as_deref(), *force),
        Command::Breach { scenario, from, to, at, seed, resolution_m, out } => {
            cmd_breach(scenario.as_deref(), *from, *to, *at, *seed, *resolution_m, out)
        }
        Command::Optimal { scenario, vehicle, seed, run_index, resolution_m, refine, out } => {
            cmd_optimal(scenario.as_deref(), *vehicle, *seed, *run_index, *resolution_m, *refine, out)
        }
        Command::Bench { suite, runs, repeat, jobs } => cmd_bench(suite, *runs, *repeat, *jobs),
        Command::Currents { command } => currents_cmd::run(command),
        Command::Vehicle { rpm, rudder, speed, sub_step } => vehicle_cmd::run(&vehicle_cmd::Manoeuvres {
            rpm: *rpm,
            rudder_deg: *rudder,
            speed: *speed,
            sub_step_s: *sub_step,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
