//! The REMUS 100 model inside the simulator.

use silentrun::experiment::compare_in;
use silentrun::planner::minimum_energy;
use silentrun::planner::obstacle_avoidance::{self, ObstacleAvoidance};
use silentrun::planner::potential_field::{self, PotentialField};
use silentrun::registry::Registry;
use silentrun::scenario::{DEFAULT_SCENARIO_NAME, ScenarioSpec, resolve};
use silentrun::sim::{TrajectoryLog, World, simulate};

fn remus_default() -> ScenarioSpec {
    let mut spec = ScenarioSpec::paper_default();
    spec.vehicles.vehicle = "remus100".into();
    spec
}

/// With `vehicle = "remus100"` the default compare, seed 1, meets the same
/// requirements on arrivals and against minimum energy as the kinematic fleet.
#[test]
fn remus_fleet_meets_the_table_one_requirements() {
    let mut spec = remus_default();
    spec.seed = 1;
    let three = Registry::builtin()
        .strategies_named(
            &[potential_field::NAME.into(), minimum_energy::NAME.into(), obstacle_avoidance::NAME.into()],
            "test",
        )
        .unwrap();
    let report = compare_in(&Registry::builtin(), &spec, DEFAULT_SCENARIO_NAME, 20, &three, &|| {}).unwrap();
    let by = |s: &str| report.summary.iter().find(|x| x.strategy == s).unwrap();
    assert!(by(potential_field::NAME).arrival_rate >= 0.97, "{:?}", by(potential_field::NAME));
    for name in [minimum_energy::NAME, obstacle_avoidance::NAME] {
        assert!(by(name).arrival_rate >= 0.95, "{name}: {:?}", by(name));
    }
    let pf = report.paired.iter().find(|p| p.strategy == potential_field::NAME).unwrap();
    assert!(pf.exposure_ratio.unwrap() <= 0.6, "{pf:?}");
    assert!(pf.detection_ratio.unwrap() <= 0.25, "{pf:?}");
    assert!(pf.power_ratio.unwrap() <= 1.15, "{pf:?}");
    for s in &report.summary {
        assert_eq!((s.collisions_total, s.obstacle_entries_total, s.boundary_exits_total), (0, 0, 0), "{}", s.strategy);
    }
}

/// Halving the default sub-step changes the metrics by less than 0.1 %.
#[test]
fn default_sub_step_is_converged() {
    let mut spec = remus_default();
    spec.time.end_s = 3600.0;
    // Goals this near cannot be contested (from a quiet start to a quiet goal, a straight run that
    // meets θ is at least 8 km long).
    let random = spec.vehicles.random.as_mut().unwrap();
    random.goal_distance_km = [5.0, 6.0];
    random.contested_fraction = 0.0;
    let metrics = |sub: f64| {
        let mut s = spec.clone();
        s.vehicles.sub_step_s = sub;
        let w = World::build(&resolve(&s, 0).unwrap()).unwrap();
        simulate(&w, &PotentialField, 0, &mut ()).unwrap().fleet
    };
    let default = ScenarioSpec::paper_default().vehicles.sub_step_s;
    let (a, b) = (metrics(default), metrics(0.5 * default));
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
    let random = spec.vehicles.random.as_mut().unwrap();
    random.goal_distance_km = [3.0, 3.5];
    random.contested_fraction = 0.0; // too near to be contested
    let w = World::build(&resolve(&spec, 0).unwrap()).unwrap();
    let mut log = TrajectoryLog::default();
    let out = simulate(&w, &ObstacleAvoidance, 0, &mut log).unwrap();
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
