//! Globally optimal paths through a **time-dependent** cost field at constant
//! speed: the reference for mobile sensor networks.
//!
//! # Problem
//!
//! A vehicle moves at constant ground speed `v` (it can neither stop nor wait)
//! from `start` to `goal`, leaving at `t0` and arriving at any time
//! `≤ t_max`. A path `q(s)` parametrised by arc length is flown at
//! `t(s) = t0 + s/v`; its cost is
//!
//! ```text
//! J = ∫ c(q(s), t0 + s/v) ds  [+ ∫ w_p·‖v·τ(s) − υ(q(s), t(s))‖² / v ds]
//! ```
//!
//! with `c ≥ 0` a cost per unit length (e.g. `w·E_tot(q, t)` from moving
//! sensors), `τ` the unit direction and `υ` an optional current field (the
//! power term `w_p·‖q̇ − υ‖²` per unit time, rewritten per unit length). Blocked
//! points (obstacles) must be avoided. The only way to spend time is to fly a
//! longer path.
//!
//! # Discretisation
//!
//! * **Space:** the nodes of a regular grid of spacing `h`; moves go to the 16
//!   neighbours (4 axial, 4 diagonal, 8 knight moves) along straight segments
//!   of exact length `ℓ ∈ {h, √2·h, √5·h}`. A move is allowed when both nodes
//!   and the segment midpoint are not blocked. `start` and `goal` may lie off
//!   the nodes: `start` is joined to its nearest non-blocked node (whose
//!   connecting segment's midpoint is free) by a straight segment; the path
//!   ends at any node within `goal_tolerance` of `goal`, or at the node nearest
//!   to the goal followed by a straight segment to the goal itself.
//! * **Time:** labels carry the *exact* time `t0 + (path length)/v`; nothing
//!   is rounded. Time slots of `Δt = h/(v·m)` (`m = time_refinement`) are only
//!   used to order the label-setting dynamic programme (every move lasts at
//!   least `h/v = m·Δt`, so processing slots in increasing order settles every
//!   label before it is expanded) and to merge labels: of several labels that
//!   reach the same node within the same slot, only the cheapest is kept (with
//!   its own exact time).
//! * **Quadrature:** each segment's cost is Simpson's rule on the integrand at
//!   the two ends and the midpoint, at the times the vehicle passes them.
//!
//! The result is the global minimum over all graph paths modulo the slot
//! merge, found by a label-setting sweep in time order; nothing is local.
//!
//! # Discretisation error
//!
//! The returned path is itself a feasible continuous path (constant speed,
//! exact times, obstacle-free at nodes and midpoints), so its continuous cost
//! is at least the continuous optimum `J*`; the reported [`SpaceTimePath::cost`]
//! differs from that continuous cost only by the Simpson error
//! `Σ ℓ⁵/2880·|f⁗|` (`f(s) = c(q(s), t(s))` along each segment; recompute it
//! with [`timed_path_cost`]). From above, a graph path can follow any
//! continuous path with a length ratio of at most
//! [`MAX_LENGTH_RATIO`] `= sec(½·atan ½) = √(2√5/(√5+2)) ≈ 1.02749` (the worst
//! direction bisects an axial and a knight move; the mean over directions is
//! about 1.014), plus at most `h/√2` for each off-node end connection. For a
//! static field with `c` Lipschitz this gives
//!
//! ```text
//! J* − ε_Simpson ≤ J_h ≤ 1.0275·J* + O(h)
//! ```
//!
//! The metrication part (≤ 2.75 %, typically ≈ 1 % on curved optimal paths)
//! does not vanish as `h → 0` with a fixed neighbourhood: refining converges
//! to the optimum of the 16-neighbour metric. In a time-dependent field the
//! longer graph path also arrives slightly later, and the slot merge can lose
//! at most what a time shift of `Δt = h/(v·m)` costs downstream; both are
//! `O(h)` for fields smooth in time (with a moving sensor and a binding
//! `t_max` the merge loss measured ≈ 0.1 % at `m = 4`, vanishing as `m`
//! grows). [`refine_path`] polishes the graph optimum on the continuous field
//! and removes most of the metrication error (fixed-sensor test: 0.76 % →
//! 0.10 % at h = 0.1, 0.011 % at h = 0.025). The tests report the
//! convergence tables.
//!
//! # Complexity
//!
//! Labels: at most (nodes) × (slots), slots `= (t_max − t0)/Δt`; in practice
//! far fewer, since a label at `q` and time `t` is dropped unless
//! `t + (|q − goal| − goal_tolerance)/v ≤ t_max` (the reachable set is the
//! ellipse with foci start and goal) and unless its cost is below the best
//! goal cost found so far (costs are non-negative). Each label costs one
//! evaluation of the integrand at its node plus two per outgoing move. The
//! moves allowed (obstacle tests at nodes and midpoints) are worked out only
//! for the nodes of that ellipse, the only ones that can hold a label. Labels
//! of one slot are expanded in parallel (rayon), cheapest first, each
//! candidate dropped before its samples once it cannot be cheaper than one
//! already made for its node and slot (by any thread); the merge keeps the
//! cheapest candidate of each node and slot, and of equal costs the one of
//! the earlier label, so the result does not depend on the number of threads
//! or on which thread goes first.

use crate::geometry::{Lattice, Vec2};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Recommended [`SpaceTimeProblem::time_refinement`]: 4 slots per `h/v`.
pub const DEFAULT_TIME_REFINEMENT: usize = 4;

/// Worst-case ratio between the shortest 16-neighbour grid path and the
/// straight segment between two nodes: `sec(½·atan ½) = √(2√5/(√5+2))`.
pub const MAX_LENGTH_RATIO: f64 = 1.027_486_296_746_015_7;

/// Times along a refined path are sums of lengths over the speed: a shifted
/// tail's times differ from its shift by rounding, far below this (s).
const SHIFT_PAD_S: f64 = 1e-6;

/// A time-dependent minimum-cost path problem at constant speed.
pub struct SpaceTimeProblem<'a> {
    /// The grid's nodes: at least 2 × 2, square cells of spacing `h > 0`
    /// metres (node (i, j) at `origin + (i·h, j·h)`); usually
    /// [`Lattice::covering`] S, with the nodes outside S blocked.
    pub lattice: Lattice,
    /// Obstacle predicate: `true` where a point is blocked. Evaluated at the
    /// nodes and at the midpoint of every move.
    pub blocked: &'a (dyn Fn(Vec2) -> bool + Sync),
    /// Cost `c(q, t)` per unit length, `≥ 0` (an infinite or NaN value makes
    /// the segment impassable).
    pub cost: &'a (dyn Fn(Vec2, f64) -> f64 + Sync),
    /// Optional power term `w_p·‖q̇ − υ(q, t)‖²` per unit time.
    pub power: Option<PowerTerm<'a>>,
    /// Optional floor of the cost: `floor(q, ta, tb)` is at most `c(q, t)`
    /// for every `t` in `[ta, tb]`. With it the solver bounds the cost still
    /// to pay from every node (a search backwards from the goal over the
    /// floors, each point taken over the times a path can pass it) and drops
    /// the labels that cannot finish below the bound or the best goal cost
    /// found: the same path, from fewer labels.
    pub cost_floor: Option<&'a (dyn Fn(Vec2, f64, f64) -> f64 + Sync)>,
    /// Constant ground speed `v`, m/s (> 0).
    pub speed: f64,
    /// Departure time, s.
    pub t0: f64,
    /// Latest arrival time, s (≥ `t0`).
    pub t_max: f64,
    /// Start position.
    pub start: Vec2,
    /// Goal position.
    pub goal: Vec2,
    /// The goal counts as reached at any node within this distance (≥ 0).
    pub goal_tolerance: f64,
    /// Time slots per `h/v` (`m ≥ 1`); [`DEFAULT_TIME_REFINEMENT`] is the
    /// recommended value. Larger values merge fewer labels (more accurate in
    /// time, more labels).
    pub time_refinement: usize,
}

/// The power term `w_p·‖q̇ − υ(q, t)‖²` per unit time.
pub struct PowerTerm<'a> {
    /// Weight `w_p` (≥ 0).
    pub weight: f64,
    /// Current field `υ(q, t)`, m/s.
    pub current: &'a (dyn Fn(Vec2, f64) -> Vec2 + Sync),
}

/// An optimal timed path.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SpaceTimePath {
    /// `(t, q)` from the start to the goal; serialised as `{t_s, x_m, y_m}` objects.
    #[serde(serialize_with = "serialize_points", deserialize_with = "deserialize_points")]
    #[schemars(with = "Vec<TimedPoint>")]
    pub points: Vec<(f64, Vec2)>,
    /// Cost on the discretisation (Simpson's rule on every segment, including
    /// the power term when present).
    pub cost: f64,
    /// Arrival time at the end of the path, s.
    pub arrival_time: f64,
    /// Path length, metres (`= speed · (arrival_time − t0)`).
    pub length: f64,
    /// Number of labels (node, time-slot states) expanded.
    pub nodes_expanded: usize,
}

/// A point of a path as optimal.json writes it.
#[derive(serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TimedPoint {
    /// Time, s.
    pub t_s: f64,
    /// East, m (S's coordinates).
    pub x_m: f64,
    /// North, m.
    pub y_m: f64,
}

fn serialize_points<S: serde::Serializer>(points: &[(f64, Vec2)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(points.len()))?;
    for (t, q) in points {
        seq.serialize_element(&TimedPoint { t_s: *t, x_m: q.x, y_m: q.y })?;
    }
    seq.end()
}

fn deserialize_points<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<(f64, Vec2)>, D::Error> {
    let points: Vec<TimedPoint> = serde::Deserialize::deserialize(d)?;
    Ok(points.into_iter().map(|p| (p.t_s, Vec2::new(p.x_m, p.y_m))).collect())
}

/// Why [`solve`] found no path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceTimeError {
    /// A parameter is out of range.
    #[error("invalid space-time problem: {0}")]
    InvalidParameters(String),
    /// The start lies outside the grid.
    #[error("start ({x}, {y}) lies outside the grid")]
    StartOutsideGrid {
        /// Start x.
        x: f64,
        /// Start y.
        y: f64,
    },
    /// The goal lies outside the grid.
    #[error("goal ({x}, {y}) lies outside the grid")]
    GoalOutsideGrid {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
    },
    /// The start is blocked, or no free node can be joined to it.
    #[error("start ({x}, {y}) is blocked or cannot be joined to a free node")]
    StartBlocked {
        /// Start x.
        x: f64,
        /// Start y.
        y: f64,
    },
    /// The goal is blocked, or no free node can be joined to it.
    #[error("goal ({x}, {y}) is blocked or cannot be joined to a free node")]
    GoalBlocked {
        /// Goal x.
        x: f64,
        /// Goal y.
        y: f64,
    },
    /// No grid path reaches the goal by `t_max`.
    #[error(
        "no path reaches the goal within t_max: the straight line alone takes {straight_line_time:.1} s \
         against a horizon of {horizon:.1} s (obstacles or the 16-neighbour detour may make it longer)"
    )]
    NoPathWithinHorizon {
        /// Straight-line flight time to within `goal_tolerance` of the goal, s.
        straight_line_time: f64,
        /// `t_max − t0`, s.
        horizon: f64,
    },
}

/// The 16 moves (di, dj).
const MOVES: [(i32, i32); 16] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
    (1, -2),
    (2, -1),
];

const NONE: u32 = u32::MAX;

/// The integrand per unit length: cost plus optional power term.
struct Field<'p, 'a> {
    cost: &'p (dyn Fn(Vec2, f64) -> f64 + Sync),
    power: Option<&'p PowerTerm<'a>>,
    speed: f64,
}

impl Field<'_, '_> {
    /// Cost and current (zero without a power term) at `(q, t)`.
    #[inline]
    fn sample(&self, q: Vec2, t: f64) -> (f64, Vec2) {
        let c = (self.cost)(q, t);
        let u = match self.power {
            Some(p) => (p.current)(q, t),
            None => Vec2::zeros(),
        };
        (c, u)
    }

    /// Integrand per unit length from a sample, flying along unit `tau`.
    #[inline]
    fn integrand(&self, sample: (f64, Vec2), tau: Vec2) -> f64 {
        match self.power {
            Some(p) => sample.0 + p.weight * (tau * self.speed - sample.1).norm_squared() / self.speed,
            None => sample.0,
        }
    }

