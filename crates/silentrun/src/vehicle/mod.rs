//! Vehicle models: how a commanded heading and ground speed become motion.
//!
//! The planner sets only the heading (paper Sec. IV); the vehicle keeps a
//! constant speed over ground. A model owns its state type; the simulator is
//! generic over the model, so a dynamic model (REMUS 100) plugs in without
//! touching the planner.

mod kinematic;
pub mod remus100;

pub use kinematic::{KinematicState, KinematicVehicle};

use crate::currents::CurrentField;
use crate::geometry::Vec2;

/// What the planner asks of a vehicle for one planner step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Desired course over ground, radians counter-clockwise from east.
    pub heading: f64,
    /// Desired speed over ground, m/s.
    pub ground_speed: f64,
}

/// A vehicle's equations of motion.
pub trait VehicleModel: Send + Sync + std::fmt::Debug {
    /// The model's state.
    type State: Clone + std::fmt::Debug + Send;
    /// The state of a vehicle at rest in the water at `position`, pointing at `heading`.
    fn initial_state(&self, position: Vec2, heading: f64) -> Self::State;
    /// Advances `state` by `dt` seconds under `command`, in the current field.
    fn step(&self, state: &mut Self::State, command: Command, current: &dyn CurrentField, t: f64, dt: f64);
    /// Position, metres.
    fn position(&self, state: &Self::State) -> Vec2;
    /// Heading (course over ground for kinematic models), radians from east.
    fn heading(&self, state: &Self::State) -> f64;
    /// Actuators and body velocities, for dynamic models (None for kinematic ones).
    fn telemetry(&self, _state: &Self::State) -> Option<Telemetry> {
        None
    }
}

/// What a dynamic vehicle model reports at a planner step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// Propeller speed, rpm.
    pub rpm: f64,
    /// Rudder angle, degrees (positive turns to port, as in Prestero's thesis).
    pub rudder_deg: f64,
    /// Surge velocity through the water, m/s.
    pub u_mps: f64,
    /// Sway velocity through the water, m/s.
    pub v_mps: f64,
    /// Yaw rate, degrees per second (positive clockwise seen from above, i.e. towards starboard).
    pub r_deg_s: f64,
    /// Seconds of the last planner step during which the commanded ground speed was out of reach
    /// (the water speed it needs, in the local current, exceeds the top speed).
    pub saturated_s: f64,
}
