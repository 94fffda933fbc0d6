//! Convex polygons: the paper's obstacles B_i (Section II: "fixed and convex").

use super::{Vec2, closest_on_segment, cross, segments_intersect};

/// Why a vertex list is not a valid convex polygon.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite.
    #[error("vertex {0} is not finite")]
    NotFinite(usize),
    /// Zero (or nearly zero) area, or repeated / collinear vertices.
    #[error("the polygon is degenerate (repeated or collinear vertices at vertex {0})")]
    Degenerate(usize),
    /// The vertex list turns both ways or winds more than once.
    #[error("the polygon is not convex (the boundary turns the other way at vertex {0})")]
    NotConvex(usize),
    /// Two edges that do not share a vertex cross (a bow-tie or a star):
    /// edge `i` runs from vertex `i` to vertex `i + 1` (the last one back to vertex 0).
    #[error(
        "the polygon is self-intersecting: edge {first} (vertex {first} to {first_end}) crosses edge {second} (vertex {second} to {second_end})"
    )]
    SelfIntersecting {
        /// The first crossing edge.
        first: usize,
        /// Its end vertex.
        first_end: usize,
        /// The second crossing edge.
        second: usize,
        /// Its end vertex.
        second_end: usize,
    },
}

/// The first pair of non-adjacent edges of the closed vertex list that cross, if any.
fn self_intersection(vertices: &[Vec2]) -> Option<PolygonError> {
    let n = vertices.len();
    let edge = |i: usize| (vertices[i], vertices[(i + 1) % n]);
    for i in 0..n {
        for j in (i + 2)..n {
            // Edges i and j share a vertex when j == i + 1 or (i == 0 and j == n - 1).
            if i == 0 && j == n - 1 {
                continue;
            }
            let (a, b) = edge(i);
            let (c, d) = edge(j);
            if segments_intersect(a, b, c, d) {
                return Some(PolygonError::SelfIntersecting {
                    first: i,
                    first_end: (i + 1) % n,
                    second: j,
                    second_end: (j + 1) % n,
                });
            }
        }
    }
    None
}

/// A convex polygon with vertices stored counter-clockwise, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Vec2>,
    /// Axis-aligned bounding box (min, max), for quick rejection.
    bbox: (Vec2, Vec2),
}

