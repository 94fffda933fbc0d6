//! Trajectory rows: what trajectories.csv holds, recorded by an observer.

use super::observer::{Moved, Observer, Stopped};
use crate::geometry::Vec2;

/// One vehicle at one planner step (row k: the state at t_k; the velocity is
/// that of the step to t_{k+1}, zero on a vehicle's last row).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// t_k, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Position, m.
    pub position: Vec2,
    /// Heading (course over ground), radians from east.
    pub heading: f64,
    /// Ground velocity over [t_k, t_{k+1}], m/s.
    pub velocity: Vec2,
    /// Current υ(q_k, t_k), m/s.
    pub current: Vec2,
    /// Noise-free E_tot(q_k, t_k).
    pub e_tot: f64,
    /// E_tot + noise, what the network measured (None on a vehicle's last row).
    pub e_noisy: Option<f64>,
    /// Whether this row is the vehicle's detection.
    pub detection: bool,
    /// Whether a random-walk escape steered this step.
    pub escaping: bool,
    /// Obstacles the vehicle knows at t_k.
    pub known_obstacles: usize,
    /// Whether a step follows (false on the vehicle's last row).
    pub moving: bool,
    /// Actuators and body velocities at t_k, for dynamic vehicle models.
    pub telemetry: Option<crate::vehicle::Telemetry>,
}

/// Keeps every row in memory, in the order the simulation produces them.
#[derive(Debug, Default, Clone)]
pub struct TrajectoryLog {
    /// The rows, in time order.
    pub rows: Vec<TrajectoryRow>,
}

impl Observer for TrajectoryLog {
    fn moved(&mut self, e: &Moved) {
        self.rows.push(TrajectoryRow {
            t: e.t,
            vehicle: e.vehicle,
            position: e.from,
            heading: e.heading,
            velocity: e.velocity,
            current: e.current,
            e_tot: e.e_tot,
            e_noisy: Some(e.e_noisy),
            detection: e.detected,
            escaping: e.escaping,
            known_obstacles: e.known_obstacles,
            moving: true,
            telemetry: e.telemetry,
        });
    }

    fn stopped(&mut self, e: &Stopped) {
        self.rows.push(TrajectoryRow {
            t: e.t,
            vehicle: e.vehicle,
            position: e.position,
            heading: e.heading,
            velocity: Vec2::zeros(),
            current: e.current,
            e_tot: e.e_tot,
            e_noisy: None,
            detection: false,
            escaping: false,
            known_obstacles: e.known_obstacles,
            moving: false,
            telemetry: e.telemetry,
        });
    }
}
