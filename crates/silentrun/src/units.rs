//! Unit conventions and conversions.
//!
//! Everything inside silentrun is SI: positions in metres, times in seconds,
//! velocities in m/s. The paper (Section V) states its sensor model
//! `E = K / d^α` and its potential constants (η, ρ0 = 5 km) with distances in
//! kilometres; the code keeps those constants in the paper's units and converts
//! distances at the point of use, so that K = 10, α = 2 reach E = 1 at
//! √10 ≈ 3.16 km exactly as in the paper.

/// Metres in one kilometre.
pub const M_PER_KM: f64 = 1000.0;

/// Converts kilometres to metres.
#[inline]
pub fn km_to_m(km: f64) -> f64 {
    km * M_PER_KM
}

/// A point written in kilometres (scenario files) as a position in metres.
#[inline]
pub fn km_point(p: [f64; 2]) -> crate::geometry::Vec2 {
    crate::geometry::Vec2::new(km_to_m(p[0]), km_to_m(p[1]))
}

/// Converts metres to kilometres.
#[inline]
pub fn m_to_km(m: f64) -> f64 {
    m / M_PER_KM
}

/// Converts a mathematical angle (radians, counter-clockwise from east) to a
/// compass course in degrees (clockwise from north, in [0, 360)).
pub fn math_rad_to_course_deg(angle: f64) -> f64 {
    let deg = 90.0 - angle.to_degrees();
    deg.rem_euclid(360.0)
}

/// Wraps an angle in radians to (-π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    // Already wrapped (nearly always: headings and their differences): returned as is,
    // without the floating-point remainder (a library call) or its rounding.
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn course_conventions() {
        assert!((math_rad_to_course_deg(0.0) - 90.0).abs() < 1e-12);
        assert!((math_rad_to_course_deg(std::f64::consts::FRAC_PI_2) - 0.0).abs() < 1e-12);
        assert!((math_rad_to_course_deg(std::f64::consts::PI) - 270.0).abs() < 1e-12);
    }

    #[test]
    fn wrap_stays_in_range() {
        for k in -20..20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI);
            assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
    }
}
