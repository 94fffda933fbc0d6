//! Strategies: which force terms steer a vehicle, and the local-minimum escape.
//!
//! All strategies share the repulsion terms, the vehicle model and goal
//! attraction (course keeping without a goal); they differ in what else
//! enters the force. The force sets only the heading (paper Sec. IV).

pub mod guided;
mod local_minima;

pub use local_minima::{EscapeState, LocalMinimumMonitor, MonitorVerdict};

use crate::geometry::{Region, Vec2};
use crate::potential::{
    BoundaryRepulsion, CourseKeeping, CurrentFollowing, ExposureTerm, ForceTerm, GoalAttraction, ObstacleRepulsion,
    Situation, VehicleRepulsion,
};
use crate::scenario::PlannerSpec;
use serde::{Deserialize, Serialize};

/// The path-planning strategies compared in Table I.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// The paper's U (eq. 15) plus goal attraction (eq. 10).
    #[default]
    PotentialField,
    /// No exposure term: current following, repulsion and goal attraction.
    MinimumEnergy,
    /// Straight to the goal, deviating only around obstacles, vehicles and the boundary.
    ObstacleAvoidance,
    /// Follows its space–time optimal path (replanned when it senses a new
    /// obstacle) with a pull along the path and the same repulsion.
    Guided,
}

impl Strategy {
    /// All strategies, in Table I order.
    pub const ALL: [Strategy; 4] =
        [Strategy::PotentialField, Strategy::MinimumEnergy, Strategy::ObstacleAvoidance, Strategy::Guided];

    /// The strategy's name as written in scenarios and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::PotentialField => "potential-field",
            Strategy::MinimumEnergy => "minimum-energy",
            Strategy::ObstacleAvoidance => "obstacle-avoidance",
            Strategy::Guided => "guided",
        }
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Strategy::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            format!("unknown strategy `{s}`; use one of potential-field, minimum-energy, obstacle-avoidance, guided")
        })
    }
}

/// One vehicle's planner: a list of force terms.
#[derive(Debug)]
pub struct Planner {
    terms: Vec<Box<dyn ForceTerm>>,
}

impl Planner {
    /// The planner of `strategy` for a vehicle with (or without) a goal; a
    /// vehicle without a goal keeps `course` (unit vector).
    pub fn new(strategy: Strategy, p: &PlannerSpec, region: Region, has_goal: bool, course: Vec2) -> Self {
        let mut terms: Vec<Box<dyn ForceTerm>> = vec![
            Box::new(ObstacleRepulsion(p.obstacle_repulsion)),
            Box::new(VehicleRepulsion(p.vehicle_repulsion)),
            Box::new(BoundaryRepulsion { region, params: p.boundary_repulsion }),
        ];
        if has_goal && strategy == Strategy::Guided {
            // The simulator passes the carrot on the planned path as the goal.
            terms.push(Box::new(Attraction(guided::CarrotAttraction { gain: p.guided.gain })));
        } else if has_goal {
            terms.push(Box::new(Attraction(GoalAttraction { gain: p.goal_gain })));
        } else {
            terms.push(Box::new(CourseKeeping { direction: course, gain: p.course_gain }));
        }
        match strategy {
            Strategy::PotentialField => {
                terms.push(Box::new(Negated(ExposureTerm { weight: p.w_exposure })));
                terms.push(Box::new(CurrentFollowing { weight: p.w_current }));
            }
            Strategy::MinimumEnergy => terms.push(Box::new(CurrentFollowing { weight: p.w_current })),
            Strategy::ObstacleAvoidance | Strategy::Guided => {}
        }
        Self { terms }
    }

    /// The steering force F at `q` (potential units per km); while
    /// `escaping`, without the attraction terms.
    pub fn force(&self, q: Vec2, s: &Situation<'_>, escaping: bool) -> Vec2 {
        self.terms.iter().filter(|t| !(escaping && t.is_attraction())).map(|t| t.force(q, s)).sum()
    }
}

/// Turns a potential term into the force −∇U.
#[derive(Debug)]
struct Negated<T>(T);

impl<T: crate::potential::PotentialTerm> ForceTerm for Negated<T> {
    fn force(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        -self.0.gradient(q, s)
    }
}

/// An attractive potential term's force −∇U (off during escapes).
#[derive(Debug)]
struct Attraction<T>(T);

impl<T: crate::potential::PotentialTerm> ForceTerm for Attraction<T> {
    fn force(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        -self.0.gradient(q, s)
    }
    fn is_attraction(&self) -> bool {
        true
    }
}
