//! The paper's method: descend U of eq. 15 with goal attraction (eq. 10) —
//! exposure w_E·E_tot, repulsion from sensed obstacles, the nearest vehicle
//! and the sides of S — plus the current-following force w_E'·υ, escaping
//! local minima by a graph search (or a random walk, paper Sec. III).
//!
//! The paper leaves the weights to the user and says nothing of reaching a
//! goal near a sensor or before tf. Three additions from the robotics
//! literature make the vehicles arrive; each is switched off by a zero in
//! `[planner.potential_field]`, which leaves the paper's terms alone:
//!
//! - `goal_fade_km`: within this distance of the goal the exposure term fades
//!   as (ρ/ρ_f)² (Ge & Cui 2000, "New potential functions for mobile robot path
//!   planning": repulsive terms that vanish at the goal remove the local
//!   minimum of a goal near a repulsive source);
//! - `goal_pull_floor_km`: the attraction's pull never falls below
//!   ε·floor (a conic well inside the floor, quadratic outside: the usual
//!   conic/quadratic attraction, Choset et al. 2005, Sec. 4.1);
//! - `deadline_slack_km`: deadline awareness — once the spare distance
//!   (tf − t)·v − ρ_goal falls below this, the attraction grows as
//!   slack / spare, so a vehicle that can still reach its goal turns to it;
//! - `deadline_fade_km`: the other side of deadline awareness — as the spare
//!   distance falls from this to zero, the exposure term's weight (and its
//!   barrier's) falls in proportion, so a vehicle that has spent its spare
//!   distance on detours goes to its goal instead of on fleeing a sensor
//!   (silentrun's addition: a vehicle herded by a sensor as fast as itself
//!   otherwise runs out of time, however strong the attraction grows);
//! - `sensor_lookahead_s`: anticipation — the exposure term averages E_tot
//!   over the sensors' positions from now to this far ahead (their paths are
//!   known, paper Sec. II), so a vehicle keeps out of a moving sensor's way;
//! - `sensor_encounter_s`: anticipation by encounters — each sensor counts
//!   with its energy at its closest approach within this horizon, the vehicle
//!   heading for its goal and the sensor keeping its velocity (see
//!   [`ShapedExposure`]), so a sensor on a collision course pushes the vehicle
//!   across its way early;
//! - `detection_margin_sigma` (with `detection_weight`): a barrier —
//!   above θ − k·σ (σ the network's noise) the exposure's potential rises
//!   quadratically, so the vehicle keeps E_tot where the noise is unlikely to
//!   trip θ (the guided planner's alarm level, as a potential);
//! - `obstacle_circulation`: a vortex round each sensed obstacle that stands
//!   between the vehicle and its goal (De Luca & Oriolo 1994; see
//!   [`ObstacleCirculation`]), so a goal straight behind an obstacle is no
//!   trap.

use super::navigation::NavigationCost;
use super::{ExposureFade, Navigator, Steering, SteeringSetup, Strategy, TermSteering, safety_terms};
use crate::checks::{Check, non_negative, positive};
use crate::potential::{
    CourseKeeping, CurrentFollowing, Deadline, ExposureTerm, ForceTerm, GoalAttraction, ObstacleCirculation,
    ShapedExposure, ShapedGoalAttraction,
};
use serde::{Deserialize, Serialize};

/// The strategy's name.
pub const NAME: &str = "potential-field";

/// The potential-field strategy (Ferrari & Foderaro 2010).
#[derive(Debug, Clone, Copy, Default)]
pub struct PotentialField;

/// The attraction of the potential-field strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum AttractionKind {
    /// Eq. 10's ½ερ², with the floor and the deadline awareness when set.
    #[default]
    Quadratic,
    /// A numerical navigation function: the least-cost distance to the goal
    /// over the known world (Barraquand & Latombe 1991), deadline-aware.
    Navigation,
}

