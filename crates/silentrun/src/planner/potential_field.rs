//! The paper's method: descend U of eq. 15 with goal attraction (eq. 10) —
//! exposure w_E·E_tot, repulsion from sensed obstacles, the nearest vehicle
//! and the sides of S — plus the current-following force w_E'·υ.

use super::{Steering, SteeringSetup, Strategy, TermSteering, attraction, safety_terms};
use crate::potential::{CurrentFollowing, ExposureTerm};

/// The strategy's name.
pub const NAME: &str = "potential-field";

/// The potential-field strategy (Ferrari & Foderaro 2010).
#[derive(Debug, Clone, Copy, Default)]
pub struct PotentialField;

impl Strategy for PotentialField {
    fn name(&self) -> &str {
        NAME
    }

    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let p = setup.settings;
        let mut u = safety_terms(setup);
        u.push_boxed(attraction(setup));
        u.push(ExposureTerm { weight: p.w_exposure });
        Box::new(TermSteering::new(setup, u, vec![Box::new(CurrentFollowing { weight: p.w_current })]))
    }
}
