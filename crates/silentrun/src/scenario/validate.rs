//! Semantic checks of a parsed scenario. Every failure names the field and
//! says what is allowed.

use super::*;
use crate::error::FieldError;
use crate::geometry::{ConvexPolygon, Region};
use crate::units::km_to_m;

type Check = std::result::Result<(), FieldError>;

fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FieldError::new(field, format!("{v} is not a finite number"), "give a finite number (no nan or inf)"))
    }
}

fn positive(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v > 0.0 { Ok(()) } else { Err(FieldError::new(field, format!("{v} is not positive"), "give a value > 0")) }
}

fn non_negative(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v >= 0.0 { Ok(()) } else { Err(FieldError::new(field, format!("{v} is negative"), "give a value >= 0")) }
}

fn point(field: &str, p: [f64; 2]) -> Check {
    finite(&format!("{field}[0]"), p[0])?;
    finite(&format!("{field}[1]"), p[1])
}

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

fn range(field: &str, r: [f64; 2]) -> Check {
    non_negative(&format!("{field}[0]"), r[0])?;
    non_negative(&format!("{field}[1]"), r[1])?;
    if r[0] <= r[1] {
        Ok(())
    } else {
        Err(FieldError::new(field, format!("min {} exceeds max {}", r[0], r[1]), "give [min, max] with min <= max"))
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
    let region = Region { width: km_to_m(s.region.width_km), height: km_to_m(s.region.height_km) };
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

    positive("detection.threshold", s.detection.threshold)?;
    if s.detection.exposure_cap.is_nan() || s.detection.exposure_cap <= 0.0 {
        return Err(FieldError::new(
            "detection.exposure_cap",
            format!("{} is not a positive cap", s.detection.exposure_cap),
            "give a value > 0, or inf for no cap",
        ));
    }

    for (i, sensor) in s.sensors.list.iter().enumerate() {
        let f = format!("sensors.list[{i}]");
        positive(&format!("{f}.k"), sensor.k)?;
        positive(&format!("{f}.alpha"), sensor.alpha)?;
        non_negative(&format!("{f}.noise_sigma"), sensor.noise_sigma)?;
        match &sensor.path {
            SensorPathSpec::Fixed { at_km } => point(&format!("{f}.path.at_km"), *at_km)?,
            SensorPathSpec::Linear { from_km, velocity_mps, t_ref_s } => {
                point(&format!("{f}.path.from_km"), *from_km)?;
                point(&format!("{f}.path.velocity_mps"), *velocity_mps)?;
                finite(&format!("{f}.path.t_ref_s"), *t_ref_s)?;
            }
            SensorPathSpec::Waypoints { points } => {
                if points.is_empty() {
                    return Err(FieldError::new(
                        format!("{f}.path.points"),
                        "no waypoints",
                        "list at least one waypoint",
                    ));
                }
                for (j, w) in points.iter().enumerate() {
                    finite(&format!("{f}.path.points[{j}].t_s"), w.t_s)?;
                    point(&format!("{f}.path.points[{j}].at_km"), w.at_km)?;
                    if j > 0 && w.t_s <= points[j - 1].t_s {
                        return Err(FieldError::new(
                            format!("{f}.path.points[{j}].t_s"),
                            "waypoint times do not increase",
                            "list waypoints in strictly increasing t_s",
                        ));
                    }
                }
            }
        }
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

    let p = &s.planner;
    non_negative("planner.w_exposure", p.w_exposure)?;
    non_negative("planner.w_current", p.w_current)?;
    non_negative("planner.goal_gain", p.goal_gain)?;
    non_negative("planner.course_gain", p.course_gain)?;
    for (name, r) in [
        ("planner.vehicle_repulsion", &p.vehicle_repulsion),
        ("planner.obstacle_repulsion", &p.obstacle_repulsion),
        ("planner.boundary_repulsion", &p.boundary_repulsion),
    ] {
        positive(&format!("{name}.eta"), r.eta)?;
        positive(&format!("{name}.rho0_km"), r.rho0_km)?;
    }
    let g = &p.guided;
    positive("planner.guided.resolution_m", g.resolution_m)?;
    non_negative("planner.guided.clearance_km", g.clearance_km)?;
    non_negative("planner.guided.lookahead_km", g.lookahead_km)?;
    positive("planner.guided.gain", g.gain)?;
    non_negative("planner.guided.detection_margin_sigma", g.detection_margin_sigma)?;
    if g.resolution_m < 50.0 {
        return Err(FieldError::new(
            "planner.guided.resolution_m",
            "below 50 m the space-time grid of S grows past millions of nodes",
            "use 250-1000 m",
        ));
    }
    let lm = &p.local_minima;
    positive("planner.local_minima.window_s", lm.window_s)?;
    non_negative("planner.local_minima.min_progress_fraction", lm.min_progress_fraction)?;
    positive("planner.local_minima.escape_duration_s", lm.escape_duration_s)?;
    non_negative("planner.local_minima.escape_gain", lm.escape_gain)?;
    non_negative("planner.local_minima.walk_sigma_deg", lm.walk_sigma_deg)?;
    if lm.max_heading_flips == 0 {
        return Err(FieldError::new(
            "planner.local_minima.max_heading_flips",
            "0 would flag every step",
            "give a count >= 1",
        ));
    }

    match &s.currents {
        CurrentsSpec::None => {}
        CurrentsSpec::Uniform { velocity_mps } => point("currents.velocity_mps", *velocity_mps)?,
        CurrentsSpec::DoubleGyre { peak_speed_mps, epsilon, period_s } => {
            non_negative("currents.peak_speed_mps", *peak_speed_mps)?;
            non_negative("currents.epsilon", *epsilon)?;
            positive("currents.period_s", *period_s)?;
        }
        CurrentsSpec::File { paths, model, start_time, grid_spacing_m, hidden, network_file, .. } => {
            if s.region.centre_lat_deg.is_none() {
                return Err(FieldError::new(
                    "region.centre_lat_deg",
                    "currents from files need S placed on the Earth",
                    "give region.centre_lat_deg and region.centre_lon_deg",
                ));
            }
            if paths.is_empty() && network_file.is_none() {
                return Err(FieldError::new("currents.paths", "no data files", "list NetCDF, CODAR or CSV files"));
            }
            for (i, p) in paths.iter().enumerate() {
                let ext = std::path::Path::new(p).extension().and_then(|e| e.to_str()).unwrap_or("").to_lowercase();
                if !matches!(ext.as_str(), "nc" | "nc4" | "ruv" | "tuv" | "csv") {
                    return Err(FieldError::new(
                        format!("currents.paths[{i}]"),
                        format!("`{p}` has no known extension"),
                        "give .nc (CF NetCDF grid), .ruv/.tuv (CODAR LLUV) or .csv (samples) files",
                    ));
                }
                if *model == CurrentModelKind::Grid && !matches!(ext.as_str(), "nc" | "nc4") {
                    return Err(FieldError::new(
                        format!("currents.paths[{i}]"),
                        format!("`{p}` holds scattered samples, not a grid"),
                        "use model = \"network\" for CODAR and CSV samples, or give NetCDF grids",
                    ));
                }
            }
            if let Some(t) = start_time {
                if crate::currents::netcdf::parse_utc(t).is_none() {
                    return Err(FieldError::new(
                        "currents.start_time",
                        format!("`{t}` is not a UTC time"),
                        "give ISO 8601, e.g. 2022-02-21T12:00:00Z",
                    ));
                }
            }
            positive("currents.grid_spacing_m", *grid_spacing_m)?;
            if *hidden == 0 {
                return Err(FieldError::new("currents.hidden", "0 hidden units", "give s >= 1"));
            }
        }
    }
    Ok(())
}
