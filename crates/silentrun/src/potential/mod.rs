//! The artificial potential U of eq. 15 as a composition of small terms.
//!
//! Each [`PotentialTerm`] states what it can compute — its value and analytic
//! gradient at a position, given the vehicle's [`Situation`] — and what kind
//! of term it is. A [`Potential`] is the ordered set of terms one vehicle
//! steers by: its force is −∇U (attraction terms switched off during an
//! escape), its value is what the figures draw. A [`ForceTerm`] contributes
//! to the steering force without being a gradient: real currents are
//! rotational, so the paper's velocity potential ϕ with υ = −∇ϕ need not
//! exist, and silentrun adds `w_E'·υ` to the force directly
//! ([`CurrentFollowing`]).

mod exposure;
mod flow;
mod goal;
mod repulsion;

pub use exposure::{ExposureTerm, ShapedExposure};
pub use flow::{CourseKeeping, CurrentFollowing};
pub use goal::{Deadline, GoalAttraction, ShapedGoalAttraction, spare_km};
pub use repulsion::{BoundaryRepulsion, ObstacleCirculation, ObstacleRepulsion, RepulsionParams, VehicleRepulsion};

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
    /// Positions of other vehicles still under way, metres, in vehicle
    /// order: the simulator lists every one within the vehicle repulsion's
    /// range ρ0 (`planner.vehicle_repulsion.rho0_km`) and may list some
    /// farther ones (it finds them through a grid, not by scanning the fleet).
    pub others: &'a [Vec2],
    /// The vehicle's goal, if it has one.
    pub goal: Option<Vec2>,
    /// The current velocity at the vehicle's position, m/s.
    pub current: Vec2,
    /// E_tot and its gradient at the vehicle's position, if already summed
    /// (the simulator sums them once per step: the same sum is the network's
    /// measurement and the exposure term's slope).
    pub reading: Option<SensorReading>,
}

/// The noise-free E_tot (eq. 2) and its gradient at one point, summed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorReading {
    /// Where, metres.
    pub at: Vec2,
    /// E_tot(at) without noise.
    pub e_tot: f64,
    /// ∇E_tot(at), per metre.
    pub gradient_per_m: Vec2,
}

impl Situation<'_> {
    /// E_tot(q) and its gradient per metre at the situation's time: the
    /// reading when it is at `q`, else summed over the sensors.
    #[inline]
    pub fn energy_and_gradient(&self, q: Vec2) -> (f64, Vec2) {
        match self.reading {
            Some(r) if r.at == q => (r.e_tot, r.gradient_per_m),
            _ => self.sensors.total_energy_and_gradient(q),
        }
    }

    /// E_tot(q) at the situation's time (the reading when it is at `q`).
    #[inline]
    pub fn energy(&self, q: Vec2) -> f64 {
        match self.reading {
            Some(r) if r.at == q => r.e_tot,
            _ => self.sensors.total_energy(q),
        }
    }
}

/// What a term of U stands for: figures describe and filter terms by it,
/// and escapes switch off the attractions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TermKind {
    /// w_E · E_tot (eq. 15), with its weight.
    Exposure {
        /// w_E.
        weight: f64,
    },
    /// A pull towards a goal, a point or along a course, named (e.g. "goal attraction").
    Attraction(&'static str),
    /// Repulsion from the sensed obstacles (eq. 8, 13).
    ObstacleRepulsion,
    /// Repulsion from the nearest other vehicle (eq. 11–12).
    VehicleRepulsion,
    /// Repulsion from the sides of S.
    BoundaryRepulsion,
    /// Any other term, named.
    Other(&'static str),
}

impl TermKind {
    /// Whether the term pulls towards a goal or along a course: such terms
    /// are switched off while a vehicle escapes a local minimum, the rest
    /// (repulsion, exposure) stay on and keep it safe.
    pub fn is_attraction(self) -> bool {
        matches!(self, TermKind::Attraction(_))
    }
}

/// A term of the potential U: a value and its analytic gradient.
pub trait PotentialTerm: CloneTerm + Send + Sync + std::fmt::Debug {
    /// U_term(q) in potential units (dimensionless, lengths in km as in the paper).
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64;
    /// ∇U_term with respect to position measured in **km** (potential units
    /// per km), the paper's convention shared by every term; `q` is in metres.
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2;
    /// What the term stands for.
    fn kind(&self) -> TermKind;
}

/// Copies a term into a box, so that a [`Potential`] can be kept beyond the
/// step that built it (figures, tests). Implemented for every `Clone` term.
pub trait CloneTerm {
    /// A boxed copy of the term.
    fn clone_term(&self) -> Box<dyn PotentialTerm>;
}

impl<T: PotentialTerm + Clone + 'static> CloneTerm for T {
    fn clone_term(&self) -> Box<dyn PotentialTerm> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn PotentialTerm> {
    fn clone(&self) -> Self {
        self.as_ref().clone_term()
    }
}

/// A contribution to the steering force at `q` that is not a gradient.
pub trait ForceTerm: Send + Sync + std::fmt::Debug {
    /// Force, potential units per km (same scale as [`PotentialTerm::gradient`]).
    fn force(&self, q: Vec2, s: &Situation<'_>) -> Vec2;
}

/// The terms of U one vehicle steers by, in a fixed order (the order of the
/// sums, so results do not depend on anything but the terms).
#[derive(Debug, Clone, Default)]
pub struct Potential {
    terms: Vec<Box<dyn PotentialTerm>>,
}

impl Potential {
    /// The potential of `terms`, summed in that order.
    pub fn new(terms: Vec<Box<dyn PotentialTerm>>) -> Self {
        Self { terms }
    }

    /// The terms.
    pub fn terms(&self) -> &[Box<dyn PotentialTerm>] {
        &self.terms
    }

    /// Appends a term.
    pub fn push(&mut self, term: impl PotentialTerm + 'static) {
        self.terms.push(Box::new(term));
    }

    /// Appends a boxed term.
    pub fn push_boxed(&mut self, term: Box<dyn PotentialTerm>) {
        self.terms.push(term);
    }

    /// Replaces term `index` (a steering whose term changes as it goes).
    pub fn replace(&mut self, index: usize, term: Box<dyn PotentialTerm>) {
        self.terms[index] = term;
    }

    /// U(q), potential units.
    pub fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        self.terms.iter().map(|t| t.value(q, s)).sum()
    }

    /// The force −∇U(q) (potential units per km); while `escaping`, without
    /// the attraction terms.
    pub fn force(&self, q: Vec2, s: &Situation<'_>, escaping: bool) -> Vec2 {
        self.terms.iter().filter(|t| !(escaping && t.kind().is_attraction())).map(|t| -t.gradient(q, s)).sum()
    }

    /// The potential without the terms of `kind` (the 3-D surface leaves out
    /// the boundary repulsion, as the paper's Fig. 4 does).
    pub fn without(&self, kind: TermKind) -> Self {
        Self { terms: self.terms.iter().filter(|t| t.kind() != kind).cloned().collect() }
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
