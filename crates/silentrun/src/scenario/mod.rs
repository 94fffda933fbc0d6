//! Scenario files: the TOML schema, its defaults, validation and the drawing
//! of random blocks into an explicit scenario.
//!
//! Lengths in the file are kilometres (`*_km`), times seconds (`*_s`), speeds
//! m/s (`*_mps`), angles degrees (`*_deg`); every field name says its unit.

mod resolve;
mod toml_text;
mod validate;

pub use resolve::{ExplicitScenario, resolve, resolve_named};
pub use validate::{planner_grids, validate};

use crate::currents::{CurrentsSpec, Domain};
use crate::error::{Error, Result};
use crate::frames::LatLon;
use crate::geometry::Region;
use crate::planner::PlannerSpec;
use crate::registry::Registry;
use crate::sensors::{DetectionSpec, SensorSpec};
use crate::units::km_to_m;
use crate::vehicle::VehicleInit;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in default scenario (the paper's Section V), as commented TOML.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("default.toml");

/// Name used in messages for the built-in default.
pub const DEFAULT_SCENARIO_NAME: &str = "<built-in default scenario>";

/// A whole scenario, as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// The current field: the truth, what moves the vehicles and what their
    /// power is measured against.
    #[serde(default)]
    pub currents: CurrentsSpec,
    /// What the vehicles believe the currents are (a forecast, a model fitted
    /// to other hours or other data): the planners read this field, the
    /// vehicles move in `currents`. Absent: they know the truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planning_currents: Option<CurrentsSpec>,
}

/// S = [0, width] × [0, height], optionally placed on the Earth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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

/// Sensors: an explicit list, a random block, or both.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Explicit sensors.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub list: Vec<SensorSpec>,
    /// Sensors drawn at random on straight paths across S.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSensorsSpec>,
}

/// Sensors drawn at random: uniform start in S, uniform direction, uniform
/// speed in `speed_mps`, redrawn until the whole path over [t0, tf] stays in S.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    #[serde(default = "default_sensor_speed", deserialize_with = "crate::checks::pair::one")]
    pub speed_mps: [f64; 2],
}

/// Obstacles and the vehicles' obstacle-sensing range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Vertices in order (either orientation), km.
    #[serde(deserialize_with = "crate::checks::pair::list")]
    pub vertices_km: Vec<[f64; 2]>,
}

/// Axis-aligned squares drawn uniformly inside S, away from every start and goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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

/// The fleet: defaults for every vehicle, explicit vehicles, a random block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehiclesSpec {
    /// The vehicle model of the whole fleet, by name (a registered
    /// [`crate::vehicle::VehicleModel`]: `kinematic` or `remus100` built in).
    #[serde(default = "default_vehicle_model")]
    pub vehicle: String,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Start, km.
    #[serde(deserialize_with = "crate::checks::pair::one")]
    pub start_km: [f64; 2],
    /// Goal, km; without one the vehicle keeps `course_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "crate::checks::pair::optional")]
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
/// quiet: noise-free E_tot(start, t0) < θ/2 (the vehicle enters undetected),
/// and, with `quiet_goals`, so is the goal whenever the vehicle could be
/// there: from t0 + distance / speed to tf (it can arrive undetected);
/// with `contested_fraction`, the first vehicles' straight runs meet θ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomVehiclesSpec {
    /// How many.
    pub count: usize,
    /// [min, max] straight-line distance from start to goal, km.
    #[serde(deserialize_with = "crate::checks::pair::one")]
    pub goal_distance_km: [f64; 2],
    /// Starts and goals keep this distance from the sides of S, km.
    #[serde(default = "default_margin")]
    pub margin_km: f64,
    /// Goals stay below θ/2 from the earliest arrival to tf (a goal under a
    /// sensor would be detected whatever the path).
    #[serde(default = "yes")]
    pub quiet_goals: bool,
    /// The start stays below θ/2 for this long after t0, s (0: at t0 only):
    /// a start that a sensor sweeps over within minutes is detected whatever
    /// the path.
    #[serde(default)]
    pub quiet_start_s: f64,
    /// The share of the vehicles whose way the network watches, 0 to 1: the
    /// first round(share × count) vehicles of a run are redrawn until their
    /// straight run from start to goal, at full speed from t0, meets
    /// noise-free E_tot ≥ θ somewhere (checked every 60 s, also past tf: a
    /// shortened horizon draws the same vehicles); the others are
    /// drawn by the other rules alone (0: off). The quiet start and goal
    /// rules exclude the places the sensors pass, and with them many of the
    /// runs that cross the network: this puts the network in the way, as an
    /// intruder's crossing of a watched region is (paper Sec. V: Table I's
    /// straight runs are detected 4.0 times in 5).
    #[serde(default)]
    pub contested_fraction: f64,
}

fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}
fn default_vehicle_model() -> String {
    crate::vehicle::DEFAULT_MODEL.to_string()
}
fn default_k() -> f64 {
    crate::sensors::default_k()
}
fn default_alpha() -> f64 {
    crate::sensors::default_alpha()
}
fn default_noise() -> f64 {
    crate::sensors::default_noise()
}
fn default_sub_step() -> f64 {
    // Half the model's own 0.05 s (kept for `silentrun vehicle`'s manoeuvres): a fleet's metrics
    // move by less than 2e-4 of their value, at half the cost (BENCHMARKS.md).
    0.1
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

/// Longest line of a parse error kept whole, characters.
const MAX_MESSAGE_LINE: usize = 240;

/// Characters of a long source line kept around the error column.
const EXCERPT_CHARS: usize = 200;

/// The parser's message with every over-long line cut: the source line and
/// its caret line to [`EXCERPT_CHARS`] around the error column, any other
/// line (a quoted value) to its start. A 20 MB line must not print 40 MB.
fn parse_message(e: &toml::de::Error, text: &str) -> String {
    // The error's column within its source line, in characters.
    let column = e.span().map_or(0, |span| {
        let start = span.start.min(text.len());
        let line_start = text.get(..start).and_then(|t| t.rfind('\n')).map_or(0, |i| i + 1);
        text.get(line_start..start).map_or(0, |t| t.chars().count())
    });
    let message = e.to_string();
    let lines: Vec<String> = message
        .lines()
        .map(|line| {
            let n = line.chars().count();
            if n <= MAX_MESSAGE_LINE {
                return line.to_string();
            }
            // "12 | source" and "   |   ^^^": the gutter, then the source columns.
            match line.find("| ") {
                Some(bar) if bar < 16 => {
                    let gutter = &line[..bar + 2];
                    let body: Vec<char> = line[bar + 2..].chars().collect();
                    let from = column.saturating_sub(EXCERPT_CHARS / 2).min(body.len());
                    let to = (from + EXCERPT_CHARS).min(body.len());
                    let cut: String = body.get(from..to).map_or_else(String::new, |c| c.iter().collect());
                    let before = if from > 0 { format!("[{from} characters cut] ") } else { String::new() };
                    let after =
                        if to < body.len() { format!(" [{} characters cut]", body.len() - to) } else { String::new() };
                    format!("{gutter}{before}{cut}{after}")
                }
                _ => {
                    let head: String = line.chars().take(EXCERPT_CHARS).collect();
                    format!("{head} [{} characters cut]", n - EXCERPT_CHARS)
                }
            }
        })
        .collect();
    lines.join("\n")
}

impl ScenarioSpec {
    /// Parses and validates a scenario from TOML text with the built-in
    /// strategies and vehicle models; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        Self::from_toml_str_in(text, file, &Registry::builtin())
    }

    /// As [`ScenarioSpec::from_toml_str`], the strategy and vehicle model
    /// names checked against `registry`.
    pub fn from_toml_str_in(text: &str, file: &str, registry: &Registry) -> Result<Self> {
        let spec: ScenarioSpec = toml::from_str(text)
            .map_err(|e| Error::Parse { file: file.to_string(), message: parse_message(&e, text) })?;
        validate(&spec)
            .and_then(|()| spec.check_names(registry))
            .map_err(|error| Error::Invalid { file: file.to_string(), error })?;
        Ok(spec)
    }

    /// The strategy and the vehicle model it names are registered in `registry`.
    pub fn check_names(&self, registry: &Registry) -> std::result::Result<(), crate::error::FieldError> {
        registry.strategy(&self.planner.strategy, "planner.strategy")?;
        let model = registry.vehicle_model(&self.vehicles.vehicle, "vehicles.vehicle")?;
        // The model checks the settings it uses (a REMUS 100 its sub-step and
        // top speed; the kinematic model its turn rate): with the fleet's
        // values, then with every vehicle's own, blaming the field that set it.
        let fleet = &self.vehicles;
        let init = |speed: f64, turn_deg_s: f64| VehicleInit {
            position: crate::geometry::Vec2::zeros(),
            heading: 0.0,
            speed,
            max_turn_rate: turn_deg_s.to_radians(),
            sub_step_s: fleet.sub_step_s,
        };
        model.validate(&init(fleet.speed_mps, fleet.max_turn_rate_deg_s))?;
        for (i, v) in fleet.list.iter().enumerate() {
            if v.speed_mps.is_none() && v.max_turn_rate_deg_s.is_none() {
                continue;
            }
            let (speed, turn) =
                (v.speed_mps.unwrap_or(fleet.speed_mps), v.max_turn_rate_deg_s.unwrap_or(fleet.max_turn_rate_deg_s));
            model.validate(&init(speed, turn)).map_err(|mut e| {
                for own in ["speed_mps", "max_turn_rate_deg_s"] {
                    if e.field == format!("vehicles.{own}") {
                        e.field = format!("vehicles.list[{i}].{own}");
                    }
                }
                e
            })?;
        }
        Ok(())
    }

    /// Reads, parses and validates a scenario file (built-in strategies and
    /// vehicle models). Relative data paths in `[currents]` and `[planning_currents]` are made
    /// relative to the file's folder.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_in(path, &Registry::builtin())
    }

    /// As [`ScenarioSpec::load`], the names checked against `registry`.
    pub fn load_in(path: &Path, registry: &Registry) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read the scenario file", e))?;
        let mut spec = Self::from_toml_str_in(&text, &path.display().to_string(), registry)?;
        let base = path.parent().unwrap_or(Path::new(""));
        let anchor = |p: &mut String| {
            if !p.starts_with(crate::currents::BUILTIN_PREFIX) && Path::new(p.as_str()).is_relative() {
                *p = base.join(p.as_str()).display().to_string();
            }
        };
        for currents in std::iter::once(&mut spec.currents).chain(spec.planning_currents.as_mut()) {
            if let CurrentsSpec::File { paths, network_file, .. } = currents {
                paths.iter_mut().for_each(anchor);
                if let Some(n) = network_file {
                    anchor(n);
                }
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
        let mut out = Vec::with_capacity(4096 + 200 * self.sensors.list.len());
        self.write_toml(&mut out).expect("writing to memory cannot fail");
        String::from_utf8(out).expect("toml writes UTF-8")
    }

    /// [`Self::to_toml`] written to `w` as it is produced, one section at a
    /// time (a scenario of many sensors is never whole in memory as text).
    pub fn write_toml(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        toml_text::write_scenario_toml(self, w)
    }

    /// S in metres.
    pub fn region(&self) -> Region {
        Region { width: km_to_m(self.region.width_km), height: km_to_m(self.region.height_km) }
    }

    /// Where and when the scenario needs its current field.
    pub fn current_domain(&self) -> Domain {
        let centre = match (self.region.centre_lat_deg, self.region.centre_lon_deg) {
            (Some(lat_deg), Some(lon_deg)) => Some(LatLon { lat_deg, lon_deg }),
            _ => None,
        };
        Domain { region: self.region(), centre, start_s: self.time.start_s, end_s: self.time.end_s }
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
