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

/// `a.rem_euclid(2π)`, bit for bit, in [0, 2π) (2π itself when a tiny negative
/// `a` rounds up to it, as the library does), without the floating-point
/// remainder (a library call of a few hundred instructions) when |a| < 4π:
/// the IEEE remainder is exact, so below 2π it is `a` itself and below 4π it is
/// `a ∓ 2π`, a subtraction that is exact there (Sterbenz) — zero keeping the
/// sign of `a`, as the remainder's does.
#[inline]
pub fn rem_euclid_tau(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let r = if a.abs() < two_pi {
        a
    } else if a.abs() < 2.0 * two_pi {
        let r = a - two_pi.copysign(a);
        if r == 0.0 { 0.0f64.copysign(a) } else { r }
    } else {
        a % two_pi
    };
    if r < 0.0 { r + two_pi } else { r }
}

/// Wraps an angle in radians to (-π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    // Already wrapped (nearly always: headings and their differences): returned as is,
    // without the remainder or its rounding.
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let mut w = rem_euclid_tau(a);
    if w > std::f64::consts::PI {
        w -= std::f64::consts::TAU;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rem_euclid_tau_is_the_library_s_bit_for_bit() {
        use std::f64::consts::{PI, TAU};
        let edges = [
            0.0,
            -0.0,
            PI,
            -PI,
            TAU,
            -TAU,
            TAU - 1e-15,
            -TAU + 1e-15,
            1e-300,
            -1e-300,
            -1e-17,
            3.0 * PI,
            -3.0 * PI,
            2.0 * TAU,
            -2.0 * TAU,
            4.0 * PI - 1e-15,
            7.0,
            -3.0,
            100.0,
            1e6,
            -1e6,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let near = [PI, TAU, 3.0 * PI, 2.0 * TAU].into_iter().flat_map(|c| {
            (-64..=64).flat_map(move |k| {
                [
                    f64::from_bits(c.to_bits().wrapping_add_signed(k)),
                    -f64::from_bits(c.to_bits().wrapping_add_signed(k)),
                ]
            })
        });
        let sweep =
            (-40_000..40_000).map(|i| i as f64 * 0.000_713_7).chain((-40_000..40_000).map(|i| i as f64 * 0.000_371_3));
        for a in edges.into_iter().chain(near).chain(sweep) {
            let (fast, lib) = (rem_euclid_tau(a), a.rem_euclid(TAU));
            assert!(fast.to_bits() == lib.to_bits() || (fast.is_nan() && lib.is_nan()), "{a:e}: {fast:e} vs {lib:e}");
            let mut w = lib;
            if w > PI {
                w -= TAU;
            }
            let wrapped = if a > -PI && a <= PI { a } else { w };
            let got = wrap_angle(a);
            assert!(got.to_bits() == wrapped.to_bits() || (got.is_nan() && wrapped.is_nan()), "{a:e}");
        }
    }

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