    /// Simpson cost of the segment `a → b` flown from time `ta`.
    fn segment(&self, a: Vec2, ta: f64, b: Vec2) -> f64 {
        let l = (b - a).norm();
        if l == 0.0 {
            return 0.0;
        }
        let tau = (b - a) / l;
        let dt = l / self.speed;
        let f0 = self.integrand(self.sample(a, ta), tau);
        let fm = self.integrand(self.sample((a + b) * 0.5, ta + 0.5 * dt), tau);
        let f1 = self.integrand(self.sample(b, ta + dt), tau);
        l / 6.0 * (f0 + 4.0 * fm + f1)
    }
}

/// One of the 16 moves, with what every expansion along it needs.
struct Move {
    /// Index offset of its end node.
    node_offset: isize,
    /// Index offset of its midpoint on the half-spacing lattice of the floors
    /// (its end node's is twice that).
    mid_on_half: isize,
    /// Its displacement, m.
    offset: Vec2,
    /// Its unit direction.
    tau: Vec2,
    /// Its length over the speed, s.
    duration: f64,
    /// Half its length over the speed, s: when the vehicle passes the midpoint.
    half_duration: f64,
    /// Simpson's weight: its length over 6, m.
    simpson: f64,
    /// Which of the three lengths (h, √2·h, √5·h) it has: moves of one length last
    /// the same time to the bit, so a label's arrival times and slots are taken per length.
    length_class: usize,
}

/// The first move of each length class in [`MOVES`] (axial, diagonal, knight).
const CLASS_FIRST: [usize; 3] = [0, 4, 8];

/// A label waiting in a time slot.
#[derive(Clone, Copy, Debug)]
struct Label {
    node: u32,
    /// Arena index of the predecessor, or [`NONE`].
    parent: u32,
    time: f64,
    cost: f64,
    /// The field sampled at `node` and `time` when `sampled`: the end sample
    /// of the move that made the label, which is the start sample of every
    /// move out of it (the same point at the same exact time, so it is not
    /// evaluated again).
    sample: (f64, Vec2),
    /// Whether `sample` holds: the move's end point is the node's position
    /// bit for bit (always so when the nodes' coordinates are exact, as on
    /// S's grids at whole-metre spacings; otherwise the node is sampled when
    /// the label is expanded, as if nothing were kept).
    sampled: bool,
    /// The ring position of its slot, for a candidate on its way to the merge of
    /// the slot that made it (worked out once, when it is made).
    ring_slot: u32,
}

/// One node in one slot of the ring: the position of the label waiting there
/// in the slot's list, and the least cost of that label and of every candidate
/// made for the node and slot since, as the bits of the f64 (costs are
/// non-negative, and the bits of non-negative floats order as the floats do).
/// The candidates of a slot are made side by side, and each lowers it as it
/// is made, so that a candidate costlier than one already made for the same
/// place is dropped before its samples are taken, whichever thread made the
/// other one.
#[derive(Debug)]
struct Waiting {
    /// Position in the slot's list, or [`NONE`].
    pos: u32,
    /// The least cost made for this node and slot (∞ when none).
    lowest: AtomicU64,
}

impl Waiting {
    /// Nothing waits there.
    fn none() -> Self {
        Self { pos: NONE, lowest: AtomicU64::new(f64::INFINITY.to_bits()) }
    }

    /// The least cost made for this node and slot so far (a value another thread lowers at
    /// the same time can be missed: it is only ever higher than the least, never lower).
    #[inline]
    fn lowest(&self) -> f64 {
        f64::from_bits(self.lowest.load(Ordering::Relaxed))
    }

    /// Counts a candidate of cost `c` (≥ 0, not NaN) made for this node and slot.
    #[inline]
    fn lower(&self, c: f64) {
        self.lowest.fetch_min(c.to_bits(), Ordering::Relaxed);
    }
}

impl Clone for Waiting {
    fn clone(&self) -> Self {
        Self { pos: self.pos, lowest: AtomicU64::new(self.lowest.load(Ordering::Relaxed)) }
    }
}

/// A settled label, kept for path reconstruction.
#[derive(Clone, Copy, Debug)]
struct Settled {
    node: u32,
    parent: u32,
    time: f64,
}

/// How the best path found so far ends.
#[derive(Clone, Copy, Debug)]
struct Best {
    cost: f64,
    time: f64,
    /// Arena index of the last node.
    last: u32,
    /// Whether a final segment to the goal follows the last node.
    segment: bool,
}

fn validate(p: &SpaceTimeProblem<'_>) -> Result<(), SpaceTimeError> {
    let bad = |m: &str| Err(SpaceTimeError::InvalidParameters(m.to_string()));
    let l = &p.lattice;
    if l.nx() < 2 || l.ny() < 2 {
        return bad("the grid needs at least 2 × 2 nodes");
    }
    if l.nx().checked_mul(l.ny()).is_none_or(|n| n >= NONE as usize) {
        return bad("too many grid nodes");
    }
    if !(l.dx().is_finite() && l.dx() > 0.0) {
        return bad("h must be finite and positive");
    }
    if !l.is_square() {
        return bad("the grid's cells must be square (dx = dy)");
    }
    let origin = l.origin();
    if !(origin.x.is_finite() && origin.y.is_finite()) {
        return bad("origin must be finite");
    }
    if !(p.speed.is_finite() && p.speed > 0.0) {
        return bad("speed must be finite and positive");
    }
    if !(p.t0.is_finite() && p.t_max.is_finite() && p.t_max >= p.t0) {
        return bad("t0 and t_max must be finite with t_max ≥ t0");
    }
    if !(p.goal_tolerance.is_finite() && p.goal_tolerance >= 0.0) {
        return bad("goal_tolerance must be finite and non-negative");
    }
    if p.time_refinement == 0 || p.time_refinement > 1024 {
        return bad("time_refinement must be in 1..=1024");
    }
    if let Some(pw) = &p.power
        && !(pw.weight.is_finite() && pw.weight >= 0.0)
    {
        return bad("power weight must be finite and non-negative");
    }
    let slots = (p.t_max - p.t0) * p.speed * p.time_refinement as f64 / l.h();
    if slots > 1e12 {
        return bad("too many time slots ((t_max − t0)·v·m/h > 1e12)");
    }
    for q in [p.start, p.goal] {
        if !(q.x.is_finite() && q.y.is_finite()) {
            return bad("start and goal must be finite");
        }
    }
    Ok(())
}

/// The nearest free node to `q` whose connecting segment has a free midpoint
/// (ties: lowest index).
fn nearest_free(grid: &Lattice, free: &[bool], blocked: &(dyn Fn(Vec2) -> bool + Sync), q: Vec2) -> Option<usize> {
    let by_distance = |k: usize| ((grid.node_at(k) - q).norm_squared(), k);
    let order = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let ok = |k: usize| {
        let p = grid.node_at(k);
        (p - q).norm() <= 1e-12 * grid.h() || !blocked((p + q) * 0.5)
    };
    // The nearest free node almost always does: the full ordering only when it does not.
    let first = (0..free.len()).filter(|&k| free[k]).map(by_distance).min_by(order)?;
    if ok(first.1) {
        return Some(first.1);
    }
    let mut cands: Vec<(f64, usize)> = (0..free.len()).filter(|&k| free[k]).map(by_distance).collect();
    cands.sort_unstable_by(order);
    cands.into_iter().map(|c| c.1).find(|&k| ok(k))
}

/// How much of the floor's cost-to-go a label is charged when it is pruned:
/// a hair under all of it, so that rounding (the floors and the labels sum
/// their terms in different orders) never drops a label of the optimum.
const FLOOR_SHARE: f64 = 1.0 - 1e-9;

/// A lower bound on the cost still to pay from every node to the goal: the
/// least sum, over the grid's moves (those `moves` allows) to a goal node
/// (`at_goal`, or `goal_node`, which ends with a segment of cost ≥ 0), of each
/// move's Simpson rule on the floors. A point's floor is taken over the
/// times any path can pass it — no earlier than the straight run from the
/// start allows, no later than the straight run to the goal allows — so each
/// move's floor sum is at most what the solver charges for it. Nodes and move
/// midpoints lie on the lattice of half the spacing, whose floors are
/// computed once. Infinite where no move sequence reaches the goal in time.
/// Returned with those floors (row by row over the `(2nx − 1) × (2ny − 1)`
/// points; infinite where no path can pass in time).
fn cost_to_go_floor(
    p: &SpaceTimeProblem<'_>,
    floor: &(dyn Fn(Vec2, f64, f64) -> f64 + Sync),
    moves: &[u16],
    at_goal: &(dyn Fn(usize) -> bool + Sync),
    goal_node: usize,
) -> (Vec<f64>, Vec<f64>) {
    use std::cmp::Reverse;
    let grid = p.lattice;
    let (nx, ny, h, v) = (grid.nx(), grid.ny(), grid.h(), p.speed);
    let origin = grid.origin();
    let (hx, hy) = (2 * nx - 1, 2 * ny - 1);
    let tol = p.goal_tolerance;
    let at_point = |i: usize, j: usize| {
        let q = origin + Vec2::new(i as f64, j as f64) * (0.5 * h);
        let earliest = p.t0 + (q - p.start).norm() / v;
        let latest = p.t_max - ((q - p.goal).norm() - tol).max(0.0) / v;
        if earliest > latest { f64::INFINITY } else { floor(q, earliest, latest).max(0.0) }
    };
    // A point's window is empty outside the ellipse |q − start| + |q − goal| ≤ v·(t_max − t0)
    // + tol, hence outside the square around its centre with the half major axis (plus a
    // spacing, over rounding) for half side: only the points of that square are looked at.
    let centre = (p.start + p.goal) * 0.5;
    let reach = 0.5 * (v * (p.t_max - p.t0) + tol) + h;
    let span = |c: f64, o: f64, n: usize| {
        let lo = ((c - reach - o) / (0.5 * h)).max(0.0);
        let hi = ((c + reach - o) / (0.5 * h)).ceil().max(0.0);
        (
            if lo.is_finite() { (lo as usize).min(n) } else { 0 },
            if hi.is_finite() { (hi as usize + 1).min(n) } else { n },
        )
    };
    let ((i_lo, i_hi), (j_lo, j_hi)) = (span(centre.x, origin.x, hx), span(centre.y, origin.y, hy));
    let mut half = vec![f64::INFINITY; hx * hy];
    half.par_chunks_mut(hx).enumerate().filter(|(j, _)| (j_lo..j_hi).contains(j)).for_each(|(j, row)| {
        for (i, f) in row.iter_mut().enumerate().take(i_hi).skip(i_lo) {
            *f = at_point(i, j);
        }
    });
    let lens: Vec<f64> = MOVES.iter().map(|&(di, dj)| f64::from(di * di + dj * dj).sqrt() * h).collect();
    let n = nx * ny;
    let mut togo = vec![f64::INFINITY; n];
    // Costs are non-negative: their bit patterns order like the numbers.
    let mut heap = std::collections::BinaryHeap::new();
    for k in (0..n).filter(|&k| at_goal(k) || k == goal_node) {
        togo[k] = 0.0;
        heap.push(Reverse((0u64, k as u32)));
    }
    while let Some(Reverse((bits, b))) = heap.pop() {
        let (cost_b, b) = (f64::from_bits(bits), b as usize);
        if cost_b > togo[b] {
            continue;
        }
        let (ib, jb) = ((b % nx) as i64, (b / nx) as i64);
        for (d, &(di, dj)) in MOVES.iter().enumerate() {
            // The move d from a = b − (di, dj) ends at b.
            let (ia, ja) = (ib - i64::from(di), jb - i64::from(dj));
            if ia < 0 || ja < 0 || ia >= nx as i64 || ja >= ny as i64 {
                continue;
            }
            let a = ja as usize * nx + ia as usize;
            if moves[a] & (1 << d) == 0 {
                continue;
            }
            let at = |i: i64, j: i64| half[j as usize * hx + i as usize];
            let w = lens[d] / 6.0 * (at(2 * ia, 2 * ja) + 4.0 * at(ia + ib, ja + jb) + at(2 * ib, 2 * jb));
            let c = cost_b + w;
            if c < togo[a] {
                togo[a] = c;
                heap.push(Reverse((c.to_bits(), a as u32)));
            }
        }
    }
    (togo, half)
}

