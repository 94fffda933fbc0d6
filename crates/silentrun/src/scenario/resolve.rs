//! Drawing a scenario's random blocks into explicit lists (the "resolved"
//! scenario written beside every output, which reruns identically).

use super::validate::obstacle_polygons;
use super::*;
use crate::error::{Error, Result};
use crate::geometry::{ConvexPolygon, Vec2};
use crate::rng::{Purpose, stream};
use crate::sensors::SensorNetwork;
use crate::sensors::SensorPathSpec;
use crate::units::{km_to_m, m_to_km};
use rand::Rng;
use std::f64::consts::TAU;

/// Tries per drawn item before giving up with an error.
const MAX_ATTEMPTS: usize = 100_000;

/// Least distance between two drawn starts, or two drawn goals, km.
const MIN_VEHICLE_SPACING_KM: f64 = 1.0;

/// Interval of the quiet-start and quiet-goal checks, s.
const QUIET_STEP_S: f64 = 300.0;
/// How often a contested draw's straight run is checked against θ, s.
const CONTESTED_STEP_S: f64 = 60.0;

/// Least gap between two drawn obstacles, km.
const MIN_OBSTACLE_GAP_KM: f64 = 1.0;

/// A validated scenario without random blocks: every sensor, obstacle and
/// vehicle is listed.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplicitScenario {
    spec: ScenarioSpec,
    file: String,
}

impl ExplicitScenario {
    /// The explicit spec.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// The file it was drawn from, for messages.
    pub fn file(&self) -> &str {
        &self.file
    }
}

use crate::units::km_point as km;

fn to_km(p: Vec2) -> [f64; 2] {
    [m_to_km(p.x), m_to_km(p.y)]
}

fn round_m(v: f64) -> f64 {
    // Drawn positions are rounded to the metre (km with 3 decimals) so the
    // resolved TOML is short and reruns exactly what was simulated.
    (v * 1000.0).round() / 1000.0
}

/// Draws the random blocks of `spec` for run `run` (stream of `spec.seed`).
/// Draws that break a rule (a start or goal within the clearance of an
/// obstacle, a sensor path leaving S, …) are redrawn from the same stream.
pub fn resolve(spec: &ScenarioSpec, run: u64) -> Result<ExplicitScenario> {
    resolve_named(spec, run, DEFAULT_SCENARIO_NAME)
}

