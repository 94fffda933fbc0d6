//! The optimal reference of a compare: every run's vehicles' optima (with
//! lower bounds) and each strategy's gap to them.

use super::{CompareReport, CompareRun};
use crate::error::Result;
use crate::registry::Registry;
use crate::scenario::{ScenarioSpec, resolve_named};
use crate::sim::World;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The optimal reference of a compare: per run and vehicle the optimum over
/// goal-reaching paths, and per strategy the gap of its arrived vehicles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct OptimalSummary {
    /// Grid spacing of the space–time solver, m.
    pub h_m: f64,
    /// Optimal exposure per run and vehicle, E·m (None: no path within tf).
    pub optimum_e_m: Vec<Vec<Option<f64>>>,
    /// Per run and vehicle, the least exposure the continuous optimum can
    /// have: the optimum less its error estimated from the solve at 2h
    /// (first order: J_h − (J_2h − J_h)), divided by the 16-neighbour
    /// metrication bound 1.0275 (from h/2 and h for the `refined` ones).
    /// A strategy below it is a violation.
    pub lower_bound_e_m: Vec<Vec<Option<f64>>>,
    /// Grid spacing of the second solve of suspect references, m (h/2).
    pub refined_h_m: f64,
    /// `[run, vehicle]` of the references solved again at `refined_h_m`
    /// because a strategy's vehicle came below the first bound.
    pub refined: Vec<[usize; 2]>,
    /// Grid spacing of the free-end solver, m.
    pub free_end_h_m: f64,
    /// Per run and vehicle, the least exposure of moving for the whole of
    /// [t0, tf] from the start and ending anywhere, E·m: the reference of a
    /// vehicle that did not arrive. Solved only for the runs in which some
    /// strategy's vehicle did not reach its goal; the row of a run whose
    /// vehicles all arrived is empty (`None` in a row: no path).
    pub free_end_e_m: Vec<Vec<Option<f64>>>,
    /// Its lower bound, built as [`Self::lower_bound_e_m`].
    pub free_end_lower_bound_e_m: Vec<Vec<Option<f64>>>,
    /// Mean optimal exposure per vehicle over all runs, E·m.
    pub optimum_mean_e_m: f64,
    /// Per strategy, in the report's order.
    pub strategies: Vec<StrategyGap>,
}

/// One strategy's distance to the optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StrategyGap {
    /// The strategy's name.
    pub strategy: String,
    /// Vehicles that reached their goal (the paths the optimum ranges over).
    pub arrived: usize,
    /// Mean gap (exposure − optimum) / optimum of those vehicles, percent.
    pub mean_gap_percent: Option<f64>,
    /// Per run: mean gap of its arrived vehicles, percent.
    pub gap_percent_per_run: Vec<Option<f64>>,
    /// Vehicles that ran out of time (compared with the free-end reference).
    pub not_arrived: usize,
    /// Their mean gap (exposure − free-end optimum) / free-end optimum, percent.
    pub free_end_gap_percent: Option<f64>,
    /// Vehicles below their reference's lower bound (arrived: the optimum's,
    /// [`OptimalSummary::lower_bound_e_m`]; not arrived: the free-end
    /// optimum's): each would be a bug.
    pub violations: usize,
}

/// Grid spacing of the free-end reference, m (its backward table covers
/// every node and time slot of S, so it runs coarser than the goal-reaching
/// solve).
pub const FREE_END_H_M: f64 = 1000.0;

/// Solved references: per vehicle `(exposure, lower bound)`, E·m, or `None` (no path).
pub type Solved = Vec<Option<(f64, f64)>>;

/// Where a campaign keeps the references it has solved, so that a resumed
/// campaign does not solve them again (the values are stored exactly).
pub trait ReferenceStore: Sync {
    /// The values kept under `name`, if an earlier attempt solved them.
    fn solved(&self, name: &str) -> Result<Option<Solved>>;
    /// Keeps solved values (`(exposure, lower bound)` or `None`: no path) under `name`.
    fn keep_solved(&self, name: &str, values: &[Option<(f64, f64)>]) -> Result<()>;
}

