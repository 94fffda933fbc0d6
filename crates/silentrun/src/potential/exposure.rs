//! The exposure term w_E · E_tot(q, t) of eq. 15 (noise-free: the planner
//! knows the sensors, paper Sec. II).

use super::{PotentialTerm, Situation, TermKind};
use crate::geometry::Vec2;

/// w_E · E_tot(q, t).
#[derive(Debug, Clone, Copy)]
pub struct ExposureTerm {
    /// Weight w_E.
    pub weight: f64,
}

impl PotentialTerm for ExposureTerm {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        self.weight * s.energy(q)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        // The network's gradient is per metre; ×1000 gives the per-km slope
        // that every term uses.
        self.weight * s.energy_and_gradient(q).1 * crate::units::M_PER_KM
    }
    fn kind(&self) -> TermKind {
        TermKind::Exposure { weight: self.weight }
    }
}

/// The exposure term with the potential-field strategy's two additions
/// (each off when zero, leaving eq. 15's w_E·E_tot):
///
/// - fading near the goal, after Ge & Cui (2000): within `fade_km` of the
///   goal the term is multiplied by (ρ/fade_km)², so a goal near a sensor is
///   not ringed by a barrier the attraction cannot cross;
/// - anticipation: E_tot averaged over the sensors' positions at t, t + τ/n,
///   …, t + τ (τ = `lookahead_s`, n = `lookahead_samples`; the sensors' paths
///   are known, paper Sec. II), so a vehicle does not cross in front of a
///   sensor that is coming its way;
/// - a detection barrier: `alarm_weight`·(Ê − `alarm_level`)² added where
///   the (anticipated) Ê exceeds `alarm_level`, so the vehicle keeps the
///   energy below the level where the network's noise would trip θ (the
///   exposure's gradient alone does not: between sensors E_tot can be high
///   where its slope is small).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedExposure {
    /// Weight w_E.
    pub weight: f64,
    /// Distance of the goal within which the term fades, km (0: no fade).
    pub fade_km: f64,
    /// How far ahead the sensors' positions are looked, s (0: now only).
    pub lookahead_s: f64,
    /// How many later times are averaged with now (≥ 1 when `lookahead_s` > 0).
    pub lookahead_samples: usize,
    /// The energy above which the barrier acts (None: no barrier).
    pub alarm_level: Option<f64>,
    /// The barrier's weight, potential units per (energy unit)².
    pub alarm_weight: f64,
}

impl ShapedExposure {
    /// The fade factor f(ρ) and df/dρ (per km) at goal distance `rho` km.
    fn fade(&self, rho: f64) -> (f64, f64) {
        if self.fade_km <= 0.0 || rho >= self.fade_km {
            (1.0, 0.0)
        } else {
            let r = rho / self.fade_km;
            (r * r, 2.0 * r / self.fade_km)
        }
    }

    /// E (anticipated) and its gradient per metre.
    fn energy(&self, q: Vec2, s: &Situation<'_>) -> (f64, Vec2) {
        let (mut e, mut g) = s.energy_and_gradient(q);
        if self.lookahead_s > 0.0 && self.lookahead_samples > 0 {
            let n = self.lookahead_samples;
            for k in 1..=n {
                let (ek, gk) =
                    s.sensors.network().total_energy_and_gradient_at(q, s.t + self.lookahead_s * k as f64 / n as f64);
                e += ek;
                g += gk;
            }
            let m = (n + 1) as f64;
            (e / m, g / m)
        } else {
            (e, g)
        }
    }
}

impl ShapedExposure {
    /// The exposure's potential as a function of Ê: w·Ê plus the barrier, and dU/dÊ.
    fn shape(&self, e: f64) -> (f64, f64) {
        match self.alarm_level {
            Some(level) if e > level => {
                let x = e - level;
                (self.weight * e + self.alarm_weight * x * x, self.weight + 2.0 * self.alarm_weight * x)
            }
            _ => (self.weight * e, self.weight),
        }
    }
}

impl PotentialTerm for ShapedExposure {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        let f = s.goal.map_or(1.0, |g| self.fade(crate::units::m_to_km((q - g).norm())).0);
        f * self.shape(self.energy(q, s).0).0
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        let (e, grad_m) = self.energy(q, s);
        let (u, du) = self.shape(e);
        let grad_u = du * grad_m * crate::units::M_PER_KM;
        match s.goal {
            Some(g) if (q - g).norm() > 0.0 => {
                let d = q - g;
                let (f, df) = self.fade(crate::units::m_to_km(d.norm()));
                f * grad_u + u * df * d / d.norm()
            }
            _ => grad_u,
        }
    }
    fn kind(&self) -> TermKind {
        TermKind::Exposure { weight: self.weight }
    }
}
