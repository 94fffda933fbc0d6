//! The fleet on a uniform grid, so that what one vehicle needs of the others
//! — the vehicles within the repulsion range, its nearest neighbour, the
//! pairs closer than the collision distance — costs O(1) per vehicle on
//! average instead of O(m), and a fleet's step O(m) instead of O(m²).
//!
//! Every answer equals the brute force's over all pairs: the grid only
//! chooses which vehicles to look at, and a vehicle's neighbours come out in
//! index order, so the first of equally near vehicles is the same one (the
//! tie-break of [`crate::potential::VehicleRepulsion`]'s scan).

use crate::geometry::Vec2;

/// Most cells per vehicle: a range much shorter than the fleet's spread
/// would otherwise make a grid of mostly empty cells (memory and time in the
/// rebuild); wider cells only put more vehicles in a block.
const CELLS_PER_VEHICLE: f64 = 4.0;

/// Fleets up to this size are not binned at all: the queries scan the
/// vehicles under way, which is cheaper than building even a one-cell grid
/// (bounds, prefix sums and a sort per step cost the default's five vehicles
/// a tenth of a compare), and the answers are the same either way.
const SCAN_FLEET: usize = 16;

/// Whether a pair at squared distance `d2` is closer than `distance`, as
/// `d2.sqrt() < distance`: the squared test first (widened by a few ulps, so
/// it never rejects a pair the exact test keeps), the root only for the few
/// close pairs.
#[inline]
fn closer_than(d2: f64, distance: f64) -> bool {
    d2 <= distance * distance * (1.0 + 1e-12) && d2.sqrt() < distance
}

/// The vehicles under way at one instant, bucketed by cell (row-major), in
/// index order within each cell.
#[derive(Debug, Clone, Default)]
pub(crate) struct VehicleGrid {
    origin: Vec2,
    /// Cell side, m (at least the range the grid was built for).
    cell: f64,
    nx: usize,
    ny: usize,
    /// Offsets into `members` of each cell's vehicles (nx·ny + 1 entries).
    start: Vec<u32>,
    /// Vehicle indices, cell by cell.
    members: Vec<u32>,
    /// Scratch: each listed vehicle's cell.
    cells: Vec<u32>,
    /// Scratch: where the next vehicle of each cell goes.
    cursor: Vec<u32>,
    /// A small fleet: `members` lists the vehicles under way in index order
    /// and every query scans them (no cells).
    scan: bool,
}

impl VehicleGrid {
    /// Rebuilds the grid over the vehicles `j` with `active[j]` at
    /// `positions[j]`, with cells of at least `range` metres.
    pub(crate) fn rebuild(&mut self, positions: &[Vec2], active: &[bool], range: f64) {
        let listed = || positions.iter().zip(active).enumerate().filter(|(_, (_, a))| **a).map(|(j, (p, _))| (j, *p));
        self.members.clear();
        self.members.extend(listed().map(|(j, _)| j as u32));
        self.scan = self.members.len() <= SCAN_FLEET;
        if self.scan {
            // Non-finite positions make the grid empty, as below.
            let finite = self.members.iter().all(|&j| positions[j as usize].iter().all(|v| v.is_finite()));
            (self.nx, self.ny) = if finite && !self.members.is_empty() { (1, 1) } else { (0, 0) };
            return;
        }
        let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        let mut count = 0usize;
        for (_, p) in listed() {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
            count += 1;
        }
        self.members.clear();
        self.cells.clear();
        if count == 0 || !(lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite()) {
            // An empty grid: every query then falls back to the scan (non-finite
            // positions are the simulator's to report, not the grid's to hide).
            self.nx = 0;
            self.ny = 0;
            self.start.clear();
            return;
        }
        let extent = hi - lo;
        let spread = (extent.x.max(1.0) * extent.y.max(1.0) / (CELLS_PER_VEHICLE * count as f64)).sqrt();
        let cell = range.max(spread).max(1.0);
        let nx = (extent.x / cell).floor() as usize + 1;
        let ny = (extent.y / cell).floor() as usize + 1;
        (self.origin, self.cell, self.nx, self.ny) = (lo, cell, nx, ny);
        for (_, p) in listed() {
            let (ci, cj) = self.cell_of(p);
            self.cells.push((cj * nx + ci) as u32);
        }
        self.start.clear();
        self.start.resize(nx * ny + 1, 0);
        for &c in &self.cells {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            self.start[c + 1] += self.start[c];
        }
        self.members.resize(count, 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start);
        // Vehicles in index order, so each cell lists them in index order.
        for ((j, _), &c) in listed().zip(&self.cells) {
            self.members[self.cursor[c as usize] as usize] = j as u32;
            self.cursor[c as usize] += 1;
        }
    }

