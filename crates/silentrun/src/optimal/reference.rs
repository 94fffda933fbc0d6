//! The reference for a scenario: each vehicle's globally optimal
//! minimum-exposure path from its start to its goal (alone, every obstacle
//! known in advance), on the space–time discretisation, its exposure
//! recomputed on the continuous field with the simulator's metric (E_tot
//! capped, noise-free, arc length in metres).

use super::spacetime::{
    CostInTime, SpaceTimeError, SpaceTimePath, SpaceTimeProblem, refine_path_with_rate, solve_below, solve_near,
    timed_path_cost,
};
use crate::geometry::{ConvexPolygon, Lattice, Region, Vec2};
use crate::sensors::SensorNetwork;

/// What the references range over: plain data, so that any caller (the
/// simulator's world, a test, a notebook) can pose them.
#[derive(Debug, Clone, Copy)]
pub struct ReferenceScene<'a> {
    /// The sensors (their trajectories known in advance).
    pub network: &'a SensorNetwork,
    /// S.
    pub region: Region,
    /// Every obstacle, known in advance.
    pub obstacles: &'a [ConvexPolygon],
    /// Cap of E_tot in the exposure metric.
    pub exposure_cap: f64,
    /// t0, s.
    pub t0: f64,
    /// tf, s.
    pub t_final: f64,
    /// A path within this distance of its goal has arrived, m.
    pub goal_tolerance: f64,
}

/// One vehicle of a reference: where it starts, where it goes, how fast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceVehicle {
    /// Vehicle index (reported with its optimum).
    pub vehicle: usize,
    /// Start, metres.
    pub start: Vec2,
    /// Goal, metres (the goal-reaching optimum needs one).
    pub goal: Option<Vec2>,
    /// Speed over ground, m/s.
    pub speed: f64,
}

/// The cost of the references: noise-free E_tot capped as in the exposure metric.
fn reference_cost<'a>(scene: &'a ReferenceScene<'a>) -> impl Fn(Vec2, f64) -> f64 + Sync + 'a {
    move |q, t| scene.network.total_energy_at(q, t).min(scene.exposure_cap)
}

/// A floor of [`reference_cost`] over a window of times (the solver's pruning).
fn reference_cost_floor<'a>(scene: &'a ReferenceScene<'a>) -> impl Fn(Vec2, f64, f64) -> f64 + Sync + 'a {
    move |q, ta, tb| scene.network.energy_floor(q, ta, tb).min(scene.exposure_cap)
}

/// What the references avoid: outside S and every obstacle (all known in advance).
fn reference_blocked<'a>(scene: &'a ReferenceScene<'a>) -> impl Fn(Vec2) -> bool + Sync + 'a {
    // The bounding box first: a point outside it is outside the polygon, and most points are.
    move |q| !scene.region.contains(q) || scene.obstacles.iter().any(|b| b.may_be_within(q, 0.0) && b.contains(q))
}

/// One vehicle's optimum.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct VehicleOptimum {
    /// Vehicle index.
    pub vehicle: usize,
    /// Exposure of the optimal path on the continuous field, E·m.
    pub exposure_e_m: f64,
    /// Its cost on the discretisation, E·m.
    pub discrete_cost_e_m: f64,
    /// Arrival time, s.
    pub arrival_time_s: f64,
    /// Path length, m.
    pub length_m: f64,
    /// The timed path.
    pub path: SpaceTimePath,
}

/// Grid spacing and options of the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceOptions {
    /// Spacing of the grid covering S ([`Lattice::covering`]), m.
    pub h: f64,
    /// Local refinement sweeps on the continuous field (0: none).
    pub refine_sweeps: usize,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        // Five sweeps remove most of the grid's metrication error (≈ 1–2 % on
        // the default scenario) for about the cost of the solve itself.
        Self { h: 500.0, refine_sweeps: 5 }
    }
}

