//! Sensor trajectories s_i(t): fixed, straight at constant velocity, or
//! piecewise-linear through timed waypoints.

use crate::geometry::Vec2;

/// A sensor's known path over time, metres and seconds.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorTrajectory {
    /// Stays at one point.
    Fixed(Vec2),
    /// Straight line at constant velocity: `origin + velocity · (t − t_ref)`.
    Linear {
        /// Position at `t_ref`, metres.
        origin: Vec2,
        /// Velocity, m/s.
        velocity: Vec2,
        /// Reference time, seconds.
        t_ref: f64,
    },
    /// Piecewise-linear through `(t, position)` points sorted by time; holds
    /// the first / last point before / after the listed times.
    Waypoints(Vec<(f64, Vec2)>),
}

impl SensorTrajectory {
    /// Position at time `t`.
    pub fn position(&self, t: f64) -> Vec2 {
        match self {
            SensorTrajectory::Fixed(p) => *p,
            SensorTrajectory::Linear { origin, velocity, t_ref } => origin + velocity * (t - t_ref),
            SensorTrajectory::Waypoints(points) => {
                let i = points.partition_point(|(tw, _)| *tw <= t);
                if i == 0 {
                    return points[0].1;
                }
                if i == points.len() {
                    return points[points.len() - 1].1;
                }
                let (t0, p0) = points[i - 1];
                let (t1, p1) = points[i];
                let f = (t - t0) / (t1 - t0);
                p0 + (p1 - p0) * f
            }
        }
    }

    /// Velocity at time `t`, m/s (on a waypoint path, that of the piece
    /// `t` lies on; zero before the first and after the last point).
    pub fn velocity(&self, t: f64) -> Vec2 {
        match self {
            SensorTrajectory::Fixed(_) => Vec2::zeros(),
            SensorTrajectory::Linear { velocity, .. } => *velocity,
            SensorTrajectory::Waypoints(points) => {
                let i = points.partition_point(|(tw, _)| *tw <= t);
                if i == 0 || i == points.len() {
                    return Vec2::zeros();
                }
                let (t0, p0) = points[i - 1];
                let (t1, p1) = points[i];
                (p1 - p0) / (t1 - t0)
            }
        }
    }

    /// The greatest speed along the trajectory, m/s (infinite where a waypoint
    /// path jumps: two points at the same time in different places).
    pub fn max_speed(&self) -> f64 {
        match self {
            SensorTrajectory::Fixed(_) => 0.0,
            SensorTrajectory::Linear { velocity, .. } => velocity.norm(),
            SensorTrajectory::Waypoints(points) => points
                .windows(2)
                .map(|w| {
                    let (d, dt) = ((w[1].1 - w[0].1).norm(), w[1].0 - w[0].0);
                    if d == 0.0 {
                        0.0
                    } else if dt > 0.0 {
                        d / dt
                    } else {
                        f64::INFINITY
                    }
                })
                .fold(0.0, f64::max),
        }
    }

    /// The largest squared distance from `q` to the sensor over `[ta, tb]`, m².
    /// The distance to a point moving on a straight line is convex in time,
    /// so on every straight piece it is largest at one of the piece's ends:
    /// the window's ends and the waypoints inside it.
    pub fn farthest_squared(&self, q: Vec2, ta: f64, tb: f64) -> f64 {
        let d2 = |t: f64| (q - self.position(t)).norm_squared();
        match self {
            SensorTrajectory::Fixed(p) => (q - p).norm_squared(),
            SensorTrajectory::Linear { .. } => d2(ta).max(d2(tb)),
            SensorTrajectory::Waypoints(points) => points
                .iter()
                .filter(|(t, _)| *t > ta && *t < tb)
                .map(|(_, p)| (q - p).norm_squared())
                .fold(d2(ta).max(d2(tb)), f64::max),
        }
    }

