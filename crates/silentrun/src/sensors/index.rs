//! A cell list over the fused sensors at one time, for networks too large to
//! sum whole: near sensors are summed exactly, far cells are dropped, and the
//! error that dropping makes is bounded a priori (before any query).
//!
//! Sensors move, so the index belongs to one time: the simulator rebuilds it
//! once per planner step for the whole fleet ([`super::SensorSnapshot`]), in
//! O(n) (bounding box, cell of each sensor, counting sort). Per fused group
//! (one exponent α) the sensors are stored cell by cell in row-major order, so
//! the cells of one row of a query's block are one contiguous slice, summed by
//! the kernel's own loops ([`super::kernel`]).
//!
//! ## The bound
//!
//! The grid has nx × ny square cells of side h. A query q lies in cell
//! (qi, qj) (outside the grid too: the index is then negative or past the
//! end). Cells at Chebyshev offset k = max(|ci − qi|, |cj − qj|) ≤ r are summed
//! exactly; a cell at offset k ≥ 2 is at least (k − 1)·h from any point of
//! q's cell (there are k − 1 whole cells between them along the larger axis).
//! At most c_k = 2·min(2k + 1, nx) + 2·min(2k − 1, ny) grid cells lie at offset
//! k (two rows and two columns of the square ring, clipped to the grid), and a
//! cell holds at most K̂_α (the largest Σ K of group α in one cell). So the
//! dropped energy and the dropped gradient's length are at most
//!
//! ```text
//! ε_E = Σ_α K̂_α Σ_{k=r+1}^{k_max} c_k / ((k − 1)h)^α
//! ε_∇ = Σ_α α·K̂_α Σ_{k=r+1}^{k_max} c_k / ((k − 1)h)^(α+1)      (|∇ K/d^α| = αK/d^(α+1))
//! ```
//!
//! with k_max the largest offset a grid cell can have from q's cell. The sums
//! are finite, so the bound holds for every α > 0 (α ≤ 2 tails do not converge
//! over an unbounded plane; over the grid they do). The index fixes
//! k_max = [`REACH_FACTOR`]·max(nx, ny) — every query inside the grid and up
//! to that far outside it — and sums a query beyond that exactly. r is the
//! smallest with ε_E ≤ tol and ε_∇ ≤ tol per km: the stated bound is then
//! (ε_E, ε_∇), both within the tolerance.
//!
//! A monopole per far cell would be sharper, but its Taylor remainder needs
//! the cell's radius against its distance for every cell; dropping with the
//! K̂ bound needs no per-cell work at query time, and the cutoff it gives is
//! within a small factor of the true tail of a uniform network (≈ πρK/R² for
//! α = 4 against 4·(K̂/K̄)·ρK/R²).

use super::kernel::{InverseFourth, InverseSquare, Law, Power};
use super::kernel::{LawGroup, SensorKernel, energy_gradient_sum, energy_sum, with_shape};
use crate::geometry::Vec2;
use crate::units::M_PER_KM;

/// Sensors per cell on average the grid aims at: a query's block then holds a
/// few hundred sensors at the tolerances of interest, while the per-row
/// overhead (one slice per row of the block) stays small beside them, and the
/// largest cell's sum stays within a small factor of the mean (the bound's loss).
const SENSORS_PER_CELL: f64 = 8.0;

/// Queries up to this many grid widths from the grid's cells are covered by
/// the stated bound; farther ones are summed exactly.
pub(super) const REACH_FACTOR: usize = 2;

/// The index's guarantee: bounds on what it leaves out of E_tot and ∇E_tot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorBound {
    /// |E_tot error| ≤ this, energy units.
    pub energy: f64,
    /// |∇E_tot error| ≤ this, energy units per km.
    pub gradient_per_km: f64,
}