/// The additions to the paper's potential (`[planner.potential_field]`);
/// [`PotentialFieldSpec::PAPER`] is the paper's method as published.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PotentialFieldSpec {
    /// The attraction: `quadratic` (eq. 10) or `navigation`.
    #[serde(default)]
    pub attraction: AttractionKind,
    /// Pull of the navigation attraction, per km of cost.
    #[serde(default = "default_navigation_gain")]
    pub navigation_gain: f64,
    /// Grid spacing of the navigation function, m.
    #[serde(default = "default_navigation_resolution")]
    pub navigation_resolution_m: f64,
    /// λ of the navigation function's cost 1 + λ·min(E_tot, cap).
    #[serde(default = "default_navigation_exposure_weight")]
    pub navigation_exposure_weight: f64,
    /// The navigation function is rebuilt at this age (the sensors move), s.
    #[serde(default = "default_navigation_replan")]
    pub navigation_replan_s: f64,
    /// Below this spare distance the navigation function's λ shrinks in
    /// proportion, so the route straightens as time runs out, km (0: never).
    #[serde(default = "default_navigation_slack")]
    pub navigation_slack_km: f64,
    /// The exposure term fades within this distance of the goal, km (0: off).
    #[serde(default = "default_goal_fade")]
    pub goal_fade_km: f64,
    /// The goal pull never falls below goal_gain × this, km (0: off, eq. 10's ½ερ²).
    #[serde(default = "default_goal_pull_floor")]
    pub goal_pull_floor_km: f64,
    /// The attraction grows once the spare distance falls below this, km (0: off).
    #[serde(default = "default_deadline_slack")]
    pub deadline_slack_km: f64,
    /// The exposure term's weight falls to zero with the spare distance below this, km (0: off).
    #[serde(default = "default_deadline_fade")]
    pub deadline_fade_km: f64,
    /// The exposure term looks this far ahead along the sensors' paths, s (0: off).
    #[serde(default = "default_sensor_lookahead")]
    pub sensor_lookahead_s: f64,
    /// Each sensor counts with its energy at its closest approach within this
    /// horizon, s (0: off; replaces `sensor_lookahead_s` when both are set).
    #[serde(default = "default_sensor_encounter")]
    pub sensor_encounter_s: f64,
    /// Later times averaged with now when looking ahead.
    #[serde(default = "default_lookahead_samples")]
    pub lookahead_samples: usize,
    /// The barrier acts above θ less this many standard deviations of the network's noise (0: off).
    #[serde(default = "default_detection_margin")]
    pub detection_margin_sigma: f64,
    /// The barrier's weight, potential units per (energy unit)².
    #[serde(default = "default_detection_weight")]
    pub detection_weight: f64,
    /// A circulation round obstacles between the vehicle and its goal, relative to
    /// the obstacle repulsion's push (0: off).
    #[serde(default)]
    pub obstacle_circulation: f64,
}

impl Default for PotentialFieldSpec {
    fn default() -> Self {
        toml::from_str("").expect("every potential-field field has a default")
    }
}

impl PotentialFieldSpec {
    /// Every addition off: the paper's terms alone.
    pub const PAPER: PotentialFieldSpec = PotentialFieldSpec {
        attraction: AttractionKind::Quadratic,
        navigation_gain: 20.0,
        navigation_resolution_m: 2000.0,
        navigation_exposure_weight: 20.0,
        navigation_replan_s: 900.0,
        navigation_slack_km: 0.0,
        goal_fade_km: 0.0,
        goal_pull_floor_km: 0.0,
        deadline_slack_km: 0.0,
        deadline_fade_km: 0.0,
        sensor_lookahead_s: 0.0,
        sensor_encounter_s: 0.0,
        lookahead_samples: 0,
        detection_margin_sigma: 0.0,
        detection_weight: 0.0,
        obstacle_circulation: 0.0,
    };

    /// Checks the settings; `f` is the block's path (`planner.potential_field`).
    pub fn validate(&self, f: &str) -> Check {
        positive(&format!("{f}.navigation_gain"), self.navigation_gain)?;
        positive(&format!("{f}.navigation_resolution_m"), self.navigation_resolution_m)?;
        if self.navigation_resolution_m < 250.0 {
            return Err(crate::error::FieldError::new(
                format!("{f}.navigation_resolution_m"),
                "below 250 m every replan searches a grid of S of over 100 000 nodes",
                "use 1000-3000 m",
            ));
        }
        non_negative(&format!("{f}.navigation_exposure_weight"), self.navigation_exposure_weight)?;
        positive(&format!("{f}.navigation_replan_s"), self.navigation_replan_s)?;
        non_negative(&format!("{f}.navigation_slack_km"), self.navigation_slack_km)?;
        non_negative(&format!("{f}.goal_fade_km"), self.goal_fade_km)?;
        non_negative(&format!("{f}.goal_pull_floor_km"), self.goal_pull_floor_km)?;
        non_negative(&format!("{f}.deadline_slack_km"), self.deadline_slack_km)?;
        non_negative(&format!("{f}.deadline_fade_km"), self.deadline_fade_km)?;
        non_negative(&format!("{f}.sensor_lookahead_s"), self.sensor_lookahead_s)?;
        non_negative(&format!("{f}.sensor_encounter_s"), self.sensor_encounter_s)?;
        non_negative(&format!("{f}.detection_margin_sigma"), self.detection_margin_sigma)?;
        non_negative(&format!("{f}.detection_weight"), self.detection_weight)?;
        non_negative(&format!("{f}.obstacle_circulation"), self.obstacle_circulation)?;
        if self.sensor_lookahead_s > 0.0 && !(1..=20).contains(&self.lookahead_samples) {
            return Err(crate::error::FieldError::new(
                format!("{f}.lookahead_samples"),
                format!("{} samples", self.lookahead_samples),
                "give 1 to 20 later times (each costs one more sum over the sensors per step)",
            ));
        }
        Ok(())
    }
}

