//! A current field from gridded data: resampled once onto a regular grid in
//! the scenario's own metres, then bilinear in space and linear in time.
//!
//! Why resample: the data sit on a longitude/latitude grid, the simulator
//! works in local metres; converting every lookup through geodesics would
//! cost microseconds. Each node of the metric grid is placed exactly (by
//! geodesics) in the data grid once, so lookups are a plain bilinear
//! interpolation of a few tens of nanoseconds.
//!
//! Mask rule, so that no current is ever invented where there are no data
//! (land, no radar coverage, rejected by QC): a node takes the bilinear
//! interpolation of the four data cells around it when all hold data; when
//! only some do, the bilinear weights of those cells, renormalised (data at
//! most one cell away); when none do, zero, and the node counts as not
//! covered. Outside the data's time range the first or last slice is held,
//! and the build report says so.

use super::netcdf::DataError;
use super::{CurrentField, GriddedCurrents};
use crate::frames::LocalFrame;
use crate::geometry::{Grid, Lattice, Region, Vec2};

/// The resampled field: u and v (m/s) on the grid covering S at the
/// resampling spacing ([`Lattice::covering`]), one [`Grid`] per time slice.
#[derive(Debug, Clone)]
pub struct GridField {
    /// The nodes, metres in S's frame (those of every slice's grids).
    lattice: Lattice,
    /// Slice times in simulation seconds.
    times: Vec<f64>,
    /// Eastward velocity per slice, m/s.
    u: Vec<Grid>,
    /// Northward velocity per slice, m/s.
    v: Vec<Grid>,
    /// The same values as (u, v) pairs, node after node, slice after slice:
    /// a lookup reads two adjacent pairs per lattice row from one array.
    uv: Vec<[f64; 2]>,
}

/// What building the field found.
#[derive(Debug, Clone, PartialEq)]
pub struct GridFieldReport {
    /// Fraction of nodes over S that hold data (mean over slices).
    pub coverage: f64,
    /// Nodes per slice (nx × ny).
    pub nodes: usize,
    /// Slices, and the simulation times they cover.
    pub slices: usize,
    /// Warnings (time range not covered, …).
    pub warnings: Vec<String>,
}

impl GridField {
    /// Resamples `data` over `region` (S, whose centre is the `frame`'s
    /// origin) at `spacing` metres; simulation time t is data time
    /// `t0_unix_s + t`, and the simulation runs over `[t_start, t_end]`.
    /// An error (naming `data.source`) when the data have no time slice or
    /// fewer than two longitudes or latitudes (nothing to interpolate).
    pub fn new(
        data: &GriddedCurrents,
        frame: &LocalFrame,
        region: Region,
        spacing: f64,
        t0_unix_s: f64,
        sim_interval: (f64, f64),
    ) -> Result<(Self, GridFieldReport), DataError> {
        if let Some(p) = data.shape_problem(2) {
            return Err(DataError { file: data.source.clone(), message: format!("cannot build a grid field: {p}") });
        }
        let lattice = Lattice::covering(region, spacing);
        let centre = region.centre();
        // Geographic position of every node (geodesics, once).
        let nodes = Grid::from_fn(lattice, |q| frame.to_geographic(q - centre));
        let slices = data.times_unix_s.len();
        let mut u = Vec::with_capacity(slices);
        let mut v = Vec::with_capacity(slices);
        let mut covered = 0usize;
        for k in 0..slices {
            let (mut uk, mut vk) = (Grid::filled(lattice, 0.0), Grid::filled(lattice, 0.0));
            let (us, vs) = (uk.as_mut_slice(), vk.as_mut_slice());
            for (n, p) in nodes.as_slice().iter().enumerate() {
                if let Some((uu, vv)) = data.interpolate_slice(k, *p) {
                    us[n] = uu;
                    vs[n] = vv;
                    covered += 1;
                }
            }
            u.push(uk);
            v.push(vk);
        }
        let times: Vec<f64> = data.times_unix_s.iter().map(|t| t - t0_unix_s).collect();
        let mut warnings = Vec::new();
        // Not empty: checked above.
        let (first, last) = (times.first().copied().unwrap_or(0.0), times.last().copied().unwrap_or(0.0));
        if sim_interval.0 < first || sim_interval.1 > last {
            warnings.push(format!(
                "{}: the data cover simulation times [{first:.0}, {last:.0}] s but the run spans [{:.0}, {:.0}] s; the first/last slice is held outside",
                data.source, sim_interval.0, sim_interval.1
            ));
        }
        let coverage = covered as f64 / (slices * lattice.len()) as f64;
        if coverage < 1.0 {
            warnings.push(format!(
                "{}: {:.1} % of the region has no data within one grid cell; the current is zero there",
                data.source,
                100.0 * (1.0 - coverage)
            ));
        }
        let report = GridFieldReport { coverage, nodes: lattice.len(), slices, warnings };
        let uv = u
            .iter()
            .zip(&v)
            .flat_map(|(uk, vk)| uk.as_slice().iter().zip(vk.as_slice()).map(|(a, b)| [*a, *b]))
            .collect();
        Ok((Self { lattice, times, u, v, uv }, report))
    }

