//! The exposure term w_E · E_tot(q, t) of eq. 15 (noise-free: the planner
//! knows the sensors, paper Sec. II).

use super::{PotentialTerm, Situation, TermKind};
use crate::geometry::Vec2;

/// w_E · E_tot(q, t).
#[derive(Debug, Clone, Copy)]
pub struct ExposureTerm {
    /// Weight w_E.
    pub weight: f64,
}

impl PotentialTerm for ExposureTerm {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        self.weight * s.energy(q)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        // The network's gradient is per metre; ×1000 gives the per-km slope
        // that every term uses.
        self.weight * s.energy_and_gradient(q).1 * crate::units::M_PER_KM
    }
    fn kind(&self) -> TermKind {
        TermKind::Exposure { weight: self.weight }
    }
}

/// The exposure term with the potential-field strategy's additions (each
/// off when zero, leaving eq. 15's w_E·E_tot):
///
/// - fading near the goal, after Ge & Cui (2000): within `fade_km` of the
///   goal the term is multiplied by (ρ/fade_km)², so a goal near a sensor is
///   not ringed by a barrier the attraction cannot cross;
/// - anticipation: E_tot averaged over the sensors' positions at t, t + τ/n,
///   …, t + τ (τ = `lookahead_s`, n = `lookahead_samples`; the sensors' paths
///   are known, paper Sec. II), so a vehicle does not cross in front of a
///   sensor that is coming its way;
/// - encounters: each sensor counts with its energy at its closest approach
///   within `encounter_s`, the vehicle heading straight for its goal at
///   `speed` and the sensor keeping its present velocity (the closest point of
///   approach of collision avoidance among moving obstacles; velocity-based
///   potentials: Ge & Cui 2002, "Dynamic motion planning for mobile robots
///   using potential field method"). A sensor on a collision course then
///   pushes the vehicle across its relative velocity well before it is
///   near, instead of away from where it is now — which, against a sensor
///   as fast as the vehicle, is a chase the vehicle loses;
/// - a detection barrier: `alarm_weight`·(Ê − `alarm_level`)² added where
///   the (anticipated) Ê exceeds `alarm_level`, so the vehicle keeps the
///   energy below the level where the network's noise would trip θ (the
///   exposure's gradient alone does not: between sensors E_tot can be high
///   where its slope is small).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedExposure {
    /// Weight w_E.
    pub weight: f64,
    /// Distance of the goal within which the term fades, km (0: no fade).
    pub fade_km: f64,
    /// How far ahead the sensors' positions are looked, s (0: now only).
    pub lookahead_s: f64,
    /// How many later times are averaged with now (≥ 1 when `lookahead_s` > 0).
    pub lookahead_samples: usize,
    /// The energy above which the barrier acts (None: no barrier).
    pub alarm_level: Option<f64>,
    /// The barrier's weight, potential units per (energy unit)².
    pub alarm_weight: f64,
    /// Horizon of the encounters, s (0: off; used in place of `lookahead_s`
    /// when both are set).
    pub encounter_s: f64,
    /// The vehicle's speed over ground, m/s (the encounters assume it).
    pub speed: f64,
}

impl ShapedExposure {
    /// The fade factor f(ρ) and df/dρ (per km) at goal distance `rho` km.
    fn fade(&self, rho: f64) -> (f64, f64) {
        if self.fade_km <= 0.0 || rho >= self.fade_km {
            (1.0, 0.0)
        } else {
            let r = rho / self.fade_km;
            (r * r, 2.0 * r / self.fade_km)
        }
    }