/// One fused group's sensors, cell by cell.
#[derive(Debug, Clone)]
struct IndexGroup {
    law: Law,
    /// Offsets into `x`, `y`, `k` of each cell's sensors (row-major, nx·ny + 1 entries).
    start: Vec<u32>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// K·1000^α (the gain for distances in metres).
    k: Vec<f64>,
}

/// The fused sensors of a network at one time on a uniform cell grid, with
/// the exact block radius chosen from an energy tolerance.
#[derive(Debug, Clone, Default)]
pub(crate) struct SensorIndex {
    /// South-west corner of cell (0, 0), m.
    origin: Vec2,
    /// Cell side, m.
    h: f64,
    nx: usize,
    ny: usize,
    /// Cells at Chebyshev offset ≤ r from a query's cell are summed exactly.
    r: usize,
    /// Largest offset the bound covers (see the module's text).
    reach: usize,
    bound: ErrorBound,
    groups: Vec<IndexGroup>,
    /// Scratch: each fused sensor's cell, kept to reuse its storage.
    cells: Vec<u32>,
}

impl SensorIndex {
    /// Rebuilds the index over `kernel`'s fused sensors at time `t` for the
    /// absolute tolerance `tol` (energy units; the gradient's, per km),
    /// reusing this index's storage.
    pub(crate) fn rebuild(&mut self, kernel: &SensorKernel, t: f64, tol: f64) {
        let groups = kernel.groups();
        let n = kernel.fused_len();
        // Bounding box of the positions at t.
        let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        for g in groups {
            for i in 0..g.k_m.len() {
                let p = Vec2::new(g.x0[i] + g.vx[i] * t, g.y0[i] + g.vy[i] * t);
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        if n == 0 || !(lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite()) {
            // Nothing to index (or positions that are not finite, which the
            // exact sum then reports as they are): an empty grid sums exactly.
            *self = SensorIndex { cells: std::mem::take(&mut self.cells), ..SensorIndex::default() };
            return;
        }
        let extent = hi - lo;
        // Cells of side h with SENSORS_PER_CELL sensors on average, at least
        // 1 m (sensors all at one point), and no more cells than sensors.
        let area = (extent.x.max(1.0)) * (extent.y.max(1.0));
        let h = (area * SENSORS_PER_CELL / n as f64).sqrt().max(1.0);
        let nx = ((extent.x / h).floor() as usize + 1).max(1);
        let ny = ((extent.y / h).floor() as usize + 1).max(1);
        let n_cells = nx * ny;
        self.origin = lo;
        self.h = h;
        self.nx = nx;
        self.ny = ny;
        self.groups.resize_with(groups.len(), || IndexGroup {
            law: Law::InverseSquare,
            start: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            k: Vec::new(),
        });
        let mut k_max = Vec::with_capacity(groups.len());
        for (g, ig) in groups.iter().zip(self.groups.iter_mut()) {
            k_max.push(Self::sort_group(g, ig, t, lo, h, nx, ny, n_cells, &mut self.cells));
        }
        self.reach = REACH_FACTOR * nx.max(ny);
        let alphas: Vec<f64> = groups.iter().map(|g| g.alpha).collect();
        let (r, bound) = choose_radius(&alphas, &k_max, h, nx, ny, self.reach, tol);
        self.r = r;
        self.bound = bound;
    }

    /// Counting sort of group `g`'s sensors at `t` into `ig`, cell by cell;
    /// returns the largest Σ K_m of one cell.
    #[allow(clippy::too_many_arguments)]
    fn sort_group(
        g: &LawGroup,
        ig: &mut IndexGroup,
        t: f64,
        lo: Vec2,
        h: f64,
        nx: usize,
        ny: usize,
        n_cells: usize,
        cells: &mut Vec<u32>,
    ) -> f64 {
        let n = g.k_m.len();
        ig.law = g.law;
        let position = |i: usize| (g.x0[i] + g.vx[i] * t, g.y0[i] + g.vy[i] * t);
        cells.clear();
        cells.extend((0..n).map(|i| {
            let (x, y) = position(i);
            // Clamped: the far edge of the box falls in the last cell.
            let ci = (((x - lo.x) / h) as usize).min(nx - 1);
            let cj = (((y - lo.y) / h) as usize).min(ny - 1);
            (cj * nx + ci) as u32
        }));
        ig.start.clear();
        ig.start.resize(n_cells + 1, 0);
        for &c in cells.iter() {
            ig.start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            ig.start[c + 1] += ig.start[c];
        }
        ig.x.resize(n, 0.0);
        ig.y.resize(n, 0.0);
        ig.k.resize(n, 0.0);
        // Scatter in scenario order within each cell (a stable sort), using
        // the row-major offsets as cursors, then shift them back.
        let mut cursor = ig.start.clone();
        let mut cell_k = vec![0.0; n_cells];
        for (i, &c) in cells.iter().enumerate() {
            let slot = cursor[c as usize] as usize;
            cursor[c as usize] += 1;
            let (x, y) = position(i);
            ig.x[slot] = x;
            ig.y[slot] = y;
            ig.k[slot] = g.k_m[i];
            cell_k[c as usize] += g.k_m[i];
        }
        cell_k.iter().copied().fold(0.0, f64::max)
    }

    /// Whether the index holds the sensors (not after a rebuild over no
    /// sensor or over positions that are not finite: sum without it then).
    pub(crate) fn is_built(&self) -> bool {
        !self.groups.is_empty()
    }

    /// The bound on what the index leaves out, at any query within its reach.
    pub(crate) fn bound(&self) -> ErrorBound {
        self.bound
    }

    /// The query's cell, or `None` when the index is empty or `q` lies
    /// beyond the bound's reach (then the caller sums exactly).
    #[inline]
    fn cell_of(&self, q: Vec2) -> Option<(i64, i64)> {
        if self.groups.is_empty() || self.nx == 0 {
            return None;
        }
        let fx = ((q.x - self.origin.x) / self.h).floor();
        let fy = ((q.y - self.origin.y) / self.h).floor();
        // The farthest grid cell from (qi, qj) along each axis must be within the reach.
        let (nx, ny, reach) = (self.nx as f64, self.ny as f64, self.reach as f64);
        let far = |f: f64, n: f64| (f.abs()).max((n - 1.0 - f).abs());
        if !(far(fx, nx) <= reach && far(fy, ny) <= reach) {
            return None;
        }
        Some((fx as i64, fy as i64))
    }

    /// For each row of the block around `q`'s cell, the row's slice of
    /// sensors in each group: calls `f(group, from, to)`. Returns `false`
    /// (calling nothing) when `q` is beyond the reach.
    #[inline]
    fn for_block(&self, q: Vec2, mut f: impl FnMut(&IndexGroup, usize, usize)) -> bool {
        let Some((qi, qj)) = self.cell_of(q) else { return false };
        let r = self.r as i64;
        let (i0, i1) = ((qi - r).max(0), (qi + r).min(self.nx as i64 - 1));
        let (j0, j1) = ((qj - r).max(0), (qj + r).min(self.ny as i64 - 1));
        if i0 > i1 || j0 > j1 {
            return true;
        }
        for g in &self.groups {
            for j in j0..=j1 {
                let row = j as usize * self.nx;
                let (from, to) = (g.start[row + i0 as usize] as usize, g.start[row + i1 as usize + 1] as usize);
                if from < to {
                    f(g, from, to);
                }
            }
        }
        true
    }

    /// Σ E_i of the indexed sensors near `q` (m): within the stated bound of
    /// the whole sum; the whole sum when `q` is beyond the reach.
    #[inline]
    pub(crate) fn energy(&self, q: Vec2) -> f64 {
        let mut e = 0.0;
        let sum = |g: &IndexGroup, a: usize, b: usize| with_shape!(g.law, law => energy_sum(law, q, &g.x[a..b], &g.y[a..b], &g.k[a..b]));
        if !self.for_block(q, |g, a, b| e += sum(g, a, b)) {
            e = self.groups.iter().map(|g| sum(g, 0, g.k.len())).sum();
        }
        e
    }

    /// Σ E_i and Σ ∇E_i (per metre) of the indexed sensors near `q`, as [`Self::energy`].
    #[inline]
    pub(crate) fn energy_and_gradient(&self, q: Vec2) -> (f64, Vec2) {
        let (mut e, mut gx, mut gy) = (0.0, 0.0, 0.0);
        let sum = |g: &IndexGroup, a: usize, b: usize| with_shape!(g.law, law => energy_gradient_sum(law, q, &g.x[a..b], &g.y[a..b], &g.k[a..b]));
        let mut add = |g: &IndexGroup, a: usize, b: usize| {
            let (de, dx, dy) = sum(g, a, b);
            e += de;
            gx += dx;
            gy += dy;
        };
        if !self.for_block(q, &mut add) {
            for g in &self.groups {
                add(g, 0, g.k.len());
            }
        }
        (e, Vec2::new(gx, gy))
    }

    /// Bytes the index holds (its columns, offsets and scratch).
    pub(crate) fn heap_bytes(&self) -> usize {
        let f = std::mem::size_of::<f64>();
        self.cells.capacity() * 4
            + self
                .groups
                .iter()
                .map(|g| g.start.capacity() * 4 + (g.x.capacity() + g.y.capacity() + g.k.capacity()) * f)
                .sum::<usize>()
    }
}

/// The smallest block radius r ≥ 1 whose dropped-cell bound (see the module's
/// text) is within `tol` for E and for ∇E per km, and that bound; r = `reach`
/// (everything in reach summed, bound 0) when none is.
fn choose_radius(
    alphas: &[f64],
    k_max: &[f64],
    h: f64,
    nx: usize,
    ny: usize,
    reach: usize,
    tol: f64,
) -> (usize, ErrorBound) {
    // Ring terms from the outside in: tail[k] = Σ_{k' ≥ k} of the ring k' bound.
    let ring = |k: usize| (2 * (2 * k + 1).min(nx) + 2 * (2 * k - 1).min(ny)) as f64;
    let (mut tail_e, mut tail_g) = (0.0, 0.0);
    let mut best = (reach, ErrorBound::default());
    for k in (2..=reach).rev() {
        let d = (k - 1) as f64 * h;
        for (&alpha, &km) in alphas.iter().zip(k_max) {
            // K_m / d^α with d in metres is the energy; α·K_m/d^(α+1) per metre, ×1000 per km.
            let e = km * ring(k) * d.powf(-alpha);
            tail_e += e;
            tail_g += alpha * e / d * M_PER_KM;
        }
        // Dropping rings k and beyond is blocking with r = k − 1.
        if tail_e <= tol && tail_g <= tol {
            best = (k - 1, ErrorBound { energy: tail_e, gradient_per_km: tail_g });
        } else {
            break;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_tolerance_keeps_every_cell() {
        let (r, b) = choose_radius(&[4.0], &[1e15], 1000.0, 50, 40, 100, 0.0);
        assert_eq!((r, b), (100, ErrorBound::default()));
    }

    #[test]
    fn the_radius_grows_as_the_tolerance_shrinks() {
        // Cells of 10 km holding at most K = 1 (α = 3) and K = 1000 (α = 4), K_m = K·1000^α.
        let radius = |tol| choose_radius(&[3.0, 4.0], &[1e9, 1e15], 10_000.0, 200, 200, 400, tol);
        let ((r1, b1), (r2, b2)) = (radius(1e-2), radius(1e-4));
        assert!(1 <= r1 && r1 < r2 && r2 < 400, "{r1} {r2}");
        assert!(b1.energy <= 1e-2 && b1.gradient_per_km <= 1e-2);
        assert!(b2.energy <= 1e-4 && b2.gradient_per_km <= 1e-4);
    }
}