/// Solves the problem: the minimum-cost timed path on the space–time
/// discretisation (see the module documentation for the scheme and its
/// error). The arrival time is free within `[t0, t_max]`.
pub fn solve(problem: &SpaceTimeProblem<'_>) -> Result<SpaceTimePath, SpaceTimeError> {
    solve_sharing::<true>(problem, f64::INFINITY)
}

/// [`solve`], told a cost the optimum is expected to lie below (e.g. a
/// coarser grid's optimum with a margin): labels at or above `bound` are
/// dropped from the first slot on instead of only once a goal is reached.
/// Costs are non-negative, so nothing dropped could have led below the
/// bound, and the labels below it are the same as without it: whenever the
/// optimum lies below `bound` the path is [`solve`]'s, bit for bit. When no
/// path is found below it, [`solve`] runs unbounded and its result is
/// returned, so a poor bound costs time, never the answer. Only
/// [`SpaceTimePath::nodes_expanded`] differs: it counts the labels that the
/// run which found the path expanded.
pub fn solve_below(problem: &SpaceTimeProblem<'_>, bound: f64) -> Result<SpaceTimePath, SpaceTimeError> {
    if !(bound.is_finite() && bound >= 0.0) {
        return solve(problem);
    }
    match solve_sharing::<true>(problem, bound) {
        Err(SpaceTimeError::NoPathWithinHorizon { .. }) => solve(problem),
        found => found,
    }
}

/// [`solve`], told the cost `estimate` of a near solution (a coarser grid's
/// optimum): first bounded by the estimate itself, then, if nothing lies
/// below it, by [`crate::optimal::reference::BOUND_MARGIN`] times it, then
/// unbounded ([`solve_below`]). The path is [`solve`]'s bit for bit whichever
/// attempt finds it. The finer grid holds every path of the coarser one (its
/// nodes are every other node), so its optimum lies below the coarse cost
/// but for the quadrature's difference: on the default scenario 95–97 % of
/// the first attempts succeed, with 7–15 % fewer labels than the margin
/// alone; the rest pay for one more bounded attempt.
pub fn solve_near(problem: &SpaceTimeProblem<'_>, estimate: f64) -> Result<SpaceTimePath, SpaceTimeError> {
    // A bound of 0 drops every label (costs are ≥ 0): no attempt below it can succeed.
    if !(estimate.is_finite() && estimate > 0.0) {
        return solve(problem);
    }
    if let found @ Ok(_) = solve_sharing::<true>(problem, estimate) {
        return found;
    }
    solve_below(problem, estimate * crate::optimal::reference::BOUND_MARGIN)
}

/// [`solve`]; with `SHARE = false` (the tests' reference) every sample is
/// evaluated where the scheme needs it and every candidate is merged, as if
/// nothing were shared or skipped: the result must be the same, bit for bit.
/// Labels at or above `bound` are dropped (`f64::INFINITY`: none before a goal is reached).
fn solve_sharing<const SHARE: bool>(
    problem: &SpaceTimeProblem<'_>,
    bound: f64,
) -> Result<SpaceTimePath, SpaceTimeError> {
    validate(problem)?;
    let p = problem;
    let grid = p.lattice;
    let (nx, ny, h, v) = (grid.nx(), grid.ny(), grid.h(), p.speed);
    let n_nodes = nx * ny;
    if !grid.contains(p.start) {
        return Err(SpaceTimeError::StartOutsideGrid { x: p.start.x, y: p.start.y });
    }
    if !grid.contains(p.goal) {
        return Err(SpaceTimeError::GoalOutsideGrid { x: p.goal.x, y: p.goal.y });
    }
    if (p.blocked)(p.start) {
        return Err(SpaceTimeError::StartBlocked { x: p.start.x, y: p.start.y });
    }
    if (p.blocked)(p.goal) {
        return Err(SpaceTimeError::GoalBlocked { x: p.goal.x, y: p.goal.y });
    }
    let tol = p.goal_tolerance;
    let no_path = || SpaceTimeError::NoPathWithinHorizon {
        straight_line_time: ((p.goal - p.start).norm() - tol).max(0.0) / v,
        horizon: p.t_max - p.t0,
    };
    if (p.goal - p.start).norm() <= tol {
        return Ok(SpaceTimePath {
            points: vec![(p.t0, p.start)],
            cost: 0.0,
            arrival_time: p.t0,
            length: 0.0,
            nodes_expanded: 0,
        });
    }

    // Free nodes and allowed moves (bit d of `moves[k]`), in parallel by row; bit d of
    // `exact_ends[k]` says that move d's end point (the node's position plus the move's offset)
    // is its end node's position bit for bit, so the move's end sample is that node's sample at
    // the label's time (see `Label::sampled`).
    let free: Vec<bool> = (0..n_nodes).into_par_iter().map(|k| !(p.blocked)(grid.node_at(k))).collect();
    // A label at q has flown at least |q − start| and must still fly (|q − goal| − tol)⁺ by
    // t_max, so labels only ever sit inside this ellipse (with a spacing to spare over the
    // rounding of their times): moves out of the nodes outside it are never taken, and are
    // not looked at (moves into them are dropped by the time test all the same). On the
    // default scenario the ellipse is an eighth of S at the start, less for later replans.
    // (`SHARE = false` looks at every node: the tests' reference.)
    let flight = v * (p.t_max - p.t0) + h;
    let may_hold_labels = |q: Vec2| !SHARE || (q - p.start).norm() + ((q - p.goal).norm() - tol).max(0.0) <= flight;
    let (moves, exact_ends): (Vec<u16>, Vec<u16>) = (0..n_nodes)
        .into_par_iter()
        .map(|k| {
            let q = grid.node_at(k);
            if !free[k] || !may_hold_labels(q) {
                return (0, 0);
            }
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            let (mut mask, mut exact) = (0u16, 0u16);
            for (d, &(di, dj)) in MOVES.iter().enumerate() {
                let (i1, j1) = (i + di as i64, j + dj as i64);
                if i1 < 0 || j1 < 0 || i1 >= nx as i64 || j1 >= ny as i64 {
                    continue;
                }
                let k1 = j1 as usize * nx + i1 as usize;
                if !free[k1] {
                    continue;
                }
                let off = Vec2::new(di as f64, dj as f64);
                if !(p.blocked)(q + off * (0.5 * h)) {
                    mask |= 1 << d;
                    if q + off * h == grid.node_at(k1) {
                        exact |= 1 << d;
                    }
                }
            }
            (mask, exact)
        })
        .unzip();

    let start_node = nearest_free(&grid, &free, p.blocked, p.start)
        .ok_or(SpaceTimeError::StartBlocked { x: p.start.x, y: p.start.y })?;
    let goal_node = nearest_free(&grid, &free, p.blocked, p.goal)
        .ok_or(SpaceTimeError::GoalBlocked { x: p.goal.x, y: p.goal.y })?;

    let field = Field { cost: p.cost, power: p.power.as_ref(), speed: v };
    let m = p.time_refinement;
    let dt_slot = h / (v * m as f64);
    let width = (5f64.sqrt() * m as f64).ceil() as usize + 3;
    // The slot of time t: ⌊(t − t0)/Δt⌋, and 0 before t0. The conversion truncates towards
    // zero and saturates (negative and NaN to 0), which is that floor for every input
    // without a call to libm's `floor` (not an instruction on baseline x86-64).
    let slot_of = |t: f64| ((t - p.t0) / dt_slot) as usize;
    let t_max = p.t_max;
    let goal = p.goal;
    // Lower bound on the time still needed from q.
    let remaining = move |q: Vec2| ((q - goal).norm() - tol).max(0.0) / v;
    // ... from each node (a label's position is its node's).
    let remaining_from: Vec<f64> = (0..n_nodes).into_par_iter().map(|k| remaining(grid.node_at(k))).collect();
    let at_goal = |k: usize| (grid.node_at(k) - goal).norm() <= tol;
    // Row length of the half-spacing lattice of the floors (nodes and move midpoints).
    let half_nx = 2 * nx - 1;

    let offsets: Vec<Move> = MOVES
        .iter()
        .map(|&(di, dj)| {
            let off = Vec2::new(di as f64, dj as f64);
            let len = off.norm() * h;
            Move {
                node_offset: dj as isize * nx as isize + di as isize,
                mid_on_half: dj as isize * half_nx as isize + di as isize,
                offset: off * h,
                tau: off / off.norm(),
                duration: len / v,
                half_duration: 0.5 * len / v,
                simpson: len / 6.0,
                length_class: (di * di + dj * dj - 1).min(2) as usize,
            }
        })
        .collect();
    debug_assert!(offsets.iter().all(|m| m.duration == offsets[CLASS_FIRST[m.length_class]].duration));

    // Ring of pending slots: labels per slot, and each node's label in each slot of the
    // ring (dense, node by node: the candidates of a front of nodes look up and update
    // the few cache lines of those nodes, whatever their slots).
    let mut ring: Vec<Vec<Label>> = vec![Vec::new(); width];
    let mut waiting_at: Vec<Waiting> = vec![Waiting::none(); n_nodes * width];
    let at = |node: usize, w: usize| node * width + w;
    let mut pending = 0usize;
    let mut arena: Vec<Settled> = Vec::new();
    let mut best: Option<Best> = None;
    let mut expanded = 0usize;

    // The start label.
    let q_start = grid.node_at(start_node);
    let l_start = (q_start - p.start).norm();
    let t_start = p.t0 + l_start / v;
    let c_start = field.segment(p.start, p.t0, q_start);
    if t_start + remaining(q_start) <= t_max && c_start.is_finite() {
        let s = slot_of(t_start);
        let label = Label {
            node: start_node as u32,
            parent: NONE,
            time: t_start,
            cost: c_start,
            sample: (0.0, Vec2::zeros()),
            sampled: false,
            ring_slot: (s % width) as u32,
        };
        ring[s % width].push(label);
        waiting_at[at(start_node, s % width)] =
            Waiting { pos: 0, lowest: AtomicU64::new((label.cost + 0.0).to_bits()) };
        pending = 1;
    }
    // What is still to pay from each node, at least (when the problem has a cost floor).
    let (togo, point_floor): (Option<Vec<f64>>, Option<Vec<f64>>) = match p.cost_floor {
        Some(floor) if SHARE => {
            let (togo, half) = cost_to_go_floor(p, floor, &moves, &at_goal, goal_node);
            // What a move pays at least per unit length at its midpoint and its end: the
            // points' floors, a hair under (rounding of the times at the ends of a point's
            // window), and none where the window is empty (a label passing there anyway,
            // by rounding, is charged its samples).
            let at_least = half.into_iter().map(|f| if f.is_finite() { FLOOR_SHARE * f } else { 0.0 }).collect();
            (Some(togo), Some(at_least))
        }
        _ => (None, None),
    };
    let (togo, point_floor) = (togo.as_deref(), point_floor.as_deref());
    // A label at `node` costing `c` cannot finish below `limit`.
    let hopeless = |node: usize, c: f64, limit: f64| togo.is_some_and(|g| c + FLOOR_SHARE * g[node] >= limit);
    let mut k = slot_of(t_start);
    let mut to_expand: Vec<(Label, u32)> = Vec::new();

    while pending > 0 {
        let w = k % width;
        // The ring position of slot k + r, 0 < r < width, without a division per candidate.
        let ring_slot = |r: usize| if w + r >= width { w + r - width } else { w + r };
        let mut list = std::mem::take(&mut ring[w]);
        pending -= list.len();
        for l in &list {
            waiting_at[at(l.node as usize, w)] = Waiting::none();
        }
        list.sort_unstable_by_key(|l| l.node);
        to_expand.clear();
        for l in &list {
            let best_cost = best.map_or(bound, |b| b.cost);
            if l.cost >= best_cost || hopeless(l.node as usize, l.cost, best_cost) {
                continue;
            }
            let a = u32::try_from(arena.len())
                .ok()
                .filter(|&a| a != NONE)
                .ok_or_else(|| SpaceTimeError::InvalidParameters("state space too large".into()))?;
            arena.push(Settled { node: l.node, parent: l.parent, time: l.time });
            let node = l.node as usize;
            if at_goal(node) {
                // Reached: stop here (a continuation cannot be cheaper).
                best = Some(Best { cost: l.cost, time: l.time, last: a, segment: false });
                continue;
            }
            if node == goal_node {
                let q = grid.node_at(node);
                let tg = l.time + (goal - q).norm() / v;
                let cg = l.cost + field.segment(q, l.time, goal);
                if tg <= t_max && cg < best_cost {
                    best = Some(Best { cost: cg, time: tg, last: a, segment: true });
                }
            }
            to_expand.push((*l, a));
        }
        list.clear();
        ring[w] = list;
        expanded += to_expand.len();

        let best_cost = best.map_or(bound, |b| b.cost);
        // What a candidate must cost less than to be kept: the best goal cost (and what it can
        // still finish below it), and not more than the least made for its node and slot — the
        // label waiting there or another candidate, of this slot or before. The merge below keeps
        // the cheapest candidate of each node and slot, and of equal costs the one made from the
        // earlier label (the lower parent: the one an in-order merge would keep), so a candidate
        // costlier than one made is never kept, and one as costly may be (it is merged). Costs
        // are non-negative and floating-point sums are monotone, so a partial Simpson sum past
        // these bounds means the full one is too: the candidate would be dropped, and its
        // remaining samples are not evaluated. The labels kept are exactly those kept without
        // the tests, however the labels are split into chunks and whichever thread goes first.
        let waiting = &waiting_at;
        let expand = |(l, a): &(Label, u32), out: &mut Vec<Label>| {
            let node = l.node as usize;
            let q0 = grid.node_at(node);
            // The node's point on the half-spacing lattice of the floors.
            let half_at = 2 * (node / nx) * half_nx + 2 * (node % nx);
            let s0 = if SHARE && l.sampled { l.sample } else { field.sample(q0, l.time) };
            let (mask, exact) = (moves[node], exact_ends[node]);
            // Arrival time and ring slot per length class: three divisions, not one per move.
            let arrive = CLASS_FIRST.map(|d| {
                let t1 = l.time + offsets[d].duration;
                (t1, ring_slot(slot_of(t1).clamp(k + 1, k + width - 1) - k))
            });
            for (d, mv) in offsets.iter().enumerate() {
                if mask & (1 << d) == 0 {
                    continue;
                }
                let (off, tau) = (mv.offset, mv.tau);
                let q1 = q0 + off;
                let (t1, w1) = arrive[mv.length_class];
                let node1 = (node as isize + mv.node_offset) as usize;
                if t1 > t_max || t1 + remaining_from[node1] > t_max {
                    continue;
                }
                let place = &waiting[at(node1, w1)];
                // Low enough to finish below the best (floors known), and no costlier than what
                // is made there.
                let (keep_below, at_most) = if SHARE {
                    let finish = match togo.map(|g| g[node1]) {
                        Some(g) if g.is_infinite() => continue,
                        Some(g) => best_cost - FLOOR_SHARE * g,
                        None => best_cost,
                    };
                    (finish.min(best_cost), place.lowest())
                } else {
                    (f64::INFINITY, f64::INFINITY)
                };
                // The samples not taken yet count with their floors (0 without): a candidate
                // whose sum is at or above the bound with them is at or above it without.
                let (fm_least, f1_least) = match point_floor {
                    Some(f) => (
                        f[(half_at as isize + mv.mid_on_half) as usize],
                        f[(half_at as isize + 2 * mv.mid_on_half) as usize],
                    ),
                    None => (0.0, 0.0),
                };
                let f0 = field.integrand(s0, tau);
                let least = l.cost + mv.simpson * (f0 + 4.0 * fm_least + f1_least);
                if least >= keep_below || least > at_most {
                    continue;
                }
                let fm = field.integrand(field.sample(q0 + off * 0.5, l.time + mv.half_duration), tau);
                let partial = l.cost + mv.simpson * (f0 + 4.0 * fm + f1_least);
                let at_most = if SHARE { place.lowest() } else { at_most };
                if partial >= keep_below || partial > at_most {
                    continue;
                }
                let s1 = field.sample(q1, t1);
                let e = mv.simpson * (f0 + 4.0 * fm + field.integrand(s1, tau));
                let c = l.cost + e;
                let at_most = if SHARE { place.lowest() } else { at_most };
                if c.is_nan() || c >= best_cost || c >= keep_below || c > at_most || hopeless(node1, c, best_cost) {
                    continue;
                }
                if SHARE {
                    place.lower(c + 0.0);
                }
                let sampled = exact & (1 << d) != 0;
                out.push(Label {
                    node: node1 as u32,
                    parent: *a,
                    time: t1,
                    cost: c,
                    sample: s1,
                    sampled,
                    ring_slot: w1 as u32,
                });
            }
        };
        let expand_chunk = |chunk: &[(Label, u32)]| {
            let mut out = Vec::with_capacity(chunk.len() * MOVES.len());
            for x in chunk {
                expand(x, &mut out);
            }
            out
        };
        // The cheapest labels first: their candidates, made first, drop the costlier ones made
        // for the same places before those take their samples. (The order changes no label:
        // the merge keeps the cheapest, and of equal costs the one of the lower parent.)
        to_expand.sort_unstable_by(|x, y| x.0.cost.total_cmp(&y.0.cost));
        let cands: Vec<Vec<Label>> = if to_expand.len() >= 64 {
            // A few chunks per thread keep the threads busy.
            let size = (to_expand.len() / (4 * rayon::current_num_threads())).max(32);
            to_expand.par_chunks(size).map(expand_chunk).collect()
        } else {
            vec![expand_chunk(&to_expand)]
        };
        for c in cands.into_iter().flatten() {
            let w1 = c.ring_slot as usize;
            debug_assert_eq!(w1, ring_slot(slot_of(c.time).clamp(k + 1, k + width - 1) - k));
            let waiting = &mut waiting_at[at(c.node as usize, w1)];
            if waiting.pos == NONE {
                waiting.pos = ring[w1].len() as u32;
                ring[w1].push(c);
                pending += 1;
            } else {
                // The cheapest, and of equal costs the one from the earlier label.
                let kept = &mut ring[w1][waiting.pos as usize];
                if c.cost < kept.cost || (c.cost == kept.cost && c.parent < kept.parent) {
                    *kept = c;
                }
            }
        }
        k += 1;
    }

    let best = best.ok_or_else(no_path)?;
    let mut rev = Vec::new();
    let mut a = best.last;
    while a != NONE {
        let s = arena[a as usize];
        rev.push((s.time, grid.node_at(s.node as usize)));
        a = s.parent;
    }
    let mut points = Vec::with_capacity(rev.len() + 2);
    if l_start > 1e-12 * h {
        points.push((p.t0, p.start));
    }
    points.extend(rev.into_iter().rev());
    if best.segment && (grid.node_at(goal_node) - goal).norm() > 1e-12 * h {
        points.push((best.time, goal));
    }
    let length = points.windows(2).map(|w| (w[1].1 - w[0].1).norm()).sum();
    Ok(SpaceTimePath { points, cost: best.cost, arrival_time: best.time, length, nodes_expanded: expanded })
}

