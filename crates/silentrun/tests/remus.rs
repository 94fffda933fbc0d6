//! The REMUS 100 model inside the simulator.

use silentrun::experiment::compare;
use silentrun::planner::minimum_energy;
use silentrun::planner::obstacle_avoidance::{self, ObstacleAvoidance};
use silentrun::planner::potential_field::{self, PotentialField};
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec, resolve};
use silentrun::sim::{TrajectoryLog, World, simulate};

fn remus_default() -> ScenarioSpec {
    let mut spec = ScenarioSpec::paper_default();
    spec.vehicles.vehicle = "remus100".into();
    spec
}

/// With `vehicle = "remus100"` the default compare still meets the engine's acceptance.
#[test]
fn remus_fleet_meets_the_table_one_acceptance() {
    let mut spec = remus_default();
    spec.seed = 1;
    let report = compare(&spec, DEFAULT_SCENARIO_NAME, 20, &|| {}).unwrap();
    let by = |s: &str| report.summary.iter().find(|x| x.strategy == s).unwrap();
    let (pf, me, oa) = (by(potential_field::NAME), by(minimum_energy::NAME), by(obstacle_avoidance::NAME));
    assert!(pf.exposure_mean_e_m.mean <= 0.6 * me.exposure_mean_e_m.mean.min(oa.exposure_mean_e_m.mean));
    assert!(pf.detections.mean <= 0.5 * me.detections.mean.min(oa.detections.mean));
    assert!(pf.power_total_m2_per_s.mean <= 1.15 * me.power_total_m2_per_s.mean);
    for s in [pf, me, oa] {
        assert_eq!((s.collisions_total, s.obstacle_entries_total), (0, 0), "{}", s.strategy);
    }
}

/// Halving the default sub-step changes the metrics by less than 0.1 %.
#[test]
fn default_sub_step_is_converged() {
    let mut spec = remus_default();
    spec.time.end_s = 3600.0;
    spec.vehicles.random.as_mut().unwrap().goal_distance_km = [5.0, 6.0];
    let metrics = |sub: f64| {
        let mut s = spec.clone();
        s.vehicles.sub_step_s = sub;
        let w = World::build(&resolve(&s, 0).unwrap()).unwrap();
        simulate(&w, &PotentialField, 0, &mut ()).fleet
    };
    let (a, b) = (metrics(0.05), metrics(0.025));
    for (name, x, y) in [
        ("exposure", a.exposure_total_e_m, b.exposure_total_e_m),
        ("power", a.power_total_m2_per_s, b.power_total_m2_per_s),
        ("path", a.path_length_total_m, b.path_length_total_m),
    ] {
        assert!(((x - y) / y).abs() < 1e-3, "{name}: {x} vs {y}");
    }
}

/// Trajectories carry the actuators, and a REMUS vehicle keeps its 2 m/s over ground.
#[test]
fn remus_rows_carry_telemetry_and_hold_ground_speed() {
    let mut spec = remus_default();
    spec.time.end_s = 1800.0;
    spec.vehicles.random.as_mut().unwrap().goal_distance_km = [3.0, 3.5];
    let w = World::build(&resolve(&spec, 0).unwrap()).unwrap();
    let mut log = TrajectoryLog::default();
    let out = simulate(&w, &ObstacleAvoidance, 0, &mut log);
    let settled: Vec<_> = log.rows.iter().filter(|r| r.moving && r.t > 120.0).collect();
    assert!(!settled.is_empty());
    for r in &settled {
        let d = r.telemetry.expect("REMUS rows have telemetry");
        assert!(d.rpm > 0.0 && d.rpm <= 2430.0 && d.rudder_deg.abs() <= 13.6 + 1e-9);
    }
    let mean_speed = settled.iter().map(|r| r.velocity.norm()).sum::<f64>() / settled.len() as f64;
    assert!((mean_speed - 2.0).abs() < 0.02, "mean ground speed {mean_speed}");
    assert!(out.vehicles.iter().all(|v| v.propeller_saturated_s >= 0.0));
}
