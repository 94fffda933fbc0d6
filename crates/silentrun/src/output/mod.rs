//! Output folders read back: what `silentrun run` and `silentrun compare`
//! wrote, parsed and checked, so that figures are drawn from the saved
//! files alone.
//!
//! A run folder holds trajectories.csv, sensors.csv, obstacles.csv,
//! metrics.json and scenario.resolved.toml; [`RunOutput::load`] rebuilds the
//! [`World`] from the resolved scenario, parses the trajectories into one
//! series per vehicle and checks the sensor and obstacle files against the
//! world. [`RunOutput::from_run`] builds the same value from a simulation in
//! memory by passing the rows through the CSV text that `run` writes, so
//! figures drawn right after a run equal those drawn later from its folder.

use crate::error::{Error, Result};
use crate::geometry::Vec2;
use crate::metrics::{FleetMetrics, VehicleMetrics};
use crate::planner::Strategy;
use crate::scenario::{ScenarioSpec, resolve_named};
use crate::sim::{RunOutcome, TrajectoryRow, World};
use crate::vehicle::Telemetry;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The files of a run folder.
pub const RUN_FILES: [&str; 5] =
    ["scenario.resolved.toml", "trajectories.csv", "sensors.csv", "obstacles.csv", "metrics.json"];

/// metrics.json of a run folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// The scenario file the run was drawn from.
    pub scenario: String,
    /// Seed of every random draw.
    pub seed: u64,
    /// Index of the random streams.
    pub run: u64,
    /// The strategy that steered the fleet.
    pub strategy: Strategy,
    /// Planner step, s.
    pub time_step_s: f64,
    /// Detection threshold θ.
    pub detection_threshold: f64,
    /// Cap of E_tot in the exposure integral (None: no cap).
    pub exposure_cap: Option<f64>,
    /// Fleet totals.
    pub fleet: FleetMetrics,
    /// Per vehicle.
    pub vehicles: Vec<VehicleMetrics>,
}

impl RunMetrics {
    /// What `run` writes to metrics.json for `outcome` on `world`.
    pub fn new(world: &World, outcome: &RunOutcome, scenario: &str, run: u64) -> Self {
        Self {
            scenario: scenario.to_string(),
            seed: world.spec.seed,
            run,
            strategy: outcome.strategy,
            time_step_s: world.dt,
            detection_threshold: world.threshold,
            exposure_cap: world.exposure_cap.is_finite().then_some(world.exposure_cap),
            fleet: outcome.fleet.clone(),
            vehicles: outcome.vehicles.clone(),
        }
    }
}

/// One vehicle's rows of trajectories.csv, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleSeries {
    /// Vehicle index.
    pub vehicle: usize,
    /// The rows (the last one has `moving == false`).
    pub rows: Vec<TrajectoryRow>,
}

impl VehicleSeries {
    /// The last row at or before `t` (the first row before the series starts).
    pub fn row_at(&self, t: f64) -> Option<&TrajectoryRow> {
        let i = self.rows.partition_point(|r| r.t <= t + 1e-9);
        self.rows.get(i.saturating_sub(1))
    }

    /// The rows up to and including time `t`.
    pub fn rows_until(&self, t: f64) -> &[TrajectoryRow] {
        let i = self.rows.partition_point(|r| r.t <= t + 1e-9);
        &self.rows[..i.max(1).min(self.rows.len())]
    }

    /// Whether the rows carry actuator telemetry (dynamic vehicle models).
    pub fn has_telemetry(&self) -> bool {
        self.rows.iter().any(|r| r.telemetry.is_some())
    }
}

/// A run folder read back (or a run in memory), ready to draw.
#[derive(Debug)]
pub struct RunOutput {
    /// The folder it was read from (None: built in memory).
    pub dir: Option<PathBuf>,
    /// The world rebuilt from scenario.resolved.toml.
    pub world: World,
    /// trajectories.csv, one series per vehicle in vehicle order.
    pub vehicles: Vec<VehicleSeries>,
    /// metrics.json.
    pub metrics: RunMetrics,
}

fn read(dir: &Path, name: &str) -> Result<(PathBuf, String)> {
    let path = dir.join(name);
    let what = "read the run's output file (is this a `silentrun run` output folder?)";
    std::fs::read_to_string(&path).map(|s| (path.clone(), s)).map_err(|e| Error::io(&path, what, e))
}

fn data(path: &Path, message: String) -> Error {
    Error::Data { file: path.display().to_string(), message }
}

