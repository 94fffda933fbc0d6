//! Repulsion (eq. 8–9, 11–13): from each sensed obstacle (summed, eq. 13),
//! from the nearest other vehicle (eq. 11–12), and from the sides of S.

use super::{ForceTerm, PotentialTerm, Situation, TermKind, repulsion_profile};
use crate::geometry::{ConvexPolygon, Region, Vec2};
use crate::units::{M_PER_KM, m_to_km};

/// η and ρ0 of a repulsive potential (eq. 8), in the paper's km units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RepulsionParams {
    /// Scale η > 0.
    pub eta: f64,
    /// Distance of influence ρ0 > 0, km.
    pub rho0_km: f64,
}

/// Σ over sensed obstacles of eq. 8 with ρ the distance to the polygon.
#[derive(Debug, Clone, Copy)]
pub struct ObstacleRepulsion(pub RepulsionParams);

impl PotentialTerm for ObstacleRepulsion {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        s.known_obstacles.iter().map(|o| repulsion_profile(m_to_km(o.distance(q)), &self.0).0).sum()
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        let mut g = Vec2::zeros();
        for o in s.known_obstacles {
            let Some((away, dist)) = offset_within(o, q, &self.0) else { continue };
            if o.contains(q) {
                // Inside (should never happen): push hard towards the nearest exit.
                let out = if dist > 0.0 { -away / dist } else { Vec2::new(1.0, 0.0) };
                g += out * (-1e12);
                continue;
            }
            let (_, du) = repulsion_profile(m_to_km(dist), &self.0);
            if du != 0.0 && dist > 0.0 {
                g += away / dist * du; // per km of ρ, times ∇ρ (unit vector)
            }
        }
        g
    }
    fn kind(&self) -> TermKind {
        TermKind::ObstacleRepulsion
    }
}

/// A circulation round each sensed obstacle that lies between the vehicle and
/// its goal: the obstacle repulsion's push turned by 90° towards the side of
/// the obstacle's centre the goal lies on, scaled by `gain` and by how squarely the obstacle blocks the
/// way (the cosine between the goal's direction and the way into the
/// obstacle, 0 when the goal is not behind it). Not a gradient: a vortex field
/// (De Luca & Oriolo 1994, "Local incremental planning for nonholonomic mobile
/// robots"; Masoud 2007 on harmonic and vortex fields). Without it a vehicle
/// whose goal lies straight behind an obstacle stops where the goal's pull
/// meets the repulsion (the classic trap of potential fields), and a timed
/// escape leaves and comes back; with it the vehicle slides along the face
/// and round the corner the goal is nearer.
#[derive(Debug, Clone, Copy)]
pub struct ObstacleCirculation {
    /// η and ρ0 of the obstacle repulsion it turns.
    pub params: RepulsionParams,
    /// Strength relative to the repulsion's push (0: off).
    pub gain: f64,
}

impl ForceTerm for ObstacleCirculation {
    fn force(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        let Some(goal) = s.goal else { return Vec2::zeros() };
        let Some(to_goal) = (goal - q).try_normalize(1e-9) else { return Vec2::zeros() };
        let mut f = Vec2::zeros();
        for o in s.known_obstacles {
            let Some((away, dist)) = offset_within(o, q, &self.params) else { continue };
            if dist == 0.0 || o.contains(q) {
                continue;
            }
            let n = away / dist;
            let blocked = -n.dot(&to_goal);
            let (_, du) = repulsion_profile(m_to_km(dist), &self.params);
            if blocked <= 0.0 || du == 0.0 {
                continue;
            }
            // Round the side of the obstacle's centre the goal lies on. (Not the tangent's side
            // nearest the goal: that one turns where the goal is dead behind, and holds the
            // vehicle there.) Moving that way keeps the goal on that side, so the choice holds;
            // with the goal dead behind the centre, to the right.
            let to_centre = o.vertex_centroid() - q;
            let goal_left = to_centre.x * to_goal.y - to_centre.y * to_goal.x > 0.0;
            // Left as seen facing the obstacle (along −n).
            let left = Vec2::new(n.y, -n.x);
            let tangent = if goal_left { left } else { -left };
            f += tangent * (self.gain * blocked * -du);
        }
        f
    }
}

/// The offset from `o`'s nearest boundary point to `q` and its length, when `q` may lie within
/// ρ0 of `o` (the bounding-box test first: most obstacles are far).
fn offset_within(o: &ConvexPolygon, q: Vec2, p: &RepulsionParams) -> Option<(Vec2, f64)> {
    if o.distance_lower_bound(q) > p.rho0_km * M_PER_KM {
        return None;
    }
    let away = q - o.closest_boundary_point(q);
    Some((away, away.norm()))
}

