//! The metrics of a run, accumulated by an observer of its events (see
//! [`crate::metrics`] for the definitions and their discretisation).

use super::World;
use super::observer::{Detected, Moved, Observer, Stepped, Stopped};
use super::vehicle_grid::VehicleGrid;
use crate::geometry::Vec2;
use crate::metrics::{Outcome, VehicleMetrics};
use crate::planner::Escapes;

/// One vehicle's running sums and extremes.
#[derive(Debug, Clone, Default)]
struct Tally {
    exposure: f64,
    power: f64,
    path_length: f64,
    detection_time: Option<f64>,
    arrival_time: Option<f64>,
    min_separation: Option<f64>,
    min_clearance: Option<f64>,
    collisions: usize,
    obstacle_entries: usize,
    boundary_exits: usize,
    inside_obstacle: Vec<bool>,
    outside_region: bool,
    saturated_s: f64,
    last_position: Vec2,
    // ∫ |υ_true − υ_believed| dt and the time it covers.
    belief_error: f64,
    moving_time: f64,
    // ∫ |v_ground − v_commanded| dt.
    ground_error: f64,
}

/// Accumulates [`VehicleMetrics`] from the events of a run.
#[derive(Debug)]
pub struct MetricsObserver<'w> {
    world: &'w World,
    tallies: Vec<Tally>,
    /// The pairs (a < b) of vehicles under way within the collision
    /// distance now, in increasing order (a list, not an m × m table: fleets
    /// of 10⁴ vehicles).
    colliding: Vec<(u32, u32)>,
    /// The pairs within the collision distance at the latest step.
    close: Vec<(u32, u32)>,
    /// The fleet at the latest step, for its separations in O(m).
    grid: VehicleGrid,
    /// Whether the world's metrics include the belief's errors.
    reports_belief: bool,
    /// Scratch: each vehicle's nearest separation at the latest step (small fleets).
    nearest: Vec<(u32, f64)>,
}

impl<'w> MetricsObserver<'w> {
    /// An observer of a run on `world`.
    pub fn new(world: &'w World) -> Self {
        let n = world.vehicles.len();
        let tally = Tally { inside_obstacle: vec![false; world.obstacles.len()], ..Tally::default() };
        Self {
            world,
            tallies: vec![tally; n],
            colliding: Vec::new(),
            close: Vec::new(),
            grid: VehicleGrid::default(),
            reports_belief: world.reports_belief(),
            nearest: Vec::new(),
        }
    }

    /// Least distance from `q` to an obstacle, folded into the vehicle's minimum.
    fn clearance(&mut self, j: usize, q: Vec2) {
        let tally = &mut self.tallies[j];
        for o in &self.world.obstacles {
            // Skipped when the box is surely no nearer than the minimum so far.
            if tally.min_clearance.is_some_and(|c| !o.may_be_within(q, c)) {
                continue;
            }
            let d = o.distance(q);
            tally.min_clearance = Some(tally.min_clearance.map_or(d, |c| c.min(d)));
        }
    }

    /// The metrics of every vehicle at the end of the run, given each
    /// vehicle's escapes.
    pub fn finish(&self, escapes: &[Escapes]) -> Vec<VehicleMetrics> {
        let (t0, tf) = (self.world.t0, self.world.t_final());
        self.tallies
            .iter()
            .zip(escapes)
            .enumerate()
            .map(|(j, (tally, esc))| {
                let goal_distance = self.world.vehicles[j].goal.map(|g| (tally.last_position - g).norm());
                let mean = |integral: f64| if tally.moving_time > 0.0 { integral / tally.moving_time } else { 0.0 };
                let outcome = match (tally.arrival_time, goal_distance) {
                    (Some(_), _) => Outcome::Arrived,
                    (None, None) => Outcome::NoGoal,
                    (None, Some(d)) => Outcome::TimeLimit { reason: time_limit_reason(esc, d) },
                };
                VehicleMetrics {
                    vehicle: j,
                    exposure_e_m: tally.exposure,
                    power_m2_per_s: tally.power,
                    detected: tally.detection_time.is_some(),
                    detection_time_s: tally.detection_time,
                    path_length_m: tally.path_length,
                    arrived: tally.arrival_time.is_some(),
                    arrival_time_s: tally.arrival_time,
                    time_under_way_s: tally.arrival_time.unwrap_or(tf) - t0,
                    final_goal_distance_m: goal_distance,
                    outcome,
                    min_separation_m: tally.min_separation,
                    min_obstacle_clearance_m: tally.min_clearance,
                    collisions: tally.collisions,
                    obstacle_entries: tally.obstacle_entries,
                    boundary_exits: tally.boundary_exits,
                    local_minimum_escapes: esc.started,
                    gave_up_escaping: esc.gave_up,
                    propeller_saturated_s: tally.saturated_s,
                    belief_current_error_mps: self.world.reports_belief().then(|| mean(tally.belief_error)),
                    ground_velocity_error_mps: self.world.reports_belief().then(|| mean(tally.ground_error)),
                }
            })
            .collect()
    }
}

