//! run.geojson: a run on the Earth, for a GIS, a chart plotter or a mission
//! planner (RFC 7946: WGS84 longitude, latitude in degrees).
//!
//! Points go from S's metres to WGS84 through the scenario's geographic frame
//! ([`RegionFrame`]: the azimuthal equidistant projection about S's centre on
//! the WGS84 ellipsoid, the frame the current data are read in). Straight
//! lines of S are not straight in longitude and latitude, so every line is
//! written densely enough for a GIS's straight segments to stay on it: the
//! vehicles' paths at every planner step, sensor tracks every minute, the
//! sides of S every kilometre. Coordinates are rounded to 10⁻⁸ degrees
//! (about 1 mm); a vehicle path's are trajectories.csv's own `lon_deg`,
//! `lat_deg`, so the two files agree to the digit.
//!
//! Features, each with a `kind` property: `region` (S, a polygon),
//! `obstacle` (polygons), `sensor_track` (line strings with `times_s`),
//! `vehicle_path` (line strings with `times_s` and the vehicle's metrics),
//! `start` and `goal` (points), `detection` (points where a vehicle was
//! first detected, with the time).

use super::csv_rows::TrajectoryRecord;
use super::number_text::{fixed_value, scientific_value};
use super::run::RunOutput;
use crate::frames::GeoTable;
use crate::geometry::Vec2;
use geojson::{Feature, FeatureCollection, Geometry, JsonObject, JsonValue, Position, Value};
use rayon::prelude::*;

/// Sampling step of sensor tracks, s.
const SENSOR_TRACK_STEP_S: f64 = 60.0;
/// Sampling step along the sides of S, m.
const REGION_SIDE_STEP_M: f64 = 1000.0;

/// Longitude, latitude of `q`, rounded to 10⁻⁸ degrees.
fn position(frame: &GeoTable, q: Vec2) -> Position {
    let p = frame.to_geographic(q);
    let round = |d: f64| (d * 1e8).round() / 1e8;
    vec![round(p.lon_deg), round(p.lat_deg)]
}

fn feature(geometry: Value, properties: JsonObject) -> Feature {
    Feature {
        bbox: None,
        geometry: Some(Geometry::new(geometry)),
        id: None,
        properties: Some(properties),
        foreign_members: None,
    }
}

