//! The rectangular region of interest S = [0, width] × [0, height].

use super::Vec2;

/// The region of interest S = [0, width] × [0, height], metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Extent along x (east), metres.
    pub width: f64,
    /// Extent along y (north), metres.
    pub height: f64,
}

impl Region {
    /// Whether `p` lies in the closed region.
    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= 0.0 && p.y >= 0.0 && p.x <= self.width && p.y <= self.height
    }

    /// Distances from `p` to the four sides (west, east, south, north), metres;
    /// negative on the outer side of a side.
    #[inline]
    pub fn side_distances(&self, p: Vec2) -> [f64; 4] {
        [p.x, self.width - p.x, p.y, self.height - p.y]
    }

    /// Inward unit normals of the sides, in the order of [`Self::side_distances`].
    pub const INWARD_NORMALS: [[f64; 2]; 4] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];

    /// Distance from `p` to the boundary ∂S (negative outside S), metres.
    pub fn boundary_distance(&self, p: Vec2) -> f64 {
        let d = self.side_distances(p);
        d[0].min(d[1]).min(d[2]).min(d[3])
    }

    /// The centre of the region.
    pub fn centre(&self) -> Vec2 {
        Vec2::new(0.5 * self.width, 0.5 * self.height)
    }
}
