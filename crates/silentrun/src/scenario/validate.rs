//! Semantic checks of a parsed scenario. Every failure names the field and
//! says what is allowed.

use super::*;
use crate::checks::{Check, count_at_most, finite, non_negative, point, positive, range};
use crate::error::FieldError;
use crate::geometry::{ConvexPolygon, Region};
use crate::limits::*;

use crate::units::km_point as km;

fn inside_region(field: &str, p: [f64; 2], region: &Region) -> Check {
    point(field, p)?;
    if region.contains(km(p)) {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("[{}, {}] km lies outside S", p[0], p[1]),
            format!("give a point in [0, {}] x [0, {}] km", region.width / 1000.0, region.height / 1000.0),
        ))
    }
}

/// `v` is finite, > 0 and at most `max` (`unit` after the numbers, `why` the limit's reason).
fn positive_at_most(field: &str, v: f64, max: f64, unit: &str, why: &str) -> Check {
    positive(field, v)?;
    if v <= max {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("{v}{unit} exceeds the limit of {max}{unit} ({why})"),
            format!("give a value in (0, {max}]{unit}"),
        ))
    }
}

/// A speed in m/s: finite, ≥ 0 (> 0 when `strict`) and at most [`MAX_SPEED_MPS`].
fn speed(field: &str, v: f64, strict: bool) -> Check {
    if strict {
        positive(field, v)?
    } else {
        non_negative(field, v)?
    }
    if v <= MAX_SPEED_MPS {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("{v} m/s exceeds the limit of {MAX_SPEED_MPS} m/s (faster than any AUV or survey vessel)"),
            format!("give a speed in m/s of at most {MAX_SPEED_MPS} (REMUS 100: at most 2.5)"),
        ))
    }
}

/// Builds the obstacle polygons of an explicit list, naming the field on error.
pub(crate) fn obstacle_polygons(list: &[ObstacleSpec]) -> std::result::Result<Vec<ConvexPolygon>, FieldError> {
    list.iter()
        .enumerate()
        .map(|(i, o)| {
            count_at_most(&format!("obstacles.list[{i}].vertices_km"), o.vertices_km.len(), MAX_VERTICES, "vertices")?;
            ConvexPolygon::new(o.vertices_km.iter().map(|v| km(*v)).collect()).map_err(|e| {
                FieldError::new(
                    format!("obstacles.list[{i}].vertices_km"),
                    e.to_string(),
                    "list at least 3 distinct vertices of a convex polygon, in order around it",
                )
            })
        })
        .collect()
}