/// Cost `∫ c ds` of any timed path, recomputed on the continuous field: each
/// segment between consecutive `(t, q)` points is cut into equal pieces no
/// longer than `max_piece` (one piece when `max_piece` is not positive), the
/// time is interpolated linearly along the segment, and every piece is
/// integrated with Simpson's rule. For an honest comparison of a discrete
/// optimum with the simulator.
pub fn timed_path_cost(points: &[(f64, Vec2)], max_piece: f64, cost: &dyn Fn(Vec2, f64) -> f64) -> f64 {
    let mut total = 0.0;
    for w in points.windows(2) {
        let (ta, a) = w[0];
        let (tb, b) = w[1];
        let len = (b - a).norm();
        if len == 0.0 {
            continue;
        }
        let n = if max_piece > 0.0 && max_piece.is_finite() { (len / max_piece).ceil().max(1.0) as usize } else { 1 };
        let at = |f: f64| (a + (b - a) * f, ta + (tb - ta) * f);
        let piece = len / n as f64;
        let (q, t) = at(0.0);
        let mut f0 = cost(q, t);
        for i in 0..n {
            let (qm, tm) = at((i as f64 + 0.5) / n as f64);
            let (q1, t1) = at((i + 1) as f64 / n as f64);
            let fm = cost(qm, tm);
            let f1 = cost(q1, t1);
            total += piece / 6.0 * (f0 + 4.0 * fm + f1);
            f0 = f1;
        }
    }
    total
}

/// Polishes a path from [`solve`] on the continuous field, removing most of
/// the 16-neighbour metrication error (which does not vanish with `h`).
///
/// The first and last points stay fixed; the interior vertices are moved by a
/// deterministic hierarchical pattern search: at stride `s` (powers of two,
/// coarse to fine, two passes) a vertex moves by ±step along x or y together
/// with its neighbours within `s` (hat-shaped weights), steps start at `h/4`
/// and halve whenever a sweep brings no improvement, down to `h/1024`, with at
/// most `max_sweeps` sweeps per stride.
/// Times follow from the constant speed (`t0 + length/v`). A move is kept
/// only when it lowers the continuous cost (cost and power term, Simpson on
/// pieces ≤ `h/2`), keeps the vertex inside the grid, keeps the vertex and
/// points every ≤ `h/2` along its two segments unblocked, and keeps the
/// arrival within `t_max`. The result is therefore never worse than the input
/// path on the continuous field; it is a local improvement of the global
/// graph optimum. The returned `cost` is that continuous cost; `nodes_expanded`
/// is copied. Invalid problems or paths with fewer than 3 points are
/// returned unchanged. Cost: every trial move re-integrates the path
/// downstream of the vertex (later times shift), so a sweep costs `O(n²)`
/// segment integrations for `n` vertices, each piece two samples of the
/// field (the pieces' shared ends are sampled once); see
/// [`refine_path_with_rate`] for most of that work saved.
pub fn refine_path(problem: &SpaceTimeProblem<'_>, path: &SpaceTimePath, max_sweeps: usize) -> SpaceTimePath {
    refine_path_with_rate(problem, path, max_sweeps, None)
}

/// How the cost `c` at a point can change over a window of times
/// `[t − r, t + r]`: for every `|τ| ≤ r`,
/// `|c(t + τ) − c(t) − τ·slope| ≤ |τ|·rough_rate + ½·τ²·curvature` and
/// `|c(t + τ) − c(t)| ≤ |τ|·rate` (see [`refine_path_with_rate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostInTime {
    /// ∂c/∂t at `t` of the part of `c` that is smooth over the window, per second.
    pub slope: f64,
    /// A bound of |∂c/∂t| over the window of the rest, per second.
    pub rough_rate: f64,
    /// A bound of |∂²c/∂t²| over the window of the smooth part, per s².
    pub curvature: f64,
    /// A bound of |∂c/∂t| over the window, per second.
    pub rate: f64,
}

impl CostInTime {
    /// What a bound of |∂c/∂t| alone says: nothing is taken as smooth.
    pub fn rate_only(rate: f64) -> CostInTime {
        CostInTime { slope: 0.0, rough_rate: rate, curvature: 0.0, rate }
    }
}

/// [`refine_path`], told how the cost changes in time around every point
/// ([`CostInTime`] of `in_time(q, t, r)` over `[t − r, t + r]`). A trial move
/// changes the segments around its vertices and only shifts the times of the
/// rest of the path by some δ; the rest's Simpson sum then changes by no less
/// than δ·Σ w·slope less the rough and curvature terms of its samples (the
/// sensors' pulls change sign along a path, and a time shift's first-order
/// effect is what mostly decides a trial), nor by more than |δ|·Σ w·rate. A
/// trial whose changed segments already cost more than the rest can save is
/// rejected without integrating the rest again (with a margin of 10⁻⁹ of the
/// path's cost over rounding): the same moves are kept, so the same path,
/// bit for bit. Ignored with a power term (the current's change in time is
/// not bounded).
pub fn refine_path_with_rate(
    problem: &SpaceTimeProblem<'_>,
    path: &SpaceTimePath,
    max_sweeps: usize,
    in_time: Option<&(dyn Fn(Vec2, f64, f64) -> CostInTime + Sync)>,
) -> SpaceTimePath {
    refine_skipping::<true>(problem, path, max_sweeps, in_time)
}

