//! Table I's minimum-energy baseline: the potential field without its
//! exposure term — current following, repulsion and goal attraction.

use super::{Steering, SteeringSetup, Strategy, TermSteering, attraction, safety_terms};
use crate::potential::CurrentFollowing;

/// The strategy's name.
pub const NAME: &str = "minimum-energy";

/// The minimum-energy baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct MinimumEnergy;

impl Strategy for MinimumEnergy {
    fn name(&self) -> &str {
        NAME
    }

    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let mut u = safety_terms(setup);
        u.push_boxed(attraction(setup));
        let current = CurrentFollowing { weight: setup.settings.w_current };
        Box::new(TermSteering::new(setup, u, vec![Box::new(current)]))
    }
}