fn props(kind: &str, pairs: impl IntoIterator<Item = (&'static str, JsonValue)>) -> JsonObject {
    let mut o = JsonObject::new();
    o.insert("kind".into(), JsonValue::from(kind));
    for (k, v) in pairs {
        o.insert(k.into(), v);
    }
    o
}

/// A closed ring through `vertices`, counter-clockwise as RFC 7946 asks of exterior rings.
fn ring(frame: &GeoTable, vertices: &[Vec2]) -> Vec<Position> {
    let area2: f64 = (0..vertices.len())
        .map(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    let mut pts: Vec<Vec2> = vertices.to_vec();
    if area2 < 0.0 {
        pts.reverse();
    }
    let mut out: Vec<Position> = pts.iter().map(|&q| position(frame, q)).collect();
    out.push(out[0].clone());
    out
}

/// The points of the segment a → b every `step` metres or less, a included, b not.
fn densify(a: Vec2, b: Vec2, step: f64) -> impl Iterator<Item = Vec2> {
    let n = ((b - a).norm() / step).ceil().max(1.0) as usize;
    (0..n).map(move |k| a + (b - a) * (k as f64 / n as f64))
}

/// The run's GeoJSON, or None when the scenario does not place S on the Earth.
pub fn run_geojson(run: &RunOutput) -> Option<FeatureCollection> {
    let world = &run.world;
    let frame = world.geo_table()?;
    let mut features = Vec::new();

    let (w, h) = (world.region.width, world.region.height);
    let corners = [Vec2::new(0.0, 0.0), Vec2::new(w, 0.0), Vec2::new(w, h), Vec2::new(0.0, h)];
    let side: Vec<Vec2> = (0..4).flat_map(|i| densify(corners[i], corners[(i + 1) % 4], REGION_SIDE_STEP_M)).collect();
    features.push(feature(
        Value::Polygon(vec![ring(frame, &side)]),
        props("region", [("width_m", w.into()), ("height_m", h.into())]),
    ));

    for (i, o) in world.obstacles.iter().enumerate() {
        features.push(feature(
            Value::Polygon(vec![ring(frame, o.vertices())]),
            props("obstacle", [("obstacle", i.into())]),
        ));
    }

    let (t0, tf) = (world.t0, world.t_final());
    let steps = ((tf - t0) / SENSOR_TRACK_STEP_S).ceil().max(1.0) as usize;
    let times: Vec<f64> = (0..=steps).map(|k| (t0 + k as f64 * SENSOR_TRACK_STEP_S).min(tf)).collect();
    for (i, sensor) in world.network.sensors().iter().enumerate() {
        let line = times.iter().map(|&t| position(frame, sensor.trajectory.position(t))).collect();
        features.push(feature(
            Value::LineString(line),
            props("sensor_track", [("sensor", i.into()), ("times_s", times.clone().into())]),
        ));
    }

    // The vehicles' rows of trajectories.csv, vehicle by vehicle, in time
    // order: their longitudes and latitudes are the file's own numbers, so
    // the GeoJSON and the CSV agree to the digit (and no geodesic is
    // computed twice).
    let mut rows_of: Vec<Vec<&TrajectoryRecord>> = vec![Vec::new(); world.vehicles.len()];
    for r in run.records() {
        rows_of[r.vehicle].push(r);
    }
    let file_position = |r: &TrajectoryRecord| match (r.lon_deg, r.lat_deg) {
        (Some(lon), Some(lat)) => vec![fixed_value(lon, 8), fixed_value(lat, 8)],
        _ => position(frame, Vec2::new(fixed_value(r.x_m, 3), fixed_value(r.y_m, 3))),
    };
    // Vehicle by vehicle on the pool, in order (the paths are most of the file).
    let per_vehicle: Vec<Vec<Feature>> = rows_of
        .par_iter()
        .zip(&run.metrics.vehicles)
        .enumerate()
        .map(|(j, (rows, m))| {
            let mut features = Vec::with_capacity(4);
            let line: Vec<Position> = rows.iter().map(|r| file_position(r)).collect();
            let times: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
            // A line string needs two positions; a vehicle that never moved is its start point.
            let geometry = if line.len() >= 2 { Value::LineString(line) } else { Value::Point(line[0].clone()) };
            features.push(feature(
                geometry,
                props(
                    "vehicle_path",
                    [
                        ("vehicle", j.into()),
                        ("strategy", run.metrics.strategy.clone().into()),
                        ("arrived", m.arrived.into()),
                        ("exposure_e_m", m.exposure_e_m.into()),
                        ("detected", m.detected.into()),
                        ("path_length_m", m.path_length_m.into()),
                        ("times_s", times.into()),
                    ],
                ),
            ));
            let setup = &world.vehicles[j];
            features.push(feature(Value::Point(position(frame, setup.start)), props("start", [("vehicle", j.into())])));
            if let Some(goal) = setup.goal {
                features.push(feature(Value::Point(position(frame, goal)), props("goal", [("vehicle", j.into())])));
            }
            if let Some(r) = rows.iter().find(|r| r.detection) {
                let e_noisy = r.e_noisy.map(|e| scientific_value(e, 6));
                features.push(feature(
                    Value::Point(file_position(r)),
                    props("detection", [("vehicle", j.into()), ("t_s", r.t_s.into()), ("e_noisy", e_noisy.into())]),
                ));
            }
            features
        })
        .collect();
    features.extend(per_vehicle.into_iter().flatten());

    let mut foreign = JsonObject::new();
    foreign.insert("silentrun_version".into(), crate::VERSION.into());
    // S's centre exactly (it is the frame's origin), not through the table.
    let c = frame.frame().to_geographic(Vec2::new(w / 2.0, h / 2.0));
    foreign.insert(
        "frame".into(),
        serde_json::json!({
            "projection": "azimuthal equidistant about S's centre on the WGS84 ellipsoid (geographiclib)",
            "centre_lat_deg": c.lat_deg,
            "centre_lon_deg": c.lon_deg,
            "x_m, y_m": "metres east and north of S's south-west corner",
        }),
    );
    Some(FeatureCollection { bbox: None, features, foreign_members: Some(foreign) })
}

/// Writes `collection` as serde_json writes it, compact, with the features
/// serialised side by side on the pool (the same bytes: each feature's text is
/// spliced into the collection's own, written without them).
pub fn write_geojson(out: &mut dyn std::io::Write, collection: &FeatureCollection) -> std::io::Result<()> {
    let features: Vec<Vec<u8>> = collection.features.par_iter().map(serde_json::to_vec).collect::<Result<_, _>>()?;
    let shell = FeatureCollection {
        bbox: collection.bbox.clone(),
        features: Vec::new(),
        foreign_members: collection.foreign_members.clone(),
    };
    let shell = serde_json::to_vec(&shell)?;
    const EMPTY: &[u8] = b"\"features\":[]";
    let at = shell
        .windows(EMPTY.len())
        .position(|w| w == EMPTY)
        .map(|i| i + EMPTY.len() - 1)
        .ok_or_else(|| std::io::Error::other("the GeoJSON collection's text has no feature list"))?;
    out.write_all(&shell[..at])?;
    for (i, f) in features.iter().enumerate() {
        if i > 0 {
            out.write_all(b",")?;
        }
        out.write_all(f)?;
    }
    out.write_all(&shell[at..])
}
