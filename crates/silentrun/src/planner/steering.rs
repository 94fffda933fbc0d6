//! A steering that follows a fixed set of terms: the building block of the
//! potential-field strategies.

use super::local_minima::LocalMinima;
use super::{Escapes, Steer, Steering, SteeringSetup};
use crate::geometry::Vec2;
use crate::potential::{
    BoundaryRepulsion, CourseKeeping, ForceTerm, GoalAttraction, ObstacleRepulsion, Potential, PotentialTerm,
    Situation, VehicleRepulsion,
};

/// The repulsion every built-in strategy keeps: obstacles sensed, the
/// nearest other vehicle, the sides of S (in that order).
pub fn safety_terms(setup: &SteeringSetup<'_>) -> Potential {
    let p = setup.settings;
    let mut u = Potential::default();
    u.push(ObstacleRepulsion(p.obstacle_repulsion));
    u.push(VehicleRepulsion(p.vehicle_repulsion));
    u.push(BoundaryRepulsion { region: setup.region, params: p.boundary_repulsion });
    u
}

/// Goal attraction (eq. 10), or course keeping for a vehicle without a goal.
pub fn attraction(setup: &SteeringSetup<'_>) -> Box<dyn PotentialTerm> {
    let p = setup.settings;
    match setup.goal {
        Some(_) => Box::new(GoalAttraction { gain: p.goal_gain }),
        None => Box::new(CourseKeeping { direction: setup.course, gain: p.course_gain }),
    }
}

/// Follows −∇U of a fixed [`Potential`] plus extra forces, and escapes
/// local minima by a bounded random walk (paper Sec. III).
#[derive(Debug)]
pub struct TermSteering {
    potential: Potential,
    forces: Vec<Box<dyn ForceTerm>>,
    escape: LocalMinima,
    goal: Option<Vec2>,
    course: Vec2,
}

impl TermSteering {
    /// Steers by `potential` and `forces` (summed in that order) for the vehicle of `setup`.
    pub fn new(setup: &SteeringSetup<'_>, potential: Potential, forces: Vec<Box<dyn ForceTerm>>) -> Self {
        Self { potential, forces, escape: LocalMinima::new(setup), goal: setup.goal, course: setup.course }
    }
}

impl Steering for TermSteering {
    fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer {
        let escaping = self.escape.escaping();
        let mut force = self.potential.force(q, s, escaping);
        for f in &self.forces {
            force += f.force(q, s);
        }
        let force = force + self.escape.pull();
        let command = if force.norm_squared() > 0.0 { force.y.atan2(force.x) } else { heading };
        let left = self.goal.map(|g| (g - q).norm());
        let towards = match self.goal {
            Some(g) => (g - q).y.atan2((g - q).x),
            None => self.course.y.atan2(self.course.x),
        };
        let escape_started = self.escape.judge(s.t, q, left, command, towards);
        Steer { force, heading: command, escaping, escape_started }
    }

    fn potential(&self) -> Potential {
        self.potential.clone()
    }

    fn escapes(&self) -> Escapes {
        self.escape.report()
    }
}
