//! The explicit scenario turned into runtime objects, in SI units.

use crate::currents::CurrentField;
use crate::error::{Error, Result};
use crate::geometry::{ConvexPolygon, Region, Vec2};
use crate::optimal::reference::{ReferenceScene, ReferenceVehicle};
use crate::planner::{PlannerSpec, SteeringSetup, Strategy};
use crate::registry::Registry;
use crate::scenario::{ExplicitScenario, ScenarioSpec};
use crate::sensors::{SensorNetwork, SensorSpec};
use crate::units::km_point as km;
use crate::units::km_to_m;
use crate::vehicle::{VehicleInit, VehicleModel};
use std::sync::Arc;

/// One vehicle's fixed data.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleSetup {
    /// Start, metres.
    pub start: Vec2,
    /// Goal, metres.
    pub goal: Option<Vec2>,
    /// Course to keep without a goal (unit vector), and the initial heading's direction.
    pub course: Vec2,
    /// Speed over ground, m/s.
    pub speed: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate: f64,
}

/// Everything a run needs, built once from an explicit scenario.
#[derive(Debug)]
pub struct World {
    /// The explicit scenario it was built from.
    pub spec: ScenarioSpec,
    /// The scenario's file, for messages.
    pub file: String,
    /// S.
    pub region: Region,
    /// t0, s.
    pub t0: f64,
    /// Planner step ts, s.
    pub dt: f64,
    /// Number of planner steps in [t0, tf].
    pub steps: usize,
    /// The sensors.
    pub network: SensorNetwork,
    /// The obstacles (true geometry; vehicles learn them by sensing).
    pub obstacles: Vec<ConvexPolygon>,
    /// Obstacle sensing range, m.
    pub sensing_range: f64,
    /// The current field (the truth): moves the vehicles, measures their power.
    pub current: Arc<dyn CurrentField>,
    /// The current field the planners believe (`[planning_currents]`); `None`:
    /// they know the truth.
    pub planning_current: Option<Arc<dyn CurrentField>>,
    /// The fleet.
    pub vehicles: Vec<VehicleSetup>,
    /// Planner parameters.
    pub planner: PlannerSpec,
    /// θ.
    pub threshold: f64,
    /// Exposure cap.
    pub exposure_cap: f64,
    /// Goal tolerance, m.
    pub goal_tolerance: f64,
    /// Collision distance, m.
    pub collision_distance: f64,
    /// The fleet's vehicle model.
    pub vehicle_model: Arc<dyn VehicleModel>,
    /// Integration sub-step of dynamic models, s.
    pub sub_step: f64,
    /// S's longitude/latitude table, built on first use ([`World::geo_table`]).
    geo_table: std::sync::OnceLock<Option<crate::frames::GeoTable>>,
}

fn vehicle_setups(s: &ScenarioSpec) -> Vec<VehicleSetup> {
    s.vehicles
        .list
        .iter()
        .map(|v| {
            let start = km(v.start_km);
            let goal = v.goal_km.map(km);
            let course = match (v.course_deg, goal) {
                (Some(c), _) => {
                    let a = (90.0 - c).to_radians();
                    Vec2::new(a.cos(), a.sin())
                }
                (None, Some(g)) => (g - start).try_normalize(0.0).unwrap_or(Vec2::new(1.0, 0.0)),
                (None, None) => unreachable!("validated: a goal or a course"),
            };
            VehicleSetup {
                start,
                goal,
                course,
                speed: v.speed_mps.unwrap_or(s.vehicles.speed_mps),
                max_turn_rate: v.max_turn_rate_deg_s.unwrap_or(s.vehicles.max_turn_rate_deg_s).to_radians(),
            }
        })
        .collect()
}

/// The field the planners believe, when the scenario names one
/// (`[planning_currents]`, over the same domain as `[currents]`).
pub fn build_planning_current(s: &ScenarioSpec, file: &str) -> Result<Option<crate::currents::build::BuiltCurrent>> {
    s.planning_currents
        .as_ref()
        .map(|c| crate::currents::build::build_current(c, &s.current_domain(), file, &mut |_| {}))
        .transpose()
}

impl World {
    /// Whether the scenario separates belief and truth (`[planning_currents]`):
    /// then the metrics report the belief's error and the ground-velocity
    /// error, also in the oracle runs that plan on the truth.
    pub fn reports_belief(&self) -> bool {
        self.spec.planning_currents.is_some()
    }

    /// The current field the planners read: the belief, or the truth.
    pub fn believed_current(&self) -> &dyn CurrentField {
        self.planning_current.as_deref().unwrap_or(self.current.as_ref())
    }

    /// Builds the world of an explicit scenario with the built-in models,
    /// its current field included (which may read data files and fit a
    /// network: see [`crate::currents::build::build_current`]).
    pub fn build(explicit: &ExplicitScenario) -> Result<Self> {
        let s = explicit.spec();
        let current =
            crate::currents::build::build_current(&s.currents, &s.current_domain(), explicit.file(), &mut |_| {})?;
        Self::build_with(explicit, current.field)
    }

    /// Builds the world of an explicit scenario around an already built
    /// current field (built once and shared by every run of a compare),
    /// with the built-in vehicle models.
    pub fn build_with(explicit: &ExplicitScenario, current: Arc<dyn CurrentField>) -> Result<Self> {
        Self::build_in(explicit, current, &Registry::builtin())
    }

