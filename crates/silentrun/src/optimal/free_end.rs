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
//! value at its start. Segment costs use Simpson's rule with the node values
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
    // Per move: whether it is allowed from each node, and its duration in slots.
    let moves: Vec<(i32, i32, usize, Vec<bool>)> = MOVES
        .iter()
        .map(|&(di, dj)| {
            let len = h * ((di * di + dj * dj) as f64).sqrt();
            let k = ((len / p.speed / dt).round() as usize).max(1);
            let ok = (0..n)
                .map(|a| {
                    let (i, j) = ((a % nx) as i32 + di, (a / nx) as i32 + dj);
                    if !free[a] || i < 0 || j < 0 || i >= nx as i32 || j >= ny as i32 {
                        return false;
                    }
                    let b = j as usize * nx + i as usize;
                    free[b] && !(p.blocked)(0.5 * (node(a) + node(b)))
                })
                .collect();
            (di, dj, k, ok)
        })
        .collect();
    let k_max = moves.iter().map(|m| m.2).max().unwrap_or(1);
    let node_cost: Vec<f64> = (0..=slots + k_max)
        .into_par_iter()
        .flat_map_iter(|s| {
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
        let (head, tail) = values.split_at_mut((s + 1) * n);
        let later = &*tail;
        head[s * n..].par_iter_mut().enumerate().for_each(|(a, out)| {
            if !free[a] {
                return;
            }
            let here = node(a);
            let c0 = node_cost[s * n + a];
            let mut best = f64::INFINITY;
            for (di, dj, k, ok) in &moves {
                if !ok[a] {
                    continue;
                }
                let b = (a as i64 + *dj as i64 * nx as i64 + *di as i64) as usize;
                // The move lasts k whole slots; it is charged at its mean cost per metre for the
                // distance flown in that time (v·k·Δt), so that rounding durations neither gains
                // nor loses time: a constant cost c gives exactly c·v·(t_end − t0).
                let duration = *k as f64 * dt;
                let mid = here + 0.5 * (node(b) - here);
                let cm = (p.cost)(mid, t + 0.5 * duration);
                let c1 = node_cost[(s + k) * n + b];
                let segment = p.speed * duration / 6.0 * (c0 + 4.0 * cm + c1);
                let total = if s + k >= slots {
                    // Only the part flown before t_end counts.
                    segment * ((p.t_end - t) / duration).clamp(0.0, 1.0)
                } else {
                    segment + later[(s + k - (s + 1)) * n + b]
                };
                best = best.min(total);
            }
            *out = best;
        });
    }
    values.truncate((slots + 1) * n);
    FreeEndTable { lattice, speed: p.speed, dt, slots, values, node_cost }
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
