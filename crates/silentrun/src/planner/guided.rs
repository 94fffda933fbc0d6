//! The guided strategy: follow the globally optimal path, replan on news.
//!
//! A guided vehicle plans its space–time optimal path (see
//! [`crate::optimal::spacetime`]) from where it is to its goal over the
//! obstacles it knows, and follows it with a local potential: a constant pull
//! towards a *carrot* that runs ahead of it along the path, plus the same
//! repulsion from vehicles, obstacles and the boundary as every strategy.
//! When it senses a new obstacle it replans from its position and time.
//!
//! The plan assumes the sensors' trajectories are known ahead (as for the
//! optimal reference): the scenario's linear and waypoint paths are exact, so
//! the guided strategy shows what perfect prediction of the network gives.
//!
//! The plan keeps `clearance_km` (0.5 km) from the sides of S and from every
//! known obstacle, and the vehicle's repulsion from them acts within
//! `repulsion_range_km` (1 km), not the paper's 5 km: a repulsion reaching
//! past the plan's clearance pushes the vehicle off a plan that runs near a
//! side or an obstacle — where the optimum often runs (with 2 km and 5 km the
//! guided vehicles of seed 3 were 7.0 % above it, with 0.5 and 1 km 3.6 %).

use super::local_minima::LocalMinima;
use super::path_guide::PathGuide;
use super::{Escapes, Steer, Steering, SteeringSetup, Strategy, safety_terms_with_walls};
use crate::checks::{Check, non_negative, positive};
use crate::error::FieldError;
use crate::geometry::{ConvexPolygon, Lattice, Region, Vec2};
use crate::optimal::spacetime::{DEFAULT_TIME_REFINEMENT, SpaceTimeProblem, solve, solve_near};
use crate::potential::{CourseKeeping, Potential, PotentialTerm, RepulsionParams, Situation, TermKind};
use crate::sensors::SensorNetwork;
use crate::units::{M_PER_KM, km_to_m, m_to_km};
use serde::{Deserialize, Serialize};

/// The strategy's name.
pub const NAME: &str = "guided";

/// The guided strategy: plan the space–time optimal path, follow it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GuidedSpec {
    /// Grid spacing of the planner's space–time solve, m.
    #[serde(default = "default_resolution")]
    pub resolution_m: f64,
    /// Distance the plan keeps from the sides of S and from known obstacles, km.
    #[serde(default = "default_clearance")]
    pub clearance_km: f64,
    /// How far ahead along the path the followed point runs, km.
    #[serde(default = "default_lookahead")]
    pub lookahead_km: f64,
    /// Strength of the pull towards that point (per km).
    #[serde(default = "default_gain")]
    pub gain: f64,
    /// The plan treats E_tot above θ less this many standard deviations of
    /// the network's noise as 100 times costlier: it stays undetected where
    /// it can (5σ: a chance of about 3e-7 per step of a false alarm).
    #[serde(default = "default_detection_margin")]
    pub detection_margin_sigma: f64,
    /// ρ0 of the guided vehicle's repulsion from obstacles and from the sides
    /// of S, km (η stays the shared one; vehicles repel each other as in
    /// every strategy). The plan keeps `clearance_km` from them: a repulsion
    /// reaching much farther (the paper's ρ0 = 5 km) would push the vehicle
    /// off any plan that runs near a side or an obstacle, where the optimum
    /// often does.
    #[serde(default = "default_repulsion_range")]
    pub repulsion_range_km: f64,
}

impl Default for GuidedSpec {
    fn default() -> Self {
        toml::from_str("").expect("every guided field has a default")
    }
}

impl GuidedSpec {
    /// Checks the settings; `f` is the block's path (`planner.guided`).
    pub fn validate(&self, f: &str) -> Check {
        positive(&format!("{f}.resolution_m"), self.resolution_m)?;
        non_negative(&format!("{f}.clearance_km"), self.clearance_km)?;
        non_negative(&format!("{f}.lookahead_km"), self.lookahead_km)?;
        positive(&format!("{f}.gain"), self.gain)?;
        non_negative(&format!("{f}.detection_margin_sigma"), self.detection_margin_sigma)?;
        positive(&format!("{f}.repulsion_range_km"), self.repulsion_range_km)?;
        if self.resolution_m < 50.0 {
            return Err(FieldError::new(
                format!("{f}.resolution_m"),
                "below 50 m the space-time grid of S grows past millions of nodes",
                "use 250-1000 m",
            ));
        }
        Ok(())
    }
}

fn default_resolution() -> f64 {
    500.0
}
fn default_clearance() -> f64 {
    0.5
}
fn default_repulsion_range() -> f64 {
    1.0
}
fn default_lookahead() -> f64 {
    1.0
}
fn default_detection_margin() -> f64 {
    5.0
}
fn default_gain() -> f64 {
    40.0
}

