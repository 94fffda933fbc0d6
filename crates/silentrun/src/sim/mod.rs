//! The simulator: composes world, planners, vehicle models and metrics, and
//! steps the fleet synchronously at the planner step ts.

mod record;
mod run;
mod world;

pub use record::{NoRecording, Recorder, TrajectoryLog, TrajectoryRow};
pub use run::{RunOutcome, simulate, simulate_with};
pub(crate) use world::sensor_from_spec;
pub use world::{VehicleSetup, World};