    /// Σᵢ Eᵢ at each sensor's closest approach within the encounter
    /// horizon, and its gradient per metre.
    ///
    /// With r = q − sᵢ, the vehicle's velocity u(q) = v·(g − q)/|g − q| and
    /// the relative velocity w = u − ṡᵢ, the approach comes at
    /// τ = clamp(−r·w/|w|², 0, T) and its offset is r* = r + τ·w. The
    /// gradient is exact: q moves r, turns u (∂u/∂q = −(v/ρ)(I − ĝĝᵀ) =: M,
    /// symmetric) and, inside the horizon, shifts τ
    /// (∇τ = −(w + M·r + 2τ·M·w)/|w|²), so ∇_q Eᵢ(r*) = ∇E + τ·M·∇E + ∇τ·(w·∇E).
    /// Every sensor is summed exactly (no cell list): meant for networks of
    /// up to some thousands of sensors.
    fn encounter_energy(&self, q: Vec2, goal: Vec2, s: &Situation<'_>) -> (f64, Vec2) {
        let to_goal = goal - q;
        let rho = to_goal.norm();
        // At the goal itself the heading is undefined: no turn, no term for it.
        let (u, m) = if rho > 1e-9 {
            let g_hat = to_goal / rho;
            let m = (nalgebra::Matrix2::identity() - g_hat * g_hat.transpose()) * (-self.speed / rho);
            (g_hat * self.speed, m)
        } else {
            (Vec2::zeros(), nalgebra::Matrix2::zeros())
        };
        let (mut e, mut g) = (0.0, Vec2::zeros());
        let network = s.sensors.network();
        for (sensor, p) in network.sensors().iter().zip(s.sensors.positions()) {
            let r = q - p;
            let w = u - sensor.trajectory.velocity(s.t);
            let ww = w.norm_squared();
            let tau_free = if ww > 0.0 { -r.dot(&w) / ww } else { 0.0 };
            let tau = tau_free.clamp(0.0, self.encounter_s);
            let (ei, ge) = sensor.model.energy_and_gradient(r + w * tau);
            let mut gi = ge + m * ge * tau;
            if tau_free > 0.0 && tau_free < self.encounter_s {
                let grad_tau = -(w + m * r + m * w * (2.0 * tau)) / ww;
                gi += grad_tau * w.dot(&ge);
            }
            e += ei;
            g += gi;
        }
        (e, g)
    }

    /// E (anticipated) and its gradient per metre.
    fn energy(&self, q: Vec2, s: &Situation<'_>) -> (f64, Vec2) {
        if let (true, Some(goal)) = (self.encounter_s > 0.0, s.goal) {
            return self.encounter_energy(q, goal, s);
        }
        let (mut e, mut g) = s.energy_and_gradient(q);
        if self.lookahead_s > 0.0 && self.lookahead_samples > 0 {
            let n = self.lookahead_samples;
            for k in 1..=n {
                let (ek, gk) =
                    s.sensors.network().total_energy_and_gradient_at(q, s.t + self.lookahead_s * k as f64 / n as f64);
                e += ek;
                g += gk;
            }
            let m = (n + 1) as f64;
            (e / m, g / m)
        } else {
            (e, g)
        }
    }
}

impl ShapedExposure {
    /// The exposure's potential as a function of Ê: w·Ê plus the barrier, and dU/dÊ.
    fn shape(&self, e: f64) -> (f64, f64) {
        match self.alarm_level {
            Some(level) if e > level => {
                let x = e - level;
                (self.weight * e + self.alarm_weight * x * x, self.weight + 2.0 * self.alarm_weight * x)
            }
            _ => (self.weight * e, self.weight),
        }
    }
}

