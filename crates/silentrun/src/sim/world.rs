//! The explicit scenario turned into runtime objects, in SI units.

use crate::currents::CurrentField;
use crate::error::Result;
use crate::geometry::{ConvexPolygon, Region, Vec2};
use crate::scenario::{ExplicitScenario, PlannerSpec, ScenarioSpec, SensorPathSpec, SensorSpec};
use crate::sensors::{PowerLawSensor, Sensor, SensorNetwork, SensorTrajectory};
use crate::units::km_to_m;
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
    /// The current field.
    pub current: Arc<dyn CurrentField>,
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
    pub vehicle_kind: crate::scenario::VehicleKind,
    /// Integration sub-step of dynamic models, s.
    pub sub_step: f64,
}

use crate::units::km_point as km;

/// The runtime sensor of a sensor spec (SI units).
pub(crate) fn sensor_from_spec(sp: &SensorSpec) -> Sensor {
    Sensor {
        model: Arc::new(PowerLawSensor { k: sp.k, alpha: sp.alpha, noise_sigma: sp.noise_sigma }),
        trajectory: match &sp.path {
            SensorPathSpec::Fixed { at_km } => SensorTrajectory::Fixed(km(*at_km)),
            SensorPathSpec::Linear { from_km, velocity_mps, t_ref_s } => SensorTrajectory::Linear {
                origin: km(*from_km),
                velocity: Vec2::new(velocity_mps[0], velocity_mps[1]),
                t_ref: *t_ref_s,
            },
            SensorPathSpec::Waypoints { points } => {
                SensorTrajectory::Waypoints(points.iter().map(|w| (w.t_s, km(w.at_km))).collect())
            }
        },
    }
}

impl World {
    /// Builds the world of an explicit scenario, its current field included
    /// (which may read data files and fit a network: see
    /// [`crate::currents::build::build_current`]).
    pub fn build(explicit: &ExplicitScenario) -> Result<Self> {
        let current = crate::currents::build::build_current(
            explicit.spec(),
            crate::scenario::DEFAULT_SCENARIO_NAME,
            &mut |_| {},
        )?;
        Self::build_with(explicit, current.field)
    }

    /// Builds the world of an explicit scenario around an already built
    /// current field (built once and shared by every run of a compare).
    pub fn build_with(explicit: &ExplicitScenario, current: Arc<dyn CurrentField>) -> Result<Self> {
        let s = explicit.spec();
        let region = Region { width: km_to_m(s.region.width_km), height: km_to_m(s.region.height_km) };
        let sensors = s.sensors.list.iter().map(sensor_from_spec).collect();
        let obstacles = s
            .obstacles
            .list
            .iter()
            .map(|o| ConvexPolygon::new(o.vertices_km.iter().map(|v| km(*v)).collect()).expect("validated"))
            .collect();

        let vehicles = s
            .vehicles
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
            .collect();
        let duration = s.time.end_s - s.time.start_s;
        Ok(Self {
            spec: s.clone(),
            region,
            t0: s.time.start_s,
            dt: s.time.step_s,
            steps: (duration / s.time.step_s).round() as usize,
            network: SensorNetwork { sensors },
            obstacles,
            sensing_range: km_to_m(s.obstacles.sensing_range_km),
            current,
            vehicles,
            planner: s.planner.clone(),
            threshold: s.detection.threshold,
            exposure_cap: s.detection.exposure_cap,
            goal_tolerance: s.vehicles.goal_tolerance_m,
            collision_distance: s.vehicles.collision_distance_m,
            vehicle_kind: s.vehicles.vehicle,
            sub_step: s.vehicles.sub_step_s,
        })
    }

    /// tf, s.
    pub fn t_final(&self) -> f64 {
        self.t0 + self.steps as f64 * self.dt
    }
}