fn default_navigation_gain() -> f64 {
    20.0
}
fn default_navigation_resolution() -> f64 {
    2000.0
}
fn default_navigation_exposure_weight() -> f64 {
    20.0
}
fn default_navigation_replan() -> f64 {
    900.0
}
fn default_navigation_slack() -> f64 {
    8.0
}
fn default_goal_fade() -> f64 {
    5.0
}
fn default_goal_pull_floor() -> f64 {
    40.0
}
fn default_deadline_slack() -> f64 {
    30.0
}
fn default_deadline_fade() -> f64 {
    0.0
}
fn default_sensor_encounter() -> f64 {
    0.0
}
fn default_sensor_lookahead() -> f64 {
    0.0
}
fn default_lookahead_samples() -> usize {
    4
}
fn default_detection_margin() -> f64 {
    5.0
}
fn default_detection_weight() -> f64 {
    2000.0
}

impl Strategy for PotentialField {
    fn name(&self) -> &str {
        NAME
    }

    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let p = setup.settings;
        let pf = &p.potential_field;
        let mut u = safety_terms(setup);
        let deadline = (pf.deadline_slack_km > 0.0).then_some(Deadline {
            speed: setup.speed,
            t_final: setup.t_final,
            slack_km: pf.deadline_slack_km,
        });
        let slot = u.terms().len();
        match setup.goal {
            None => u.push(CourseKeeping { direction: setup.course, gain: p.course_gain }),
            Some(_) if pf.goal_pull_floor_km == 0.0 && deadline.is_none() => {
                u.push(GoalAttraction { gain: p.goal_gain })
            }
            // Also the navigation attraction's stand-in until its first field is built.
            Some(_) => u.push(ShapedGoalAttraction { gain: p.goal_gain, floor_km: pf.goal_pull_floor_km, deadline }),
        }
        let has_goal = setup.goal.is_some();
        let fade_km = if has_goal { pf.goal_fade_km } else { 0.0 };
        let encounter_s = if has_goal { pf.sensor_encounter_s } else { 0.0 };
        let barrier = pf.detection_margin_sigma > 0.0 && pf.detection_weight > 0.0;
        let exposure_slot = u.terms().len();
        let mut exposure_fade = None;
        let fades = pf.deadline_fade_km > 0.0 && has_goal;
        if fade_km == 0.0 && pf.sensor_lookahead_s == 0.0 && encounter_s == 0.0 && !barrier && !fades {
            u.push(ExposureTerm { weight: p.w_exposure });
        } else {
            let level = (setup.threshold - pf.detection_margin_sigma * setup.network.total_noise_sigma()).max(0.0);
            let exposure = ShapedExposure {
                weight: p.w_exposure,
                fade_km,
                lookahead_s: pf.sensor_lookahead_s,
                lookahead_samples: pf.lookahead_samples,
                alarm_level: barrier.then_some(level.max(0.0)),
                alarm_weight: pf.detection_weight,
                encounter_s,
                speed: setup.speed,
            };
            if fades {
                exposure_fade = Some(ExposureFade::new(exposure_slot, exposure, pf.deadline_fade_km, setup));
            }
            u.push(exposure);
        }
        let mut forces: Vec<Box<dyn ForceTerm>> = vec![Box::new(CurrentFollowing { weight: p.w_current })];
        if pf.obstacle_circulation > 0.0 && has_goal {
            forces.push(Box::new(ObstacleCirculation { params: p.obstacle_repulsion, gain: pf.obstacle_circulation }));
        }
        let mut steering = TermSteering::new(setup, u, forces);
        if let Some(fade) = exposure_fade {
            steering = steering.with_exposure_fade(fade);
        }
        if pf.attraction == AttractionKind::Navigation && setup.goal.is_some() {
            Box::new(steering.with_navigator(Navigator {
                slot,
                gain: pf.navigation_gain,
                deadline,
                cost: NavigationCost {
                    resolution_m: pf.navigation_resolution_m,
                    lambda: pf.navigation_exposure_weight,
                    cap: setup.exposure_cap,
                    alarm: Some(setup.alarm_level()),
                    speed: setup.speed,
                    clearance_m: crate::units::km_to_m(p.obstacle_repulsion.rho0_km),
                },
                region: setup.region,
                replan_s: pf.navigation_replan_s,
                slack_km: pf.navigation_slack_km,
                t_final: setup.t_final,
                built: None,
            }))
        } else {
            Box::new(steering)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Region, Vec2, vec2};
    use crate::planner::PlannerSpec;
    use crate::potential::{Situation, TermKind};
    use crate::sensors::{PowerLawSensor, Sensor, SensorNetwork, SensorTrajectory};
    use std::sync::Arc;

