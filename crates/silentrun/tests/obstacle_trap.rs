//! The classic trap of potential fields: a goal straight behind an obstacle. With
//! `planner.potential_field.obstacle_circulation` the vehicle goes round and arrives; with the
//! paper's repulsion alone (and the wavefront escapes) it does not, in the same time.

use silentrun::planner::potential_field::PotentialField;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{World, simulate};

fn trap(circulation: f64) -> String {
    format!(
        "seed = 1\n[region]\nwidth_km = 40.0\nheight_km = 24.0\n[time]\nend_s = 14400.0\n\
         [[obstacles.list]]\nvertices_km = [[18.0, 10.0], [22.0, 10.0], [22.0, 14.0], [18.0, 14.0]]\n\
         [[vehicles.list]]\nstart_km = [10.0, 12.0]\ngoal_km = [30.0, 12.0]\n\
         [planner.potential_field]\nobstacle_circulation = {circulation}\n[currents]\nsource = \"none\"\n"
    )
}

#[test]
fn a_goal_behind_an_obstacle_is_reached_with_the_circulation_and_not_without() {
    let outcome = |c: f64| {
        let spec = ScenarioSpec::from_toml_str(&trap(c), "trap.toml").unwrap();
        let world = World::build(&resolve_named(&spec, 0, "trap.toml").unwrap()).unwrap();
        simulate(&world, &PotentialField, 0, &mut ()).unwrap()
    };
    let with = outcome(0.5);
    let v = &with.vehicles[0];
    assert!(v.arrived && v.obstacle_entries == 0, "with the circulation: {v:?}");
    let without = outcome(0.0);
    let v = &without.vehicles[0];
    assert!(!v.arrived, "without it the vehicle should stay trapped: {v:?}");
}
