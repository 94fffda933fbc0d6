//! Observers of a run: what trajectories.csv holds.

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
    /// E_tot + noise, what the network measured.
    pub e_noisy: f64,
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

/// Receives every row as the simulation produces it.
pub trait Recorder {
    /// Called once per vehicle and step, in time order.
    fn record(&mut self, row: &TrajectoryRow);
}

/// Records nothing (compare runs).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecording;

impl Recorder for NoRecording {
    fn record(&mut self, _row: &TrajectoryRow) {}
}

/// Keeps every row in memory.
#[derive(Debug, Default, Clone)]
pub struct TrajectoryLog {
    /// The rows, in time order.
    pub rows: Vec<TrajectoryRow>,
}

impl Recorder for TrajectoryLog {
    fn record(&mut self, row: &TrajectoryRow) {
        self.rows.push(*row);
    }
}
