//! `silentrun bench`: speed of the default compare (kinematic and REMUS 100
//! vehicles), of the optimal references, of the current models and of the
//! static eikonal solver; the scale suite is [`crate::scale_bench`]'s.

use crate::args::BenchArgs;
use crate::run_cmd::run_compare;
use anyhow::Result;
use silentrun::currents::CurrentField;
use silentrun::currents::build::{build_current, build_current_in, read_grid_path};
use silentrun::currents::cache::CurrentCache;
use silentrun::currents::fit::{FitOptions, HiddenUnits, Holdout, fit_samples};
use silentrun::currents::netcdf::QcRule;
use silentrun::currents::trainbr::TrainbrOptions;
use silentrun::currents::{CurrentModelKind, CurrentsSpec};
use silentrun::geometry::Vec2;
use silentrun::registry::Registry;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec};
use std::hint::black_box;
use std::time::Instant;

/// Nanoseconds per `velocity` call over S, best of 5 rounds of 10⁶ calls.
fn ns_per_lookup(field: &dyn CurrentField, width: f64, height: f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let n = 1_000_000;
        let start = Instant::now();
        let mut acc = Vec2::zeros();
        for k in 0..n {
            // A deterministic walk over S and 6 h, so every call differs.
            let f = k as f64 / n as f64;
            let q = Vec2::new(width * (f * 7.31).fract(), height * (f * 3.17).fract());
            acc += field.velocity(black_box(q), black_box(f * 21_600.0));
        }
        black_box(acc);
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    best
}

/// Times the default scenario's network and grid fields, and a trainbr fit
/// of 5,000 samples × 2 outputs with s = 20.
pub fn currents() -> Result<()> {
    let mut spec = ScenarioSpec::paper_default();
    // The default's data and hours with the paper's network (the default itself uses the grid model).
    if let CurrentsSpec::File { model, .. } = &mut spec.currents {
        *model = CurrentModelKind::Network;
    }
    let (w, h) = (spec.region.width_km * 1000.0, spec.region.height_km * 1000.0);
    println!("silentrun bench: current models (default scenario, MARACOOS 2019-01-01 06:00-12:00)");
    let start = Instant::now();
    // Fitted afresh whatever the cache holds: the time of the fit is the figure.
    let (domain, off) = (spec.current_domain(), CurrentCache::off());
    let network = build_current_in(&spec.currents, &domain, DEFAULT_SCENARIO_NAME, &mut |_| {}, &off)?;
    let fit_s = start.elapsed().as_secs_f64();
    let s = network.network.as_ref().map_or(0, |m| m.network.n_hidden);
    println!(
        "  network (eq. 14, s = {s}): fitted in {fit_s:.3} s; velocity {:.1} ns per call",
        ns_per_lookup(network.field.as_ref(), w, h)
    );
    let mut spec20 = spec.clone();
    if let CurrentsSpec::File { hidden, .. } = &mut spec20.currents {
        *hidden = 20;
    }
    let n20 = build_current(&spec20.currents, &spec20.current_domain(), DEFAULT_SCENARIO_NAME, &mut |_| {})?;
    println!("  network (s = 20): velocity {:.1} ns per call", ns_per_lookup(n20.field.as_ref(), w, h));
    let mut grid_spec = spec.clone();
    if let CurrentsSpec::File { model, .. } = &mut grid_spec.currents {
        *model = CurrentModelKind::Grid;
    }
    let grid = build_current(&grid_spec.currents, &grid_spec.current_domain(), DEFAULT_SCENARIO_NAME, &mut |_| {})?;
    println!(
        "  grid (1 km resampling, bilinear): velocity {:.1} ns per call",
        ns_per_lookup(grid.field.as_ref(), w, h)
    );

    // 5,000 samples × 2 outputs, s = 20: the first 5,000 finite MARACOOS cells (no QC).
    let g = read_grid_path("builtin:hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc", QcRule::None)?;
    let samples: Vec<_> = g.samples().into_iter().take(5_000).collect();
    let options = FitOptions {
        hidden: HiddenUnits::Fixed(20),
        tidal: false,
        seed: 1,
        holdout: Holdout::None,
        origin: None,
        trainbr: TrainbrOptions::default(),
    };
    let start = Instant::now();
    let m = fit_samples(&samples, vec!["MARACOOS".into()], &options, &mut |_| {})?;
    println!(
        "  trainbr fit, {} samples × 2 outputs, s = 20: {:.2} s wall ({} epochs, {:?}, γ = {:.1} of {})",
        samples.len(),
        start.elapsed().as_secs_f64(),
        m.training.epochs,
        m.training.stop,
        m.training.gamma,
        m.training.n_weights
    );
    Ok(())
}

