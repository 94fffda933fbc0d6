//! The least exposure of a vehicle that keeps moving for a given time and may
//! end anywhere: the reference for vehicles that did not reach their goal.
//!
//! # Problem
//!
//! At constant ground speed `v` from a start at `t0` until `t_end`, ending
//! anywhere in S outside the obstacles, minimise `∫ c(q(s), t0 + s/v) ds`.
//! A strategy whose vehicle ran out of time was flying such a path, so its
//! exposure can be compared with this optimum, and must not fall below it by
//! more than the discretisation error.
//!
//! # Discretisation
//!
//! A **backward** dynamic programme over the nodes of a grid of spacing `h`
//! and time slots `Δt = h/(v·m)`: `V[s][n]` is the least cost-to-go from node
//! `n` at `t0 + s·Δt` until `t_end`, over the same 16-neighbour moves as
//! [`super::spacetime`] (a move of length `ℓ` lasts `ℓ/v` rounded to whole
//! slots, at least one, and is charged its mean cost per metre times the
//! distance `v·k·Δt` flown in those slots, so rounding neither gains nor loses
//! time). A move that would end after `t_end` counts for the part flown
//! before it. The table does not depend on the start, so one
//! solve serves every vehicle that leaves at `t0` — each vehicle reads its
//! value at its start (given the starts, only what they can reach is
//! computed). Segment costs use Simpson's rule with the node values
//! at slot times; moves are allowed when both nodes and the midpoint are free.
//!
//! # Error
//!
//! As for the goal-reaching optimum, a grid path follows a continuous path
//! with a length ratio of at most [`super::spacetime::MAX_LENGTH_RATIO`] (and,
//! being slower along it, covers less of it before `t_end`), plus `O(h)` from
//! the start connection and `O(Δt)` from the rounded move times; see
//! [`super::reference::free_end_with_bound`] for the lower bound used to
//! check strategies.

use crate::geometry::{Lattice, Vec2};
use rayon::prelude::*;

/// A free-end problem on the nodes of a lattice.
pub struct FreeEndProblem<'a> {
    /// The grid's nodes: at least 2 × 2, square cells of spacing `h > 0`
    /// metres; usually [`Lattice::covering`] S, with the nodes outside S
    /// blocked.
    pub lattice: Lattice,
    /// `true` where a point is blocked (obstacles, outside S).
    pub blocked: &'a (dyn Fn(Vec2) -> bool + Sync),
    /// Cost per unit length `c(q, t) ≥ 0`.
    pub cost: &'a (dyn Fn(Vec2, f64) -> f64 + Sync),
    /// Ground speed, m/s (> 0).
    pub speed: f64,
    /// Departure time, s.
    pub t0: f64,
    /// End of the motion, s (> t0).
    pub t_end: f64,
    /// Time slots per `h/v` (≥ 1).
    pub time_refinement: usize,
    /// The starts the table will be read from ([`FreeEndTable::value_from`]):
    /// only the nodes and slots they can reach are computed (the table's
    /// values there are the same; elsewhere they are left infinite). `None`:
    /// every node and slot.
    pub reach_from: Option<&'a [Vec2]>,
}

/// The cost-to-go table of a [`FreeEndProblem`].
#[derive(Debug, Clone)]
pub struct FreeEndTable {
    lattice: Lattice,
    speed: f64,
    dt: f64,
    slots: usize,
    /// `values[s·N + n]`, +∞ at blocked nodes.
    values: Vec<f64>,
    /// Node costs at slot times, as `values`.
    node_cost: Vec<f64>,
}

/// The 16 moves (di, dj).
const MOVES: [(i32, i32); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (1, 2),
    (2, 1),
    (-1, 2),
    (-2, 1),
    (1, -2),
    (2, -1),
    (-1, -2),
    (-2, -1),
];

