//! The artificial potential U of eq. 15 as a composition of small terms.
//!
//! Each [`PotentialTerm`] states what it can compute — its value and analytic
//! gradient at a position, given the vehicle's [`Situation`] — and nothing
//! more. A [`ForceTerm`] is anything that contributes to the steering force
//! F = −∇U (+ extras); every potential term is one through `−gradient`. The
//! current-following term is a force but not a potential: real currents are
//! rotational, so the paper's velocity potential ϕ with υ = −∇ϕ need not exist,
//! and silentrun adds `w_E'·υ` to the force directly.

mod exposure;
mod flow;
mod goal;
mod repulsion;

pub use exposure::ExposureTerm;
pub use flow::{CourseKeeping, CurrentFollowing};
pub use goal::GoalAttraction;
pub use repulsion::{BoundaryRepulsion, ObstacleRepulsion, RepulsionParams, VehicleRepulsion};

use crate::geometry::{ConvexPolygon, Vec2};
use crate::sensors::SensorSnapshot;

/// What a vehicle knows at one planning instant.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    /// Time, seconds.
    pub t: f64,
    /// Sensor positions at `t`.
    pub sensors: &'a SensorSnapshot<'a>,
    /// Obstacles this vehicle has sensed at or before `t` (eq. 13's B(t)).
    pub known_obstacles: &'a [ConvexPolygon],
    /// Positions of the other vehicles still under way, metres.
    pub others: &'a [Vec2],
    /// The vehicle's goal, if it has one.
    pub goal: Option<Vec2>,
    /// The current velocity at the vehicle's position, m/s.
    pub current: Vec2,
}

/// A term of the potential U: a value and its analytic gradient.
pub trait PotentialTerm: Send + Sync + std::fmt::Debug {
    /// U_term(q) in potential units (dimensionless, lengths in km as in the paper).
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64;
    /// ∇U_term with respect to position measured in **km** (potential units
    /// per km), the paper's convention shared by every term; `q` is in metres.
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2;
}

/// A contribution to the steering force at `q`.
pub trait ForceTerm: Send + Sync + std::fmt::Debug {
    /// Force, potential units per km (same scale as [`PotentialTerm::gradient`]).
    fn force(&self, q: Vec2, s: &Situation<'_>) -> Vec2;
    /// Whether this term pulls towards a goal or along a course: such terms
    /// are switched off while a vehicle escapes a local minimum, the rest
    /// (repulsion, exposure, current) stay on and keep it safe.
    fn is_attraction(&self) -> bool {
        false
    }
}

/// The repulsive potential of eq. 8 / eq. 11 for a distance ρ (km) with its
/// derivative dU/dρ (per km); zero beyond ρ0.
#[inline]
pub(crate) fn repulsion_profile(rho_km: f64, p: &RepulsionParams) -> (f64, f64) {
    if rho_km > p.rho0_km {
        return (0.0, 0.0);
    }
    let rho = rho_km.max(1e-9);
    let a = 1.0 / rho - 1.0 / p.rho0_km;
    (0.5 * p.eta * a * a, -p.eta * a / (rho * rho))
}

#[cfg(test)]
pub(crate) mod gradient_check {
    //! Central finite differences against every analytic gradient.
    use super::*;

    pub fn check(term: &dyn PotentialTerm, q: Vec2, s: &Situation<'_>) {
        let g = term.gradient(q, s);
        let h = 0.5; // metres
        let per_km = crate::units::M_PER_KM / (2.0 * h);
        let fd = Vec2::new(
            (term.value(q + Vec2::new(h, 0.0), s) - term.value(q - Vec2::new(h, 0.0), s)) * per_km,
            (term.value(q + Vec2::new(0.0, h), s) - term.value(q - Vec2::new(0.0, h), s)) * per_km,
        );
        let scale = g.norm().max(fd.norm()).max(1e-12);
        assert!((g - fd).norm() <= 1e-5 * scale, "{term:?} at {q:?}: analytic {g:?} vs finite difference {fd:?}");
    }
}
