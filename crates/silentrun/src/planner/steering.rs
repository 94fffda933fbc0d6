//! A steering that follows a fixed set of terms: the building block of the
//! potential-field strategies.

use super::local_minima::LocalMinima;
use super::navigation::{NavigationAttraction, NavigationCost, NavigationField};
use super::{Escapes, Steer, Steering, SteeringSetup};
use crate::geometry::{Region, Vec2};
use crate::potential::{
    BoundaryRepulsion, CourseKeeping, Deadline, ForceTerm, GoalAttraction, ObstacleRepulsion, Potential, PotentialTerm,
    RepulsionParams, ShapedExposure, Situation, VehicleRepulsion, spare_km,
};
use crate::units::m_to_km;
use std::sync::Arc;

/// The repulsion every built-in strategy keeps: obstacles sensed, the
/// nearest other vehicle, the sides of S (in that order).
pub fn safety_terms(setup: &SteeringSetup<'_>) -> Potential {
    let p = setup.settings;
    safety_terms_with_walls(setup, p.obstacle_repulsion, p.boundary_repulsion)
}

/// [`safety_terms`] with other repulsions from the obstacles and the sides
/// of S (the vehicles' stays the settings' own).
pub fn safety_terms_with_walls(
    setup: &SteeringSetup<'_>,
    obstacles: RepulsionParams,
    boundary: RepulsionParams,
) -> Potential {
    let mut u = Potential::default();
    u.push(ObstacleRepulsion(obstacles));
    u.push(VehicleRepulsion(setup.settings.vehicle_repulsion));
    u.push(BoundaryRepulsion { region: setup.region, params: boundary });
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

/// Follows −∇U of a [`Potential`] plus extra forces, and escapes local
/// minima (paper Sec. III); with a [`Navigator`], one of its terms is a
/// navigation attraction kept up to date.
#[derive(Debug)]
pub struct TermSteering {
    potential: Potential,
    forces: Vec<Box<dyn ForceTerm>>,
    escape: LocalMinima,
    goal: Option<Vec2>,
    course: Vec2,
    navigator: Option<Navigator>,
    exposure_fade: Option<ExposureFade>,
}

impl TermSteering {
    /// Steers by `potential` and `forces` (summed in that order) for the vehicle of `setup`.
    pub fn new(setup: &SteeringSetup<'_>, potential: Potential, forces: Vec<Box<dyn ForceTerm>>) -> Self {
        let escape = LocalMinima::new(setup);
        Self { potential, forces, escape, goal: setup.goal, course: setup.course, navigator: None, exposure_fade: None }
    }

    /// Keeps term `navigator.slot` of the potential a current navigation attraction.
    pub fn with_navigator(mut self, navigator: Navigator) -> Self {
        self.navigator = Some(navigator);
        self
    }

    /// Fades term `fade.slot`, an exposure term, as the vehicle's spare distance runs out.
    pub fn with_exposure_fade(mut self, fade: ExposureFade) -> Self {
        self.exposure_fade = Some(fade);
        self
    }
}

/// Deadline awareness on the exposure's side: with the spare distance
/// s = (tf − t)·v − ρ_goal of the vehicle where it is, the exposure term
/// (and its barrier) is weighed by clamp(s / `fade_km`, 0, 1).
///
/// The factor is the vehicle's state, not a function over space: as a
/// function of q it would lower U away from the goal (less spare, less
/// exposure) and push the vehicle that way. So the steering sets the term's
/// weights at each step, and [`Steering::potential`] shows the weights in force.
#[derive(Debug, Clone)]
pub struct ExposureFade {
    slot: usize,
    full: ShapedExposure,
    fade_km: f64,
    speed: f64,
    t_final: f64,
    factor: f64,
}

impl ExposureFade {
    /// Fades `full`, term `slot` of the vehicle of `setup`, below `fade_km` (> 0) of spare distance.
    pub fn new(slot: usize, full: ShapedExposure, fade_km: f64, setup: &SteeringSetup<'_>) -> Self {
        Self { slot, full, fade_km, speed: setup.speed, t_final: setup.t_final, factor: 1.0 }
    }

    /// The weight factor for a vehicle at `q` at time `t` bound for `goal`.
    pub fn factor(&self, q: Vec2, t: f64, goal: Vec2) -> f64 {
        let spare = spare_km(self.t_final, self.speed, t, m_to_km((q - goal).norm()));
        (spare / self.fade_km).clamp(0.0, 1.0)
    }

    fn refresh(&mut self, potential: &mut Potential, q: Vec2, s: &Situation<'_>) {
        let Some(goal) = s.goal else { return };
        let factor = self.factor(q, s.t, goal);
        // Replaced only when the factor moves: it stays 1 for most of a run.
        if factor != self.factor {
            let term = ShapedExposure {
                weight: self.full.weight * factor,
                alarm_weight: self.full.alarm_weight * factor,
                ..self.full
            };
            potential.replace(self.slot, Box::new(term));
            self.factor = factor;
        }
    }
}

/// Rebuilds a navigation attraction when the vehicle knows of more
/// obstacles than it was built over, or when it is older than `replan_s`
/// (the sensors move).
#[derive(Debug, Clone)]
pub struct Navigator {
    /// Index of the attraction in the potential.
    pub slot: usize,
    /// Pull, potential units per km of cost.
    pub gain: f64,
    /// Deadline awareness of the attraction.
    pub deadline: Option<Deadline>,
    /// What the field's cost weighs.
    pub cost: NavigationCost,
    /// S.
    pub region: Region,
    /// Age at which the field is rebuilt, s.
    pub replan_s: f64,
    /// Spare distance below which the field's λ shrinks in proportion, km
    /// (0: never): as time runs out the route straightens towards the goal.
    pub slack_km: f64,
    /// tf, s.
    pub t_final: f64,
    /// When it was last built, over how many known obstacles.
    pub built: Option<(f64, usize)>,
}

impl Navigator {
    fn refresh(&mut self, potential: &mut Potential, q: Vec2, s: &Situation<'_>) {
        let Some(goal) = s.goal else { return };
        let fresh = self.built.is_some_and(|(t, known)| known == s.known_obstacles.len() && s.t - t < self.replan_s);
        if fresh {
            return;
        }
        let mut cost = self.cost;
        if self.slack_km > 0.0 {
            let spare = spare_km(self.t_final, cost.speed, s.t, m_to_km((q - goal).norm()));
            cost.lambda *= (spare / self.slack_km).clamp(0.0, 1.0);
        }
        let field = NavigationField::new(self.region, &cost, q, goal, s);
        let term = NavigationAttraction { gain: self.gain, field: Arc::new(field), deadline: self.deadline };
        potential.replace(self.slot, Box::new(term));
        self.built = Some((s.t, s.known_obstacles.len()));
    }
}

impl Steering for TermSteering {
    fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer {
        if let Some(nav) = self.navigator.as_mut() {
            nav.refresh(&mut self.potential, q, s);
        }
        if let Some(fade) = self.exposure_fade.as_mut() {
            fade.refresh(&mut self.potential, q, s);
        }
        let escaping = self.escape.escaping();
        let mut force = self.potential.force(q, s, escaping);
        for f in &self.forces {
            force += f.force(q, s);
        }
        let force = force + self.escape.pull(q);
        let command = if force.norm_squared() > 0.0 { force.y.atan2(force.x) } else { heading };
        let left = self.goal.map(|g| (g - q).norm());
        let towards = match self.goal {
            Some(g) => g - q,
            None => self.course,
        };
        let escape_started = self.escape.judge(q, s, left, command, towards);
        Steer { force, heading: command, escaping, escape_started }
    }

    fn potential(&self) -> Potential {
        self.potential.clone()
    }

    fn escapes(&self) -> Escapes {
        self.escape.report()
    }
}