/// As [`resolve`], naming `file` in errors.
pub fn resolve_named(spec: &ScenarioSpec, run: u64, file: &str) -> Result<ExplicitScenario> {
    validate(spec).map_err(|error| Error::Invalid { file: file.to_string(), error })?;
    let mut out = spec.clone();
    let mut rng = stream(spec.seed, run, Purpose::Scenario, 0);
    let (w, h) = (spec.region.width_km, spec.region.height_km);
    let duration = spec.time.end_s - spec.time.start_s;
    let fail = |field: &str, why: &str, fix: &str| Error::Draw {
        file: file.to_string(),
        field: field.to_string(),
        attempts: MAX_ATTEMPTS,
        why: why.to_string(),
        fix: fix.to_string(),
    };

    if let Some(r) = out.sensors.random.take() {
        for _ in 0..r.count {
            let mut drawn = None;
            for _ in 0..MAX_ATTEMPTS {
                let start = [rng.random_range(0.0..=w), rng.random_range(0.0..=h)];
                let dir: f64 = rng.random_range(0.0..TAU);
                let speed = if r.speed_mps[1] > r.speed_mps[0] {
                    rng.random_range(r.speed_mps[0]..=r.speed_mps[1])
                } else {
                    r.speed_mps[0]
                };
                let vel = [round_m(speed * dir.cos()), round_m(speed * dir.sin())];
                let start = [round_m(start[0]), round_m(start[1])];
                let end = [start[0] + vel[0] * duration / 1000.0, start[1] + vel[1] * duration / 1000.0];
                if (0.0..=w).contains(&end[0]) && (0.0..=h).contains(&end[1]) {
                    drawn = Some(SensorSpec {
                        k: r.k,
                        alpha: r.alpha,
                        noise_sigma: r.noise_sigma,
                        path: SensorPathSpec::Linear { from_km: start, velocity_mps: vel, t_ref_s: spec.time.start_s },
                    });
                    break;
                }
            }
            out.sensors.list.push(drawn.ok_or_else(|| {
                fail("sensors.random", "every straight path left S before tf", "lower sensors.random.speed_mps")
            })?);
        }
    }

    let explicit_obstacles =
        obstacle_polygons(&out.obstacles.list).map_err(|error| Error::Invalid { file: file.to_string(), error })?;

    if let Some(r) = out.vehicles.random.take() {
        let clearance = out.obstacles.random.as_ref().map_or(0.0, |o| o.clearance_km);
        let reach_km = out.vehicles.speed_mps * duration / 1000.0;
        let (lo, hi) = (r.goal_distance_km[0], r.goal_distance_km[1].min(reach_km));
        let m = r.margin_km;
        let free = |p: [f64; 2]| explicit_obstacles.iter().all(|o| m_to_km(o.distance(km(p))) >= clearance.max(1e-3));
        // A vehicle must enter the network undetected: its start sees less
        // than half the threshold at t0 (noise-free).
        let network = SensorNetwork::new(out.sensors.list.iter().map(SensorSpec::to_sensor).collect());
        let at_start = network.snapshot(spec.time.start_s);
        // Below θ/2 at `p` from `from` to `until`, checked every QUIET_STEP_S (the sensors move
        // < 0.2 km in that time).
        let stays_quiet = |p: [f64; 2], from: f64, until: f64| {
            let checks = ((until - from) / QUIET_STEP_S).ceil() as usize;
            (0..=checks).all(|i| {
                let t = (from + i as f64 * QUIET_STEP_S).min(until);
                network.total_energy_at(km(p), t) < 0.5 * spec.detection.threshold
            })
        };
        // With quiet_start_s, the start stays so for a while after t0 too.
        let quiet_start_until = (spec.time.start_s + r.quiet_start_s).min(spec.time.end_s);
        let quiet = |p: [f64; 2]| {
            at_start.total_energy(km(p)) < 0.5 * spec.detection.threshold
                && (quiet_start_until <= spec.time.start_s
                    || stays_quiet(p, (spec.time.start_s + QUIET_STEP_S).min(quiet_start_until), quiet_start_until))
        };
        // ... and it can arrive undetected: its goal stays below θ/2 from the
        // earliest time it could be reached (straight at full speed) to tf.
        let speed = out.vehicles.speed_mps;
        let quiet_goal = |p: [f64; 2], distance_km: f64| {
            let earliest = (spec.time.start_s + km_to_m(distance_km) / speed).min(spec.time.end_s);
            !r.quiet_goals || stays_quiet(p, earliest, spec.time.end_s)
        };
        // ... and, for the contested share, the straight run at full speed from t0 meets the
        // threshold somewhere (checked every CONTESTED_STEP_S: 120 m of run). The whole run, also
        // past tf: the rule says where the network lies (across the way), so a shortened horizon
        // draws the same vehicles instead of failing.
        let contested = |start: [f64; 2], goal: [f64; 2]| {
            let (a, b) = (km(start), km(goal));
            let duration_s = (b - a).norm() / speed;
            let checks = (duration_s / CONTESTED_STEP_S).ceil().max(1.0) as usize;
            (0..=checks).any(|i| {
                let f = i as f64 / checks as f64;
                let t = spec.time.start_s + f * duration_s;
                network.total_energy_at(a + (b - a) * f, t) >= spec.detection.threshold
            })
        };
        let contested_count = (r.contested_fraction * r.count as f64).round() as usize;
        // Why draws were rejected, rule by rule, so that a failure names the
        // rule that bit and its own fix (not a generic "lower the distances").
        for j in 0..r.count {
            let mut rejected = VehicleRejections::default();
            let mut drawn = None;
            for _ in 0..MAX_ATTEMPTS {
                let start = [round_m(rng.random_range(m..=w - m)), round_m(rng.random_range(m..=h - m))];
                let d = if hi > lo { rng.random_range(lo..=hi) } else { lo };
                let b: f64 = rng.random_range(0.0..TAU);
                let goal = [round_m(start[0] + d * b.cos()), round_m(start[1] + d * b.sin())];
                let inside = |p: [f64; 2]| p[0] >= m && p[0] <= w - m && p[1] >= m && p[1] <= h - m;
                let spaced = out.vehicles.list.iter().all(|v| {
                    (km(v.start_km) - km(start)).norm() >= km_to_m(MIN_VEHICLE_SPACING_KM)
                        && v.goal_km.is_none_or(|g| (km(g) - km(goal)).norm() >= km_to_m(MIN_VEHICLE_SPACING_KM))
                });
                let rule = if !inside(goal) {
                    Some(VehicleRule::Margin)
                } else if !spaced {
                    Some(VehicleRule::Spacing)
                } else if !(free(start) && free(goal)) {
                    Some(VehicleRule::Clearance)
                } else if !quiet(start) {
                    Some(VehicleRule::QuietStart)
                } else if !quiet_goal(goal, d) {
                    Some(VehicleRule::QuietGoal)
                } else if j < contested_count && !contested(start, goal) {
                    Some(VehicleRule::Contested)
                } else {
                    None
                };
                if let Some(rule) = rule {
                    rejected.count(rule);
                } else {
                    drawn = Some(VehicleSpec {
                        start_km: start,
                        goal_km: Some(goal),
                        course_deg: None,
                        speed_mps: None,
                        max_turn_rate_deg_s: None,
                    });
                    break;
                }
            }
            out.vehicles.list.push(drawn.ok_or_else(|| {
                let (rule, why) = rejected.worst();
                fail("vehicles.random", &why, rule.fix())
            })?);
        }
    }

    if let Some(r) = out.obstacles.random.take() {
        let mut placed: Vec<ConvexPolygon> = explicit_obstacles.clone();
        let half = 0.5 * r.size_km;
        for _ in 0..r.count {
            let mut drawn = None;
            let (mut too_close_to_vehicles, mut too_close_to_obstacles) = (0usize, 0usize);
            for _ in 0..MAX_ATTEMPTS {
                let c = [round_m(rng.random_range(half..=w - half)), round_m(rng.random_range(half..=h - half))];
                // Validation keeps squares well above the polygon tolerance;
                // should one still be flat, say so instead of panicking.
                let sq = ConvexPolygon::square(km(c), km_to_m(r.size_km)).map_err(|e| Error::Invalid {
                    file: file.to_string(),
                    error: crate::error::FieldError::new(
                        "obstacles.random.size_km",
                        format!("a {} km square at [{}, {}] km is not a valid polygon: {e}", r.size_km, c[0], c[1]),
                        "give a larger size_km or a smaller region",
                    ),
                })?;
                let clear_of_vehicles = out.vehicles.list.iter().all(|v| {
                    m_to_km(sq.distance(km(v.start_km))) >= r.clearance_km
                        && v.goal_km.is_none_or(|g| m_to_km(sq.distance(km(g))) >= r.clearance_km)
                });
                let apart = placed.iter().all(|o| {
                    o.vertices().iter().all(|v| m_to_km(sq.distance(*v)) >= MIN_OBSTACLE_GAP_KM)
                        && sq.vertices().iter().all(|v| m_to_km(o.distance(*v)) >= MIN_OBSTACLE_GAP_KM)
                });
                if !clear_of_vehicles {
                    too_close_to_vehicles += 1;
                } else if !apart {
                    too_close_to_obstacles += 1;
                } else {
                    drawn = Some(sq);
                    break;
                }
            }
            let sq = drawn.ok_or_else(|| {
                if too_close_to_vehicles >= too_close_to_obstacles {
                    fail(
                        "obstacles.random",
                        &format!(
                            "clearance: {too_close_to_vehicles} draws came within clearance_km = {} km of a start or goal ({too_close_to_obstacles} within {MIN_OBSTACLE_GAP_KM} km of another obstacle)",
                            r.clearance_km
                        ),
                        "lower obstacles.random.clearance_km or size_km, or use fewer vehicles",
                    )
                } else {
                    fail(
                        "obstacles.random",
                        &format!(
                            "obstacle spacing: {too_close_to_obstacles} draws came within {MIN_OBSTACLE_GAP_KM} km of another obstacle ({too_close_to_vehicles} within the clearance of a start or goal)"
                        ),
                        "lower obstacles.random.count or size_km (obstacles keep 1 km apart)",
                    )
                }
            })?;
            out.obstacles.list.push(ObstacleSpec { vertices_km: sq.vertices().iter().map(|v| to_km(*v)).collect() });
            placed.push(sq);
        }
    }

    validate(&out).map_err(|error| Error::Invalid { file: file.to_string(), error })?;
    Ok(ExplicitScenario { spec: out, file: file.to_string() })
}