/// The guided strategy (registered as `guided`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Guided;

impl Strategy for Guided {
    fn name(&self) -> &str {
        NAME
    }

    fn steering<'a>(&self, setup: &SteeringSetup<'a>) -> Box<dyn Steering + 'a> {
        let p = setup.settings;
        let spec = p.guided.clone();
        let (lookahead, window) = carrot_distances(&spec);
        Box::new(GuidedSteering {
            ctx: PlanContext {
                network: setup.network,
                region: setup.region,
                exposure_cap: setup.exposure_cap,
                speed: setup.speed,
                t_max: setup.t_final,
                goal_tolerance: setup.goal_tolerance,
                threshold: setup.threshold,
                noise_sigma: setup.network.total_noise_sigma(),
            },
            spec,
            lookahead,
            window,
            goal: setup.goal,
            // Its own reach for the walls (obstacles and the sides of S), the shared one for vehicles.
            safety: {
                let reach = |r: RepulsionParams| RepulsionParams { rho0_km: p.guided.repulsion_range_km, ..r };
                safety_terms_with_walls(setup, reach(p.obstacle_repulsion), reach(p.boundary_repulsion))
            },
            carrot: CarrotAttraction { gain: p.guided.gain, point: setup.goal.unwrap_or_default() },
            course: CourseKeeping { direction: setup.course, gain: p.course_gain },
            guide: None,
            planned_over: None,
            escape: LocalMinima::new(setup),
        })
    }
}

/// A guided vehicle's steering: its plan, the carrot on it, its escapes.
#[derive(Debug)]
struct GuidedSteering<'a> {
    ctx: PlanContext<'a>,
    spec: GuidedSpec,
    lookahead: f64,
    window: f64,
    goal: Option<Vec2>,
    safety: Potential,
    /// The pull towards the carrot (towards the goal while there is no plan).
    carrot: CarrotAttraction,
    /// Course keeping, for a vehicle without a goal.
    course: CourseKeeping,
    guide: Option<PathGuide>,
    /// How many known obstacles the plan avoids.
    planned_over: Option<usize>,
    escape: LocalMinima,
}

impl GuidedSteering<'_> {
    /// The attraction it follows now.
    fn attraction(&self) -> &dyn PotentialTerm {
        if self.goal.is_some() { &self.carrot } else { &self.course }
    }
}

impl Steering for GuidedSteering<'_> {
    fn steer(&mut self, q: Vec2, heading: f64, s: &Situation<'_>) -> Steer {
        // (Re)plan when it knows of more obstacles than its plan avoids.
        let mut left = self.goal.map(|g| (g - q).norm());
        if let Some(goal) = self.goal {
            if self.planned_over != Some(s.known_obstacles.len()) {
                self.guide = plan(&self.ctx, &self.spec, q, s.t, goal, s.known_obstacles);
                self.planned_over = Some(s.known_obstacles.len());
            }
            self.carrot.point = goal;
            if let Some(g) = self.guide.as_mut() {
                self.carrot.point = g.carrot(q, self.window, self.lookahead);
                left = Some(g.remaining());
            }
        }
        let escaping = self.escape.escaping();
        let mut force = self.safety.force(q, s, escaping);
        if !escaping {
            force += -self.attraction().gradient(q, s);
        }
        let force = force + self.escape.pull(q);
        let command = if force.norm_squared() > 0.0 { force.y.atan2(force.x) } else { heading };
        let towards = match self.goal {
            Some(_) => self.carrot.point - q,
            None => self.course.direction,
        };
        let escape_started = self.escape.judge(q, s, left, command, towards);
        Steer { force, heading: command, escaping, escape_started }
    }

    fn potential(&self) -> Potential {
        let mut u = self.safety.clone();
        u.push_boxed(self.attraction().clone_term());
        u
    }

    fn escapes(&self) -> Escapes {
        self.escape.report()
    }
}

/// What a guided vehicle plans over: the sensors (their trajectories are
/// known, as for the potential field), S, the cap on E_tot.
#[derive(Debug, Clone, Copy)]
pub struct PlanContext<'a> {
    /// The sensor network.
    pub network: &'a SensorNetwork,
    /// The region S.
    pub region: Region,
    /// The exposure cap on E_tot.
    pub exposure_cap: f64,
    /// Ground speed, m/s.
    pub speed: f64,
    /// Latest arrival, s.
    pub t_max: f64,
    /// Arrival tolerance, m.
    pub goal_tolerance: f64,
    /// Detection threshold θ on E_tot.
    pub threshold: f64,
    /// Standard deviation of the network's measurement noise on E_tot.
    pub noise_sigma: f64,
}

/// Above `θ − detection_margin_sigma · σ` a metre costs this many times its exposure.
const DETECTION_PENALTY: f64 = 100.0;

