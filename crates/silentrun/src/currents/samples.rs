//! Scattered samples of the current forecast F = {q_κ, υ_κ, t_κ} (paper
//! Sec. IV): what readers produce and what the network is fitted to, and the
//! physical ranges every reader checks its values against.

/// One measured or forecast current vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentSample {
    /// Longitude, degrees east (WGS84).
    pub lon_deg: f64,
    /// Latitude, degrees north (WGS84).
    pub lat_deg: f64,
    /// Time, seconds since 1970-01-01T00:00:00Z.
    pub t_unix_s: f64,
    /// Eastward velocity, m/s.
    pub u_mps: f64,
    /// Northward velocity, m/s.
    pub v_mps: f64,
}

/// Largest |u| or |v| accepted from data, m/s (after unit conversion). The
/// fastest ocean currents (Gulf Stream core, tidal races) reach 3–5 m/s; a
/// value past 10 m/s is a unit or fill-value error, not a current, and would
/// silently dominate a fit or a plan.
pub const MAX_CURRENT_MPS: f64 = 10.0;

/// Accepted latitudes, degrees north.
pub const LAT_RANGE_DEG: (f64, f64) = (-90.0, 90.0);

/// Accepted longitudes, degrees east: both conventions, −180..180 and 0..360.
pub const LON_RANGE_DEG: (f64, f64) = (-180.0, 360.0);

/// Why a latitude is not one, or None when it is.
pub fn latitude_problem(lat_deg: f64) -> Option<String> {
    (!(lat_deg >= LAT_RANGE_DEG.0 && lat_deg <= LAT_RANGE_DEG.1)).then(|| {
        format!("latitude {} is outside [{}, {}] degrees north", readable(lat_deg), LAT_RANGE_DEG.0, LAT_RANGE_DEG.1)
    })
}

/// Why a longitude is not one, or None when it is.
pub fn longitude_problem(lon_deg: f64) -> Option<String> {
    (!(lon_deg >= LON_RANGE_DEG.0 && lon_deg <= LON_RANGE_DEG.1)).then(|| {
        format!("longitude {} is outside [{}, {}] degrees east", readable(lon_deg), LON_RANGE_DEG.0, LON_RANGE_DEG.1)
    })
}

/// A number as a user reads it: plain when moderate, `1e30` when huge or tiny.
pub(crate) fn readable(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) { format!("{x:e}") } else { format!("{x}") }
}

/// Why a velocity component (m/s) is not a plausible current, or None when it is.
pub fn velocity_problem(component_mps: f64) -> Option<String> {
    // NaN is not a current either: written so that it fails the test.
    (component_mps.is_nan() || component_mps.abs() > MAX_CURRENT_MPS).then(|| {
        format!(
            "{} m/s is not a plausible current: |u| and |v| must be at most {MAX_CURRENT_MPS} m/s (check the units and the fill value)",
            readable(component_mps)
        )
    })
}