    /// As [`World::build_with`], looking the vehicle model up in `registry`.
    /// A scenario with `[planning_currents]` has that field built here too
    /// (see [`World::build_believing`] to share one built field between worlds).
    pub fn build_in(explicit: &ExplicitScenario, current: Arc<dyn CurrentField>, registry: &Registry) -> Result<Self> {
        let planning = build_planning_current(explicit.spec(), explicit.file())?;
        Self::build_believing(explicit, current, planning.map(|b| b.field), registry)
    }

    /// As [`World::build_in`], with the planners' belief given (built once and
    /// shared, as a compare does): `None` when the scenario has no
    /// `[planning_currents]`.
    pub fn build_believing(
        explicit: &ExplicitScenario,
        current: Arc<dyn CurrentField>,
        planning_current: Option<Arc<dyn CurrentField>>,
        registry: &Registry,
    ) -> Result<Self> {
        let s = explicit.spec();
        let file = explicit.file().to_string();
        let invalid = |error| Error::Invalid { file: file.clone(), error };
        let vehicle_model = registry.vehicle_model(&s.vehicles.vehicle, "vehicles.vehicle").map_err(invalid)?;
        let obstacles = s
            .obstacles
            .list
            .iter()
            .map(|o| ConvexPolygon::new(o.vertices_km.iter().map(|v| km(*v)).collect()).expect("validated"))
            .collect();
        let duration = s.time.end_s - s.time.start_s;
        let world = Self {
            spec: s.clone(),
            file: file.clone(),
            region: s.region(),
            t0: s.time.start_s,
            dt: s.time.step_s,
            steps: (duration / s.time.step_s).round() as usize,
            network: SensorNetwork::new(s.sensors.list.iter().map(SensorSpec::to_sensor).collect())
                .with_energy_tolerance(s.detection.energy_tolerance),
            obstacles,
            sensing_range: km_to_m(s.obstacles.sensing_range_km),
            current,
            planning_current,
            vehicles: vehicle_setups(s),
            planner: s.planner.clone(),
            threshold: s.detection.threshold,
            exposure_cap: s.detection.exposure_cap,
            goal_tolerance: s.vehicles.goal_tolerance_m,
            collision_distance: s.vehicles.collision_distance_m,
            vehicle_model,
            sub_step: s.vehicles.sub_step_s,
            geo_table: std::sync::OnceLock::new(),
        };
        for j in 0..world.vehicles.len() {
            world.vehicle_model.validate(&world.vehicle_init(j)).map_err(invalid)?;
        }
        Ok(world)
    }

    /// S on the Earth, when the scenario places it (`region.centre_lat_deg`, `centre_lon_deg`).
    pub fn geo_frame(&self) -> Option<crate::frames::RegionFrame> {
        let r = &self.spec.region;
        Some(crate::frames::RegionFrame::new(
            crate::frames::LatLon { lat_deg: r.centre_lat_deg?, lon_deg: r.centre_lon_deg? },
            self.region.width,
            self.region.height,
        ))
    }

    /// S's longitudes and latitudes tabulated for converting many points (the
    /// outputs' lon/lat columns and GeoJSON), when the scenario places S on
    /// the Earth: built once, on first use (see [`crate::frames::GeoTable`]).
    pub fn geo_table(&self) -> Option<&crate::frames::GeoTable> {
        self.geo_table.get_or_init(|| self.geo_frame().map(|f| crate::frames::GeoTable::new(&f))).as_ref()
    }

    /// tf, s.
    pub fn t_final(&self) -> f64 {
        self.t0 + self.steps as f64 * self.dt
    }

    /// How vehicle `j` starts: at rest at its start, heading along its course.
    pub fn vehicle_init(&self, j: usize) -> VehicleInit {
        let v = &self.vehicles[j];
        VehicleInit {
            position: v.start,
            heading: v.course.y.atan2(v.course.x),
            speed: v.speed,
            max_turn_rate: v.max_turn_rate,
            sub_step_s: self.sub_step,
        }
    }

    /// What a strategy knows of vehicle `j` when run `run` starts.
    pub fn steering_setup(&self, j: usize, run: u64) -> SteeringSetup<'_> {
        let v = &self.vehicles[j];
        SteeringSetup {
            vehicle: j,
            goal: v.goal,
            course: v.course,
            speed: v.speed,
            settings: &self.planner,
            region: self.region,
            network: &self.network,
            threshold: self.threshold,
            exposure_cap: self.exposure_cap,
            goal_tolerance: self.goal_tolerance,
            t0: self.t0,
            t_final: self.t_final(),
            dt: self.dt,
            seed: self.spec.seed,
            run,
        }
    }

    /// The world as the optimal references see it (plain data).
    pub fn reference_scene(&self) -> ReferenceScene<'_> {
        ReferenceScene {
            network: &self.network,
            region: self.region,
            obstacles: &self.obstacles,
            exposure_cap: self.exposure_cap,
            t0: self.t0,
            t_final: self.t_final(),
            goal_tolerance: self.goal_tolerance,
        }
    }

    /// Every vehicle as the optimal references see it.
    pub fn reference_vehicles(&self) -> Vec<ReferenceVehicle> {
        self.vehicles
            .iter()
            .enumerate()
            .map(|(vehicle, v)| ReferenceVehicle { vehicle, start: v.start, goal: v.goal, speed: v.speed })
            .collect()
    }

    /// The strategy the scenario's `planner.strategy` names, in `registry`.
    pub fn strategy_in(&self, registry: &Registry) -> Result<Arc<dyn Strategy>> {
        registry
            .strategy(&self.planner.strategy, "planner.strategy")
            .map_err(|error| Error::Invalid { file: self.file.clone(), error })
    }
}