/// [`refine_path_with_rate`]; with `SKIP = false` (the tests' reference) every
/// trial is integrated, including the one that returns to the path a kept
/// move left: the result must be the same, bit for bit.
fn refine_skipping<const SKIP: bool>(
    problem: &SpaceTimeProblem<'_>,
    path: &SpaceTimePath,
    max_sweeps: usize,
    in_time: Option<&(dyn Fn(Vec2, f64, f64) -> CostInTime + Sync)>,
) -> SpaceTimePath {
    let p = problem;
    let in_time = in_time.filter(|_| p.power.is_none());
    let n = path.points.len();
    if n < 3 || validate(p).is_err() {
        return path.clone();
    }
    let grid = p.lattice;
    let h = grid.h();
    let field = Field { cost: p.cost, power: p.power.as_ref(), speed: p.speed };
    let v = p.speed;
    let piece = 0.5 * h;
    // How many equal pieces ≤ h/2 a segment of length l is cut into.
    let pieces = |l: f64| (l / piece).ceil().max(1.0) as usize;
    // The segment a → b flown from `ta`, cut into k equal pieces ≤ h/2, each integrated by
    // Simpson's rule: the field is sampled at the pieces' ends and midpoints at the times the
    // vehicle passes them, each end once for the two pieces that share it (composite Simpson).
    // `first` is the sample at (a, ta) — the previous segment's last: its end is that vertex
    // at that time, bit for bit (see `eval_from`) — and the sample at (b, ta + l/v) is returned
    // for the next segment. Every trial re-integrates the path downstream of its vertex, so the
    // samples are most of the refinement's time.
    let seg = |a: Vec2, ta: f64, b: Vec2, first: (f64, Vec2)| -> (f64, (f64, Vec2)) {
        let l = (b - a).norm();
        if l == 0.0 {
            return (0.0, first);
        }
        let k = pieces(l);
        let (tau, n, weight) = ((b - a) / l, (2 * k) as f64, l / k as f64 / 6.0);
        let at = |m: usize| {
            let f = m as f64 / n;
            field.sample(a + (b - a) * f, ta + l * f / v)
        };
        let (mut f0, mut last, mut sum) = (field.integrand(first, tau), first, 0.0);
        for i in 0..k {
            let fm = field.integrand(at(2 * i + 1), tau);
            last = if i + 1 == k { field.sample(b, ta + l / v) } else { at(2 * i + 2) };
            let f1 = field.integrand(last, tau);
            sum += weight * (f0 + 4.0 * fm + f1);
            f0 = f1;
        }
        (sum, last)
    };
    let free_segment = |a: Vec2, b: Vec2| -> bool {
        let k = pieces((b - a).norm()) * 2;
        (1..k).all(|i| !(p.blocked)(a + (b - a) * (i as f64 / k as f64)))
    };
    // Prefix times and costs at the vertices, and the field sampled at each vertex at its
    // time, recomputed from vertex `from` (whose sample is kept) to vertex `to`.
    let eval_range =
        |q: &[Vec2], time: &mut [f64], cost: &mut [f64], samples: &mut [(f64, Vec2)], from: usize, to: usize| {
            for i in from..to {
                let (c, end) = seg(q[i], time[i], q[i + 1], samples[i]);
                cost[i + 1] = cost[i] + c;
                // The same sum as `seg`'s last sample time: the vertex at its time, bit for bit.
                time[i + 1] = time[i] + (q[i + 1] - q[i]).norm() / v;
                samples[i + 1] = end;
            }
        };
    let eval_from = |q: &[Vec2], time: &mut [f64], cost: &mut [f64], samples: &mut [(f64, Vec2)], from: usize| {
        eval_range(q, time, cost, samples, from, n - 1)
    };
    // With the cost's change in time: Σ over a segment's samples (as `seg` takes them) of
    // their Simpson weights times their terms within `r` of their times, and its sums over the
    // path's tails.
    type InTime<'f> = &'f (dyn Fn(Vec2, f64, f64) -> CostInTime + Sync);
    let segment_in_time = |in_time: InTime<'_>, a: Vec2, ta: f64, b: Vec2, r: f64| -> TailInTime {
        let l = (b - a).norm();
        if l == 0.0 {
            return TailInTime::default();
        }
        let k = pieces(l);
        let weight = l / k as f64 / 6.0;
        (0..=2 * k).fold(TailInTime::default(), |sum, m| {
            let f = m as f64 / (2 * k) as f64;
            let w = if m == 0 || m == 2 * k {
                1.0
            } else if m % 2 == 1 {
                4.0
            } else {
                2.0
            };
            // The segment's end exactly, as `seg` samples it.
            let at = if m == 2 * k { b } else { a + (b - a) * f };
            sum.plus(w * weight, in_time(at, ta + l * f / v, r))
        })
    };
    let tails_in_time = |in_time: InTime<'_>, q: &[Vec2], time: &[f64], r: f64| -> Vec<TailInTime> {
        let mut tail = vec![TailInTime::default(); n];
        for i in (0..n - 1).rev() {
            tail[i] = tail[i + 1].sum(segment_in_time(in_time, q[i], time[i], q[i + 1], r));
        }
        tail
    };
    let mut q: Vec<Vec2> = path.points.iter().map(|x| x.1).collect();
    let mut time = vec![path.points[0].0; n];
    let mut cost = vec![0.0; n];
    let mut samples = vec![field.sample(q[0], time[0]); n];
    eval_from(&q, &mut time, &mut cost, &mut samples, 0);
    let (mut tt, mut cc, mut ss) = (time.clone(), cost.clone(), samples.clone());
    let dirs = [Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0), Vec2::new(0.0, 1.0), Vec2::new(0.0, -1.0)];
    let mut trial = q.clone();
    // The vertices a kept move left, while the next direction (the opposite one) is tried.
    let mut left = q.clone();
    // Hierarchical pattern search: at stride s, vertex i moves with its
    // neighbours within s (hat-shaped displacement), coarse to fine, twice.
    let mut top = 1usize;
    while top * 8 < n {
        top *= 2;
    }
    let mut strides = Vec::new();
    for _ in 0..2 {
        let mut s = top;
        while s >= 1 {
            strides.push(s);
            s /= 2;
        }
    }
    // The tails' terms and the radius they were taken over, kept while the path stays the same
    // (a sweep that keeps no move halves the step, and a window taken for the larger step
    // holds the smaller one's).
    let mut kept_tails: Option<(f64, Vec<TailInTime>)> = None;
    for s in strides {
        let mut step = 0.25 * h;
        for _ in 0..max_sweeps {
            let mut improved = false;
            // A trial moves at most 2s − 1 vertices by `step`: its segments' lengths, hence the
            // rest's times, change by at most 2·step·(2s − 1)/v. The tails' rates are taken over
            // twice that, so that the moves kept during the sweep (which shift the tails' times
            // by `drift`) leave room for a trial's own shift. The geometry of a trial's tail is
            // that of the sweep's start: the moves kept before it in the sweep lie upstream.
            let needed = 2.0 * (2.0 * step * (2 * s - 1) as f64 / v) + SHIFT_PAD_S;
            if let Some(in_time) = in_time
                && kept_tails.as_ref().is_none_or(|(r, _)| *r < needed)
            {
                kept_tails = Some((needed, tails_in_time(in_time, &q, &time, needed)));
            }
            let (radius, tails) = match &kept_tails {
                Some((r, t)) => (*r, Some(t.as_slice())),
                None => (needed, None),
            };
            let mut drift = 0.0;
            for i in (s..n - 1).step_by(s) {
                let (lo, hi) = (i + 1 - s, (i + s - 1).min(n - 2));
                let mut just_moved = false;
                for d in dirs {
                    let after_move = std::mem::take(&mut just_moved);
                    let mut ok = true;
                    for j in lo..=hi {
                        let w = 1.0 - (j as f64 - i as f64).abs() / s as f64;
                        let c = q[j] + d * (step * w);
                        trial[j] = c;
                        if !grid.contains(c) || (p.blocked)(c) {
                            ok = false;
                            break;
                        }
                    }
                    // The opposite direction right after a kept move can land on the path it left,
                    // bit for bit: that path's cost, recomputed, is the one the move beat, so the
                    // trial would be rejected; it is not integrated again.
                    let back = SKIP
                        && after_move
                        && trial[lo..=hi]
                            .iter()
                            .zip(&left[lo..=hi])
                            .all(|(a, b)| a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits());
                    if !ok || back || (lo..=hi + 1).any(|j| !free_segment(trial[j - 1], trial[j])) {
                        trial[lo..=hi].copy_from_slice(&q[lo..=hi]);
                        continue;
                    }
                    tt[lo - 1] = time[lo - 1];
                    cc[lo - 1] = cost[lo - 1];
                    ss[lo - 1] = samples[lo - 1];
                    let threshold = cost[n - 1] - 1e-13 * cost[n - 1].abs();
                    // Whether, with the trial integrated exactly up to vertex k, even the best
                    // case of the rest (its old cost and the least its time shift can change
                    // it by) leaves the trial at or above the threshold.
                    let hopeless = |k: usize, tt: &[f64], cc: &[f64]| {
                        tails.as_ref().is_some_and(|tails| {
                            let delta = tt[k] - time[k];
                            let shift = delta.abs() + SHIFT_PAD_S;
                            let least = cc[k] + (cost[n - 1] - cost[k]) + tails[k].least_change(delta, drift);
                            drift + shift <= radius && least - 1e-9 * cost[n - 1].abs() >= threshold
                        })
                    };
                    // The changed segments, then the rest one segment at a time, stopping as
                    // soon as the trial is hopeless: the bound only tightens as the exact part
                    // grows, so a trial that gets through is judged on its whole sum.
                    eval_range(&trial, &mut tt, &mut cc, &mut ss, lo - 1, hi + 1);
                    let mut rejected = hopeless(hi + 1, &tt, &cc);
                    for k in hi + 1..n - 1 {
                        if rejected {
                            break;
                        }
                        eval_range(&trial, &mut tt, &mut cc, &mut ss, k, k + 1);
                        rejected = hopeless(k + 1, &tt, &cc);
                    }
                    if rejected {
                        trial[lo..=hi].copy_from_slice(&q[lo..=hi]);
                        continue;
                    }
                    let better = cc[n - 1] < threshold;
                    if better && cc[n - 1].is_finite() && tt[n - 1] <= p.t_max {
                        drift += (tt[hi + 1] - time[hi + 1]).abs() + SHIFT_PAD_S;
                        left[lo..=hi].copy_from_slice(&q[lo..=hi]);
                        just_moved = true;
                        q[lo..=hi].copy_from_slice(&trial[lo..=hi]);
                        time[lo..].copy_from_slice(&tt[lo..]);
                        cost[lo..].copy_from_slice(&cc[lo..]);
                        samples[lo..].copy_from_slice(&ss[lo..]);
                        improved = true;
                    } else {
                        trial[lo..=hi].copy_from_slice(&q[lo..=hi]);
                    }
                }
            }
            if improved {
                // The path moved: its tails' terms are taken afresh.
                kept_tails = None;
            } else {
                step *= 0.5;
                if step < h / 1024.0 {
                    break;
                }
            }
        }
    }
    let points: Vec<(f64, Vec2)> = time.iter().copied().zip(q.iter().copied()).collect();
    let length = q.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    SpaceTimePath { points, cost: cost[n - 1], arrival_time: time[n - 1], length, nodes_expanded: path.nodes_expanded }
}

/// A path tail's [`CostInTime`] terms, each sample's times its Simpson weight
/// (the slope also in absolute value), summed over the tail's samples.
#[derive(Debug, Clone, Copy, Default)]
struct TailInTime {
    slope: f64,
    slope_abs: f64,
    rough_rate: f64,
    curvature: f64,
    rate: f64,
}

impl TailInTime {
    /// The sum with one sample of Simpson weight `w`.
    fn plus(self, w: f64, c: CostInTime) -> TailInTime {
        TailInTime {
            slope: self.slope + w * c.slope,
            slope_abs: self.slope_abs + w * c.slope.abs(),
            rough_rate: self.rough_rate + w * c.rough_rate,
            curvature: self.curvature + w * c.curvature,
            rate: self.rate + w * c.rate,
        }
    }

    /// Two tails' sums together.
    fn sum(self, o: TailInTime) -> TailInTime {
        TailInTime {
            slope: self.slope + o.slope,
            slope_abs: self.slope_abs + o.slope_abs,
            rough_rate: self.rough_rate + o.rough_rate,
            curvature: self.curvature + o.curvature,
            rate: self.rate + o.rate,
        }
    }

