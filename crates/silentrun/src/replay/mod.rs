//! An interactive replay of one run as a single, self-contained HTML page.
//!
//! [`replay_html`] samples a run (the world, its trajectory rows and its
//! metrics) at a fixed frame interval and embeds the samples as JSON in a page
//! that plays them on a `<canvas>` with plain JavaScript: vehicles, their paths,
//! sensors with their detection radii, obstacles once sensed, detections, the
//! E_tot heat map and the current field. The page loads nothing: no network,
//! no external scripts, styles or fonts, and its Content-Security-Policy
//! blocks (and reports) any request. The same inputs give the same bytes.
//!
//! Sampling: frame i is at `t0 + i·Δ` (the last one at tf). A vehicle's sample
//! at a frame is its row at the latest step at or before the frame's time;
//! its last row (arrival or tf) is appended as a final sample. Sensor positions
//! are sampled at every frame; the page interpolates linearly between frames
//! and computes E_tot = Σ K/d^α (d in km) on a coarse grid from them. Obstacles
//! are shown from the first step at which any vehicle under way came within
//! the sensing range (the simulator's rule). Currents are sampled on a coarse
//! grid at a few times across the run and interpolated linearly in time.
//!
//! The page's self-test: opened as `replay.html#selftest` it draws frame 0 and
//! a later frame and writes a JSON verdict (non-background pixels, changed
//! pixels, resource requests) into `<pre id="selftest-result">` and the title.
//! `replay.html#t=SECONDS` opens it SECONDS after t0.

use crate::error::{Error, FieldError, Result};
use crate::geometry::Vec2;
use crate::metrics::{FleetMetrics, VehicleMetrics};
use crate::sim::{RunOutcome, TrajectoryRow, World};
use serde::Serialize;

const TEMPLATE: &str = include_str!("replay.html");
const STYLE: &str = include_str!("replay.css");
const SCRIPT: &str = include_str!("replay.js");

/// The id of the `<script type="application/json">` element holding the data.
pub const DATA_ELEMENT_ID: &str = "replay-data";

/// Version tag of the embedded JSON (its `format` field).
pub const DATA_FORMAT: &str = "silentrun-replay/1";

/// How a run is sampled for its replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayOptions {
    /// Time between frames, s (vehicle and sensor positions are sampled once per frame).
    pub frame_interval_s: f64,
    /// Cells of the E_tot heat map along x (along y in proportion, equal aspect).
    pub heat_grid: usize,
    /// Arrows of the current field along x and y.
    pub current_grid: [usize; 2],
    /// Times across [t0, tf] at which the current field is sampled (≥ 1).
    pub current_times: usize,
    /// Page title and heading.
    pub title: String,
}

impl Default for ReplayOptions {
    /// 30 s frames (the default 6 h run gives about 0.3 MB), a 150-cell heat map,
    /// 18 × 16 current arrows sampled every 30 min of the default run.
    fn default() -> Self {
        Self {
            frame_interval_s: 30.0,
            heat_grid: 150,
            current_grid: [18, 16],
            current_times: 13,
            title: "silentrun replay".to_string(),
        }
    }
}

#[derive(Serialize)]
struct Data<'a> {
    format: &'static str,
    title: &'a str,
    strategy: String,
    seed: u64,
    region: [f64; 2],
    t0: f64,
    tf: f64,
    dt: f64,
    frame_interval_s: f64,
    frame_count: usize,
    threshold: f64,
    exposure_cap: Option<f64>,
    sensing_range_m: f64,
    heat_grid: [usize; 2],
    sensors: Vec<SensorData>,
    obstacles: Vec<ObstacleData>,
    vehicles: Vec<VehicleData<'a>>,
    currents: CurrentData,
    fleet: &'a FleetMetrics,
}

#[derive(Serialize)]
struct SensorData {
    k: f64,
    alpha: f64,
    /// Where K/d^α = θ, m.
    radius_m: f64,
    /// Positions at every frame, m (rounded to 1 m).
    x: Vec<i64>,
    y: Vec<i64>,
}

#[derive(Serialize)]
struct ObstacleData {
    vertices: Vec<[i64; 2]>,
    sensed_t: Option<f64>,
    sensed_by: Option<usize>,
}

#[derive(Serialize)]
struct Detection {
    t: f64,
    x: i64,
    y: i64,
}

#[derive(Serialize)]
struct VehicleData<'a> {
    start: [i64; 2],
    goal: Option<[i64; 2]>,
    /// Time of the last sample (arrival or tf), s.
    t_end: f64,
    /// Samples at frames before t_end, then the last row, m and rad.
    x: Vec<i64>,
    y: Vec<i64>,
    heading: Vec<f64>,
    detection: Option<Detection>,
    metrics: Option<&'a VehicleMetrics>,
}