/// The optimum of vehicle `v` in `scene` (it must have a goal).
pub fn vehicle_optimum(
    scene: &ReferenceScene<'_>,
    v: &ReferenceVehicle,
    o: ReferenceOptions,
) -> Result<VehicleOptimum, SpaceTimeError> {
    vehicle_optimum_below(scene, v, o, f64::INFINITY)
}

/// How far above a coarser solution's cost the bound of a finer solve is
/// set when the coarse cost itself is not enough ([`solve_near`]'s second
/// attempt) or where only the coarse path's polished exposure is known (the
/// re-solves at h/2). The finer grid holds every path of the coarser one
/// (its nodes are every other node), so its optimum is rarely above the
/// coarse one; 5 % covers the quadrature's difference, and a bound that is
/// too low only costs one more, unbounded solve (see [`solve_below`]).
pub const BOUND_MARGIN: f64 = 1.05;

/// [`vehicle_optimum`], told a discrete cost the optimum is expected to lie
/// below (see [`solve_below`]): the same result, faster when the bound holds.
pub fn vehicle_optimum_below(
    scene: &ReferenceScene<'_>,
    v: &ReferenceVehicle,
    o: ReferenceOptions,
    bound: f64,
) -> Result<VehicleOptimum, SpaceTimeError> {
    reference_solve(scene, v, o, Limit::Below(bound)).map(|(optimum, _)| optimum)
}

/// What a reference's solve is told of its optimum's cost.
#[derive(Debug, Clone, Copy)]
enum Limit {
    /// It lies below this ([`solve_below`]).
    Below(f64),
    /// A near solution (a coarser grid's optimum) costs this ([`solve_near`]).
    Near(f64),
}

/// The space–time problem of vehicle `v`'s reference to `goal` on the grid
/// of spacing `h` covering S, over the references' cost, floor and obstacles.
fn reference_problem<'a>(
    scene: &ReferenceScene<'_>,
    v: &ReferenceVehicle,
    goal: Vec2,
    h: f64,
    blocked: &'a (dyn Fn(Vec2) -> bool + Sync),
    cost: &'a (dyn Fn(Vec2, f64) -> f64 + Sync),
    floor: &'a (dyn Fn(Vec2, f64, f64) -> f64 + Sync),
) -> SpaceTimeProblem<'a> {
    SpaceTimeProblem {
        lattice: Lattice::covering(scene.region, h),
        blocked,
        cost,
        power: None,
        cost_floor: Some(floor),
        speed: v.speed,
        t0: scene.t0,
        t_max: scene.t_final,
        start: v.start,
        goal,
        goal_tolerance: scene.goal_tolerance,
        time_refinement: super::spacetime::DEFAULT_TIME_REFINEMENT,
    }
}

/// The cost of vehicle `v`'s grid optimum at spacing `h` (not polished, no
/// straight-run candidate: a bound for a finer solve), or infinity when there
/// is none.
fn grid_optimum_cost(scene: &ReferenceScene<'_>, v: &ReferenceVehicle, h: f64) -> f64 {
    let Some(goal) = v.goal else { return f64::INFINITY };
    let (cost, blocked, floor) = (reference_cost(scene), reference_blocked(scene), reference_cost_floor(scene));
    super::spacetime::solve(&reference_problem(scene, v, goal, h, &blocked, &cost, &floor))
        .map_or(f64::INFINITY, |p| p.cost)
}