/// Keeps nothing: every reference is solved.
impl ReferenceStore for () {
    fn solved(&self, _: &str) -> Result<Option<Solved>> {
        Ok(None)
    }
    fn keep_solved(&self, _: &str, _: &[Option<(f64, f64)>]) -> Result<()> {
        Ok(())
    }
}

/// The value kept under `name`, or `solve()` kept there.
fn solved_or(
    store: &dyn ReferenceStore,
    name: &str,
    solve: impl FnOnce() -> Vec<Option<(f64, f64)>>,
) -> Result<Vec<Option<(f64, f64)>>> {
    if let Some(v) = store.solved(name)? {
        return Ok(v);
    }
    let v = solve();
    store.keep_solved(name, &v)?;
    Ok(v)
}

/// Computes the optimal reference of every run of `report` (the same draws:
/// `spec`, `file` and the run indices) and the strategies' gaps.
pub fn optimal_gaps(
    spec: &ScenarioSpec,
    file: &str,
    report: &CompareReport,
    options: crate::optimal::reference::ReferenceOptions,
) -> Result<OptimalSummary> {
    optimal_gaps_resumable(spec, file, report, options, &|| {}, &())
}

/// Checks, before any work, that the references of `compare --optimal` on
/// `spec` fit in memory ([`crate::limits::MAX_GRID_BYTES`]): the goal-reaching
/// grid at h/2 (the re-solve) and the free-end tables.
pub fn check_optimal_request(spec: &ScenarioSpec, options: crate::optimal::reference::ReferenceOptions) -> Result<()> {
    use crate::limits::{OPTIMAL_BYTES_PER_NODE, free_end_request, grid_request};
    let region = spec.region();
    let invalid = |message: String| crate::Error::Data { file: "compare --optimal".into(), message };
    grid_request("the reference grid spacing", region, 0.5 * options.h, OPTIMAL_BYTES_PER_NODE).map_err(invalid)?;
    let mut speeds: Vec<f64> =
        std::iter::once(spec.vehicles.speed_mps).chain(spec.vehicles.list.iter().filter_map(|v| v.speed_mps)).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let duration = spec.time.end_s - spec.time.start_s;
    let m = crate::optimal::spacetime::DEFAULT_TIME_REFINEMENT;
    free_end_request(region, duration, &speeds, FREE_END_H_M, m).map_err(invalid)
}

/// The number of `tick`s [`optimal_gaps_resumable`] makes for `report`: one
/// per (run, vehicle) reference and one per free-end table set of a run
/// with a vehicle that did not arrive (the few references solved again at
/// h/2 are not counted).
pub fn optimal_ticks(report: &CompareReport) -> usize {
    let vehicles: usize = report.per_run.iter().map(|r| r.outcomes.first().map_or(0, |o| o.vehicles.len())).sum();
    vehicles + report.per_run.iter().filter(|r| missed_goal(r)).count()
}

/// Whether some strategy's vehicle of `run` did not reach its goal: only
/// then are its free-end references solved (they are those vehicles' reference).
fn missed_goal(run: &CompareRun) -> bool {
    run.outcomes.iter().any(|o| o.vehicles.iter().any(|v| !v.arrived))
}

/// The references of some runs of a compare, indexed like those runs.
struct References {
    /// Goal-reaching optimum per (run, vehicle), E·m.
    optimum: Vec<Vec<Option<f64>>>,
    /// Its lower bound.
    lower: Vec<Vec<Option<f64>>>,
    /// Free-end optimum and its lower bound per (run, vehicle).
    free_end: Vec<Vec<Option<(f64, f64)>>>,
    /// (run, vehicle) of the references solved again at h/2.
    refined: Vec<[usize; 2]>,
}