/// Checks every field of a parsed scenario.
pub fn validate(s: &ScenarioSpec) -> Check {
    let why = "an ocean basin; larger regions lose metre resolution";
    positive_at_most("region.width_km", s.region.width_km, MAX_REGION_KM, " km", why)?;
    positive_at_most("region.height_km", s.region.height_km, MAX_REGION_KM, " km", why)?;
    let region = s.region();
    match (s.region.centre_lat_deg, s.region.centre_lon_deg) {
        (None, None) => {}
        (Some(lat), Some(lon)) => {
            finite("region.centre_lat_deg", lat)?;
            finite("region.centre_lon_deg", lon)?;
            if !(-89.0..=89.0).contains(&lat) {
                return Err(FieldError::new(
                    "region.centre_lat_deg",
                    format!("{lat} is not a latitude away from the poles"),
                    "give degrees north in [-89, 89]",
                ));
            }
            if !(-180.0..=180.0).contains(&lon) {
                return Err(FieldError::new(
                    "region.centre_lon_deg",
                    format!("{lon} is not a longitude"),
                    "give degrees east in [-180, 180]",
                ));
            }
        }
        _ => {
            return Err(FieldError::new(
                "region",
                "only one of centre_lat_deg and centre_lon_deg is given",
                "give both, or neither",
            ));
        }
    }

    let why = "about 317 years either side of 0";
    crate::checks::within("time.start_s", s.time.start_s, -MAX_ABS_TIME_S, MAX_ABS_TIME_S, " s", why)?;
    crate::checks::within("time.end_s", s.time.end_s, -MAX_ABS_TIME_S, MAX_ABS_TIME_S, " s", why)?;
    if s.time.end_s <= s.time.start_s {
        return Err(FieldError::new(
            "time.end_s",
            format!("tf = {} s is not after t0 = {} s", s.time.end_s, s.time.start_s),
            "give end_s > start_s",
        ));
    }
    positive("time.step_s", s.time.step_s)?;
    let duration = s.time.end_s - s.time.start_s;
    if s.time.step_s > duration {
        return Err(FieldError::new(
            "time.step_s",
            "the step is longer than [t0, tf]",
            "give step_s <= end_s - start_s",
        ));
    }
    let steps = duration / s.time.step_s;
    if steps > MAX_STEPS {
        return Err(FieldError::new(
            "time.step_s",
            format!(
                "(tf - t0) / ts = {duration} s / {} s = {steps:.3e} planner steps exceed the limit of {MAX_STEPS:.0e} (about a minute of computing per vehicle per 10^8 steps, before sensors)",
                s.time.step_s
            ),
            format!("give step_s >= {} s or a shorter [t0, tf]", duration / MAX_STEPS),
        ));
    }
    let sensors = s.sensors.list.len().saturating_add(s.sensors.random.as_ref().map_or(0, |r| r.count));
    count_at_most("sensors", sensors, MAX_SENSORS, "sensors (explicit and random)")?;
    let obstacles = s.obstacles.list.len().saturating_add(s.obstacles.random.as_ref().map_or(0, |r| r.count));
    count_at_most("obstacles", obstacles, MAX_OBSTACLES, "obstacles (explicit and random)")?;
    count_at_most("vehicles", s.fleet_size(), MAX_VEHICLES, "vehicles (explicit and random)")?;
    let evaluations = steps * s.fleet_size() as f64 * sensors.max(1) as f64;
    if evaluations > MAX_SENSOR_EVALUATIONS {
        return Err(FieldError::new(
            "time.step_s",
            format!(
                "a run would evaluate {evaluations:.3e} sensor energies ({steps:.3e} steps x {} vehicles x {sensors} sensors), over the limit of {MAX_SENSOR_EVALUATIONS:.0e} (about 30 min of one core at 20 ns each)",
                s.fleet_size()
            ),
            "give a longer step_s, a shorter [t0, tf], or fewer vehicles or sensors",
        ));
    }

    s.detection.validate()?;
    for (i, sensor) in s.sensors.list.iter().enumerate() {
        sensor.validate(&format!("sensors.list[{i}]"))?;
    }
    if let Some(r) = &s.sensors.random {
        crate::sensors::check_constants("sensors.random", r.k, r.alpha)?;
        non_negative("sensors.random.noise_sigma", r.noise_sigma)?;
        range("sensors.random.speed_mps", r.speed_mps)?;
        speed("sensors.random.speed_mps[1]", r.speed_mps[1], false)?;
        let diag = (region.width.powi(2) + region.height.powi(2)).sqrt();
        if r.speed_mps[0] * duration >= diag {
            return Err(FieldError::new(
                "sensors.random.speed_mps",
                "at the slowest speed a sensor would cross all of S before tf",
                "lower the speeds so that a straight path over [t0, tf] fits in S",
            ));
        }
    }

    positive("obstacles.sensing_range_km", s.obstacles.sensing_range_km)?;
    let polygons = obstacle_polygons(&s.obstacles.list)?;
    for (i, p) in polygons.iter().enumerate() {
        if let Some(j) = p.vertices().iter().position(|v| !region.contains(*v)) {
            return Err(FieldError::new(
                format!("obstacles.list[{i}].vertices_km"),
                format!("vertex {j} lies outside S"),
                "keep every obstacle inside S",
            ));
        }
    }
    if let Some(r) = &s.obstacles.random {
        positive("obstacles.random.size_km", r.size_km)?;
        let smallest = MIN_OBSTACLE_SIZE_FRACTION * s.region.width_km.max(s.region.height_km);
        if r.size_km < smallest {
            return Err(FieldError::new(
                "obstacles.random.size_km",
                format!("{} km is too small to be told from a point at the scale of S", r.size_km),
                format!("give size_km >= {smallest} km (1e-5 of S's largest side)"),
            ));
        }
        non_negative("obstacles.random.clearance_km", r.clearance_km)?;
        if r.size_km >= s.region.width_km.min(s.region.height_km) {
            return Err(FieldError::new(
                "obstacles.random.size_km",
                "a square this large does not fit in S",
                "give a smaller size",
            ));
        }
    }

    let v = &s.vehicles;
    speed("vehicles.speed_mps", v.speed_mps, true)?;
    // vehicles.max_turn_rate_deg_s is checked by the kinematic model, the one that reads it.
    positive("vehicles.goal_tolerance_m", v.goal_tolerance_m)?;
    // vehicles.sub_step_s is checked by the vehicle model that integrates with
    // it (see `VehicleModel::validate`): the kinematic model has none.
    non_negative("vehicles.collision_distance_m", v.collision_distance_m)?;
    if s.fleet_size() == 0 {
        return Err(FieldError::new(
            "vehicles",
            "the fleet is empty",
            "add [[vehicles.list]] entries or a [vehicles.random] block with count >= 1",
        ));
    }
    for (i, veh) in v.list.iter().enumerate() {
        let f = format!("vehicles.list[{i}]");
        inside_region(&format!("{f}.start_km"), veh.start_km, &region)?;
        if let Some(g) = veh.goal_km {
            inside_region(&format!("{f}.goal_km"), g, &region)?;
        }
        match (veh.goal_km, veh.course_deg) {
            (None, None) => {
                return Err(FieldError::new(
                    f,
                    "the vehicle has neither a goal nor a course",
                    "give goal_km = [x, y] or course_deg (clockwise from north)",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(FieldError::new(
                    f,
                    "the vehicle has both a goal and a course (goal_km and course_deg)",
                    "give goal_km to steer to a goal, or course_deg to keep a course without one, not both",
                ));
            }
            (_, Some(c)) => finite(&format!("{f}.course_deg"), c)?,
            _ => {}
        }
        if let Some(sp) = veh.speed_mps {
            speed(&format!("{f}.speed_mps"), sp, true)?;
        }
        for (j, poly) in polygons.iter().enumerate() {
            if poly.contains(km(veh.start_km)) {
                return Err(FieldError::new(
                    format!("{f}.start_km"),
                    format!("the start lies inside obstacles.list[{j}]"),
                    "move the start or the obstacle",
                ));
            }
            if let Some(g) = veh.goal_km.filter(|g| poly.contains(km(*g))) {
                return Err(FieldError::new(
                    format!("{f}.goal_km"),
                    format!("the goal [{}, {}] km lies inside obstacles.list[{j}]", g[0], g[1]),
                    "move the goal or the obstacle",
                ));
            }
        }
    }
    if let Some(r) = &v.random {
        range("vehicles.random.goal_distance_km", r.goal_distance_km)?;
        non_negative("vehicles.random.margin_km", r.margin_km)?;
        non_negative("vehicles.random.quiet_start_s", r.quiet_start_s)?;
        if !(0.0..=1.0).contains(&r.contested_fraction) {
            return Err(FieldError::new(
                "vehicles.random.contested_fraction",
                format!("{} is not a share", r.contested_fraction),
                "give a value from 0 to 1",
            ));
        }
        if r.goal_distance_km[0] <= 0.0 {
            return Err(FieldError::new("vehicles.random.goal_distance_km", "the minimum is 0", "give a minimum > 0"));
        }
        let reach_km = v.speed_mps * duration / 1000.0;
        if r.goal_distance_km[0] > reach_km {
            return Err(FieldError::new(
                "vehicles.random.goal_distance_km",
                format!("every goal would be out of reach: {reach_km:.1} km can be covered in [t0, tf]"),
                "lower the distances, raise speed_mps or lengthen [t0, tf]",
            ));
        }
        if 2.0 * r.margin_km >= s.region.width_km.min(s.region.height_km) {
            return Err(FieldError::new(
                "vehicles.random.margin_km",
                "the margin leaves no room in S",
                "give a smaller margin",
            ));
        }
    }

    s.planner.validate()?;
    planner_grids(s, &[s.planner.strategy.as_str()])?;
    s.currents.validate(s.region.centre_lat_deg.is_some())?;
    if let Some(planning) = &s.planning_currents {
        planning.validate(s.region.centre_lat_deg.is_some()).map_err(|mut e| {
            e.field = e.field.replacen("currents", "planning_currents", 1);
            e
        })?;
    }
    Ok(())
}

/// The planners' grids over S fit in memory ([`crate::limits::MAX_GRID_BYTES`]),
/// estimated before any is allocated, for a run of each of `strategies`: the
/// navigation attraction keeps one navigation function per vehicle; a
/// wavefront escape (any steering strategy) and a guided plan (`guided` only)
/// build one grid at a time per worker thread (counted once).
pub fn planner_grids(s: &ScenarioSpec, strategies: &[&str]) -> Check {
    let region = &crate::geometry::Region { width: s.region.width_km * 1000.0, height: s.region.height_km * 1000.0 };
    let guided = if strategies.contains(&"guided") { 1.0 } else { 0.0 };
    use crate::limits::{NAVIGATION_BYTES_PER_NODE, OPTIMAL_BYTES_PER_NODE, grid_request};
    use crate::planner::potential_field::AttractionKind;
    let p = &s.planner;
    let vehicles = s.fleet_size().max(1) as f64;
    let navigation_per_vehicle =
        if p.potential_field.attraction == AttractionKind::Navigation { vehicles } else { 0.0 };
    let grids = [
        (
            "planner.potential_field.navigation_resolution_m",
            p.potential_field.navigation_resolution_m,
            NAVIGATION_BYTES_PER_NODE * navigation_per_vehicle,
        ),
        (
            "planner.local_minima.wavefront_resolution_m",
            p.local_minima.wavefront_resolution_m,
            NAVIGATION_BYTES_PER_NODE,
        ),
        ("planner.guided.resolution_m", p.guided.resolution_m, OPTIMAL_BYTES_PER_NODE * guided),
    ];
    for (field, h, bytes_per_node) in grids {
        if bytes_per_node > 0.0 {
            grid_request(field, *region, h, bytes_per_node).map_err(|message| {
                let (value, fix) = message.split_once("; ").unwrap_or((message.as_str(), "give a coarser grid"));
                FieldError::new(field, value.to_string(), fix.to_string())
            })?;
        }
    }
    Ok(())
}