/// The rules a drawn start and goal must pass, in the order they are checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum VehicleRule {
    Margin,
    Spacing,
    Clearance,
    QuietStart,
    QuietGoal,
    Contested,
}

impl VehicleRule {
    const ALL: [VehicleRule; 6] =
        [Self::Margin, Self::Spacing, Self::Clearance, Self::QuietStart, Self::QuietGoal, Self::Contested];

    /// The rule as the message names it.
    fn describe(self) -> &'static str {
        match self {
            Self::Margin => "margin: the goal fell within margin_km of a side of S",
            Self::Spacing => "spacing: the start or goal fell within 1 km of another vehicle's",
            Self::Clearance => "clearance: the start or goal fell within the obstacle clearance of an obstacle",
            Self::QuietStart => "quiet start: the start saw E_tot >= threshold/2 at t0",
            Self::QuietGoal => "quiet goal: the goal saw E_tot >= threshold/2 after the earliest arrival",
            Self::Contested => "contested: the straight run from start to goal never met E_tot >= threshold",
        }
    }

    /// What to change when this rule rejects every draw.
    fn fix(self) -> &'static str {
        match self {
            Self::Margin => "lower vehicles.random.margin_km or goal_distance_km, or enlarge the region",
            Self::Spacing => "lower vehicles.random.count (starts and goals keep 1 km apart) or enlarge the region",
            Self::Clearance => "lower obstacles.random.clearance_km, or move or shrink the obstacles in obstacles.list",
            Self::QuietStart => {
                "use fewer or weaker sensors (sensors.random.count, k) or raise detection.threshold: no start is quiet"
            }
            Self::QuietGoal => {
                "set vehicles.random.quiet_goals = false, use fewer or weaker sensors, or raise detection.threshold"
            }
            Self::Contested => {
                "lower vehicles.random.contested_fraction, lengthen goal_distance_km, use more or stronger sensors, or lower detection.threshold"
            }
        }
    }
}

