//! `silentrun bench --suite scale`: planner steps per second of the
//! simulator over a grid of (sensors, vehicles), up to 10⁶ sensors and 10⁴
//! vehicles, with the sensors on a cell list (`detection.energy_tolerance`)
//! and the fleet on a grid, and the least-squares scaling exponents.
//!
//! The scenarios are synthetic: sensors uniform over a square S at a fixed
//! density (one per 100 km², K = 100, α = 4: E = 1 at 3.2 km, so about a third
//! of S is within some sensor's reach), on straight paths at 0.3–1 m/s; each
//! vehicle starts uniformly in S with a goal 20–30 km away; still water; the
//! paper's potential field (exposure, goal attraction, repulsion; random-walk
//! escapes). The world is built from a scenario without sensors or vehicles
//! (the scenario checks refuse more than 10⁴ sensors and 10³ vehicles, and
//! drawing random quiet starts costs O(n·m)), then given the synthetic network
//! and fleet. Nothing is written per sensor: only the timings.

use anyhow::{Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use silentrun::currents::{CurrentsSpec, NoCurrent};
use silentrun::geometry::Vec2;
use silentrun::scenario::{ScenarioSpec, VehicleSpec, resolve_named};
use silentrun::sensors::{PowerLawSensor, Sensor, SensorModel, SensorNetwork, SensorTrajectory};
use silentrun::sim::{Observer, Stepped, VehicleSetup, World, simulate};
use std::sync::Arc;
use std::time::Instant;

/// Sensors per km² of the synthetic networks (one per 100 km²).
const SENSOR_DENSITY_PER_KM2: f64 = 0.01;

/// What the suite measures, as options.
#[derive(Debug, Clone)]
pub struct ScaleOptions {
    /// Network sizes.
    pub sensors: Vec<usize>,
    /// Fleet sizes.
    pub vehicles: Vec<usize>,
    /// Planner steps simulated per point (the first, with the launch, is not timed).
    pub steps: usize,
    /// `detection.energy_tolerance` (θ = 1).
    pub tolerance: f64,
    /// Where to write the results as JSON, if anywhere.
    pub json: Option<std::path::PathBuf>,
}

/// One point of the grid.
#[derive(Debug, Clone, serde::Serialize)]
struct Point {
    sensors: usize,
    vehicles: usize,
    side_km: f64,
    /// Median wall time of one planner step of the whole fleet, s.
    step_s: f64,
    steps_per_s: f64,
    ns_per_vehicle_step: f64,
    /// The snapshot's stated bound on |ΔE_tot| and |Δ∇E_tot| (per km).
    bound_energy: f64,
    bound_gradient_per_km: f64,
    /// Largest |ΔE_tot| and |Δ∇E_tot| (per km) seen against the exact sum at the vehicles' starts.
    max_error_energy: f64,
    max_error_gradient_per_km: f64,
    /// Peak resident memory of the process while building and running this
    /// point (the peak is reset before each point; memory the allocator kept
    /// from earlier points counts too), bytes.
    peak_rss_bytes: u64,
    /// That peak less the process's size before the first point, over the
    /// sensors: an upper bound on what a sensor costs (vehicles included).
    bytes_per_sensor: f64,
}

/// Records the wall time of every planner step.
struct StepClock(Vec<Instant>);

impl Observer for StepClock {
    fn stepped(&mut self, _event: &Stepped<'_>) {
        self.0.push(Instant::now());
    }
}

/// A `/proc/self/status` field in bytes (Linux; 0 elsewhere).
fn proc_status_bytes(field: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with(field)).and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// Resets the peak resident size to the present one (Linux ≥ 4.0), so each
/// point reports its own peak; ignored where it cannot be.
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// `silentrun bench --suite scale`.
pub fn scale(o: &ScaleOptions) -> Result<()> {
    anyhow::ensure!(o.steps >= 2, "--steps {}: give at least 2 (the first step is not timed)", o.steps);
    anyhow::ensure!(
        o.tolerance.is_finite() && o.tolerance >= 0.0,
        "--tolerance {}: give a finite value >= 0 (energy units; 0 sums every sensor)",
        o.tolerance
    );
    println!(
        "silentrun bench: scale, {} planner steps per point (first untimed), detection.energy_tolerance = {:e} (θ = 1), \
         {} threads",
        o.steps,
        o.tolerance,
        rayon::current_num_threads()
    );
    println!(
        "  {:>9} {:>7} {:>9} {:>10} {:>9} {:>13} {:>10} {:>10} {:>10} {:>9} {:>8}",
        "sensors",
        "vehicles",
        "S (km)",
        "step (s)",
        "steps/s",
        "ns/veh-step",
        "bound E",
        "max |ΔE|",
        "max |Δ∇E|",
        "peak MB",
        "B/sensor"
    );
    let mut points = Vec::new();
    let baseline = proc_status_bytes("VmRSS:");
    for &n in &o.sensors {
        for &m in &o.vehicles {
            let p = point(n, m, o, baseline)?;
            println!(
                "  {:>9} {:>7} {:>9.0} {:>10.4} {:>9.2} {:>13.0} {:>10.2e} {:>10.2e} {:>10.2e} {:>9.0} {:>8.0}",
                p.sensors,
                p.vehicles,
                p.side_km,
                p.step_s,
                p.steps_per_s,
                p.ns_per_vehicle_step,
                p.bound_energy,
                p.max_error_energy,
                p.max_error_gradient_per_km,
                p.peak_rss_bytes as f64 / 1e6,
                p.bytes_per_sensor
            );
            points.push(p);
        }
    }
    let fit = scaling_exponents(&points);
    match fit {
        Some((b, c)) => {
            println!("  least-squares fit of step time ∝ n^b · m^c: b = {b:.2} (sensors), c = {c:.2} (vehicles)")
        }
        None => println!("  scaling exponents: need at least two sizes of each"),
    }
    if let Some(path) = &o.json {
        let doc = serde_json::json!({
            "suite": "scale",
            "steps": o.steps,
            "energy_tolerance": o.tolerance,
            "threads": rayon::current_num_threads(),
            "points": points,
            "exponent_sensors": fit.map(|f| f.0),
            "exponent_vehicles": fit.map(|f| f.1),
        });
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
        println!("  written: {}", path.display());
    }
    Ok(())
}

/// Builds and times one (n sensors, m vehicles) point.
fn point(n: usize, m: usize, o: &ScaleOptions, baseline: u64) -> Result<Point> {
    reset_peak_rss();
    let side_km = (n as f64 / SENSOR_DENSITY_PER_KM2).sqrt().clamp(100.0, silentrun::limits::MAX_REGION_KM);
    let mut world = base_world(side_km, o)?;
    let mut rng = ChaCha8Rng::seed_from_u64(15 ^ ((n as u64) << 20) ^ m as u64);
    world.network = synthetic_network(&mut rng, n, side_km * 1000.0).with_energy_tolerance(o.tolerance);
    world.vehicles = synthetic_fleet(&mut rng, m, side_km * 1000.0, world.vehicles[0].max_turn_rate);
    // Checked against the exact sum at the starts (up to 200 vehicles).
    let snapshot = world.network.snapshot(world.t0);
    let bound = snapshot.error_bound();
    let (mut max_e, mut max_g) = (0.0f64, 0.0f64);
    for v in world.vehicles.iter().take(200) {
        let (ei, gi) = snapshot.total_energy_and_gradient(v.start);
        let (e, g) = world.network.total_energy_and_gradient_at(v.start, world.t0);
        max_e = max_e.max((ei - e).abs());
        max_g = max_g.max((gi - g).norm() * 1000.0);
    }
    drop(snapshot);
    let strategy = world.strategy_in(&silentrun::registry::Registry::builtin())?;
    let mut clock = StepClock(Vec::with_capacity(o.steps));
    simulate(&world, strategy.as_ref(), 0, &mut clock)?;
    let mut intervals: Vec<f64> = clock.0.windows(2).map(|w| (w[1] - w[0]).as_secs_f64()).collect();
    intervals.sort_by(f64::total_cmp);
    let step_s = intervals.get(intervals.len() / 2).copied().unwrap_or(f64::NAN);
    let peak = proc_status_bytes("VmHWM:");
    Ok(Point {
        sensors: n,
        vehicles: m,
        side_km,
        step_s,
        steps_per_s: 1.0 / step_s,
        ns_per_vehicle_step: step_s * 1e9 / m as f64,
        bound_energy: bound.energy,
        bound_gradient_per_km: bound.gradient_per_km,
        max_error_energy: max_e,
        max_error_gradient_per_km: max_g,
        peak_rss_bytes: peak,
        bytes_per_sensor: peak.saturating_sub(baseline) as f64 / n as f64,
    })
}

/// The world of a scenario with S of `side_km`, one placeholder vehicle, no
/// sensors, obstacles or current, and the paper's potential field.
fn base_world(side_km: f64, o: &ScaleOptions) -> Result<World> {
    let mut spec = ScenarioSpec::paper_default();
    spec.region.width_km = side_km;
    spec.region.height_km = side_km;
    spec.region.centre_lat_deg = None;
    spec.region.centre_lon_deg = None;
    spec.sensors.list.clear();
    spec.sensors.random = None;
    spec.obstacles.list.clear();
    spec.obstacles.random = None;
    spec.currents = CurrentsSpec::None;
    spec.planning_currents = None;
    spec.time.end_s = spec.time.start_s + o.steps as f64 * spec.time.step_s;
    spec.detection.energy_tolerance = o.tolerance;
    spec.planner.strategy = "potential-field".into();
    spec.planner.use_paper_terms_only();
    // Random-walk escapes use no wavefront grid, but the check sizes one over S: keep it small.
    let lm = &mut spec.planner.local_minima;
    lm.wavefront_resolution_m = lm.wavefront_resolution_m.max(side_km * 1000.0 / 2000.0);
    spec.vehicles.random = None;
    spec.vehicles.list = vec![VehicleSpec {
        start_km: [1.0, 1.0],
        goal_km: Some([2.0, 2.0]),
        course_deg: None,
        speed_mps: None,
        max_turn_rate_deg_s: None,
    }];
    let explicit = resolve_named(&spec, 0, "bench-scale")?;
    Ok(World::build_with(&explicit, Arc::new(NoCurrent))?)
}

/// `n` sensors uniform over a square of `side` m on straight paths, sharing one model.
fn synthetic_network(rng: &mut ChaCha8Rng, n: usize, side: f64) -> SensorNetwork {
    let model: Arc<dyn SensorModel> = Arc::new(PowerLawSensor { k: 100.0, alpha: 4.0, noise_sigma: 0.03 });
    let sensors = (0..n)
        .map(|_| {
            let origin = Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side));
            let (speed, heading) = (rng.random_range(0.3..1.0), rng.random_range(0.0..std::f64::consts::TAU));
            let velocity = Vec2::new(heading.cos(), heading.sin()) * speed;
            Sensor { model: model.clone(), trajectory: SensorTrajectory::Linear { origin, velocity, t_ref: 0.0 } }
        })
        .collect();
    SensorNetwork::new(sensors)
}