/// Eq. 11–12: repulsion from the nearest other vehicle.
#[derive(Debug, Clone, Copy)]
pub struct VehicleRepulsion(pub RepulsionParams);

impl VehicleRepulsion {
    /// The offset from the nearest other vehicle and its length (one square root, not one per vehicle).
    fn nearest(q: Vec2, others: &[Vec2]) -> Option<(Vec2, f64)> {
        let mut best: Option<(Vec2, f64)> = None;
        for p in others {
            let away = q - p;
            let d2 = away.norm_squared();
            if best.is_none_or(|(_, b)| d2 < b) {
                best = Some((away, d2));
            }
        }
        best.map(|(away, d2)| (away, d2.sqrt()))
    }
}

impl PotentialTerm for VehicleRepulsion {
    fn value(&self, q: Vec2, s: &Situation<'_>) -> f64 {
        Self::nearest(q, s.others).map_or(0.0, |(_, d)| repulsion_profile(m_to_km(d), &self.0).0)
    }
    fn gradient(&self, q: Vec2, s: &Situation<'_>) -> Vec2 {
        match Self::nearest(q, s.others) {
            Some((away, d)) if d > 0.0 => away / d * repulsion_profile(m_to_km(d), &self.0).1,
            _ => Vec2::zeros(),
        }
    }
    fn kind(&self) -> TermKind {
        TermKind::VehicleRepulsion
    }
}

/// Eq. 8 applied to each of the four sides of S (summed as in eq. 13, so a
/// corner pushes along its diagonal).
#[derive(Debug, Clone, Copy)]
pub struct BoundaryRepulsion {
    /// The region S.
    pub region: Region,
    /// η and ρ0.
    pub params: RepulsionParams,
}

impl PotentialTerm for BoundaryRepulsion {
    fn value(&self, q: Vec2, _s: &Situation<'_>) -> f64 {
        self.region.side_distances(q).iter().map(|d| repulsion_profile(m_to_km(*d), &self.params).0).sum()
    }
    fn gradient(&self, q: Vec2, _s: &Situation<'_>) -> Vec2 {
        let mut g = Vec2::zeros();
        for (d, n) in self.region.side_distances(q).iter().zip(Region::INWARD_NORMALS) {
            let (_, du) = repulsion_profile(m_to_km(*d), &self.params);
            // ∇d = inward normal; outside S (d < 0) the clamp in the profile
            // gives the largest push back in.
            g += Vec2::new(n[0], n[1]) * du;
        }
        g
    }
    fn kind(&self) -> TermKind {
        TermKind::BoundaryRepulsion
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexPolygon, vec2};
    use crate::potential::gradient_check::check;
    use crate::potential::{Deadline, ExposureTerm, GoalAttraction, ShapedExposure, ShapedGoalAttraction};
    use crate::sensors::{PowerLawSensor, Sensor, SensorNetwork, SensorTrajectory};
    use std::sync::Arc;

    fn network() -> SensorNetwork {
        let mk = |x: f64, y: f64, alpha: f64| Sensor {
            model: Arc::new(PowerLawSensor { k: 10.0, alpha, noise_sigma: 0.0 }),
            trajectory: SensorTrajectory::Fixed(vec2(x, y)),
        };
        SensorNetwork::new(vec![mk(10_000.0, 12_000.0, 2.0), mk(17_000.0, 9_000.0, 1.5)])
    }

    #[test]
    fn every_potential_term_has_a_correct_gradient() {
        let net = network();
        let snap = net.snapshot(0.0);
        let obstacles = vec![
            ConvexPolygon::square(vec2(14_000.0, 14_000.0), 3000.0).unwrap(),
            ConvexPolygon::new(vec![vec2(8_000.0, 5_000.0), vec2(11_000.0, 6_000.0), vec2(9_000.0, 8_000.0)]).unwrap(),
        ];
        let others = [vec2(12_500.0, 10_500.0), vec2(30_000.0, 30_000.0)];
        let s = Situation {
            t: 0.0,
            sensors: &snap,
            known_obstacles: &obstacles,
            others: &others,
            goal: Some(vec2(40_000.0, 30_000.0)),
            current: Vec2::zeros(),
            reading: None,
        };
        let p = RepulsionParams { eta: 200.0, rho0_km: 5.0 };
        let region = Region { width: 50_000.0, height: 40_000.0 };
        let terms: Vec<Box<dyn PotentialTerm>> = vec![
            Box::new(ExposureTerm { weight: 2.0 }),
            Box::new(GoalAttraction { gain: 0.01 }),
            Box::new(ObstacleRepulsion(p)),
            Box::new(VehicleRepulsion(p)),
            Box::new(BoundaryRepulsion { region, params: p }),
            Box::new(ShapedExposure {
                weight: 2.0,
                fade_km: 8.0,
                lookahead_s: 600.0,
                lookahead_samples: 3,
                alarm_level: Some(0.01),
                alarm_weight: 50.0,
                encounter_s: 0.0,
                speed: 2.0,
            }),
            Box::new(ShapedGoalAttraction {
                gain: 0.5,
                floor_km: 3.0,
                deadline: Some(Deadline { speed: 2.0, t_final: 14_000.0, slack_km: 5.0 }),
            }),
        ];
        let points = [
            vec2(12_000.0, 11_000.0),
            vec2(13_000.0, 11_900.0),
            vec2(10_500.0, 7_500.0),
            vec2(3_000.0, 2_000.0),
            vec2(47_000.0, 37_500.0),
            vec2(16_500.0, 9_700.0),
            // Near the goal (40, 30) km: inside the fade and the floor; at 25 km with 3 km to spare.
            vec2(39_000.0, 29_000.0),
            vec2(36_000.0, 27_000.0),
            vec2(20_000.0, 15_000.0),
        ];
        for t in &terms {
            for q in points {
                check(t.as_ref(), q, &s);
            }
        }
    }