impl PotentialTerm for ShapedExposure {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        let f = s.goal.map_or(1.0, |g| self.fade(crate::units::m_to_km((q - g).norm())).0);
        f * self.shape(self.energy(q, s).0).0
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        let (e, grad_m) = self.energy(q, s);
        let (u, du) = self.shape(e);
        let grad_u = du * grad_m * crate::units::M_PER_KM;
        match s.goal {
            Some(g) if (q - g).norm() > 0.0 => {
                let d = q - g;
                let (f, df) = self.fade(crate::units::m_to_km(d.norm()));
                f * grad_u + u * df * d / d.norm()
            }
            _ => grad_u,
        }
    }
    fn kind(&self) -> TermKind {
        TermKind::Exposure { weight: self.weight }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec2;
    use crate::potential::gradient_check::check;
    use crate::sensors::{PowerLawSensor, Sensor, SensorNetwork, SensorTrajectory};
    use std::sync::Arc;

    fn moving(from: Vec2, velocity: Vec2) -> Sensor {
        Sensor {
            model: Arc::new(PowerLawSensor { k: 1500.0, alpha: 4.0, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Linear { origin: from, velocity, t_ref: 0.0 },
        }
    }

    fn term(encounter_s: f64) -> ShapedExposure {
        ShapedExposure {
            weight: 5000.0,
            fade_km: 0.0,
            lookahead_s: 0.0,
            lookahead_samples: 0,
            alarm_level: Some(0.5),
            alarm_weight: 2000.0,
            encounter_s,
            speed: 2.0,
        }
    }

    fn situation<'a>(snap: &'a crate::sensors::SensorSnapshot<'a>, goal: Vec2) -> Situation<'a> {
        Situation {
            t: snap.time(),
            sensors: snap,
            known_obstacles: &[],
            others: &[],
            goal: Some(goal),
            current: Vec2::zeros(),
            reading: None,
        }
    }

    #[test]
    fn the_encounter_gradient_is_exact() {
        let net = SensorNetwork::new(vec![
            moving(vec2(30_000.0, 10_000.0), vec2(-1.5, 0.2)),
            moving(vec2(12_000.0, 25_000.0), vec2(0.3, -2.2)),
            moving(vec2(20_000.0, 20_000.0), vec2(0.0, 0.0)),
        ]);
        let snap = net.snapshot(600.0);
        let s = situation(&snap, vec2(40_000.0, 30_000.0));
        // Inside the horizon, at its end (a far approach) and moving apart (τ = 0).
        let points = [
            vec2(10_000.0, 10_000.0),
            vec2(15_000.0, 12_000.0),
            vec2(22_000.0, 18_500.0),
            vec2(2_000.0, 1_000.0),
            vec2(39_000.0, 29_500.0),
            vec2(33_000.0, 12_000.0),
        ];
        for t in [term(600.0), term(1800.0), term(7200.0)] {
            for q in points {
                check(&t, q, &s);
            }
        }
        // The points put approaches inside the 1800 s horizon, past it and behind (τ clamped to 0).
        let goal = s.goal.unwrap();
        let (mut inside, mut past, mut behind) = (0, 0, 0);
        for q in points {
            let u = (goal - q).normalize() * 2.0;
            for (sensor, p) in net.sensors().iter().zip(snap.positions()) {
                let w = u - sensor.trajectory.velocity(snap.time());
                let tau = -(q - p).dot(&w) / w.norm_squared();
                match tau {
                    t if t <= 0.0 => behind += 1,
                    t if t >= 1800.0 => past += 1,
                    _ => inside += 1,
                }
            }
        }
        assert!(inside > 0 && past > 0 && behind > 0, "{inside} / {past} / {behind}");
    }

    #[test]
    fn a_sensor_coming_head_on_pushes_the_vehicle_aside_not_back() {
        // The vehicle at the origin heads east for (30, 0) km; a sensor 12 km
        // ahead comes west at 2 m/s, 1 km north of the vehicle's line.
        let net = SensorNetwork::new(vec![moving(vec2(12_000.0, 1_000.0), vec2(-2.0, 0.0))]);
        let snap = net.snapshot(0.0);
        let s = situation(&snap, vec2(30_000.0, 0.0));
        let q = vec2(0.0, 0.0);
        let now = -term(0.0).gradient(q, &s);
        let ahead = -term(3600.0).gradient(q, &s);
        // Now the sensor is far, and its pull points back along the line.
        assert!(now.x < 0.0 && now.y.abs() < 0.2 * now.x.abs(), "{now:?}");
        // Its approach (in 50 min, 1 km off) pushes south, across the line, and far harder.
        assert!(ahead.y < 0.0 && ahead.y.abs() > 10.0 * ahead.x.abs(), "{ahead:?}");
        assert!(ahead.norm() > 100.0 * now.norm(), "{ahead:?} vs {now:?}");
        // The encounter's energy bounds the present one from above.
        let (e_now, _) = term(0.0).energy(q, &s);
        let (e_ahead, _) = term(3600.0).energy(q, &s);
        assert!(e_ahead > e_now);
    }
}