/// Solves (or takes from `store`) the references of the runs `runs` (each
/// with its strategies' outcomes, which decide the re-solves at h/2).
fn references(
    spec: &ScenarioSpec,
    file: &str,
    runs: &[CompareRun],
    options: crate::optimal::reference::ReferenceOptions,
    tick: &(dyn Fn() + Sync),
    store: &dyn ReferenceStore,
) -> Result<References> {
    check_optimal_request(spec, options)?;
    use crate::optimal::reference::{
        BOUND_MARGIN, ReferenceOptions, free_end_with_bound, lower_bound, vehicle_optimum_below,
        vehicle_optimum_with_bound,
    };
    // Exposure does not depend on the currents: a still field keeps the worlds cheap.
    let still: std::sync::Arc<dyn crate::currents::CurrentField> = std::sync::Arc::new(crate::currents::NoCurrent);
    let registry = Registry::builtin();
    let worlds: Vec<World> = runs
        .iter()
        .map(|run| resolve_named(spec, run.run, file).and_then(|e| World::build_in(&e, still.clone(), &registry)))
        .collect::<Result<_>>()?;
    // (position in `runs`, vehicle); the stored names use the run's own index.
    let pairs: Vec<(usize, usize)> =
        worlds.iter().enumerate().flat_map(|(p, w)| (0..w.vehicles.len()).map(move |j| (p, j))).collect();
    let name = |p: usize, j: usize, h: f64| format!("optimal-run-{:03}-vehicle-{j:03}-h-{h}", runs[p].run);
    let one = |name: String, v: Vec<Option<(f64, f64)>>| match v.as_slice() {
        [one] => Ok(*one),
        _ => Err(crate::Error::Data { file: name, message: "a kept reference must hold one value".into() }),
    };
    let finer = ReferenceOptions { h: 0.5 * options.h, ..options };
    // (exposure, lower bound) of one reference, or None: no path.
    type Value = Option<(f64, f64)>;
    // A vehicle of any strategy below its bound means the grid optimum is not converged there (a
    // sharp field, a narrow passage): its reference is solved again at h/2, with the bound from
    // h/2 and h (the optimum at h is the one just found, so it is not solved again). What is still
    // below is reported as a violation. Each reference goes on to its re-solve at once, so no
    // phase waits for the slowest of another.
    let reference = |p: usize, j: usize| -> Result<(Value, Option<Value>)> {
        let (scene, vehicle) = (worlds[p].reference_scene(), worlds[p].reference_vehicles()[j]);
        let first = name(p, j, options.h);
        let v = solved_or(store, &first, || {
            vec![vehicle_optimum_with_bound(&scene, &vehicle, options).ok().map(|(o, low)| (o.exposure_e_m, low))]
        })?;
        let v = one(first, v)?;
        let below = |low: f64| {
            runs[p]
                .outcomes
                .iter()
                .any(|o| o.vehicles.iter().any(|v| v.vehicle == j && v.arrived && v.exposure_e_m < low))
        };
        let again = match v {
            Some((at_h, low)) if below(low) => {
                let second = name(p, j, finer.h);
                let w = solved_or(store, &second, || {
                    vec![
                        // The optimum at h bounds the labels of the one at h/2 (same result).
                        vehicle_optimum_below(&scene, &vehicle, finer, at_h * BOUND_MARGIN)
                            .ok()
                            .map(|o| (o.exposure_e_m, lower_bound(o.exposure_e_m, Some(at_h)))),
                    ]
                })?;
                Some(one(second, w)?)
            }
            _ => None,
        };
        Ok((v, again))
    };
    let free_end_of = |p: usize| {
        let name = format!("free-end-run-{:03}-h-{FREE_END_H_M}", runs[p].run);
        solved_or(store, &name, || {
            free_end_with_bound(&worlds[p].reference_scene(), &worlds[p].reference_vehicles(), FREE_END_H_M)
        })
    };
    // Every goal-reaching reference and every run's free-end tables, in one parallel sweep
    // (results gathered in order, so nothing depends on the threads).
    enum Job {
        Optimum(usize, usize),
        FreeEnd(usize),
    }
    enum Done {
        /// At h, and at h/2 when it was solved again.
        Optimum(Value, Option<Value>),
        FreeEnd(Vec<Value>),
    }
    // The free-end tables are the reference of the vehicles that did not reach their goal, and
    // only theirs: a run whose vehicles all arrived with every strategy has no use for them, and
    // its row stays empty (see [`OptimalSummary::free_end_e_m`]).
    let jobs: Vec<Job> = pairs
        .iter()
        .map(|&(p, j)| Job::Optimum(p, j))
        .chain((0..worlds.len()).filter(|&p| missed_goal(&runs[p])).map(Job::FreeEnd))
        .collect();
    let done: Vec<Done> = jobs
        .par_iter()
        .map(|job| {
            let d = match *job {
                Job::Optimum(p, j) => reference(p, j).map(|(v, again)| Done::Optimum(v, again)),
                Job::FreeEnd(p) => free_end_of(p).map(Done::FreeEnd),
            };
            tick();
            d
        })
        .collect::<Result<_>>()?;
    let mut optimum: Vec<Vec<Option<f64>>> = worlds.iter().map(|w| vec![None; w.vehicles.len()]).collect();
    let mut lower = optimum.clone();
    let mut free_end: Vec<Vec<Value>> = vec![Vec::new(); worlds.len()];
    let mut suspect: Vec<(usize, usize)> = Vec::new();
    for (job, d) in jobs.iter().zip(done) {
        match (job, d) {
            (&Job::Optimum(p, j), Done::Optimum(v, again)) => {
                optimum[p][j] = v.map(|v| v.0);
                lower[p][j] = v.map(|v| v.1);
                if let Some(again) = again {
                    suspect.push((p, j));
                    if let Some((o, low)) = again {
                        optimum[p][j] = Some(o.min(optimum[p][j].unwrap_or(f64::INFINITY)));
                        lower[p][j] = Some(low);
                    }
                }
            }
            (&Job::FreeEnd(p), Done::FreeEnd(v)) => free_end[p] = v,
            _ => unreachable!("each job gives its own kind of result"),
        }
    }
    let refined = suspect.iter().map(|&(p, j)| [runs[p].run as usize, j]).collect();
    Ok(References { optimum, lower, free_end, refined })
}

