//! The simulator: composes the world, the vehicles' steerings and vehicle
//! models, and steps the fleet synchronously at the planner step ts.
//! Everything computed from a run — metrics, trajectory rows, probes — is an
//! [`Observer`] of its events.

mod metrics;
mod observer;
mod probe;
mod run;
mod trajectory;
mod vehicle_grid;
mod world;

pub use metrics::MetricsObserver;
pub use observer::{Detected, Escaped, Moved, Observer, Sensed, Steered, Stepped, Stopped};
pub use probe::{Captured, SteeringProbe, steering_potentials};
pub use run::{RunOutcome, simulate};
pub use trajectory::{TrajectoryLog, TrajectoryRow};
pub use world::{VehicleSetup, World, build_planning_current};