    /// The cell of `p`, clamped to the grid (a point outside it is nearest the edge cells).
    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let f = |v: f64, lo: f64, n: usize| (((v - lo) / self.cell).max(0.0) as usize).min(n - 1);
        (f(p.x, self.origin.x, self.nx), f(p.y, self.origin.y, self.ny))
    }

    /// Whether the grid lists no vehicle.
    fn is_empty(&self) -> bool {
        self.nx == 0
    }

    /// Calls `f(i)` for every listed vehicle in the cells within `rings`
    /// cells (Chebyshev) of `p`'s cell, cell row by cell row.
    fn visit_block(&self, p: Vec2, rings: usize, mut f: impl FnMut(usize)) {
        let (ci, cj) = self.cell_of(p);
        let (i0, i1) = (ci.saturating_sub(rings), (ci + rings).min(self.nx - 1));
        let (j0, j1) = (cj.saturating_sub(rings), (cj + rings).min(self.ny - 1));
        for j in j0..=j1 {
            let row = j * self.nx;
            for &m in &self.members[self.start[row + i0] as usize..self.start[row + i1 + 1] as usize] {
                f(m as usize);
            }
        }
    }

    /// Into `out` (cleared), in index order, the positions of the listed
    /// vehicles other than `j` within `range` of `positions[j]` — and maybe a
    /// few farther ones (those of the cells around it).
    pub(crate) fn neighbours_into(
        &self,
        j: usize,
        positions: &[Vec2],
        range: f64,
        out: &mut Vec<Vec2>,
        scratch: &mut Vec<u32>,
    ) {
        out.clear();
        if self.is_empty() {
            return;
        }
        if self.scan {
            out.extend(self.members.iter().filter(|&&i| i as usize != j).map(|&i| positions[i as usize]));
            return;
        }
        scratch.clear();
        let rings = (range / self.cell).ceil() as usize;
        self.visit_block(positions[j], rings, |i| {
            if i != j {
                scratch.push(i as u32);
            }
        });
        // Cells come row by row: back to index order.
        scratch.sort_unstable();
        out.extend(scratch.iter().map(|&i| positions[i as usize]));
    }

    /// The distance from listed vehicle `j` to the nearest other listed
    /// vehicle, as `(positions[j] − positions[i]).norm()`; `None` when `j` is alone.
    pub(crate) fn nearest_distance(&self, j: usize, positions: &[Vec2]) -> Option<f64> {
        if self.is_empty() {
            return None;
        }
        let p = positions[j];
        let mut best: Option<f64> = None;
        if self.scan {
            // The least squared distance, then one square root: the same
            // number as the least norm (the root is correctly rounded and monotone).
            let mut best2: Option<f64> = None;
            for &i in &self.members {
                if i as usize != j {
                    let d2 = (p - positions[i as usize]).norm_squared();
                    best2 = Some(best2.map_or(d2, |b: f64| b.min(d2)));
                }
            }
            return best2.map(f64::sqrt);
        }
        let (ci, cj) = self.cell_of(p);
        let max_rings = self.nx.max(self.ny);
        for k in 0..=max_rings {
            // A vehicle in ring k is at least (k − 1) cells away: stop once that exceeds the best.
            if best.is_some_and(|b| (k as f64 - 1.0) * self.cell > b) {
                break;
            }
            self.visit_ring(ci, cj, k, |i| {
                if i != j {
                    let d = (p - positions[i]).norm();
                    best = Some(best.map_or(d, |b: f64| b.min(d)));
                }
            });
        }
        best
    }

    /// Calls `f(i)` for the listed vehicles in the cells at Chebyshev
    /// offset exactly `k` from cell (ci, cj).
    fn visit_ring(&self, ci: usize, cj: usize, k: usize, mut f: impl FnMut(usize)) {
        let (ci, cj, k) = (ci as i64, cj as i64, k as i64);
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let mut cell = |i: i64, j: i64| {
            if (0..nx).contains(&i) && (0..ny).contains(&j) {
                let c = (j * nx + i) as usize;
                for &m in &self.members[self.start[c] as usize..self.start[c + 1] as usize] {
                    f(m as usize);
                }
            }
        };
        if k == 0 {
            cell(ci, cj);
            return;
        }
        for i in ci - k..=ci + k {
            cell(i, cj - k);
            cell(i, cj + k);
        }
        for j in cj - k + 1..cj + k {
            cell(ci - k, j);
            cell(ci + k, j);
        }
    }

    /// Calls `f(x, y, d²)` for every pair x < y of positions in `members`
    /// (a scanned fleet), d² the pair's squared distance, in index order.
    fn scan_pairs(&self, positions: &[Vec2], mut f: impl FnMut(usize, usize, f64)) {
        let m = &self.members;
        for x in 0..m.len() {
            let p = positions[m[x] as usize];
            for y in x + 1..m.len() {
                f(x, y, (p - positions[m[y] as usize]).norm_squared());
            }
        }
    }

    /// A scanned fleet's separations in one pass over its pairs: into
    /// `nearest` (cleared) each listed vehicle with another one and the
    /// distance to its nearest ([`Self::nearest_distance`]'s number), into
    /// `close` (cleared) what [`Self::pairs_closer_than`] gives. False, with
    /// nothing written, for a binned fleet (ask the two queries instead).
    pub(crate) fn scan_separations(
        &self,
        positions: &[Vec2],
        distance: f64,
        nearest: &mut Vec<(u32, f64)>,
        close: &mut Vec<(u32, u32)>,
    ) -> bool {
        if !self.scan {
            return false;
        }
        nearest.clear();
        close.clear();
        if self.is_empty() {
            return true;
        }
        let m = &self.members;
        nearest.extend(m.iter().map(|&j| (j, f64::INFINITY)));
        let pairs = !(distance.is_nan() || distance <= 0.0);
        self.scan_pairs(positions, |x, y, d2| {
            nearest[x].1 = nearest[x].1.min(d2);
            nearest[y].1 = nearest[y].1.min(d2);
            if pairs && closer_than(d2, distance) {
                close.push((m[x], m[y]));
            }
        });
        if m.len() < 2 {
            nearest.clear();
        }
        for n in nearest.iter_mut() {
            n.1 = n.1.sqrt();
        }
        true
    }

    /// Every pair (a < b) of listed vehicles closer than `distance`
    /// (`(positions[a] − positions[b]).norm() < distance`), into `out`
    /// (cleared) in increasing order.
    pub(crate) fn pairs_closer_than(&self, positions: &[Vec2], distance: f64, out: &mut Vec<(u32, u32)>) {
        out.clear();
        if self.is_empty() || distance.is_nan() || distance <= 0.0 {
            return;
        }
        if self.scan {
            let m = &self.members;
            self.scan_pairs(positions, |x, y, d2| {
                if closer_than(d2, distance) {
                    out.push((m[x], m[y]));
                }
            });
            return;
        }
        let rings = (distance / self.cell).ceil() as usize;
        for &a in &self.members {
            let a = a as usize;
            self.visit_block(positions[a], rings, |b| {
                if b > a && (positions[a] - positions[b]).norm() < distance {
                    out.push((a as u32, b as u32));
                }
            });
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The brute force's nearest vehicle (first of the nearest, in index order).
    fn nearest_by_scan(q: Vec2, others: &[Vec2]) -> Option<(Vec2, f64)> {
        let mut best: Option<(Vec2, f64)> = None;
        for p in others {
            let d2 = (q - p).norm_squared();
            if best.is_none_or(|(_, b)| d2 < b) {
                best = Some((*p, d2));
            }
        }
        best
    }

    #[test]
    fn the_grid_answers_as_the_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut grid = VehicleGrid::default();
        let (mut out, mut scratch, mut pairs) = (Vec::new(), Vec::new(), Vec::new());
        for m in [0, 1, 2, 7, 50, 400] {
            for spread in [10.0, 3_000.0, 80_000.0] {
                // Positions on a coarse lattice, so exact ties happen.
                let positions: Vec<Vec2> = (0..m)
                    .map(|_| {
                        Vec2::new(
                            (rng.random_range(0.0..spread) / 50.0f64).round() * 50.0,
                            (rng.random_range(0.0..spread) / 50.0f64).round() * 50.0,
                        )
                    })
                    .collect();
                let active: Vec<bool> = (0..m).map(|_| rng.random_bool(0.8)).collect();
                let range = 5_000.0;
                grid.rebuild(&positions, &active, range);
                let listed: Vec<usize> = (0..m).filter(|&j| active[j]).collect();
                for &j in &listed {
                    let all: Vec<Vec2> = listed.iter().filter(|&&i| i != j).map(|&i| positions[i]).collect();
                    grid.neighbours_into(j, &positions, range, &mut out, &mut scratch);
                    let q = positions[j];
                    let brute = nearest_by_scan(q, &all).filter(|(_, d2)| d2.sqrt() <= range);
                    let near = nearest_by_scan(q, &out).filter(|(_, d2)| d2.sqrt() <= range);
                    assert_eq!(brute, near, "m = {m}, vehicle {j}");
                    let scan = all
                        .iter()
                        .map(|p| (q - p).norm())
                        .fold(None, |b: Option<f64>, d| Some(b.map_or(d, |b| b.min(d))));
                    assert_eq!(grid.nearest_distance(j, &positions), scan, "m = {m}, vehicle {j}");
                }
                let (mut near, mut close) = (Vec::new(), Vec::new());
                if grid.scan_separations(&positions, 400.0, &mut near, &mut close) {
                    let each: Vec<(u32, f64)> = listed
                        .iter()
                        .filter_map(|&j| grid.nearest_distance(j, &positions).map(|d| (j as u32, d)))
                        .collect();
                    assert_eq!(near, each, "m = {m}, spread {spread}");
                    grid.pairs_closer_than(&positions, 400.0, &mut pairs);
                    assert_eq!(close, pairs, "m = {m}, spread {spread}");
                } else {
                    assert!(listed.len() > SCAN_FLEET, "m = {m}: a small fleet is scanned");
                }
                grid.pairs_closer_than(&positions, 400.0, &mut pairs);
                let mut brute = Vec::new();
                for (x, &a) in listed.iter().enumerate() {
                    for &b in &listed[x + 1..] {
                        if (positions[a] - positions[b]).norm() < 400.0 {
                            brute.push((a as u32, b as u32));
                        }
                    }
                }
                assert_eq!(pairs, brute, "m = {m}, spread {spread}");
            }
        }
    }
}
