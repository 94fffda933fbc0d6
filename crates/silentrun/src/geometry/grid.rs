//! Regular grids in the plane: the node geometry ([`Lattice`]) and values on
//! the nodes ([`Grid`]). The one grid type of the crate: the eikonal and
//! space–time solvers, breach analysis, the resampled current field and the
//! figures' field sampling all use it.
//!
//! Units: metres, in the frame of S (x east, y north, S's south-west corner
//! at (0, 0)). Node (i, j) sits at `origin + (i·dx, j·dy)`, `i < nx` along x,
//! `j < ny` along y. Values are stored row-major: row j (south to north), then
//! column i, so node (i, j) is element `j·nx + i` of [`Grid::as_slice`] (and
//! element `[[j, i]]` of [`Grid::values`]); hot loops index the slice directly.

use super::{Region, Vec2};
use ndarray::Array2;

/// Relative tolerance of [`Lattice::covering`] on `width / h`: a quotient
/// within this of an integer counts as that integer (90 000 / 500 is 180, not
/// 180 + round-off).
const COVER_TOL: f64 = 1e-9;

/// Tolerance, in node spacings, of the point-location helpers
/// ([`Lattice::contains`], [`Lattice::cell_weights`], [`Lattice::nearest_node`])
/// at the outer nodes.
const LOCATE_TOL: f64 = 1e-9;

/// The geometry of a regular grid: `nx × ny` nodes, node (i, j) at
/// `origin + (i·dx, j·dy)` (metres). The spacings may differ (figure grids
/// are not square); the solvers that need square cells use [`Lattice::h`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    nx: usize,
    ny: usize,
    origin: Vec2,
    dx: f64,
    dy: f64,
}

impl Lattice {
    /// `nx × ny` nodes at spacing `h` along both axes, node (0, 0) at `origin`.
    pub fn new(nx: usize, ny: usize, origin: Vec2, h: f64) -> Self {
        Self { nx, ny, origin, dx: h, dy: h }
    }

    /// `nx × ny` nodes at spacing `dx` along x and `dy` along y, node (0, 0)
    /// at `origin`.
    pub fn with_spacing(nx: usize, ny: usize, origin: Vec2, dx: f64, dy: f64) -> Self {
        Self { nx, ny, origin, dx, dy }
    }

    /// The grid covering S at spacing `h`: nodes at `(i·h, j·h)` from S's
    /// south-west corner (0, 0), `nx = ⌈width/h⌉ + 1`, `ny = ⌈height/h⌉ + 1`
    /// (a quotient within round-off of an integer counts as that integer:
    /// 90 000 m at 500 m gives 181 nodes, 82 510 m gives 167). The last column
    /// and row therefore lie on or beyond the far sides of S, less than `h`
    /// beyond, so every point of S lies in a cell. Solvers that must stay in S
    /// block the nodes outside it themselves.
    ///
    /// An `h` that is not finite and positive, or a region whose sides are
    /// not finite and non-negative, gives an empty lattice (0 × 0 nodes),
    /// which the solvers reject.
    pub fn covering(region: Region, h: f64) -> Self {
        let nodes = |side: f64| -> usize {
            if !(h.is_finite() && h > 0.0 && side.is_finite() && side >= 0.0) {
                return 0;
            }
            let r = side / h;
            let n = r.round();
            let cells = if (r - n).abs() <= COVER_TOL * n.max(1.0) { n } else { r.ceil() };
            (cells as usize).saturating_add(1)
        };
        let (nx, ny) = (nodes(region.width), nodes(region.height));
        if nx == 0 || ny == 0 { Self::new(0, 0, Vec2::zeros(), h) } else { Self::new(nx, ny, Vec2::zeros(), h) }
    }