fn time_limit_reason(esc: &Escapes, distance_m: f64) -> String {
    if esc.gave_up {
        format!(
            "stuck in a local minimum: {} random-walk escapes used up; {:.2} km from the goal at tf",
            esc.started,
            distance_m / 1000.0
        )
    } else {
        format!("tf reached {:.2} km from the goal", distance_m / 1000.0)
    }
}

impl Observer for MetricsObserver<'_> {
    fn started(&mut self, _world: &World, positions: &[Vec2]) {
        for (j, &q) in positions.iter().enumerate() {
            self.tallies[j].last_position = q;
            self.clearance(j, q);
        }
    }

    fn detected(&mut self, e: &Detected) {
        self.tallies[e.vehicle].detection_time = Some(e.t);
    }

    fn moved(&mut self, e: &Moved) {
        let world = self.world;
        let (q0, q1) = (e.from, e.to);
        let ds = (q1 - q0).norm();
        let tally = &mut self.tallies[e.vehicle];
        tally.saturated_s += e.saturated_s;
        tally.exposure += e.e_tot.min(world.exposure_cap) * ds;
        tally.power += (e.velocity - e.current).norm_squared() * e.dt;
        // The belief's and the ground track's errors are reported only for
        // worlds that plan on a belief (their square roots and the commanded
        // velocity's trigonometry cost every other step for nothing).
        if self.reports_belief {
            tally.belief_error += (e.current - e.believed_current).norm() * e.dt;
            tally.moving_time += e.dt;
            tally.ground_error += (e.velocity - e.commanded_velocity()).norm() * e.dt;
        }
        tally.path_length += ds;
        for (i, o) in world.obstacles.iter().enumerate() {
            let entered = (o.may_be_within(q0, ds) || o.may_be_within(q1, ds)) && o.intersects_segment(q0, q1);
            if entered && !tally.inside_obstacle[i] {
                tally.obstacle_entries += 1;
            }
            tally.inside_obstacle[i] = entered && o.contains(q1);
        }
        self.clearance(e.vehicle, q1);
        let tally = &mut self.tallies[e.vehicle];
        let outside = !world.region.contains(q1);
        if outside && !tally.outside_region {
            tally.boundary_exits += 1;
        }
        tally.outside_region = outside;
        tally.last_position = q1;
    }

    /// Separations at t_{k+1}, among vehicles still under way: each one's
    /// nearest neighbour, and the pairs that came within the collision
    /// distance since the last step (the same as over all pairs, through a grid).
    fn stepped(&mut self, e: &Stepped<'_>) {
        let distance = self.world.collision_distance;
        self.grid.rebuild(e.positions, e.under_way, distance);
        let fold = |tallies: &mut [Tally], j: usize, d: f64| {
            let m = &mut tallies[j].min_separation;
            *m = Some(m.map_or(d, |x: f64| x.min(d)));
        };
        if self.grid.scan_separations(e.positions, distance, &mut self.nearest, &mut self.close) {
            for &(j, d) in &self.nearest {
                fold(&mut self.tallies, j as usize, d);
            }
        } else {
            for j in (0..e.positions.len()).filter(|&j| e.under_way[j]) {
                if let Some(d) = self.grid.nearest_distance(j, e.positions) {
                    fold(&mut self.tallies, j, d);
                }
            }
            self.grid.pairs_closer_than(e.positions, distance, &mut self.close);
        }
        for &(a, b) in &self.close {
            if self.colliding.binary_search(&(a, b)).is_err() {
                self.tallies[a as usize].collisions += 1;
                self.tallies[b as usize].collisions += 1;
            }
        }
        // Pairs no longer close, or with a vehicle stopped, leave the list
        // (a stopped vehicle is never under way again).
        std::mem::swap(&mut self.colliding, &mut self.close);
    }

    fn stopped(&mut self, e: &Stopped) {
        if e.arrived {
            self.tallies[e.vehicle].arrival_time = Some(e.t);
        }
        self.tallies[e.vehicle].last_position = e.position;
    }
}