#[derive(Serialize)]
struct CurrentData {
    nx: usize,
    ny: usize,
    times: Vec<f64>,
    /// Per time, row-major from the south-west cell (x fastest), m/s.
    u: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    max_speed: f64,
}

/// `x` rounded to `1/per` (the nearest double to k/per, which prints short), never -0.
fn round_to(x: f64, per: f64) -> f64 {
    (x * per).round() / per + 0.0
}

/// Metres, rounded to whole metres (JSON integers are shorter).
fn m1(x: f64) -> i64 {
    x.round() as i64
}

fn invalid(field: &str, problem: String, fix: &str) -> Error {
    Error::Invalid { file: "replay options".to_string(), error: FieldError::new(field, problem, fix) }
}

fn check(options: &ReplayOptions) -> Result<()> {
    let f = options.frame_interval_s;
    if !(f.is_finite() && f > 0.0) {
        return Err(invalid("frame_interval_s", format!("{f} is not a positive time"), "use e.g. 30 (seconds)"));
    }
    if options.heat_grid < 2 {
        return Err(invalid("heat_grid", format!("{} cells", options.heat_grid), "use at least 2 (e.g. 150)"));
    }
    if options.current_grid.iter().any(|&n| n < 1) {
        return Err(invalid(
            "current_grid",
            format!("{} × {} arrows", options.current_grid[0], options.current_grid[1]),
            "use at least 1 × 1",
        ));
    }
    if options.current_times < 1 {
        return Err(invalid("current_times", "0 times".to_string(), "use at least 1"));
    }
    Ok(())
}

/// The frame times: t0, t0 + Δ, … and tf last.
fn frame_times(t0: f64, tf: f64, interval: f64) -> Vec<f64> {
    let n = ((tf - t0) / interval - 1e-9).ceil().max(0.0) as usize;
    (0..=n).map(|i| (t0 + i as f64 * interval).min(tf)).collect()
}

/// Each obstacle's first sensing: (time, vehicle), by the simulator's rule
/// (a vehicle under way at t_k senses an obstacle within the sensing range).
fn first_sensings(world: &World, rows: &[TrajectoryRow]) -> Vec<Option<(f64, usize)>> {
    let mut first: Vec<Option<(f64, usize)>> = vec![None; world.obstacles.len()];
    for r in rows.iter().filter(|r| r.moving) {
        for (i, o) in world.obstacles.iter().enumerate() {
            let earlier = first[i].is_some_and(|(t, v)| (t, v) <= (r.t, r.vehicle));
            if !earlier && o.distance(r.position) <= world.sensing_range {
                first[i] = Some((r.t, r.vehicle));
            }
        }
    }
    first
}

fn vehicle_data<'a>(
    world: &World,
    j: usize,
    rows: &[&TrajectoryRow],
    frames: &[f64],
    metrics: Option<&'a VehicleMetrics>,
) -> VehicleData<'a> {
    let setup = &world.vehicles[j];
    let pt = |p: Vec2| [m1(p.x), m1(p.y)];
    let (mut x, mut y, mut heading) = (Vec::new(), Vec::new(), Vec::new());
    let mut push = |r: &TrajectoryRow| {
        x.push(m1(r.position.x));
        y.push(m1(r.position.y));
        heading.push(round_to(crate::units::wrap_angle(r.heading), 1e3));
    };
    let t_end = rows.last().map_or(world.t0, |r| r.t);
    let eps = 1e-6 * world.dt;
    for &ft in frames.iter().take_while(|&&ft| ft < t_end - eps) {
        let k = rows.partition_point(|r| r.t <= ft + eps);
        if k > 0 {
            push(rows[k - 1]);
        }
    }
    if let Some(last) = rows.last() {
        push(last);
    }
    let detection =
        rows.iter().find(|r| r.detection).map(|r| Detection { t: r.t, x: m1(r.position.x), y: m1(r.position.y) });
    VehicleData { start: pt(setup.start), goal: setup.goal.map(pt), t_end, x, y, heading, detection, metrics }
}

