//! The sensor network: each sensor is a received-energy model (eq. 1) moving on
//! a known trajectory s_i(t). Models are a trait, so heterogeneous sensors mix.

mod index;
mod kernel;
mod network;
mod settings;
mod trajectory;

pub use index::ErrorBound;
pub use network::{EnergyInTime, MIN_INDEXED_SENSORS, SensorNetwork, SensorSnapshot};
pub use settings::{DetectionSpec, SensorPathSpec, SensorSpec, WaypointSpec};
pub(crate) use settings::{check_constants, default_alpha, default_k, default_noise};
pub use trajectory::SensorTrajectory;

use crate::geometry::Vec2;
use crate::units::M_PER_KM;

/// A sensor's noise-free received energy as a function of the target's
/// position relative to the sensor, with its analytic gradient.
pub trait SensorModel: Send + Sync + std::fmt::Debug {
    /// Noise-free received energy E_i for a target at offset `r = q − s_i` (metres).
    fn energy(&self, r: Vec2) -> f64;
    /// E_i and ∇_q E_i (per metre) for a target at offset `r = q − s_i`.
    fn energy_and_gradient(&self, r: Vec2) -> (f64, Vec2);
    /// Standard deviation of the additive white Gaussian noise N_i (energy units).
    fn noise_sigma(&self) -> f64;
    /// The model as the paper's law K / d^α, if it is that law: the network then
    /// sums it in its fused kernel instead of calling this trait per sensor.
    fn power_law(&self) -> Option<PowerLawSensor> {
        None
    }
}

/// The paper's model, eq. 1: `E = K / d^α` with `d` in **kilometres**, plus
/// AWGN of standard deviation `noise_sigma`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawSensor {
    /// Gain K (energy units · km^α).
    pub k: f64,
    /// Decay exponent α.
    pub alpha: f64,
    /// Noise standard deviation (energy units).
    pub noise_sigma: f64,
}

/// Distances below this (km) are clamped: E is singular at the sensor itself.
const MIN_DISTANCE_KM: f64 = 1e-6;

impl PowerLawSensor {
    /// K / d^α for d in km: products for α = 1 to 4 (`powf` costs tens of
    /// nanoseconds, and `powi` is a library call), `powf` otherwise.
    #[inline]
    fn law(&self, d: f64) -> f64 {
        match self.alpha {
            2.0 => self.k / (d * d),
            4.0 => {
                let d2 = d * d;
                self.k / (d2 * d2)
            }
            3.0 => self.k / (d * d * d),
            1.0 => self.k / d,
            a => self.k * d.powf(-a),
        }
    }
}

impl SensorModel for PowerLawSensor {
    #[inline]
    fn energy(&self, r: Vec2) -> f64 {
        self.law((r.norm() / M_PER_KM).max(MIN_DISTANCE_KM))
    }

    #[inline]
    fn energy_and_gradient(&self, r: Vec2) -> (f64, Vec2) {
        let d_m = r.norm();
        let d = (d_m / M_PER_KM).max(MIN_DISTANCE_KM);
        let e = self.law(d);
        if d_m == 0.0 {
            return (e, Vec2::zeros());
        }
        // dE/dd = −α E / d (per km); ∇_q d_km = r̂ / 1000.
        let de_dd = -self.alpha * e / d;
        (e, r * (de_dd / (d_m * M_PER_KM)))
    }

    fn noise_sigma(&self) -> f64 {
        self.noise_sigma
    }

    fn power_law(&self) -> Option<PowerLawSensor> {
        Some(*self)
    }
}

/// One sensor of the network: a model and a trajectory.
#[derive(Debug, Clone)]
pub struct Sensor {
    /// Received-energy model.
    pub model: std::sync::Arc<dyn SensorModel>,
    /// Known trajectory s_i(t).
    pub trajectory: SensorTrajectory,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_threshold_radius() {
        let s = PowerLawSensor { k: 10.0, alpha: 2.0, noise_sigma: 0.0 };
        let r = Vec2::new(10f64.sqrt() * 1000.0, 0.0);
        assert!((s.energy(r) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for &alpha in &[1.0, 2.0, 2.7, 3.0, 4.0] {
            let s = PowerLawSensor { k: 10.0, alpha, noise_sigma: 0.0 };
            let r = Vec2::new(1234.0, -2345.0);
            let (e, g) = s.energy_and_gradient(r);
            assert!((e - s.energy(r)).abs() < 1e-14);
            let h = 0.01;
            let gx = (s.energy(r + Vec2::new(h, 0.0)) - s.energy(r - Vec2::new(h, 0.0))) / (2.0 * h);
            let gy = (s.energy(r + Vec2::new(0.0, h)) - s.energy(r - Vec2::new(0.0, h))) / (2.0 * h);
            assert!((g.x - gx).abs() < 1e-6 * g.norm(), "alpha {alpha}");
            assert!((g.y - gy).abs() < 1e-6 * g.norm(), "alpha {alpha}");
        }
    }
}
