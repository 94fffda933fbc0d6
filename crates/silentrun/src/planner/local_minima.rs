//! Local minima (paper Sec. III): a greedy descent can stall where forces
//! balance, or oscillate across a ridge. The monitor watches progress over a
//! window and heading reversals; an escape replaces the attraction for a
//! while (repulsion and exposure stay on, so it stays safe) by either of the
//! paper's two remedies:
//!
//! - `wavefront` ("a graph searching technique"): a least-cost path to the
//!   goal over the world the vehicle knows — fast marching on a grid over S
//!   with cost 1 + λ·min(E_tot, cap) at the sensors' present positions, its
//!   sensed obstacles impassable — which the vehicle follows with a pull
//!   towards a point 1 km ahead on it: it leaves the basin towards the goal;
//! - `random-walk`: a pull that sets off across the goal direction, to a
//!   random side, and wanders.

use super::navigation::{MIN_CLEARANCE_M, NavigationCost, NavigationField};
use super::path_guide::PathGuide;
use super::{Escapes, SteeringSetup};
use crate::checks::{Check, non_negative, positive};
use crate::error::FieldError;
use crate::geometry::{Region, Vec2};
use crate::potential::Situation;
use crate::rng::Purpose;
use crate::units::wrap_angle;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// How a stuck vehicle escapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum EscapeMode {
    /// Follow the least-cost path to the goal over the known world (a graph search).
    #[default]
    Wavefront,
    /// A bounded random walk across the goal direction.
    RandomWalk,
}

/// Local-minimum handling (paper Sec. III: graph search or random walk).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LocalMinimaSpec {
    /// How a stuck vehicle escapes (a vehicle without a goal always walks at random).
    #[serde(default)]
    pub escape: EscapeMode,
    /// Length of the progress window, s.
    #[serde(default = "default_window")]
    pub window_s: f64,
    /// A vehicle is stalled when its progress over a window is below this
    /// fraction of the distance it could cover (towards its goal, or net
    /// displacement without a goal).
    #[serde(default = "default_min_progress")]
    pub min_progress_fraction: f64,
    /// A vehicle oscillates when its commanded heading reverses (>90°) this
    /// many times within a window.
    #[serde(default = "default_max_flips")]
    pub max_heading_flips: usize,
    /// How long the first random-walk escape lasts, s; each next one lasts twice as long.
    #[serde(default = "default_escape_duration")]
    pub escape_duration_s: f64,
    /// Strength of the random-walk pull that replaces the attraction during an escape (per km).
    #[serde(default = "default_escape_gain")]
    pub escape_gain: f64,
    /// Standard deviation of the walk's direction change per √s, degrees.
    #[serde(default = "default_walk_sigma")]
    pub walk_sigma_deg: f64,
    /// Escapes allowed per vehicle before it gives up (reported).
    #[serde(default = "default_max_escapes")]
    pub max_escapes: usize,
    /// Grid spacing of the wavefront escape's search, m.
    #[serde(default = "default_wavefront_resolution")]
    pub wavefront_resolution_m: f64,
    /// λ of the wavefront's cost 1 + λ·min(E_tot, cap): how far its path goes round the sensors.
    #[serde(default = "default_wavefront_exposure_weight")]
    pub wavefront_exposure_weight: f64,
    /// Pull along the wavefront path, per km (it must beat the repulsion
    /// that trapped the vehicle, as the guided strategy's pull does).
    #[serde(default = "default_wavefront_gain")]
    pub wavefront_gain: f64,
}

impl Default for LocalMinimaSpec {
    fn default() -> Self {
        toml::from_str("").expect("every local-minima field has a default")
    }
}

impl LocalMinimaSpec {
    /// Checks the settings; `f` is the block's path (`planner.local_minima`).
    pub fn validate(&self, f: &str) -> Check {
        positive(&format!("{f}.window_s"), self.window_s)?;
        non_negative(&format!("{f}.min_progress_fraction"), self.min_progress_fraction)?;
        positive(&format!("{f}.escape_duration_s"), self.escape_duration_s)?;
        non_negative(&format!("{f}.escape_gain"), self.escape_gain)?;
        non_negative(&format!("{f}.walk_sigma_deg"), self.walk_sigma_deg)?;
        positive(&format!("{f}.wavefront_resolution_m"), self.wavefront_resolution_m)?;
        non_negative(&format!("{f}.wavefront_exposure_weight"), self.wavefront_exposure_weight)?;
        positive(&format!("{f}.wavefront_gain"), self.wavefront_gain)?;
        if self.wavefront_resolution_m < 100.0 {
            return Err(FieldError::new(
                format!("{f}.wavefront_resolution_m"),
                "below 100 m every escape searches a grid of S of millions of nodes",
                "use 500-2000 m",
            ));
        }
        if self.max_heading_flips == 0 {
            return Err(FieldError::new(
                format!("{f}.max_heading_flips"),
                "0 would flag every step",
                "give a count >= 1",
            ));
        }
        Ok(())
    }
}