/// Times the static eikonal solve (second-order fast marching, one thread) on
/// the analytic single-sensor case at n × n nodes; compare with
/// `python3 scripts/bench_skfmm.py --n N` (scikit-fmm) on the same machine.
pub fn eikonal(n: usize) -> Result<()> {
    use silentrun::optimal::fmm::{Order, analytic_benchmark_case, fast_marching};
    let (grid, p, q, exact) = analytic_benchmark_case(n);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut best = f64::INFINITY;
    let mut err = 0.0;
    for _ in 0..3 {
        let start = Instant::now();
        let arrival = pool.install(|| fast_marching(&grid, &[p], Order::Second));
        best = best.min(start.elapsed().as_secs_f64());
        err = (arrival.value_at(q) - exact).abs() / exact;
    }
    println!("silentrun bench: eikonal, second-order fast marching, {n}² nodes, 1 thread");
    println!("  wall time (best of 3): {best:.3} s; relative error of T(Q) on the analytic case: {err:.2e}");
    Ok(())
}

/// `silentrun bench`.
pub fn bench(a: &BenchArgs) -> Result<()> {
    let (runs, repeat, jobs) = (a.runs, a.repeat, a.jobs);
    match a.suite.as_str() {
        "compare" => compare(runs, repeat, jobs, "kinematic"),
        "remus" => compare(runs, repeat, jobs, "remus100").and_then(|_| remus_over_kinematic(runs, repeat, jobs)),
        "currents" => currents(),
        "eikonal" => eikonal(2048),
        "references" => references(runs, repeat, jobs),
        "scale" => crate::scale_bench::scale(&crate::scale_bench::ScaleOptions {
            sensors: a.sensors.iter().copied().filter(|&n| !a.quick || n <= 100_000).collect(),
            vehicles: a.vehicles.iter().copied().filter(|&m| !a.quick || m <= 1_000).collect(),
            steps: a.steps,
            tolerance: a.tolerance,
            json: a.json.clone(),
        }),
        "all" => compare(runs, repeat, jobs, "kinematic")
            .and_then(|_| compare(runs, repeat, jobs, "remus100"))
            .and_then(|_| remus_over_kinematic(runs, repeat, jobs))
            .and_then(|_| currents())
            .and_then(|_| eikonal(2048)),
        other => anyhow::bail!("--suite {other}: use compare, remus, references, currents, eikonal, scale or all"),
    }
}