    /// The centres of the `nx × ny` equal cells that tile S: spacing
    /// `dx = width/nx`, `dy = height/ny`, node (i, j) at
    /// `((i + ½)·dx, (j + ½)·dy)` (the figures sample fields there).
    pub fn cell_centres(region: Region, nx: usize, ny: usize) -> Self {
        let (dx, dy) = (region.width / nx as f64, region.height / ny as f64);
        Self::with_spacing(nx, ny, Vec2::new(0.5 * dx, 0.5 * dy), dx, dy)
    }

    /// Nodes along x.
    #[inline]
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Nodes along y.
    #[inline]
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Position of node (0, 0), metres.
    #[inline]
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// Node spacing along x, metres.
    #[inline]
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Node spacing along y, metres.
    #[inline]
    pub fn dy(&self) -> f64 {
        self.dy
    }

    /// Whether the spacing is the same along x and y.
    #[inline]
    pub fn is_square(&self) -> bool {
        self.dx == self.dy
    }

    /// The spacing of a square lattice, metres, for the solvers that need
    /// square cells.
    ///
    /// # Panics
    /// If `dx ≠ dy`.
    #[inline]
    pub fn h(&self) -> f64 {
        assert!(self.is_square(), "Lattice::h on a lattice with dx = {} ≠ dy = {}", self.dx, self.dy);
        self.dx
    }

    /// Number of nodes, `nx·ny`.
    #[inline]
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the lattice has no node.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index of node (i, j) in the row-major layout: `j·nx + i`.
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// The node (i, j) of index `k` (the inverse of [`Self::index`]).
    #[inline]
    pub fn coords(&self, k: usize) -> (usize, usize) {
        (k % self.nx, k / self.nx)
    }

    /// Position of node (i, j), metres.
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new(i as f64 * self.dx, j as f64 * self.dy)
    }

    /// Position of the node of index `k`, metres.
    #[inline]
    pub fn node_at(&self, k: usize) -> Vec2 {
        let (i, j) = self.coords(k);
        self.node(i, j)
    }

    /// Whether `p` lies in the rectangle spanned by the nodes (edges
    /// included, with a tolerance of 10⁻⁹ spacings).
    pub fn contains(&self, p: Vec2) -> bool {
        if self.nx == 0 || self.ny == 0 {
            return false;
        }
        let (ex, ey) = (LOCATE_TOL * self.dx, LOCATE_TOL * self.dy);
        let d = p - self.origin;
        let wx = (self.nx - 1) as f64 * self.dx;
        let wy = (self.ny - 1) as f64 * self.dy;
        d.x >= -ex && d.y >= -ey && d.x <= wx + ex && d.y <= wy + ey
    }

    /// The cell containing `p`: its south-west node (i, j) and the fractions
    /// `(fx, fy)` across it, in `[0, 1]`; `None` outside the rectangle of the
    /// nodes (with a tolerance of 10⁻⁹ spacings; a point within it is moved
    /// onto the edge). On a lattice one node wide the cell has zero width
    /// along that axis (node 0, fraction 0).
    #[inline]
    pub fn cell(&self, p: Vec2) -> Option<(usize, usize, f64, f64)> {
        let (i0, fx) = axis_cell((p.x - self.origin.x) / self.dx, self.nx)?;
        let (j0, fy) = axis_cell((p.y - self.origin.y) / self.dy, self.ny)?;
        Some((i0, j0, fx, fy))
    }

    /// The four corners of the cell containing `p` (see [`Self::cell`]) as
    /// node indices with their bilinear weights, south-west, south-east,
    /// north-west, north-east. Corners beyond a one-node-wide lattice get
    /// weight 0 and the index of a valid node.
    #[inline]
    pub fn cell_weights(&self, p: Vec2) -> Option<[(usize, f64); 4]> {
        let (i0, j0, fx, fy) = self.cell(p)?;
        let nx = self.nx;
        let i1 = (i0 + 1).min(nx - 1);
        let j1 = (j0 + 1).min(self.ny - 1);
        Some([
            (j0 * nx + i0, (1.0 - fx) * (1.0 - fy)),
            (j0 * nx + i1, fx * (1.0 - fy)),
            (j1 * nx + i0, (1.0 - fx) * fy),
            (j1 * nx + i1, fx * fy),
        ])
    }

    /// The node (i, j) nearest to `p`, if `p` lies in the rectangle of the
    /// nodes (see [`Self::cell`]; halfway between two nodes, the lower one).
    pub fn nearest_node(&self, p: Vec2) -> Option<(usize, usize)> {
        let (i0, j0, fx, fy) = self.cell(p)?;
        let i = if fx > 0.5 { i0 + 1 } else { i0 };
        let j = if fy > 0.5 { j0 + 1 } else { j0 };
        Some((i.min(self.nx - 1), j.min(self.ny - 1)))
    }
}

