//! Outputs on the Earth: run.geojson and the lon/lat columns of the CSVs,
//! read back as a GIS would and checked against an independent geodesic
//! computation (geographiclib's inverse problem from S's centre), within a
//! centimetre.

use geographiclib_rs::{Geodesic, InverseGeodesic};
use silentrun::output::{GEOJSON_FILE, RunOutput};
use silentrun::planner::potential_field::PotentialField;
use silentrun::scenario::{ScenarioSpec, resolve_named};
use silentrun::sim::{TrajectoryLog, World, simulate};
use std::sync::Arc;

/// The shared small scenario (tests/fixtures/small.toml), 24 × 20 km.
const SMALL: &str = include_str!("fixtures/small.toml");

/// The small scenario placed on the Earth at (lat, lon).
fn placed(lat: f64, lon: f64) -> String {
    SMALL.replace("[region]\n", &format!("[region]\ncentre_lat_deg = {lat}\ncentre_lon_deg = {lon}\n"))
}

fn write_run(toml: &str, dir: &std::path::Path) -> World {
    let spec = ScenarioSpec::from_toml_str(toml, "small.toml").unwrap();
    let explicit = resolve_named(&spec, 0, "small.toml").unwrap();
    let world = World::build(&explicit).unwrap();
    let mut log = TrajectoryLog::default();
    let outcome = simulate(&world, &PotentialField, 0, &mut log).unwrap();
    let again = World::build(&explicit).unwrap();
    RunOutput::from_simulation(world, Arc::new(PotentialField), &log.rows, &outcome, "small.toml", 0)
        .unwrap()
        .write(dir)
        .unwrap();
    again
}

/// S's metres of (lon, lat): east and north of S's centre by the geodesic
/// from it (azimuthal equidistant), plus the centre's offset from the corner.
fn independent_xy(world: &World, lat0: f64, lon0: f64, lon: f64, lat: f64) -> (f64, f64) {
    let (s12, azi1, _, _): (f64, f64, f64, f64) = Geodesic::wgs84().inverse(lat0, lon0, lat, lon);
    let a = azi1.to_radians();
    (world.region.width / 2.0 + s12 * a.sin(), world.region.height / 2.0 + s12 * a.cos())
}

fn coords(v: &serde_json::Value) -> (f64, f64) {
    (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

#[test]
fn geojson_puts_every_point_where_the_frame_says_within_a_centimetre() {
    let (lat0, lon0) = (39.05, -73.4);
    let dir = tempfile::tempdir().unwrap();
    let world = write_run(&placed(lat0, lon0), dir.path());
    let text = std::fs::read_to_string(dir.path().join(GEOJSON_FILE)).unwrap();
    let geo: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(geo["type"], "FeatureCollection");
    let features = geo["features"].as_array().unwrap();
    let of_kind = |k: &str| features.iter().filter(move |f| f["properties"]["kind"] == k).collect::<Vec<_>>();

    // Starts and goals: known points of the scenario.
    for (kind, points) in [
        ("start", world.vehicles.iter().map(|v| v.start).collect::<Vec<_>>()),
        ("goal", { world.vehicles.iter().filter_map(|v| v.goal).collect() }),
    ] {
        let found = of_kind(kind);
        assert_eq!(found.len(), points.len(), "{kind}");
        for (f, q) in found.iter().zip(&points) {
            assert_eq!(f["geometry"]["type"], "Point");
            let (lon, lat) = coords(&f["geometry"]["coordinates"]);
            let (x, y) = independent_xy(&world, lat0, lon0, lon, lat);
            assert!((x - q.x).hypot(y - q.y) < 0.01, "{kind} {q:?}: ({x}, {y}) from ({lon}, {lat})");
        }
    }

    // Paths: one line string per vehicle, its first point the start, every point at the
    // trajectories.csv row's position (and at its lon/lat columns).
    let csv = std::fs::read_to_string(dir.path().join("trajectories.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let paths = of_kind("vehicle_path");
    assert_eq!(paths.len(), world.vehicles.len());
    let mut checked = 0;
    for p in &paths {
        let j = p["properties"]["vehicle"].as_u64().unwrap() as usize;
        let line = p["geometry"]["coordinates"].as_array().unwrap();
        let times = p["properties"]["times_s"].as_array().unwrap();
        let mine: Vec<&csv::StringRecord> =
            rows.iter().filter(|r| r[col("vehicle")].parse::<usize>().unwrap() == j).collect();
        assert_eq!(line.len(), mine.len());
        assert_eq!(times.len(), mine.len());
        for (k, (c, r)) in line.iter().zip(&mine).enumerate().step_by(97) {
            let (lon, lat) = coords(c);
            let (x, y) = independent_xy(&world, lat0, lon0, lon, lat);
            let (xr, yr): (f64, f64) = (r[col("x_m")].parse().unwrap(), r[col("y_m")].parse().unwrap());
            assert!((x - xr).hypot(y - yr) < 0.01, "vehicle {j} row {k}: ({x}, {y}) vs ({xr}, {yr})");
            let (lon_c, lat_c): (f64, f64) = (r[col("lon_deg")].parse().unwrap(), r[col("lat_deg")].parse().unwrap());
            assert!((lon_c - lon).abs() < 2e-8 && (lat_c - lat).abs() < 2e-8, "{lon_c} {lat_c} vs {lon} {lat}");
            assert_eq!(times[k].as_f64().unwrap(), r[col("t_s")].parse::<f64>().unwrap());
            checked += 1;
        }
        let (lon, lat) = coords(&line[0]);
        let (x, y) = independent_xy(&world, lat0, lon0, lon, lat);
        assert!((x - world.vehicles[j].start.x).hypot(y - world.vehicles[j].start.y) < 0.01);
    }
    assert!(checked > 20, "{checked} points checked");

    // S, the obstacles, the sensors: closed counter-clockwise rings and one track per sensor.
    let region = of_kind("region");
    assert_eq!(region.len(), 1);
    let ring = region[0]["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.first(), ring.last(), "a closed ring");
    let area2: f64 =
        ring.windows(2).map(|w| coords(&w[0]).0 * coords(&w[1]).1 - coords(&w[1]).0 * coords(&w[0]).1).sum();
    assert!(area2 > 0.0, "counter-clockwise (RFC 7946)");
    let (lon, lat) = coords(&ring[0]);
    let (x, y) = independent_xy(&world, lat0, lon0, lon, lat);
    assert!(x.hypot(y) < 0.01, "the ring starts at S's south-west corner: ({x}, {y})");
    assert_eq!(of_kind("obstacle").len(), world.obstacles.len());
    assert_eq!(of_kind("sensor_track").len(), world.network.sensors().len());
    // The manifest lists the file, so a folder missing it reads as incomplete.
    let manifest = std::fs::read_to_string(dir.path().join("manifest.json")).unwrap();
    assert!(manifest.contains(GEOJSON_FILE), "{manifest}");
    // And the folder reads back.
    RunOutput::load(dir.path()).unwrap();
}

#[test]
fn a_region_not_on_the_earth_writes_no_geojson_and_empty_lon_lat() {
    let dir = tempfile::tempdir().unwrap();
    write_run(SMALL, dir.path());
    assert!(!dir.path().join(GEOJSON_FILE).exists());
    let csv = std::fs::read_to_string(dir.path().join("sensors.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("sensor,k,alpha,noise_sigma,t_s,x_m,y_m,lon_deg,lat_deg"));
    assert!(lines.next().unwrap().ends_with(",,"), "{csv}");
    RunOutput::load(dir.path()).unwrap();
}