/// Plans the least-exposure path from `q` at `t` to `goal` avoiding `known`
/// obstacles with the spec's clearance; without clearance if that leaves no
/// path (the vehicle is already close to a side or an obstacle). `None`
/// when no path reaches the goal by `t_max`.
pub fn plan(
    ctx: &PlanContext<'_>,
    spec: &GuidedSpec,
    q: Vec2,
    t: f64,
    goal: Vec2,
    known: &[ConvexPolygon],
) -> Option<PathGuide> {
    let h = spec.resolution_m;
    let cap = ctx.exposure_cap;
    let alarm = ctx.threshold - spec.detection_margin_sigma * ctx.noise_sigma;
    let weigh = |e: f64| if e >= alarm { DETECTION_PENALTY * e.min(cap) } else { e.min(cap) };
    let cost = |p: Vec2, s: f64| weigh(ctx.network.total_energy_at(p, s));
    // The cost rises with E_tot, so the floor of E_tot over a window gives the cost's.
    let floor = |p: Vec2, ta: f64, tb: f64| weigh(ctx.network.energy_floor(p, ta, tb));
    let region = ctx.region;
    let attempt = |clearance: f64| {
        let blocked = |p: Vec2| {
            !region.contains(p)
                || region.boundary_distance(p) < clearance
                || known.iter().any(|o| o.may_be_within(p, clearance) && (o.distance(p) < clearance || o.contains(p)))
        };
        let problem = |h: f64| SpaceTimeProblem {
            lattice: Lattice::covering(region, h),
            blocked: &blocked,
            cost: &cost,
            power: None,
            cost_floor: Some(&floor),
            speed: ctx.speed,
            t0: t,
            t_max: ctx.t_max,
            start: q,
            goal,
            goal_tolerance: ctx.goal_tolerance,
            time_refinement: DEFAULT_TIME_REFINEMENT,
        };
        // The solve at 2h first: its cost bounds the labels of the one at h, which then
        // expands far fewer; the path is the unbounded solve's all the same (`solve_near`
        // falls back to a looser bound, then to none, when nothing lies below it).
        // (The solve at 2h is bounded the same way by the one at 4h.)
        let coarsest = solve(&problem(4.0 * h)).map_or(f64::INFINITY, |coarsest| coarsest.cost);
        let coarse = solve_near(&problem(2.0 * h), coarsest).map_or(f64::INFINITY, |coarse| coarse.cost);
        solve_near(&problem(h), coarse).ok()
    };
    // Less clearance only when the full one leaves no path in time.
    let clearance = km_to_m(spec.clearance_km);
    let path = attempt(clearance).or_else(|| attempt(0.5 * clearance)).or_else(|| attempt(0.0))?;
    let mut points: Vec<Vec2> = path.points.iter().map(|&(_, p)| p).collect();
    if points.last().is_none_or(|&p| (p - goal).norm() > 1e-6) {
        points.push(goal);
    }
    Some(PathGuide::new(points))
}

/// The guided pull: U = gain · ρ (km) towards the carrot, a point that runs
/// ahead of the vehicle along its plan. Constant strength, so that a carrot
/// just ahead pulls as hard as a far goal would and the vehicle keeps to the
/// path.
#[derive(Debug, Clone, Copy)]
pub struct CarrotAttraction {
    /// Pull, potential units per km.
    pub gain: f64,
    /// The point it pulls towards, metres.
    pub point: Vec2,
}

impl PotentialTerm for CarrotAttraction {
    fn value(&self, q: Vec2, _s: &Situation<'_>) -> f64 {
        self.gain * m_to_km((q - self.point).norm())
    }
    fn gradient(&self, q: Vec2, _s: &Situation<'_>) -> Vec2 {
        if (q - self.point).norm() > 1e-9 { self.gain * (q - self.point).normalize() } else { Vec2::zeros() }
    }
    fn kind(&self) -> TermKind {
        TermKind::Attraction("carrot attraction")
    }
}

/// Lookahead and search window of the carrot, m.
fn carrot_distances(spec: &GuidedSpec) -> (f64, f64) {
    let lookahead = km_to_m(spec.lookahead_km);
    (lookahead, 4.0 * lookahead.max(M_PER_KM))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn carrot_attraction_gradient_matches_finite_differences() {
        let snap_net = crate::sensors::SensorNetwork::default();
        let snapshot = snap_net.snapshot(0.0);
        let s = Situation {
            t: 0.0,
            sensors: &snapshot,
            known_obstacles: &[],
            others: &[],
            goal: None,
            current: Vec2::zeros(),
            reading: None,
        };
        let carrot = CarrotAttraction { gain: 20.0, point: Vec2::new(3000.0, -2000.0) };
        crate::potential::gradient_check::check(&carrot, Vec2::new(100.0, 700.0), &s);
    }
}