    #[test]
    fn repulsion_vanishes_beyond_rho0_and_grows_near() {
        let p = RepulsionParams { eta: 200.0, rho0_km: 5.0 };
        assert_eq!(repulsion_profile(5.01, &p), (0.0, 0.0));
        let (u1, d1) = repulsion_profile(1.0, &p);
        let (u2, d2) = repulsion_profile(0.5, &p);
        assert!(u2 > u1 && d2 < d1 && d1 < 0.0);
        assert!((u1 - 0.5 * 200.0 * 0.8f64.powi(2)).abs() < 1e-12);
    }

    /// The circulation's force at `q` round a 4 km square centred at (20, 12) km, goal at `goal`.
    fn circulation_at(q: Vec2, goal: Vec2) -> (Vec2, Vec2) {
        let net = SensorNetwork::new(vec![]);
        let snap = net.snapshot(0.0);
        let obstacles = vec![ConvexPolygon::square(vec2(20_000.0, 12_000.0), 4000.0).unwrap()];
        let s = Situation {
            t: 0.0,
            sensors: &snap,
            known_obstacles: &obstacles,
            others: &[],
            goal: Some(goal),
            current: Vec2::zeros(),
            reading: None,
        };
        let p = RepulsionParams { eta: 200.0, rho0_km: 5.0 };
        let push = -ObstacleRepulsion(p).gradient(q, &s);
        (ObstacleCirculation { params: p, gain: 0.5 }.force(q, &s), push)
    }

    #[test]
    fn the_circulation_turns_the_push_round_the_side_the_goal_is_on() {
        // In front of the west face (x = 18 km), 1 km off, the goal straight behind: the push is
        // east, the circulation across it at half its strength.
        let q = vec2(17_000.0, 12_000.0);
        let (f, push) = circulation_at(q, vec2(30_000.0, 12_000.0));
        assert!(f.dot(&push).abs() < 1e-9 * push.norm() && (f.norm() - 0.5 * push.norm()).abs() < 1e-9 * push.norm());
        // The goal a little north of the centre line: round the north side from the centre line,
        // and on past the goal's line (the tangent nearest the goal would turn there and hold the
        // vehicle where the goal is dead behind).
        for y in [12_000.0, 12_500.0, 13_500.0] {
            let (f, _) = circulation_at(vec2(17_000.0, y), vec2(30_000.0, 12_200.0));
            assert!(f.y > 0.0 && f.x.abs() < 1e-9 * f.norm(), "at y = {y}: {f:?}");
        }
        // From the south half of the face the centre is north of the goal as the vehicle sees
        // them: round the south side, the nearer way; and south of the centre line likewise.
        let (f, _) = circulation_at(vec2(17_000.0, 11_000.0), vec2(30_000.0, 12_200.0));
        assert!(f.y < 0.0, "{f:?}");
        let (f, _) = circulation_at(vec2(17_000.0, 12_000.0), vec2(30_000.0, 11_800.0));
        assert!(f.y < 0.0, "{f:?}");
    }

    #[test]
    fn the_circulation_is_off_where_the_obstacle_is_not_in_the_way() {
        // The goal behind the vehicle, beside the obstacle, or the obstacle beyond ρ0.
        for (q, goal) in [
            (vec2(17_000.0, 12_000.0), vec2(5_000.0, 12_000.0)),
            (vec2(17_000.0, 12_000.0), vec2(17_000.0, 30_000.0)),
            (vec2(12_000.0, 12_000.0), vec2(30_000.0, 12_000.0)),
        ] {
            assert_eq!(circulation_at(q, goal).0, Vec2::zeros(), "at {q:?} for {goal:?}");
        }
    }
}