impl RunOutput {
    /// Reads a run folder: rebuilds the world from scenario.resolved.toml
    /// (its current field included), parses trajectories.csv and metrics.json,
    /// and checks sensors.csv and obstacles.csv against the world.
    pub fn load(dir: &Path) -> Result<Self> {
        for name in RUN_FILES {
            let p = dir.join(name);
            if !p.is_file() {
                let e = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
                return Err(Error::io(p, "read the run's output file (is this a `silentrun run` output folder?)", e));
            }
        }
        let scenario_path = dir.join("scenario.resolved.toml");
        let spec = ScenarioSpec::load(&scenario_path)?;
        let file = scenario_path.display().to_string();
        let explicit = resolve_named(&spec, 0, &file)?;
        let current = crate::currents::build::build_current(explicit.spec(), &file, &mut |_| {})?;
        let world = World::build_with(&explicit, current.field.clone())?;

        let (path, text) = read(dir, "metrics.json")?;
        let metrics: RunMetrics =
            serde_json::from_str(&text).map_err(|e| data(&path, format!("not a run's metrics.json: {e}")))?;
        if metrics.vehicles.len() != world.vehicles.len() {
            return Err(data(
                &path,
                format!(
                    "{} vehicles, but scenario.resolved.toml has {}: the folder mixes files of different runs",
                    metrics.vehicles.len(),
                    world.vehicles.len()
                ),
            ));
        }
        let (path, text) = read(dir, "trajectories.csv")?;
        let vehicles = parse_trajectories(&text, &path.display().to_string(), world.vehicles.len())?;
        let (path, text) = read(dir, "sensors.csv")?;
        check_sensors(&world, &text, &path)?;
        let (path, text) = read(dir, "obstacles.csv")?;
        check_obstacles(&world, &text, &path)?;
        Ok(Self { dir: Some(dir.to_path_buf()), world, vehicles, metrics })
    }

    /// The output of a simulation in memory: the rows pass through the CSV
    /// text that `run` writes (the same rounding), so the figures equal those
    /// that [`RunOutput::load`] gives for the folder.
    pub fn from_run(
        world: World,
        rows: &[TrajectoryRow],
        outcome: &RunOutcome,
        scenario: &str,
        run: u64,
    ) -> Result<Self> {
        let text = crate::io::trajectories_csv(rows);
        let vehicles = parse_trajectories(&text, "trajectories.csv", world.vehicles.len())?;
        let metrics = RunMetrics::new(&world, outcome, scenario, run);
        Ok(Self { dir: None, world, vehicles, metrics })
    }

    /// The last time in the trajectories (tf of the run), s.
    pub fn t_end(&self) -> f64 {
        self.vehicles.iter().filter_map(|v| v.rows.last()).map(|r| r.t).fold(self.world.t0, f64::max)
    }

    /// Whether any vehicle's rows carry actuator telemetry.
    pub fn has_telemetry(&self) -> bool {
        self.vehicles.iter().any(VehicleSeries::has_telemetry)
    }

    /// The obstacles vehicle `j` knew at time `t` (indices into
    /// `world.obstacles`): those within the sensing range of a position it
    /// planned from at or before `t`, the simulator's rule. Checked against
    /// the known_obstacles column.
    pub fn known_obstacles_at(&self, j: usize, t: f64) -> Result<Vec<usize>> {
        let series = &self.vehicles[j];
        let rows = series.rows_until(t);
        let mut known = vec![false; self.world.obstacles.len()];
        for r in rows.iter().filter(|r| r.moving) {
            for (i, o) in self.world.obstacles.iter().enumerate() {
                if !known[i] && o.distance(r.position) <= self.world.sensing_range {
                    known[i] = true;
                }
            }
        }
        let ids: Vec<usize> = (0..known.len()).filter(|&i| known[i]).collect();
        if let Some(last) = rows.last() {
            if last.known_obstacles != ids.len() {
                return Err(Error::Data {
                    file: "trajectories.csv".into(),
                    message: format!(
                        "vehicle {j} at t = {} s: known_obstacles is {}, but its path passes within the sensing \
                         range of {} obstacles of scenario.resolved.toml",
                        last.t,
                        last.known_obstacles,
                        ids.len()
                    ),
                });
            }
        }
        Ok(ids)
    }

    /// Whether vehicle `j` is under way at `t`: it has not arrived at or
    /// before `t` (the simulator recovers a vehicle when it arrives).
    pub fn under_way_at(&self, j: usize, t: f64) -> bool {
        self.metrics.vehicles[j].arrival_time_s.is_none_or(|a| a > t + 1e-9)
    }

    /// Positions of the vehicles other than `j` still under way at `t` (the
    /// vehicles that repel `j` then).
    pub fn others_at(&self, j: usize, t: f64) -> Vec<Vec2> {
        self.vehicles
            .iter()
            .filter(|v| v.vehicle != j && self.under_way_at(v.vehicle, t))
            .filter_map(|v| v.row_at(t).map(|r| r.position))
            .collect()
    }
}

