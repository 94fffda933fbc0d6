//! `silentrun optimal`: each vehicle's globally optimal path beside what every strategy achieved.

use anyhow::Result;
use silentrun::experiment::FREE_END_H_M;
use silentrun::io::write_atomic;
use silentrun::optimal::reference::{ReferenceOptions, free_end_with_bound, vehicle_optimum};
use silentrun::planner::Strategy;
use silentrun::sim::{NoRecording, World, simulate};
use std::path::Path;

/// Computes and prints the reference of one scenario draw; writes optimal.json and optimal_paths.csv.
pub fn run(world: &World, run_index: u64, vehicle: Option<usize>, options: ReferenceOptions, out: &Path) -> Result<()> {
    let n = world.vehicles.len();
    if let Some(j) = vehicle {
        anyhow::ensure!(j < n, "--vehicle {j}: the scenario has vehicles 0..{}", n.saturating_sub(1));
    }
    let outcomes: Vec<_> = Strategy::ALL.iter().map(|&s| simulate(world, s, run_index, &mut NoRecording)).collect();
    // The reference of a vehicle that runs out of time: moving for all of tf, ending anywhere.
    let free_end = free_end_with_bound(world, FREE_END_H_M);
    println!(
        "silentrun optimal: space-time optimum per vehicle (alone, obstacles known, grid {} m), exposure in E·m",
        options.h
    );
    println!(
        "  {:>7}  {:>10}  {:>9}  {:>9}  {:>9}  {}",
        "vehicle",
        "optimal",
        "free-end",
        "length km",
        "arrive h",
        Strategy::ALL.iter().map(|s| format!("{:>24}", s.name())).collect::<String>()
    );
    let mut report = Vec::new();
    let mut csv = String::from("vehicle,t_s,x_m,y_m\n");
    for j in (0..n).filter(|j| vehicle.is_none_or(|v| v == *j)) {
        let free = free_end[j].map(|f| f.0);
        match vehicle_optimum(world, j, options) {
            Ok(o) => {
                let gap_of = |v: &silentrun::metrics::VehicleMetrics| {
                    let reference = if v.arrived { Some(o.exposure_e_m) } else { free };
                    reference.map(|r| 100.0 * (v.exposure_e_m - r) / r)
                };
                let cells: String = outcomes
                    .iter()
                    .map(|r| {
                        let v = &r.vehicles[j];
                        let tag = if v.arrived { "" } else { "*" };
                        let gap = gap_of(v).map_or("     -".into(), |g| format!("{g:+6.0}"));
                        format!("{:>15.0} ({gap} %){tag:1}", v.exposure_e_m)
                    })
                    .collect();
                println!(
                    "  {j:>7}  {:>10.0}  {:>9}  {:>9.2}  {:>9.2}  {cells}",
                    o.exposure_e_m,
                    free.map_or("-".into(), |f| format!("{f:.0}")),
                    o.length_m / 1000.0,
                    o.arrival_time_s / 3600.0
                );
                for (t, q) in &o.path.points {
                    csv.push_str(&format!("{j},{t},{:.3},{:.3}\n", q.x, q.y));
                }
                report.push(serde_json::json!({
                    "vehicle": j,
                    "optimal": o,
                    "free_end_e_m": free,
                    "free_end_lower_bound_e_m": free_end[j].map(|f| f.1),
                    "strategies": outcomes.iter().map(|r| serde_json::json!({
                        "strategy": r.strategy,
                        "exposure_e_m": r.vehicles[j].exposure_e_m,
                        "arrived": r.vehicles[j].arrived,
                        "gap_percent": gap_of(&r.vehicles[j]),
                    })).collect::<Vec<_>>(),
                }));
            }
            Err(e) => {
                println!("  {j:>7}  no optimal path: {e}");
                report.push(serde_json::json!({ "vehicle": j, "error": e.to_string() }));
            }
        }
    }
    println!(
        "  * the strategy's vehicle did not reach its goal: its gap is to the free-end optimum (the least exposure of \
         moving from the start for all of tf and ending anywhere, grid {FREE_END_H_M} m)"
    );
    std::fs::create_dir_all(out)?;
    write_atomic(&out.join("optimal.json"), (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
    write_atomic(&out.join("optimal_paths.csv"), csv.as_bytes())?;
    println!("  outputs in {}", out.display());
    Ok(())
}
