//! Semantic checks of a parsed scenario. Every failure names the field and
//! says what is allowed.

use super::*;
use crate::checks::{Check, finite, non_negative, point, positive, range};
use crate::error::FieldError;
use crate::geometry::{ConvexPolygon, Region};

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

/// Builds the obstacle polygons of an explicit list, naming the field on error.
pub(crate) fn obstacle_polygons(list: &[ObstacleSpec]) -> std::result::Result<Vec<ConvexPolygon>, FieldError> {
    list.iter()
        .enumerate()
        .map(|(i, o)| {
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
    positive("region.width_km", s.region.width_km)?;
    positive("region.height_km", s.region.height_km)?;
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

    finite("time.start_s", s.time.start_s)?;
    finite("time.end_s", s.time.end_s)?;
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

    s.detection.validate()?;
    for (i, sensor) in s.sensors.list.iter().enumerate() {
        sensor.validate(&format!("sensors.list[{i}]"))?;
    }
    if let Some(r) = &s.sensors.random {
        positive("sensors.random.k", r.k)?;
        positive("sensors.random.alpha", r.alpha)?;
        non_negative("sensors.random.noise_sigma", r.noise_sigma)?;
        range("sensors.random.speed_mps", r.speed_mps)?;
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
    positive("vehicles.speed_mps", v.speed_mps)?;
    positive("vehicles.max_turn_rate_deg_s", v.max_turn_rate_deg_s)?;
    positive("vehicles.goal_tolerance_m", v.goal_tolerance_m)?;
    positive("vehicles.sub_step_s", v.sub_step_s)?;
    if v.sub_step_s > s.time.step_s {
        return Err(FieldError::new(
            "vehicles.sub_step_s",
            "the sub-step is longer than the planner step",
            "give sub_step_s <= time.step_s",
        ));
    }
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
            (_, Some(c)) => finite(&format!("{f}.course_deg"), c)?,
            _ => {}
        }
        if let Some(sp) = veh.speed_mps {
            positive(&format!("{f}.speed_mps"), sp)?;
        }
        if let Some(tr) = veh.max_turn_rate_deg_s {
            positive(&format!("{f}.max_turn_rate_deg_s"), tr)?;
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
    s.currents.validate(s.region.centre_lat_deg.is_some())?;
    Ok(())
}
