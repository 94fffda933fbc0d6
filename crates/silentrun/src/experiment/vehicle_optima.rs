//! `silentrun optimal` as a library call: each vehicle's globally optimal
//! path beside what every registered strategy achieved on the same draw —
//! one computation for the command line and the Python package alike.

use crate::error::Result;
use crate::optimal::reference::{ReferenceOptions, VehicleOptimum, free_end_with_bound, vehicle_optimum};
use crate::registry::Registry;
use crate::sim::{RunOutcome, World, simulate};
use serde::{Deserialize, Serialize};

use super::FREE_END_H_M;

/// optimal.json of `silentrun optimal` (keys sorted), after its provenance.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct OptimalDocument {
    /// The scenario draw (`--run-index`).
    pub run_index: u64,
    /// Every vehicle asked for, in vehicle order.
    pub vehicles: Vec<VehicleEntry>,
}

/// One vehicle's entry of optimal.json (keys sorted).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum VehicleEntry {
    /// The optimum, the free-end optimum and every strategy's gap.
    Found {
        /// Vehicle index.
        vehicle: usize,
        /// The goal-reaching optimum.
        optimal: VehicleOptimum,
        /// The free-end optimum, E·m.
        free_end_e_m: Option<f64>,
        /// Its lower bound, E·m.
        free_end_lower_bound_e_m: Option<f64>,
        /// Every strategy's exposure and gap.
        strategies: Vec<StrategyEntry>,
    },
    /// No path reaches the goal in time.
    Missing {
        /// Vehicle index.
        vehicle: usize,
        /// Why.
        error: String,
    },
}

/// A strategy's exposure beside the optimum.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StrategyEntry {
    /// The strategy.
    pub strategy: String,
    /// Its vehicle's exposure, E·m.
    pub exposure_e_m: f64,
    /// Whether its vehicle reached the goal.
    pub arrived: bool,
    /// Its gap to the optimum (arrived) or to the free-end optimum (not arrived), percent.
    pub gap_percent: Option<f64>,
}

/// What [`vehicle_optima`] computed: the document and the simulations behind it.
#[derive(Debug, Clone)]
pub struct VehicleOptima {
    /// optimal.json's body.
    pub document: OptimalDocument,
    /// Every registered strategy's run of the draw, in registry order.
    pub outcomes: Vec<RunOutcome>,
}

/// Each of the vehicles `chosen` of `world` (draw `run_index`): its optimum
/// (alone, every obstacle known, grid `options.h`) and free-end optimum
/// beside every strategy of `registry`, simulated alongside (on the current
/// rayon pool; the result does not depend on its threads). `tick`
/// is called once per strategy, once for the free-end table and once per
/// vehicle (`registry.strategies().len() + 1 + chosen.len()` in all).
pub fn vehicle_optima(
    world: &World,
    run_index: u64,
    chosen: &[usize],
    options: ReferenceOptions,
    registry: &Registry,
    tick: &(dyn Fn() + Sync),
) -> Result<VehicleOptima> {
    use rayon::prelude::*;
    let (scene, vehicles) = (world.reference_scene(), world.reference_vehicles());
    // The simulations, the free-end table and the optima do not depend on one another: all
    // side by side, each gathered in its own order.
    let (outcomes, (free_end, optima)) = rayon::join(
        || {
            registry
                .strategies()
                .par_iter()
                .map(|s| {
                    let o = simulate(world, s.as_ref(), run_index, &mut ());
                    tick();
                    o
                })
                .collect::<Result<Vec<_>>>()
        },
        || {
            rayon::join(
                || {
                    // The reference of a vehicle that runs out of time: moving for all of tf, ending anywhere.
                    let free_end = free_end_with_bound(&scene, &vehicles, FREE_END_H_M);
                    tick();
                    free_end
                },
                || {
                    chosen
                        .par_iter()
                        .map(|&j| {
                            let optimum = vehicle_optimum(&scene, &vehicles[j], options);
                            tick();
                            optimum
                        })
                        .collect::<Vec<_>>()
                },
            )
        },
    );
    let outcomes = outcomes?;
    let mut entries = Vec::with_capacity(chosen.len());
    for (&j, optimum) in chosen.iter().zip(optima) {
        let free = free_end[j].map(|f| f.0);
        entries.push(match optimum {
            Ok(o) => {
                let gap_of = |exposure: f64, arrived: bool| {
                    let reference = if arrived { Some(o.exposure_e_m) } else { free };
                    reference.map(|r| 100.0 * (exposure - r) / r)
                };
                let strategies = outcomes
                    .iter()
                    .map(|r| {
                        let v = &r.vehicles[j];
                        StrategyEntry {
                            strategy: r.strategy.clone(),
                            exposure_e_m: v.exposure_e_m,
                            arrived: v.arrived,
                            gap_percent: gap_of(v.exposure_e_m, v.arrived),
                        }
                    })
                    .collect();
                VehicleEntry::Found {
                    vehicle: j,
                    optimal: o,
                    free_end_e_m: free,
                    free_end_lower_bound_e_m: free_end[j].map(|f| f.1),
                    strategies,
                }
            }
            Err(e) => VehicleEntry::Missing { vehicle: j, error: e.to_string() },
        });
    }
    Ok(VehicleOptima { document: OptimalDocument { run_index, vehicles: entries }, outcomes })
}
