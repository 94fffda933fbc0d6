//! `silentrun optimal`: each vehicle's globally optimal path beside what every strategy achieved.

use anyhow::Result;
use silentrun::io::write_atomic;
use silentrun::optimal::reference::{ReferenceOptions, vehicle_optimum};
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
    println!(
        "silentrun optimal: space-time optimum per vehicle (alone, obstacles known, grid {} m), exposure in E·m",
        options.h
    );
    println!(
        "  {:>7}  {:>10}  {:>9}  {:>9}  {}",
        "vehicle",
        "optimal",
        "length km",
        "arrive h",
        Strategy::ALL.iter().map(|s| format!("{:>24}", s.name())).collect::<String>()
    );
    let mut report = Vec::new();
    let mut csv = String::from("vehicle,t_s,x_m,y_m\n");
    for j in (0..n).filter(|j| vehicle.is_none_or(|v| v == *j)) {
        match vehicle_optimum(world, j, options) {
            Ok(o) => {
                let cells: String = outcomes
                    .iter()
                    .map(|r| {
                        let v = &r.vehicles[j];
                        let gap = 100.0 * (v.exposure_e_m - o.exposure_e_m) / o.exposure_e_m;
                        let tag = if v.arrived { "" } else { "*" };
                        format!("{:>15.0} ({:+6.0} %){tag:1}", v.exposure_e_m, gap)
                    })
                    .collect();
                println!(
                    "  {j:>7}  {:>10.0}  {:>9.2}  {:>9.2}  {cells}",
                    o.exposure_e_m,
                    o.length_m / 1000.0,
                    o.arrival_time_s / 3600.0
                );
                for (t, q) in &o.path.points {
                    csv.push_str(&format!("{j},{t},{:.3},{:.3}\n", q.x, q.y));
                }
                report.push(serde_json::json!({
                    "vehicle": j,
                    "optimal": o,
                    "strategies": outcomes.iter().map(|r| serde_json::json!({
                        "strategy": r.strategy,
                        "exposure_e_m": r.vehicles[j].exposure_e_m,
                        "arrived": r.vehicles[j].arrived,
                        "gap_percent": 100.0 * (r.vehicles[j].exposure_e_m - o.exposure_e_m) / o.exposure_e_m,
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
        "  * the strategy's vehicle did not reach its goal: its path is not one of the paths the optimum ranges over"
    );
    std::fs::create_dir_all(out)?;
    write_atomic(&out.join("optimal.json"), (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
    write_atomic(&out.join("optimal_paths.csv"), csv.as_bytes())?;
    println!("  outputs in {}", out.display());
    Ok(())
}