/// [`vehicle_optimum_below`] and the grid optimum's own cost on the
/// discretisation (before polishing: what bounds a finer grid's labels).
fn reference_solve(
    scene: &ReferenceScene<'_>,
    v: &ReferenceVehicle,
    o: ReferenceOptions,
    limit: Limit,
) -> Result<(VehicleOptimum, f64), SpaceTimeError> {
    let j = v.vehicle;
    let goal = v.goal.ok_or_else(|| SpaceTimeError::InvalidParameters(format!("vehicle {j} has no goal")))?;
    let (cost, blocked, floor) = (reference_cost(scene), reference_blocked(scene), reference_cost_floor(scene));
    // How the cost changes in time, so that the refinement skips what cannot pay: E_tot's own
    // expansion where the cap cannot bind over the window, else its rate (E_tot capped changes
    // no faster than E_tot).
    let in_time = |q: Vec2, t: f64, r: f64| {
        let e = scene.network.energy_in_time(q, t, r);
        if e.peak <= scene.exposure_cap {
            CostInTime { slope: e.slope, rough_rate: e.rough_rate, curvature: e.curvature, rate: e.rate }
        } else {
            CostInTime::rate_only(e.rate)
        }
    };
    let refine = |path: &SpaceTimePath, problem: &SpaceTimeProblem<'_>| {
        refine_path_with_rate(problem, path, o.refine_sweeps, Some(&in_time))
    };
    let problem = reference_problem(scene, v, goal, o.h, &blocked, &cost, &floor);
    // The grid's optimum and the straight run are independent candidates: solved and polished
    // side by side (polishing is sequential inside).
    let (graph, line) = rayon::join(
        || -> Result<_, SpaceTimeError> {
            let mut path = match limit {
                Limit::Below(bound) => solve_below(&problem, bound)?,
                Limit::Near(estimate) => solve_near(&problem, estimate)?,
            };
            let grid_cost = path.cost;
            if o.refine_sweeps > 0 {
                path = refine(&path, &problem);
            }
            let exposure = timed_path_cost(&path.points, o.h / 8.0, &cost);
            Ok((path, exposure, grid_cost))
        },
        || {
            straight_run(scene, v.start, goal, v.speed, o.h).map(|mut line| {
                if o.refine_sweeps > 0 {
                    line = refine(&line, &problem);
                }
                let exposure = timed_path_cost(&line.points, o.h / 8.0, &cost);
                (line, exposure)
            })
        },
    );
    let (mut path, mut exposure, grid_cost) = graph?;
    // The grid's best path can sit in a worse basin than the straight run
    // (where E_tot is near zero, many paths cost nearly the same and the
    // label merging of the time slots picks one): the straight run, refined
    // on the continuous field, is a second feasible candidate, and the
    // optimum is the better of the two.
    if let Some((mut line, line_exposure)) = line
        && line_exposure < exposure
    {
        if line.cost.is_nan() {
            line.cost = line_exposure;
        }
        (path, exposure) = (line, line_exposure);
    }
    let optimum = VehicleOptimum {
        vehicle: j,
        exposure_e_m: exposure,
        discrete_cost_e_m: path.cost,
        arrival_time_s: path.arrival_time,
        length_m: path.length,
        path,
    };
    Ok((optimum, grid_cost))
}

/// The straight constant-speed run from `start` to the edge of the goal's
/// tolerance circle, with vertices at most `h` apart, when it is feasible:
/// inside S, clear of every obstacle and arriving by tf.
fn straight_run(scene: &ReferenceScene<'_>, start: Vec2, goal: Vec2, speed: f64, h: f64) -> Option<SpaceTimePath> {
    let d = goal - start;
    let length = d.norm() - scene.goal_tolerance;
    let feasible = length > 0.0
        && scene.t0 + length / speed <= scene.t_final
        && scene.region.contains(start)
        && scene.region.contains(goal)
        && !scene.obstacles.iter().any(|b| b.contains(start) || b.intersects_segment(start, goal));
    if !feasible {
        return None;
    }
    let pieces = (length / h).ceil().max(2.0) as usize;
    let points = (0..=pieces)
        .map(|i| {
            let s = length * i as f64 / pieces as f64;
            (scene.t0 + s / speed, start + d * (s / d.norm()))
        })
        .collect();
    Some(SpaceTimePath { points, cost: f64::NAN, arrival_time: scene.t0 + length / speed, length, nodes_expanded: 0 })
}