/// Cell index and fraction along one axis of `n` nodes, for a coordinate in
/// node units; `None` outside `[0, n − 1]` (with a round-off tolerance).
#[inline]
fn axis_cell(x: f64, n: usize) -> Option<(usize, f64)> {
    if n == 0 || !x.is_finite() {
        return None;
    }
    let max = (n - 1) as f64;
    if x < -LOCATE_TOL || x > max + LOCATE_TOL {
        return None;
    }
    let x = x.clamp(0.0, max);
    if n == 1 {
        return Some((0, 0.0));
    }
    let i0 = (x.floor() as usize).min(n - 2);
    Some((i0, x - i0 as f64))
}

/// Values of type `T` on the nodes of a [`Lattice`] (metres), stored in an
/// `ndarray::Array2` of shape `(ny, nx)` in row-major order (see the module
/// documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid<T = f64> {
    lattice: Lattice,
    values: Array2<T>,
}

impl<T> Grid<T> {
    /// The grid of `values` on `lattice`, in row-major order (node (i, j) at
    /// `j·nx + i`).
    ///
    /// # Panics
    /// If `values` does not hold one value per node.
    pub fn from_vec(lattice: Lattice, values: Vec<T>) -> Self {
        let (nx, ny) = (lattice.nx, lattice.ny);
        assert_eq!(values.len(), lattice.len(), "Grid: {} values for {nx}×{ny} nodes", values.len());
        let values = Array2::from_shape_vec((ny, nx), values).expect("the shape matches the length");
        Self { lattice, values }
    }

    /// `f` sampled at every node (row by row, south to north).
    pub fn from_fn(lattice: Lattice, mut f: impl FnMut(Vec2) -> T) -> Self {
        let mut values = Vec::with_capacity(lattice.len());
        for j in 0..lattice.ny {
            for i in 0..lattice.nx {
                values.push(f(lattice.node(i, j)));
            }
        }
        Self::from_vec(lattice, values)
    }

    /// `f` sampled at every node, rows in parallel (rayon); the same values
    /// as [`Self::from_fn`] for a pure `f`.
    pub fn from_fn_par(lattice: Lattice, f: impl Fn(Vec2) -> T + Sync) -> Self
    where
        T: Send,
    {
        use rayon::prelude::*;
        let values: Vec<T> = (0..lattice.ny)
            .into_par_iter()
            .flat_map_iter(|j| {
                let f = &f;
                (0..lattice.nx).map(move |i| f(lattice.node(i, j)))
            })
            .collect();
        Self::from_vec(lattice, values)
    }

    /// The node geometry.
    #[inline]
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// Nodes along x.
    #[inline]
    pub fn nx(&self) -> usize {
        self.lattice.nx
    }

    /// Nodes along y.
    #[inline]
    pub fn ny(&self) -> usize {
        self.lattice.ny
    }

    /// The values as an array of shape `(ny, nx)`: element `[[j, i]]` is node (i, j).
    #[inline]
    pub fn values(&self) -> &Array2<T> {
        &self.values
    }