/// Times the goal-reaching references of the default's first `runs` draws, as
/// `compare --optimal` solves them (each vehicle's optimum at 500 m with its
/// lower bound from 1000 m, both polished by 5 refinement sweeps), on `jobs`
/// threads: the whole, then the solves alone (no refinement), best of `repeat`.
fn references(runs: usize, repeat: usize, jobs: Option<usize>) -> Result<()> {
    use rayon::prelude::*;
    use silentrun::optimal::reference::{ReferenceOptions, vehicle_optimum_with_bound};
    let spec = ScenarioSpec::paper_default();
    let registry = Registry::builtin();
    // Exposure does not depend on the currents (as in `compare --optimal`).
    let still: std::sync::Arc<dyn CurrentField> = std::sync::Arc::new(silentrun::currents::NoCurrent);
    let worlds = (0..runs as u64)
        .map(|r| {
            silentrun::scenario::resolve_named(&spec, r, DEFAULT_SCENARIO_NAME)
                .and_then(|e| silentrun::sim::World::build_in(&e, still.clone(), &registry))
        })
        .collect::<silentrun::Result<Vec<_>>>()?;
    let pairs: Vec<(usize, usize)> =
        worlds.iter().enumerate().flat_map(|(p, w)| (0..w.vehicles.len()).map(move |j| (p, j))).collect();
    let threads = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let time = |options: ReferenceOptions| -> (f64, usize, f64) {
        let mut best = f64::INFINITY;
        let (mut labels, mut total) = (0, 0.0);
        for _ in 0..repeat.max(1) {
            let start = Instant::now();
            let solved: Vec<(usize, f64)> = pool.install(|| {
                pairs
                    .par_iter()
                    .map(|&(p, j)| {
                        let w = &worlds[p];
                        vehicle_optimum_with_bound(&w.reference_scene(), &w.reference_vehicles()[j], options)
                            .map_or((0, 0.0), |(o, _)| (o.path.nodes_expanded, o.exposure_e_m))
                    })
                    .collect()
            });
            best = best.min(start.elapsed().as_secs_f64());
            labels = solved.iter().map(|s| s.0).sum();
            total = solved.iter().map(|s| s.1).sum();
        }
        (best, labels, total)
    };
    let whole = ReferenceOptions::default();
    let (t_whole, labels, exposure) = time(whole);
    let (t_solves, _, _) = time(ReferenceOptions { refine_sweeps: 0, ..whole });
    println!(
        "silentrun bench: the goal-reaching references of the default's runs 0..{runs} ({} vehicles, h = {} m, \
         {} refinement sweeps), {threads} threads, best of {}",
        pairs.len(),
        whole.h,
        whole.refine_sweeps,
        repeat.max(1)
    );
    println!(
        "  whole: {t_whole:.3} s; the solves alone (no refinement): {t_solves:.3} s; the refinement: {:.3} s",
        t_whole - t_solves
    );
    println!(
        "  labels expanded at h: {labels} (by the solves whose lattice path was kept, not the straight runs; \
         {:.0} ns of solving per such label × {threads} threads, the solves at 2h and 4h included); \
         exposure summed over the optima: {exposure:.6} E·m",
        t_solves * threads as f64 * 1e9 / labels.max(1) as f64
    );
    Ok(())
}

/// Times the default compare twice: Table I's three strategies (the paper's
/// experiment), then every strategy (guided adds its space–time plans).
fn compare(runs: usize, repeat: usize, jobs: Option<usize>, vehicle: &str) -> Result<()> {
    let all = Registry::builtin().strategies().to_vec();
    compare_of(runs, repeat, jobs, vehicle, &all[..3], "Table I's three strategies")?;
    compare_of(runs, repeat, jobs, vehicle, &all, "every strategy, guided included")
}

/// The cost of the REMUS 100 dynamics as a ratio: Table I's compare with
/// REMUS 100 vehicles over the same compare with kinematic ones, per
/// vehicle-step simulated, the two timed in turn (kinematic, REMUS, kinematic,
/// …) so that both see the same moments of a shared machine; best of `repeat` each.
fn remus_over_kinematic(runs: usize, repeat: usize, jobs: Option<usize>) -> Result<()> {
    let all = Registry::builtin().strategies().to_vec();
    let strategies = &all[..3];
    let phase =
        crate::feedback::Phase::new("bench (REMUS 100 / kinematic, in turn)", 2 * repeat.max(1) as u64, "compares");
    let specs = ["kinematic", "remus100"].map(|vehicle| {
        let mut spec = ScenarioSpec::paper_default();
        spec.vehicles.vehicle = vehicle.to_string();
        spec
    });
    let mut best = [f64::INFINITY; 2];
    for _ in 0..repeat.max(1) {
        for (slot, spec) in specs.iter().enumerate() {
            let start = Instant::now();
            let report = run_compare(spec, DEFAULT_SCENARIO_NAME, runs, strategies, jobs, false, &())?;
            let done = executed_steps(&Some(report), spec.time.step_s).max(1);
            best[slot] = best[slot].min(start.elapsed().as_secs_f64() * 1e9 / done as f64);
            phase.inc(1);
        }
    }
    phase.finish();
    let threads = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    println!(
        "silentrun bench: REMUS 100 over kinematic vehicles, default compare --runs {runs}, Table I's three strategies, \
         {threads} threads, timed in turn, best of {}",
        repeat.max(1)
    );
    println!(
        "  per vehicle-step simulated: kinematic {:.0} ns, REMUS 100 {:.0} ns (× {threads} threads): REMUS 100 / kinematic {:.2}×",
        best[0] * threads as f64,
        best[1] * threads as f64,
        best[1] / best[0]
    );
    Ok(())
}

