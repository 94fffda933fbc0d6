//! Geographic frames: WGS84 latitude/longitude ↔ local east/north metres.
//!
//! The local frame is the azimuthal equidistant projection about an origin,
//! computed on the WGS84 ellipsoid with geodesics (geographiclib): a point at
//! geodesic distance s and azimuth α from the origin sits at
//! (east, north) = (s·sin α, s·cos α). Distances and bearings from the origin
//! are exact; across a 100 km region the scale error elsewhere is below 10⁻⁴,
//! far better than a flat-earth (equirectangular) approximation.
//!
//! [`GeoTable`] converts many points of S at once (every output row): the
//! geodesic at the nodes of a 2 km grid, cubic interpolation between them,
//! within [`TABLE_TOLERANCE_DEG`] of the geodesic (checked when it is built).

use crate::geometry::Vec2;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

/// A geographic point, degrees (WGS84).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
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

/// S placed on the Earth: S's coordinates (metres east and north of its
/// south-west corner) ↔ WGS84, through the local frame about S's centre —
/// the frame the current data are read in, so inputs and outputs agree.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionFrame {
    local: LocalFrame,
    /// S's centre in S's coordinates, m.
    centre: Vec2,
}

impl RegionFrame {
    /// The frame of a region of `width_m` × `height_m` centred at `centre`.
    pub fn new(centre: LatLon, width_m: f64, height_m: f64) -> Self {
        Self { local: LocalFrame::new(centre), centre: Vec2::new(width_m / 2.0, height_m / 2.0) }
    }

    /// Latitude/longitude of the point `q` of S (m).
    pub fn to_geographic(&self, q: Vec2) -> LatLon {
        self.local.to_geographic(q - self.centre)
    }

    /// The point of S (m) at `p`.
    pub fn to_region(&self, p: LatLon) -> Vec2 {
        self.local.to_local(p) + self.centre
    }
}

/// Node spacing of a [`GeoTable`], m, for regions of up to [`TABLE_MAX_NODES`]
/// nodes (larger ones are spaced wider so that building stays a few tens of
/// milliseconds; the build-time check still holds them to the tolerance).
const TABLE_SPACING_M: f64 = 2_000.0;
/// The most nodes a [`GeoTable`] computes (each a geodesic, about 1 µs).
const TABLE_MAX_NODES: f64 = 40_000.0;
/// How far beyond S the table reaches, m (points outside it are computed exactly).
const TABLE_MARGIN_M: f64 = 10_000.0;
/// The largest error a [`GeoTable`] may have, degrees (10⁻¹¹ degrees is
/// about 1 µm; trajectories.csv keeps 10⁻⁸).
pub const TABLE_TOLERANCE_DEG: f64 = 1e-11;

/// S's longitudes and latitudes tabulated, for converting many points (every
/// row of trajectories.csv, the GeoJSON's dense lines): exact geodesic nodes
/// every 2 km over S and a margin (wider for regions of more than 40 000
/// nodes), cubic Lagrange interpolation in each direction between them.
/// The error is fourth order in the spacing; measured on 20 000 random
/// points (test `spacing_and_error`): over the default S at 39° N, 5.7·10⁻¹⁴°
/// at 2 km (the doubles' own rounding), 5.3·10⁻¹³° at 4 km, 8.3·10⁻¹²° at
/// 8 km; over 400 × 300 km at 70° N, 4.5·10⁻¹²° at 2 km. When built, the
/// interpolation is checked against the geodesic at the middle of every
/// fourth cell each way (where a cubic's error peaks); should it exceed
/// [`TABLE_TOLERANCE_DEG`] (a region at a pole, a large one spaced wide) the
/// table is not used and every point is computed exactly, as it is outside
/// the table's reach.
#[derive(Debug, Clone)]
pub struct GeoTable {
    frame: RegionFrame,
    /// S's coordinates of node (0, 0), m.
    first: Vec2,
    /// Node spacing, m.
    spacing: f64,
    nx: usize,
    ny: usize,
    /// Latitude and longitude less the frame's origin's, degrees, row after row (x fastest);
    /// empty when the table failed its check.
    nodes: Vec<[f64; 2]>,
}

/// The cubic Lagrange weights of nodes −1, 0, 1, 2 at `t` ∈ [0, 1).
fn cubic_weights(t: f64) -> [f64; 4] {
    let (a, b, c) = (t + 1.0, t - 1.0, t - 2.0);
    [-t * b * c / 6.0, a * b * c / 2.0, -a * t * c / 2.0, a * t * b / 6.0]
}