    /// The least the tail's sum can change by when each sample, already shifted
    /// by some `a` (|a| ≤ `drift`, the moves kept in the sweep) from the time the
    /// terms were taken at, moves by `b` more, within the shift pad of `delta`.
    /// Per sample, by the expansion around the terms' time, the change is at
    /// least b·slope − (|a + b| + |a|)·rough − ½((a + b)² + a²)·curvature, and
    /// b·slope ≥ δ·slope − pad·|slope|; by the rate alone, at least −|b|·rate.
    /// The better of the two bounds (both hold) over the whole tail.
    fn least_change(&self, delta: f64, drift: f64) -> f64 {
        const PAD: f64 = SHIFT_PAD_S;
        let shift = delta.abs() + PAD;
        let second = delta * self.slope
            - PAD * self.slope_abs
            - (2.0 * drift + shift) * self.rough_rate
            - 0.5 * ((drift + shift) * (drift + shift) + drift * drift) * self.curvature;
        second.max(-shift * self.rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec2;

    fn never(_: Vec2) -> bool {
        false
    }

    fn unit_cost(_: Vec2, _: f64) -> f64 {
        1.0
    }

    fn problem<'a>(
        lattice: Lattice,
        blocked: &'a (dyn Fn(Vec2) -> bool + Sync),
        cost: &'a (dyn Fn(Vec2, f64) -> f64 + Sync),
        speed: f64,
        t_max: f64,
        start: Vec2,
        goal: Vec2,
    ) -> SpaceTimeProblem<'a> {
        SpaceTimeProblem {
            lattice,
            blocked,
            cost,
            power: None,
            cost_floor: None,
            speed,
            t0: 0.0,
            t_max,
            start,
            goal,
            goal_tolerance: 1e-6,
            time_refinement: DEFAULT_TIME_REFINEMENT,
        }
    }

    #[test]
    fn length_ratio_bound() {
        let r = 1.0 / (0.5f64.atan() / 2.0).cos();
        assert!((r - MAX_LENGTH_RATIO).abs() < 1e-15, "{r}");
        let r2 = (2.0 * 5f64.sqrt() / (5f64.sqrt() + 2.0)).sqrt();
        assert!((r2 - MAX_LENGTH_RATIO).abs() < 1e-15, "{r2}");
        // Brute force over directions: the best two-leg combination of the
        // 16 moves spanning each direction.
        let mut worst: f64 = 1.0;
        for k in 0..=4500 {
            let th = (k as f64 / 4500.0) * std::f64::consts::FRAC_PI_4;
            let d = vec2(th.cos(), th.sin());
            let mut bestr = f64::INFINITY;
            for a in MOVES {
                for b in MOVES {
                    let (u, w) = (vec2(a.0 as f64, a.1 as f64), vec2(b.0 as f64, b.1 as f64));
                    let det = u.x * w.y - u.y * w.x;
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let x = (d.x * w.y - d.y * w.x) / det;
                    let y = (u.x * d.y - u.y * d.x) / det;
                    if x >= -1e-12 && y >= -1e-12 {
                        bestr = bestr.min(x * u.norm() + y * w.norm());
                    }
                }
            }
            worst = worst.max(bestr);
        }
        assert!((worst - MAX_LENGTH_RATIO).abs() < 1e-6, "worst {worst}");
    }

    /// Test 1: constant cost, no obstacles: the cost is the 16-neighbour
    /// shortest length, within MAX_LENGTH_RATIO of the straight distance.
    #[test]
    fn uniform_cost_is_straight_within_bound() {
        let v = 2.0;
        let mut worst: f64 = 1.0;
        for goal in [vec2(40.0, 0.0), vec2(40.0, 20.0), vec2(40.0, 10.0), vec2(40.0, 40.0), vec2(13.0, 37.0)] {
            let d = goal.norm();
            let pb = problem(
                Lattice::new(41, 41, vec2(0.0, 0.0), 1.0),
                &never,
                &unit_cost,
                v,
                1.1 * MAX_LENGTH_RATIO * d / v,
                vec2(0.0, 0.0),
                goal,
            );
            let path = solve(&pb).unwrap();
            let ratio = path.cost / d;
            worst = worst.max(ratio);
            println!("goal {:?}: cost {:.4}, straight {:.4}, ratio {:.5}", (goal.x, goal.y), path.cost, d, ratio);
            assert!((1.0 - 1e-12..=MAX_LENGTH_RATIO + 1e-12).contains(&ratio), "ratio {ratio}");
            assert!((path.cost - path.length).abs() < 1e-9 * d);
            assert!((path.arrival_time - path.length / v).abs() < 1e-9 * d);
            assert_eq!(path.points.first().unwrap(), &(0.0, vec2(0.0, 0.0)));
            assert_eq!(path.points.last().unwrap().1, goal);
            for w in path.points.windows(2) {
                let dt = w[1].0 - w[0].0;
                assert!((dt * v - (w[1].1 - w[0].1).norm()).abs() < 1e-9);
            }
        }
        // (40, 20) is a knight direction: exact; (40, 10) is near the worst case.
        println!("worst ratio {worst:.5} (bound {MAX_LENGTH_RATIO:.5})");
        assert!(worst > 1.02);
        // Off-node start and goal: joined to the nearest nodes.
        let pb = problem(
            Lattice::new(41, 41, vec2(0.0, 0.0), 1.0),
            &never,
            &unit_cost,
            v,
            100.0,
            vec2(0.3, 0.2),
            vec2(39.6, 0.1),
        );
        let path = solve(&pb).unwrap();
        assert_eq!(path.points[0], (0.0, vec2(0.3, 0.2)));
        assert_eq!(path.points[1].1, vec2(0.0, 0.0));
        assert_eq!(path.points.last().unwrap().1, vec2(39.6, 0.1));
        assert_eq!(path.points[path.points.len() - 2].1, vec2(40.0, 0.0));
        assert!((path.cost - path.length).abs() < 1e-9);
        assert!((path.length - ((0.3f64.powi(2) + 0.04).sqrt() + 40.0 + 0.17f64.sqrt())).abs() < 1e-9);
        let json = serde_json::to_string(&path).unwrap();
        assert!(json.starts_with("{\"points\":[{\"t_s\":0.0,\"x_m\":0.3,\"y_m\":0.2},"), "{json}");
        let back: SpaceTimePath = serde_json::from_str(&json).unwrap();
        assert_eq!(back, path);
    }

    fn sensor_problem_cost(h: f64) -> (f64, f64, f64) {
        let k = 10.0;
        let cost = move |q: Vec2, _t: f64| k / q.norm_squared();
        let nx = (4.0 / h).round() as usize + 1;
        let ny = (2.0 / h).round() as usize + 1;
        let pb = SpaceTimeProblem {
            time_refinement: 1,
            ..problem(
                Lattice::new(nx, ny, vec2(-2.0, 0.5), h),
                &never,
                &cost,
                1.0,
                3.6,
                vec2(-1.0, 1.0),
                vec2(1.0, 1.0),
            )
        };
        let path = solve(&pb).unwrap();
        let cont = timed_path_cost(&path.points, h / 20.0, &cost);
        // The arc through (0, 2).
        assert!(path.points.iter().all(|(_, q)| q.y >= 1.0 - 1e-9));
        let top = path.points.iter().map(|(_, q)| q.y).fold(0.0, f64::max);
        assert!((top - 2.0).abs() < 0.1 + h, "top {top}");
        let refined = refine_path(&pb, &path, 500);
        assert!(refined.cost <= cont);
        (path.cost, cont, refined.cost)
    }

    /// Test 2: fixed sensor c = K/|q|², analytic minimum K|P−Q|/(|P||Q|) = 10
    /// along the circle through the sensor, P and Q.
    #[test]
    fn fixed_sensor_matches_analytic() {
        let exact = 10.0 * 2.0 / (2f64.sqrt() * 2f64.sqrt());
        let mut errs = Vec::new();
        let mut refined_errs = Vec::new();
        for h in [0.1, 0.05, 0.025] {
            let (c, cont, refined) = sensor_problem_cost(h);
            let err = (c - exact) / exact;
            let rerr = (refined - exact) / exact;
            println!(
                "h = {h}: cost {c:.5} (continuous {cont:.5}), exact {exact:.5}, rel. error {:.3} %; \
                 refined {refined:.5}, rel. error {:.4} %",
                100.0 * err,
                100.0 * rerr
            );
            assert!(err > -1e-3 && err < 0.03, "err {err}");
            assert!(((cont - c) / c).abs() < 1e-3);
            assert!(rerr > -1e-3 && rerr < err);
            errs.push(err);
            refined_errs.push(rerr);
        }
        assert!(errs[2] < errs[0], "{errs:?}");
        assert!(refined_errs[2] < refined_errs[0], "{refined_errs:?}");
    }

    /// A sensor crossing the straight line start–goal at t = 2500 s, when a
    /// straight-flying vehicle passes.
    fn moving_cost(q: Vec2, t: f64) -> f64 {
        let s = vec2(5000.0, -2500.0 + 1.0 * t);
        let d_km2 = (q - s).norm_squared() * 1e-6;
        1e-3 * (0.1 + 10.0 / (d_km2 + 0.05))
    }

