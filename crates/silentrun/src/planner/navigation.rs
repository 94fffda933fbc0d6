//! A numerical navigation function over what a vehicle knows (Barraquand &
//! Latombe 1991): the least cost T(q) of reaching the goal from q, by fast
//! marching on a grid over S with the sensed obstacles impassable and cost
//! 1 + λ·min(E_tot, cap) at each node, E_tot taken with the sensors where
//! they will be when the vehicle could first get there (t + distance/speed:
//! their paths are known, paper Sec. II) and made ten times costlier above
//! the alarm level θ − kσ. Its descent leads
//! to the goal from anywhere reachable (no local minima of its own); the
//! potential-field strategy may use it as its attraction, and every built-in
//! steering escapes local minima along it (the paper's "graph searching
//! technique", Sec. III).

use crate::geometry::{Lattice, Region, Vec2};
use crate::optimal::fmm::{Order, descend, fast_marching, gradient_at};
use crate::optimal::{Arrival, CostGrid};
use crate::potential::{Deadline, PotentialTerm, Situation, TermKind};
use crate::units::m_to_km;
use std::sync::Arc;

/// The least clearance from sensed obstacles a search falls back to, m.
pub const MIN_CLEARANCE_M: f64 = 1000.0;

/// How much costlier a metre above the alarm level is.
const ALARM_FACTOR: f64 = 10.0;

/// What the cost of a navigation function weighs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigationCost {
    /// Grid spacing, m.
    pub resolution_m: f64,
    /// λ: weight of min(E_tot, cap) in the cost.
    pub lambda: f64,
    /// Cap of E_tot.
    pub cap: f64,
    /// Energy above which a metre is [`ALARM_FACTOR`] times costlier (None: no alarm).
    pub alarm: Option<f64>,
    /// The vehicle's speed, m/s: E_tot at a node is taken when it could get there.
    pub speed: f64,
    /// Distance kept from sensed obstacles, m: the obstacles' repulsion acts
    /// within its ρ0, and a path that hugs one would be pushed off it.
    pub clearance_m: f64,
}

/// The navigation function to one goal at one time.
#[derive(Debug, Clone)]
pub struct NavigationField {
    cost: CostGrid,
    arrival: Arrival,
    goal: Vec2,
}

impl NavigationField {
    /// T over `region` to `goal` for a vehicle at `from` at time `s.t`, from
    /// what `s` holds (the sensors, the sensed obstacles), weighed by `c`.
    pub fn new(region: Region, c: &NavigationCost, from: Vec2, goal: Vec2, s: &Situation<'_>) -> Self {
        let lattice = Lattice::covering(region, c.resolution_m);
        let blocked = |p: Vec2| {
            !region.contains(p)
                || s.known_obstacles.iter().any(|o| o.may_be_within(p, c.clearance_m) && o.distance(p) < c.clearance_m)
        };
        let network = s.sensors.network();
        let cost = CostGrid::from_fn(lattice, |p| {
            if blocked(p) {
                return f64::INFINITY;
            }
            let e = network.total_energy_at(p, s.t + (p - from).norm() / c.speed);
            let alarm = if c.alarm.is_some_and(|a| e >= a) { ALARM_FACTOR } else { 1.0 };
            1.0 + c.lambda * alarm * e.min(c.cap)
        });
        let arrival = fast_marching(&cost, &[goal], Order::First);
        Self { cost, arrival, goal }
    }

    /// T(q), metres of cost (infinite outside the grid or where unreachable).
    pub fn value(&self, q: Vec2) -> f64 {
        self.arrival.value_at(q)
    }

    /// ∇T(q) (dimensionless: cost per metre), None where T is not defined.
    pub fn gradient(&self, q: Vec2) -> Option<Vec2> {
        gradient_at(&self.arrival, q).filter(|g| g.x.is_finite() && g.y.is_finite())
    }

    /// The path of steepest descent from `q` to the goal (None if unreachable).
    pub fn path_from(&self, q: Vec2) -> Option<Vec<Vec2>> {
        descend(&self.arrival, &self.cost, q, Some(self.goal), 0.25 * self.arrival.lattice().h())
            .filter(|p| p.len() >= 2)
    }
}

/// The navigation attraction U = m(ρ, t)·gain·T_km(q): a pull of at least
/// `gain` per km along the least-cost way to the goal (|∇T| = cost ≥ 1),
/// deadline-aware when `deadline` is set; where T is not defined (outside the
/// grid) the straight cone gain·ρ_km.
#[derive(Debug, Clone)]
pub struct NavigationAttraction {
    /// Pull, potential units per km of cost.
    pub gain: f64,
    /// The field followed.
    pub field: Arc<NavigationField>,
    /// Deadline awareness (None: off).
    pub deadline: Option<Deadline>,
}

impl NavigationAttraction {
    /// a = gain·T_km and ∇a (per km) at `q`.
    fn base(&self, q: Vec2) -> (f64, Vec2) {
        let t = self.field.value(q);
        match self.field.gradient(q).filter(|_| t.is_finite()) {
            Some(g) => (self.gain * m_to_km(t), self.gain * g),
            None => {
                let d = q - self.field.goal;
                let dir = d.try_normalize(1e-9).unwrap_or_else(Vec2::zeros);
                (self.gain * m_to_km(d.norm()), self.gain * dir)
            }
        }
    }
}

impl PotentialTerm for NavigationAttraction {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        let (a, _) = self.base(q);
        let rho = m_to_km((q - self.field.goal).norm());
        self.deadline.map_or(a, |d| d.factor(rho, s.t).0 * a)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        let (a, grad_a) = self.base(q);
        let Some(d) = self.deadline else { return grad_a };
        let r = q - self.field.goal;
        let (m, dm) = d.factor(m_to_km(r.norm()), s.t);
        let grad_rho = r.try_normalize(1e-9).unwrap_or_else(Vec2::zeros);
        m * grad_a + a * dm * grad_rho
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction(if self.deadline.is_some() {
            "navigation attraction (deadline-aware)"
        } else {
            "navigation attraction"
        })
    }
}
