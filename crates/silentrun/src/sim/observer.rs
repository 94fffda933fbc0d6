//! What the simulator tells its observers, step by step.
//!
//! The loop ([`super::simulate`]) advances the world; everything that is
//! computed *from* a run — the metrics, the trajectory rows, a progress
//! bar, a probe for figures — is an [`Observer`] of its events. Every
//! method has a no-op default and `()` observes nothing (as rapier's
//! `EventHandler for ()`), so an observer implements only what it needs.

use super::World;
use crate::geometry::Vec2;
use crate::planner::{Steer, Steering};
use crate::potential::Situation;
use crate::vehicle::Telemetry;

/// A vehicle sensed an obstacle (it joins the vehicle's known set, eq. 13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// t_k, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Obstacle index in the world.
    pub obstacle: usize,
}

/// A vehicle's steering decided its command at t_k.
#[derive(Debug)]
pub struct Steered<'a> {
    /// t_k, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Position at t_k, m.
    pub position: Vec2,
    /// What the steering commanded.
    pub steer: Steer,
    /// The steering, after the step (its state is the one that gave `steer`).
    pub steering: &'a dyn Steering,
    /// What the vehicle knew.
    pub situation: &'a Situation<'a>,
}

/// A random-walk escape from a local minimum started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Escaped {
    /// t_k, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
}

/// The network detected a vehicle for the first time (noisy E_tot ≥ θ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detected {
    /// t_k, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// The measured E_tot + N.
    pub e_noisy: f64,
}

/// A vehicle moved over [t_k, t_{k+1}].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moved {
    /// t_k, s.
    pub t: f64,
    /// The step ts, s.
    pub dt: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Position at t_k, m.
    pub from: Vec2,
    /// Position at t_{k+1}, m.
    pub to: Vec2,
    /// Heading at t_k, radians from east.
    pub heading: f64,
    /// Mean ground velocity over the step, m/s.
    pub velocity: Vec2,
    /// Current υ(q_k, t_k), m/s (the truth).
    pub current: Vec2,
    /// The current the planner believed at (q_k, t_k), m/s (= `current`
    /// without `[planning_currents]`).
    pub believed_current: Vec2,
    /// The course over ground commanded at t_k, radians from east.
    pub commanded_course: f64,
    /// The speed over ground commanded at t_k, m/s.
    pub commanded_speed: f64,
    /// Noise-free E_tot(q_k, t_k).
    pub e_tot: f64,
    /// E_tot + N, what the network measured at t_k.
    pub e_noisy: f64,
    /// Whether the measurement at t_k was the vehicle's detection.
    pub detected: bool,
    /// Whether a random-walk escape steered the step.
    pub escaping: bool,
    /// Obstacles the vehicle knew at t_k.
    pub known_obstacles: usize,
    /// Actuators at t_k (dynamic models).
    pub telemetry: Option<Telemetry>,
    /// Seconds of the step with the commanded ground speed out of reach (dynamic models).
    pub saturated_s: f64,
}

impl Moved {
    /// The ground velocity commanded at t_k (course and speed over ground), m/s.
    /// Computed on demand: its trigonometry is a measurable share of a step
    /// and most observers never read it.
    pub fn commanded_velocity(&self) -> Vec2 {
        let (sin, cos) = self.commanded_course.sin_cos();
        Vec2::new(cos, sin) * self.commanded_speed
    }
}

/// Every vehicle has moved to t_{k+1}.
#[derive(Debug, Clone, Copy)]
pub struct Stepped<'a> {
    /// t_{k+1}, s.
    pub t: f64,
    /// Positions at t_{k+1}, m, by vehicle.
    pub positions: &'a [Vec2],
    /// Whether each vehicle is still under way (arrived vehicles are recovered).
    pub under_way: &'a [bool],
}

/// A vehicle stopped: it arrived (and is recovered), or tf came.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stopped {
    /// Time, s.
    pub t: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Whether it reached its goal (false: tf).
    pub arrived: bool,
    /// Final position, m.
    pub position: Vec2,
    /// Final heading, radians from east.
    pub heading: f64,
    /// Final actuators (dynamic models).
    pub telemetry: Option<Telemetry>,
    /// Noise-free E_tot at the final position and time.
    pub e_tot: f64,
    /// Current at the final position and time, m/s.
    pub current: Vec2,
    /// Obstacles it knew.
    pub known_obstacles: usize,
}

/// Receives the events of a run, in time order (per step: sensing and
/// steering of every vehicle, then their moves, then the fleet step, then
/// arrivals; at the end a stop for every vehicle still under way).
pub trait Observer {
    /// The run starts: every vehicle at its start.
    fn started(&mut self, _world: &World, _positions: &[Vec2]) {}
    /// A vehicle sensed an obstacle.
    fn sensed(&mut self, _event: &Sensed) {}
    /// A vehicle's steering decided its command.
    fn steered(&mut self, _event: &Steered<'_>) {}
    /// An escape started.
    fn escaped(&mut self, _event: &Escaped) {}
    /// A vehicle was detected.
    fn detected(&mut self, _event: &Detected) {}
    /// A vehicle moved.
    fn moved(&mut self, _event: &Moved) {}
    /// The whole fleet moved one step.
    fn stepped(&mut self, _event: &Stepped<'_>) {}
    /// A vehicle stopped.
    fn stopped(&mut self, _event: &Stopped) {}
    /// Whether the observer has seen enough: the run then ends after the
    /// current step (its metrics cover the shortened run).
    fn done(&self) -> bool {
        false
    }
}

/// Observes nothing.
impl Observer for () {}

/// Both observers, the first one first.
impl<A: Observer + ?Sized, B: Observer + ?Sized> Observer for (&mut A, &mut B) {
    fn started(&mut self, world: &World, positions: &[Vec2]) {
        self.0.started(world, positions);
        self.1.started(world, positions);
    }
    fn sensed(&mut self, e: &Sensed) {
        self.0.sensed(e);
        self.1.sensed(e);
    }
    fn steered(&mut self, e: &Steered<'_>) {
        self.0.steered(e);
        self.1.steered(e);
    }
    fn escaped(&mut self, e: &Escaped) {
        self.0.escaped(e);
        self.1.escaped(e);
    }
    fn detected(&mut self, e: &Detected) {
        self.0.detected(e);
        self.1.detected(e);
    }
    fn moved(&mut self, e: &Moved) {
        self.0.moved(e);
        self.1.moved(e);
    }
    fn stepped(&mut self, e: &Stepped<'_>) {
        self.0.stepped(e);
        self.1.stepped(e);
    }
    fn stopped(&mut self, e: &Stopped) {
        self.0.stopped(e);
        self.1.stopped(e);
    }
    fn done(&self) -> bool {
        self.0.done() || self.1.done()
    }
}