/// Solves the backward programme.
///
/// Every distinct sample of the cost is evaluated once: a node's cost at a
/// slot time serves the moves that start and end there, and a move's
/// midpoint at its mid-time serves every move through the same point at the
/// same time (a move and its reverse; the two diagonals of a cell; the four
/// knight moves across an edge midpoint) — 6 samples per node and slot
/// instead of 17. With [`FreeEndProblem::reach_from`] only the nodes and
/// slots those starts can reach are computed.
///
/// # Panics
/// On parameters out of range (nx, ny < 2; cells not square; h, speed ≤ 0;
/// t_end ≤ t0).
pub fn solve_free_end(p: &FreeEndProblem<'_>) -> FreeEndTable {
    let lattice = p.lattice;
    let (nx, ny, h) = (lattice.nx(), lattice.ny(), lattice.h());
    assert!(nx >= 2 && ny >= 2 && h > 0.0 && p.speed > 0.0 && p.t_end > p.t0 && p.time_refinement >= 1);
    let n = nx * ny;
    let dt = h / (p.speed * p.time_refinement as f64);
    let slots = ((p.t_end - p.t0) / dt).ceil() as usize;
    let node = |k: usize| lattice.node_at(k);
    let free: Vec<bool> = (0..n).map(|k| !(p.blocked)(node(k))).collect();
    let moves = allowed_moves(p, &free);
    let k_max = moves.iter().map(|m| m.k).max().unwrap_or(1);
    let reach = Reach::new(p, &moves, dt);
    let (mids, mid_of) = shared_midpoints(p, &moves, &reach);
    // Node costs at slot times, where they can be read.
    let node_cost: Vec<f64> = (0..=slots + k_max)
        .into_par_iter()
        .flat_map_iter(|s| {
            let t = (p.t0 + s as f64 * dt).min(p.t_end);
            let (free, reach) = (&free, &reach);
            (0..n).map(move |k| if free[k] && reach.holds(k, s) { (p.cost)(node(k), t) } else { f64::INFINITY })
        })
        .collect();
    let mut values = vec![f64::INFINITY; (slots + 1) * n];
    for k in 0..n {
        if free[k] {
            values[slots * n + k] = 0.0;
        }
    }
    let mut mid_cost = vec![f64::NAN; mids.len()];
    for s in (0..slots).rev() {
        let t = p.t0 + s as f64 * dt;
        // This slot's midpoint samples, each once, at the mid-time of its moves.
        mid_cost.par_iter_mut().zip(&mids).for_each(|(out, m)| {
            if reach.within(m.nearest, s) {
                *out = (p.cost)(m.point, t + 0.5 * (moves[m.first_move].k as f64 * dt));
            }
        });
        let (head, tail) = values.split_at_mut((s + 1) * n);
        let later = &*tail;
        let mid_cost = &mid_cost;
        head[s * n..].par_iter_mut().enumerate().for_each(|(a, out)| {
            if !free[a] || !reach.holds(a, s) {
                return;
            }
            let c0 = node_cost[s * n + a];
            let mut best = f64::INFINITY;
            for (mi, m) in moves.iter().enumerate() {
                let e = mid_of[mi * n + a];
                if e == NO_MOVE {
                    continue;
                }
                let b = (a as i64 + m.dj as i64 * nx as i64 + m.di as i64) as usize;
                // The move lasts k whole slots; it is charged at its mean cost per metre for the
                // distance flown in that time (v·k·Δt), so that rounding durations neither gains
                // nor loses time: a constant cost c gives exactly c·v·(t_end − t0).
                let duration = m.k as f64 * dt;
                let cm = mid_cost[e as usize];
                let c1 = node_cost[(s + m.k) * n + b];
                let segment = p.speed * duration / 6.0 * (c0 + 4.0 * cm + c1);
                let total = if s + m.k >= slots {
                    // Only the part flown before t_end counts.
                    segment * ((p.t_end - t) / duration).clamp(0.0, 1.0)
                } else {
                    segment + later[(s + m.k - (s + 1)) * n + b]
                };
                best = best.min(total);
            }
            *out = best;
        });
    }
    values.truncate((slots + 1) * n);
    FreeEndTable { lattice, speed: p.speed, dt, slots, values, node_cost }
}

/// `mid_of` of a move not allowed from a node.
const NO_MOVE: u32 = u32::MAX;

/// One of the 16 moves: its offset, its duration in slots, where it is allowed.
struct Move {
    di: i32,
    dj: i32,
    /// Duration, whole slots (≥ 1).
    k: usize,
    /// Whether the move is allowed from each node (both nodes and the midpoint free).
    ok: Vec<bool>,
}