    /// The field's data: its lattice, slice times (simulation s) and u and v
    /// per slice, m/s (what [`Self::from_parts`] takes back).
    pub(crate) fn parts(&self) -> (Lattice, &[f64], &[Grid], &[Grid]) {
        (self.lattice, &self.times, &self.u, &self.v)
    }

    /// The field of [`Self::parts`]: `u` and `v` slice after slice, each slice
    /// row after row (the layout of `Grid::as_slice`). None unless the sizes
    /// agree and there are at least one slice and 2 × 2 nodes.
    pub(crate) fn from_parts(lattice: Lattice, times: Vec<f64>, u: &[f64], v: &[f64]) -> Option<Self> {
        let n = lattice.nx().checked_mul(lattice.ny())?;
        if times.is_empty() || lattice.nx() < 2 || lattice.ny() < 2 {
            return None;
        }
        if u.len() != n.checked_mul(times.len())? || v.len() != u.len() {
            return None;
        }
        let grids = |values: &[f64]| -> Vec<Grid> {
            values.chunks_exact(n).map(|c| Grid::from_vec(lattice, c.to_vec())).collect()
        };
        let uv = u.iter().zip(v).map(|(a, b)| [*a, *b]).collect();
        Some(Self { lattice, times, u: grids(u), v: grids(v), uv })
    }

    /// The cell of the lattice holding `q` (clamped onto the lattice): the
    /// index of its south-west node and the fractions across it.
    #[inline]
    fn cell(&self, q: Vec2) -> (usize, f64, f64) {
        let l = &self.lattice;
        let (nx, ny) = (l.nx(), l.ny());
        let d = q - l.origin();
        let gx = (d.x / l.dx()).clamp(0.0, (nx - 1) as f64);
        let gy = (d.y / l.dy()).clamp(0.0, (ny - 1) as f64);
        let i = (gx as usize).min(nx - 2);
        let j = (gy as usize).min(ny - 2);
        (l.index(i, j), gx - i as f64, gy - j as f64)
    }

    /// Bilinear interpolation of slice `k` in the cell `(n, fx, fy)` of [`Self::cell`].
    #[inline]
    fn slice_value(&self, k: usize, (n, fx, fy): (usize, f64, f64)) -> Vec2 {
        let nx = self.lattice.nx();
        let base = k * self.lattice.len() + n;
        // The cell's two rows, two nodes each (one bounds check per row).
        let (south, north) = (&self.uv[base..base + 2], &self.uv[base + nx..base + nx + 2]);
        let blend = |c: usize| {
            (south[0][c] * (1.0 - fx) + south[1][c] * fx) * (1.0 - fy)
                + (north[0][c] * (1.0 - fx) + north[1][c] * fx) * fy
        };
        Vec2::new(blend(0), blend(1))
    }
}

