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
        self.weight * s.sensors.total_energy(q)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        // The network's gradient is per metre; ×1000 gives the per-km slope
        // that every term uses.
        self.weight * s.sensors.total_energy_and_gradient(q).1 * crate::units::M_PER_KM
    }
    fn kind(&self) -> TermKind {
        TermKind::Exposure { weight: self.weight }
    }
}