fn allowed_moves(p: &FreeEndProblem<'_>, free: &[bool]) -> Vec<Move> {
    let lattice = p.lattice;
    let (nx, ny, h) = (lattice.nx(), lattice.ny(), lattice.h());
    let dt = h / (p.speed * p.time_refinement as f64);
    let node = |k: usize| lattice.node_at(k);
    MOVES
        .iter()
        .map(|&(di, dj)| {
            let len = h * ((di * di + dj * dj) as f64).sqrt();
            let k = ((len / p.speed / dt).round() as usize).max(1);
            let ok = (0..free.len())
                .map(|a| {
                    let (i, j) = ((a % nx) as i32 + di, (a / nx) as i32 + dj);
                    if !free[a] || i < 0 || j < 0 || i >= nx as i32 || j >= ny as i32 {
                        return false;
                    }
                    let b = j as usize * nx + i as usize;
                    free[b] && !(p.blocked)(0.5 * (node(a) + node(b)))
                })
                .collect();
            Move { di, dj, k, ok }
        })
        .collect()
}

/// A midpoint sample shared by every move through `point` at the same mid-time.
struct SharedMidpoint {
    point: Vec2,
    /// A move (index into the moves) through it: they all last as long.
    first_move: usize,
    /// Distance from the nearest start to the nearest node whose move reads it, m.
    nearest: f64,
}

/// The distinct midpoint samples and, per move and node (`mi·N + a`), the one
/// it reads ([`NO_MOVE`] where the move is not allowed). Two moves share a
/// sample when their midpoints are the same point bit for bit and they last
/// the same number of slots (so their mid-times are the same number too):
/// the sharing changes no value.
fn shared_midpoints(p: &FreeEndProblem<'_>, moves: &[Move], reach: &Reach) -> (Vec<SharedMidpoint>, Vec<u32>) {
    let lattice = p.lattice;
    let (nx, n) = (lattice.nx(), lattice.len());
    let node = |k: usize| lattice.node_at(k);
    let mut mids: Vec<SharedMidpoint> = Vec::new();
    let mut index: std::collections::HashMap<(usize, u64, u64), u32> = std::collections::HashMap::new();
    let mut mid_of = vec![NO_MOVE; moves.len() * n];
    for (mi, m) in moves.iter().enumerate() {
        for a in 0..n {
            if !m.ok[a] {
                continue;
            }
            let b = (a as i64 + m.dj as i64 * nx as i64 + m.di as i64) as usize;
            // The same expression as the move's own midpoint, so that the sample is the one it
            // would take.
            let here = node(a);
            let point = here + 0.5 * (node(b) - here);
            let e = *index.entry((m.k, point.x.to_bits(), point.y.to_bits())).or_insert_with(|| {
                mids.push(SharedMidpoint { point, first_move: mi, nearest: f64::INFINITY });
                (mids.len() - 1) as u32
            });
            let nearest = &mut mids[e as usize].nearest;
            *nearest = nearest.min(reach.distance[a]);
            mid_of[mi * n + a] = e;
        }
    }
    (mids, mid_of)
}

/// Where the table is needed: the nodes and slots [`FreeEndProblem::reach_from`]'s
/// starts can reach (all of them without starts).
struct Reach {
    /// Per node, the distance to the nearest start, m (0 everywhere without starts).
    distance: Vec<f64>,
    /// How far a vehicle can be from its start after s slots, at most: `rate·s + margin`, m.
    rate: f64,
    margin: f64,
}

impl Reach {
    fn new(p: &FreeEndProblem<'_>, moves: &[Move], dt: f64) -> Self {
        let lattice = p.lattice;
        let h = lattice.h();
        let distance: Vec<f64> = match p.reach_from {
            Some(starts) => (0..lattice.len())
                .map(|k| starts.iter().map(|s| (lattice.node_at(k) - s).norm()).fold(f64::INFINITY, f64::min))
                .collect(),
            None => vec![0.0; lattice.len()],
        };
        // A move of k slots covers at most `rate·k` metres: the largest length per slot of
        // any move (≥ v when durations are rounded down). The table at (node, slot) reads
        // only nodes one move away, k slots later, so a set bounded this way is closed under
        // what it reads; the margin covers the start's connection to its cell's nodes
        // (≤ √2·h, read at slot 0) with room for rounding.
        let rate = moves
            .iter()
            .map(|m| h * ((m.di * m.di + m.dj * m.dj) as f64).sqrt() / (m.k as f64 * dt))
            .fold(p.speed, f64::max)
            * dt
            * (1.0 + 1e-9);
        Self { distance, rate, margin: 2.0 * h }
    }