fn compare_of(
    runs: usize,
    repeat: usize,
    jobs: Option<usize>,
    vehicle: &str,
    strategies: &[std::sync::Arc<dyn silentrun::planner::Strategy>],
    what: &str,
) -> Result<()> {
    let mut spec = ScenarioSpec::paper_default();
    spec.vehicles.vehicle = vehicle.to_string();
    let mut times = Vec::new();
    let mut steps = 0;
    let mut report_of_last = None;
    // One unit per repeat (the timed compares themselves show no progress of their own).
    let phase = crate::feedback::Phase::new(&format!("bench ({what}, {vehicle})"), repeat.max(1) as u64, "repeats");
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        let report = run_compare(&spec, DEFAULT_SCENARIO_NAME, runs, strategies, jobs, false, &())?;
        times.push(start.elapsed().as_secs_f64());
        steps = report.vehicle_steps;
        report_of_last = Some(report);
        phase.inc(1);
    }
    phase.finish();
    times.sort_by(f64::total_cmp);
    let best = times[0];
    let median = times[times.len() / 2];
    let threads = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // The vehicle-steps actually simulated (a vehicle at its goal stops), and the same
    // runs' potential-field steps as the bare loop does them, on one thread.
    let done: u64 = executed_steps(&report_of_last, spec.time.step_s);
    let bare = bare_reference(&spec, runs)?;
    let label =
        Registry::builtin().vehicle_model(vehicle, "--vehicle").map_or(vehicle.to_string(), |m| m.label().to_string());
    println!(
        "silentrun bench: default compare --runs {runs}, {what} ({label} vehicles), {threads} threads, {} repeats",
        times.len()
    );
    println!("  vehicle-steps per compare: {steps}");
    println!("  wall time: best {best:.3} s, median {median:.3} s");
    println!(
        "  throughput: {:.2e} vehicle-steps/s (best), {:.2e} (median)",
        steps as f64 / best,
        steps as f64 / median
    );
    // Per vehicle-step done, per thread: the whole compare (current field, worlds,
    // simulations, summary) over the steps it simulated.
    let per_step_ns = best * threads as f64 * 1e9 / done.max(1) as f64;
    println!(
        "  per vehicle-step simulated ({done} done; arrived vehicles stop): {per_step_ns:.0} ns × {threads} threads"
    );
    match bare {
        Some((bare_ns, bare_steps)) => println!(
            "  bare-loop reference (the potential-field step as a plain scalar loop, 1 thread, {bare_steps} vehicle-steps): \
             {bare_ns:.0} ns per vehicle-step; this compare: {:.2}× the bare loop",
            per_step_ns / bare_ns
        ),
        None => println!("  bare-loop reference: not available for this scenario (sensors the loop does not model)"),
    }
    Ok(())
}

/// Vehicle-steps the runs of `report` simulated: each vehicle's time under way over ts.
fn executed_steps(report: &Option<silentrun::experiment::CompareReport>, dt: f64) -> u64 {
    let Some(report) = report else { return 0 };
    report
        .per_run
        .iter()
        .flat_map(|r| &r.outcomes)
        .flat_map(|o| &o.vehicles)
        .map(|v| (v.time_under_way_s / dt).round() as u64)
        .sum()
}

/// The bare loop over the worlds of runs 0..`runs` of `spec` (best of 5).
fn bare_reference(spec: &ScenarioSpec, runs: usize) -> Result<Option<(f64, u64)>> {
    let current = build_current(&spec.currents, &spec.current_domain(), DEFAULT_SCENARIO_NAME, &mut |_| {})?;
    let worlds = (0..runs as u64)
        .map(|r| {
            silentrun::scenario::resolve_named(spec, r, DEFAULT_SCENARIO_NAME)
                .and_then(|e| silentrun::sim::World::build_with(&e, current.field.clone()))
        })
        .collect::<silentrun::Result<Vec<_>>>()?;
    Ok(crate::bare_loop::ns_per_vehicle_step(&worlds, 5))
}
