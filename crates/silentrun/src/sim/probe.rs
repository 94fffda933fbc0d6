//! The potential a vehicle's steering followed at given times, recovered by
//! re-running the simulation (deterministic: the same world, strategy and
//! run give the same states). Figures draw what the vehicle followed, not
//! a reconstruction of it.

use super::observer::{Observer, Steered, Stopped};
use super::{World, simulate};
use crate::geometry::Vec2;
use crate::planner::Strategy;
use crate::potential::Potential;

/// What a probe captured: the potential after the planner step at `t`,
/// with the vehicle at `position` then.
#[derive(Debug, Clone)]
pub struct Captured {
    /// The planner step, s.
    pub t: f64,
    /// The vehicle's position at that step, m.
    pub position: Vec2,
    /// The potential its steering followed.
    pub potential: Potential,
}

/// Captures vehicle `vehicle`'s [`Potential`] as it was after its last
/// planner step at or before each of `times`.
#[derive(Debug)]
pub struct SteeringProbe {
    vehicle: usize,
    times: Vec<f64>,
    captured: Vec<Option<Captured>>,
    /// The latest planner step seen, s.
    now: f64,
    stopped: bool,
}

impl SteeringProbe {
    /// A probe of `vehicle` at `times` (s).
    pub fn new(vehicle: usize, times: &[f64]) -> Self {
        Self {
            vehicle,
            times: times.to_vec(),
            captured: vec![None; times.len()],
            now: f64::NEG_INFINITY,
            stopped: false,
        }
    }

    /// What was captured, in the order of the times (None: the vehicle was
    /// never steered at or before that time).
    pub fn into_captured(self) -> Vec<Option<Captured>> {
        self.captured
    }
}

/// Times within this many seconds count as the same step.
const SAME_TIME_S: f64 = 1e-6;

impl Observer for SteeringProbe {
    fn steered(&mut self, e: &Steered<'_>) {
        if e.vehicle != self.vehicle {
            return;
        }
        self.now = e.t;
        // Only the steps at or before a requested time matter; each overwrites the last.
        if self.times.iter().any(|&t| e.t <= t + SAME_TIME_S) {
            let capture = Captured { t: e.t, position: e.position, potential: e.steering.potential() };
            for (i, &t) in self.times.iter().enumerate() {
                if e.t <= t + SAME_TIME_S {
                    self.captured[i] = Some(capture.clone());
                }
            }
        }
    }

    fn stopped(&mut self, e: &Stopped) {
        self.stopped |= e.vehicle == self.vehicle;
    }

    fn done(&self) -> bool {
        self.stopped || self.times.iter().all(|&t| self.now > t + SAME_TIME_S)
    }
}

/// The potential vehicle `vehicle` followed at each of `times` in run `run`
/// of `strategy` on `world` (the run is simulated up to the last time).
pub fn steering_potentials(
    world: &World,
    strategy: &dyn Strategy,
    run: u64,
    vehicle: usize,
    times: &[f64],
) -> Vec<Option<Captured>> {
    let mut probe = SteeringProbe::new(vehicle, times);
    // A run that fails part-way still hands back what was captured before.
    let _ = simulate(world, strategy, run, &mut probe);
    probe.into_captured()
}
