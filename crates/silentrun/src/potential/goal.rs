//! Goal attraction, eq. 10: U_att = ½ ε ρ_goal², ρ_goal in km.

use super::{PotentialTerm, Situation, TermKind};
use crate::geometry::Vec2;
use crate::units::m_to_km;

/// ½ ε ρ_goal(q)², distances in km.
#[derive(Debug, Clone, Copy)]
pub struct GoalAttraction {
    /// Gain ε (potential units per km²).
    pub gain: f64,
}

impl PotentialTerm for GoalAttraction {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        s.goal.map_or(0.0, |g| 0.5 * self.gain * m_to_km((q - g).norm()).powi(2))
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        // ∇_km (½ ε ρ²) = ε (q − g)_km; per-km slopes are the convention of
        // every term (see ExposureTerm).
        s.goal.map_or(Vec2::zeros(), |g| self.gain * (q - g) / crate::units::M_PER_KM)
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction("goal attraction")
    }
}
