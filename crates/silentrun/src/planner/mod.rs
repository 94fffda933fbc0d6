//! Strategies: how a vehicle turns what it knows into a heading command.
//!
//! Two small traits, argmin-style:
//!
//! - a [`Strategy`] is a registered way of steering (one file each:
//!   [`potential_field`], [`minimum_energy`], [`obstacle_avoidance`],
//!   [`guided`]); at the start of a run it builds one [`Steering`] per
//!   vehicle from that vehicle's [`SteeringSetup`];
//! - a [`Steering`] owns everything the vehicle's steering remembers (a
//!   plan, its escape state, its random stream). At each planner step it is
//!   given the vehicle's [`Situation`] and returns a [`Steer`]: the force and
//!   the commanded heading. It exposes the [`Potential`] it follows, so the
//!   figures draw exactly what the vehicle follows.
//!
//! The force sets only the heading (paper Sec. IV). The built-in strategies
//! share the repulsion terms and goal attraction (course keeping without a
//! goal) and escape local minima by a bounded random walk
//! ([`local_minima`]); they differ in what else enters the force. The
//! simulator knows no strategy by name: it asks the
//! [`crate::registry::Registry`].
//!
//! # Example: a strategy of one's own
//!
//! ```
//! use silentrun::geometry::Vec2;
//! use silentrun::planner::{Steer, Steering, SteeringSetup, Strategy, attraction, safety_terms};
//! use silentrun::potential::{Potential, Situation};
//! use silentrun::registry::Registry;
//!
//! /// Repulsion plus the goal attraction, without escapes.
//! #[derive(Debug)]
//! struct Straight;
//! #[derive(Debug)]
//! struct StraightSteering(Potential);
//!
//! impl Strategy for Straight {
//!     fn name(&self) -> &str {
//!         "straight"
//!     }
//!     fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
//!         let mut u = safety_terms(setup);
//!         u.push_boxed(attraction(setup));
//!         Box::new(StraightSteering(u))
//!     }
//! }
//!
//! impl Steering for StraightSteering {
//!     fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer {
//!         let force = self.0.force(q, s, false);
//!         let heading = if force.norm() > 0.0 { force.y.atan2(force.x) } else { heading };
//!         Steer { force, heading, escaping: false, escape_started: false }
//!     }
//!     fn potential(&self) -> Potential {
//!         self.0.clone()
//!     }
//! }
//!
//! let registry = Registry::builtin().with_strategy(std::sync::Arc::new(Straight));
//! assert!(registry.strategy("straight", "planner.strategy").is_ok());
//! ```

pub mod guided;
pub mod local_minima;
pub mod minimum_energy;
pub mod navigation;
pub mod obstacle_avoidance;
pub mod path_guide;
pub mod potential_field;
mod settings;
mod steering;

pub use local_minima::{EscapeMode, EscapeState, LocalMinimaSpec, LocalMinimumMonitor, MonitorVerdict};
pub use potential_field::PotentialFieldSpec;
pub use settings::PlannerSpec;
pub use steering::{ExposureFade, Navigator, TermSteering, attraction, safety_terms, safety_terms_with_walls};

use crate::geometry::{Region, Vec2};
use crate::potential::{Potential, Situation};
use crate::rng::{Purpose, stream};
use crate::sensors::SensorNetwork;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Standard deviations of the network's noise below θ at which planners
/// raise the alarm (5σ: about 3e-7 per step of a false detection).
pub const ALARM_MARGIN_SIGMA: f64 = 5.0;

/// A way of steering, registered by name.
pub trait Strategy: Send + Sync + std::fmt::Debug {
    /// The name in scenarios (`planner.strategy`), reports and on the command
    /// line: lower case, words joined by `-`.
    fn name(&self) -> &str;
    /// The steering of one vehicle for one run.
    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a>;
}

/// One vehicle's steering during a run: its own state, stepped by the simulator.
pub trait Steering: Send + std::fmt::Debug {
    /// The command at planner step `s.t` for the vehicle at `q` (metres)
    /// with heading `heading` (radians from east).
    fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer;
    /// The potential U the vehicle follows now (the terms of its force that
    /// are gradients, with their current state).
    fn potential(&self) -> Potential;
    /// The local-minimum escapes so far.
    fn escapes(&self) -> Escapes {
        Escapes::default()
    }
}

/// What a steering commands at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steer {
    /// The steering force, potential units per km.
    pub force: Vec2,
    /// The commanded course, radians from east (the force's direction, or
    /// the present heading when the force vanishes).
    pub heading: f64,
    /// Whether a random-walk escape steered this step.
    pub escaping: bool,
    /// Whether this step started an escape.
    pub escape_started: bool,
}

/// A steering's escapes from local minima.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Escapes {
    /// Escapes started.
    pub started: usize,
    /// Whether it used them up and stayed stuck.
    pub gave_up: bool,
}

/// What a strategy knows of one vehicle when its run starts.
#[derive(Debug, Clone, Copy)]
pub struct SteeringSetup<'a> {
    /// Vehicle index.
    pub vehicle: usize,
    /// Its goal, metres.
    pub goal: Option<Vec2>,
    /// Course to keep without a goal (unit vector).
    pub course: Vec2,
    /// Speed over ground, m/s.
    pub speed: f64,
    /// The planner's settings.
    pub settings: &'a PlannerSpec,
    /// S.
    pub region: Region,
    /// The sensors (their trajectories are known, paper Sec. II).
    pub network: &'a SensorNetwork,
    /// Detection threshold θ on E_tot.
    pub threshold: f64,
    /// Cap of E_tot in the exposure metric.
    pub exposure_cap: f64,
    /// A vehicle within this distance of its goal has arrived, m.
    pub goal_tolerance: f64,
    /// t0, s.
    pub t0: f64,
    /// tf, s.
    pub t_final: f64,
    /// Planner step, s.
    pub dt: f64,
    /// Seed of the run's random streams.
    pub seed: u64,
    /// Run index.
    pub run: u64,
}

impl SteeringSetup<'_> {
    /// The energy above which the network's noise may trip θ: θ less
    /// [`ALARM_MARGIN_SIGMA`] standard deviations of the summed noise.
    pub fn alarm_level(&self) -> f64 {
        (self.threshold - ALARM_MARGIN_SIGMA * self.network.total_noise_sigma()).max(0.0)
    }

    /// The vehicle's own random stream for `purpose` in this run.
    pub fn rng(&self, purpose: Purpose) -> ChaCha8Rng {
        stream(self.seed, self.run, purpose, self.vehicle as u64)
    }
}

/// The strategies shipped with silentrun, in Table I order, guided last.
/// Adding a strategy: one file implementing [`Strategy`], one line here.
pub fn builtin() -> Vec<Arc<dyn Strategy>> {
    vec![
        Arc::new(potential_field::PotentialField),
        Arc::new(minimum_energy::MinimumEnergy),
        Arc::new(obstacle_avoidance::ObstacleAvoidance),
        Arc::new(guided::Guided),
    ]
}