impl ConvexPolygon {
    /// Builds a convex polygon from vertices in either orientation.
    pub fn new(mut vertices: Vec<Vec2>) -> Result<Self, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices(n));
        }
        if let Some(i) = vertices.iter().position(|v| !v.x.is_finite() || !v.y.is_finite()) {
            return Err(PolygonError::NotFinite(i));
        }
        let scale = vertices.iter().map(|v| v.x.abs().max(v.y.abs())).fold(1.0, f64::max);
        let eps = 1e-12 * scale * scale;
        let area2: f64 = (0..n).map(|i| cross(vertices[i], vertices[(i + 1) % n])).sum();
        if area2.abs() <= eps {
            // A bow-tie has zero net area too: say it crosses itself, not that it is flat.
            return Err(self_intersection(&vertices).unwrap_or(PolygonError::Degenerate(0)));
        }
        if area2 < 0.0 {
            vertices.reverse();
        }
        // Every turn must be strictly to the left, and the turning must add up
        // to one full revolution (rules out star-shaped self-intersections).
        let mut total_turn = 0.0;
        for i in 0..n {
            let a = vertices[i];
            let b = vertices[(i + 1) % n];
            let c = vertices[(i + 2) % n];
            let e1 = b - a;
            let e2 = c - b;
            if e1.norm_squared() <= eps || e2.norm_squared() <= eps {
                return Err(PolygonError::Degenerate((i + 1) % n));
            }
            let turn = cross(e1, e2);
            if turn.abs() <= eps {
                return Err(PolygonError::Degenerate((i + 1) % n));
            }
            if turn < 0.0 {
                return Err(self_intersection(&vertices).unwrap_or(PolygonError::NotConvex((i + 1) % n)));
            }
            total_turn += turn.atan2(e1.dot(&e2));
        }
        if (total_turn - std::f64::consts::TAU).abs() > 1e-6 {
            return Err(self_intersection(&vertices).unwrap_or(PolygonError::NotConvex(0)));
        }
        let mut lo = vertices[0];
        let mut hi = vertices[0];
        for v in &vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        Ok(Self { vertices, bbox: (lo, hi) })
    }

    /// An axis-aligned square of side `size` centred at `centre`.
    pub fn square(centre: Vec2, size: f64) -> Result<Self, PolygonError> {
        let h = 0.5 * size;
        Self::new(vec![
            centre + Vec2::new(-h, -h),
            centre + Vec2::new(h, -h),
            centre + Vec2::new(h, h),
            centre + Vec2::new(-h, h),
        ])
    }

    /// Vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Whether `p` lies inside or on the polygon.
    pub fn contains(&self, p: Vec2) -> bool {
        let n = self.vertices.len();
        (0..n).all(|i| cross(self.vertices[(i + 1) % n] - self.vertices[i], p - self.vertices[i]) >= 0.0)
    }

    /// The point of the polygon's boundary closest to `p`.
    pub fn closest_boundary_point(&self, p: Vec2) -> Vec2 {
        let n = self.vertices.len();
        let mut best = self.vertices[0];
        let mut best_d2 = f64::INFINITY;
        for i in 0..n {
            let c = closest_on_segment(p, self.vertices[i], self.vertices[(i + 1) % n]);
            let d2 = (p - c).norm_squared();
            if d2 < best_d2 {
                best_d2 = d2;
                best = c;
            }
        }
        best
    }

    /// Distance from `p` to the polygon (0 inside), metres: the ρ of eq. 9.
    pub fn distance(&self, p: Vec2) -> f64 {
        // One pass over the edges for both the inside test and the nearest edge
        // (the same value as `contains` then `closest_boundary_point`, at half the work:
        // metrics and sensing call this every step).
        let mut inside = true;
        let mut best_d2 = f64::INFINITY;
        let mut a = self.vertices[self.vertices.len() - 1];
        for &b in &self.vertices {
            inside &= cross(b - a, p - a) >= 0.0;
            best_d2 = best_d2.min((p - closest_on_segment(p, a, b)).norm_squared());
            a = b;
        }
        if inside { 0.0 } else { best_d2.sqrt() }
    }

    /// A lower bound of [`Self::distance`] from the bounding box, cheap.
    #[inline]
    pub fn distance_lower_bound(&self, p: Vec2) -> f64 {
        self.distance_lower_bound_squared(p).sqrt()
    }

    /// The square of [`Self::distance_lower_bound`], cheaper still (no square
    /// root): for prefilters that compare it with a squared distance.
    #[inline]
    pub fn distance_lower_bound_squared(&self, p: Vec2) -> f64 {
        let dx = (self.bbox.0.x - p.x).max(p.x - self.bbox.1.x).max(0.0);
        let dy = (self.bbox.0.y - p.y).max(p.y - self.bbox.1.y).max(0.0);
        dx * dx + dy * dy
    }

    /// Whether the polygon may lie within `r` of `p`, from the bounding box
    /// alone: false only when it surely does not (the squared comparison is
    /// widened by a few ulps, so it never rejects what the exact distance
    /// would accept).
    #[inline]
    pub fn may_be_within(&self, p: Vec2, r: f64) -> bool {
        self.distance_lower_bound_squared(p) <= r * r * (1.0 + 1e-12)
    }

    /// Whether the segment `a`–`b` touches the polygon.
    pub fn intersects_segment(&self, a: Vec2, b: Vec2) -> bool {
        if self.contains(a) || self.contains(b) {
            return true;
        }
        let n = self.vertices.len();
        (0..n).any(|i| segments_intersect(a, b, self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// The centroid of the vertices.
    pub fn vertex_centroid(&self) -> Vec2 {
        self.vertices.iter().sum::<Vec2>() / self.vertices.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec2;

    #[test]
    fn square_distance_and_containment() {
        let sq = ConvexPolygon::square(vec2(0.0, 0.0), 2.0).unwrap();
        assert!(sq.contains(vec2(0.5, -0.5)));
        assert_eq!(sq.distance(vec2(0.0, 0.0)), 0.0);
        assert!((sq.distance(vec2(3.0, 0.0)) - 2.0).abs() < 1e-12);
        assert!((sq.distance(vec2(4.0, 5.0)) - (9.0f64 + 16.0).sqrt()).abs() < 1e-12);
        assert!(sq.distance_lower_bound(vec2(4.0, 5.0)) <= sq.distance(vec2(4.0, 5.0)));
    }

    #[test]
    fn clockwise_input_is_accepted() {
        let p = ConvexPolygon::new(vec![vec2(0.0, 0.0), vec2(0.0, 1.0), vec2(1.0, 0.0)]).unwrap();
        assert!(p.contains(vec2(0.2, 0.2)));
    }

    #[test]
    fn rejects_bad_polygons() {
        assert_eq!(ConvexPolygon::new(vec![vec2(0.0, 0.0), vec2(1.0, 0.0)]), Err(PolygonError::TooFewVertices(2)));
        assert!(matches!(
            ConvexPolygon::new(vec![vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(2.0, 0.0)]),
            Err(PolygonError::Degenerate(_))
        ));
        let dart = vec![vec2(0.0, 0.0), vec2(2.0, 1.0), vec2(4.0, 0.0), vec2(2.0, 4.0)];
        assert!(matches!(ConvexPolygon::new(dart), Err(PolygonError::NotConvex(_))));
        let star: Vec<Vec2> = (0..5)
            .map(|k| {
                let a = k as f64 * 4.0 * std::f64::consts::PI / 5.0;
                vec2(a.cos(), a.sin())
            })
            .collect();
        assert!(matches!(ConvexPolygon::new(star), Err(PolygonError::SelfIntersecting { .. })));
        let bow_tie = vec![vec2(0.0, 0.0), vec2(1.0, 1.0), vec2(1.0, 0.0), vec2(0.0, 1.0)];
        assert_eq!(
            ConvexPolygon::new(bow_tie),
            Err(PolygonError::SelfIntersecting { first: 0, first_end: 1, second: 2, second_end: 3 })
        );
        assert!(matches!(
            ConvexPolygon::new(vec![vec2(0.0, f64::NAN), vec2(1.0, 0.0), vec2(0.0, 1.0)]),
            Err(PolygonError::NotFinite(0))
        ));
    }

    #[test]
    fn segment_crossing_a_corner_is_seen() {
        let sq = ConvexPolygon::square(vec2(0.0, 0.0), 2.0).unwrap();
        assert!(sq.intersects_segment(vec2(-2.0, -0.5), vec2(0.5, 2.0)));
        assert!(!sq.intersects_segment(vec2(-3.0, 0.5), vec2(-0.5, 3.0)));
    }
}