    /// The exposure term's weight in the potential the steering shows, and the force it commands.
    fn steer_at(steering: &mut dyn Steering, q: Vec2, t: f64, network: &SensorNetwork, goal: Vec2) -> (f64, Vec2) {
        let snap = network.snapshot(t);
        let s = Situation {
            t,
            sensors: &snap,
            known_obstacles: &[],
            others: &[],
            goal: Some(goal),
            current: Vec2::zeros(),
            reading: None,
        };
        let force = steering.steer(q, 0.0, &s).force;
        let weight = steering
            .potential()
            .terms()
            .iter()
            .find_map(|term| match term.kind() {
                TermKind::Exposure { weight } => Some(weight),
                _ => None,
            })
            .expect("an exposure term");
        (weight, force)
    }

    #[test]
    fn the_exposure_fades_as_the_spare_distance_runs_out() {
        let network = SensorNetwork::new(vec![Sensor {
            model: Arc::new(PowerLawSensor { k: 1500.0, alpha: 4.0, noise_sigma: 0.03 }),
            trajectory: SensorTrajectory::Fixed(vec2(40_000.0, 24_000.0)),
        }]);
        let mut settings = PlannerSpec::default();
        settings.potential_field.deadline_fade_km = 4.0;
        settings.local_minima.window_s = 1e9; // no escape in this test
        let goal = vec2(60_000.0, 20_000.0);
        let setup = SteeringSetup {
            vehicle: 0,
            goal: Some(goal),
            course: vec2(1.0, 0.0),
            speed: 2.0,
            settings: &settings,
            region: Region { width: 90_000.0, height: 80_000.0 },
            network: &network,
            threshold: 1.0,
            exposure_cap: 1.5,
            goal_tolerance: 500.0,
            t0: 0.0,
            t_final: 21_600.0,
            dt: 1.0,
            seed: 1,
            run: 0,
        };
        let w = settings.w_exposure;
        let mut steering = PotentialField.steering(&setup);
        let q = vec2(40_000.0, 20_000.0); // 20 km from the goal, 4 km from the sensor
        // 43.2 km of reach at t0: 23.2 km to spare, the full weight.
        let (full, _) = steer_at(steering.as_mut(), q, 0.0, &network, goal);
        assert_eq!(full, w);
        // 2 km to spare (11 000 s left: 22 km): half the weight.
        let (half, _) = steer_at(steering.as_mut(), q, 21_600.0 - 11_000.0, &network, goal);
        assert!((half - 0.5 * w).abs() < 1e-9 * w, "{half}");
        // None to spare: the exposure pushes no more, and the vehicle heads for its goal.
        let (none, force) = steer_at(steering.as_mut(), q, 21_600.0 - 9_000.0, &network, goal);
        assert_eq!(none, 0.0);
        let to_goal = (goal - q).normalize();
        assert!(force.normalize().dot(&to_goal) > 0.999, "{force:?}");
        // Without the fade the same vehicle is pushed off its way by the sensor.
        let mut plain = settings.clone();
        plain.potential_field.deadline_fade_km = 0.0;
        let setup = SteeringSetup { settings: &plain, ..setup };
        let mut steering = PotentialField.steering(&setup);
        let (_, force) = steer_at(steering.as_mut(), q, 21_600.0 - 9_000.0, &network, goal);
        assert!(force.normalize().dot(&to_goal) < 0.99, "{force:?}");
    }
}
