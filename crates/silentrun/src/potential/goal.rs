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

/// Spare distance below which the deadline factor stops growing, km (the
/// factor is capped at `slack_km / MIN_SLACK_KM`).
const MIN_SLACK_KM: f64 = 0.05;

/// Deadline awareness: the vehicle moves at `speed` until `t_final`, and
/// once its spare distance s = (t_final − t)·speed − ρ_goal falls below
/// `slack_km` its attraction is multiplied by `slack_km / s` (capped), so a
/// vehicle that can still reach its goal turns to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deadline {
    /// Speed over ground, m/s.
    pub speed: f64,
    /// tf, s.
    pub t_final: f64,
    /// Spare distance at which the attraction starts to grow, km (> 0).
    pub slack_km: f64,
}

/// The spare distance (t_final − t)·speed − ρ_goal, km, of a vehicle at
/// `rho_km` from its goal at time `t` (speed in m/s): what it can still
/// spend on detours before tf. Every deadline-aware piece reads it here.
pub fn spare_km(t_final: f64, speed: f64, t: f64, rho_km: f64) -> f64 {
    m_to_km((t_final - t).max(0.0) * speed) - rho_km
}

impl Deadline {
    /// The factor m and its derivative dm/dρ (per km) at goal distance `rho_km` and time `t`.
    pub fn factor(&self, rho_km: f64, t: f64) -> (f64, f64) {
        let spare = spare_km(self.t_final, self.speed, t, rho_km);
        if spare >= self.slack_km {
            (1.0, 0.0)
        } else if spare > MIN_SLACK_KM {
            // m = S/s with s = R − ρ: dm/dρ = S/s².
            (self.slack_km / spare, self.slack_km / (spare * spare))
        } else {
            (self.slack_km / MIN_SLACK_KM, 0.0)
        }
    }
}

/// Goal attraction with the two additions of the potential-field strategy
/// (each off when zero / absent, leaving eq. 10):
///
/// - a floor on the pull: the cone ε·floor_km·ρ inside `floor_km`, and
///   ½ ε (ρ² + floor_km²) beyond it, so the pull near the goal does not
///   vanish (|∇U| ≥ ε·floor_km) while U and ∇U stay continuous and U ≥ 0;
/// - deadline awareness ([`Deadline`]): U = m(ρ, t) · that attraction (U ≥ 0
///   with U = 0 at the goal keeps m's growth pulling towards the goal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedGoalAttraction {
    /// Gain ε (potential units per km²).
    pub gain: f64,
    /// Distance within which the pull stops shrinking, km (0: the paper's quadratic).
    pub floor_km: f64,
    /// Deadline awareness (None: off).
    pub deadline: Option<Deadline>,
}

impl ShapedGoalAttraction {
    /// The attraction a(ρ) and its slope a'(ρ), ρ in km.
    fn base(&self, rho: f64) -> (f64, f64) {
        let (e, f) = (self.gain, self.floor_km);
        if rho >= f { (0.5 * e * (rho * rho + f * f), e * rho) } else { (e * f * rho, e * f) }
    }

    /// U and dU/dρ at goal distance `rho` km and time `t`.
    fn profile(&self, rho: f64, t: f64) -> (f64, f64) {
        let (a, da) = self.base(rho);
        match self.deadline {
            Some(d) => {
                let (m, dm) = d.factor(rho, t);
                (m * a, m * da + dm * a)
            }
            None => (a, da),
        }
    }
}

impl PotentialTerm for ShapedGoalAttraction {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        s.goal.map_or(0.0, |g| self.profile(m_to_km((q - g).norm()), s.t).0)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        match s.goal {
            Some(g) if (q - g).norm() > 0.0 => {
                let d = q - g;
                d / d.norm() * self.profile(m_to_km(d.norm()), s.t).1
            }
            _ => Vec2::zeros(),
        }
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction(if self.deadline.is_some() {
            "goal attraction (deadline-aware)"
        } else {
            "goal attraction"
        })
    }
}