    /// The values in row-major order: node (i, j) at `j·nx + i`.
    #[inline]
    pub fn as_slice(&self) -> &[T] {
        self.values.as_slice().expect("a grid's values are in row-major order")
    }

    /// The values in row-major order, mutable.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        self.values.as_slice_mut().expect("a grid's values are in row-major order")
    }

    /// The value at node (i, j).
    ///
    /// # Panics
    /// If (i, j) is not a node.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> &T {
        &self.values[[j, i]]
    }

    /// The value at node (i, j), mutable.
    ///
    /// # Panics
    /// If (i, j) is not a node.
    #[inline]
    pub fn get_mut(&mut self, i: usize, j: usize) -> &mut T {
        &mut self.values[[j, i]]
    }

    /// The values in row-major order, by value.
    pub fn into_vec(self) -> Vec<T> {
        let (v, offset) = self.values.into_raw_vec_and_offset();
        debug_assert!(offset.is_none_or(|o| o == 0));
        v
    }
}

impl<T: Copy> Grid<T> {
    /// The value at node (i, j).
    ///
    /// # Panics
    /// If (i, j) is not a node.
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> T {
        self.values[[j, i]]
    }
}

impl<T: Clone> Grid<T> {
    /// Every node holding `value`.
    pub fn filled(lattice: Lattice, value: T) -> Self {
        Self::from_vec(lattice, vec![value; lattice.len()])
    }
}

