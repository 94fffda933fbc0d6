//! A run folder, written and read back by [`RunOutput`].
//!
//! The folder holds trajectories.csv, sensors.csv, obstacles.csv,
//! metrics.json and scenario.resolved.toml. [`RunOutput::load`] rebuilds the
//! [`World`] from the resolved scenario, parses the trajectories into one
//! series per vehicle and checks the sensor and obstacle files against the
//! world; [`RunOutput::from_simulation`] builds the same value from a run in
//! memory, its rows at the precision the files keep, so that figures drawn
//! from either are the same. `load` then `write` gives the same bytes.

use super::csv_rows::{
    OBSTACLE_HEADER, ObstacleRecord, SENSOR_HEADER, SensorRecord, TRAJECTORY_HEADER, TrajectoryRecord, csv_lines,
    from_csv, to_csv, write_csv, write_csv_lines,
};
use super::{FileDigest, KeyOrder, ManifestFile, create_dir, read_json, write_json_unsynced, write_unsynced_with};
use crate::error::{Error, Result};
use crate::frames::GeoTable;
use crate::geometry::Vec2;
use crate::metrics::{FleetMetrics, VehicleMetrics};
use crate::planner::Strategy;
use crate::potential::Potential;
use crate::registry::Registry;
use crate::scenario::{ScenarioSpec, resolve_named};
use crate::sim::{Moved, Observer, RunOutcome, Stopped, TrajectoryLog, TrajectoryRow, World, simulate};
use crate::units::{math_rad_to_course_deg, wrap_angle};
use crate::vehicle::Telemetry;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The files of a run folder (currents.json describes the current field for
/// independent checks; the world is rebuilt from the scenario).
pub const RUN_FILES: [&str; 6] =
    ["scenario.resolved.toml", "trajectories.csv", "sensors.csv", "obstacles.csv", "metrics.json", "currents.json"];

/// The run on the Earth (written when the scenario places S on the Earth).
pub const GEOJSON_FILE: &str = "run.geojson";

/// metrics.json of a run folder (keys sorted alphabetically at every level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RunMetrics {
    /// The scenario file the run was drawn from.
    pub scenario: String,
    /// Seed of every random draw.
    pub seed: u64,
    /// Index of the random streams.
    pub run: u64,
    /// The strategy that steered the fleet.
    pub strategy: String,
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
    /// The metrics of `outcome` on `world`, run `run` of the scenario file `scenario`.
    pub fn new(world: &World, outcome: &RunOutcome, scenario: &str, run: u64) -> Self {
        Self {
            scenario: scenario.to_string(),
            seed: world.spec.seed,
            run,
            strategy: outcome.strategy.clone(),
            time_step_s: world.dt,
            detection_threshold: world.threshold,
            exposure_cap: world.exposure_cap.is_finite().then_some(world.exposure_cap),
            fleet: outcome.fleet.clone(),
            vehicles: outcome.vehicles.clone(),
        }
    }

    /// The outcome these metrics describe.
    pub fn outcome(&self) -> RunOutcome {
        RunOutcome { strategy: self.strategy.clone(), vehicles: self.vehicles.clone(), fleet: self.fleet.clone() }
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

/// Rows [`RunOutput::simulate`] converts to records and lines at a time
/// (about half a millisecond of work: fine enough to follow the simulation
/// closely).
pub const RECORD_CHUNK_ROWS: usize = 1024;

/// The rows of a run being simulated, handed to the rayon pool as records
/// every [`RECORD_CHUNK_ROWS`] rows (see [`RunOutput::simulate`]).
struct StreamedLog<'s, 'a> {
    log: TrajectoryLog,
    /// Chunks handed over so far (the next one's index).
    chunks: usize,
    scope: &'a rayon::Scope<'s>,
    frame: Option<&'s GeoTable>,
    /// Where the converted chunks are put together.
    converted: &'s std::sync::Mutex<Assembly>,
}

/// A chunk of rows made records, and those records as trajectories.csv's lines.
struct ConvertedChunk {
    index: usize,
    records: Vec<TrajectoryRecord>,
    lines: Vec<u8>,
}

/// The converted chunks put together in order as they finish, by the tasks
/// that convert them (not after the simulation, on its thread: appending a
/// run's records is a copy of ≈ 20 MB into fresh memory).
struct Assembly {
    /// The index of the next chunk to append.
    next: usize,
    /// Chunks that finished before one of a lower index.
    waiting: std::collections::BTreeMap<usize, ConvertedChunk>,
    records: Vec<TrajectoryRecord>,
    lines: Vec<Vec<u8>>,
}

impl Assembly {
    /// Room for `rows` records (capped: a bound, not a promise, for huge fleets).
    fn with_capacity(rows: usize) -> Self {
        let rows = rows.min(1 << 20);
        Self {
            next: 0,
            waiting: Default::default(),
            records: Vec::with_capacity(rows),
            lines: Vec::with_capacity(rows.div_ceil(RECORD_CHUNK_ROWS)),
        }
    }

    /// Takes a finished chunk, and appends every chunk now in order.
    fn put(&mut self, chunk: ConvertedChunk) {
        self.waiting.insert(chunk.index, chunk);
        while let Some(chunk) = self.waiting.remove(&self.next) {
            self.records.extend(chunk.records);
            self.lines.push(chunk.lines);
            self.next += 1;
        }
    }
}

impl StreamedLog<'_, '_> {
    /// Hands a full chunk to the pool.
    fn convert_full(&mut self) {
        if self.log.rows.len() >= RECORD_CHUNK_ROWS {
            self.convert();
        }
    }

    /// Hands the rows logged so far to the pool.
    fn convert(&mut self) {
        if self.log.rows.is_empty() {
            return;
        }
        // The next chunk's rows sized at once: growing from empty would copy them
        // into fresh memory several times over (page faults, most of a run's).
        let rows = std::mem::replace(&mut self.log.rows, Vec::with_capacity(RECORD_CHUNK_ROWS));
        let (index, frame, converted) = (self.chunks, self.frame, self.converted);
        self.chunks += 1;
        self.scope.spawn(move |_| {
            let records: Vec<TrajectoryRecord> = rows.iter().map(|r| record_of(r, frame)).collect();
            let lines = csv_lines(&records);
            let chunk = ConvertedChunk { index, records, lines };
            converted.lock().unwrap_or_else(std::sync::PoisonError::into_inner).put(chunk);
        });
    }
}

impl Observer for StreamedLog<'_, '_> {
    fn moved(&mut self, e: &Moved) {
        self.log.moved(e);
        self.convert_full();
    }

    fn stopped(&mut self, e: &Stopped) {
        self.log.stopped(e);
        self.convert_full();
    }
}

/// A run folder (read back, or a run in memory), ready to write or draw.
#[derive(Debug)]
pub struct RunOutput {
    /// The folder it was read from (None: built in memory).
    pub dir: Option<PathBuf>,
    /// The world rebuilt from scenario.resolved.toml.
    pub world: World,
    /// The strategy that steered the run (looked up by name).
    pub strategy: Arc<dyn Strategy>,
    /// The rows of trajectories.csv in file order: as read, or as simulated
    /// (written at the file's precision either way).
    records: Vec<TrajectoryRecord>,
    /// The rows at the file's precision, one series per vehicle: read with
    /// the folder, or derived from the simulated rows when first needed.
    series: OnceLock<Vec<VehicleSeries>>,
    /// The records as trajectories.csv's lines (no header), in pieces in
    /// file order, when they were formatted beside the simulation
    /// ([`Self::simulate`]); None: formatted when written.
    lines: Option<Vec<Vec<u8>>>,
    /// metrics.json.
    pub metrics: RunMetrics,
}

/// Longitude and latitude of `q`, when S is placed on the Earth.
fn lon_lat(frame: Option<&GeoTable>, q: Vec2) -> (Option<f64>, Option<f64>) {
    frame.map(|f| f.to_geographic(q)).map_or((None, None), |p| (Some(p.lon_deg), Some(p.lat_deg)))
}

/// The record of a simulated row, at the precision trajectories.csv keeps.
fn record_of(r: &TrajectoryRow, frame: Option<&GeoTable>) -> TrajectoryRecord {
    let tel = r.telemetry;
    let (lon_deg, lat_deg) = lon_lat(frame, r.position);
    TrajectoryRecord {
        t_s: r.t,
        vehicle: r.vehicle,
        x_m: r.position.x,
        y_m: r.position.y,
        lon_deg,
        lat_deg,
        course_deg: math_rad_to_course_deg(r.heading),
        ground_speed_mps: r.velocity.norm(),
        vx_mps: r.velocity.x,
        vy_mps: r.velocity.y,
        current_u_mps: r.current.x,
        current_v_mps: r.current.y,
        e_tot: r.e_tot,
        e_noisy: r.e_noisy,
        detection: r.detection,
        escaping: r.escaping,
        known_obstacles: r.known_obstacles,
        moving: r.moving,
        rpm: tel.map(|d| d.rpm),
        rudder_deg: tel.map(|d| d.rudder_deg),
        u_mps: tel.map(|d| d.u_mps),
        v_mps: tel.map(|d| d.v_mps),
        r_deg_s: tel.map(|d| d.r_deg_s),
    }
}

/// The row a record stands for.
fn row_of(r: &TrajectoryRecord) -> TrajectoryRow {
    let telemetry = match (r.rpm, r.rudder_deg, r.u_mps, r.v_mps, r.r_deg_s) {
        (Some(rpm), Some(rudder_deg), Some(u_mps), Some(v_mps), Some(r_deg_s)) => {
            Some(Telemetry { rpm, rudder_deg, u_mps, v_mps, r_deg_s, saturated_s: 0.0 })
        }
        _ => None,
    };
    TrajectoryRow {
        t: r.t_s,
        vehicle: r.vehicle,
        position: Vec2::new(r.x_m, r.y_m),
        heading: wrap_angle((90.0 - r.course_deg).to_radians()),
        velocity: Vec2::new(r.vx_mps, r.vy_mps),
        current: Vec2::new(r.current_u_mps, r.current_v_mps),
        e_tot: r.e_tot,
        e_noisy: r.e_noisy,
        detection: r.detection,
        escaping: r.escaping,
        known_obstacles: r.known_obstacles,
        moving: r.moving,
        telemetry,
    }
}

/// Parses trajectories.csv into its records and one series per vehicle of a
/// fleet of `vehicles`; `file` names it in errors.
pub fn parse_trajectories(
    text: &str,
    file: &str,
    vehicles: usize,
) -> Result<(Vec<TrajectoryRecord>, Vec<VehicleSeries>)> {
    let records: Vec<TrajectoryRecord> = from_csv(text, TRAJECTORY_HEADER, file)?;
    let series = series_of(records.iter().map(row_of), file, vehicles)?;
    Ok((records, series))
}

/// The records of trajectories.csv as one series per vehicle of a fleet of
/// `vehicles`, checked (known vehicles, time going forward); `file` names
/// them in errors.
fn series_of(rows: impl IntoIterator<Item = TrajectoryRow>, file: &str, vehicles: usize) -> Result<Vec<VehicleSeries>> {
    let err = |message: String| Error::Data { file: file.to_string(), message };
    let mut out: Vec<VehicleSeries> =
        (0..vehicles).map(|vehicle| VehicleSeries { vehicle, rows: Vec::new() }).collect();
    for (k, row) in rows.into_iter().enumerate() {
        let line = k + 2;
        if row.vehicle >= vehicles {
            return Err(err(format!(
                "line {line}: vehicle {}, but scenario.resolved.toml has {vehicles} vehicles",
                row.vehicle
            )));
        }
        let series = &mut out[row.vehicle].rows;
        if series.last().is_some_and(|p| p.t >= row.t) {
            return Err(err(format!("line {line}: vehicle {} goes back in time (t = {} s)", row.vehicle, row.t)));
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

fn data(path: &Path, message: String) -> Error {
    Error::Data { file: path.display().to_string(), message }
}

fn read(dir: &Path, name: &str) -> Result<(PathBuf, String)> {
    let path = dir.join(name);
    let what = "read the run's output file (is this a `silentrun run` output folder?)";
    std::fs::read_to_string(&path).map(|s| (path.clone(), s)).map_err(|e| Error::io(&path, what, e))
}

/// sensors.csv of `world`: each sensor's model and the waypoints that
/// reproduce its trajectory over [t0, tf] by linear interpolation.
fn sensor_records(world: &World) -> Vec<SensorRecord> {
    let tf = world.t_final();
    let frame = world.geo_table();
    let mut out = Vec::new();
    for (i, sensor) in world.network.sensors().iter().enumerate() {
        let model = &world.spec.sensors.list[i];
        for (t, p) in sensor.trajectory.waypoints_over(world.t0, tf) {
            out.push(SensorRecord {
                sensor: i,
                k: model.k,
                alpha: model.alpha,
                noise_sigma: model.noise_sigma,
                t_s: t,
                x_m: p.x,
                y_m: p.y,
                lon_deg: lon_lat(frame, p).0,
                lat_deg: lon_lat(frame, p).1,
            });
        }
    }
    out
}

/// obstacles.csv of `world`: the vertices of each obstacle, counter-clockwise.
fn obstacle_records(world: &World) -> Vec<ObstacleRecord> {
    let frame = world.geo_table();
    let mut out = Vec::new();
    for (i, o) in world.obstacles.iter().enumerate() {
        for (k, v) in o.vertices().iter().enumerate() {
            let (lon_deg, lat_deg) = lon_lat(frame, *v);
            out.push(ObstacleRecord { obstacle: i, vertex: k, x_m: v.x, y_m: v.y, lon_deg, lat_deg });
        }
    }
    out
}

fn check_sensors(world: &World, text: &str, path: &Path) -> Result<()> {
    let file = path.display().to_string();
    for (k, r) in from_csv::<SensorRecord>(text, SENSOR_HEADER, &file)?.iter().enumerate() {
        let line = k + 2;
        let Some(sensor) = world.network.sensors().get(r.sensor) else {
            return Err(data(
                path,
                format!(
                    "line {line}: sensor {}, but scenario.resolved.toml has {}",
                    r.sensor,
                    world.network.sensors().len()
                ),
            ));
        };
        let p = sensor.trajectory.position(r.t_s);
        if (p - Vec2::new(r.x_m, r.y_m)).norm() > CSV_TOLERANCE_M {
            return Err(data(
                path,
                format!(
                    "line {line}: sensor {} at t = {} s is at ({}, {}) m, but scenario.resolved.toml puts it at \
                     ({:.3}, {:.3}) m: the folder mixes files of different runs",
                    r.sensor, r.t_s, r.x_m, r.y_m, p.x, p.y
                ),
            ));
        }
    }
    Ok(())
}

fn check_obstacles(world: &World, text: &str, path: &Path) -> Result<()> {
    let records = from_csv::<ObstacleRecord>(text, OBSTACLE_HEADER, &path.display().to_string())?;
    for (k, r) in records.iter().enumerate() {
        let vertex = world.obstacles.get(r.obstacle).and_then(|o| o.vertices().get(r.vertex));
        if !vertex.is_some_and(|q| (q - Vec2::new(r.x_m, r.y_m)).norm() <= CSV_TOLERANCE_M) {
            return Err(data(
                path,
                format!(
                    "line {}: obstacle {} vertex {} at ({}, {}) m is not in scenario.resolved.toml: the \
                     folder mixes files of different runs",
                    k + 2,
                    r.obstacle,
                    r.vertex,
                    r.x_m,
                    r.y_m
                ),
            ));
        }
    }
    let expected: usize = world.obstacles.iter().map(|o| o.vertices().len()).sum();
    if records.len() != expected {
        return Err(data(path, format!("{} vertices, but scenario.resolved.toml has {expected}", records.len())));
    }
    Ok(())
}

impl RunOutput {
    /// A run in memory: `rows` as the simulation recorded them. What it
    /// draws uses them at the precision trajectories.csv keeps, so figures
    /// drawn from it equal those drawn from the folder.
    pub fn from_simulation(
        world: World,
        strategy: Arc<dyn Strategy>,
        rows: &[TrajectoryRow],
        outcome: &RunOutcome,
        scenario: &str,
        run: u64,
    ) -> Result<Self> {
        let frame = world.geo_table();
        // In parallel (in order): the records are most of this function's time.
        let records = rows.par_iter().map(|r| record_of(r, frame)).collect();
        Self::from_records(world, strategy, records, outcome, scenario, run)
    }

    /// Simulates run `run` of `world` with `strategy` (telling `observer`
    /// every event too) and keeps it as a run in memory, as
    /// [`Self::from_simulation`] of the rows a [`TrajectoryLog`] records.
    /// The rows become trajectories.csv's records and lines while the
    /// simulation goes on: every [`RECORD_CHUNK_ROWS`] rows are converted on
    /// the rayon pool and appended in order by the task that finishes them,
    /// so the conversion runs beside the simulation instead of after it (call
    /// it on a worker of the pool, as the CLI does, for the simulation to
    /// share the pool's threads rather than contend with them). The records
    /// and lines do not depend on the pool's threads.
    pub fn simulate(
        world: World,
        strategy: Arc<dyn Strategy>,
        run: u64,
        scenario: &str,
        observer: &mut dyn Observer,
    ) -> Result<(Self, RunOutcome)> {
        let frame = world.geo_table();
        // Every vehicle on the water from t0 to tf: the most rows a run has.
        let most_rows = (world.steps + 1).saturating_mul(world.vehicles.len());
        let converted = std::sync::Mutex::new(Assembly::with_capacity(most_rows));
        let outcome = rayon::in_place_scope(|scope| {
            let mut log = StreamedLog { log: TrajectoryLog::default(), chunks: 0, scope, frame, converted: &converted };
            let outcome = simulate(&world, strategy.as_ref(), run, &mut (&mut log, observer));
            log.convert();
            outcome
        })?;
        let assembly = converted.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
        debug_assert!(assembly.waiting.is_empty(), "every chunk was converted and appended");
        let (records, lines) = (assembly.records, assembly.lines);
        let mut output = Self::from_records(world, strategy, records, &outcome, scenario, run)?;
        output.lines = Some(lines);
        Ok((output, outcome))
    }

    /// A run in memory from its records (in row order).
    fn from_records(
        world: World,
        strategy: Arc<dyn Strategy>,
        records: Vec<TrajectoryRecord>,
        outcome: &RunOutcome,
        scenario: &str,
        run: u64,
    ) -> Result<Self> {
        let n = world.vehicles.len();
        if let Some(r) = records.iter().find(|r| r.vehicle >= n) {
            return Err(Error::Data {
                file: "trajectories.csv".into(),
                message: format!("a row of vehicle {}, but the world has {n} vehicles", r.vehicle),
            });
        }
        let metrics = RunMetrics::new(&world, outcome, scenario, run);
        Ok(Self { dir: None, world, strategy, records, series: OnceLock::new(), lines: None, metrics })
    }

    /// The rows of trajectories.csv, in file order.
    pub fn records(&self) -> &[TrajectoryRecord] {
        &self.records
    }

    /// The rows of sensors.csv: each sensor's model and the waypoints of its path over [t0, tf].
    pub fn sensor_records(&self) -> Vec<SensorRecord> {
        sensor_records(&self.world)
    }

    /// The rows of obstacles.csv: every obstacle's vertices, counter-clockwise.
    pub fn obstacle_records(&self) -> Vec<ObstacleRecord> {
        obstacle_records(&self.world)
    }

    /// The rows at the precision trajectories.csv keeps, one series per vehicle in vehicle order.
    pub fn vehicles(&self) -> &[VehicleSeries] {
        self.series.get_or_init(|| {
            // The saved precision: what writing and reading the rows gives (computed without the text).
            let rows: Vec<TrajectoryRow> = self.records.par_iter().map(|r| row_of(&r.at_file_precision())).collect();
            series_of(rows, "trajectories.csv", self.world.vehicles.len())
                .expect("simulated rows are of the world's vehicles, forward in time")
        })
    }

    /// Reads a run folder of the built-in strategies and vehicle models.
    pub fn load(dir: &Path) -> Result<Self> {
        Self::load_in(dir, &Registry::builtin())
    }

    /// Reads a run folder: rebuilds the world from scenario.resolved.toml
    /// (its current field included, its vehicle model and strategy looked up
    /// in `registry`), parses trajectories.csv and metrics.json, and checks
    /// sensors.csv and obstacles.csv against the world.
    pub fn load_in(dir: &Path, registry: &Registry) -> Result<Self> {
        super::check_manifest(dir, "run")?;
        for name in RUN_FILES {
            let p = dir.join(name);
            if !p.is_file() {
                let e = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
                return Err(Error::io(p, "read the run's output file (is this a `silentrun run` output folder?)", e));
            }
        }
        let scenario_path = dir.join("scenario.resolved.toml");
        let spec = ScenarioSpec::load_in(&scenario_path, registry)?;
        let file = scenario_path.display().to_string();
        let explicit = resolve_named(&spec, 0, &file)?;
        let s = explicit.spec();
        let current = crate::currents::build::build_current(&s.currents, &s.current_domain(), &file, &mut |_| {})?;
        let world = World::build_in(&explicit, current.field.clone(), registry)?;

        let metrics_path = dir.join("metrics.json");
        let metrics: RunMetrics = read_json(&metrics_path, "a run's metrics.json")?;
        if metrics.vehicles.len() != world.vehicles.len() {
            return Err(data(
                &metrics_path,
                format!(
                    "{} vehicles, but scenario.resolved.toml has {}: the folder mixes files of different runs",
                    metrics.vehicles.len(),
                    world.vehicles.len()
                ),
            ));
        }
        let strategy = registry
            .strategy(&metrics.strategy, "strategy")
            .map_err(|e| data(&metrics_path, format!("{}; {}", e.problem, e.fix)))?;
        let (path, text) = read(dir, "trajectories.csv")?;
        let (records, vehicles) = parse_trajectories(&text, &path.display().to_string(), world.vehicles.len())?;
        let (path, text) = read(dir, "sensors.csv")?;
        check_sensors(&world, &text, &path)?;
        let (path, text) = read(dir, "obstacles.csv")?;
        check_obstacles(&world, &text, &path)?;
        let series = OnceLock::from(vehicles);
        Ok(Self { dir: Some(dir.to_path_buf()), world, strategy, records, series, lines: None, metrics })
    }

    /// Writes the run folder `dir` (created if missing; every file atomically,
    /// manifest.json last, with each file's length and SHA-256). The data files
    /// are not flushed to disk one by one: a folder without its manifest, or
    /// with a file that does not match it (cut short, edited, or not all on
    /// disk after a power cut), is refused by [`Self::load`].
    pub fn write(&self, dir: &Path) -> Result<()> {
        create_dir(dir)?;
        let listed = |name: &str, d: FileDigest| ManifestFile { path: name.into(), bytes: d.bytes, sha256: d.sha256 };
        let put = |name: &str, write: &dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()>| {
            write_unsynced_with(&dir.join(name), write).map(|d| listed(name, d))
        };
        // Three parts side by side: trajectories.csv then currents.json on one
        // side, the GeoJSON (its features themselves in parallel) and the small
        // files on the other — about equal halves of a default run's writing.
        let ((trajectories, current), rest) = rayon::join(
            || {
                rayon::join(
                    || {
                        put("trajectories.csv", &|w| match &self.lines {
                            Some(lines) => write_csv_lines::<TrajectoryRecord>(w, lines),
                            None => write_csv(w, &self.records),
                        })
                    },
                    || {
                        let digest = write_json_unsynced(
                            &dir.join("currents.json"),
                            &self.world.current.model(),
                            KeyOrder::Declared,
                        )?;
                        Ok(listed("currents.json", digest))
                    },
                )
            },
            || -> Result<Vec<ManifestFile>> {
                let mut files = Vec::with_capacity(RUN_FILES.len() + 1);
                if let Some(geo) = super::geo::run_geojson(self) {
                    files.push(put(GEOJSON_FILE, &|w| {
                        super::geo::write_geojson(&mut *w, &geo)?;
                        w.write_all(b"\n")
                    })?);
                }
                let sensors = to_csv(&sensor_records(&self.world));
                files.push(put("sensors.csv", &|w| w.write_all(sensors.as_bytes()))?);
                let obstacles = to_csv(&obstacle_records(&self.world));
                files.push(put("obstacles.csv", &|w| w.write_all(obstacles.as_bytes()))?);
                let digest = write_json_unsynced(&dir.join("metrics.json"), &self.metrics, KeyOrder::Sorted)?;
                files.push(listed("metrics.json", digest));
                files.push(put("scenario.resolved.toml", &|w| self.world.spec.write_toml(w))?);
                Ok(files)
            },
        );
        let mut files = rest?;
        files.push(trajectories?);
        files.push(current?);
        // Last: the folder is complete only once its manifest lists it.
        super::folder::write_manifest_of(dir, "run", files)
    }

    /// The last time in the trajectories (tf of the run), s.
    pub fn t_end(&self) -> f64 {
        self.vehicles().iter().filter_map(|v| v.rows.last()).map(|r| r.t).fold(self.world.t0, f64::max)
    }

    /// Whether any vehicle's rows carry actuator telemetry.
    pub fn has_telemetry(&self) -> bool {
        self.vehicles().iter().any(VehicleSeries::has_telemetry)
    }

    /// Every row, vehicle after vehicle.
    pub fn rows(&self) -> Vec<TrajectoryRow> {
        self.vehicles().iter().flat_map(|v| v.rows.iter().copied()).collect()
    }

    /// The obstacles vehicle `j` knew at time `t` (indices into
    /// `world.obstacles`): those within the sensing range of a position it
    /// planned from at or before `t`, the simulator's rule. Checked against
    /// the known_obstacles column.
    pub fn known_obstacles_at(&self, j: usize, t: f64) -> Result<Vec<usize>> {
        let rows = self.vehicles()[j].rows_until(t);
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
        self.vehicles()
            .iter()
            .filter(|v| v.vehicle != j && self.under_way_at(v.vehicle, t))
            .filter_map(|v| v.row_at(t).map(|r| r.position))
            .collect()
    }

    /// The potential U vehicle `j` followed at each of `times` (its
    /// steering's terms with their state then), recovered by simulating the
    /// run again up to the last time. The re-run is checked against the
    /// saved trajectory: a folder whose rows are not what its scenario gives
    /// is refused, not drawn.
    pub fn steering_potentials(&self, j: usize, times: &[f64]) -> Result<Vec<Potential>> {
        let found = crate::sim::steering_potentials(&self.world, self.strategy.as_ref(), self.metrics.run, j, times);
        let folder = self.dir.as_ref().map_or("run".into(), |d| d.display().to_string());
        let err = |message: String| Error::Data { file: folder.clone(), message };
        found
            .into_iter()
            .zip(times)
            .map(|(c, t)| {
                let c = c.ok_or_else(|| err(format!("vehicle {j} was not steered at or before t = {t} s")))?;
                let saved = self.vehicles()[j].row_at(c.t).map(|r| r.position);
                if saved.is_none_or(|p| (p - c.position).norm() > CSV_TOLERANCE_M) {
                    return Err(err(format!(
                        "trajectories.csv: vehicle {j} at t = {} s is at {:?} m, but running scenario.resolved.toml \
                         with {} puts it at ({:.3}, {:.3}) m: the rows are not what the scenario gives \
                         (edited, or written by another version of silentrun)",
                        c.t,
                        saved.map(|p| (p.x, p.y)),
                        self.strategy.name(),
                        c.position.x,
                        c.position.y
                    )));
                }
                Ok(c.potential)
            })
            .collect()
    }
}