fn default_window() -> f64 {
    600.0
}
fn default_min_progress() -> f64 {
    0.1
}
fn default_max_flips() -> usize {
    30
}
fn default_escape_duration() -> f64 {
    600.0
}
fn default_escape_gain() -> f64 {
    5.0
}
fn default_walk_sigma() -> f64 {
    0.5
}
fn default_max_escapes() -> usize {
    10
}
fn default_wavefront_resolution() -> f64 {
    1000.0
}
fn default_wavefront_exposure_weight() -> f64 {
    20.0
}
fn default_wavefront_gain() -> f64 {
    40.0
}

/// Lookahead and search window of the carrot on a wavefront path, m.
const WAVEFRONT_LOOKAHEAD_M: f64 = 1000.0;
const WAVEFRONT_WINDOW_M: f64 = 4000.0;

/// A vehicle's escapes: the monitor, the random stream of its walks, the
/// path of a wavefront escape, and what the search needs, as every built-in
/// steering uses them.
#[derive(Debug, Clone)]
pub struct LocalMinima {
    monitor: LocalMinimumMonitor,
    rng: ChaCha8Rng,
    dt: f64,
    region: Region,
    exposure_cap: f64,
    /// Energy above which the wavefront's cost is ten times higher.
    alarm: f64,
    speed: f64,
    /// Distance the wavefront path keeps from sensed obstacles, m.
    clearance_m: f64,
    /// The path of the wavefront escape under way.
    route: Option<PathGuide>,
}

impl LocalMinima {
    /// The escapes of the vehicle of `setup` (its own escape stream).
    pub fn new(setup: &SteeringSetup<'_>) -> Self {
        Self {
            monitor: LocalMinimumMonitor::new(setup.settings.local_minima.clone(), setup.speed),
            rng: setup.rng(Purpose::Escape),
            dt: setup.dt,
            region: setup.region,
            exposure_cap: setup.exposure_cap,
            alarm: setup.alarm_level(),
            speed: setup.speed,
            clearance_m: crate::units::km_to_m(setup.settings.obstacle_repulsion.rho0_km),
            route: None,
        }
    }

    /// Whether an escape is under way.
    pub fn escaping(&self) -> bool {
        self.monitor.escape.is_some()
    }

    /// The escape's pull at `q` for this step (zero when not escaping), and
    /// advances the escape by one planner step.
    pub fn pull(&mut self, q: Vec2) -> Vec2 {
        let Some(route) = self.route.as_mut() else { return self.monitor.escape_force(self.dt, &mut self.rng) };
        let carrot = route.carrot(q, WAVEFRONT_WINDOW_M, WAVEFRONT_LOOKAHEAD_M);
        let gain = self.monitor.spec.wavefront_gain;
        let f = (carrot - q).try_normalize(1e-9).map_or(Vec2::zeros(), |d| d * gain);
        if !self.monitor.tick(self.dt) {
            self.route = None;
        }
        f
    }

    /// Judges the step (position, situation, distance left, commanded heading)
    /// and, when the vehicle is stuck, starts an escape across `towards` (or,
    /// for a wavefront escape, along the least-cost path to the goal);
    /// returns whether it started one.
    pub fn judge(&mut self, q: Vec2, s: &Situation<'_>, left: Option<f64>, command: f64, towards: Vec2) -> bool {
        let verdict = self.monitor.observe(s.t, q, left, command);
        let started = self.monitor.react(verdict, Some(towards), &mut self.rng);
        if started && self.monitor.spec.escape == EscapeMode::Wavefront {
            self.route = s.goal.and_then(|goal| self.wavefront_route(q, goal, s));
        }
        started
    }

