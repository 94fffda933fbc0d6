//! The reference for a scenario: each vehicle's globally optimal
//! minimum-exposure path from its start to its goal (alone, every obstacle
//! known in advance), on the space–time discretisation, its exposure
//! recomputed on the continuous field with the simulator's metric (E_tot
//! capped, noise-free, arc length in metres).

use super::spacetime::{SpaceTimeError, SpaceTimePath, SpaceTimeProblem, refine_path, solve, timed_path_cost};
use crate::geometry::Vec2;
use crate::sim::World;

/// One vehicle's optimum.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VehicleOptimum {
    /// Vehicle index.
    pub vehicle: usize,
    /// Exposure of the optimal path on the continuous field, E·m.
    pub exposure_e_m: f64,
    /// Its cost on the discretisation, E·m.
    pub discrete_cost_e_m: f64,
    /// Arrival time, s.
    pub arrival_time_s: f64,
    /// Path length, m.
    pub length_m: f64,
    /// The timed path.
    pub path: SpaceTimePath,
}

/// Grid spacing and options of the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceOptions {
    /// Grid spacing, m.
    pub h: f64,
    /// Local refinement sweeps on the continuous field (0: none).
    pub refine_sweeps: usize,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        Self { h: 500.0, refine_sweeps: 0 }
    }
}

/// The optimum of vehicle `j` of `world` (it must have a goal).
pub fn vehicle_optimum(world: &World, j: usize, o: ReferenceOptions) -> Result<VehicleOptimum, SpaceTimeError> {
    let v = &world.vehicles[j];
    let goal = v.goal.ok_or_else(|| SpaceTimeError::InvalidParameters(format!("vehicle {j} has no goal")))?;
    let cap = world.exposure_cap;
    let cost = |q: Vec2, t: f64| world.network.total_energy_at(q, t).min(cap);
    let region = world.region;
    let blocked = |q: Vec2| !region.contains(q) || world.obstacles.iter().any(|b| b.contains(q));
    let problem = SpaceTimeProblem {
        nx: (region.width / o.h).floor() as usize + 1,
        ny: (region.height / o.h).floor() as usize + 1,
        h: o.h,
        origin: Vec2::zeros(),
        blocked: &blocked,
        cost: &cost,
        power: None,
        speed: v.speed,
        t0: world.t0,
        t_max: world.t_final(),
        start: v.start,
        goal,
        goal_tolerance: world.goal_tolerance,
        time_refinement: super::spacetime::DEFAULT_TIME_REFINEMENT,
    };
    let mut path = solve(&problem)?;
    if o.refine_sweeps > 0 {
        path = refine_path(&problem, &path, o.refine_sweeps);
    }
    let exposure = timed_path_cost(&path.points, o.h / 8.0, &cost);
    Ok(VehicleOptimum {
        vehicle: j,
        exposure_e_m: exposure,
        discrete_cost_e_m: path.cost,
        arrival_time_s: path.arrival_time,
        length_m: path.length,
        path,
    })
}