/// How many draws each [`VehicleRule`] rejected.
#[derive(Debug, Default)]
struct VehicleRejections([usize; 6]);

impl VehicleRejections {
    fn count(&mut self, rule: VehicleRule) {
        if let Some(i) = VehicleRule::ALL.iter().position(|r| *r == rule) {
            self.0[i] += 1;
        }
    }

    /// The rule that rejected most draws, and a message with every count.
    fn worst(&self) -> (VehicleRule, String) {
        let mut best = (VehicleRule::Margin, 0usize);
        for (rule, &n) in VehicleRule::ALL.iter().zip(&self.0) {
            if n > best.1 {
                best = (*rule, n);
            }
        }
        let others: Vec<String> = VehicleRule::ALL
            .iter()
            .zip(&self.0)
            .filter(|(r, n)| **r != best.0 && **n > 0)
            .map(|(r, n)| format!("{n} by {}", r.describe().split(':').next().unwrap_or("")))
            .collect();
        let mut why = format!("{} rejected {} draws", best.0.describe(), best.1);
        if !others.is_empty() {
            why.push_str(&format!("; also rejected: {}", others.join(", ")));
        }
        (best.0, why)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_draw_is_explicit_deterministic_and_valid() {
        let spec = ScenarioSpec::paper_default();
        let a = resolve(&spec, 3).unwrap();
        let b = resolve(&spec, 3).unwrap();
        let c = resolve(&spec, 4).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let s = a.spec();
        assert!(s.sensors.random.is_none() && s.vehicles.random.is_none() && s.obstacles.random.is_none());
        assert_eq!(s.sensors.list.len(), 12);
        assert_eq!(s.obstacles.list.len(), 3);
        assert_eq!(s.vehicles.list.len(), 5);
        for v in &s.vehicles.list {
            let g = v.goal_km.unwrap();
            let d = ((g[0] - v.start_km[0]).powi(2) + (g[1] - v.start_km[1]).powi(2)).sqrt();
            assert!((29.99..=34.51).contains(&d), "goal distance {d}");
        }
        // The resolved TOML reruns the same scenario.
        let again = ScenarioSpec::from_toml_str(&s.to_toml(), "resolved").unwrap();
        assert_eq!(&again, s);
        assert_eq!(resolve(&again, 3).unwrap().spec(), s);
    }

    /// Run `run` of `spec` drawn, and its sensor network.
    fn drawn(spec: &ScenarioSpec, run: u64) -> (ScenarioSpec, SensorNetwork) {
        let s = resolve(spec, run).unwrap().spec().clone();
        let network = SensorNetwork::new(s.sensors.list.iter().map(SensorSpec::to_sensor).collect());
        (s, network)
    }

    /// Largest noise-free E_tot at each drawn start over [t0, t0 + window], sampled every 60 s.
    fn loudest_starts(spec: &ScenarioSpec, run: u64, window_s: f64) -> Vec<f64> {
        let (s, network) = drawn(spec, run);
        let t0 = s.time.start_s;
        s.vehicles
            .list
            .iter()
            .map(|v| {
                (0..=(window_s / 60.0) as usize)
                    .map(|i| network.total_energy_at(km(v.start_km), t0 + 60.0 * i as f64))
                    .fold(0.0, f64::max)
            })
            .collect()
    }

    #[test]
    fn quiet_start_s_keeps_every_start_below_half_the_threshold_over_its_window() {
        let mut spec = ScenarioSpec::paper_default();
        let theta = spec.detection.threshold;
        // Fast sensors sweep over some starts within the first hour when only t0 is checked.
        spec.sensors.random.as_mut().unwrap().speed_mps = [0.8, 1.5];
        spec.vehicles.random.as_mut().unwrap().quiet_start_s = 0.0;
        let loud_without: usize =
            (0..10).map(|run| loudest_starts(&spec, run, 3600.0).iter().filter(|&&e| e >= 0.5 * theta).count()).sum();
        assert!(loud_without > 0, "the rule would not be tested: no start is swept over without it");
        spec.vehicles.random.as_mut().unwrap().quiet_start_s = 3600.0;
        for run in 0..10 {
            for e in loudest_starts(&spec, run, 3600.0) {
                // Checked every 300 s by the draw, every 60 s here: the sensors move < 0.45 km between checks.
                assert!(e < 0.6 * theta, "run {run}: a start sees E_tot = {e} within the first hour");
            }
        }
    }

    /// Largest noise-free E_tot along each drawn vehicle's straight run at full speed from t0,
    /// sampled every 10 s (the draw checks every 60 s).
    fn loudest_straight_runs(spec: &ScenarioSpec, run: u64) -> Vec<f64> {
        let (s, network) = drawn(spec, run);
        let speed = s.vehicles.speed_mps;
        s.vehicles
            .list
            .iter()
            .map(|v| {
                let (a, b) = (km(v.start_km), km(v.goal_km.unwrap()));
                let duration_s = (b - a).norm() / speed;
                let n = (duration_s / 10.0).ceil() as usize;
                (0..=n)
                    .map(|i| {
                        let f = i as f64 / n as f64;
                        network.total_energy_at(a + (b - a) * f, s.time.start_s + f * duration_s)
                    })
                    .fold(0.0, f64::max)
            })
            .collect()
    }

    #[test]
    fn contested_vehicles_have_the_network_across_their_straight_run() {
        let mut spec = ScenarioSpec::paper_default();
        spec.vehicles.random.as_mut().unwrap().contested_fraction = 0.0;
        let theta = spec.detection.threshold;
        let quiet_runs = |spec: &ScenarioSpec, which: std::ops::Range<usize>| -> usize {
            (0..10)
                .map(|run| loudest_straight_runs(spec, run)[which.clone()].iter().filter(|&&e| e < theta).count())
                .sum()
        };
        // Without the rule some straight runs never meet θ, so the test can fail.
        assert!(quiet_runs(&spec, 0..3) > 0, "the rule would not be tested: every straight run is contested anyway");
        spec.vehicles.random.as_mut().unwrap().contested_fraction = 0.6;
        // round(0.6 × 5) = 3: the first three vehicles of every run are contested.
        assert_eq!(quiet_runs(&spec, 0..3), 0, "a contested vehicle's straight run stays below θ");
        // The draws stay deterministic, and the others are drawn as before the rule.
        assert_eq!(resolve(&spec, 2).unwrap(), resolve(&spec, 2).unwrap());
        for run in 0..10 {
            let s = resolve(&spec, run).unwrap();
            assert_eq!(s.spec().vehicles.list.len(), 5, "run {run}");
        }
    }

    #[test]
    fn contested_vehicles_that_cannot_be_drawn_name_the_rule_and_its_fix() {
        let mut spec = ScenarioSpec::paper_default();
        // Sensors too weak for any straight run to meet θ (E = 1 at 1 cm; the starts are
        // quiet anyway): no draw can be contested.
        spec.sensors.random.as_mut().unwrap().k = 1e-20;
        spec.vehicles.random.as_mut().unwrap().contested_fraction = 1.0;
        let message = resolve(&spec, 0).unwrap_err().to_string();
        for part in ["vehicles.random", "contested", "contested_fraction"] {
            assert!(message.contains(part), "{part} missing from: {message}");
        }
    }
}