fn cell<T: std::str::FromStr>(cells: &[&str], col: usize, line: usize, file: &str) -> Result<T> {
    let name = crate::io::TRAJECTORY_HEADER.split(',').nth(col).unwrap_or("?");
    cells[col].parse::<T>().map_err(|_| Error::Data {
        file: file.to_string(),
        message: format!("line {line}, column `{name}`: `{}` is not a number", cells[col]),
    })
}

fn flag(cells: &[&str], col: usize, line: usize, file: &str) -> Result<bool> {
    match cells[col] {
        "0" => Ok(false),
        "1" => Ok(true),
        other => {
            let name = crate::io::TRAJECTORY_HEADER.split(',').nth(col).unwrap_or("?");
            Err(Error::Data {
                file: file.to_string(),
                message: format!("line {line}, column `{name}`: `{other}` is not 0 or 1"),
            })
        }
    }
}

/// Parses trajectories.csv (header [`crate::io::TRAJECTORY_HEADER`]) into
/// one series per vehicle for a fleet of `vehicles`; `file` names it in errors.
pub fn parse_trajectories(text: &str, file: &str, vehicles: usize) -> Result<Vec<VehicleSeries>> {
    let err = |message: String| Error::Data { file: file.to_string(), message };
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").trim_end();
    if header != crate::io::TRAJECTORY_HEADER {
        return Err(err(format!(
            "line 1: the header is `{header}`, expected `{}` (a trajectories.csv of this version of silentrun)",
            crate::io::TRAJECTORY_HEADER
        )));
    }
    let columns = crate::io::TRAJECTORY_HEADER.split(',').count();
    let mut out: Vec<VehicleSeries> =
        (0..vehicles).map(|vehicle| VehicleSeries { vehicle, rows: Vec::new() }).collect();
    let mut cells: Vec<&str> = Vec::with_capacity(columns);
    for (k, raw) in lines.enumerate() {
        let line = k + 2;
        let raw = raw.trim_end();
        if raw.is_empty() {
            continue;
        }
        cells.clear();
        cells.extend(raw.split(','));
        if cells.len() != columns {
            return Err(err(format!("line {line}: {} cells, expected {columns}", cells.len())));
        }
        let t: f64 = cell(&cells, 0, line, file)?;
        let vehicle: usize = cell(&cells, 1, line, file)?;
        if vehicle >= vehicles {
            return Err(err(format!(
                "line {line}: vehicle {vehicle}, but scenario.resolved.toml has {vehicles} vehicles"
            )));
        }
        let f = |col: usize| cell::<f64>(&cells, col, line, file);
        let e_noisy = if cells[11].is_empty() { f64::NAN } else { f(11)? };
        let telemetry = if cells[16..].iter().all(|c| c.is_empty()) {
            None
        } else {
            Some(Telemetry {
                rpm: f(16)?,
                rudder_deg: f(17)?,
                u_mps: f(18)?,
                v_mps: f(19)?,
                r_deg_s: f(20)?,
                saturated_s: 0.0,
            })
        };
        let row = TrajectoryRow {
            t,
            vehicle,
            position: Vec2::new(f(2)?, f(3)?),
            heading: crate::units::wrap_angle((90.0 - f(4)?).to_radians()),
            velocity: Vec2::new(f(6)?, f(7)?),
            current: Vec2::new(f(8)?, f(9)?),
            e_tot: f(10)?,
            e_noisy,
            detection: flag(&cells, 12, line, file)?,
            escaping: flag(&cells, 13, line, file)?,
            known_obstacles: cell(&cells, 14, line, file)?,
            moving: flag(&cells, 15, line, file)?,
            telemetry,
        };
        let series = &mut out[vehicle].rows;
        if series.last().is_some_and(|p| p.t >= t) {
            return Err(err(format!("line {line}: vehicle {vehicle} goes back in time (t = {t} s)")));
        }
        series.push(row);
    }
    if let Some(v) = out.iter().find(|v| v.rows.is_empty()) {
        return Err(err(format!("no rows for vehicle {}", v.vehicle)));
    }
    Ok(out)
}

/// The tolerance of positions read back from the CSV files (written to the mm), m.
const CSV_TOLERANCE_M: f64 = 0.01;

fn numbers(line: &str, line_no: usize, expected: usize, path: &Path) -> Result<Vec<f64>> {
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != expected {
        return Err(data(path, format!("line {line_no}: {} cells, expected {expected}", cells.len())));
    }
    cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            c.parse::<f64>().map_err(|_| data(path, format!("line {line_no}, cell {}: `{c}` is not a number", i + 1)))
        })
        .collect()
}