impl GeoTable {
    /// The table of `frame` over S and its margin.
    pub fn new(frame: &RegionFrame) -> Self {
        let reach = frame.centre * 2.0 + Vec2::new(2.0 * TABLE_MARGIN_M, 2.0 * TABLE_MARGIN_M);
        Self::with_spacing(frame, TABLE_SPACING_M.max((reach.x * reach.y / TABLE_MAX_NODES).sqrt()))
    }

    /// The table with nodes every `h` metres.
    fn with_spacing(frame: &RegionFrame, h: f64) -> Self {
        let extent = frame.centre * 2.0;
        // One node before the margin and two after it: a cubic's stencil of any point within.
        let first = Vec2::new(-TABLE_MARGIN_M - h, -TABLE_MARGIN_M - h);
        let count = |side: f64| ((side + 2.0 * TABLE_MARGIN_M) / h).ceil() as usize + 4;
        let (nx, ny) = (count(extent.x), count(extent.y));
        let origin = frame.local.origin();
        let offset = |p: LatLon| [p.lat_deg - origin.lat_deg, wrap_deg(p.lon_deg - origin.lon_deg)];
        let nodes: Vec<[f64; 2]> = (0..nx * ny)
            .map(|k| offset(frame.to_geographic(first + Vec2::new((k % nx) as f64 * h, (k / nx) as f64 * h))))
            .collect();
        let mut table = Self { frame: frame.clone(), first, spacing: h, nx, ny, nodes };
        // The check: the middle of every 4th cell each way, exact against interpolated.
        let mut worst = 0.0f64;
        for j in (1..ny - 2).step_by(4) {
            for i in (1..nx - 2).step_by(4) {
                let q = first + Vec2::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                let (exact, fast) = (
                    frame.to_geographic(q),
                    table.interpolate(q).unwrap_or(LatLon { lat_deg: f64::NAN, lon_deg: f64::NAN }),
                );
                let err = (exact.lat_deg - fast.lat_deg).abs().max(wrap_deg(exact.lon_deg - fast.lon_deg).abs());
                // A NaN on either side (`f64::max` would skip it) fails the table.
                let nan = [exact.lat_deg, exact.lon_deg, fast.lat_deg, fast.lon_deg].iter().any(|v| v.is_nan());
                worst = if nan { f64::INFINITY } else { worst.max(err) };
            }
        }
        if worst > TABLE_TOLERANCE_DEG {
            table.nodes.clear();
        }
        table
    }
    /// Latitude/longitude of the point `q` of S (m): interpolated within the
    /// table's reach, the geodesic elsewhere (and everywhere when the table
    /// failed its check).
    pub fn to_geographic(&self, q: Vec2) -> LatLon {
        self.interpolate(q).unwrap_or_else(|| self.frame.to_geographic(q))
    }

    /// The exact frame the table interpolates.
    pub fn frame(&self) -> &RegionFrame {
        &self.frame
    }

    /// Whether the table passed its check (else every point is computed exactly).
    pub fn is_tabulated(&self) -> bool {
        !self.nodes.is_empty()
    }

    fn interpolate(&self, q: Vec2) -> Option<LatLon> {
        let u = (q - self.first) * (1.0 / self.spacing);
        let (i, j) = (u.x.floor(), u.y.floor());
        // The stencil i − 1 ..= i + 2 must lie in the table (NaN fails too).
        if !(i >= 1.0 && j >= 1.0 && i + 2.0 < self.nx as f64 && j + 2.0 < self.ny as f64) || self.nodes.is_empty() {
            return None;
        }
        let (wx, wy) = (cubic_weights(u.x - i), cubic_weights(u.y - j));
        let (i, j) = (i as usize - 1, j as usize - 1);
        let mut sum = [0.0f64; 2];
        for (b, wy) in wy.iter().enumerate() {
            let row = &self.nodes[(j + b) * self.nx + i..][..4];
            let mut line = [0.0f64; 2];
            for (node, wx) in row.iter().zip(wx) {
                line[0] += wx * node[0];
                line[1] += wx * node[1];
            }
            sum[0] += wy * line[0];
            sum[1] += wy * line[1];
        }
        let origin = self.frame.local.origin();
        Some(LatLon { lat_deg: origin.lat_deg + sum[0], lon_deg: wrap_deg(origin.lon_deg + sum[1]) })
    }
}

