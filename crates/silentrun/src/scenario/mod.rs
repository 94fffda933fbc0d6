//! Scenario files: the TOML schema, its defaults, validation and the drawing
//! of random blocks into an explicit scenario.
//!
//! Lengths in the file are kilometres (`*_km`), times seconds (`*_s`), speeds
//! m/s (`*_mps`), angles degrees (`*_deg`); every field name says its unit.

mod resolve;
mod validate;

pub use resolve::{ExplicitScenario, resolve, resolve_named};
pub use validate::validate;

use crate::error::{Error, Result};
use crate::planner::Strategy;
use crate::potential::RepulsionParams;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in default scenario (the paper's Section V), as commented TOML.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("default.toml");

/// Name used in messages for the built-in default.
pub const DEFAULT_SCENARIO_NAME: &str = "<built-in default scenario>";

/// A whole scenario, as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Seed of every random draw (scenario, noise, escapes).
    #[serde(default)]
    pub seed: u64,
    /// The region S.
    pub region: RegionSpec,
    /// The time interval and planner step.
    pub time: TimeSpec,
    /// Detection threshold and exposure cap.
    #[serde(default)]
    pub detection: DetectionSpec,
    /// The sensor network.
    #[serde(default)]
    pub sensors: SensorsSpec,
    /// The obstacles and how far vehicles sense them.
    #[serde(default)]
    pub obstacles: ObstaclesSpec,
    /// The fleet.
    pub vehicles: VehiclesSpec,
    /// The planner: strategy, weights, repulsion, local minima.
    #[serde(default)]
    pub planner: PlannerSpec,
    /// The current field.
    #[serde(default)]
    pub currents: CurrentsSpec,
}

/// S = [0, width] × [0, height], optionally placed on the Earth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Width (east), km.
    pub width_km: f64,
    /// Height (north), km.
    pub height_km: f64,
    /// Latitude of S's centre, degrees north (WGS84); needed for currents from data files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_lat_deg: Option<f64>,
    /// Longitude of S's centre, degrees east (WGS84).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_lon_deg: Option<f64>,
}

/// [t0, tf] and the planner step ts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// t0, s.
    #[serde(default)]
    pub start_s: f64,
    /// tf, s.
    pub end_s: f64,
    /// Planner step ts, s.
    #[serde(default = "one")]
    pub step_s: f64,
}

/// Detection threshold θ and the exposure metric's cap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionSpec {
    /// θ: a vehicle is detected when its noisy E_tot ≥ θ.
    #[serde(default = "one")]
    pub threshold: f64,
    /// E_tot is capped at this value in the exposure metric (`inf`: no cap).
    #[serde(default = "default_cap")]
    pub exposure_cap: f64,
}

impl Default for DetectionSpec {
    fn default() -> Self {
        Self { threshold: 1.0, exposure_cap: default_cap() }
    }
}

/// Sensors: an explicit list, a random block, or both.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Explicit sensors.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub list: Vec<SensorSpec>,
    /// Sensors drawn at random on straight paths across S.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSensorsSpec>,
}

/// One sensor: the paper's model E = K/d^α (d in km) + N(0, σ²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// K (energy units · km^α).
    #[serde(default = "default_k")]
    pub k: f64,
    /// α.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// σ of the sensor's AWGN (energy units).
    #[serde(default = "default_noise")]
    pub noise_sigma: f64,
    /// The sensor's trajectory.
    pub path: SensorPathSpec,
}

/// A sensor trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SensorPathSpec {
    /// Fixed at a point.
    Fixed {
        /// Position, km.
        at_km: [f64; 2],
    },
    /// Straight line at constant velocity through `from_km` at `t_ref_s`.
    Linear {
        /// Position at `t_ref_s`, km.
        from_km: [f64; 2],
        /// Velocity, m/s (east, north).
        velocity_mps: [f64; 2],
        /// Reference time, s.
        #[serde(default)]
        t_ref_s: f64,
    },
    /// Piecewise-linear through timed waypoints (held before the first and after the last).
    Waypoints {
        /// Waypoints in increasing time.
        points: Vec<WaypointSpec>,
    },
}

/// A timed waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// Time, s.
    pub t_s: f64,
    /// Position, km.
    pub at_km: [f64; 2],
}

/// Sensors drawn at random: uniform start in S, uniform direction, uniform
/// speed in `speed_mps`, redrawn until the whole path over [t0, tf] stays in S.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSensorsSpec {
    /// How many sensors.
    pub count: usize,
    /// K of each.
    #[serde(default = "default_k")]
    pub k: f64,
    /// α of each.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// σ of each.
    #[serde(default = "default_noise")]
    pub noise_sigma: f64,
    /// [min, max] speed, m/s.
    #[serde(default = "default_sensor_speed")]
    pub speed_mps: [f64; 2],
}