/// The optimal references of one shard's runs of a compare (`runs`: the
/// shard's simulations, as [`super::compare_shard`] returns them), solved or
/// taken from `store` and kept there, so that [`optimal_gaps_resumable`] on
/// the merged store solves nothing. `tick` as in [`optimal_ticks`].
pub fn optimal_shard(
    spec: &ScenarioSpec,
    file: &str,
    runs: &[CompareRun],
    options: crate::optimal::reference::ReferenceOptions,
    tick: &(dyn Fn() + Sync),
    store: &dyn ReferenceStore,
) -> Result<()> {
    references(spec, file, runs, options, tick, store).map(|_| ())
}

/// [`optimal_gaps`], calling `tick` as each reference is solved (see
/// [`optimal_ticks`]) and keeping each in `store` as it completes, so that a
/// killed campaign resumes without solving them again. The result is the same
/// whether references come from the store or are solved.
pub fn optimal_gaps_resumable(
    spec: &ScenarioSpec,
    file: &str,
    report: &CompareReport,
    options: crate::optimal::reference::ReferenceOptions,
    tick: &(dyn Fn() + Sync),
    store: &dyn ReferenceStore,
) -> Result<OptimalSummary> {
    // report.per_run holds runs 0..runs in order, so positions are run indices.
    let References { optimum, lower, free_end, refined } =
        references(spec, file, &report.per_run, options, tick, store)?;
    let finer_h = 0.5 * options.h;
    let all: Vec<f64> = optimum.iter().flatten().flatten().copied().collect();
    let strategies = report
        .strategies
        .iter()
        .enumerate()
        .map(|(si, strategy)| {
            let (mut arrived, mut violations, mut gaps) = (0, 0, Vec::new());
            let mut free_gaps = Vec::new();
            for run in &report.per_run {
                for v in run.outcomes[si].vehicles.iter().filter(|v| !v.arrived) {
                    // Solved for every run with a vehicle that did not arrive.
                    if let Some(&Some((o, low))) = free_end[run.run as usize].get(v.vehicle) {
                        if v.exposure_e_m < low {
                            violations += 1;
                        }
                        free_gaps.push(100.0 * (v.exposure_e_m - o) / o);
                    }
                }
            }
            let per_run = report
                .per_run
                .iter()
                .map(|run| {
                    let mut g = Vec::new();
                    for v in run.outcomes[si].vehicles.iter().filter(|v| v.arrived) {
                        let (r, j) = (run.run as usize, v.vehicle);
                        if let (Some(o), Some(low)) = (optimum[r][j], lower[r][j]) {
                            arrived += 1;
                            if v.exposure_e_m < low {
                                violations += 1;
                            }
                            g.push(100.0 * (v.exposure_e_m - o) / o);
                        }
                    }
                    gaps.extend(&g);
                    (!g.is_empty()).then(|| g.iter().sum::<f64>() / g.len() as f64)
                })
                .collect();
            StrategyGap {
                strategy: strategy.clone(),
                arrived,
                mean_gap_percent: (!gaps.is_empty()).then(|| gaps.iter().sum::<f64>() / gaps.len() as f64),
                gap_percent_per_run: per_run,
                not_arrived: free_gaps.len(),
                free_end_gap_percent: (!free_gaps.is_empty())
                    .then(|| free_gaps.iter().sum::<f64>() / free_gaps.len() as f64),
                violations,
            }
        })
        .collect();
    Ok(OptimalSummary {
        h_m: options.h,
        refined_h_m: finer_h,
        refined,
        optimum_mean_e_m: all.iter().sum::<f64>() / all.len().max(1) as f64,
        optimum_e_m: optimum,
        lower_bound_e_m: lower,
        free_end_h_m: FREE_END_H_M,
        free_end_e_m: free_end.iter().map(|r| r.iter().map(|v| v.map(|v| v.0)).collect()).collect(),
        free_end_lower_bound_e_m: free_end.iter().map(|r| r.iter().map(|v| v.map(|v| v.1)).collect()).collect(),
        strategies,
    })
}