/// `deg` in [−180, 180).
fn wrap_deg(deg: f64) -> f64 {
    if (-180.0..180.0).contains(&deg) { deg } else { (deg + 180.0).rem_euclid(360.0) - 180.0 }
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

    #[test]
    fn region_frame_puts_the_centre_of_s_at_its_centre() {
        let centre = LatLon { lat_deg: 39.05, lon_deg: -73.4 };
        let f = RegionFrame::new(centre, 90_000.0, 82_510.0);
        let c = f.to_geographic(Vec2::new(45_000.0, 41_255.0));
        assert!((c.lat_deg - 39.05).abs() < 1e-12 && (c.lon_deg + 73.4).abs() < 1e-12, "{c:?}");
        // The south-west corner is west and south of the centre, and round-trips.
        let sw = f.to_geographic(Vec2::new(0.0, 0.0));
        assert!(sw.lat_deg < 39.05 && sw.lon_deg < -73.4);
        assert!(f.to_region(sw).norm() < 1e-6);
    }

    #[test]
    fn the_table_is_the_geodesic_within_its_tolerance() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        // The default S; a large region far north; one across the antimeridian; one at a pole.
        let cases = [
            (39.05, -73.4, 90_000.0, 82_510.0),
            (70.0, 20.0, 400_000.0, 300_000.0),
            (-60.0, 179.9, 200_000.0, 200_000.0),
            (89.9, 0.0, 100_000.0, 100_000.0),
        ];
        for (lat, lon, w, h) in cases {
            let frame = RegionFrame::new(LatLon { lat_deg: lat, lon_deg: lon }, w, h);
            let table = GeoTable::new(&frame);
            let mut worst = 0.0f64;
            for _ in 0..20_000 {
                // S and its margin, and a little beyond (computed exactly there).
                let q = Vec2::new(rng.random_range(-15e3..w + 15e3), rng.random_range(-15e3..h + 15e3));
                let (exact, fast) = (frame.to_geographic(q), table.to_geographic(q));
                let err = (exact.lat_deg - fast.lat_deg).abs().max(wrap_deg(exact.lon_deg - fast.lon_deg).abs());
                // Point by point: a NaN fails here (`f64::max` would skip it).
                assert!(err <= TABLE_TOLERANCE_DEG, "({lat}, {lon}) at {q:?}: {err:e}°");
                worst = worst.max(err);
            }
            println!("({lat}, {lon}) {w}×{h} m: tabulated {}, worst {worst:e}°", table.is_tabulated());
            assert!(worst <= TABLE_TOLERANCE_DEG, "({lat}, {lon}): {worst:e}°");
            if lat.abs() < 80.0 {
                assert!(table.is_tabulated(), "({lat}, {lon})");
            }
        }
    }

    #[test]
    fn a_large_region_gets_a_bounded_table_and_exact_points_if_it_fails() {
        let frame = RegionFrame::new(LatLon { lat_deg: 45.0, lon_deg: 10.0 }, 3_000_000.0, 2_000_000.0);
        let table = GeoTable::new(&frame);
        // Spaced wider, never more than about TABLE_MAX_NODES geodesics.
        assert!(((table.nx * table.ny) as f64) < 1.1 * TABLE_MAX_NODES, "{} × {}", table.nx, table.ny);
        for q in [Vec2::new(1e5, 2e5), Vec2::new(2.9e6, 1.9e6), Vec2::new(1.5e6, 1e6)] {
            let (exact, fast) = (frame.to_geographic(q), table.to_geographic(q));
            let err = (exact.lat_deg - fast.lat_deg).abs().max((exact.lon_deg - fast.lon_deg).abs());
            assert!(err <= TABLE_TOLERANCE_DEG, "{q:?}: {err:e}° (tabulated {})", table.is_tabulated());
        }
    }

    /// Not a check: the interpolation's error against the node spacing (`cargo test --release
    /// -p silentrun --lib spacing_and_error -- --ignored --nocapture`), for the docs.
    #[test]
    #[ignore]
    fn spacing_and_error() {
        use rand::{Rng, SeedableRng};
        for (lat, lon, w, h) in [(39.05, -73.4, 90_000.0, 82_510.0), (70.0, 20.0, 400_000.0, 300_000.0)] {
            let frame = RegionFrame::new(LatLon { lat_deg: lat, lon_deg: lon }, w, h);
            for spacing in [1_000.0, 2_000.0, 4_000.0, 8_000.0, 16_000.0] {
                let table = GeoTable::with_spacing(&frame, spacing);
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
                let mut worst = 0.0f64;
                for _ in 0..20_000 {
                    let q = Vec2::new(rng.random_range(0.0..w), rng.random_range(0.0..h));
                    let (exact, fast) = (frame.to_geographic(q), table.interpolate(q));
                    if let Some(fast) = fast {
                        worst =
                            worst.max((exact.lat_deg - fast.lat_deg).abs()).max((exact.lon_deg - fast.lon_deg).abs());
                    }
                }
                println!(
                    "({lat}, {lon}) {w}x{h} m, spacing {spacing} m: tabulated {}, worst {worst:e} deg",
                    table.is_tabulated()
                );
            }
        }
    }
}
