//! Regular grids over a rectangle: costs in, arrival values out.

use crate::geometry::Vec2;

/// A cost per unit length on the nodes of a regular grid: node (i, j) sits at
/// `origin + (i·h, j·h)`, i < nx along x, j < ny along y. `f64::INFINITY`
/// marks an impassable node (an obstacle).
#[derive(Debug, Clone, PartialEq)]
pub struct CostGrid {
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// Node spacing (same along x and y).
    pub h: f64,
    /// Position of node (0, 0).
    pub origin: Vec2,
    /// Cost at node (i, j), stored at `j·nx + i`; positive, or infinite where impassable.
    pub cost: Vec<f64>,
}

impl CostGrid {
    /// A grid of `nx × ny` nodes with the cost `f` sampled at every node.
    pub fn from_fn(nx: usize, ny: usize, h: f64, origin: Vec2, f: impl Fn(Vec2) -> f64) -> Self {
        let mut cost = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                cost.push(f(origin + Vec2::new(i as f64 * h, j as f64 * h)));
            }
        }
        Self { nx, ny, h, origin, cost }
    }

    /// Index of node (i, j).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// Position of node (i, j).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new(i as f64 * self.h, j as f64 * self.h)
    }
}

/// Values T on the nodes of a grid (the minimal accumulated cost from the
/// sources); `f64::INFINITY` where unreachable.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrival {
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// Node spacing.
    pub h: f64,
    /// Position of node (0, 0).
    pub origin: Vec2,
    /// T at node (i, j), stored at `j·nx + i`.
    pub t: Vec<f64>,
}
