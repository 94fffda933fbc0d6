//! End-to-end physics checks on small hand-built scenarios.

use silentrun::planner::guided::Guided;
use silentrun::planner::obstacle_avoidance::ObstacleAvoidance;
use silentrun::planner::potential_field::PotentialField;
use silentrun::registry::Registry;
use silentrun::scenario::{ScenarioSpec, resolve};
use silentrun::sim::{TrajectoryLog, World, simulate};

fn world(toml: &str) -> World {
    let spec = ScenarioSpec::from_toml_str(toml, "test scenario").unwrap();
    World::build(&resolve(&spec, 0).unwrap()).unwrap()
}

/// A straight run at distance d past one fixed sensor (α = 2, no cap) has
/// exposure ∫ K/(d² + x²) dx = K·π/d over an infinite line (km units; the
/// metric integrates over metres, hence ×1000).
#[test]
fn straight_pass_by_a_sensor_has_exposure_k_pi_over_d() {
    let (k, d_km, length_km, speed) = (10.0, 1.0, 400.0, 20.0);
    let toml = format!(
        r#"
        [region]
        width_km = {length_km}
        height_km = 20.0
        [time]
        end_s = {end}
        [detection]
        exposure_cap = inf
        [[sensors.list]]
        k = {k}
        alpha = 2.0
        noise_sigma = 0.0
        path = {{ kind = "fixed", at_km = [{half}, {sy}] }}
        [vehicles]
        speed_mps = {speed}
        [[vehicles.list]]
        start_km = [0.0, 10.0]
        course_deg = 90.0
        [planner]
        strategy = "obstacle-avoidance"
        boundary_repulsion = {{ eta = 200.0, rho0_km = 0.001 }}
        "#,
        end = length_km * 1000.0 / speed,
        half = length_km / 2.0,
        sy = 10.0 + d_km,
    );
    let w = world(&toml);
    let out = simulate(&w, &ObstacleAvoidance, 0, &mut ()).unwrap();
    let exposure = out.vehicles[0].exposure_e_m;
    let infinite_line = 1000.0 * k * std::f64::consts::PI / d_km;
    let finite_line = 1000.0 * k / d_km * 2.0 * (length_km / 2.0 / d_km).atan();
    assert!((exposure / finite_line - 1.0).abs() < 1e-3, "{exposure} vs finite line {finite_line}");
    assert!((exposure / infinite_line - 1.0).abs() < 5e-3, "{exposure} vs K·π/d {infinite_line}");
    assert!((out.vehicles[0].path_length_m - length_km * 1000.0).abs() < 1.0);
}

const ARENA: &str = r#"
    [region]
    width_km = 40.0
    height_km = 40.0
    [time]
    end_s = 21600.0
    [planner]
    goal_gain = 0.5
    w_exposure = 1000.0
"#;

/// A straight line to the goal that grazes an obstacle's corner (1 km clear,
/// inside ρ0): the vehicle senses it, deviates around it, and arrives.
#[test]
fn goes_around_an_obstacle_on_the_straight_line() {
    let toml = format!(
        "{ARENA}
        [[obstacles.list]]
        vertices_km = [[18.0, 16.0], [22.0, 16.0], [22.0, 24.0], [18.0, 24.0]]
        [[vehicles.list]]
        start_km = [8.0, 25.0]
        goal_km = [32.0, 25.0]
        "
    );
    let w = world(&toml);
    for s in Registry::builtin().strategies() {
        let strategy = s.name();
        let mut log = TrajectoryLog::default();
        let out = simulate(&w, s.as_ref(), 0, &mut log).unwrap();
        let v = &out.vehicles[0];
        assert!(v.arrived, "{strategy}: {:?}", v.outcome);
        assert_eq!(v.obstacle_entries, 0, "{strategy}");
        assert!(v.min_obstacle_clearance_m.unwrap() > 500.0, "{strategy}: {:?}", v.min_obstacle_clearance_m);
        // It learned of the obstacle only on the way (eq. 13).
        assert_eq!(log.rows[0].known_obstacles, 0);
        assert_eq!(log.rows.last().unwrap().known_obstacles, 1);
    }
}

/// A goal exactly behind an obstacle, on its axis of symmetry: the forces
/// balance on the axis, the vehicle stalls or oscillates, escapes by the
/// random walk, and still arrives.
#[test]
fn escapes_the_local_minimum_behind_a_symmetric_obstacle() {
    let toml = format!(
        "{ARENA}
        [[obstacles.list]]
        vertices_km = [[17.0, 14.0], [23.0, 14.0], [23.0, 26.0], [17.0, 26.0]]
        [[vehicles.list]]
        start_km = [6.0, 20.0]
        goal_km = [34.0, 20.0]
        [obstacles]
        sensing_range_km = 5.0
        "
    );
    let mut spec = ScenarioSpec::from_toml_str(&toml, "test").unwrap();
    spec.time.end_s = 12.0 * 3600.0; // time for a few escapes of growing length
    let w = World::build(&resolve(&spec, 0).unwrap()).unwrap();
    let out = simulate(&w, &ObstacleAvoidance, 0, &mut ()).unwrap();
    let v = &out.vehicles[0];
    assert!(v.local_minimum_escapes >= 1, "{v:?}");
    assert!(v.arrived, "{:?}", v.outcome);
    assert_eq!(v.obstacle_entries, 0);
}

