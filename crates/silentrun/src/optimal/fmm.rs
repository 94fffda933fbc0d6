//! Static eikonal solvers on a [`CostGrid`]: the minimal exposure
//! `T(x) = min ∫ c(q) ds` from a set of sources solves `|∇T| = c`. The
//! grid's [`Lattice`] must have square cells ([`Lattice::h`]; the solvers
//! panic otherwise).
//!
//! * [`fast_marching`] / [`fast_marching_from_nodes`]: Sethian's fast marching
//!   method, first or second order ([`Order`]), over an indexed 4-ary heap
//!   (one entry per trial node). Single threaded.
//! * [`dijkstra`]: shortest paths on the 8- or 16-connected node graph, a
//!   cross-check with a known metrication bias.
//! * [`descend`]: the minimum-exposure path itself, by steepest descent on the
//!   interpolated arrival values.
//! * [`path_integral`] / [`path_length`]: re-evaluate a path against the
//!   continuous cost.
//! * [`analytic_benchmark_case`]: a case with a closed-form answer (one sensor,
//!   `c = K/|q|²`), shared by the tests and the benchmark CLI.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

mod front;
mod pages;

use bytemuck::{Pod, Zeroable};
use front::{ABSENT, Front};
use pages::Buffer;

use super::{Arrival, CostGrid};
use crate::geometry::{Grid, Lattice, Vec2};

/// Accuracy of the fast-marching update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Order {
    /// First-order upwind differences (the classic scheme).
    First,
    /// The standard second-order upwind scheme (Sethian; as scikit-fmm with
    /// `order=2`): along an axis, the second-order one-sided difference
    /// `(3T − 4T₁ + T₂)/(2h)` is used where both upwind neighbours are accepted
    /// and the far one is consistent (`T₂ ≤ T₁`), otherwise first order.
    Second,
}

/// Neighbourhood of the node graph used by [`dijkstra`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Connectivity {
    /// The 4 axis and 4 diagonal neighbours (worst-case metrication error ≈ 8 %).
    Eight,
    /// [`Connectivity::Eight`] plus the 8 knight moves `(±1, ±2)`, `(±2, ±1)`
    /// (worst-case metrication error ≈ 2.7 %).
    Sixteen,
}

/// Point-source initialisation (see [`fast_marching`]): the disk initialised
/// directly has radius `ρ = γ·c/|∇c|` (cost variation ≈ 10 % across it),
/// clamped to `[SOURCE_MIN_CELLS·h, SOURCE_MAX_CELLS·h]`.
const SOURCE_GAMMA: f64 = 0.1;
/// Smallest radius of the initialised disk, in node spacings.
const SOURCE_MIN_CELLS: f64 = 4.0;
/// Largest radius of the initialised disk, in node spacings.
const SOURCE_MAX_CELLS: f64 = 32.0;

/// Blocked border around the padded working grid: two layers, so that the
/// second-order stencil never needs a bounds check.
const PAD: usize = 2;

/// Heap entry ordered so that `BinaryHeap` (a max-heap) pops the smallest
/// `t`. The order is a total one on a precomputed integer key (IEEE total
/// order of `t`), which is cheaper to compare than `f64::total_cmp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HeapItem {
    key: u64,
    idx: u32,
}

impl HeapItem {
    #[inline(always)]
    fn new(t: f64, idx: usize) -> Self {
        let b = t.to_bits();
        // Flip all bits of negatives and the sign bit of positives: unsigned
        // integer order = IEEE total order.
        let key = if b >> 63 == 1 { !b } else { b | (1 << 63) };
        Self { key, idx: idx as u32 }
    }

    #[inline(always)]
    fn t(self) -> f64 {
        let b = if self.key >> 63 == 1 { self.key & !(1 << 63) } else { !self.key };
        f64::from_bits(b)
    }
}

impl PartialOrd for HeapItem {
    #[inline(always)]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for HeapItem {
    #[inline(always)]
    fn cmp(&self, other: &Self) -> Ordering {
        other.key.cmp(&self.key)
    }
}

/// One node of the padded working grid.
///
/// The sign of `t` is the node's state, so that the update reads one array:
/// `t ≥ 0` (`+0.0` included) is an accepted, final value; a negative `t` is
/// minus a trial value, and `−∞` a node not reached yet. Impassable and
/// padding nodes have `ch = ∞`: no update lowers them, so they stay at `−∞`.
#[derive(Clone, Copy, Pod, Zeroable)]
#[repr(C)]
struct Node {
    t: f64,
    /// `c·h`.
    ch: f64,
}

impl Node {
    /// The accepted value, `∞` when not accepted.
    #[inline(always)]
    fn accepted(self) -> f64 {
        if self.t.is_sign_positive() { self.t } else { f64::INFINITY }
    }

    /// Whether an update may still lower the node: trial or not reached, and passable.
    #[inline(always)]
    fn open(self) -> bool {
        self.t.is_sign_negative() && self.ch.is_finite()
    }
}

/// The fast-marching state on a padded copy of the grid.
struct Marcher<'a> {
    nx: usize,
    ny: usize,
    /// Padded row length.
    w: usize,
    nodes: &'a mut [Node],
    front: Front<'a>,
    second: bool,
}