/// Obstacles and the vehicles' obstacle-sensing range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesSpec {
    /// A vehicle senses an obstacle once it comes within this distance, km.
    #[serde(default = "default_sensing_range")]
    pub sensing_range_km: f64,
    /// Explicit convex polygons.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub list: Vec<ObstacleSpec>,
    /// Square obstacles at random positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomObstaclesSpec>,
}

impl Default for ObstaclesSpec {
    fn default() -> Self {
        Self { sensing_range_km: default_sensing_range(), list: Vec::new(), random: None }
    }
}

/// A convex polygon obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Vertices in order (either orientation), km.
    pub vertices_km: Vec<[f64; 2]>,
}

/// Axis-aligned squares drawn uniformly inside S, away from every start and goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomObstaclesSpec {
    /// How many.
    pub count: usize,
    /// Side of each square, km.
    pub size_km: f64,
    /// Least distance from a square to any start or goal, km.
    #[serde(default = "default_obstacle_clearance")]
    pub clearance_km: f64,
}

/// Which equations move the vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VehicleKind {
    /// Constant speed over ground, turn-rate-limited course (the engine's model).
    #[default]
    Kinematic,
    /// Prestero's REMUS 100 dynamics with speed-over-ground and heading autopilots.
    Remus100,
}

impl std::str::FromStr for VehicleKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "kinematic" => Ok(VehicleKind::Kinematic),
            "remus100" => Ok(VehicleKind::Remus100),
            _ => Err(format!("unknown vehicle `{s}`; use kinematic or remus100")),
        }
    }
}

/// The fleet: defaults for every vehicle, explicit vehicles, a random block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehiclesSpec {
    /// The vehicle model of the whole fleet.
    #[serde(default)]
    pub vehicle: VehicleKind,
    /// Integration sub-step of dynamic models (RK4; autopilots at this rate), s.
    #[serde(default = "default_sub_step")]
    pub sub_step_s: f64,
    /// Speed over ground, m/s (paper: 2.0).
    #[serde(default = "default_speed")]
    pub speed_mps: f64,
    /// Largest turn rate, degrees per second.
    #[serde(default = "default_turn_rate")]
    pub max_turn_rate_deg_s: f64,
    /// A vehicle within this distance of its goal has arrived, m.
    #[serde(default = "default_goal_tolerance")]
    pub goal_tolerance_m: f64,
    /// Two vehicles closer than this have collided, m.
    #[serde(default = "default_collision_distance")]
    pub collision_distance_m: f64,
    /// Explicit vehicles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub list: Vec<VehicleSpec>,
    /// Vehicles with random starts and goals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomVehiclesSpec>,
}

/// One vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Start, km.
    pub start_km: [f64; 2],
    /// Goal, km; without one the vehicle keeps `course_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_km: Option<[f64; 2]>,
    /// Course to keep when there is no goal, degrees clockwise from north.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub course_deg: Option<f64>,
    /// Overrides the fleet's speed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
    /// Overrides the fleet's turn rate, degrees per second.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_turn_rate_deg_s: Option<f64>,
}

/// Vehicles with uniform random starts and a goal at a random bearing. A
/// draw is kept when start and goal lie `margin_km` inside S, clear of the
/// obstacles, 1 km from other vehicles' starts and goals, and the start is
/// quiet: noise-free E_tot(start, t0) < θ/2 (the vehicle enters undetected).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomVehiclesSpec {
    /// How many.
    pub count: usize,
    /// [min, max] straight-line distance from start to goal, km.
    pub goal_distance_km: [f64; 2],
    /// Starts and goals keep this distance from the sides of S, km.
    #[serde(default = "default_margin")]
    pub margin_km: f64,
}

/// The planner's strategy, weights and safety terms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Strategy used by `run` (compare runs all).
    #[serde(default)]
    pub strategy: Strategy,
    /// w_E, weight of E_tot in U (eq. 15).
    #[serde(default = "default_w_exposure")]
    pub w_exposure: f64,
    /// w_E', weight of the current-following force (per km per m/s).
    #[serde(default = "default_w_current")]
    pub w_current: f64,
    /// ε of eq. 10 (per km²).
    #[serde(default = "default_goal_gain")]
    pub goal_gain: f64,
    /// Pull along `course_deg` for vehicles without a goal (per km).
    #[serde(default = "default_course_gain")]
    pub course_gain: f64,
    /// Repulsion between vehicles (eq. 11).
    #[serde(default = "default_repulsion")]
    pub vehicle_repulsion: RepulsionParams,
    /// Repulsion from obstacles (eq. 8, 13).
    #[serde(default = "default_repulsion")]
    pub obstacle_repulsion: RepulsionParams,
    /// Repulsion from the sides of S.
    #[serde(default = "default_repulsion")]
    pub boundary_repulsion: RepulsionParams,
    /// Stall and oscillation detection, random-walk escape.
    #[serde(default)]
    pub local_minima: LocalMinimaSpec,
    /// The guided strategy's planning and path following.
    #[serde(default)]
    pub guided: GuidedSpec,
}

