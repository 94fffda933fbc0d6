//! Table I's obstacle-avoidance baseline: straight to the goal, deviating
//! only around obstacles, vehicles and the sides of S.

use super::{Steering, SteeringSetup, Strategy, TermSteering, attraction, safety_terms};

/// The strategy's name.
pub const NAME: &str = "obstacle-avoidance";

/// The obstacle-avoidance baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct ObstacleAvoidance;

impl Strategy for ObstacleAvoidance {
    fn name(&self) -> &str {
        NAME
    }

    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let mut u = safety_terms(setup);
        u.push_boxed(attraction(setup));
        Box::new(TermSteering::new(setup, u, Vec::new()))
    }
}
