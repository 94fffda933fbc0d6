//! Scalar fields over S: sampling on a grid, filled levels drawn as runs of
//! cells, and contour lines by marching squares joined into polylines.

use super::draw::{Drawn, rgb};
use crate::geometry::Vec2;
use plotters::prelude::*;
use rayon::prelude::*;
use std::collections::HashMap;

/// Samples at cell centres of an `nx × ny` grid over [0, w] × [0, h] (km).
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub dx: f64,
    pub dy: f64,
    /// Row-major, row j (south to north) then column i.
    pub v: Vec<f64>,
}

impl Grid {
    /// Samples `f` (position in metres) at the cell centres.
    pub fn sample(nx: usize, ny: usize, w_km: f64, h_km: f64, f: impl Fn(Vec2) -> f64 + Sync) -> Self {
        let (dx, dy) = (w_km / nx as f64, h_km / ny as f64);
        let v: Vec<f64> = (0..ny)
            .into_par_iter()
            .flat_map_iter(|j| {
                let y = (j as f64 + 0.5) * dy * 1000.0;
                let f = &f;
                (0..nx).map(move |i| f(Vec2::new((i as f64 + 0.5) * dx * 1000.0, y)))
            })
            .collect();
        Self { nx, ny, dx, dy, v }
    }

    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.v[j * self.nx + i]
    }

    /// The centre of cell (i, j), km.
    pub fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        ((i as f64 + 0.5) * self.dx, (j as f64 + 0.5) * self.dy)
    }

    /// The `q`-quantile of the finite values.
    pub fn quantile(&self, q: f64) -> f64 {
        let mut v: Vec<f64> = self.v.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize]
    }

    pub fn min(&self) -> f64 {
        self.v.iter().copied().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min)
    }

    pub fn max(&self) -> f64 {
        self.v.iter().copied().filter(|x| x.is_finite()).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Grid size for a plot area `w_px × h_px`: cells of about 2 px in PNG, a
/// coarser grid (about 200 columns) in SVG to keep the file small.
pub(crate) fn grid_size(format: super::ImageFormat, w_px: i32, h_px: i32, w_km: f64, h_km: f64) -> (usize, usize) {
    let nx = match format {
        super::ImageFormat::Png => (w_px / 2).max(20) as usize,
        super::ImageFormat::Svg => 200,
    };
    let ny = ((nx as f64 * h_km / w_km).round() as usize).max(2);
    let _ = h_px;
    (nx, ny)
}

/// Index of the level band of `v` for increasing `bounds` (n + 1 values, n bands), clamped.
pub(crate) fn band(bounds: &[f64], v: f64) -> usize {
    let n = bounds.len() - 1;
    if v.is_nan() {
        return 0;
    }
    bounds[1..n].partition_point(|b| *b <= v).min(n - 1)
}

/// Fills the grid's cells with the colours of their bands, merging runs of
/// equal bands along rows (one rectangle per run).
pub(crate) fn fill_levels<DB: DrawingBackend, CT: CoordTranslate<From = (f64, f64)>>(
    area: &DrawingArea<DB, CT>,
    grid: &Grid,
    bounds: &[f64],
    colours: &[[u8; 3]],
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let mut rects = Vec::new();
    for j in 0..grid.ny {
        let (y0, y1) = (j as f64 * grid.dy, (j + 1) as f64 * grid.dy);
        let mut i = 0;
        while i < grid.nx {
            let b = band(bounds, grid.at(i, j));
            let mut e = i + 1;
            while e < grid.nx && band(bounds, grid.at(e, j)) == b {
                e += 1;
            }
            rects.push(Rectangle::new([(i as f64 * grid.dx, y1), (e as f64 * grid.dx, y0)], rgb(colours[b]).filled()));
            i = e;
        }
    }
    for r in rects {
        area.draw(&r)?;
    }
    Ok(())
}

/// Contour lines of the grid at `level`, as polylines in km.
pub(crate) fn contours(grid: &Grid, level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (grid.nx, grid.ny);
    if nx < 2 || ny < 2 {
        return Vec::new();
    }
    // Edge ids: horizontal edge (i,j)-(i+1,j) = 2(j nx + i); vertical (i,j)-(i,j+1) = 2(j nx + i) + 1.
    let h_edge = |i: usize, j: usize| 2 * (j * nx + i);
    let v_edge = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let point = |e: usize| -> (f64, f64) {
        let k = e / 2;
        let (i, j) = (k % nx, k / nx);
        let (a, b) = if e % 2 == 0 { (grid.at(i, j), grid.at(i + 1, j)) } else { (grid.at(i, j), grid.at(i, j + 1)) };
        let f = if b != a { ((level - a) / (b - a)).clamp(0.0, 1.0) } else { 0.5 };
        let (x, y) = grid.centre(i, j);
        if e % 2 == 0 { (x + f * grid.dx, y) } else { (x, y + f * grid.dy) }
    };
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = [grid.at(i, j), grid.at(i + 1, j), grid.at(i + 1, j + 1), grid.at(i, j + 1)];
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let code = v.iter().enumerate().fold(0u8, |c, (k, x)| c | (((*x >= level) as u8) << k));
            // Edges: bottom, right, top, left.
            let (b, r, t, l) = (h_edge(i, j), v_edge(i + 1, j), h_edge(i, j + 1), v_edge(i, j));
            let centre_high = v.iter().sum::<f64>() / 4.0 >= level;
            match code {
                0 | 15 => {}
                1 | 14 => segments.push((l, b)),
                2 | 13 => segments.push((b, r)),
                3 | 12 => segments.push((l, r)),
                4 | 11 => segments.push((r, t)),
                6 | 9 => segments.push((b, t)),
                7 | 8 => segments.push((l, t)),
                5 => {
                    if centre_high {
                        segments.push((l, t));
                        segments.push((b, r));
                    } else {
                        segments.push((l, b));
                        segments.push((r, t));
                    }
                }
                10 => {
                    if centre_high {
                        segments.push((l, b));
                        segments.push((r, t));
                    } else {
                        segments.push((l, t));
                        segments.push((b, r));
                    }
                }
                _ => unreachable!(),
            }
        }
    }
    // Join segments that share an edge point into polylines.
    let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
    for (k, (a, b)) in segments.iter().enumerate() {
        at.entry(*a).or_default().push(k);
        at.entry(*b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (a, b) = segments[start];
        let mut chain = std::collections::VecDeque::from([a, b]);
        for forward in [true, false] {
            loop {
                let end = if forward { *chain.back().expect("chain") } else { *chain.front().expect("chain") };
                let next = at.get(&end).and_then(|ks| ks.iter().copied().find(|&k| !used[k]));
                let Some(k) = next else { break };
                used[k] = true;
                let (p, q) = segments[k];
                let other = if p == end { q } else { p };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        lines.push(chain.into_iter().map(point).collect());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_contour_is_one_closed_line_of_the_right_radius() {
        let g =
            Grid::sample(60, 60, 60.0, 60.0, |q| ((q.x - 30_000.0).powi(2) + (q.y - 30_000.0).powi(2)).sqrt() / 1000.0);
        let lines = contours(&g, 10.0);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert!(l.len() > 50);
        assert!((l[0].0 - l[l.len() - 1].0).abs() < 1e-9 && (l[0].1 - l[l.len() - 1].1).abs() < 1e-9, "closed");
        for (x, y) in l {
            let r = ((x - 30.0).powi(2) + (y - 30.0).powi(2)).sqrt();
            assert!((r - 10.0).abs() < 0.1, "{r}");
        }
    }

    #[test]
    fn bands_clamp_to_the_ends() {
        let b = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(band(&b, -5.0), 0);
        assert_eq!(band(&b, 0.5), 0);
        assert_eq!(band(&b, 1.0), 1);
        assert_eq!(band(&b, 2.5), 2);
        assert_eq!(band(&b, 99.0), 2);
    }
}
