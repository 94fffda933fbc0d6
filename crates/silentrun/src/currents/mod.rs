//! Ocean current fields υ(q, t): one trait, several fields. Real-data fields
//! (gridded HF radar, the paper's neural network) implement the same trait.

pub mod build;
pub mod builtin;
pub mod cache;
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
pub mod skill;
#[cfg(test)]
pub(crate) mod test_cdf1;
pub mod trainbr;

pub use double_gyre::DoubleGyre;
pub use grid_field::{GridField, GridFieldReport};
pub use gridded::{Coverage, GriddedCurrents, LonLatBox, SpeedRange, TimeFill};
pub use samples::{
    CurrentSample, LAT_RANGE_DEG, LON_RANGE_DEG, MAX_CURRENT_MPS, latitude_problem, longitude_problem, velocity_problem,
};
pub use settings::{CurrentModelKind, CurrentsSpec, Domain};

use crate::geometry::Vec2;

/// Paths starting with this name data shipped inside silentrun.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// A current velocity field over the region and time.
pub trait CurrentField: Send + Sync + std::fmt::Debug {
    /// Current velocity (m/s, east and north) at position `q` (metres) and time `t` (s).
    fn velocity(&self, q: Vec2, t: f64) -> Vec2;
    /// The field as plain data (a run folder's currents.json), so that another
    /// program can evaluate it; `Other` when it cannot be written down.
    fn model(&self) -> CurrentModel {
        CurrentModel::Other { name: format!("{self:?}").chars().take(60).collect() }
    }
}

/// A current field as plain data: what `velocity` computes, written so that
/// an independent program (`scripts/verify_metrics.py`) can evaluate it.
/// Positions are S's metres, times simulation seconds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum CurrentModel {
    /// Still water.
    None,
    /// The same velocity everywhere, m/s (east, north).
    Uniform {
        /// (east, north), m/s.
        velocity_mps: [f64; 2],
    },
    /// The double gyre (`u = −A π sin(π f) cos(π y/H)/H`, `v = 2 A π cos(π f) sin(π y/H) f'(x̂)/W` with
    /// x̂ = 2x/W, f = s x̂² + (1 − 2s) x̂, s = ε sin(ω t)).
    DoubleGyre {
        /// Width W of S, m.
        width_m: f64,
        /// Height H of S, m.
        height_m: f64,
        /// Amplitude A, m²/s.
        a: f64,
        /// ε.
        epsilon: f64,
        /// ω, rad/s.
        omega: f64,
    },
    /// The eq. 14 network evaluated at ((x, y) − centre, t + t_offset).
    Network {
        /// The network (weights, scalings).
        network: mlp::Mlp,
        /// Where S's metres meet the network's frame, m (S's centre).
        centre_m: [f64; 2],
        /// Added to simulation time to give the network's time, s.
        t_offset_s: f64,
        /// Whether positions also go through a geodesic reprojection (the
        /// network was fitted about another origin): then an evaluation from
        /// this data alone is approximate.
        reprojected: bool,
        /// Periods T of the tidal inputs sin, cos(2π(t mod T)/T) after x, y, t
        /// (t the network's time), s; empty for the paper's three inputs.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        tidal_periods_s: Vec<f64>,
    },
    /// A grid over S: node (i, j) at origin + (i·dx, j·dy), bilinear within a
    /// cell (clamped onto the grid), linear between slices in time (the first
    /// and last slices held outside).
    Grid {
        /// Node (0, 0), m.
        origin_m: [f64; 2],
        /// Spacing along x and y, m.
        spacing_m: [f64; 2],
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
        /// Slice times, s.
        times_s: Vec<f64>,
        /// East velocity, m/s: slice by slice, row j (south to north) then column i.
        u_mps: Vec<f64>,
        /// North velocity, m/s, same layout.
        v_mps: Vec<f64>,
    },
    /// A field that cannot be written down (a program's own).
    Other {
        /// What it is.
        name: String,
    },
}

/// Still water.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoCurrent;

impl CurrentField for NoCurrent {
    fn velocity(&self, _q: Vec2, _t: f64) -> Vec2 {
        Vec2::zeros()
    }
    fn model(&self) -> CurrentModel {
        CurrentModel::None
    }
}

/// The same current everywhere and always.
#[derive(Debug, Clone, Copy)]
pub struct UniformCurrent(pub Vec2);

impl CurrentField for UniformCurrent {
    fn velocity(&self, _q: Vec2, _t: f64) -> Vec2 {
        self.0
    }
    fn model(&self) -> CurrentModel {
        CurrentModel::Uniform { velocity_mps: [self.0.x, self.0.y] }
    }
}
