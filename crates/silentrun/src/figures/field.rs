//! Scalar fields over S: sampling on a grid of cell centres, filled levels
//! drawn as runs of cells, and contour lines by marching squares joined into
//! polylines. The grids are [`Grid`]s in metres; the drawing is in km,
//! converted here.

use super::draw::{Drawn, rgb};
use crate::geometry::{Grid, Lattice, Region, Vec2};
use crate::units::m_to_km;
use plotters::prelude::*;
use std::collections::HashMap;

/// `f` (position in metres) sampled at the centres of the `nx × ny` cells
/// tiling S ([`Lattice::cell_centres`]), rows in parallel.
pub(crate) fn sample(region: Region, nx: usize, ny: usize, f: impl Fn(Vec2) -> f64 + Sync) -> Grid {
    Grid::from_fn_par(Lattice::cell_centres(region, nx, ny), f)
}

/// The centre of cell (i, j) of a grid of cell centres, km.
pub(crate) fn centre_km(grid: &Grid, i: usize, j: usize) -> (f64, f64) {
    let p = grid.lattice().node(i, j);
    (m_to_km(p.x), m_to_km(p.y))
}

/// The cell size (along x, along y) of a grid of cell centres, km.
fn cell_km(grid: &Grid) -> (f64, f64) {
    (m_to_km(grid.lattice().dx()), m_to_km(grid.lattice().dy()))
}

/// The `q`-quantile of the grid's finite values.
pub(crate) fn quantile(grid: &Grid, q: f64) -> f64 {
    let mut v: Vec<f64> = grid.as_slice().iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize]
}

/// The least of the grid's finite values (`INFINITY` if none).
pub(crate) fn finite_min(grid: &Grid) -> f64 {
    grid.as_slice().iter().copied().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min)
}

/// The greatest of the grid's finite values (`-INFINITY` if none).
pub(crate) fn finite_max(grid: &Grid) -> f64 {
    grid.as_slice().iter().copied().filter(|x| x.is_finite()).fold(f64::NEG_INFINITY, f64::max)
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

/// Fills the cells of a grid of cell centres with the colours of their
/// bands, merging runs of equal bands along rows (one rectangle per run).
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
    let (nx, ny) = (grid.nx(), grid.ny());
    let (dx, dy) = cell_km(grid);
    for j in 0..ny {
        let (y0, y1) = (j as f64 * dy, (j + 1) as f64 * dy);
        let mut i = 0;
        while i < nx {
            let b = band(bounds, grid.at(i, j));
            let mut e = i + 1;
            while e < nx && band(bounds, grid.at(e, j)) == b {
                e += 1;
            }
            rects.push(Rectangle::new([(i as f64 * dx, y1), (e as f64 * dx, y0)], rgb(colours[b]).filled()));
            i = e;
        }
    }
    for r in rects {
        area.draw(&r)?;
    }
    Ok(())
}

/// Contour lines of a grid of cell centres at `level`, as polylines in km.
pub(crate) fn contours(grid: &Grid, level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (grid.nx(), grid.ny());
    let (dx, dy) = cell_km(grid);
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
        let (x, y) = centre_km(grid, i, j);
        if e % 2 == 0 { (x + f * dx, y) } else { (x, y + f * dy) }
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
        let s = Region { width: 60_000.0, height: 60_000.0 };
        let g = sample(s, 60, 60, |q| ((q.x - 30_000.0).powi(2) + (q.y - 30_000.0).powi(2)).sqrt() / 1000.0);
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
