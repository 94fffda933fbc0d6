//! `RunOutput::sensor_records` and `obstacle_records` are the rows of the
//! folder's sensors.csv and obstacles.csv (the Python package hands them out
//! without writing a folder).

use silentrun::output::RunOutput;
use silentrun::output::csv_rows::to_csv;
use silentrun::planner::potential_field::PotentialField;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{TrajectoryLog, World, simulate};
use std::sync::Arc;

#[test]
fn sensor_and_obstacle_records_are_the_folders_csv_files() {
    let spec = ScenarioSpec::from_toml_str(include_str!("fixtures/small.toml"), "small.toml").unwrap();
    let explicit = resolve_named(&spec, 0, "small.toml").unwrap();
    let world = World::build(&explicit).unwrap();
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, &PotentialField, 0, &mut log).unwrap();
    let run =
        RunOutput::from_simulation(world, Arc::new(PotentialField), &log.rows, &outcome, "small.toml", 0).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run.write(dir.path()).unwrap();
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    // 3 sensors (one fixed: one waypoint per sensor at least), 1 square obstacle.
    let sensors = run.sensor_records();
    assert!(sensors.len() >= 3);
    assert_eq!(run.obstacle_records().len(), 4);
    assert_eq!(to_csv(&sensors), read("sensors.csv"));
    assert_eq!(to_csv(&run.obstacle_records()), read("obstacles.csv"));
    assert_eq!(to_csv(run.records()), read("trajectories.csv"));
}

/// Counts the steps an observer is told of.
#[derive(Default)]
struct Steps(usize);

impl silentrun::sim::Observer for Steps {
    fn stepped(&mut self, _: &silentrun::sim::Stepped<'_>) {
        self.0 += 1;
    }
}

/// `RunOutput::simulate` (records converted on the pool while the simulation
/// goes on) gives the records, outcome and folder bytes of a `TrajectoryLog`
/// turned into records afterwards, whatever the pool's threads, and tells its
/// observer every step.
#[test]
fn records_made_beside_the_simulation_are_the_logs() {
    // On the Earth, so every record carries a geodesic; long enough for several chunks.
    let mut spec = ScenarioSpec::from_toml_str(include_str!("fixtures/small.toml"), "small.toml").unwrap();
    spec.region.centre_lat_deg = Some(39.05);
    spec.region.centre_lon_deg = Some(-73.4);
    let explicit = resolve_named(&spec, 0, "small.toml").unwrap();
    let world = World::build(&explicit).unwrap();
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, &PotentialField, 0, &mut log).unwrap();
    assert!(log.rows.len() > 3 * silentrun::output::RECORD_CHUNK_ROWS, "{} rows", log.rows.len());
    let logged =
        RunOutput::from_simulation(world, Arc::new(PotentialField), &log.rows, &outcome, "small.toml", 0).unwrap();
    assert!(logged.records().iter().all(|r| r.lon_deg.is_some()));
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let world = World::build(&explicit).unwrap();
        let mut steps = Steps::default();
        let (streamed, o) =
            pool.install(|| RunOutput::simulate(world, Arc::new(PotentialField), 0, "small.toml", &mut steps)).unwrap();
        assert_eq!(streamed.records(), logged.records(), "{threads} threads");
        assert_eq!(o, outcome);
        assert!(steps.0 > 0);
        assert_eq!(to_csv(streamed.records()), to_csv(logged.records()));
        // The folders: trajectories.csv from the lines formatted beside the simulation, the
        // other from the records when written; the GeoJSON's features serialised in parallel.
        let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        pool.install(|| streamed.write(a.path())).unwrap();
        logged.write(b.path()).unwrap();
        for name in ["trajectories.csv", "run.geojson", "manifest.json"] {
            let (x, y) = (std::fs::read(a.path().join(name)).unwrap(), std::fs::read(b.path().join(name)).unwrap());
            assert!(x == y, "{name} differs with {threads} threads");
        }
        let text = std::fs::read_to_string(a.path().join("trajectories.csv")).unwrap();
        assert_eq!(text, to_csv(logged.records()), "the csv crate's text");
        let geo: geojson::FeatureCollection = std::fs::read_to_string(a.path().join("run.geojson"))
            .unwrap()
            .parse::<geojson::GeoJson>()
            .unwrap()
            .try_into()
            .unwrap();
        let whole = serde_json::to_string(&geo).unwrap() + "\n";
        assert_eq!(std::fs::read_to_string(a.path().join("run.geojson")).unwrap(), whole, "serde_json's own text");
    }
}
