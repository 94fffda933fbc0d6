//! The kinematic vehicle: constant speed over ground, course turning towards
//! the command at a bounded rate.

use super::{Command, VehicleModel};
use crate::currents::CurrentField;
use crate::geometry::Vec2;
use crate::units::wrap_angle;

/// Constant-ground-speed point vehicle with a turn-rate limit. The current
/// does not move it off its course (the speed-over-ground autopilot of the
/// paper compensates); it only changes the power required.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicVehicle {
    /// Largest course change rate, rad/s.
    pub max_turn_rate: f64,
}

/// Position and course of a kinematic vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicState {
    /// Position, metres.
    pub position: Vec2,
    /// Course over ground, radians from east.
    pub heading: f64,
}

impl VehicleModel for KinematicVehicle {
    type State = KinematicState;

    fn initial_state(&self, position: Vec2, heading: f64) -> KinematicState {
        KinematicState { position, heading }
    }

    fn step(&self, s: &mut KinematicState, c: Command, _current: &dyn CurrentField, _t: f64, dt: f64) {
        let max_turn = self.max_turn_rate * dt;
        let turn = wrap_angle(c.heading - s.heading).clamp(-max_turn, max_turn);
        s.heading = wrap_angle(s.heading + turn);
        // Exact arc for the turn (straight when turn = 0), so that the speed
        // over ground is exactly the commanded one.
        let dist = c.ground_speed * dt;
        let mid = s.heading - 0.5 * turn;
        let chord = if turn.abs() > 1e-9 { dist * (0.5 * turn).sin() / (0.5 * turn) } else { dist };
        s.position += Vec2::new(mid.cos(), mid.sin()) * chord;
    }

    fn position(&self, s: &KinematicState) -> Vec2 {
        s.position
    }

    fn heading(&self, s: &KinematicState) -> f64 {
        s.heading
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::currents::NoCurrent;

    #[test]
    fn turns_at_the_limit_and_keeps_speed() {
        let v = KinematicVehicle { max_turn_rate: 0.1 };
        let mut s = v.initial_state(Vec2::zeros(), 0.0);
        let c = Command { heading: std::f64::consts::PI / 2.0, ground_speed: 2.0 };
        v.step(&mut s, c, &NoCurrent, 0.0, 1.0);
        assert!((s.heading - 0.1).abs() < 1e-12);
        let chord = s.position.norm();
        assert!(chord < 2.0 && chord > 1.99);
        for _ in 0..100 {
            v.step(&mut s, c, &NoCurrent, 0.0, 1.0);
        }
        assert!((s.heading - std::f64::consts::PI / 2.0).abs() < 1e-12);
    }
}