impl CurrentField for GridField {
    fn velocity(&self, q: Vec2, t: f64) -> Vec2 {
        let cell = self.cell(q);
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.slice_value(0, cell);
        }
        if t >= self.times[n - 1] {
            return self.slice_value(n - 1, cell);
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let f = (t - self.times[k]) / (self.times[k + 1] - self.times[k]);
        self.slice_value(k, cell) * (1.0 - f) + self.slice_value(k + 1, cell) * f
    }
    fn model(&self) -> super::CurrentModel {
        let l = &self.lattice;
        super::CurrentModel::Grid {
            origin_m: [l.origin().x, l.origin().y],
            spacing_m: [l.dx(), l.dy()],
            nx: l.nx(),
            ny: l.ny(),
            times_s: self.times.clone(),
            u_mps: self.u.iter().flat_map(|g| g.as_slice().iter().copied()).collect(),
            v_mps: self.v.iter().flat_map(|g| g.as_slice().iter().copied()).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::LatLon;

    /// A synthetic 0.1° grid around (39 N, 73 W) with u = lon offset, v = lat offset.
    fn synthetic(mask: impl Fn(usize, usize) -> bool, times: Vec<f64>) -> GriddedCurrents {
        let lon: Vec<f64> = (0..21).map(|i| -74.0 + 0.1 * i as f64).collect();
        let lat: Vec<f64> = (0..21).map(|j| 38.0 + 0.1 * j as f64).collect();
        let mut u = Vec::new();
        let mut v = Vec::new();
        for (k, _) in times.iter().enumerate() {
            for (j, la) in lat.iter().enumerate() {
                for (i, lo) in lon.iter().enumerate() {
                    let ok = mask(j, i);
                    u.push(if ok { lo + 73.0 + k as f64 } else { f64::NAN });
                    v.push(if ok { la - 39.0 } else { f64::NAN });
                }
            }
        }
        GriddedCurrents {
            source: "synthetic".into(),
            lon_deg: lon,
            lat_deg: lat,
            times_unix_s: times,
            u_mps: u,
            v_mps: v,
        }
    }

    fn field(data: &GriddedCurrents) -> (GridField, GridFieldReport) {
        let frame = LocalFrame::new(LatLon { lat_deg: 39.0, lon_deg: -73.0 });
        let region = Region { width: 60_000.0, height: 60_000.0 };
        GridField::new(data, &frame, region, 500.0, 0.0, (0.0, 7200.0)).unwrap()
    }

    #[test]
    fn degenerate_grids_are_refused_with_the_source_named() {
        let mut data = synthetic(|_, _| true, vec![0.0]);
        data.source = "thin.nc".into();
        data.lon_deg.truncate(1);
        data.u_mps.truncate(21);
        data.v_mps.truncate(21);
        let frame = LocalFrame::new(LatLon { lat_deg: 39.0, lon_deg: -73.0 });
        let region = Region { width: 60_000.0, height: 60_000.0 };
        let e = GridField::new(&data, &frame, region, 500.0, 0.0, (0.0, 1.0)).unwrap_err().to_string();
        assert!(e.contains("thin.nc") && e.contains("longitude axis has 1 values"), "{e}");
        let mut empty = synthetic(|_, _| true, vec![]);
        empty.source = "empty.nc".into();
        let e = GridField::new(&empty, &frame, region, 500.0, 0.0, (0.0, 1.0)).unwrap_err().to_string();
        assert!(e.contains("empty.nc") && e.contains("time axis has 0 values"), "{e}");
        assert_eq!(empty.interpolate(LatLon { lat_deg: 39.0, lon_deg: -73.0 }, 0.0), None);
    }

    #[test]
    fn linear_data_are_reproduced_and_time_is_interpolated() {
        let data = synthetic(|_, _| true, vec![0.0, 3600.0]);
        let (f, report) = field(&data);
        assert_eq!(report.coverage, 1.0);
        assert_eq!(report.warnings.len(), 1, "{:?}", report.warnings); // runs past the last slice
        let frame = LocalFrame::new(LatLon { lat_deg: 39.0, lon_deg: -73.0 });
        for (x, y) in [(30_000.0, 30_000.0), (12_345.0, 45_678.0), (59_000.0, 1_000.0)] {
            let q = Vec2::new(x, y);
            let p = frame.to_geographic(q - Vec2::new(30_000.0, 30_000.0));
            let expect = Vec2::new(p.lon_deg + 73.0, p.lat_deg - 39.0);
            assert!((f.velocity(q, 0.0) - expect).norm() < 2e-4, "{q:?}");
            let later = f.velocity(q, 1800.0);
            assert!((later.x - expect.x - 0.5).abs() < 2e-4, "time interpolation");
            assert!((f.velocity(q, 99_999.0).x - expect.x - 1.0).abs() < 2e-4, "held after the last slice");
        }
    }

    #[test]
    fn masked_cells_are_never_invented() {
        // Everything east of 73.2 W is land.
        let data = synthetic(|_, i| i <= 8, vec![0.0]);
        let (f, report) = field(&data);
        assert!(report.coverage > 0.2 && report.coverage < 0.8, "{}", report.coverage);
        assert!(report.warnings.iter().any(|w| w.contains("no data")));
        // Deep in the masked part: zero.
        assert_eq!(f.velocity(Vec2::new(58_000.0, 30_000.0), 0.0), Vec2::zeros());
        // On the west side, the data.
        assert!(f.velocity(Vec2::new(5_000.0, 30_000.0), 0.0).x < -0.1);
    }
}
