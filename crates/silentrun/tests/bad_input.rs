//! Every class of bad input gets an error that names the file and the field.

use silentrun::scenario::{DEFAULT_SCENARIO_TOML, ScenarioSpec, resolve_named};

const FILE: &str = "my-scenario.toml";

fn minimal() -> String {
    r#"
[region]
width_km = 40.0
height_km = 30.0

[time]
end_s = 3600.0

[[obstacles.list]]
vertices_km = [[10.0, 10.0], [14.0, 10.0], [14.0, 14.0], [10.0, 14.0]]

[[vehicles.list]]
start_km = [2.0, 2.0]
goal_km = [6.0, 3.0]
"#
    .to_string()
}

/// Parses `text` and returns the error message, asserting that it names the
/// file and every one of `needles`.
fn error_of(text: &str, needles: &[&str]) -> String {
    let err = ScenarioSpec::from_toml_str(text, FILE).expect_err("the scenario should be rejected").to_string();
    assert!(err.contains(FILE), "no file name in: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
    err
}

#[test]
fn the_minimal_scenario_is_valid() {
    ScenarioSpec::from_toml_str(&minimal(), FILE).unwrap();
}

#[test]
fn unknown_field_is_named_with_its_line() {
    let text = minimal().replace("end_s = 3600.0", "end_s = 3600.0\nstep_size = 2.0");
    let err = error_of(&text, &["step_size", "line 8"]);
    assert!(err.contains("step_s"), "the message lists the allowed fields: {err}");
}

#[test]
fn mistyped_field_in_a_nested_table() {
    error_of(&minimal().replace("goal_km", "gaol_km"), &["gaol_km"]);
}

#[test]
fn wrong_type_is_named() {
    error_of(&minimal().replace("width_km = 40.0", "width_km = \"forty\""), &["width_km", "line 3"]);
}

#[test]
fn nan_and_infinity_are_rejected() {
    error_of(&minimal().replace("width_km = 40.0", "width_km = nan"), &["region.width_km", "finite"]);
    error_of(&minimal().replace("end_s = 3600.0", "end_s = inf"), &["time.end_s", "finite"]);
    error_of(&minimal().replace("start_km = [2.0, 2.0]", "start_km = [2.0, -inf]"), &["vehicles.list[0].start_km[1]"]);
}

#[test]
fn zero_or_negative_where_a_positive_is_needed() {
    error_of(&minimal().replace("height_km = 30.0", "height_km = 0.0"), &["region.height_km", "> 0"]);
    error_of(&(minimal() + "[vehicles]\nspeed_mps = -2.0\n"), &["vehicles.speed_mps", "not positive"]);
    error_of(&minimal().replace("end_s = 3600.0", "end_s = 3600.0\nstep_s = 0.0"), &["time.step_s"]);
}

#[test]
fn empty_fleet() {
    let text = minimal().replace("[[vehicles.list]]\nstart_km = [2.0, 2.0]\ngoal_km = [6.0, 3.0]\n", "[vehicles]\n");
    error_of(&text, &["`vehicles`", "empty"]);
}

#[test]
fn start_or_goal_outside_the_region() {
    error_of(
        &minimal().replace("start_km = [2.0, 2.0]", "start_km = [50.0, 2.0]"),
        &["vehicles.list[0].start_km", "outside S"],
    );
    error_of(&minimal().replace("goal_km = [6.0, 3.0]", "goal_km = [6.0, 31.0]"), &["vehicles.list[0].goal_km"]);
}

#[test]
fn start_or_goal_inside_an_obstacle() {
    error_of(
        &minimal().replace("start_km = [2.0, 2.0]", "start_km = [12.0, 12.0]"),
        &["vehicles.list[0].start_km", "inside obstacles.list[0]"],
    );
    error_of(
        &minimal().replace("goal_km = [6.0, 3.0]", "goal_km = [11.0, 13.0]"),
        &["vehicles.list[0].goal_km", "inside obstacles.list[0]"],
    );
}

#[test]
fn non_convex_or_degenerate_polygons() {
    let dart = "vertices_km = [[10.0, 10.0], [12.0, 11.0], [14.0, 10.0], [12.0, 14.0]]";
    let square = "vertices_km = [[10.0, 10.0], [14.0, 10.0], [14.0, 14.0], [10.0, 14.0]]";
    error_of(&minimal().replace(square, dart), &["obstacles.list[0].vertices_km", "not convex"]);
    let line = "vertices_km = [[10.0, 10.0], [12.0, 10.0], [14.0, 10.0]]";
    error_of(&minimal().replace(square, line), &["obstacles.list[0].vertices_km", "degenerate"]);
    let two = "vertices_km = [[10.0, 10.0], [12.0, 10.0]]";
    error_of(&minimal().replace(square, two), &["obstacles.list[0].vertices_km", "at least 3"]);
    let outside = "vertices_km = [[10.0, 10.0], [44.0, 10.0], [14.0, 14.0]]";
    error_of(&minimal().replace(square, outside), &["obstacles.list[0].vertices_km", "outside S"]);
}

#[test]
fn end_not_after_start() {
    error_of(&minimal().replace("end_s = 3600.0", "end_s = 3600.0\nstart_s = 3600.0"), &["time.end_s", "not after"]);
}

#[test]
fn waypoints_out_of_order() {
    let text = minimal()
        + r#"
[[sensors.list]]
path = { kind = "waypoints", points = [{ t_s = 10.0, at_km = [1.0, 1.0] }, { t_s = 5.0, at_km = [2.0, 2.0] }] }
"#;
    error_of(&text, &["sensors.list[0].path.points[1].t_s", "increasing"]);
}

#[test]
fn unknown_sensor_path_kind() {
    let text = minimal() + "\n[[sensors.list]]\npath = { kind = \"spiral\", at_km = [1.0, 1.0] }\n";
    error_of(&text, &["spiral", "fixed"]);
}

#[test]
fn vehicle_without_goal_or_course() {
    error_of(&minimal().replace("goal_km = [6.0, 3.0]", ""), &["vehicles.list[0]", "course_deg"]);
}

#[test]
fn unreachable_random_goals() {
    let text = DEFAULT_SCENARIO_TOML.replace("goal_distance_km = [30.0, 34.5]", "goal_distance_km = [50.0, 60.0]");
    error_of(&text, &["vehicles.random.goal_distance_km", "out of reach"]);
}

#[test]
fn impossible_random_draws_are_reported_not_looped_forever() {
    let text = DEFAULT_SCENARIO_TOML.replace("count = 3\nsize_km = 4.0", "count = 3\nsize_km = 60.0");
    let spec = ScenarioSpec::from_toml_str(&text, FILE).unwrap();
    let err = resolve_named(&spec, 0, FILE).unwrap_err().to_string();
    assert!(err.contains(FILE) && err.contains("obstacles.random"), "{err}");
}

#[test]
fn unreadable_path_names_the_path() {
    let err = ScenarioSpec::load(std::path::Path::new("/no/such/dir/scenario.toml")).unwrap_err().to_string();
    assert!(err.contains("/no/such/dir/scenario.toml"), "{err}");
}

#[test]
fn malformed_toml_names_line_and_column() {
    let err = error_of("[region\nwidth_km = 1", &["line 1", "column"]);
    assert!(!err.is_empty());
}

#[test]
fn currents_from_files_need_a_place_and_known_files() {
    let file_currents = "\n[currents]\nsource = \"file\"\npaths = [\"totals.nc\"]\n";
    error_of(&(minimal() + file_currents), &["region.centre_lat_deg", "on the Earth"]);
    let placed =
        minimal().replace("height_km = 30.0", "height_km = 30.0\ncentre_lat_deg = 39.0\ncentre_lon_deg = -73.0");
    ScenarioSpec::from_toml_str(&(placed.clone() + file_currents), FILE).unwrap();
    error_of(&(placed.clone() + &file_currents.replace("totals.nc", "totals.grib")), &["currents.paths[0]", ".nc"]);
    error_of(
        &(placed.clone() + &file_currents.replace("totals.nc", "radials.ruv") + "model = \"grid\"\n"),
        &["currents.paths[0]", "network"],
    );
    error_of(&(placed.clone() + file_currents + "start_time = \"yesterday\"\n"), &["currents.start_time", "ISO 8601"]);
    error_of(&(placed.clone() + file_currents + "hidden = 0\n"), &["currents.hidden"]);
    error_of(
        &(placed.clone() + file_currents + "error_space = \"normalised\"\n"),
        &["normalised", "original", "normalized"],
    );
    for space in ["original", "normalized"] {
        ScenarioSpec::from_toml_str(&(placed.clone() + file_currents + &format!("error_space = \"{space}\"\n")), FILE)
            .unwrap();
    }
    error_of(&placed.replace("centre_lat_deg = 39.0", "centre_lat_deg = 95.0"), &["region.centre_lat_deg"]);
    error_of(&placed.replace("centre_lat_deg = 39.0\n", ""), &["`region`", "both"]);
}

#[test]
fn a_missing_or_corrupt_data_file_is_named_when_the_world_is_built() {
    let dir = std::env::temp_dir().join(format!("silentrun-bad-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let corrupt = dir.join("corrupt.nc");
    std::fs::write(&corrupt, b"CDF\x01 this is not really netcdf").unwrap();
    for (path, needle) in [(dir.join("absent.nc"), "absent.nc"), (corrupt.clone(), "corrupt.nc")] {
        let text = minimal()
            .replace("height_km = 30.0", "height_km = 30.0\ncentre_lat_deg = 39.0\ncentre_lon_deg = -73.0")
            + &format!("\n[currents]\nsource = \"file\"\npaths = [\"{}\"]\n", path.display());
        let spec = ScenarioSpec::from_toml_str(&text, FILE).unwrap();
        let explicit = resolve_named(&spec, 0, FILE).unwrap();
        let err = silentrun::sim::World::build(&explicit).unwrap_err().to_string();
        assert!(err.contains(needle), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn guided_planner_settings_are_checked() {
    let bad = |table: &str| format!("{}\n[planner.guided]\n{table}\n", minimal());
    error_of(&bad("resolution_m = 10.0"), &["planner.guided.resolution_m", "250-1000 m"]);
    error_of(&bad("gain = 0.0"), &["planner.guided.gain", "> 0"]);
    error_of(&bad("clearance_km = nan"), &["planner.guided.clearance_km"]);
    error_of(&bad("repulsion_range_km = 0.0"), &["planner.guided.repulsion_range_km", "> 0"]);
    error_of(&bad("lookahead = 1.0"), &["lookahead"]);
    error_of(&format!("{}\n[planner]\nstrategy = \"guidance\"\n", minimal()), &["guidance", "guided"]);
}

// ---- Issue 12: never crash, never silently wrong ----

#[test]
fn sizes_speeds_times_and_counts_have_physical_limits() {
    // A continent-sized typo: refused before any geometry is built (it used to panic).
    let err = error_of(&minimal().replace("width_km = 40.0", "width_km = 1e8"), &["region.width_km", "10000"]);
    assert!(err.contains("give a value in (0, 10000] km"), "{err}");
    error_of(&minimal().replace("height_km = 30.0", "height_km = 1e5"), &["region.height_km", "10000"]);
    // 10^9 steps of 1 s: the step count and the fix are stated.
    let err = error_of(&minimal().replace("end_s = 3600.0", "end_s = 1e9"), &["time.step_s", "planner steps"]);
    assert!(err.contains("1e8") && err.contains("give step_s >= 10"), "{err}");
    error_of(&minimal().replace("end_s = 3600.0", "end_s = 1e11"), &["time.end_s", "317 years"]);
    // Speeds: the fleet's, a vehicle's own, a sensor's.
    error_of(
        &minimal().replace("[[vehicles.list]]", "[vehicles]\nspeed_mps = 1e6\n\n[[vehicles.list]]"),
        &["vehicles.speed_mps", "20 m/s", "give a speed"],
    );
    error_of(
        &minimal().replace("goal_km = [6.0, 3.0]", "goal_km = [6.0, 3.0]\nspeed_mps = 25.0"),
        &["vehicles.list[0].speed_mps", "20 m/s"],
    );
    let sensor = "[[sensors.list]]\npath = { kind = \"linear\", from_km = [20.0, 20.0], velocity_mps = [300.0, 0.0] }\n\n[[vehicles.list]]";
    error_of(&minimal().replace("[[vehicles.list]]", sensor), &["sensors.list[0].path.velocity_mps", "20 m/s"]);
    error_of(
        &minimal().replace("[[vehicles.list]]", "[vehicles]\nmax_turn_rate_deg_s = 1e9\n\n[[vehicles.list]]"),
        &["vehicles.max_turn_rate_deg_s", "360"],
    );
    error_of(
        &minimal().replace("goal_km = [6.0, 3.0]", "goal_km = [6.0, 3.0]\nmax_turn_rate_deg_s = 0.0"),
        &["vehicles.list[0].max_turn_rate_deg_s", "(0, 360]"],
    );
    // A REMUS 100 steers by its rudder: the kinematic turn rate is not its setting to blame.
    let remus = minimal().replace(
        "[[vehicles.list]]",
        "[vehicles]\nvehicle = \"remus100\"\nspeed_mps = 1.5\nmax_turn_rate_deg_s = 1e9\n\n[[vehicles.list]]",
    );
    ScenarioSpec::from_toml_str(&remus, FILE).expect("a setting the model does not read is not an error");
    // Sensor constants: E_tot must stay finite even with no cap.
    let sensor_with = |extra: &str| {
        let s = format!(
            "[[sensors.list]]\n{extra}\npath = {{ kind = \"fixed\", at_km = [20.0, 20.0] }}\n\n[[vehicles.list]]"
        );
        minimal().replace("[[vehicles.list]]", &s)
    };
    error_of(&sensor_with("k = 1e300"), &["sensors.list[0].k", "1e12"]);
    error_of(&sensor_with("alpha = 100.0"), &["sensors.list[0].alpha", "(0, 8]"]);
    error_of(
        &minimal().replace("[[vehicles.list]]", "[sensors.random]\ncount = 3\nalpha = 9.0\n\n[[vehicles.list]]"),
        &["sensors.random.alpha", "(0, 8]"],
    );
    // Counts.
    error_of(
        &minimal().replace("[[vehicles.list]]", "[sensors.random]\ncount = 1000000\n\n[[vehicles.list]]"),
        &["sensors", "10000", "at most"],
    );
    error_of(
        &minimal().replace(
            "[[vehicles.list]]",
            "[vehicles.random]\ncount = 5000\ngoal_distance_km = [1.0, 2.0]\nmargin_km = 1.0\n\n[[vehicles.list]]",
        ),
        &["vehicles", "1000"],
    );
    // A tiny random square in a large region: refused, not a panic.
    let big = minimal().replace("width_km = 40.0", "width_km = 9000.0").replace(
        "[[vehicles.list]]",
        "[obstacles.random]\ncount = 1\nsize_km = 1e-9\nclearance_km = 0.0\n\n[[vehicles.list]]",
    );
    error_of(&big, &["obstacles.random.size_km", "too small"]);
}

#[test]
fn points_are_exactly_two_numbers_and_a_vehicle_has_a_goal_or_a_course() {
    let three = minimal().replace("[14.0, 10.0], [14.0, 14.0]", "[14.0, 10.0, 3.0], [14.0, 14.0]");
    error_of(&three, &["vertices_km", "expected 2 numbers [x, y], found 3"]);
    error_of(&minimal().replace("start_km = [2.0, 2.0]", "start_km = [2.0]"), &["start_km", "found 1"]);
    error_of(
        &minimal().replace("goal_km = [6.0, 3.0]", "goal_km = [6.0, 3.0]\ncourse_deg = 90.0"),
        &["vehicles.list[0]", "both a goal and a course", "not both"],
    );
}

#[test]
fn a_self_intersecting_obstacle_is_named_with_its_crossing_edges() {
    let bow_tie = minimal().replace(
        "[[10.0, 10.0], [14.0, 10.0], [14.0, 14.0], [10.0, 14.0]]",
        "[[10.0, 10.0], [14.0, 14.0], [14.0, 10.0], [10.0, 14.0]]",
    );
    let err = error_of(&bow_tie, &["obstacles.list[0].vertices_km", "self-intersecting", "edge 0", "edge 2"]);
    assert!(!err.contains("collinear"), "{err}");
}

#[test]
fn the_sub_step_is_checked_only_for_the_model_that_uses_it() {
    let remus = |extra: &str| {
        minimal()
            .replace("[[vehicles.list]]", &format!("[vehicles]\nvehicle = \"remus100\"\n{extra}\n\n[[vehicles.list]]"))
    };
    let err =
        error_of(&remus("sub_step_s = 0.5"), &["vehicles.sub_step_s", "stability limit", "give sub_step_s in (0, 0.2"]);
    assert!(err.contains("diverge"), "{err}");
    error_of(&remus("sub_step_s = 0.3"), &["vehicles.sub_step_s"]);
    ScenarioSpec::from_toml_str(&remus("sub_step_s = 0.2"), FILE).expect("0.2 s is within the limit");
    // A REMUS 100 cannot be commanded past its top speed through the water.
    error_of(&remus("speed_mps = 3.0"), &["vehicles.speed_mps", "top speed", "2.5"]);
    // The kinematic model has no sub-step: the setting is not blamed.
    let kinematic = minimal().replace("[[vehicles.list]]", "[vehicles]\nsub_step_s = 0.5\n\n[[vehicles.list]]");
    ScenarioSpec::from_toml_str(&kinematic, FILE).expect("the kinematic model ignores sub_step_s");
}

#[test]
fn a_parse_error_on_a_huge_line_prints_a_short_excerpt() {
    let long = format!("{}\nnote = \"{}\"\n", minimal(), "x".repeat(1_000_000));
    let err = error_of(&long, &["note", "characters cut"]);
    assert!(err.len() < 3_000, "{} characters", err.len());
    let mut line = "width_km = 40.0".to_string();
    line.push_str(&" ".repeat(500_000));
    line.push_str("oops");
    let err = error_of(&minimal().replace("width_km = 40.0", &line), &["line 3", "characters cut"]);
    assert!(err.len() < 3_000, "{} characters", err.len());
}

#[test]
fn the_potential_fields_encounter_horizon_deadline_fade_and_circulation_are_checked() {
    let bad = |line: &str| format!("{}\n[planner.potential_field]\n{line}\n", minimal());
    ScenarioSpec::from_toml_str(&bad("sensor_encounter_s = 900.0\ndeadline_fade_km = 2.0"), FILE).unwrap();
    for field in ["sensor_encounter_s", "deadline_fade_km", "obstacle_circulation"] {
        for v in ["-1.0", "nan", "inf"] {
            error_of(&bad(&format!("{field} = {v}")), &[&format!("planner.potential_field.{field}")]);
        }
    }
}

/// A small scenario of one random vehicle, with `line` in its `[vehicles.random]` block.
fn one_random_vehicle_with(line: &str) -> String {
    format!(
        "[region]\nwidth_km = 20.0\nheight_km = 20.0\n\n[time]\nend_s = 600.0\n\n[vehicles.random]\ncount = 1\ngoal_distance_km = [1.0, 1.1]\nmargin_km = 1.0\n{line}\n"
    )
}

#[test]
fn a_negative_or_nan_quiet_start_window_is_refused() {
    let draw = |v: &str| one_random_vehicle_with(&format!("quiet_start_s = {v}"));
    ScenarioSpec::from_toml_str(&draw("600.0"), FILE).unwrap();
    error_of(&draw("-1.0"), &["vehicles.random.quiet_start_s"]);
    error_of(&draw("nan"), &["vehicles.random.quiet_start_s"]);
}

#[test]
fn a_contested_fraction_outside_0_to_1_is_refused() {
    let draw = |v: &str| one_random_vehicle_with(&format!("contested_fraction = {v}"));
    ScenarioSpec::from_toml_str(&draw("0.6"), FILE).unwrap();
    for v in ["-0.1", "1.5", "nan", "inf"] {
        error_of(&draw(v), &["vehicles.random.contested_fraction"]);
    }
}

#[test]
fn a_failed_draw_names_the_rule_that_failed_and_its_fix() {
    // Sixty loud sensors over a small region: no start is quiet.
    let text = r#"
[region]
width_km = 20.0
height_km = 20.0

[time]
end_s = 600.0

[sensors.random]
count = 60
k = 1e6
speed_mps = [0.0, 0.0]

[vehicles.random]
count = 1
goal_distance_km = [1.0, 1.1]
margin_km = 1.0
"#;
    let spec = ScenarioSpec::from_toml_str(text, FILE).unwrap();
    let err = resolve_named(&spec, 0, FILE).unwrap_err().to_string();
    assert!(err.contains("vehicles.random") && err.contains("quiet start"), "{err}");
    assert!(err.contains("detection.threshold") && !err.contains("margin_km"), "{err}");
    // A margin that leaves the goals no room: the margin is named.
    let text = text
        .replace("count = 60\nk = 1e6", "count = 0")
        .replace("end_s = 600.0", "end_s = 36000.0")
        .replace("goal_distance_km = [1.0, 1.1]\nmargin_km = 1.0", "goal_distance_km = [26.0, 26.5]\nmargin_km = 1.0");
    let spec = ScenarioSpec::from_toml_str(&text, FILE).unwrap();
    let err = resolve_named(&spec, 0, FILE).unwrap_err().to_string();
    assert!(err.contains("margin:") && err.contains("margin_km"), "{err}");
}

mod divergence {
    use silentrun::currents::NoCurrent;
    use silentrun::planner::potential_field::PotentialField;
    use silentrun::registry::Registry;
    use silentrun::scenario::{ScenarioSpec, resolve_named};
    use silentrun::sim::{World, simulate};
    use silentrun::vehicle::remus100::Remus100;
    use silentrun::vehicle::{Vehicle, VehicleInit, VehicleModel};
    use std::sync::Arc;

    /// A REMUS 100 registered without its sub-step check: what a model with
    /// a wrong limit, or a bug, would let through.
    #[derive(Debug)]
    struct Unchecked(Remus100);

    impl VehicleModel for Unchecked {
        fn name(&self) -> &str {
            "unchecked-remus"
        }
        fn build(&self, init: &VehicleInit) -> Box<dyn Vehicle> {
            self.0.build(init)
        }
    }

    #[test]
    fn a_diverging_integration_stops_the_run_with_the_setting_to_blame() {
        let text = super::minimal().replace(
            "[[vehicles.list]]",
            "[vehicles]\nvehicle = \"unchecked-remus\"\nsub_step_s = 1.0\n\n[[vehicles.list]]",
        );
        let registry = Registry::builtin().with_vehicle_model(Arc::new(Unchecked(Remus100::default())));
        let spec = ScenarioSpec::from_toml_str_in(&text, super::FILE, &registry).unwrap();
        let explicit = resolve_named(&spec, 0, super::FILE).unwrap();
        let world = World::build_in(&explicit, Arc::new(NoCurrent), &registry).unwrap();
        let err = simulate(&world, &PotentialField, 0, &mut ()).expect_err("1 s diverges").to_string();
        for needle in [super::FILE, "vehicles.sub_step_s", "diverged", "vehicle 0", "give a smaller sub_step_s"] {
            assert!(err.contains(needle), "`{needle}` missing from: {err}");
        }
    }
}

#[test]
fn planner_grids_that_cannot_fit_are_refused_before_allocating() {
    // An ocean basin, 5000 km across, at grid spacings that are fine for the paper's 50 km.
    let with = |table: &str, line: &str| {
        minimal()
            .replace("width_km = 40.0\nheight_km = 30.0", "width_km = 5000.0\nheight_km = 5000.0")
            .replace("[[vehicles.list]]", &format!("[{table}]\n{line}\n\n[[vehicles.list]]"))
    };
    let guided = with("planner", "strategy = \"guided\"\n[planner.guided]\nresolution_m = 100.0");
    let err = error_of(&guided, &["planner.guided.resolution_m", "GiB", "give"]);
    assert!(err.contains("estimate"), "{err}");
    // A compare that runs guided checks it too, before any simulation.
    let spec = ScenarioSpec::from_toml_str(&with("planner.guided", "resolution_m = 100.0"), FILE).expect("not guided");
    let err = silentrun::scenario::planner_grids(&spec, &["potential-field", "guided"]).unwrap_err().to_string();
    assert!(err.contains("planner.guided.resolution_m"), "{err}");
    error_of(
        &with("planner.local_minima", "wavefront_resolution_m = 50.0"),
        &["planner.local_minima.wavefront_resolution_m"],
    );
    // The navigation attraction keeps one grid per vehicle: counted only when it is on.
    let fine = "navigation_resolution_m = 300.0";
    ScenarioSpec::from_toml_str(&with("planner.potential_field", fine), FILE).expect("unused grid is not sized");
    error_of(
        &with("planner.potential_field", &format!("attraction = \"navigation\"\n{fine}")),
        &["planner.potential_field.navigation_resolution_m"],
    );
}

#[test]
fn optimal_references_that_cannot_fit_are_refused_before_the_compare() {
    let mut spec = ScenarioSpec::paper_default();
    let options = silentrun::optimal::reference::ReferenceOptions::default();
    silentrun::experiment::check_optimal_request(&spec, options).expect("the default fits");
    spec.time.end_s = spec.time.start_s + 1e8;
    let err = silentrun::experiment::check_optimal_request(&spec, options).unwrap_err().to_string();
    assert!(err.contains("free-end") && err.contains("without --optimal"), "{err}");
}