    /// The least-cost path from `q` to `goal` over what the vehicle knows at
    /// `s.t` (None when no path exists on the grid: the escape then walks).
    fn wavefront_route(&self, q: Vec2, goal: Vec2, s: &Situation<'_>) -> Option<PathGuide> {
        let spec = &self.monitor.spec;
        let mut cost = NavigationCost {
            resolution_m: spec.wavefront_resolution_m,
            lambda: spec.wavefront_exposure_weight,
            cap: self.exposure_cap,
            alarm: Some(self.alarm),
            speed: self.speed,
            clearance_m: self.clearance_m,
        };
        // Less clearance only when the full one leaves no way (the vehicle may be close to an obstacle).
        let path = NavigationField::new(self.region, &cost, q, goal, s).path_from(q);
        path.or_else(|| {
            cost.clearance_m = MIN_CLEARANCE_M.min(self.clearance_m);
            NavigationField::new(self.region, &cost, q, goal, s).path_from(q)
        })
        .map(PathGuide::new)
    }

    /// Escapes started so far, and whether the vehicle gave up.
    pub fn report(&self) -> Escapes {
        Escapes { started: self.monitor.escapes, gave_up: self.monitor.gave_up }
    }
}

/// What the monitor concluded at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MonitorVerdict {
    /// Moving on.
    Fine,
    /// Too little progress over the window.
    Stalled,
    /// The commanded heading keeps reversing.
    Oscillating,
}

/// An escape in progress: a random-walk direction and the time left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscapeState {
    /// Direction of the walk, radians from east.
    pub direction: f64,
    /// Seconds left.
    pub remaining_s: f64,
}

/// Watches one vehicle for stalls and oscillation and runs its escapes.
#[derive(Debug, Clone)]
pub struct LocalMinimumMonitor {
    spec: LocalMinimaSpec,
    speed: f64,
    checkpoint: Option<(f64, f64, Vec2)>, // (t, goal distance, position)
    flips: VecDeque<f64>,
    last_command: Option<f64>,
    /// The escape under way, if any.
    pub escape: Option<EscapeState>,
    /// Escapes started so far.
    pub escapes: usize,
    /// Whether the vehicle gave up escaping (max escapes used).
    pub gave_up: bool,
    /// Stalls and oscillations flagged (including those after giving up).
    pub flagged: usize,
}

impl LocalMinimumMonitor {
    /// A monitor for a vehicle moving at `speed` m/s.
    pub fn new(spec: LocalMinimaSpec, speed: f64) -> Self {
        Self {
            spec,
            speed,
            checkpoint: None,
            flips: VecDeque::new(),
            last_command: None,
            escape: None,
            escapes: 0,
            gave_up: false,
            flagged: 0,
        }
    }

    /// Feeds one planner step: time, position, distance to goal (None
    /// without a goal) and the heading the force commands.
    pub fn observe(&mut self, t: f64, q: Vec2, goal_distance: Option<f64>, command: f64) -> MonitorVerdict {
        if let Some(prev) = self.last_command {
            if wrap_angle(command - prev).abs() > std::f64::consts::FRAC_PI_2 {
                self.flips.push_back(t);
            }
        }
        self.last_command = Some(command);
        while self.flips.front().is_some_and(|&tf| tf < t - self.spec.window_s) {
            self.flips.pop_front();
        }
        if self.escape.is_some() {
            // Progress is judged afresh once the escape is over.
            self.checkpoint = None;
            self.flips.clear();
            return MonitorVerdict::Fine;
        }
        if self.flips.len() >= self.spec.max_heading_flips {
            self.flips.clear();
            self.checkpoint = Some((t, goal_distance.unwrap_or(0.0), q));
            return MonitorVerdict::Oscillating;
        }
        let gd = goal_distance.unwrap_or(0.0);
        match self.checkpoint {
            None => {
                self.checkpoint = Some((t, gd, q));
                MonitorVerdict::Fine
            }
            Some((t0, gd0, q0)) if t - t0 >= self.spec.window_s => {
                let progress = match goal_distance {
                    Some(_) => gd0 - gd,
                    None => (q - q0).norm(),
                };
                self.checkpoint = Some((t, gd, q));
                if progress < self.spec.min_progress_fraction * self.speed * (t - t0) {
                    MonitorVerdict::Stalled
                } else {
                    MonitorVerdict::Fine
                }
            }
            Some(_) => MonitorVerdict::Fine,
        }
    }

