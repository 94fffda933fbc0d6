//! # silentrun
//!
//! Minimum-exposure path planning for fleets of autonomous vehicles crossing a
//! region watched by a mobile wireless sensor network, after Ferrari & Foderaro,
//! "A Potential Field Approach to Finding Minimum-Exposure Paths in Wireless
//! Sensor Networks" (ICRA 2010).
//!
//! The crate is a pipeline of stages with plain data in between:
//!
//! 1. [`scenario`]: a TOML [`scenario::ScenarioSpec`] is parsed, validated and
//!    its random blocks drawn ([`scenario::resolve`]) into an explicit spec;
//!    each subsystem owns and checks its own settings ([`planner::PlannerSpec`],
//!    [`currents::CurrentsSpec`], [`sensors::SensorSpec`], …);
//! 2. [`sim::World`] turns the explicit spec into runtime objects in SI units
//!    (sensors, obstacles, current field, vehicles and their model);
//! 3. [`sim::simulate`] steps the fleet: each vehicle's [`planner::Steering`]
//!    (built by a registered [`planner::Strategy`]) turns its
//!    [`potential::Situation`] into a heading, its [`vehicle::Vehicle`]
//!    moves, and observers ([`sim::Observer`]) record metrics and rows;
//! 4. [`experiment::compare`] repeats this over random scenarios and
//!    strategies (the paper's Table I); [`optimal`] gives each vehicle's
//!    globally optimal path as the reference;
//! 5. [`output`] writes and reads run and compare folders; [`figures`] and
//!    [`replay`] draw from them.
//!
//! Strategies and vehicle models are found by name in a
//! [`registry::Registry`]; a program embedding the library registers its own.
//!
//! Units: SI (metres, seconds, m/s) everywhere inside. The paper's sensor and
//! potential constants (K, η, ρ0, ε) are stated with distances in kilometres;
//! the terms that use them convert explicitly (see [`units`]).
//!
//! The library prints nothing; progress is reported through callbacks.
//!
//! ```
//! use silentrun::planner::potential_field::PotentialField;
//! use silentrun::scenario::{ScenarioSpec, resolve};
//! use silentrun::sim::{World, simulate};
//!
//! let mut spec = ScenarioSpec::paper_default();
//! // Half an hour of the default scenario, with goals 2-3 km away: too near for the network
//! // to lie across their way, so no vehicle is drawn contested.
//! spec.time.end_s = 1800.0;
//! let random = spec.vehicles.random.as_mut().unwrap();
//! random.goal_distance_km = [2.0, 3.0];
//! random.contested_fraction = 0.0;
//! let explicit = resolve(&spec, 0).unwrap();
//! let world = World::build(&explicit).unwrap();
//! let out = simulate(&world, &PotentialField, 0, &mut ()).unwrap();
//! assert_eq!(out.vehicles.len(), 5);
//! ```

pub mod checks;
pub mod currents;
pub mod error;
pub mod experiment;
pub mod figures;
pub mod frames;
pub mod geometry;
pub mod limits;
pub mod metrics;
pub mod optimal;
pub mod output;
pub mod planner;
pub mod potential;
pub mod registry;
pub mod replay;
pub mod rng;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod units;
pub mod vehicle;

pub use error::{Error, Result};

/// This library's version, written into every folder's manifest.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