    /// Waypoints that reproduce the trajectory exactly by linear
    /// interpolation over `[t0, tf]` (what sensors.csv records).
    pub fn waypoints_over(&self, t0: f64, tf: f64) -> Vec<(f64, Vec2)> {
        match self {
            SensorTrajectory::Fixed(p) => vec![(t0, *p), (tf, *p)],
            SensorTrajectory::Linear { .. } => vec![(t0, self.position(t0)), (tf, self.position(tf))],
            SensorTrajectory::Waypoints(points) => {
                let mut out = vec![(t0, self.position(t0))];
                out.extend(points.iter().copied().filter(|(t, _)| *t > t0 && *t < tf));
                out.push((tf, self.position(tf)));
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_farthest_distance_over_a_window_bounds_every_time_in_it() {
        let q = Vec2::new(3.0, 4.0);
        let paths = [
            SensorTrajectory::Fixed(Vec2::new(-1.0, 2.0)),
            SensorTrajectory::Linear { origin: Vec2::new(0.0, 0.0), velocity: Vec2::new(0.5, 0.1), t_ref: 2.0 },
            SensorTrajectory::Waypoints(vec![
                (1.0, Vec2::new(0.0, 0.0)),
                (4.0, Vec2::new(9.0, 4.0)),
                (6.0, Vec2::new(-5.0, 4.0)),
            ]),
        ];
        for tr in &paths {
            for (ta, tb) in [(0.0, 10.0), (2.0, 5.0), (4.5, 4.5), (7.0, 9.0)] {
                let far = tr.farthest_squared(q, ta, tb);
                // Every 1/1000 of the window, and the waypoints' own times in it.
                let times = (0..=1000).map(|i| ta + (tb - ta) * i as f64 / 1000.0).chain([4.0, 6.0]);
                let sampled = times
                    .filter(|t| (ta..=tb).contains(t))
                    .map(|t| (q - tr.position(t)).norm_squared())
                    .fold(0.0, f64::max);
                assert!(far >= sampled * (1.0 - 1e-12), "{tr:?} [{ta}, {tb}]: {far} < {sampled}");
                assert!(far <= sampled * (1.0 + 1e-6) + 1e-12, "{tr:?} [{ta}, {tb}]: {far} is not attained");
            }
        }
    }

    #[test]
    fn waypoints_interpolate_and_hold() {
        let tr = SensorTrajectory::Waypoints(vec![(10.0, Vec2::new(0.0, 0.0)), (20.0, Vec2::new(10.0, 0.0))]);
        assert_eq!(tr.position(0.0), Vec2::new(0.0, 0.0));
        assert_eq!(tr.position(15.0), Vec2::new(5.0, 0.0));
        assert_eq!(tr.position(99.0), Vec2::new(10.0, 0.0));
        let w = tr.waypoints_over(0.0, 30.0);
        assert_eq!(w.len(), 4);
        for t in [0.0, 5.0, 12.0, 20.0, 25.0, 30.0] {
            let re = SensorTrajectory::Waypoints(w.clone());
            assert!((re.position(t) - tr.position(t)).norm() < 1e-12);
        }
    }

    #[test]
    fn velocity_is_the_slope_of_the_position() {
        let paths = [
            SensorTrajectory::Fixed(Vec2::new(-1.0, 2.0)),
            SensorTrajectory::Linear { origin: Vec2::new(0.0, 0.0), velocity: Vec2::new(0.5, 0.1), t_ref: 2.0 },
            SensorTrajectory::Waypoints(vec![(1.0, Vec2::new(0.0, 0.0)), (4.0, Vec2::new(9.0, 3.0))]),
        ];
        for tr in &paths {
            for t in [-1.0, 0.5, 2.0, 3.3, 5.0] {
                let h = 1e-4;
                let slope = (tr.position(t + h) - tr.position(t - h)) / (2.0 * h);
                assert!((tr.velocity(t) - slope).norm() < 1e-9, "{tr:?} at {t}");
            }
        }
    }

    #[test]
    fn linear_moves_at_constant_velocity() {
        let tr = SensorTrajectory::Linear { origin: Vec2::new(1.0, 2.0), velocity: Vec2::new(0.5, 0.0), t_ref: 0.0 };
        assert_eq!(tr.position(10.0), Vec2::new(6.0, 2.0));
    }
}