fn check_sensors(world: &World, text: &str, path: &Path) -> Result<()> {
    const HEADER: &str = "sensor,k,alpha,noise_sigma,t_s,x_m,y_m";
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").trim_end();
    if header != HEADER {
        return Err(data(path, format!("line 1: the header is `{header}`, expected `{HEADER}`")));
    }
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v = numbers(line.trim_end(), k + 2, 7, path)?;
        let i = v[0] as usize;
        let Some(sensor) = world.network.sensors.get(i) else {
            return Err(data(
                path,
                format!("line {}: sensor {i}, but scenario.resolved.toml has {}", k + 2, world.network.sensors.len()),
            ));
        };
        let p = sensor.trajectory.position(v[4]);
        if (p - Vec2::new(v[5], v[6])).norm() > CSV_TOLERANCE_M {
            return Err(data(
                path,
                format!(
                    "line {}: sensor {i} at t = {} s is at ({}, {}) m, but scenario.resolved.toml puts it at \
                     ({:.3}, {:.3}) m: the folder mixes files of different runs",
                    k + 2,
                    v[4],
                    v[5],
                    v[6],
                    p.x,
                    p.y
                ),
            ));
        }
    }
    Ok(())
}

fn check_obstacles(world: &World, text: &str, path: &Path) -> Result<()> {
    const HEADER: &str = "obstacle,vertex,x_m,y_m";
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").trim_end();
    if header != HEADER {
        return Err(data(path, format!("line 1: the header is `{header}`, expected `{HEADER}`")));
    }
    let mut count = 0;
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v = numbers(line.trim_end(), k + 2, 4, path)?;
        let (i, n) = (v[0] as usize, v[1] as usize);
        let vertex = world.obstacles.get(i).and_then(|o| o.vertices().get(n));
        match vertex {
            Some(q) if (q - Vec2::new(v[2], v[3])).norm() <= CSV_TOLERANCE_M => count += 1,
            _ => {
                return Err(data(
                    path,
                    format!(
                        "line {}: obstacle {i} vertex {n} at ({}, {}) m is not in scenario.resolved.toml: the \
                         folder mixes files of different runs",
                        k + 2,
                        v[2],
                        v[3]
                    ),
                ));
            }
        }
    }
    let expected: usize = world.obstacles.iter().map(|o| o.vertices().len()).sum();
    if count != expected {
        return Err(data(path, format!("{count} vertices, but scenario.resolved.toml has {expected}")));
    }
    Ok(())
}

/// Mean, sample standard deviation and range of a metric over runs (compare.json's `Stat`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// Least value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// One strategy's row of compare.json's summary (the fields the figures use).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareStrategy {
    /// The strategy.
    pub strategy: Strategy,
    /// Mean exposure per vehicle, E·m.
    pub exposure_mean_e_m: Spread,
    /// Fleet power in the paper's convention, km²/s.
    pub power_paper_km2_per_s: Spread,
    /// Vehicles detected per run.
    pub detections: Spread,
    /// Vehicles arrived per run.
    pub arrivals: Spread,
    /// Table I's values (exposure, power, detections).
    pub paper_table_i: Option<[f64; 3]>,
}

/// compare.json (the fields the figures use).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareSummary {
    /// Seed of every draw.
    pub seed: u64,
    /// Number of runs R.
    pub runs: usize,
    /// Per strategy.
    pub summary: Vec<CompareStrategy>,
}

/// optimal.json beside compare.json (the fields the figures use).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimalBound {
    /// Grid spacing of the space–time solver, m.
    pub h_m: f64,
    /// Mean optimal exposure per vehicle over all runs, E·m.
    pub optimum_mean_e_m: f64,
}

/// A compare folder read back.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOutput {
    /// The folder it was read from.
    pub dir: PathBuf,
    /// compare.json.
    pub report: CompareSummary,
    /// optimal.json, when `compare --optimal` wrote one.
    pub optimal: Option<OptimalBound>,
}

impl CompareOutput {
    /// Reads compare.json (and optimal.json when present) from a compare folder.
    pub fn load(dir: &Path) -> Result<Self> {
        let path = dir.join("compare.json");
        let what = "read the compare report (is this a `silentrun compare` output folder?)";
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, what, e))?;
        let report: CompareSummary =
            serde_json::from_str(&text).map_err(|e| data(&path, format!("not a compare report: {e}")))?;
        if report.summary.is_empty() {
            return Err(data(&path, "the summary lists no strategy".into()));
        }
        let opt_path = dir.join("optimal.json");
        let optimal = if opt_path.is_file() {
            let text =
                std::fs::read_to_string(&opt_path).map_err(|e| Error::io(&opt_path, "read the optimal summary", e))?;
            Some(
                serde_json::from_str(&text)
                    .map_err(|e| data(&opt_path, format!("not an optimal summary of `compare --optimal`: {e}")))?,
            )
        } else {
            None
        };
        Ok(Self { dir: dir.to_path_buf(), report, optimal })
    }
}