impl Default for PlannerSpec {
    fn default() -> Self {
        toml::from_str("").expect("every planner field has a default")
    }
}

/// Local-minimum handling (paper Sec. III: random walk).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalMinimaSpec {
    /// Length of the progress window, s.
    #[serde(default = "default_window")]
    pub window_s: f64,
    /// A vehicle is stalled when its progress over a window is below this
    /// fraction of the distance it could cover (towards its goal, or net
    /// displacement without a goal).
    #[serde(default = "default_min_progress")]
    pub min_progress_fraction: f64,
    /// A vehicle oscillates when its commanded heading reverses (>90°) this
    /// many times within a window.
    #[serde(default = "default_max_flips")]
    pub max_heading_flips: usize,
    /// How long the first random-walk escape lasts, s; each next one lasts twice as long.
    #[serde(default = "default_escape_duration")]
    pub escape_duration_s: f64,
    /// Strength of the random-walk pull that replaces the attraction during an escape (per km).
    #[serde(default = "default_escape_gain")]
    pub escape_gain: f64,
    /// Standard deviation of the walk's direction change per √s, degrees.
    #[serde(default = "default_walk_sigma")]
    pub walk_sigma_deg: f64,
    /// Escapes allowed per vehicle before it gives up (reported).
    #[serde(default = "default_max_escapes")]
    pub max_escapes: usize,
}

impl Default for LocalMinimaSpec {
    fn default() -> Self {
        toml::from_str("").expect("every local-minima field has a default")
    }
}

/// The guided strategy: plan the space–time optimal path, follow it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidedSpec {
    /// Grid spacing of the planner's space–time solve, m.
    #[serde(default = "default_guided_resolution")]
    pub resolution_m: f64,
    /// Distance the plan keeps from the sides of S and from known obstacles, km.
    #[serde(default = "default_guided_clearance")]
    pub clearance_km: f64,
    /// How far ahead along the path the followed point runs, km.
    #[serde(default = "default_guided_lookahead")]
    pub lookahead_km: f64,
    /// Strength of the pull towards that point (per km).
    #[serde(default = "default_guided_gain")]
    pub gain: f64,
    /// The plan treats E_tot above θ less this many standard deviations of
    /// the network's noise as 100 times costlier: it stays undetected where
    /// it can (5σ: a chance of about 3e-7 per step of a false alarm).
    #[serde(default = "default_guided_detection_margin")]
    pub detection_margin_sigma: f64,
}

impl Default for GuidedSpec {
    fn default() -> Self {
        toml::from_str("").expect("every guided field has a default")
    }
}

fn default_guided_resolution() -> f64 {
    500.0
}
fn default_guided_clearance() -> f64 {
    2.0
}
fn default_guided_lookahead() -> f64 {
    1.0
}
fn default_guided_detection_margin() -> f64 {
    5.0
}
fn default_guided_gain() -> f64 {
    40.0
}

/// How currents from files become a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentModelKind {
    /// The paper's network (eq. 14) fitted by trainbr to the samples.
    #[default]
    Network,
    /// The gridded data themselves, bilinear in space and linear in time (NetCDF only).
    Grid,
}

/// The current field.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CurrentsSpec {
    /// Still water.
    #[default]
    None,
    /// The same current everywhere.
    Uniform {
        /// (east, north), m/s.
        velocity_mps: [f64; 2],
    },
    /// The periodic double gyre scaled to S.
    DoubleGyre {
        /// Peak eastward speed, m/s.
        peak_speed_mps: f64,
        /// Oscillation of the separatrix (0: steady).
        #[serde(default = "default_gyre_epsilon")]
        epsilon: f64,
        /// Period of the oscillation, s.
        #[serde(default = "default_gyre_period")]
        period_s: f64,
    },
    /// Real data: CF NetCDF grids (`.nc`), CODAR LLUV files (`.ruv`, `.tuv`),
    /// or a CSV of samples (`.csv`). Relative paths are relative to the
    /// scenario file; `builtin:NAME` names data shipped inside silentrun.
    File {
        /// The files, one time series.
        paths: Vec<String>,
        /// Grid or network.
        #[serde(default)]
        model: CurrentModelKind,
        /// Quality-control rule for NetCDF flags.
        #[serde(default)]
        qc: crate::currents::netcdf::QcRule,
        /// Data time at t0, ISO 8601 UTC (default: the first time in the data).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        start_time: Option<String>,
        /// Spacing of the resampled grid (model = "grid"), m.
        #[serde(default = "default_grid_spacing")]
        grid_spacing_m: f64,
        /// Hidden units s of the network (model = "network").
        #[serde(default = "default_hidden")]
        hidden: usize,
        /// Seed of the network's initial weights.
        #[serde(default = "one_u64")]
        fit_seed: u64,
        /// A network already fitted by `silentrun currents fit` (skips fitting).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        network_file: Option<String>,
    },
}

