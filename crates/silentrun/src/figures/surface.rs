//! Fig. 4: the potential U of one vehicle as a shaded 3-D surface.

use super::Plot;
use super::colormap::VIRIDIS;
use super::draw::*;
use super::field::{centre_km, finite_min};
use super::maps::{hours, potential_cap, potential_grid, potential_terms_text};
use crate::output::RunOutput;
use crate::units::m_to_km;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A cell of the surface: depth key, corners in plotters' 3-D coordinates, mean U, light in [0, 1].
type Quad = (i32, [(f64, f64, f64); 4], f64, f64);

/// U of `vehicle` at `t` without the boundary repulsion (as the paper's Fig. 4).
pub(crate) struct SurfacePlot<'a> {
    pub run: &'a RunOutput,
    pub t: f64,
    pub vehicle: usize,
    /// What the vehicle's steering followed at `t`.
    pub potential: &'a crate::potential::Potential,
}

impl SurfacePlot<'_> {
    fn sizes(&self, ctx: &Ctx) -> (i32, i32) {
        (ctx.width as i32, (0.72 * ctx.width as f64) as i32)
    }
}

impl Plot for SurfacePlot<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        even(self.sizes(ctx).1)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w_km, h_km) = (m_to_km(run.world.region.width), m_to_km(run.world.region.height));
        let n = match ctx.format {
            super::ImageFormat::Png => 110,
            super::ImageFormat::Svg => 64,
        };
        let ny = ((n as f64 * h_km / w_km).round() as usize).max(2);
        let grid = potential_grid(run, self.vehicle, self.t, self.potential, (n, ny), false)?;
        let cap = potential_cap(&grid);
        let lo = {
            let step = nice_step(cap, 6);
            ((finite_min(&grid).max(0.0) / step).floor() * step).min(cap - step)
        };
        title(
            root,
            ctx,
            &format!("Potential surface U of vehicle {} at t = {}", self.vehicle, hours(self.t)),
            &format!(
                "U = {}; strategy {}\nboundary repulsion omitted (as in the paper's Fig. 4); U clipped at {}",
                potential_terms_text(self.potential, false),
                run.metrics.strategy,
                fmt_tick(cap)
            ),
        )?;
        let (_, height) = self.sizes(ctx);
        let bar_w = ctx.px(190.0);
        let area = root
            .clone()
            .shrink((ctx.px(10.0), ctx.px(95.0)), (ctx.width as i32 - bar_w - ctx.px(10.0), height - ctx.px(115.0)));
        // The view looks into the bowl of U over its lower rim: from the north-east or from the
        // south-west, whichever quarter of S is lower. Plotters' 3-D frame (X, U up, Z) has the
        // other handedness from (east, north, up) at the south-west yaw, so there east goes on Z
        // and north on X; from the north-east, east is X and north Z. Both keep east to the
        // right of north as seen from above (no mirror image).
        let quarter_mean = |east: bool| {
            let (mut sum, mut n) = (0.0, 0usize);
            let (nx, ny) = (grid.nx(), grid.ny());
            for j in 0..ny {
                for i in 0..nx {
                    let ne = i >= nx / 2 && j >= ny / 2;
                    let sw = i < nx / 2 && j < ny / 2;
                    if (east && ne) || (!east && sw) {
                        sum += grid.at(i, j).min(cap);
                        n += 1;
                    }
                }
            }
            sum / n.max(1) as f64
        };
        let from_ne = quarter_mean(true) <= quarter_mean(false);
        // (east, north, U) → plotters' (X, Y, Z).
        let to3 = move |x: f64, y: f64, u: f64| if from_ne { (x, u, y) } else { (y, u, x) };
        let (xr, zr) = if from_ne { (w_km, h_km) } else { (h_km, w_km) };
        let mut chart = ChartBuilder::on(&area).margin(ctx.px(10.0)).build_cartesian_3d(0.0..xr, lo..cap, 0.0..zr)?;
        let (pw, ph) = area.dim_in_pixel();
        let side = (0.66 * pw.min(ph + ph / 3) as f64) as i32;
        let (sx_px, sz_px) = if from_ne {
            (side, (side as f64 * h_km / w_km).round() as i32)
        } else {
            ((side as f64 * h_km / w_km).round() as i32, side)
        };
        chart.set_3d_pixel_range((sx_px, (0.45 * side as f64) as i32, sz_px));
        chart.with_projection(|mut p| {
            p.yaw = if from_ne { 0.72 } else { 0.72 + std::f64::consts::PI };
            p.pitch = 0.48;
            p.scale = 0.92;
            p.into_matrix()
        });
        let tick_font = ctx.font(18.0);
        let step_x = nice_step(w_km, 5);
        let step_u = nice_step(cap - lo, 4);
        chart
            .configure_axes()
            .label_style(tick_font.clone())
            .x_labels(((xr / step_x) as usize + 1).max(2))
            .z_labels(((zr / step_x) as usize + 1).max(2))
            .y_labels((((cap - lo) / step_u) as usize + 1).max(2))
            .x_formatter(&|v| fmt_tick(*v))
            .z_formatter(&|v| fmt_tick(*v))
            .y_formatter(&|v| fmt_tick(*v))
            .light_grid_style(BLACK.mix(0.08))
            .bold_grid_style(BLACK.mix(0.2))
            .max_light_lines(1)
            .tick_size(ctx.px(6.0))
            .draw()?;

        // Quads sorted far to near (painter's algorithm), shaded by a light from the north-west.
        let z = |i: usize, j: usize| grid.at(i, j).clamp(lo, cap);
        let mut quads: Vec<Quad> = Vec::new();
        let (sx, sz) = (w_km / (cap - lo).max(1e-9), h_km / (cap - lo).max(1e-9));
        for j in 0..grid.ny() - 1 {
            for i in 0..grid.nx() - 1 {
                let (x0, y0) = centre_km(&grid, i, j);
                let (x1, y1) = centre_km(&grid, i + 1, j + 1);
                let v = [z(i, j), z(i + 1, j), z(i + 1, j + 1), z(i, j + 1)];
                let pts = [to3(x0, y0, v[0]), to3(x1, y0, v[1]), to3(x1, y1, v[2]), to3(x0, y1, v[3])];
                let mean = v.iter().sum::<f64>() / 4.0;
                // Surface normal in scaled coordinates (x, u, y).
                let du_dx = ((v[1] + v[2]) - (v[0] + v[3])) / 2.0 / (x1 - x0) * sx * 0.45;
                let du_dy = ((v[3] + v[2]) - (v[0] + v[1])) / 2.0 / (y1 - y0) * sz * 0.45;
                let nrm = (du_dx * du_dx + du_dy * du_dy + 1.0).sqrt();
                let light = ((du_dx * 0.5 - du_dy * 0.5 + 1.0) / nrm / 1.2247).clamp(0.0, 1.0);
                // Nearer cells of a height field seen from above sit lower on the screen at the base level.
                let depth = -chart.plotting_area().map_coordinate(&to3((x0 + x1) / 2.0, (y0 + y1) / 2.0, lo)).1;
                quads.push((depth, pts, mean, light));
            }
        }
        quads.sort_by_key(|q| std::cmp::Reverse(q.0));
        let frac = |v: f64| (v - lo) / (cap - lo).max(1e-12);
        for (_, pts, mean, light) in &quads {
            let c = VIRIDIS.at(frac(*mean));
            let k = 0.72 + 0.28 * light;
            let shaded = RGBColor((c[0] as f64 * k) as u8, (c[1] as f64 * k) as u8, (c[2] as f64 * k) as u8);
            chart.plotting_area().draw(&Polygon::new(pts.to_vec(), shaded.filled()))?;
        }
        // Axis titles beside the two front edges of the base and above the U axis.
        use plotters::style::text_anchor::{HPos, VPos};
        let label = ctx.label_font();
        let place = |x: f64, y: f64, u: f64| chart.plotting_area().map_coordinate(&to3(x, y, u));
        let corners = [(0.0, 0.0), (w_km, 0.0), (w_km, h_km), (0.0, h_km)];
        let screen: Vec<(i32, i32)> = corners.iter().map(|&(x, y)| place(x, y, lo)).collect();
        let front = (0..4).max_by_key(|&k| screen[k].1).expect("four corners");
        let centre = place(w_km / 2.0, h_km / 2.0, lo);
        let (fx, fy) = corners[front];
        for (name, other) in [("x (km, east)", (w_km - fx, fy)), ("y (km, north)", (fx, h_km - fy))] {
            let a = screen[front];
            let b = place(other.0, other.1, lo);
            let m = ((a.0 + b.0) as f64 / 2.0, (a.1 + b.1) as f64 / 2.0);
            let (dx, dy) = (m.0 - centre.0 as f64, m.1 - centre.1 as f64);
            let d = (dx * dx + dy * dy).sqrt().max(1.0);
            let off = 62.0 * ctx.s;
            let p = ((m.0 + dx / d * off).round() as i32, (m.1 + dy / d * off).round() as i32);
            let h = if dx < 0.0 { HPos::Right } else { HPos::Left };
            text(root, name, &label, p, h, VPos::Top)?;
        }
        let left = (0..4).min_by_key(|&k| screen[k].0).expect("four corners");
        let top = place(corners[left].0, corners[left].1, cap);
        text(root, "U", &label, (top.0, top.1 - ctx.px(14.0)), HPos::Center, VPos::Bottom)?;

        let bands = 64;
        let fine: Vec<f64> = (0..=bands).map(|i| lo + (cap - lo) * i as f64 / bands as f64).collect();
        let colours = (0..bands).map(|i| VIRIDIS.at((i as f64 + 0.5) / bands as f64)).collect();
        let step = nice_step(cap - lo, 6);
        let first = (lo / step).ceil() as i64;
        let ticks =
            (first..).map(|k| k as f64 * step).take_while(|v| *v <= cap + 1e-9).map(|v| (v, fmt_tick(v))).collect();
        let bar =
            ColourBar { bounds: fine, colours, ticks, label: "potential U (dimensionless)".into(), extend_high: true };
        let bx = ctx.width as i32 - bar_w + ctx.px(20.0);
        bar.draw(root, ctx, (bx, ctx.px(150.0)), ctx.px(28.0), height - ctx.px(250.0))?;
        Ok(())
    }
}
