//! Following a planned path: a point (the *carrot*) that runs ahead of the
//! vehicle along it. Used by the guided strategy and by wavefront escapes.

use crate::geometry::Vec2;

/// A planned path and how far along it the vehicle is.
#[derive(Debug, Clone, PartialEq)]
pub struct PathGuide {
    points: Vec<Vec2>,
    /// Arc length at each point, m.
    along: Vec<f64>,
    /// Arc length of the vehicle's projection on the path, m (never decreases).
    progress: f64,
}

impl PathGuide {
    /// A guide along `points` (at least one point).
    pub fn new(points: Vec<Vec2>) -> Self {
        assert!(!points.is_empty(), "a path has at least one point");
        let mut along = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                s += (p - points[i - 1]).norm();
            }
            along.push(s);
        }
        Self { points, along, progress: 0.0 }
    }

    /// The path's points.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        *self.along.last().expect("non-empty")
    }

    /// Length left beyond the vehicle's progress, m.
    pub fn remaining(&self) -> f64 {
        self.length() - self.progress
    }

    /// Advances the progress to the projection of `q` on the path within
    /// `window` metres ahead (a local search: a path that doubles back near
    /// itself must not make the vehicle skip a loop), and returns the point
    /// `lookahead` metres further along.
    pub fn carrot(&mut self, q: Vec2, window: f64, lookahead: f64) -> Vec2 {
        let (mut best, mut best_d) = (self.progress, f64::INFINITY);
        let first = self.along.partition_point(|&s| s < self.progress).saturating_sub(1);
        for i in first..self.points.len().saturating_sub(1) {
            if self.along[i] > self.progress + window {
                break;
            }
            let (a, b) = (self.points[i], self.points[i + 1]);
            let ab = b - a;
            let len2 = ab.norm_squared();
            let u = if len2 > 0.0 { ((q - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let d = (a + u * ab - q).norm();
            let s = self.along[i] + u * len2.sqrt();
            if d < best_d && s >= self.progress {
                (best, best_d) = (s, d);
            }
        }
        self.progress = best;
        self.point_at(self.progress + lookahead)
    }

    /// The point at arc length `s` (clamped to the path).
    pub fn point_at(&self, s: f64) -> Vec2 {
        let s = s.clamp(0.0, self.length());
        let i = self.along.partition_point(|&x| x <= s).clamp(1, self.points.len().max(2) - 1);
        if self.points.len() == 1 {
            return self.points[0];
        }
        let (s0, s1) = (self.along[i - 1], self.along[i]);
        let u = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        self.points[i - 1] + u * (self.points[i] - self.points[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_carrot_runs_ahead_along_the_path_and_never_back() {
        let mut g = PathGuide::new(vec![Vec2::new(0.0, 0.0), Vec2::new(1000.0, 0.0), Vec2::new(1000.0, 1000.0)]);
        assert_eq!(g.length(), 2000.0);
        let c = g.carrot(Vec2::new(500.0, 10.0), 2000.0, 300.0);
        assert!((c - Vec2::new(800.0, 0.0)).norm() < 1e-9);
        let c = g.carrot(Vec2::new(990.0, 400.0), 2000.0, 300.0);
        assert!((c - Vec2::new(1000.0, 700.0)).norm() < 1e-6, "{c:?}");
        // Back near the start: progress stays.
        let c = g.carrot(Vec2::new(100.0, 0.0), 2000.0, 300.0);
        assert!((c - Vec2::new(1000.0, 700.0)).norm() < 1e-6);
        assert!((g.remaining() - 600.0).abs() < 1e-6);
        assert_eq!(g.point_at(5000.0), Vec2::new(1000.0, 1000.0));
    }
}