/// Runs `f` on a marcher over `grid`, its working arrays allocated for the call.
fn with_marcher<R>(grid: &CostGrid, order: Order, f: impl FnOnce(&mut Marcher<'_>) -> R) -> R {
    let len = (grid.nx() + 2 * PAD) * (grid.ny() + 2 * PAD);
    let mut nodes = Buffer::filled(len, Node { t: f64::NEG_INFINITY, ch: f64::INFINITY });
    let mut slots = Buffer::filled(len, ABSENT);
    let mut m = Marcher::new(grid, order, nodes.as_mut_slice(), slots.as_mut_slice());
    f(&mut m)
}

impl<'a> Marcher<'a> {
    /// `nodes` and `slots` are the padded grid's length, filled with
    /// impassable nodes and [`ABSENT`].
    fn new(grid: &CostGrid, order: Order, nodes: &'a mut [Node], slots: &'a mut [u32]) -> Self {
        let (nx, ny, h) = (grid.nx(), grid.ny(), grid.lattice().h());
        let cost = grid.as_slice();
        let w = nx + 2 * PAD;
        for j in 0..ny {
            let src = &cost[j * nx..(j + 1) * nx];
            let row = (j + PAD) * w + PAD;
            for (node, &c) in nodes[row..row + nx].iter_mut().zip(src) {
                // NaN and negative costs are treated as impassable / invalid:
                // only finite, non-negative costs are marched over.
                if c.is_finite() && c >= 0.0 {
                    node.ch = c * h;
                }
            }
        }
        Self { nx, ny, w, nodes, front: Front::new(slots), second: order == Order::Second }
    }

    #[inline]
    fn pidx(&self, i: usize, j: usize) -> usize {
        (j + PAD) * self.w + i + PAD
    }

    /// Freezes `t ≥ 0` at node `k`.
    fn accept(&mut self, k: usize, t: f64) {
        debug_assert!(t >= 0.0);
        // `abs`: a −0.0 from the caller would read as "not accepted".
        self.nodes[k].t = t.abs();
    }

    /// Makes `t ≥ 0` the trial value of node `k` if the node is open and `t`
    /// is lower than its own.
    #[inline(always)]
    fn offer(&mut self, k: usize, t: f64) {
        debug_assert!(t >= 0.0);
        // `abs`: −0.0 stored negated would read as an accepted +0.0.
        let t = t.abs();
        let node = &mut self.nodes[k];
        if node.open() && t < -node.t {
            node.t = -t;
            self.front.insert_or_lower(k, t);
        }
    }

    /// Upwind term along one axis (stride `s`): `(α², v)` such that the
    /// one-sided difference is `α (T − v)/h`; `α² = 0` when no neighbour along
    /// the axis is accepted.
    #[inline(always)]
    fn axis(&self, k: usize, s: usize) -> (f64, f64) {
        let n = &self.nodes;
        let (l, r) = (n[k - s].accepted(), n[k + s].accepted());
        // The nearer upwind neighbour, and the one beyond it.
        let (t1, far) = if l <= r { (l, k - 2 * s) } else { (r, k + 2 * s) };
        if t1 == f64::INFINITY {
            return (0.0, f64::INFINITY);
        }
        if self.second {
            let t2 = n[far].accepted();
            if t2 <= t1 {
                return (2.25, (4.0 * t1 - t2) / 3.0);
            }
        }
        (1.0, t1)
    }

    /// The upwind eikonal update of node `k` from its accepted neighbours.
    #[inline(always)]
    fn solve(&self, k: usize) -> f64 {
        let f = self.nodes[k].ch;
        let (ax, vx) = self.axis(k, 1);
        let (ay, vy) = self.axis(k, self.w);
        if ax > 0.0 && ay > 0.0 {
            let a = ax + ay;
            let d = vx - vy;
            let disc = a * f * f - ax * ay * d * d;
            if disc >= 0.0 {
                let t = (ax * vx + ay * vy + disc.sqrt()) / a;
                if t >= vx.max(vy) {
                    return t;
                }
            }
            // The two-sided solution is not upwind: the better one-sided one.
            (vx + f / ax.sqrt()).min(vy + f / ay.sqrt())
        } else if ax > 0.0 {
            vx + f / ax.sqrt()
        } else if ay > 0.0 {
            vy + f / ay.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// Re-solve the four neighbours of the (just accepted) node `k`.
    #[inline(always)]
    fn relax_neighbours(&mut self, k: usize) {
        let w = self.w;
        for nb in [k - 1, k + 1, k - w, k + w] {
            if self.nodes[nb].open() {
                let nt = self.solve(nb);
                self.offer(nb, nt);
            }
        }
    }

    fn march(&mut self) {
        // The front holds one entry per trial node, so every pop is final.
        while let Some(k) = self.front.pop() {
            let t = -self.nodes[k].t;
            self.accept(k, t);
            self.relax_neighbours(k);
        }
    }

    /// The accepted values (`INFINITY` where none), shifted by `offset`.
    fn arrival(&self, grid: &CostGrid, offset: f64) -> Arrival {
        let mut t = Vec::with_capacity(self.nx * self.ny);
        for j in 0..self.ny {
            let row = self.pidx(0, j);
            t.extend(self.nodes[row..row + self.nx].iter().map(|n| n.accepted() + offset));
        }
        Grid::from_vec(*grid.lattice(), t)
    }
}

/// Bilinear interpolation of the cost at `p` (`INFINITY` near impassable nodes).
fn cost_at(grid: &CostGrid, p: Vec2) -> f64 {
    grid.value_at(p)
}

#[inline]
fn passable(c: f64) -> bool {
    c.is_finite() && c >= 0.0
}

/// Relative cost gradient `|∇c|/c` at the node nearest `p` (central
/// differences, one-sided next to impassable nodes or the border).
fn relative_cost_gradient(grid: &CostGrid, i: usize, j: usize) -> f64 {
    let h = grid.lattice().h();
    let c0 = grid.at(i, j);
    let get = |a: Option<usize>, b: Option<usize>| -> Option<f64> {
        let c = grid.at(a?, b?);
        passable(c).then_some(c)
    };
    let d = |lo: Option<f64>, hi: Option<f64>| -> f64 {
        match (lo, hi) {
            (Some(l), Some(r)) => (r - l) / (2.0 * h),
            (Some(l), None) => (c0 - l) / h,
            (None, Some(r)) => (r - c0) / h,
            (None, None) => 0.0,
        }
    };
    let (nx, ny) = (grid.nx(), grid.ny());
    let gx = d(get(i.checked_sub(1), Some(j)), get((i + 1 < nx).then_some(i + 1), Some(j)));
    let gy = d(get(Some(i), j.checked_sub(1)), get(Some(i), (j + 1 < ny).then_some(j + 1)));
    if c0 > 0.0 { gx.hypot(gy) / c0 } else { 0.0 }
}

/// Radius of the directly initialised disk around a point source (see
/// [`fast_marching`]).
fn source_radius(grid: &CostGrid, i: usize, j: usize) -> f64 {
    let g = relative_cost_gradient(grid, i, j);
    let rho = if g > 0.0 { SOURCE_GAMMA / g } else { f64::INFINITY };
    let h = grid.lattice().h();
    rho.clamp(SOURCE_MIN_CELLS * h, SOURCE_MAX_CELLS * h)
}

/// Straight-line exposure estimate from source `s` to node `(i, j)`, `None`
/// where the segment passes an impassable node (see [`fast_marching`]).
fn straight_exposure(grid: &CostGrid, s: Vec2, c_s: f64, i: usize, j: usize, in_cell: bool) -> Option<f64> {
    let node = grid.lattice().node(i, j);
    let c_n = grid.at(i, j);
    if !passable(c_n) {
        return None;
    }
    let d = (node - s).norm();
    if d == 0.0 {
        return Some(0.0);
    }
    if !in_cell {
        // Composite Simpson (pieces ≤ h, samples every h/2) along the segment
        // on the bilinear cost; an impassable node next to it makes it infinite.
        let e = path_integral(&[s, node], grid.lattice().h(), |q| cost_at(grid, q));
        return e.is_finite().then_some(e);
    }
    let c_m = cost_at(grid, 0.5 * (node + s));
    if c_s.is_finite() && c_m.is_finite() {
        return Some(d * (c_s + 4.0 * c_m + c_n) / 6.0);
    }
    // A corner of a cell next to an obstacle: mean of the finite costs.
    let (mut sum, mut wsum) = (c_n, 1.0);
    if c_s.is_finite() {
        sum += c_s;
        wsum += 1.0;
    }
    if c_m.is_finite() {
        sum += 4.0 * c_m;
        wsum += 4.0;
    }
    Some(d * sum / wsum)
}

/// Initial values around point sources: `(node index, T)`. See
/// [`fast_marching`] for the rule.
fn point_source_init(grid: &CostGrid, sources: &[Vec2]) -> Vec<(usize, f64)> {
    let lattice = grid.lattice();
    let (nx, ny, h, origin) = (lattice.nx(), lattice.ny(), lattice.h(), lattice.origin());
    // (node, estimate, inside this source's disk or cell)
    let mut cand: Vec<(usize, f64, bool)> = Vec::new();
    for &s in sources {
        let Some((ni, nj)) = lattice.nearest_node(s) else { continue };
        if !passable(grid.at(ni, nj)) {
            continue;
        }
        let Some((i0, j0, _, _)) = lattice.cell(s) else { continue };
        let c_s = cost_at(grid, s);
        let rho = source_radius(grid, ni, nj);
        // With several sources, estimates out to 2ρ, so that a node in another
        // source's disk gets the minimum over every source that could reach it
        // first.
        let reach_len = if sources.len() > 1 { 2.0 * rho } else { rho };
        let reach = reach_len / h;
        let rx = (s.x - origin.x) / h;
        let ry = (s.y - origin.y) / h;
        let ilo = (rx - reach).floor().max(0.0) as usize;
        let ihi = ((rx + reach).ceil().max(0.0) as usize).min(nx - 1);
        let jlo = (ry - reach).floor().max(0.0) as usize;
        let jhi = ((ry + reach).ceil().max(0.0) as usize).min(ny - 1);
        for j in jlo..=jhi {
            for i in ilo..=ihi {
                let in_cell = (i == i0 || i == i0 + 1) && (j == j0 || j == j0 + 1);
                let d = (lattice.node(i, j) - s).norm();
                if !in_cell && d > reach_len {
                    continue;
                }
                if let Some(e) = straight_exposure(grid, s, c_s, i, j, in_cell) {
                    cand.push((lattice.index(i, j), e, in_cell || d <= rho));
                }
            }
        }
    }
    cand.sort_by_key(|e| e.0);
    let mut out = Vec::new();
    for group in cand.chunk_by(|a, b| a.0 == b.0) {
        if group.iter().any(|e| e.2) {
            out.push((group[0].0, group.iter().map(|e| e.1).fold(f64::INFINITY, f64::min)));
        }
    }
    out
}

/// Fast marching from point sources (positions in the grid's frame, metres
/// for the scenarios).
///
/// Initialisation: around each source `s`, every passable node of the cell
/// containing it and every passable node within a radius `ρ` of it gets the
/// straight-line exposure from `s` — Simpson's rule on the bilinearly
/// interpolated cost (composite, pieces ≤ h, beyond the cell). `ρ = 0.1·c/|∇c|`
/// at the source's nearest node (so the cost varies by ≈ 10 % across the disk
/// and the straight line is close to the geodesic), clamped to `[4h, 32h]`:
/// e.g. 32h for a constant cost. A node whose segment passes an impassable
/// node is left to the march (next to obstacles, the cell's own corners use
/// the mean of the finite costs instead). These values are frozen (accepted);
/// with several sources a node gets the minimum over every source within
/// `2ρ`. A larger initialised disk shrinks the O(h/ρ) error that the source
/// singularity otherwise leaves even in the second-order scheme.
///
/// A source outside the grid rectangle, or whose nearest node is impassable,
/// is ignored, so with only such sources (or none) every value is `INFINITY`
/// (no error is raised). Impassable nodes (infinite, NaN or negative cost)
/// are never accepted (their T stays `INFINITY`) and never enter an update;
/// regions cut off from every source stay `INFINITY`. Single threaded,
/// O(N log N) with a 4-ary heap holding one entry per trial node.
pub fn fast_marching(grid: &CostGrid, sources: &[Vec2], order: Order) -> Arrival {
    let init = point_source_init(grid, sources);
    with_marcher(grid, order, |m| {
        let nx = grid.nx();
        let frozen: Vec<usize> = init.iter().map(|&(k, _)| m.pidx(k % nx, k / nx)).collect();
        for (&pk, &(_, t)) in frozen.iter().zip(&init) {
            m.accept(pk, t);
        }
        for &pk in &frozen {
            m.relax_neighbours(pk);
        }
        m.march();
        m.arrival(grid, 0.0)
    })
}

/// Fast marching from seed nodes `(i, j, T₀)`, e.g. every node of column 0
/// with `T₀ = 0` for "from the west edge". The result is the minimum over
/// seeds of `T₀ + exposure`: seeds enter the heap as trial values (not
/// frozen), so a seed reached more cheaply from another one is lowered.
/// Seeds outside the grid, on impassable nodes or with a non-finite `T₀` are
/// ignored.
pub fn fast_marching_from_nodes(grid: &CostGrid, seeds: &[(usize, usize, f64)], order: Order) -> Arrival {
    let valid = |&&(i, j, t0): &&(usize, usize, f64)| i < grid.nx() && j < grid.ny() && t0.is_finite();
    // The marcher holds values ≥ 0: negative seed values are marched shifted up
    // by the lowest one and shifted back at the end.
    let offset = seeds.iter().filter(valid).map(|s| s.2).fold(0.0, f64::min);
    with_marcher(grid, order, |m| {
        for &(i, j, t0) in seeds.iter().filter(valid) {
            let pk = m.pidx(i, j);
            m.offer(pk, t0 - offset);
        }
        m.march();
        m.arrival(grid, offset)
    })
}

/// Dijkstra on the node graph, a cross-check for [`fast_marching`].
///
/// Edge cost = length × mean of the two end costs. An edge is blocked if
/// either end is impassable; a diagonal edge also if both nodes beside it are
/// impassable (no squeezing through a diagonal wall); a knight move
/// ([`Connectivity::Sixteen`]) also if either of the two nodes it passes
/// between is impassable. Sources are initialised as in [`fast_marching`]
/// (but as tentative values, not frozen).
pub fn dijkstra(grid: &CostGrid, sources: &[Vec2], connectivity: Connectivity) -> Arrival {
    let (nx, ny, h) = (grid.nx(), grid.ny(), grid.lattice().h());
    let n = nx * ny;
    let cost = grid.as_slice();
    let mut t = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    for (k, t0) in point_source_init(grid, sources) {
        if t0 < t[k] {
            t[k] = t0;
            heap.push(HeapItem::new(t0, k));
        }
    }
    // (di, dj, length in units of h)
    let mut moves: Vec<(isize, isize, f64)> = vec![(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0)];
    let s2 = std::f64::consts::SQRT_2;
    moves.extend([(1, 1, s2), (1, -1, s2), (-1, 1, s2), (-1, -1, s2)]);
    if connectivity == Connectivity::Sixteen {
        let s5 = 5f64.sqrt();
        for (a, b) in [(1, 2), (2, 1)] {
            for (sa, sb) in [(1, 1), (1, -1), (-1, 1), (-1, -1)] {
                moves.push((sa * a, sb * b, s5));
            }
        }
    }
    let blocked = |i: isize, j: isize| -> bool { !passable(cost[j as usize * nx + i as usize]) };
    while let Some(item) = heap.pop() {
        let (tk, k) = (item.t(), item.idx as usize);
        if done[k] {
            continue;
        }
        done[k] = true;
        let (i, j) = ((k % nx) as isize, (k / nx) as isize);
        let ck = cost[k];
        for &(di, dj, len) in &moves {
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= nx as isize || b >= ny as isize {
                continue;
            }
            let kb = b as usize * nx + a as usize;
            if done[kb] || !passable(cost[kb]) {
                continue;
            }
            if di.abs() == 1 && dj.abs() == 1 {
                if blocked(i + di, j) && blocked(i, j + dj) {
                    continue;
                }
            } else if dj.abs() == 2 {
                if blocked(i, j + dj / 2) || blocked(i + di, j + dj / 2) {
                    continue;
                }
            } else if di.abs() == 2 && (blocked(i + di / 2, j) || blocked(i + di / 2, j + dj)) {
                continue;
            }
            let nt = tk + len * h * 0.5 * (ck + cost[kb]);
            if nt < t[kb] {
                t[kb] = nt;
                heap.push(HeapItem::new(nt, kb));
            }
        }
    }
    Grid::from_vec(*grid.lattice(), t)
}

/// Gradient of T at node (i, j): central differences, one-sided where a
/// neighbour is missing or unreachable, 0 along an axis with neither.
fn node_gradient(a: &Arrival, i: usize, j: usize) -> Option<Vec2> {
    let h = a.lattice().h();
    let t0 = a.at(i, j);
    if !t0.is_finite() {
        return None;
    }
    let d = |lo: Option<f64>, hi: Option<f64>| -> f64 {
        let lo = lo.filter(|v| v.is_finite());
        let hi = hi.filter(|v| v.is_finite());
        match (lo, hi) {
            (Some(a), Some(b)) => (b - a) / (2.0 * h),
            (Some(a), None) => (t0 - a) / h,
            (None, Some(b)) => (b - t0) / h,
            (None, None) => 0.0,
        }
    };
    let gx = d((i > 0).then(|| a.at(i - 1, j)), (i + 1 < a.nx()).then(|| a.at(i + 1, j)));
    let gy = d((j > 0).then(|| a.at(i, j - 1)), (j + 1 < a.ny()).then(|| a.at(i, j + 1)));
    Some(Vec2::new(gx, gy))
}

/// Gradient of T at `p`: bilinear interpolation of the node gradients.
pub fn gradient_at(a: &Arrival, p: Vec2) -> Option<Vec2> {
    let lattice: &Lattice = a.lattice();
    let corners = lattice.cell_weights(p)?;
    let mut g = Vec2::zeros();
    for (k, wgt) in corners {
        if wgt > 0.0 {
            let (i, j) = lattice.coords(k);
            g += wgt * node_gradient(a, i, j)?;
        }
    }
    Some(g)
}

/// Path of steepest descent on T from `from` to the source(s).
///
/// Midpoint (RK2) steps of length `step` (e.g. `h/4`; a non-positive or
/// non-finite `step` means `h/4`) along `−∇T`, with ∇T the bilinear
/// interpolation of node gradients from central differences (one-sided next
/// to unreachable or impassable nodes). A step is taken only if T decreases
/// and the new point and the step's midpoint have finite interpolated T and
/// finite interpolated cost in `cost` (when `cost` has the arrival's shape), so
/// no cell with an impassable corner is entered; otherwise the path moves
/// discretely: to the lowest-T corner of the current cell, and from a node to
/// its lowest-T neighbour (8 neighbours; a diagonal move needs both nodes
/// beside it reachable) — T on the nodes is strictly decreasing towards the
/// seeds, so this always progresses.
///
/// Stops, with `to` given, once within `2h` of `to` or once T falls to the
/// largest T of the corners of the cell containing `to`, and then appends `to`
/// itself (also if the descent stalls early). Without `to`, stops at the global
/// minimum of T or when no further decrease is possible. Returns the points
/// from `from` to the end; `None` if `from` is unreachable or outside the grid.
pub fn descend(arrival: &Arrival, cost: &CostGrid, from: Vec2, to: Option<Vec2>, step: f64) -> Option<Vec<Vec2>> {
    // T is INFINITY on impassable nodes already; the cost grid is checked too
    // (when it matches the arrival grid) in case T came from elsewhere.
    let same_grid = cost.nx() == arrival.nx() && cost.ny() == arrival.ny();
    let free = |q: Vec2| arrival.value_at(q).is_finite() && (!same_grid || cost_at(cost, q).is_finite());
    let lattice = arrival.lattice();
    let h = lattice.h();
    let step = if step.is_finite() && step > 0.0 { step } else { 0.25 * h };
    let mut tp = arrival.value_at(from);
    if !tp.is_finite() {
        return None;
    }
    let (nx, ny) = (arrival.nx(), arrival.ny());
    let t = arrival.as_slice();
    let t_floor = t.iter().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
    let t_stop = to.and_then(|q| {
        let corners = lattice.cell_weights(q)?;
        let m = corners.iter().map(|&(k, _)| t[k]).filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        m.is_finite().then_some(m)
    });
    let mut path = vec![from];
    let mut p = from;
    let max_iter = 50 * (nx + ny) * ((h / step).ceil() as usize).max(1) + 10_000;
    let dir = |q: Vec2| -> Option<Vec2> {
        let g = gradient_at(arrival, q)?;
        let n = g.norm();
        (n > 0.0 && n.is_finite()).then(|| -g / n)
    };
    for _ in 0..max_iter {
        if let Some(q) = to {
            if (p - q).norm() <= 2.0 * h || t_stop.is_some_and(|ts| tp <= ts) {
                break;
            }
        } else if tp <= t_floor {
            break;
        }
        // Continuous RK2 step.
        let cont = dir(p).and_then(|d1| {
            let mid = p + 0.5 * step * d1;
            let d2 = if arrival.value_at(mid).is_finite() { dir(mid).unwrap_or(d1) } else { d1 };
            let q = p + step * d2;
            let tq = arrival.value_at(q);
            (tq < tp && free(q) && free(0.5 * (p + q))).then_some((q, tq))
        });
        if let Some((q, tq)) = cont {
            p = q;
            tp = tq;
            path.push(p);
            continue;
        }
        match discrete_move(arrival, p, tp) {
            Some((q, tq)) => {
                p = q;
                tp = tq;
                path.push(p);
            }
            None => break,
        }
    }
    if let Some(q) = to {
        if path.last() != Some(&q) {
            path.push(q);
        }
    }
    Some(path)
}

/// One discrete descent move (see [`descend`]): `None` if no lower node.
fn discrete_move(a: &Arrival, p: Vec2, tp: f64) -> Option<(Vec2, f64)> {
    let lattice = a.lattice();
    let (nx, ny, h) = (lattice.nx(), lattice.ny(), lattice.h());
    let (ni, nj) = lattice.nearest_node(p)?;
    let node = lattice.node(ni, nj);
    if (p - node).norm() <= 1e-9 * h {
        // At a node: the lowest reachable 8-neighbour.
        let mut best: Option<(usize, usize, f64)> = None;
        for dj in -1isize..=1 {
            for di in -1isize..=1 {
                if di == 0 && dj == 0 {
                    continue;
                }
                let (i, j) = (ni as isize + di, nj as isize + dj);
                if i < 0 || j < 0 || i >= nx as isize || j >= ny as isize {
                    continue;
                }
                let (i, j) = (i as usize, j as usize);
                let t = a.at(i, j);
                if !t.is_finite() || t >= tp || best.is_some_and(|b| t >= b.2) {
                    continue;
                }
                if di != 0 && dj != 0 && !(a.at(i, nj).is_finite() && a.at(ni, j).is_finite()) {
                    continue;
                }
                best = Some((i, j, t));
            }
        }
        best.map(|(i, j, t)| (lattice.node(i, j), t))
    } else {
        // Inside a cell: its lowest reachable corner.
        let corners = lattice.cell_weights(p)?;
        let values = a.as_slice();
        let (k, t) = corners
            .iter()
            .map(|&(k, _)| (k, values[k]))
            .filter(|&(_, t)| t.is_finite())
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        (t <= tp).then(|| (lattice.node_at(k), t))
    }
}

/// `∫ f(q) ds` along the polyline `path`: every segment is cut into equal
/// pieces at most `max_piece` long and Simpson's rule applied to each piece
/// (the continuous cost, not a grid sum). A non-positive `max_piece` means one
/// piece per segment.
pub fn path_integral(path: &[Vec2], max_piece: f64, f: impl Fn(Vec2) -> f64) -> f64 {
    let mut total = 0.0;
    for seg in path.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let len = (b - a).norm();
        if len == 0.0 {
            continue;
        }
        let m = if max_piece > 0.0 { (len / max_piece).ceil().max(1.0) as usize } else { 1 };
        let piece = len / m as f64;
        let d = (b - a) / m as f64;
        let mut fa = f(a);
        for k in 0..m {
            let p0 = a + d * k as f64;
            let p1 = if k + 1 == m { b } else { a + d * (k + 1) as f64 };
            let fm = f(0.5 * (p0 + p1));
            let fb = f(p1);
            total += piece * (fa + 4.0 * fm + fb) / 6.0;
            fa = fb;
        }
    }
    total
}

/// Euclidean length of a polyline.
pub fn path_length(path: &[Vec2]) -> f64 {
    path.windows(2).map(|s| (s[1] - s[0]).norm()).sum()
}

/// Sensor strength of [`analytic_benchmark_case`].
const ANALYTIC_K: f64 = 10.0;

/// The analytic minimum-exposure case: one sensor at the origin with
/// `c(q) = K/|q|²`, `K = 10`, on `n × n` nodes over `[−2, 2] × [0.2, 4.2]`
/// (`h = 4/(n − 1)`; the sensor lies outside the grid). Between
/// `P = (−1, 1)` and `Q = (1, 1)` the minimal exposure is
/// `K·|P − Q|/(|P|·|Q|) = 10` (inversion `q ↦ q/|q|²` maps the metric `K/|q|²`
/// to `K` times the Euclidean one), along the circle through P, Q and the
/// sensor: the arc centred at (0, 1), radius 1, through (0, 2).
///
/// Returns `(grid, P, Q, analytic exposure)`. Panics if `n < 2`.
pub fn analytic_benchmark_case(n: usize) -> (CostGrid, Vec2, Vec2, f64) {
    assert!(n >= 2, "analytic_benchmark_case needs at least 2 nodes per side");
    let h = 4.0 / (n - 1) as f64;
    let grid = CostGrid::from_fn(Lattice::new(n, n, Vec2::new(-2.0, 0.2), h), |q| ANALYTIC_K / q.norm_squared());
    let p = Vec2::new(-1.0, 1.0);
    let q = Vec2::new(1.0, 1.0);
    let exact = ANALYTIC_K * (p - q).norm() / (p.norm() * q.norm());
    (grid, p, q, exact)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_grid(n: usize) -> CostGrid {
        let h = 1.0 / (n - 1) as f64;
        CostGrid::from_fn(Lattice::new(n, n, Vec2::zeros(), h), |_| 1.0)
    }

    fn max_rel_error_far(a: &Arrival, grid: &CostGrid, s: Vec2, rmin: f64) -> f64 {
        let mut worst: f64 = 0.0;
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                let d = (grid.lattice().node(i, j) - s).norm();
                if d > rmin {
                    worst = worst.max((a.at(i, j) - d).abs() / d);
                }
            }
        }
        worst
    }

    fn mean_rel_error_far(a: &Arrival, grid: &CostGrid, s: Vec2, rmin: f64) -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                let d = (grid.lattice().node(i, j) - s).norm();
                if d > rmin {
                    sum += (a.at(i, j) - d).abs() / d;
                    n += 1;
                }
            }
        }
        sum / n as f64
    }

    #[test]
    fn constant_cost_is_euclidean_distance() {
        let grid = unit_grid(401);
        let s = Vec2::new(0.3013, 0.4071);
        for order in [Order::First, Order::Second] {
            let a = fast_marching(&grid, &[s], order);
            let e = max_rel_error_far(&a, &grid, s, 0.1);
            println!("constant cost, {order:?}: max rel error (|x−s| > 0.1) = {e:.3e}");
            for rmin in [0.2, 0.4] {
                println!("    (|x−s| > {rmin}) = {:.3e}", max_rel_error_far(&a, &grid, s, rmin));
            }
            assert!(e < 0.005, "{order:?}: {e}");
        }
        // Dijkstra: the metrication error is up to 2.8 % (16) / 8.2 % (8) in the
        // worst directions; on average about 1 % / 3 %.
        let d16 = dijkstra(&grid, &[s], Connectivity::Sixteen);
        let (e16, m16) = (max_rel_error_far(&d16, &grid, s, 0.1), mean_rel_error_far(&d16, &grid, s, 0.1));
        println!("constant cost, Dijkstra-16: max rel error {e16:.3e}, mean {m16:.3e}");
        assert!(e16 < 0.03 && m16 < 0.015, "{e16} {m16}");
        let d8 = dijkstra(&grid, &[s], Connectivity::Eight);
        let (e8, m8) = (max_rel_error_far(&d8, &grid, s, 0.1), mean_rel_error_far(&d8, &grid, s, 0.1));
        println!("constant cost, Dijkstra-8: max rel error {e8:.3e}, mean {m8:.3e}");
        assert!(e16 < e8 && m16 < m8 && e8 < 0.09);

        let a = fast_marching(&grid, &[s], Order::Second);
        let from = Vec2::new(0.95, 0.9);
        let path = descend(&a, &grid, from, Some(s), grid.lattice().h() / 4.0).expect("reachable");
        assert_eq!(path[0], from);
        assert_eq!(*path.last().unwrap(), s);
        let len = path_length(&path);
        let straight = (from - s).norm();
        println!("constant cost path: length {len:.6} vs straight {straight:.6}");
        assert!((len - straight).abs() / straight < 0.005, "{len} vs {straight}");
        let ex = path_integral(&path, grid.lattice().h(), |_| 1.0);
        assert!((ex - len).abs() < 1e-12 * len);
        // Average of T at the far point.
        assert!((a.value_at(from) - straight).abs() / straight < 0.005);
    }

    #[test]
    fn path_integral_simpson_and_length() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(3.0, 4.0), Vec2::new(3.0, 4.0), Vec2::new(3.0, 6.0)];
        assert!((path_length(&path) - 7.0).abs() < 1e-12);
        // Simpson is exact for cubics along each segment.
        let f = |q: Vec2| q.x * q.x * q.x + q.y;
        let v = path_integral(&path, 10.0, f);
        // Segment 1: q = t(3,4), t∈[0,1], ds = 5 dt: ∫ (27t³ + 4t)·5 dt = 5(27/4 + 2).
        // Segment 2: x = 3, y from 4 to 6: ∫ (27 + y) dy = 54 + 10.
        let exact = 5.0 * (27.0 / 4.0 + 2.0) + 64.0;
        assert!((v - exact).abs() < 1e-9, "{v} vs {exact}");
        assert!((path_integral(&path, 0.01, f) - exact).abs() < 1e-9);
        assert_eq!(path_integral(&path[..1], 0.1, f), 0.0);
    }

    #[test]
    fn wall_with_gap_forces_path_through_gap() {
        let n = 201;
        let h = 1.0 / (n - 1) as f64;
        let in_wall = |q: Vec2| (0.5..=0.52).contains(&q.x) && !(0.75..=0.85).contains(&q.y);
        let grid =
            CostGrid::from_fn(Lattice::new(n, n, Vec2::zeros(), h), |q| if in_wall(q) { f64::INFINITY } else { 1.0 });
        let s = Vec2::new(0.2, 0.3);
        let target = Vec2::new(0.8, 0.3);
        // Shortest path hugs the gap's lower corners.
        let c1 = Vec2::new(0.5 - 0.5 * h, 0.75);
        let c2 = Vec2::new(0.52 + 0.5 * h, 0.75);
        let around = (c1 - s).norm() + (c2 - c1).norm() + (target - c2).norm();
        for order in [Order::First, Order::Second] {
            let a = fast_marching(&grid, &[s], order);
            for (k, &c) in grid.as_slice().iter().enumerate() {
                if c.is_infinite() {
                    assert!(a.as_slice()[k].is_infinite());
                }
            }
            let tt = a.value_at(target);
            println!("wall {order:?}: T(target) = {tt:.5}, around = {around:.5}, straight = 0.6");
            assert!(tt > 0.6 * 1.5);
            assert!((tt - around).abs() / around < 0.02, "{tt} vs {around}");
            let path = descend(&a, &grid, target, Some(s), h / 4.0).expect("reachable");
            assert_eq!(*path.last().unwrap(), s);
            let mut through_gap = false;
            for seg in path.windows(2) {
                for k in 0..=8 {
                    let q = seg[0] + (seg[1] - seg[0]) * (k as f64 / 8.0);
                    let (i, j) = grid.lattice().nearest_node(q).unwrap();
                    assert!(grid.at(i, j).is_finite(), "path enters a masked node at {q:?}");
                }
                if (0.5..=0.52).contains(&seg[0].x) {
                    assert!((0.75..=0.85).contains(&seg[0].y));
                    through_gap = true;
                }
            }
            assert!(through_gap);
            let len = path_length(&path);
            assert!(len >= around * (1.0 - 1e-3) && len < around * 1.02, "{len} vs {around}");
            let d16 = dijkstra(&grid, &[s], Connectivity::Sixteen).value_at(target);
            assert!((d16 - around).abs() / around < 0.03, "{d16} vs {around}");
        }
    }

    #[test]
    fn several_sources_take_the_minimum() {
        let grid = unit_grid(201);
        // Close enough for the initialised disks (32h) to overlap.
        let srcs = [Vec2::new(0.3, 0.5), Vec2::new(0.37, 0.52), Vec2::new(0.8, 0.2)];
        let a = fast_marching(&grid, &srcs, Order::Second);
        let mut worst: f64 = 0.0;
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                let x = grid.lattice().node(i, j);
                let d = srcs.iter().map(|s| (x - s).norm()).fold(f64::INFINITY, f64::min);
                worst = worst.max((a.at(i, j) - d).abs() / d.max(0.05));
            }
        }
        assert!(worst < 0.01, "{worst}");
    }

    /// Exposure along the optimal arc, numerically: checks the closed form.
    #[test]
    fn analytic_formula_checks_out() {
        let (grid, p, q, exact) = analytic_benchmark_case(3);
        assert!((exact - 10.0).abs() < 1e-12);
        let c = |x: Vec2| ANALYTIC_K / x.norm_squared();
        let arc: Vec<Vec2> = (0..=20_000)
            .map(|k| {
                let th = std::f64::consts::PI * (1.0 - k as f64 / 20_000.0);
                Vec2::new(th.cos(), 1.0 + th.sin())
            })
            .collect();
        assert!((arc[0] - p).norm() < 1e-12 && (arc[20_000] - q).norm() < 1e-12);
        let on_arc = path_integral(&arc, 1e-3, c);
        assert!((on_arc - exact).abs() < 1e-6, "{on_arc}");
        // The straight segment is worse (K·π/2), and so are other circles through P, Q.
        let straight = path_integral(&[p, q], 1e-4, c);
        assert!((straight - ANALYTIC_K * std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        for yc in [0.5f64, 1.5, 2.0] {
            let r = (1.0 + (yc - 1.0) * (yc - 1.0)).sqrt();
            let a0 = (1.0 - yc).atan2(-1.0);
            let a1 = (1.0 - yc).atan2(1.0);
            // Go over the top: from a0 decreasing to a1 through π/2.
            let (a0, a1) = if a0 < a1 { (a0 + 2.0 * std::f64::consts::PI, a1) } else { (a0, a1) };
            let pts: Vec<Vec2> = (0..=4000)
                .map(|k| {
                    let th = a0 + (a1 - a0) * k as f64 / 4000.0;
                    Vec2::new(r * th.cos(), yc + r * th.sin())
                })
                .collect();
            assert!(path_integral(&pts, 1e-3, c) > exact + 1e-3);
        }
        // The arc lies inside the benchmark domain.
        let lo = grid.lattice().origin();
        let hi = grid.lattice().node(grid.nx() - 1, grid.ny() - 1);
        assert!(arc.iter().all(|x| x.x > lo.x && x.y > lo.y && x.x < hi.x && x.y < hi.y));
    }

    #[test]
    fn analytic_convergence_first_vs_second_order() {
        let sizes = [125usize, 250, 500, 1000, 2000];
        let c = |x: Vec2| ANALYTIC_K / x.norm_squared();
        for order in [Order::First, Order::Second] {
            let mut errs = Vec::new();
            println!("analytic case, {order:?} order: n, T(Q), rel error, observed order");
            for &n in &sizes {
                let (grid, p, q, exact) = analytic_benchmark_case(n);
                let a = fast_marching(&grid, &[p], order);
                let tq = a.value_at(q);
                let e = (tq - exact).abs() / exact;
                let ord = errs.last().map(|&prev: &f64| (prev / e).log2());
                println!("  {n:5}  {tq:.6}  {e:.3e}  {}", ord.map_or("-".to_string(), |o| format!("{o:.2}")));
                errs.push(e);
                if n == 1000 {
                    assert!(e < 0.01, "{order:?} at n=1000: {e}");
                    let path = descend(&a, &grid, q, Some(p), grid.lattice().h() / 4.0).expect("reachable");
                    let ex = path_integral(&path, grid.lattice().h(), c);
                    let top = path.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
                    println!(
                        "    descended path: exposure {ex:.6} (rel {:.3e}), top y = {top:.4}",
                        (ex - exact) / exact
                    );
                    assert!((ex - exact).abs() / exact < 0.01, "{ex}");
                    assert!(ex >= exact * (1.0 - 1e-4), "path beats the optimum: {ex}");
                    assert!((top - 2.0).abs() < 0.02, "{top}");
                }
            }
            for w in errs.windows(2) {
                assert!(w[1] < w[0], "{order:?}: error does not fall with refinement: {errs:?}");
            }
        }
    }

    #[test]
    fn dijkstra_vs_fmm_on_analytic_case() {
        let (grid, p, q, exact) = analytic_benchmark_case(500);
        let rel = |a: &Arrival| (a.value_at(q) - exact) / exact;
        let e8 = rel(&dijkstra(&grid, &[p], Connectivity::Eight));
        let e16 = rel(&dijkstra(&grid, &[p], Connectivity::Sixteen));
        let e1 = rel(&fast_marching(&grid, &[p], Order::First));
        let e2 = rel(&fast_marching(&grid, &[p], Order::Second));
        println!("n=500 rel errors: Dijkstra-8 {e8:.3e}, Dijkstra-16 {e16:.3e}, FMM-1 {e1:.3e}, FMM-2 {e2:.3e}");
        for e in [e8, e16, e1, e2] {
            assert!(e.abs() < 0.05);
        }
        assert!(e8 > 0.0 && e16 > 0.0, "graph paths cannot beat the continuum optimum");
        assert!(e16 < e8);
        assert!(e2.abs() < e16);
    }

    #[test]
    fn edge_cases() {
        // Source on an impassable node: ignored, everything unreachable.
        let mut grid = unit_grid(21);
        *grid.get_mut(10, 10) = f64::INFINITY;
        let s = grid.lattice().node(10, 10);
        for order in [Order::First, Order::Second] {
            assert!(fast_marching(&grid, &[s], order).as_slice().iter().all(|t| t.is_infinite()));
        }
        assert!(dijkstra(&grid, &[s], Connectivity::Sixteen).as_slice().iter().all(|t| t.is_infinite()));
        // No sources / sources outside the grid.
        assert!(fast_marching(&grid, &[], Order::Second).as_slice().iter().all(|t| t.is_infinite()));
        assert!(
            fast_marching(&grid, &[Vec2::new(-1.0, 0.5)], Order::Second).as_slice().iter().all(|t| t.is_infinite())
        );
        let a = fast_marching(&grid, &[Vec2::new(0.1, 0.1)], Order::Second);
        assert!(descend(&a, &grid, s, None, 0.0).is_none());
        assert!(descend(&a, &grid, Vec2::new(2.0, 0.0), None, 0.0).is_none());

        // An enclosed region stays unreachable.
        let n = 41;
        let h = 1.0 / (n - 1) as f64;
        let ring = |i: usize, j: usize| {
            (10..=30).contains(&i) && (10..=30).contains(&j) && (i == 10 || i == 30 || j == 10 || j == 30)
        };
        let mut grid = unit_grid(n);
        for j in 0..n {
            for i in 0..n {
                if ring(i, j) {
                    *grid.get_mut(i, j) = f64::INFINITY;
                }
            }
        }
        let seeds: Vec<(usize, usize, f64)> = (0..n).map(|j| (0, j, 0.0)).collect();
        for a in [
            fast_marching(&grid, &[Vec2::new(0.05, 0.05)], Order::Second),
            fast_marching_from_nodes(&grid, &seeds, Order::First),
            dijkstra(&grid, &[Vec2::new(0.05, 0.05)], Connectivity::Eight),
        ] {
            for j in 0..n {
                for i in 0..n {
                    let inside = (11..30).contains(&i) && (11..30).contains(&j);
                    let t = a.at(i, j);
                    assert_eq!(t.is_infinite(), inside || ring(i, j), "({i}, {j}): {t}");
                }
            }
        }
        // From the west edge with constant cost, T = x exactly (first order) away from the ring.
        let a = fast_marching_from_nodes(&grid, &seeds, Order::First);
        for i in 0..n {
            assert!((a.at(i, 2) - i as f64 * h).abs() < 1e-12);
        }
        let path = descend(&a, &grid, Vec2::new(0.9, 0.5), None, h / 4.0).unwrap();
        let end = *path.last().unwrap();
        assert!(end.x.abs() < 1e-9, "{end:?}");
        assert!(path.iter().all(|q| a.value_at(*q).is_finite()));

        // Degenerate shapes.
        for (nx, ny) in [(1, 30), (30, 1), (1, 1), (2, 1)] {
            let grid = CostGrid::from_fn(Lattice::new(nx, ny, Vec2::zeros(), 0.1), |_| 2.0);
            let s = Vec2::zeros();
            for order in [Order::First, Order::Second] {
                let a = fast_marching(&grid, &[s], order);
                for j in 0..ny {
                    for i in 0..nx {
                        let d = (grid.lattice().node(i, j) - s).norm();
                        assert!((a.at(i, j) - 2.0 * d).abs() < 1e-9);
                    }
                }
                let far = grid.lattice().node(nx - 1, ny - 1);
                let path = descend(&a, &grid, far, Some(s), 0.025).unwrap();
                assert_eq!(*path.last().unwrap(), s);
                let _ = descend(&a, &grid, far, None, 0.025).unwrap();
                let b = fast_marching_from_nodes(&grid, &[(0, 0, 1.0)], order);
                assert!((b.at(nx - 1, ny - 1) - (1.0 + 2.0 * (far - s).norm())).abs() < 1e-9);
            }
            let d = dijkstra(&grid, &[s], Connectivity::Sixteen);
            assert!(
                (d.value_at(grid.lattice().node(nx - 1, ny - 1)) - 2.0 * grid.lattice().node(nx - 1, ny - 1).norm())
                    .abs()
                    < 1e-9
            );
        }
        let empty = CostGrid::from_vec(Lattice::new(0, 0, Vec2::zeros(), 1.0), vec![]);
        assert!(fast_marching(&empty, &[Vec2::zeros()], Order::Second).as_slice().is_empty());
        assert!(dijkstra(&empty, &[Vec2::zeros()], Connectivity::Eight).as_slice().is_empty());
    }

    /// The marcher holds values ≥ 0 only: seeds below 0 are marched shifted and
    /// come back shifted, the same field as the seeds made non-negative.
    #[test]
    fn negative_seed_values_shift_the_whole_field() {
        let grid = unit_grid(41);
        for order in [Order::First, Order::Second] {
            let seeds =
                |t0: f64| -> Vec<(usize, usize, f64)> { (0..41).map(|j| (0, j, t0 + 0.01 * j as f64)).collect() };
            let shifted = fast_marching_from_nodes(&grid, &seeds(-5.0), order);
            let plain = fast_marching_from_nodes(&grid, &seeds(0.0), order);
            for (a, b) in shifted.as_slice().iter().zip(plain.as_slice()) {
                assert!((a - (b - 5.0)).abs() < 1e-12, "{order:?}: {a} against {b} - 5");
            }
            assert_eq!(shifted.at(0, 0), -5.0);
        }
        // A seed of −0.0 is a seed of 0 (the marcher keeps a node's state in its value's sign).
        let a = fast_marching_from_nodes(&grid, &[(20, 20, -0.0)], Order::Second);
        let b = fast_marching_from_nodes(&grid, &[(20, 20, 0.0)], Order::Second);
        assert_eq!(a.as_slice(), b.as_slice());
        assert!(a.as_slice().iter().all(|t| t.is_finite()));
    }

    /// Timing of the eikonal solve against scikit-fmm (scripts/bench_skfmm.py):
    /// `cargo test -p silentrun --release --lib optimal::fmm::tests::bench_2048 -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn bench_2048() {
        let (grid, p, q, exact) = analytic_benchmark_case(2048);
        for order in [Order::First, Order::Second] {
            let mut best = f64::INFINITY;
            let mut tq = 0.0;
            for _ in 0..3 {
                let t0 = std::time::Instant::now();
                let a = fast_marching(&grid, &[p], order);
                best = best.min(t0.elapsed().as_secs_f64());
                tq = a.value_at(q);
            }
            println!(
                "{{\"solver\": \"silentrun-fmm\", \"order\": \"{order:?}\", \"n\": 2048, \"best_s\": {best:.4}, \"T_Q\": {tq:.8}, \"rel_error\": {:.4e}}}",
                (tq - exact).abs() / exact
            );
        }
    }
}