    /// Reacts to a verdict: starts an escape if one is left. Returns whether
    /// it started one. The walk sets off across `towards` (the direction of
    /// the goal or course, a vector of any length), to a random side: a trap
    /// in front of the vehicle is left sideways; without `towards` it sets
    /// off anywhere. (A vector, not an angle: the angle is needed only when
    /// an escape starts, and its `atan2` would cost every step.)
    pub fn react(&mut self, verdict: MonitorVerdict, towards: Option<Vec2>, rng: &mut ChaCha8Rng) -> bool {
        if verdict == MonitorVerdict::Fine || self.escape.is_some() {
            return false;
        }
        self.flagged += 1;
        if self.escapes >= self.spec.max_escapes {
            self.gave_up = true;
            return false;
        }
        self.escapes += 1;
        // Each escape lasts twice as long as the one before: a wider basin
        // needs a longer walk, and doubling reaches any width in few tries.
        let direction = match towards {
            Some(v) => {
                let a = v.y.atan2(v.x);
                let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                let z: f64 = rng.sample(StandardNormal);
                a + side * std::f64::consts::FRAC_PI_2 + z * 20f64.to_radians()
            }
            None => rng.random_range(0.0..std::f64::consts::TAU),
        };
        self.escape = Some(EscapeState {
            direction: wrap_angle(direction),
            remaining_s: self.spec.escape_duration_s * 2f64.powi(self.escapes as i32 - 1),
        });
        true
    }

    /// Advances the escape under way by `dt` without a walk; returns whether it goes on.
    pub fn tick(&mut self, dt: f64) -> bool {
        let Some(e) = self.escape.as_mut() else { return false };
        e.remaining_s -= dt;
        if e.remaining_s <= 0.0 {
            self.escape = None;
        }
        self.escape.is_some()
    }

    /// The random-walk pull for this step (zero when not escaping), and
    /// advances the walk by `dt`.
    pub fn escape_force(&mut self, dt: f64, rng: &mut ChaCha8Rng) -> Vec2 {
        let Some(e) = self.escape.as_mut() else { return Vec2::zeros() };
        let f = Vec2::new(e.direction.cos(), e.direction.sin()) * self.spec.escape_gain;
        let z: f64 = rng.sample(StandardNormal);
        e.direction = wrap_angle(e.direction + z * self.spec.walk_sigma_deg.to_radians() * dt.sqrt());
        e.remaining_s -= dt;
        if e.remaining_s <= 0.0 {
            self.escape = None;
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn spec() -> LocalMinimaSpec {
        LocalMinimaSpec::default()
    }

    #[test]
    fn a_vehicle_circling_in_place_is_stalled() {
        let mut m = LocalMinimumMonitor::new(spec(), 2.0);
        let mut verdicts = Vec::new();
        for k in 0..4000 {
            let t = k as f64;
            let a = t * 0.01;
            let q = Vec2::new(100.0 * a.cos(), 100.0 * a.sin());
            verdicts.push(m.observe(t, q, Some(10_000.0), a + 1.57));
        }
        assert!(verdicts.contains(&MonitorVerdict::Stalled));
    }

    #[test]
    fn steady_progress_is_fine_and_flip_flop_is_oscillation() {
        let mut m = LocalMinimumMonitor::new(spec(), 2.0);
        for k in 0..4000 {
            let t = k as f64;
            assert_eq!(m.observe(t, Vec2::new(2.0 * t, 0.0), Some(20_000.0 - 2.0 * t), 0.0), MonitorVerdict::Fine);
        }
        let mut m = LocalMinimumMonitor::new(spec(), 2.0);
        let v: Vec<_> = (0..100)
            .map(|k| m.observe(k as f64, Vec2::zeros(), Some(1e4), if k % 2 == 0 { 0.0 } else { 3.1 }))
            .collect();
        assert!(v.contains(&MonitorVerdict::Oscillating));
    }

    #[test]
    fn escapes_are_bounded() {
        let mut s = spec();
        s.max_escapes = 2;
        s.escape_duration_s = 3.0;
        let mut m = LocalMinimumMonitor::new(s, 2.0);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert!(m.react(MonitorVerdict::Stalled, Some(Vec2::new(1.0, 0.0)), &mut rng));
        for _ in 0..3 {
            assert!(m.escape_force(1.0, &mut rng).norm() > 0.0);
        }
        assert!(m.escape.is_none());
        assert!(m.react(MonitorVerdict::Oscillating, None, &mut rng));
        assert_eq!(m.escape.unwrap().remaining_s, 6.0, "the second escape lasts twice as long");
        m.escape = None;
        assert!(!m.react(MonitorVerdict::Stalled, Some(Vec2::new(1.0, 0.0)), &mut rng));
        assert!(m.gave_up);
        assert_eq!(m.escapes, 2);
    }
}