    fn moving_problem(h: f64) -> SpaceTimeProblem<'static> {
        let nx = (14000.0 / h).round() as usize + 1;
        let ny = (12000.0 / h).round() as usize + 1;
        problem(
            Lattice::new(nx, ny, vec2(-2000.0, -6000.0), h),
            &never,
            &moving_cost,
            2.0,
            7500.0,
            vec2(0.0, 0.0),
            vec2(10000.0, 0.0),
        )
    }

    /// Test 3: the optimal path avoids the mobile sensor, and its cost
    /// recomputed on the continuous field agrees with the discrete cost.
    #[test]
    fn mobile_sensor_is_avoided() {
        let straight = timed_path_cost(&[(0.0, vec2(0.0, 0.0)), (5000.0, vec2(10000.0, 0.0))], 5.0, &moving_cost);
        let path = solve(&moving_problem(500.0)).unwrap();
        let cont = timed_path_cost(&path.points, 5.0, &moving_cost);
        let closest = path
            .points
            .windows(2)
            .flat_map(|w| {
                (0..=20).map(move |i| {
                    let f = i as f64 / 20.0;
                    let t = w[0].0 + (w[1].0 - w[0].0) * f;
                    let q = w[0].1 + (w[1].1 - w[0].1) * f;
                    (q - vec2(5000.0, -2500.0 + t)).norm()
                })
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "straight {straight:.4}, optimal {:.4} (continuous {cont:.4}), arrival {:.0} s, length {:.0} m, \
             closest approach {closest:.0} m, {} labels",
            path.cost, path.arrival_time, path.length, path.nodes_expanded
        );
        assert!(path.cost < 0.3 * straight);
        assert!(((cont - path.cost) / cont).abs() < 0.03);
        assert!(closest > 1000.0);
        assert!(path.arrival_time <= 7500.0);
    }

    /// Test 5: refinement h, h/2, h/4 on the mobile-sensor case.
    #[test]
    fn mobile_sensor_converges() {
        let mut rows = Vec::new();
        for h in [1000.0, 500.0, 250.0, 125.0] {
            let path = solve(&moving_problem(h)).unwrap();
            let cont = timed_path_cost(&path.points, 5.0, &moving_cost);
            let refined = refine_path(&moving_problem(h), &path, 200);
            assert!(refined.cost <= cont * (1.0 + 1e-9));
            println!(
                "h = {h:>6}: discrete {:.5}, continuous {cont:.5}, refined {:.5}, arrival {:.0} s, {} labels",
                path.cost, refined.cost, path.arrival_time, path.nodes_expanded
            );
            rows.push((path.cost, cont));
        }
        let d: Vec<f64> = rows.windows(2).map(|w| (w[1].0 - w[0].0).abs()).collect();
        println!("successive differences {d:?}");
        assert!(d[2] < d[0], "{d:?}");
        assert!(d[2] / rows[3].0 < 0.02);
    }

    /// A bound of `moving_cost`'s rate within `r` of `t`: with D = d² in km²,
    /// ∂c/∂t = −10⁻²·∂D/∂t/(D + 0.05)² and |∂D/∂t| ≤ 2·10⁻⁶·d (m, the sensor at 1 m/s), so
    /// |∂c/∂t| ≤ 2·10⁻⁵·√D/(D + 0.05)², which rises up to D = 0.05/3 and falls after.
    fn moving_rate(q: Vec2, t: f64, r: f64) -> f64 {
        let s = vec2(5000.0, -2500.0 + 1.0 * t);
        let nearest_km = (((q - s).norm() - r) * 1e-3).max(0.0);
        let d2 = (nearest_km * nearest_km).max(0.05 / 3.0);
        2e-5 * d2.sqrt() / ((d2 + 0.05) * (d2 + 0.05))
    }

    /// [`moving_rate`] as all the refinement is told of `moving_cost` in time.
    fn moving_in_time(q: Vec2, t: f64, r: f64) -> CostInTime {
        CostInTime::rate_only(moving_rate(q, t, r))
    }

    /// The rate bound only skips trials that would not be kept: the same path and
    /// cost, bit for bit, as the refinement that integrates every trial whole.
    #[test]
    fn a_rate_bound_changes_no_refined_path() {
        for h in [1000.0, 500.0] {
            let pb = moving_problem(h);
            let path = solve(&pb).unwrap();
            for sweeps in [1, 5, 50] {
                let whole = refine_path(&pb, &path, sweeps);
                let skipping = refine_path_with_rate(&pb, &path, sweeps, Some(&moving_in_time));
                assert_eq!(whole.cost.to_bits(), skipping.cost.to_bits(), "h {h}, {sweeps} sweeps");
                assert_eq!(whole.points.len(), skipping.points.len());
                for (a, b) in whole.points.iter().zip(&skipping.points) {
                    assert_eq!(
                        (a.0.to_bits(), a.1.x.to_bits(), a.1.y.to_bits()),
                        (b.0.to_bits(), b.1.x.to_bits(), b.1.y.to_bits())
                    );
                }
                assert!(whole.cost < path.cost, "the refinement improves the path: {} vs {}", whole.cost, path.cost);
            }
        }
    }

    /// Not integrating the trials that return to the path a kept move left
    /// changes nothing: the same refined paths, bit for bit, with and without
    /// a rate bound, around an obstacle and in a wavy field.
    #[test]
    fn skipping_the_way_back_changes_no_refined_path() {
        let bits = |p: &SpaceTimePath| -> Vec<(u64, u64, u64)> {
            p.points.iter().map(|(t, q)| (t.to_bits(), q.x.to_bits(), q.y.to_bits())).collect()
        };
        for (i, pb) in [moving_problem(1000.0), moving_problem(500.0), obstacle_problem()].iter().enumerate() {
            let path = solve(pb).unwrap();
            let rate: Option<&(dyn Fn(Vec2, f64, f64) -> CostInTime + Sync)> =
                if i < 2 { Some(&moving_in_time) } else { None };
            for sweeps in [1, 5, 20] {
                let skipping = refine_skipping::<true>(pb, &path, sweeps, rate);
                let whole = refine_skipping::<false>(pb, &path, sweeps, rate);
                assert_eq!(skipping.cost.to_bits(), whole.cost.to_bits(), "problem {i}, {sweeps} sweeps");
                assert_eq!(bits(&skipping), bits(&whole), "problem {i}, {sweeps} sweeps");
                assert!(skipping.cost < path.cost, "problem {i}: the refinement improves the path");
            }
        }
    }

    /// The samples the rate bound saves are real: the refinement with it takes
    /// fewer samples of the field than the one that integrates every trial whole
    /// (the paths are the same, [`a_rate_bound_changes_no_refined_path`]).
    #[test]
    fn the_rate_bound_saves_field_samples() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static SAMPLES: AtomicUsize = AtomicUsize::new(0);
        fn counted(q: Vec2, t: f64) -> f64 {
            SAMPLES.fetch_add(1, Ordering::Relaxed);
            moving_cost(q, t)
        }
        let pb = SpaceTimeProblem { cost: &counted, ..moving_problem(500.0) };
        let path = solve(&moving_problem(500.0)).unwrap();
        let count = |rate: Option<&(dyn Fn(Vec2, f64, f64) -> CostInTime + Sync)>| {
            SAMPLES.store(0, Ordering::Relaxed);
            refine_path_with_rate(&pb, &path, 5, rate);
            SAMPLES.load(Ordering::Relaxed)
        };
        let (whole, skipping) = (count(None), count(Some(&moving_in_time)));
        assert!(skipping < whole, "{skipping} samples with the rate bound, {whole} without");
    }

    /// The refinement told a network's expansion in time
    /// ([`crate::sensors::SensorNetwork::energy_in_time`]) keeps the same moves
    /// as the one that integrates every trial whole — the same path, bit for
    /// bit — and takes fewer samples of the field than the one told only the
    /// rate bound: sensors coming nearer and moving away along the path, a
    /// fixed one, α = 2 and 4.
    #[test]
    fn an_expansion_in_time_changes_no_refined_path_and_saves_samples() {
        use crate::sensors::{PowerLawSensor, Sensor, SensorNetwork, SensorTrajectory};
        use std::sync::Arc;
        use std::sync::atomic::{AtomicUsize, Ordering};
        let sensor = |alpha: f64, trajectory| Sensor {
            model: Arc::new(PowerLawSensor { k: 0.05, alpha, noise_sigma: 0.0 }),
            trajectory,
        };
        let linear = |x: f64, y: f64, vx: f64, vy: f64| SensorTrajectory::Linear {
            origin: vec2(x, y),
            velocity: vec2(vx, vy),
            t_ref: 0.0,
        };
        let net = SensorNetwork::new(vec![
            sensor(2.0, linear(5000.0, -2500.0, 0.0, 1.0)),
            sensor(4.0, linear(2500.0, 3000.0, 0.2, -0.5)),
            sensor(2.0, SensorTrajectory::Fixed(vec2(7500.0, -1500.0))),
        ]);
        let samples = AtomicUsize::new(0);
        let cost = |q: Vec2, t: f64| {
            samples.fetch_add(1, Ordering::Relaxed);
            1e-3 + net.total_energy_at(q, t)
        };
        let in_time = |q: Vec2, t: f64, r: f64| {
            let e = net.energy_in_time(q, t, r);
            CostInTime { slope: e.slope, rough_rate: e.rough_rate, curvature: e.curvature, rate: e.rate }
        };
        let rate_only = |q: Vec2, t: f64, r: f64| CostInTime::rate_only(net.energy_rate_bound(q, t, r));
        let bits = |p: &SpaceTimePath| -> Vec<(u64, u64, u64)> {
            p.points.iter().map(|(t, q)| (t.to_bits(), q.x.to_bits(), q.y.to_bits())).collect()
        };
        for h in [1000.0, 500.0] {
            let pb = SpaceTimeProblem { cost: &cost, ..moving_problem(h) };
            let path = solve(&pb).unwrap();
            let refined = |told: Option<&(dyn Fn(Vec2, f64, f64) -> CostInTime + Sync)>| {
                samples.store(0, Ordering::Relaxed);
                let p = refine_path_with_rate(&pb, &path, 5, told);
                (p, samples.load(Ordering::Relaxed))
            };
            let (whole, n_whole) = refined(None);
            let (by_rate, n_rate) = refined(Some(&rate_only));
            let (expanded, n_expanded) = refined(Some(&in_time));
            assert!(whole.cost < path.cost, "h {h}: the refinement improves the path");
            for other in [&by_rate, &expanded] {
                assert_eq!(whole.cost.to_bits(), other.cost.to_bits(), "h {h}");
                assert_eq!(bits(&whole), bits(other), "h {h}");
            }
            assert!(
                n_expanded < n_rate && n_rate < n_whole,
                "h {h}: {n_expanded} samples with the expansion, {n_rate} with the rate, {n_whole} without"
            );
        }
    }

    /// Test 4: an obstacle on the straight line; too short a horizon.
    #[test]
    fn obstacle_is_avoided_and_horizon_enforced() {
        let square = |q: Vec2| q.x >= 15.0 && q.x <= 25.0 && q.y.abs() <= 5.0;
        let mk = |t_max: f64| {
            problem(
                Lattice::new(51, 41, vec2(-5.0, -20.0), 1.0),
                &square,
                &unit_cost,
                1.0,
                t_max,
                vec2(0.0, 0.0),
                vec2(40.0, 0.0),
            )
        };
        let path = solve(&mk(60.0)).unwrap();
        println!("detour length {:.3} (straight 40), cost {:.3}", path.length, path.cost);
        for (_, q) in &path.points {
            assert!(!square(*q));
        }
        for w in path.points.windows(2) {
            assert!(!square((w[0].1 + w[1].1) * 0.5));
        }
        // Around the corner (15, ±5)-(25, ±5): at least 2·√(15² + 5²) + 10.
        let lower = 2.0 * (15f64.powi(2) + 25.0).sqrt() + 10.0;
        assert!(path.length >= lower - 1e-9 && path.length <= lower * MAX_LENGTH_RATIO + 2.0, "{}", path.length);
        // Enough for the straight line, not for the detour.
        let err = solve(&mk(41.0)).unwrap_err();
        assert_eq!(err, SpaceTimeError::NoPathWithinHorizon { straight_line_time: 40.0 - 1e-6, horizon: 41.0 });
        assert!(err.to_string().contains("within t_max"), "{err}");
        // Shorter than the straight line.
        let err = solve(&mk(30.0)).unwrap_err();
        println!("{err}");
        assert!(matches!(err, SpaceTimeError::NoPathWithinHorizon { horizon: 30.0, .. }));
        // Blocked goal, outside start, bad parameters.
        let pb = SpaceTimeProblem { goal: vec2(20.0, 0.0), ..mk(60.0) };
        assert!(matches!(solve(&pb), Err(SpaceTimeError::GoalBlocked { .. })));
        let pb = SpaceTimeProblem { start: vec2(-6.0, 0.0), ..mk(60.0) };
        assert!(matches!(solve(&pb), Err(SpaceTimeError::StartOutsideGrid { .. })));
        let pb = SpaceTimeProblem { time_refinement: 0, ..mk(60.0) };
        assert!(matches!(solve(&pb), Err(SpaceTimeError::InvalidParameters(_))));
        let pb = SpaceTimeProblem { speed: 0.0, ..mk(60.0) };
        assert!(matches!(solve(&pb), Err(SpaceTimeError::InvalidParameters(_))));
    }

    /// Power term: flying with a current is cheaper than against it.
    #[test]
    fn power_term_prefers_the_current() {
        // Current +x in the upper half, −x in the lower half.
        let current = |q: Vec2, _t: f64| vec2(if q.y > 0.0 { 1.5 } else { -1.5 }, 0.0);
        let zero = |_: Vec2, _: f64| 0.0;
        let pb = SpaceTimeProblem {
            power: Some(PowerTerm { weight: 1.0, current: &current }),
            ..problem(
                Lattice::new(41, 21, vec2(0.0, -10.0), 1.0),
                &never,
                &zero,
                2.0,
                40.0,
                vec2(0.0, -0.5),
                vec2(40.0, -0.5),
            )
        };
        let path = solve(&pb).unwrap();
        // Along +x in the upper half: ‖2 − 1.5‖²/2 = 0.125 per unit length.
        let upper = path.points.iter().filter(|(_, q)| q.y > 0.0).count();
        println!("power cost {:.3}, {upper} of {} points in the favourable half", path.cost, path.points.len());
        assert!(upper > path.points.len() / 2);
        assert!(path.cost < 0.2 * 40.0 * 3.5f64.powi(2) / 2.0);
    }

    /// Test 6: the same result twice and on 1 thread vs the default pool.
    #[test]
    fn deterministic_across_threads() {
        let pb = moving_problem(250.0);
        let a = solve(&pb).unwrap();
        let b = solve(&pb).unwrap();
        assert_eq!(a, b);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let c = one.install(|| solve(&pb)).unwrap();
        assert_eq!(a, c);
        let four = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
        let d = four.install(|| solve(&pb)).unwrap();
        assert_eq!(a, d);
    }

    /// A square obstacle across the way through a cost that waves in space
    /// and time (unit spacing, speed 1).
    fn obstacle_problem() -> SpaceTimeProblem<'static> {
        fn square(q: Vec2) -> bool {
            q.x >= 15.0 && q.x <= 25.0 && q.y.abs() <= 5.0
        }
        fn wavy(q: Vec2, t: f64) -> f64 {
            1.0 + 0.5 * (0.3 * q.x + 0.1 * t).sin() * (0.2 * q.y).cos()
        }
        problem(
            Lattice::new(51, 41, vec2(-5.0, -20.0), 1.0),
            &square,
            &wavy,
            1.0,
            60.0,
            vec2(0.3, 0.2),
            vec2(39.6, 0.1),
        )
    }

    /// What the solver shares and skips changes nothing: the same path, cost,
    /// times and label count as evaluating every sample, merging every
    /// candidate and looking at every node's moves, on 1 and 4 threads
    /// (different chunks), on grids whose nodes are exact and on one whose
    /// are not, with obstacles, a power term and a horizon that leaves part of
    /// the grid out of reach.
    #[test]
    fn sharing_samples_changes_nothing() {
        let current = |q: Vec2, t: f64| vec2(0.8 * (0.1 * q.y).sin(), 0.3 * (0.05 * t).cos());
        let obstacle = obstacle_problem();
        let powered = SpaceTimeProblem { power: Some(PowerTerm { weight: 0.7, current: &current }), ..obstacle };
        // Nodes at multiples of 333.3 m from an odd origin are not exact sums (a node reached
        // by a move lies an ulp away from the node itself), and this cost tells an ulp apart:
        // the node samples must be taken again there.
        let rough = |q: Vec2, t: f64| moving_cost(q, t) + 1e-4 * (1.0 + (1e9 * (q.x + q.y)).sin());
        let inexact = SpaceTimeProblem {
            lattice: Lattice::new(43, 37, vec2(-2000.123, -6000.7), 333.3),
            cost: &rough,
            goal_tolerance: 150.0,
            ..moving_problem(500.0)
        };
        // A horizon whose ellipse of reachable points cuts the grid and passes near the obstacle.
        let tight = SpaceTimeProblem { t_max: 45.0, ..obstacle_problem() };
        // A uniform cost, start, goal and an obstacle on the grid's axis of symmetry: a path
        // round the obstacle and its mirror image cost the same to the bit and rejoin the axis
        // in the same slot from labels of the same slot, so which one the goal keeps rests on
        // the merge's order of equal costs (the earlier label's), not on the order the labels
        // are expanded in or on the threads.
        let across = |q: Vec2| (q.y - 12.0).abs() <= 3.0 && (13.0..=16.0).contains(&q.x);
        let uniform = problem(
            Lattice::new(31, 25, vec2(0.0, 0.0), 1.0),
            &across,
            &unit_cost,
            1.0,
            40.0,
            vec2(0.0, 12.0),
            vec2(29.0, 12.0),
        );
        let problems = [moving_problem(250.0), moving_problem(1000.0), obstacle, powered, inexact, tight, uniform];
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let four = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
        for (i, pb) in problems.iter().enumerate() {
            let reference = solve_sharing::<false>(pb, f64::INFINITY).unwrap();
            assert!(reference.nodes_expanded > 50, "problem {i}: {} labels", reference.nodes_expanded);
            assert_eq!(solve(pb).unwrap(), reference, "problem {i}");
            assert_eq!(one.install(|| solve(pb)).unwrap(), reference, "problem {i}, 1 thread");
            assert_eq!(four.install(|| solve(pb)).unwrap(), reference, "problem {i}, 4 threads");
        }
    }

    /// A bound changes nothing but the labels expanded: above the optimum the
    /// same path from no more labels; at or under it, the unbounded run's
    /// path after the fallback.
    #[test]
    fn a_bound_changes_only_the_labels_expanded() {
        for (i, pb) in [moving_problem(500.0), moving_problem(250.0), obstacle_problem()].iter().enumerate() {
            let free = solve(pb).unwrap();
            let counted_as_free = |p: SpaceTimePath| SpaceTimePath { nodes_expanded: free.nodes_expanded, ..p };
            let above = solve_below(pb, 1.05 * free.cost).unwrap();
            assert!(above.nodes_expanded <= free.nodes_expanded, "problem {i}");
            assert_eq!(counted_as_free(above), free, "problem {i}, bound above the optimum");
            for under in [free.cost, 0.5 * free.cost, 0.0] {
                assert_eq!(solve_below(pb, under).unwrap(), free, "problem {i}, bound {under}");
            }
            assert_eq!(solve_below(pb, f64::NAN).unwrap(), free, "problem {i}, no bound");
        }
    }

    /// An estimate changes nothing but the labels expanded, whether the
    /// optimum lies below it (one tight attempt), just above it (the margin's
    /// attempt) or far above it (the unbounded fallback), and a coarser grid's
    /// cost as the estimate expands fewer labels at h than the margin alone.
    #[test]
    fn an_estimate_changes_only_the_labels_expanded() {
        for (i, pb) in [moving_problem(500.0), moving_problem(250.0), obstacle_problem()].iter().enumerate() {
            let free = solve(pb).unwrap();
            let counted_as_free = |p: SpaceTimePath| SpaceTimePath { nodes_expanded: free.nodes_expanded, ..p };
            for estimate in [1.2 * free.cost, 1.001 * free.cost, free.cost, 0.98 * free.cost, 0.1 * free.cost, 0.0] {
                let near = solve_near(pb, estimate).unwrap();
                assert_eq!(counted_as_free(near), free, "problem {i}, estimate {estimate}");
            }
            assert_eq!(solve_near(pb, f64::INFINITY).unwrap(), free, "problem {i}, no estimate");
            assert_eq!(solve_near(pb, f64::NAN).unwrap(), free, "problem {i}, NaN estimate");
            let tight = solve_near(pb, 1.001 * free.cost).unwrap();
            let margin = solve_below(pb, crate::optimal::reference::BOUND_MARGIN * 1.001 * free.cost).unwrap();
            assert!(tight.nodes_expanded <= margin.nodes_expanded, "problem {i}");
        }
    }

    /// A floor of the cost changes nothing but the labels expanded: with and
    /// without a bound, the same path, cost and times from no more labels
    /// (fewer where the floor says something), on 1 and 4 threads.
    #[test]
    fn a_cost_floor_changes_only_the_labels_expanded() {
        // The moving sensor's distance is convex in time: farthest at an end of the window.
        fn moving_floor(q: Vec2, ta: f64, tb: f64) -> f64 {
            let d_km2 = |t: f64| (q - vec2(5000.0, -2500.0 + t)).norm_squared() * 1e-6;
            1e-3 * (0.1 + 10.0 / (d_km2(ta).max(d_km2(tb)) + 0.05))
        }
        // The wavy cost never falls below 1 − 0.5.
        fn wavy_floor(_: Vec2, _: f64, _: f64) -> f64 {
            0.5
        }
        let cases = [
            (moving_problem(500.0), &moving_floor as &(dyn Fn(Vec2, f64, f64) -> f64 + Sync)),
            (moving_problem(250.0), &moving_floor),
            (obstacle_problem(), &wavy_floor),
            // Reachable points a part of the grid: the moves and floors outside are not looked at.
            (SpaceTimeProblem { t_max: 45.0, ..obstacle_problem() }, &wavy_floor),
        ];
        let four = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
        for (i, (pb, floor)) in cases.iter().enumerate() {
            let floored = SpaceTimeProblem { cost_floor: Some(*floor), power: None, ..*pb };
            for bound in [f64::INFINITY, 1.05 * solve(pb).unwrap().cost] {
                let plain = solve_below(pb, bound).unwrap();
                let with = solve_below(&floored, bound).unwrap();
                let with4 = four.install(|| solve_below(&floored, bound)).unwrap();
                assert!(with.nodes_expanded <= plain.nodes_expanded, "problem {i}, bound {bound}");
                let as_plain = |p: SpaceTimePath| SpaceTimePath { nodes_expanded: plain.nodes_expanded, ..p };
                assert_eq!(as_plain(with.clone()), plain, "problem {i}, bound {bound}");
                assert_eq!(with4, with, "problem {i}, bound {bound}, 4 threads");
                if bound.is_finite() {
                    assert!(with.nodes_expanded < plain.nodes_expanded, "problem {i}: the floor pruned nothing");
                }
            }
        }
    }

    /// The points' floors, taken only where a path can pass in time, are each
    /// point's floor over its window, and infinite wherever the window is
    /// empty: every point of the half-spacing lattice checked, for horizons
    /// whose reachable ellipse is inside the grid, cuts it, or covers it.
    #[test]
    fn point_floors_are_taken_wherever_a_path_can_pass() {
        fn floor(q: Vec2, ta: f64, tb: f64) -> f64 {
            1.0 + 1e-3 * (q.x - 2.0 * q.y).abs() + 1e-4 * (tb - ta)
        }
        for (t_max, start, goal) in [
            (45.0, vec2(0.3, 0.2), vec2(39.6, 0.1)),
            (25.0, vec2(10.0, -12.0), vec2(20.0, 3.0)),
            (1e4, vec2(0.3, 0.2), vec2(39.6, 0.1)),
            (12.0, vec2(44.0, 19.0), vec2(40.0, 12.0)),
        ] {
            let pb = SpaceTimeProblem { t_max, start, goal, goal_tolerance: 0.7, ..obstacle_problem() };
            let grid = pb.lattice;
            let moves = vec![0u16; grid.len()];
            let (_, half) = cost_to_go_floor(&pb, &floor, &moves, &|_| false, 0);
            let hx = 2 * grid.nx() - 1;
            assert_eq!(half.len(), hx * (2 * grid.ny() - 1));
            let mut reachable = 0;
            for (k, &f) in half.iter().enumerate() {
                let q = grid.origin() + vec2((k % hx) as f64, (k / hx) as f64) * (0.5 * grid.h());
                let earliest = pb.t0 + (q - pb.start).norm() / pb.speed;
                let latest = pb.t_max - ((q - pb.goal).norm() - pb.goal_tolerance).max(0.0) / pb.speed;
                let expected = if earliest > latest { f64::INFINITY } else { floor(q, earliest, latest) };
                assert_eq!(f.to_bits(), expected.to_bits(), "t_max {t_max}, point {k} at {q:?}");
                reachable += usize::from(f.is_finite());
            }
            assert!(reachable > 0 && reachable <= half.len(), "t_max {t_max}");
        }
    }

    /// Timing of a default-like problem (run with `--release -- --ignored --nocapture`).
    #[test]
    #[ignore]
    fn timing_default_like() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (wx, wy) = (90_000.0, 82_510.0);
        let sensors: Vec<(Vec2, Vec2)> = (0..12)
            .map(|_| {
                let p = vec2(rng.random_range(0.0..wx), rng.random_range(0.0..wy));
                let speed = rng.random_range(0.1..0.5);
                let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                (p, vec2(a.cos(), a.sin()) * speed)
            })
            .collect();
        let cost = move |q: Vec2, t: f64| {
            let mut e = 0.0;
            for (p, u) in &sensors {
                let d2 = (q - (p + u * t)).norm_squared() * 1e-6;
                e += 10.0 / d2.max(1e-6);
            }
            // 1000·E per km, E capped at 1.5.
            e.min(1.5)
        };
        for (h, sep) in
            [(1000.0, 40_000.0), (500.0, 40_000.0), (250.0, 40_000.0), (1000.0, 20_000.0), (500.0, 20_000.0)]
        {
            let lattice = Lattice::covering(crate::geometry::Region { width: wx, height: wy }, h);
            let (nx, ny) = (lattice.nx(), lattice.ny());
            let start = vec2(45_000.0 - sep / 2.0, 41_000.0);
            let goal = vec2(45_000.0 + sep / 2.0, 41_000.0);
            let pb = SpaceTimeProblem {
                goal_tolerance: 100.0,
                ..problem(lattice, &never, &cost, 2.0, 6.0 * 3600.0, start, goal)
            };
            let t = std::time::Instant::now();
            let path = solve(&pb).unwrap();
            let el = t.elapsed().as_secs_f64();
            let cont = timed_path_cost(&path.points, 50.0, &cost);
            let t = std::time::Instant::now();
            let refined = refine_path(&pb, &path, 200);
            println!("    refine_path: {:.3} s, cost {:.1}", t.elapsed().as_secs_f64(), refined.cost);
            println!(
                "h = {h:>5} m, start–goal {:>3} km, {nx}×{ny} nodes: {el:.3} s, {} labels expanded, cost {:.1} \
                 (continuous {cont:.1}), arrival {:.0} s, length {:.0} m",
                sep / 1000.0,
                path.nodes_expanded,
                path.cost,
                path.arrival_time,
                path.length
            );
        }
    }
}