/// `m` vehicles at 2 m/s, each from a uniform start to a goal 20–30 km away inside S.
fn synthetic_fleet(rng: &mut ChaCha8Rng, m: usize, side: f64, max_turn_rate: f64) -> Vec<VehicleSetup> {
    let margin = 5_000.0f64.min(side / 4.0);
    (0..m)
        .map(|_| {
            let start = Vec2::new(rng.random_range(margin..side - margin), rng.random_range(margin..side - margin));
            let (d, a) = (rng.random_range(20_000.0..30_000.0), rng.random_range(0.0..std::f64::consts::TAU));
            let goal = (start + Vec2::new(a.cos(), a.sin()) * d).map(|c| c.clamp(margin, side - margin));
            let course = (goal - start).try_normalize(0.0).unwrap_or(Vec2::new(1.0, 0.0));
            VehicleSetup { start, goal: Some(goal), course, speed: 2.0, max_turn_rate }
        })
        .collect()
}

/// Least squares of ln(step time) = a + b·ln n + c·ln m over the points: (b, c).
fn scaling_exponents(points: &[Point]) -> Option<(f64, f64)> {
    let rows: Vec<[f64; 3]> = points
        .iter()
        .filter(|p| p.step_s.is_finite() && p.step_s > 0.0)
        .map(|p| [(p.sensors as f64).ln(), (p.vehicles as f64).ln(), p.step_s.ln()])
        .collect();
    let distinct = |k: usize| {
        let mut v: Vec<u64> = rows.iter().map(|r| r[k].to_bits()).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    if rows.len() < 3 || distinct(0) < 2 || distinct(1) < 2 {
        return None;
    }
    // Normal equations of [1, x, y]·(a, b, c) = z, centred (so a drops out).
    let mean = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
    let (mx, my, mz) = (mean(0), mean(1), mean(2));
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for r in &rows {
        let (x, y, z) = (r[0] - mx, r[1] - my, r[2] - mz);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * z;
        syz += y * z;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() < 1e-12 {
        return None;
    }
    Some(((sxz * syy - syz * sxy) / det, (syz * sxx - sxz * sxy) / det))
}