impl Grid<f64> {
    /// Bilinear interpolation of the node values at `p`. Corners with zero
    /// weight are ignored (at a node or on a cell edge only the nodes it
    /// touches count); `INFINITY` if `p` lies outside the rectangle of the
    /// nodes or any corner with non-zero weight is not finite.
    pub fn value_at(&self, p: Vec2) -> f64 {
        let Some(corners) = self.lattice.cell_weights(p) else { return f64::INFINITY };
        let v = self.as_slice();
        let mut acc = 0.0;
        for (k, wgt) in corners {
            if wgt > 0.0 {
                let x = v[k];
                if !x.is_finite() {
                    return f64::INFINITY;
                }
                acc += wgt * x;
            }
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covering_reaches_the_far_sides() {
        let s = Region { width: 90_000.0, height: 82_510.0 };
        let l = Lattice::covering(s, 500.0);
        assert_eq!((l.nx(), l.ny()), (181, 167));
        assert_eq!(l.node(180, 166), Vec2::new(90_000.0, 83_000.0));
        assert_eq!(l.origin(), Vec2::zeros());
        assert_eq!(l.h(), 500.0);
        let l = Lattice::covering(s, 1000.0);
        assert_eq!((l.nx(), l.ny()), (91, 84));
        // Round-off in the quotient neither adds nor drops a node: 2.1 / 0.3 = 7.000000000000001,
        // 0.7 / 0.1 = 6.999999999999999.
        let l = Lattice::covering(Region { width: 2.1, height: 0.7 }, 0.3);
        assert_eq!(l.nx(), 8);
        let l = Lattice::covering(Region { width: 2.1, height: 0.7 }, 0.1);
        assert_eq!((l.nx(), l.ny()), (22, 8));
        for h in [7.0, 250.0, 333.0, 1234.5] {
            let l = Lattice::covering(s, h);
            let far = l.node(l.nx() - 1, l.ny() - 1);
            assert!(far.x >= s.width - 1e-6 && far.x < s.width + h, "{h}: {far:?}");
            assert!(far.y >= s.height - 1e-6 && far.y < s.height + h, "{h}: {far:?}");
        }
        assert!(Lattice::covering(s, 0.0).is_empty());
        assert!(Lattice::covering(s, f64::NAN).is_empty());
        assert_eq!(Lattice::covering(Region { width: 0.0, height: 0.0 }, 1.0).len(), 1);
    }

    #[test]
    fn cell_centres_tile_the_region() {
        let l = Lattice::cell_centres(Region { width: 9000.0, height: 4000.0 }, 9, 2);
        assert_eq!((l.dx(), l.dy()), (1000.0, 2000.0));
        assert_eq!(l.node(0, 0), Vec2::new(500.0, 1000.0));
        assert_eq!(l.node(8, 1), Vec2::new(8500.0, 3000.0));
        assert!(!l.is_square());
    }

    #[test]
    fn indices_nodes_and_cells() {
        let l = Lattice::new(3, 2, Vec2::new(1.0, 2.0), 1.0);
        assert_eq!(l.len(), 6);
        assert_eq!(l.index(2, 1), 5);
        assert_eq!(l.coords(5), (2, 1));
        assert_eq!(l.node_at(4), Vec2::new(2.0, 3.0));
        assert!(l.contains(Vec2::new(3.0, 3.0)) && !l.contains(Vec2::new(3.1, 3.0)));
        assert_eq!(l.cell(Vec2::new(2.5, 2.25)), Some((1, 0, 0.5, 0.25)));
        assert_eq!(l.cell(Vec2::new(3.0, 3.0)), Some((1, 0, 1.0, 1.0)));
        assert_eq!(l.cell(Vec2::new(0.9, 2.0)), None);
        assert_eq!(l.nearest_node(Vec2::new(2.6, 2.4)), Some((2, 0)));
        assert_eq!(l.nearest_node(Vec2::new(1.5, 2.5)), Some((0, 0)));
        let w = l.cell_weights(Vec2::new(1.5, 2.5)).unwrap();
        assert_eq!(w, [(0, 0.25), (1, 0.25), (3, 0.25), (4, 0.25)]);
    }

    #[test]
    fn grid_layout_is_row_major() {
        let l = Lattice::with_spacing(3, 2, Vec2::zeros(), 1.0, 10.0);
        let g = Grid::from_fn(l, |p| p.x + p.y);
        assert_eq!(g.as_slice(), &[0.0, 1.0, 2.0, 10.0, 11.0, 12.0]);
        assert_eq!(g.at(2, 1), 12.0);
        assert_eq!(g.values()[[1, 2]], 12.0);
        assert_eq!(Grid::from_fn_par(l, |p| p.x + p.y), g);
        let mut g = g;
        *g.get_mut(0, 1) = -1.0;
        g.as_mut_slice()[1] = 5.0;
        assert_eq!(g.clone().into_vec(), vec![0.0, 5.0, 2.0, -1.0, 11.0, 12.0]);
        assert_eq!(Grid::filled(l, 7u8).as_slice(), &[7; 6]);
    }

    #[test]
    fn value_at_interpolates_and_rejects_outside() {
        let l = Lattice::new(3, 2, Vec2::new(1.0, 2.0), 1.0);
        let a = Grid::from_vec(l, vec![0.0, 1.0, 2.0, 3.0, 4.0, f64::INFINITY]);
        assert_eq!(a.value_at(Vec2::new(1.5, 2.5)), 2.0);
        assert_eq!(a.value_at(Vec2::new(2.0, 2.0)), 1.0);
        assert_eq!(a.value_at(Vec2::new(1.0, 3.0)), 3.0);
        assert_eq!(a.value_at(Vec2::new(2.5, 2.0)), 1.5); // on an edge: the INF corner has weight 0
        assert!(a.value_at(Vec2::new(2.5, 2.5)).is_infinite());
        assert!(a.value_at(Vec2::new(0.9, 2.5)).is_infinite());
        assert!(a.value_at(Vec2::new(1.5, 3.1)).is_infinite());
    }

    #[test]
    #[should_panic(expected = "6 values for 2×2 nodes")]
    fn a_wrong_length_is_refused() {
        let _ = Grid::from_vec(Lattice::new(2, 2, Vec2::zeros(), 1.0), vec![0.0; 6]);
    }
}
