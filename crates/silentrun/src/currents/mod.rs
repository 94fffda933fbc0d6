//! Ocean current fields υ(q, t): one trait, several fields. Real-data fields
//! (gridded HF radar, the paper's neural network) implement the same trait.

pub mod build;
pub mod codar;
pub mod csv_samples;
mod double_gyre;
pub mod fit;
mod grid_field;
mod gridded;
pub mod mlp;
pub mod netcdf;
pub mod network_field;
mod samples;
mod settings;
pub mod trainbr;

pub use double_gyre::DoubleGyre;
pub use grid_field::{GridField, GridFieldReport};
pub use gridded::{Coverage, GriddedCurrents, LonLatBox};
pub use samples::CurrentSample;
pub use settings::{CurrentModelKind, CurrentsSpec, Domain};

use crate::geometry::Vec2;

/// Paths starting with this name data shipped inside silentrun.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// A current velocity field over the region and time.
pub trait CurrentField: Send + Sync + std::fmt::Debug {
    /// Current velocity (m/s, east and north) at position `q` (metres) and time `t` (s).
    fn velocity(&self, q: Vec2, t: f64) -> Vec2;
}

/// Still water.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCurrent;

impl CurrentField for NoCurrent {
    fn velocity(&self, _q: Vec2, _t: f64) -> Vec2 {
        Vec2::zeros()
    }
}

/// The same current everywhere and always.
#[derive(Debug, Clone, Copy)]
pub struct UniformCurrent(pub Vec2);

impl CurrentField for UniformCurrent {
    fn velocity(&self, _q: Vec2, _t: f64) -> Vec2 {
        self.0
    }
}
