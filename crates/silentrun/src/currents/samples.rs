//! Scattered samples of the current forecast F = {q_κ, υ_κ, t_κ} (paper
//! Sec. IV): what readers produce and what the network is fitted to.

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