impl OptimalSummary {
    /// The summary as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "\n## Optimal reference\n\nSpace–time optimum per vehicle (alone, obstacles known, grid {} m): mean {:.0} E·m per vehicle. \
             Gaps are over the vehicles that reached their goal, the paths the optimum ranges over; \
             a violation is an arrived vehicle below the lower bound (the optimum less its error estimated at 2h, over 1.0275); \
             {} reference(s) with a vehicle below the first bound were solved again at {} m.\n\n\
             Vehicles that ran out of time are compared with the free-end optimum (moving from the start for the \
             whole of tf, ending anywhere; grid {} m).\n\n\
             | strategy | arrived vehicles | mean gap | not arrived | gap to free-end optimum | violations |\n\
             |---|---|---|---|---|---|\n",
            self.h_m,
            self.optimum_mean_e_m,
            self.refined.len(),
            self.refined_h_m,
            self.free_end_h_m
        );
        for g in &self.strategies {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                g.strategy,
                g.arrived,
                g.mean_gap_percent.map_or("-".into(), |x| format!("{x:+.1} %")),
                g.not_arrived,
                g.free_end_gap_percent.map_or("-".into(), |x| format!("{x:+.1} %")),
                g.violations
            );
        }
        s += "\nGap to the optimum per run (arrived vehicles):\n\n";
        for g in &self.strategies {
            let runs: Vec<String> =
                g.gap_percent_per_run.iter().map(|x| x.map_or("-".into(), |x| format!("{x:+.0}"))).collect();
            s += &format!("- {}: {} %\n", g.strategy, runs.join(", "));
        }
        s
    }
}