    /// Whether node `k` can be reached by slot `s`.
    fn holds(&self, k: usize, s: usize) -> bool {
        self.within(self.distance[k], s)
    }

    /// Whether a point at `distance` from the nearest start can be reached by slot `s`.
    fn within(&self, distance: f64, s: usize) -> bool {
        distance <= self.rate * s as f64 + self.margin
    }
}

impl FreeEndTable {
    /// The least cost of leaving `start` at the table's `t0`: joined by a
    /// straight segment to one of the free nodes of its grid cell (the
    /// cheapest), then the table's value there. `None` if no node of the
    /// cell is free.
    pub fn value_from(&self, start: Vec2) -> Option<f64> {
        let l = &self.lattice;
        let n = l.len();
        let rel = (start - l.origin()) / l.h();
        let (i0, j0) = (rel.x.floor().max(0.0) as usize, rel.y.floor().max(0.0) as usize);
        let mut best: Option<f64> = None;
        for (i, j) in [(i0, j0), (i0 + 1, j0), (i0, j0 + 1), (i0 + 1, j0 + 1)] {
            if i >= l.nx() || j >= l.ny() {
                continue;
            }
            let k = l.index(i, j);
            let q = l.node(i, j);
            let d = (q - start).norm();
            let s = ((d / self.speed / self.dt).round() as usize).min(self.slots);
            let v = self.values[s * n + k];
            if !v.is_finite() {
                continue;
            }
            // The connecting segment at the node's cost (trapezoid with the start's is not available here).
            let total = d * self.node_cost[k] + v;
            best = Some(best.map_or(total, |b: f64| b.min(total)));
        }
        best
    }