/// Two vehicles head-on along one line: repulsion keeps them apart.
#[test]
fn head_on_vehicles_do_not_collide() {
    let toml = format!(
        "{ARENA}
        [[vehicles.list]]
        start_km = [8.0, 20.0]
        goal_km = [32.0, 20.0]
        [[vehicles.list]]
        start_km = [32.0, 20.0]
        goal_km = [8.0, 20.0]
        "
    );
    let w = world(&toml);
    for s in Registry::builtin().strategies() {
        let strategy = s.name();
        let out = simulate(&w, s.as_ref(), 0, &mut ()).unwrap();
        assert_eq!(out.fleet.collisions, 0, "{strategy}");
        assert!(out.fleet.min_separation_m.unwrap() > 1000.0, "{strategy}: {:?}", out.fleet.min_separation_m);
        assert_eq!(
            out.fleet.arrivals,
            2,
            "{strategy}: {:?}",
            out.vehicles.iter().map(|v| &v.outcome).collect::<Vec<_>>()
        );
    }
}

/// The potential field steers around a fixed sensor on the straight line;
/// obstacle avoidance drives through it and is detected.
#[test]
fn potential_field_avoids_a_sensor_that_obstacle_avoidance_meets() {
    let toml = format!(
        "{ARENA}
        [[sensors.list]]
        noise_sigma = 0.0
        path = {{ kind = \"fixed\", at_km = [20.0, 20.0] }}
        [[vehicles.list]]
        start_km = [8.0, 20.2]
        goal_km = [32.0, 20.2]
        "
    );
    let w = world(&toml);
    let pf = simulate(&w, &PotentialField, 0, &mut ()).unwrap();
    let oa = simulate(&w, &ObstacleAvoidance, 0, &mut ()).unwrap();
    assert!(oa.vehicles[0].detected);
    assert!(!pf.vehicles[0].detected);
    assert!(
        pf.vehicles[0].exposure_e_m < 0.5 * oa.vehicles[0].exposure_e_m,
        "{} vs {}",
        pf.vehicles[0].exposure_e_m,
        oa.vehicles[0].exposure_e_m
    );
}

/// In a uniform following current, minimum energy needs less power than in
/// a head current over the same straight track.
#[test]
fn power_uses_the_water_relative_velocity() {
    let base = |u: f64| {
        format!(
            "{ARENA}
            [[vehicles.list]]
            start_km = [8.0, 20.0]
            goal_km = [32.0, 20.0]
            [currents]
            source = \"uniform\"
            velocity_mps = [{u}, 0.0]
            "
        )
    };
    let follow = simulate(&world(&base(0.3)), &ObstacleAvoidance, 0, &mut ()).unwrap();
    let head = simulate(&world(&base(-0.3)), &ObstacleAvoidance, 0, &mut ()).unwrap();
    let (f, h) = (&follow.vehicles[0], &head.vehicles[0]);
    let t = f.time_under_way_s;
    // Straight track at 2 m/s: ‖q̇ − υ‖² = 1.7² or 2.3², times the time under way.
    assert!((f.power_m2_per_s / (1.7f64.powi(2) * t) - 1.0).abs() < 0.01, "{}", f.power_m2_per_s);
    assert!((h.power_m2_per_s / (2.3f64.powi(2) * h.time_under_way_s) - 1.0).abs() < 0.01, "{}", h.power_m2_per_s);
}

/// The guided strategy detours around a sensor on the straight line, replans
/// when it senses an obstacle in its way, and arrives without entering it.
#[test]
fn guided_goes_around_a_sensor_and_replans_around_a_sensed_obstacle() {
    let toml = r#"
        [region]
        width_km = 40.0
        height_km = 30.0
        [time]
        end_s = 21600.0
        [detection]
        exposure_cap = 1.5
        [[sensors.list]]
        noise_sigma = 0.0
        path = { kind = "fixed", at_km = [12.0, 15.0] }
        [obstacles]
        sensing_range_km = 5.0
        [[obstacles.list]]
        vertices_km = [[26.0, 12.0], [30.0, 12.0], [30.0, 18.0], [26.0, 18.0]]
        [[vehicles.list]]
        start_km = [4.0, 15.0]
        goal_km = [36.0, 15.0]
        [planner]
        strategy = "guided"
    "#;
    let w = world(toml);
    let mut log = TrajectoryLog::default();
    let guided = simulate(&w, &Guided, 0, &mut log).unwrap();
    let oa = simulate(&w, &ObstacleAvoidance, 0, &mut ()).unwrap();
    let g = &guided.vehicles[0];
    assert!(g.arrived, "{g:?}");
    assert_eq!(g.obstacle_entries, 0);
    assert!(!g.detected, "the straight line crosses the detection radius; the plan avoids it");
    assert!(
        g.exposure_e_m < 0.5 * oa.vehicles[0].exposure_e_m,
        "{} vs {}",
        g.exposure_e_m,
        oa.vehicles[0].exposure_e_m
    );
    // The obstacle was unknown at the start (14 km away), sensed on the way.
    let first = log.rows.first().unwrap();
    let last = log.rows.iter().rev().find(|r| r.moving).unwrap();
    assert_eq!(first.known_obstacles, 0);
    assert_eq!(last.known_obstacles, 1);
    // Passing the obstacle, the vehicle stays out of its 2 km planning clearance by most of it.
    let closest = log
        .rows
        .iter()
        .filter(|r| (26_000.0..=30_000.0).contains(&r.position.x))
        .map(|r| (r.position.y - 15_000.0).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 3_000.0 + 1_000.0, "passes {closest} m from the obstacle's axis");
}