fn current_data(world: &World, options: &ReplayOptions) -> CurrentData {
    let [nx, ny] = options.current_grid;
    let (t0, tf) = (world.t0, world.t_final());
    let n = options.current_times;
    let times: Vec<f64> =
        (0..n).map(|i| if n == 1 { t0 } else { round_to(t0 + (tf - t0) * i as f64 / (n - 1) as f64, 1e3) }).collect();
    let (cw, ch) = (world.region.width / nx as f64, world.region.height / ny as f64);
    let mut max_speed: f64 = 0.0;
    let (mut u, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for &t in &times {
        let (mut ut, mut vt) = (Vec::with_capacity(nx * ny), Vec::with_capacity(nx * ny));
        for iy in 0..ny {
            for ix in 0..nx {
                let q = Vec2::new((ix as f64 + 0.5) * cw, (iy as f64 + 0.5) * ch);
                let c = world.current.velocity(q, t);
                let c = if c.x.is_finite() && c.y.is_finite() { c } else { Vec2::zeros() };
                max_speed = max_speed.max(c.norm());
                ut.push(round_to(c.x, 1e3));
                vt.push(round_to(c.y, 1e3));
            }
        }
        u.push(ut);
        v.push(vt);
    }
    CurrentData { nx, ny, times, u, v, max_speed: round_to(max_speed, 1e3) }
}

/// JSON safe inside a `<script>` element: `<` (hence `</script>` and `<!--`)
/// appears only inside JSON strings, where `\u003c` means the same.
fn script_safe_json(json: &str) -> String {
    json.replace('<', "\\u003c")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The replay page of one run: `world` as simulated, the `rows` a
/// [`crate::sim::TrajectoryLog`] recorded, and the run's metrics. Returns one
/// self-contained HTML document (see the module documentation).
///
/// Errors: [`Error::Invalid`] for options out of range.
pub fn replay_html(
    world: &World,
    rows: &[TrajectoryRow],
    outcome: &RunOutcome,
    options: &ReplayOptions,
) -> Result<String> {
    check(options)?;
    let (t0, tf) = (world.t0, world.t_final());
    let frames = frame_times(t0, tf, options.frame_interval_s);

    let sensors = world
        .network
        .sensors()
        .iter()
        .zip(&world.spec.sensors.list)
        .map(|(s, spec)| {
            let radius_km = (spec.k / world.threshold).powf(1.0 / spec.alpha);
            let positions: Vec<Vec2> = frames.iter().map(|&t| s.trajectory.position(t)).collect();
            SensorData {
                k: spec.k,
                alpha: spec.alpha,
                radius_m: if radius_km.is_finite() { round_to(radius_km * 1000.0, 10.0) } else { 0.0 },
                x: positions.iter().map(|p| m1(p.x)).collect(),
                y: positions.iter().map(|p| m1(p.y)).collect(),
            }
        })
        .collect();

    let sensed = first_sensings(world, rows);
    let obstacles = world
        .obstacles
        .iter()
        .zip(sensed)
        .map(|(o, s)| ObstacleData {
            vertices: o.vertices().iter().map(|v| [m1(v.x), m1(v.y)]).collect(),
            sensed_t: s.map(|s| s.0),
            sensed_by: s.map(|s| s.1),
        })
        .collect();

    let mut per_vehicle: Vec<Vec<&TrajectoryRow>> = vec![Vec::new(); world.vehicles.len()];
    for r in rows {
        if let Some(v) = per_vehicle.get_mut(r.vehicle) {
            v.push(r);
        }
    }
    for v in &mut per_vehicle {
        v.sort_by(|a, b| a.t.total_cmp(&b.t));
    }
    let vehicles = per_vehicle
        .iter()
        .enumerate()
        .map(|(j, r)| vehicle_data(world, j, r, &frames, outcome.vehicles.iter().find(|m| m.vehicle == j)))
        .collect();

    let ny_heat = ((options.heat_grid as f64 * world.region.height / world.region.width).round() as usize).max(2);
    let data = Data {
        format: DATA_FORMAT,
        title: &options.title,
        strategy: outcome.strategy.to_string(),
        seed: world.spec.seed,
        region: [world.region.width, world.region.height],
        t0,
        tf,
        dt: world.dt,
        frame_interval_s: options.frame_interval_s,
        frame_count: frames.len(),
        threshold: world.threshold,
        exposure_cap: world.exposure_cap.is_finite().then_some(world.exposure_cap),
        sensing_range_m: world.sensing_range,
        heat_grid: [options.heat_grid, ny_heat],
        sensors,
        obstacles,
        vehicles,
        currents: current_data(world, options),
        fleet: &outcome.fleet,
    };
    let json = serde_json::to_string(&data).map_err(|e| Error::Data {
        file: "replay".to_string(),
        message: format!("cannot serialise the replay data: {e}"),
    })?;
    let title = html_escape(&options.title);
    let data = script_safe_json(&json);
    Ok(fill(
        TEMPLATE,
        &[("TITLE", &title), ("STYLE", STYLE), ("SCRIPT", SCRIPT), ("DATA_ID", DATA_ELEMENT_ID), ("DATA", &data)],
    ))
}

/// Replaces each `{{NAME}}` of `template` in one pass (inserted text is not rescanned).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        match after.find("}}").and_then(|j| values.iter().find(|v| v.0 == &after[..j]).map(|v| (j, v.1))) {
            Some((j, value)) => {
                out.push_str(value);
                rest = &after[j + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests;