    /// Number of time slots.
    pub fn slots(&self) -> usize {
        self.slots
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem<'a>(
        blocked: &'a (dyn Fn(Vec2) -> bool + Sync),
        cost: &'a (dyn Fn(Vec2, f64) -> f64 + Sync),
        h: f64,
        t_end: f64,
    ) -> FreeEndProblem<'a> {
        FreeEndProblem {
            lattice: Lattice::covering(crate::geometry::Region { width: 10_000.0, height: 10_000.0 }, h),
            blocked,
            cost,
            speed: 2.0,
            t0: 0.0,
            t_end,
            time_refinement: 4,
            reach_from: None,
        }
    }

    /// The programme as first written: every node cost and every move's
    /// midpoint evaluated where it is used, every node and slot computed.
    fn unshared_values(p: &FreeEndProblem<'_>) -> Vec<f64> {
        let lattice = p.lattice;
        let (nx, ny, h) = (lattice.nx(), lattice.ny(), lattice.h());
        let n = nx * ny;
        let dt = h / (p.speed * p.time_refinement as f64);
        let slots = ((p.t_end - p.t0) / dt).ceil() as usize;
        let node = |k: usize| lattice.node_at(k);
        let free: Vec<bool> = (0..n).map(|k| !(p.blocked)(node(k))).collect();
        let moves = allowed_moves(p, &free);
        let k_max = moves.iter().map(|m| m.k).max().unwrap_or(1);
        let node_cost: Vec<f64> = (0..=slots + k_max)
            .flat_map(|s| {
                let t = (p.t0 + s as f64 * dt).min(p.t_end);
                let free = &free;
                (0..n).map(move |k| if free[k] { (p.cost)(node(k), t) } else { f64::INFINITY })
            })
            .collect();
        let mut values = vec![f64::INFINITY; (slots + 1) * n];
        for k in 0..n {
            if free[k] {
                values[slots * n + k] = 0.0;
            }
        }
        for s in (0..slots).rev() {
            let t = p.t0 + s as f64 * dt;
            for a in 0..n {
                if !free[a] {
                    continue;
                }
                let here = node(a);
                let c0 = node_cost[s * n + a];
                let mut best = f64::INFINITY;
                for m in &moves {
                    if !m.ok[a] {
                        continue;
                    }
                    let b = (a as i64 + m.dj as i64 * nx as i64 + m.di as i64) as usize;
                    let duration = m.k as f64 * dt;
                    let mid = here + 0.5 * (node(b) - here);
                    let cm = (p.cost)(mid, t + 0.5 * duration);
                    let c1 = node_cost[(s + m.k) * n + b];
                    let segment = p.speed * duration / 6.0 * (c0 + 4.0 * cm + c1);
                    let total = if s + m.k >= slots {
                        segment * ((p.t_end - t) / duration).clamp(0.0, 1.0)
                    } else {
                        segment + values[(s + m.k) * n + b]
                    };
                    best = best.min(total);
                }
                values[s * n + a] = best;
            }
        }
        values
    }

    /// Sharing the samples and computing only where the starts reach change
    /// no value that is read: the whole table without starts, and every
    /// start's value with them, equal the unshared programme's bit for bit
    /// (an obstacle, a cost varying in space and time, and a grid whose
    /// midpoints are not exact, told apart to the ulp by the cost).
    #[test]
    fn sharing_and_reach_change_no_value() {
        let disc = |q: Vec2| (q - Vec2::new(5200.0, 4800.0)).norm() < 1300.0;
        let cost = |q: Vec2, t: f64| {
            1.0 + 0.5 * (0.001 * q.x + 0.0007 * t).sin() * (0.0013 * q.y).cos() + 1e-3 * (1e9 * (q.x + q.y)).sin()
        };
        let exact = problem(&disc, &cost, 500.0, 3000.0);
        let inexact = FreeEndProblem { lattice: Lattice::new(31, 29, Vec2::new(-13.37, 7.1), 333.3), ..exact };
        let starts = [Vec2::new(1234.5, 2345.6), Vec2::new(8000.0, 1000.0), Vec2::new(3100.0, 8900.0)];
        for (i, pb) in [exact, inexact].iter().enumerate() {
            let reference = unshared_values(pb);
            let table = solve_free_end(pb);
            assert_eq!(table.values.len(), reference.len());
            for (k, (a, b)) in table.values.iter().zip(&reference).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "problem {i}, entry {k}: {a} vs {b}");
            }
            let reached = solve_free_end(&FreeEndProblem { reach_from: Some(&starts), ..*pb });
            let skipped = reached.values.iter().filter(|v| v.is_infinite()).count();
            assert!(skipped > table.values.iter().filter(|v| v.is_infinite()).count(), "problem {i}: nothing skipped");
            for s in starts {
                assert_eq!(reached.value_from(s).map(f64::to_bits), table.value_from(s).map(f64::to_bits));
                assert!(table.value_from(s).is_some());
            }
        }
    }

    #[test]
    fn constant_cost_is_the_distance_flown() {
        let blocked = |_: Vec2| false;
        let cost = |_: Vec2, _: f64| 1.0;
        let table = solve_free_end(&problem(&blocked, &cost, 250.0, 3000.0));
        let v = table.value_from(Vec2::new(5000.0, 5000.0)).unwrap();
        // 2 m/s for 3000 s: 6000 m at cost 1, whatever the path.
        assert!((v - 6000.0).abs() < 0.02 * 6000.0, "{v}");
    }

    #[test]
    fn the_vehicle_runs_to_the_cheap_side_and_stays() {
        // Cost 1 on the west half, 0.01 on the east half: from the middle of the
        // west half the best is to cross east (about 2.5 km at cost 1) and stay.
        let blocked = |_: Vec2| false;
        let cost = |q: Vec2, _: f64| if q.x < 5000.0 { 1.0 } else { 0.01 };
        let table = solve_free_end(&problem(&blocked, &cost, 250.0, 5000.0));
        let v = table.value_from(Vec2::new(2500.0, 5000.0)).unwrap();
        let expected = 2500.0 + 0.01 * (10_000.0 - 2500.0);
        assert!((v - expected).abs() < 0.08 * expected, "{v} vs {expected}");
    }

    #[test]
    fn a_time_varying_cost_is_read_at_the_right_times() {
        // Cost 1 everywhere before t = 1000 s, 0 after: the value is the first 2000 m.
        let blocked = |_: Vec2| false;
        let cost = |_: Vec2, t: f64| if t < 1000.0 { 1.0 } else { 0.0 };
        let table = solve_free_end(&problem(&blocked, &cost, 200.0, 4000.0));
        let v = table.value_from(Vec2::new(5000.0, 5000.0)).unwrap();
        assert!((v - 2000.0).abs() < 0.1 * 2000.0, "{v}");
    }
}