/// The optimum of vehicle `v` with the least exposure the continuous optimum
/// can have: the optimum less its discretisation error estimated from a
/// second solve at 2h (first order: `J_h − (J_2h − J_h)`, none when the
/// coarse value is lower or missing), divided by the 16-neighbour
/// metrication bound [`super::spacetime::MAX_LENGTH_RATIO`]. A path of the
/// vehicle's that reached its goal with less exposure than this bound would
/// be a bug.
pub fn vehicle_optimum_with_bound(
    scene: &ReferenceScene<'_>,
    v: &ReferenceVehicle,
    o: ReferenceOptions,
) -> Result<(VehicleOptimum, f64), SpaceTimeError> {
    // The coarse solve first: its cost bounds the fine one's labels (the fine
    // solve's result is the same, see [`solve_near`]).
    // The bound is the coarse grid's own optimum (not its polished path's cost, which is lower
    // and can fall under the fine grid's optimum, costing a second attempt).
    // The coarse solve's own labels are bounded the same way, by the grid optimum at 4h.
    let coarsest = grid_optimum_cost(scene, v, 4.0 * o.h);
    let coarse = reference_solve(scene, v, ReferenceOptions { h: 2.0 * o.h, ..o }, Limit::Near(coarsest));
    let estimate = coarse.as_ref().map_or(f64::INFINITY, |(_, grid_cost)| *grid_cost);
    let fine = reference_solve(scene, v, o, Limit::Near(estimate))?.0;
    let lower = lower_bound(fine.exposure_e_m, coarse.ok().map(|(c, _)| c.exposure_e_m));
    Ok((fine, lower))
}

/// The lower bound of [`vehicle_optimum_with_bound`] from the optimum at `h`
/// (`fine`) and at `2h` (`coarse`, `None` when that solve found no path), for
/// a caller that has both already (a re-solve at h/2 has the optimum at h).
pub fn lower_bound(fine: f64, coarse: Option<f64>) -> f64 {
    let error = coarse.map_or(0.0, |c| (c - fine).max(0.0));
    (fine - error).max(0.0) / super::spacetime::MAX_LENGTH_RATIO
}

/// The free-end reference of every vehicle of `vehicles`: the least exposure of
/// moving at its speed from its start for the whole of `[t0, tf]`, ending
/// anywhere (alone, obstacles known), and the lower bound of the continuous
/// optimum (the same construction as [`vehicle_optimum_with_bound`]). The
/// reference of vehicles that did not reach their goal. One backward solve
/// per distinct speed serves every vehicle.
pub fn free_end_with_bound(
    scene: &ReferenceScene<'_>,
    vehicles: &[ReferenceVehicle],
    h: f64,
) -> Vec<Option<(f64, f64)>> {
    use super::free_end::{FreeEndProblem, solve_free_end};
    use rayon::prelude::*;
    let (cost, blocked) = (reference_cost(scene), reference_blocked(scene));
    let table = |h: f64, speed: f64| {
        // Only the vehicles of this speed read the table: it is computed where they can reach.
        let starts: Vec<Vec2> = vehicles.iter().filter(|v| v.speed == speed).map(|v| v.start).collect();
        solve_free_end(&FreeEndProblem {
            lattice: Lattice::covering(scene.region, h),
            blocked: &blocked,
            cost: &cost,
            speed,
            t0: scene.t0,
            t_end: scene.t_final,
            time_refinement: super::spacetime::DEFAULT_TIME_REFINEMENT,
            reach_from: Some(&starts),
        })
    };
    let mut speeds: Vec<f64> = vehicles.iter().map(|v| v.speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    // The tables are independent: solved side by side (each is parallel inside too).
    let tables: Vec<_> = speeds
        .par_iter()
        .map(|&s| {
            let (fine, coarse) = rayon::join(|| table(h, s), || table(2.0 * h, s));
            (s, fine, coarse)
        })
        .collect();
    vehicles
        .iter()
        .map(|v| {
            let (_, fine, coarse) = tables.iter().find(|t| t.0 == v.speed).expect("a table per speed");
            let value = fine.value_from(v.start)?;
            let error = coarse.value_from(v.start).map_or(0.0, |c| (c - value).max(0.0));
            Some((value, (value - error).max(0.0) / super::spacetime::MAX_LENGTH_RATIO))
        })
        .collect()
}
