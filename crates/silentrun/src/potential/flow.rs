//! The current-following force and course keeping.

use super::{ForceTerm, PotentialTerm, Situation, TermKind};
use crate::geometry::Vec2;
use crate::units::m_to_km;

/// The paper's current term w_E'·ϕ enters the force as +w_E'·υ (υ = −∇ϕ). Real
/// currents are rotational and need have no ϕ, so silentrun uses υ directly.
#[derive(Debug, Clone, Copy)]
pub struct CurrentFollowing {
    /// Weight w_E' (potential units per km per m/s).
    pub weight: f64,
}

impl ForceTerm for CurrentFollowing {
    fn force(&self, _q: Vec2, s: &Situation<'_>) -> Vec2 {
        self.weight * s.current
    }
}

/// A constant pull along a fixed course, for vehicles that have no goal (the
/// paper's vehicles "traverse S"; baselines need a direction to keep):
/// U = −gain · (q · d), q in km, so −∇U = gain · d.
#[derive(Debug, Clone, Copy)]
pub struct CourseKeeping {
    /// Unit vector of the course.
    pub direction: Vec2,
    /// Strength, potential units per km.
    pub gain: f64,
}

impl PotentialTerm for CourseKeeping {
    fn value(&self, q: Vec2, _s: &Situation<'_>) -> f64 {
        -self.gain * m_to_km(q.dot(&self.direction))
    }
    fn gradient(&self, _q: Vec2, _s: &Situation<'_>) -> Vec2 {
        -(self.gain * self.direction)
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction("course keeping")
    }
}
