//! The analytic time-periodic double gyre (Shadden et al. 2005), scaled to the
//! region S: a standard divergence-free test flow with moving separatrix.

use super::{CurrentField, CurrentModel};
use crate::geometry::{Region, Vec2};
use std::f64::consts::PI;

/// Double gyre over S, from the stream function
/// ψ = A·sin(π f(x̂, t))·sin(π ŷ), f = ε sin(ωt) x̂² + (1 − 2ε sin(ωt)) x̂,
/// with x̂ = 2x/W ∈ [0, 2], ŷ = y/H ∈ [0, 1], u = −∂ψ/∂y, v = ∂ψ/∂x in
/// physical units, so the flow is exactly divergence-free on S.
#[derive(Debug, Clone, Copy)]
pub struct DoubleGyre {
    region: Region,
    /// Stream-function amplitude, m²/s.
    a: f64,
    epsilon: f64,
    omega: f64,
}

impl DoubleGyre {
    /// A double gyre whose peak eastward speed at ε = 0 is `peak_speed` (m/s),
    /// with separatrix oscillation `epsilon` and period `period_s` (s).
    pub fn new(region: Region, peak_speed: f64, epsilon: f64, period_s: f64) -> Self {
        Self { region, a: peak_speed * region.height / PI, epsilon, omega: 2.0 * PI / period_s }
    }
}

impl CurrentField for DoubleGyre {
    fn velocity(&self, q: Vec2, t: f64) -> Vec2 {
        let xh = 2.0 * q.x / self.region.width;
        let yh = q.y / self.region.height;
        let s = self.epsilon * (self.omega * t).sin();
        let f = s * xh * xh + (1.0 - 2.0 * s) * xh;
        let df_dxh = 2.0 * s * xh + 1.0 - 2.0 * s;
        let (sf, cf) = (PI * f).sin_cos();
        let (sy, cy) = (PI * yh).sin_cos();
        let u = -self.a * sf * cy * PI / self.region.height;
        let v = self.a * cf * sy * df_dxh * PI * 2.0 / self.region.width;
        Vec2::new(u, v)
    }
    fn model(&self) -> CurrentModel {
        CurrentModel::DoubleGyre {
            width_m: self.region.width,
            height_m: self.region.height,
            a: self.a,
            epsilon: self.epsilon,
            omega: self.omega,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divergence_free_and_scaled() {
        let region = Region { width: 90_000.0, height: 82_510.0 };
        let g = DoubleGyre::new(region, 0.2, 0.25, 43_200.0);
        let h = 1.0;
        let mut max_u: f64 = 0.0;
        for i in 1..20 {
            for j in 1..20 {
                let q = Vec2::new(i as f64 * 4500.0, j as f64 * 4125.5);
                let t = 3000.0 * i as f64;
                let du = (g.velocity(q + Vec2::new(h, 0.0), t).x - g.velocity(q - Vec2::new(h, 0.0), t).x) / (2.0 * h);
                let dv = (g.velocity(q + Vec2::new(0.0, h), t).y - g.velocity(q - Vec2::new(0.0, h), t).y) / (2.0 * h);
                assert!((du + dv).abs() < 1e-9, "divergence {}", du + dv);
                max_u = max_u.max(g.velocity(q, 0.0).x.abs());
            }
        }
        assert!(max_u <= 0.2 + 1e-12 && max_u > 0.15);
        // No flow through the walls of S.
        assert!(g.velocity(Vec2::new(0.0, 30_000.0), 100.0).x.abs() < 1e-12);
        assert!(g.velocity(Vec2::new(30_000.0, 0.0), 100.0).y.abs() < 1e-12);
    }
}
