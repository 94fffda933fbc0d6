//! Geographic frames: WGS84 latitude/longitude ↔ local east/north metres.
//!
//! The local frame is the azimuthal equidistant projection about an origin,
//! computed on the WGS84 ellipsoid with geodesics (geographiclib): a point at
//! geodesic distance s and azimuth α from the origin sits at
//! (east, north) = (s·sin α, s·cos α). Distances and bearings from the origin
//! are exact; across a 100 km region the scale error elsewhere is below 10⁻⁴,
//! far better than a flat-earth (equirectangular) approximation.

use crate::geometry::Vec2;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

/// A geographic point, degrees (WGS84).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatLon {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
}

/// Local east/north metres about an origin.
#[derive(Debug, Clone)]
pub struct LocalFrame {
    origin: LatLon,
    geodesic: Geodesic,
}

impl PartialEq for LocalFrame {
    fn eq(&self, other: &Self) -> bool {
        self.origin == other.origin
    }
}

impl LocalFrame {
    /// The frame about `origin`.
    pub fn new(origin: LatLon) -> Self {
        Self { origin, geodesic: Geodesic::wgs84() }
    }

    /// The origin.
    pub fn origin(&self) -> LatLon {
        self.origin
    }

    /// East/north metres of `p`.
    pub fn to_local(&self, p: LatLon) -> Vec2 {
        let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
            self.geodesic.inverse(self.origin.lat_deg, self.origin.lon_deg, p.lat_deg, p.lon_deg);
        let a = azi1.to_radians();
        Vec2::new(s12 * a.sin(), s12 * a.cos())
    }

    /// Latitude/longitude of the local point `q` (metres east, north).
    pub fn to_geographic(&self, q: Vec2) -> LatLon {
        let s = q.norm();
        let azi = q.x.atan2(q.y).to_degrees();
        let (lat, lon): (f64, f64) = self.geodesic.direct(self.origin.lat_deg, self.origin.lon_deg, azi, s);
        LatLon { lat_deg: lat, lon_deg: lon }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_known_distances() {
        let f = LocalFrame::new(LatLon { lat_deg: 39.05, lon_deg: -73.4 });
        for (x, y) in [(0.0, 0.0), (45_000.0, 41_255.0), (-45_000.0, -41_255.0), (30_000.0, -10_000.0)] {
            let q = Vec2::new(x, y);
            let back = f.to_local(f.to_geographic(q));
            assert!((back - q).norm() < 1e-6, "{q:?} -> {back:?}");
        }
        // One degree of latitude at 39° N is 111.03 km along the meridian (WGS84).
        let north = f.to_local(LatLon { lat_deg: 39.55, lon_deg: -73.4 });
        let south = f.to_local(LatLon { lat_deg: 38.55, lon_deg: -73.4 });
        assert!(north.x.abs() < 1e-6 && south.x.abs() < 1e-6);
        assert!(((north.y - south.y) - 111_034.0).abs() < 30.0, "{}", north.y - south.y);
        // East of the origin along the parallel: y bends south (the parallel is not a geodesic)
        // by about x²·tan(φ)/(2R) — 0.5 km at 100 km — which a flat-earth frame would miss.
        let east = f.to_local(LatLon { lat_deg: 39.05, lon_deg: -72.24 });
        assert!(east.x > 99_000.0 && east.y > 0.3e3 && east.y < 0.8e3, "{east:?}");
    }
}