fn one() -> f64 {
    1.0
}
fn one_u64() -> u64 {
    1
}
fn default_sub_step() -> f64 {
    0.05
}
fn default_grid_spacing() -> f64 {
    1000.0
}
fn default_hidden() -> usize {
    10
}
fn default_cap() -> f64 {
    1.5
}
fn default_k() -> f64 {
    10.0
}
fn default_alpha() -> f64 {
    2.0
}
fn default_noise() -> f64 {
    0.03
}
fn default_sensor_speed() -> [f64; 2] {
    [0.1, 0.5]
}
fn default_sensing_range() -> f64 {
    5.0
}
fn default_obstacle_clearance() -> f64 {
    6.0
}
fn default_speed() -> f64 {
    2.0
}
fn default_turn_rate() -> f64 {
    5.0
}
fn default_goal_tolerance() -> f64 {
    500.0
}
fn default_collision_distance() -> f64 {
    50.0
}
fn default_margin() -> f64 {
    6.0
}
fn default_w_exposure() -> f64 {
    1000.0
}
fn default_w_current() -> f64 {
    1.0
}
fn default_goal_gain() -> f64 {
    0.5
}
fn default_course_gain() -> f64 {
    1.0
}
fn default_repulsion() -> RepulsionParams {
    RepulsionParams { eta: 200.0, rho0_km: 5.0 }
}
fn default_window() -> f64 {
    600.0
}
fn default_min_progress() -> f64 {
    0.1
}
fn default_max_flips() -> usize {
    30
}
fn default_escape_duration() -> f64 {
    600.0
}
fn default_escape_gain() -> f64 {
    5.0
}
fn default_walk_sigma() -> f64 {
    0.5
}
fn default_max_escapes() -> usize {
    10
}
fn default_gyre_epsilon() -> f64 {
    0.25
}
fn default_gyre_period() -> f64 {
    43_200.0
}

impl ScenarioSpec {
    /// Parses and validates a scenario from TOML text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let spec: ScenarioSpec =
            toml::from_str(text).map_err(|e| Error::Parse { file: file.to_string(), message: e.to_string() })?;
        validate(&spec).map_err(|error| Error::Invalid { file: file.to_string(), error })?;
        Ok(spec)
    }

    /// Reads, parses and validates a scenario file. Relative data paths in
    /// `[currents]` are made relative to the file's folder.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read the scenario file", e))?;
        let mut spec = Self::from_toml_str(&text, &path.display().to_string())?;
        let base = path.parent().unwrap_or(Path::new(""));
        let anchor = |p: &mut String| {
            if !p.starts_with(crate::currents::BUILTIN_PREFIX) && Path::new(p.as_str()).is_relative() {
                *p = base.join(p.as_str()).display().to_string();
            }
        };
        if let CurrentsSpec::File { paths, network_file, .. } = &mut spec.currents {
            paths.iter_mut().for_each(anchor);
            if let Some(n) = network_file {
                anchor(n);
            }
        }
        Ok(spec)
    }

    /// The paper's Section V scenario (the built-in default).
    pub fn paper_default() -> Self {
        Self::from_toml_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME)
            .expect("the built-in default scenario is valid")
    }

    /// The scenario as TOML (what `scenario.resolved.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a scenario always serialises")
    }

    /// Number of vehicles, explicit and random.
    pub fn fleet_size(&self) -> usize {
        self.vehicles.list.len() + self.vehicles.random.as_ref().map_or(0, |r| r.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scenario_round_trips() {
        let spec = ScenarioSpec::paper_default();
        assert_eq!(spec.region.width_km, 90.0);
        assert_eq!(spec.region.height_km, 82.51);
        assert_eq!(spec.fleet_size(), 5);
        let again = ScenarioSpec::from_toml_str(&spec.to_toml(), "round trip").unwrap();
        assert_eq!(spec, again);
    }
}
