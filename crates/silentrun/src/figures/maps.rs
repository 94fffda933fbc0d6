//! Map figures of S: the current field, the potential U, the received
//! energy E_tot and the paths, with equal km scales on both axes.

use super::Plot;
use super::colormap::{CIVIDIS, OKABE_ITO, VIRIDIS};
use super::draw::*;
use super::field::{contours, fill_levels, finite_max, finite_min, grid_size, quantile, sample};
use crate::geometry::{Grid, Vec2};
use crate::output::RunOutput;
use crate::potential::{Potential, Situation, TermKind};
use crate::units::m_to_km;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A time for titles: hours with two decimals.
pub(crate) fn hours(t: f64) -> String {
    format!("{:.2} h", t / 3600.0)
}

fn region_km(run: &RunOutput) -> (f64, f64) {
    (m_to_km(run.world.region.width), m_to_km(run.world.region.height))
}

fn km(p: Vec2) -> (f64, f64) {
    (m_to_km(p.x), m_to_km(p.y))
}

/// The vehicle colour of index `j`.
pub(crate) fn vehicle_colour(j: usize) -> RGBColor {
    rgb(OKABE_ITO[j % OKABE_ITO.len()])
}

/// Pixel polyline of a vehicle's path up to `t`, points closer than 1.5 px to the last kept dropped.
fn path_px<DB: DrawingBackend>(chart: &Chart<'_, DB>, run: &RunOutput, j: usize, t: f64) -> Vec<(i32, i32)> {
    let rows = run.vehicles()[j].rows_until(t);
    let mut out: Vec<(i32, i32)> = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let p = chart.backend_coord(&km(r.position));
        let keep = out.last().is_none_or(|l| {
            let (dx, dy) = (p.0 - l.0, p.1 - l.1);
            dx * dx + dy * dy >= 2 || (k + 1 == rows.len() && (dx, dy) != (0, 0))
        });
        if keep {
            out.push(p);
        }
    }
    out
}

/// Obstacles: filled when known (`known` None: all known), outlined when not yet sensed.
fn obstacles<DB: DrawingBackend>(chart: &Chart<'_, DB>, ctx: &Ctx, run: &RunOutput, known: Option<&[usize]>) -> Drawn
where
    DB::ErrorType: 'static,
{
    for (i, o) in run.world.obstacles.iter().enumerate() {
        let pts: Vec<(f64, f64)> = o.vertices().iter().map(|v| km(*v)).collect();
        if known.is_none_or(|k| k.contains(&i)) {
            chart.plotting_area().draw(&Polygon::new(pts, OBSTACLE.filled()))?;
        } else {
            let mut ring = pts;
            ring.push(ring[0]);
            chart.plotting_area().draw(&PathElement::new(ring.clone(), WHITE.stroke_width(ctx.px(5.0) as u32)))?;
            chart.plotting_area().draw(&PathElement::new(ring, OBSTACLE.stroke_width(ctx.px(2.5) as u32)))?;
        }
    }
    Ok(())
}

/// Sensors at `t` (open triangles), with their tracks over [t0, t] when `tracks`.
fn sensors<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    ctx: &Ctx,
    run: &RunOutput,
    t: f64,
    tracks: Option<RGBColor>,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let w = &run.world;
    if let Some(colour) = tracks {
        for s in w.network.sensors() {
            let pts: Vec<(i32, i32)> = s
                .trajectory
                .waypoints_over(w.t0, t.max(w.t0))
                .iter()
                .map(|(_, p)| chart.backend_coord(&km(*p)))
                .collect();
            root.draw(&PathElement::new(pts, colour.stroke_width(ctx.px(2.0).max(1) as u32)))?;
        }
    }
    for s in w.network.sensors() {
        sensor_marker(root, ctx, chart.backend_coord(&km(s.trajectory.position(t))))?;
    }
    Ok(())
}

/// Vehicles at `t`: dotted paths so far, filled triangles along the heading,
/// heading arrows and their numbers.
fn vehicles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    ctx: &Ctx,
    run: &RunOutput,
    t: f64,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    for v in run.vehicles() {
        dotted_path(root, ctx, &path_px(chart, run, v.vehicle, t), BLACK)?;
    }
    for v in run.vehicles() {
        let Some(r) = v.row_at(t) else { continue };
        let c = chart.backend_coord(&km(r.position));
        let len = 46.0 * ctx.s;
        let tip = (c.0 + (len * r.heading.cos()).round() as i32, c.1 - (len * r.heading.sin()).round() as i32);
        arrow(root, c, tip, 15.0 * ctx.s, ctx.px(3.0) as u32, BLACK, true)?;
        vehicle_marker(root, ctx, c, r.heading, BLACK)?;
        let label = format!("{}", v.vehicle);
        let font = ctx.bold(20.0);
        let off = ctx.px(16.0);
        // The number sits on the side away from the heading arrow.
        let (lx, ly) =
            (c.0 - (off as f64 * r.heading.cos()) as i32 - off / 2, c.1 + (off as f64 * r.heading.sin()) as i32);
        let halo = font.color(&WHITE);
        for (dx, dy) in [(-2, 0), (2, 0), (0, -2), (0, 2), (-1, -1), (1, 1), (-1, 1), (1, -1)] {
            text(root, &label, &halo, (lx + dx, ly + dy), HPos::Center, VPos::Center)?;
        }
        text(root, &label, &font, (lx, ly), HPos::Center, VPos::Center)?;
    }
    Ok(())
}

fn scene_legend(known_outline: bool) -> Vec<(Glyph, String)> {
    let mut items = vec![
        (Glyph::Vehicle, "vehicle (number)".to_string()),
        (Glyph::Arrow, "heading".to_string()),
        (Glyph::Dots, "path so far".to_string()),
        (Glyph::Sensor, "sensor".to_string()),
        (Glyph::Obstacle, if known_outline { "obstacle, sensed".to_string() } else { "obstacle".to_string() }),
    ];
    if known_outline {
        items.push((Glyph::ObstacleOutline, "obstacle, not yet sensed".to_string()));
    }
    items
}

fn height_with_legend(ctx: &Ctx, frame: &MapFrame, items: &[(Glyph, String)]) -> u32 {
    even(frame.base_height + legend_height(ctx, items, ctx.width as i32 - ctx.px(48.0)) + ctx.px(10.0))
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    frame: &MapFrame,
    items: &[(Glyph, String)],
) -> Drawn
where
    DB::ErrorType: 'static,
{
    legend(root, ctx, items, (ctx.px(24.0), frame.base_height), ctx.width as i32 - ctx.px(48.0))
}

/// Evenly spaced band bounds from `lo` to `hi` with a nice step (about `n` bands).
fn linear_bounds(lo: f64, hi: f64, n: usize) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, n);
    let lo = (lo / step).floor() * step;
    let hi = ((hi / step).ceil() * step).max(lo + step);
    let k = ((hi - lo) / step).round() as usize;
    ((0..=k).map(|i| lo + i as f64 * step).collect(), step)
}

fn colours_for(map: &super::colormap::Colormap, bands: usize, lighten_by: f64) -> Vec<[u8; 3]> {
    (0..bands).map(|i| lighten(map.at((i as f64 + 0.5) / bands as f64), lighten_by)).collect()
}

/// Columns of the grid that contour lines are traced on (smoother than the fill's 2-px cells).
const CONTOUR_COLUMNS: usize = 200;

fn contour_rows(w_km: f64, h_km: f64) -> usize {
    ((CONTOUR_COLUMNS as f64 * h_km / w_km).round() as usize).max(2)
}

fn draw_contours<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    chart: &Chart<'_, DB>,
    grid: &Grid,
    levels: &[f64],
    style: ShapeStyle,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    // Lines are thinned to vertices a few px apart: thick polylines of
    // pixel-short segments render jagged.
    let min_step = if style.stroke_width > 1 { 6.0 } else { 3.0 };
    for &l in levels {
        for line in contours(grid, l) {
            let closed = line.len() > 2 && line.first() == line.last();
            let px: Vec<(i32, i32)> = line.iter().map(|p| chart.backend_coord(p)).collect();
            let mut thin: Vec<(i32, i32)> = Vec::with_capacity(px.len());
            for (k, p) in px.iter().enumerate() {
                let far = thin.last().is_none_or(|q: &(i32, i32)| {
                    let (dx, dy) = ((p.0 - q.0) as f64, (p.1 - q.1) as f64);
                    (dx * dx + dy * dy).sqrt() >= min_step
                });
                if (far || k + 1 == px.len()) && thin.last() != Some(p) {
                    thin.push(*p);
                }
            }
            if closed && thin.len() > 2 && thin.last() != thin.first() {
                thin.push(thin[0]);
            }
            polyline(root, ctx, &thin, style)?;
        }
    }
    Ok(())
}

/// Fig. 1: the current field at `t`, arrows over the speed.
pub(crate) struct CurrentsMap<'a> {
    pub run: &'a RunOutput,
    pub t: f64,
}

impl CurrentsMap<'_> {
    fn legend(&self, ctx: &Ctx, reference: f64, scale_px: f64) -> Vec<(Glyph, String)> {
        let mut items =
            vec![(Glyph::QuiverArrow((reference * scale_px).round() as i32), format!("{} m/s", fmt_tick(reference)))];
        items.extend(scene_legend(false).into_iter().filter(|(g, _)| matches!(g, Glyph::Sensor | Glyph::Obstacle)));
        let _ = ctx;
        items
    }

    /// Arrow spacing (km), the reference speed (m/s) and px per m/s.
    fn quiver(&self, frame: &MapFrame, max_speed: f64) -> (f64, f64, f64) {
        let (w_km, _) = region_km(self.run);
        let spacing = nice_step(w_km, 30);
        let px_per_km = frame.w as f64 / w_km;
        let reference = if max_speed > 0.0 { nice_step(max_speed, 2) } else { 0.1 };
        // The fastest arrow spans about one grid spacing.
        let scale = 1.0 * spacing * px_per_km / max_speed.max(1e-9).max(0.5 * reference);
        (spacing, reference, scale)
    }

    fn max_speed(&self) -> f64 {
        let g = sample(self.run.world.region, 90, 82, |q| self.run.world.current.velocity(q, self.t).norm());
        finite_max(&g).max(0.0)
    }
}

/// The data time (UTC) of simulation time `t` when the scenario's currents name it
/// (`currents.start_time`): ` (2019-01-01T08:00:00Z)`; empty otherwise.
fn data_time(run: &RunOutput, t: f64) -> String {
    let spec = &run.world.spec;
    let crate::currents::CurrentsSpec::File { start_time: Some(start), .. } = &spec.currents else {
        return String::new();
    };
    crate::currents::netcdf::parse_utc(start)
        .map_or(String::new(), |s| format!(" ({})", crate::currents::netcdf::format_utc(s + t - spec.time.start_s)))
}

impl Plot for CurrentsMap<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let (w_km, h_km) = region_km(self.run);
        let frame = MapFrame::new(ctx, w_km, h_km, true);
        let (_, reference, scale) = self.quiver(&frame, self.max_speed());
        height_with_legend(ctx, &frame, &self.legend(ctx, reference, scale))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w_km, h_km) = region_km(run);
        let frame = MapFrame::new(ctx, w_km, h_km, true);
        let max_speed = self.max_speed();
        let still = max_speed <= 1e-9;
        title(
            root,
            ctx,
            &format!("Current field over S at t = {}{}", hours(self.t), data_time(run, self.t)),
            &if still {
                "still water: the scenario has no current".to_string()
            } else {
                format!("arrows: current velocity; shading: speed (largest {:.2} m/s)", max_speed)
            },
        )?;
        let chart = frame.chart(root, ctx, w_km, h_km)?;
        let (nx, ny) = grid_size(ctx.format, frame.w, frame.h, w_km, h_km);
        let grid = sample(run.world.region, nx, ny, |q| run.world.current.velocity(q, self.t).norm());
        let (bounds, step) = linear_bounds(0.0, if still { 0.1 } else { max_speed }, 8);
        let colours = colours_for(&CIVIDIS, bounds.len() - 1, 0.45);
        fill_levels(chart.plotting_area(), &grid, &bounds, &colours)?;
        obstacles(&chart, ctx, run, None)?;
        let (spacing, reference, scale) = self.quiver(&frame, max_speed);
        if !still {
            let (nxa, nya) = ((w_km / spacing).floor() as usize, (h_km / spacing).floor() as usize);
            let (ox, oy) = ((w_km - (nxa as f64 - 1.0) * spacing) / 2.0, (h_km - (nya as f64 - 1.0) * spacing) / 2.0);
            for j in 0..nya {
                for i in 0..nxa {
                    let (x, y) = (ox + i as f64 * spacing, oy + j as f64 * spacing);
                    let q = Vec2::new(x * 1000.0, y * 1000.0);
                    if run.world.obstacles.iter().any(|o| o.contains(q)) {
                        continue;
                    }
                    let u = run.world.current.velocity(q, self.t);
                    let c = chart.backend_coord(&(x, y));
                    let half = (u.x * scale / 2.0, u.y * scale / 2.0);
                    let a = ((c.0 as f64 - half.0).round() as i32, (c.1 as f64 + half.1).round() as i32);
                    let b = ((c.0 as f64 + half.0).round() as i32, (c.1 as f64 - half.1).round() as i32);
                    let len = (u.norm() * scale).max(1.0);
                    arrow(root, a, b, (0.35 * len).min(11.0 * ctx.s), ctx.px(2.0).max(1) as u32, BLACK, false)?;
                }
            }
        }
        sensors(root, &chart, ctx, run, self.t, None)?;
        frame.border(root)?;
        let ticks = bounds.iter().step_by(if bounds.len() > 9 { 2 } else { 1 }).map(|v| (*v, fmt_tick(*v))).collect();
        let _ = step;
        let bar = ColourBar { bounds, colours, ticks, label: "current speed (m/s)".into(), extend_high: false };
        let ((bx, by), bw, bh) = frame.colour_bar_box(ctx);
        bar.draw(root, ctx, (bx, by), bw, bh)?;
        draw_legend(root, ctx, &frame, &self.legend(ctx, reference, scale))
    }
}

/// U of vehicle `j` at `t` sampled on an `nx × ny` grid: the `potential`
/// its steering followed then, with the obstacles it knew and the vehicles
/// under way (from the saved rows); the boundary repulsion only when `boundary`.
pub(crate) fn potential_grid(
    run: &RunOutput,
    j: usize,
    t: f64,
    potential: &Potential,
    (nx, ny): (usize, usize),
    boundary: bool,
) -> crate::Result<Grid> {
    let w = &run.world;
    let snapshot = w.network.snapshot(t);
    let known: Vec<_> = run.known_obstacles_at(j, t)?.into_iter().map(|i| w.obstacles[i].clone()).collect();
    let others = run.others_at(j, t);
    let situation = Situation {
        t,
        sensors: &snapshot,
        known_obstacles: &known,
        others: &others,
        goal: w.vehicles[j].goal,
        current: Vec2::zeros(),
        reading: None,
    };
    let u = if boundary { potential.clone() } else { potential.without(TermKind::BoundaryRepulsion) };
    Ok(sample(w.region, nx, ny, |q| u.value(q, &situation)))
}

/// What U holds, in words, for the subtitle: exposure, attractions, repulsion (by source), other terms.
pub(crate) fn potential_terms_text(potential: &Potential, boundary: bool) -> String {
    let kinds: Vec<TermKind> =
        potential.terms().iter().map(|t| t.kind()).filter(|k| boundary || *k != TermKind::BoundaryRepulsion).collect();
    let mut parts = vec![];
    for k in &kinds {
        if let TermKind::Exposure { weight } = k {
            parts.push(format!("{}·{E_TOT}", fmt_tick(*weight)));
        }
    }
    for k in &kinds {
        if let TermKind::Attraction(name) = k {
            parts.push(name.to_string());
        }
    }
    let sources: Vec<&str> = kinds
        .iter()
        .filter_map(|k| match k {
            TermKind::ObstacleRepulsion => Some("obstacles sensed"),
            TermKind::VehicleRepulsion => Some("vehicles"),
            TermKind::BoundaryRepulsion => Some("boundary"),
            _ => None,
        })
        .collect();
    if !sources.is_empty() {
        parts.push(format!("repulsion ({})", sources.join(", ")));
    }
    for k in &kinds {
        if let TermKind::Other(name) = k {
            parts.push(name.to_string());
        }
    }
    parts.join(" + ")
}

/// The upper end of U's colour scale: its 90 % quantile, rounded up to a nice number.
pub(crate) fn potential_cap(grid: &Grid) -> f64 {
    let q = quantile(grid, 0.9).max(1e-9);
    let step = nice_step(q, 4);
    (q / step).ceil() * step
}

/// Fig. 2: U of one vehicle at `t`, with every vehicle, sensor and obstacle.
pub(crate) struct PotentialMap<'a> {
    pub run: &'a RunOutput,
    pub t: f64,
    pub vehicle: usize,
    /// What the vehicle's steering followed at `t`.
    pub potential: &'a Potential,
}

impl Plot for PotentialMap<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let (w_km, h_km) = region_km(self.run);
        height_with_legend(ctx, &MapFrame::new(ctx, w_km, h_km, true), &self.legend())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w_km, h_km) = region_km(run);
        let frame = MapFrame::new(ctx, w_km, h_km, true);
        let (nx, ny) = grid_size(ctx.format, frame.w, frame.h, w_km, h_km);
        let grid = potential_grid(run, self.vehicle, self.t, self.potential, (nx, ny), true)?;
        let coarse = potential_grid(
            run,
            self.vehicle,
            self.t,
            self.potential,
            (CONTOUR_COLUMNS, contour_rows(w_km, h_km)),
            true,
        )?;
        let cap = potential_cap(&coarse);
        let (bounds, _) = linear_bounds(finite_min(&coarse).max(0.0), cap, 16);
        let colours = colours_for(&VIRIDIS, bounds.len() - 1, 0.0);
        let arrived = run.metrics.vehicles[self.vehicle].arrival_time_s.is_some_and(|a| a <= self.t + 1e-6);
        let status = if arrived { " (arrived)" } else { "" };
        title(
            root,
            ctx,
            &format!("Potential U of vehicle {}{} at t = {}", self.vehicle, status, hours(self.t)),
            &format!("U = {}; strategy {}", potential_terms_text(self.potential, true), run.metrics.strategy),
        )?;
        let chart = frame.chart(root, ctx, w_km, h_km)?;
        fill_levels(chart.plotting_area(), &grid, &bounds, &colours)?;
        draw_contours(root, ctx, &chart, &coarse, &bounds[1..bounds.len() - 1], BLACK.mix(0.45).stroke_width(1))?;
        let known = run.known_obstacles_at(self.vehicle, self.t)?;
        obstacles(&chart, ctx, run, Some(&known))?;
        if let Some(g) = run.world.vehicles[self.vehicle].goal {
            let reached = run.metrics.vehicles[self.vehicle].arrival_time_s.is_some_and(|a| a <= self.t + 1e-6);
            goal_marker(root, ctx, chart.backend_coord(&km(g)), BLACK, reached)?;
        }
        sensors(root, &chart, ctx, run, self.t, None)?;
        vehicles(root, &chart, ctx, run, self.t)?;
        frame.border(root)?;
        let ticks = bounds.iter().step_by(2).map(|v| (*v, fmt_tick(*v))).collect();
        let bar = ColourBar { bounds, colours, ticks, label: "potential U (dimensionless)".into(), extend_high: true };
        let ((bx, by), bw, bh) = frame.colour_bar_box(ctx);
        bar.draw(root, ctx, (bx, by), bw, bh)?;
        draw_legend(root, ctx, &frame, &self.legend())
    }
}

impl PotentialMap<'_> {
    fn legend(&self) -> Vec<(Glyph, String)> {
        let mut items = scene_legend(true);
        items.push((Glyph::Goal(false), format!("goal of vehicle {}", self.vehicle)));
        items
    }
}

/// Fig. 3 (a–c): E_tot at `t` with the paths so far.
pub(crate) struct EnergyMap<'a> {
    pub run: &'a RunOutput,
    pub t: f64,
}

impl EnergyMap<'_> {
    fn legend(&self) -> Vec<(Glyph, String)> {
        let theta = self.run.metrics.detection_threshold;
        let mut items = scene_legend(false);
        items.insert(4, (Glyph::Line(WHITE_TRACK, 2, false), "sensor track".to_string()));
        items.push((Glyph::Line(BLACK, 3, false), format!("{E_TOT} = θ = {} (detection threshold)", fmt_tick(theta))));
        items
    }
}

/// The colour of sensor tracks over fields.
const WHITE_TRACK: RGBColor = RGBColor(235, 235, 235);

impl Plot for EnergyMap<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let (w_km, h_km) = region_km(self.run);
        height_with_legend(ctx, &MapFrame::new(ctx, w_km, h_km, true), &self.legend())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w_km, h_km) = region_km(run);
        let frame = MapFrame::new(ctx, w_km, h_km, true);
        let (nx, ny) = grid_size(ctx.format, frame.w, frame.h, w_km, h_km);
        let log_e = |q: Vec2| run.world.network.total_energy_at(q, self.t).max(1e-300).log10();
        let grid = sample(run.world.region, nx, ny, log_e);
        let coarse = sample(run.world.region, CONTOUR_COLUMNS, contour_rows(w_km, h_km), log_e);
        let theta = run.metrics.detection_threshold;
        let lo = finite_min(&coarse).floor().max(-12.0);
        let hi = (theta.log10().ceil() + 1.0).max(lo + 1.0);
        let per_decade = 4.0;
        let bands = ((hi - lo) * per_decade).round() as usize;
        let bounds: Vec<f64> = (0..=bands).map(|i| lo + i as f64 / per_decade).collect();
        let colours = colours_for(&VIRIDIS, bands, 0.0);
        title(
            root,
            ctx,
            &format!("Received sensor energy {E_TOT} at t = {}", hours(self.t)),
            &format!(
                "noise-free {E_TOT} (eq. 2) of {} sensors, log scale; paths of {} vehicles so far",
                run.world.network.sensors().len(),
                run.vehicles().len()
            ),
        )?;
        let chart = frame.chart(root, ctx, w_km, h_km)?;
        fill_levels(chart.plotting_area(), &grid, &bounds, &colours)?;
        draw_contours(root, ctx, &chart, &coarse, &[theta.log10()], BLACK.stroke_width(ctx.px(3.0) as u32))?;
        obstacles(&chart, ctx, run, None)?;
        sensors(root, &chart, ctx, run, self.t, Some(WHITE_TRACK))?;
        vehicles(root, &chart, ctx, run, self.t)?;
        frame.border(root)?;
        let ticks = (lo.ceil() as i32..=hi.floor() as i32).map(|e| (e as f64, fmt_tick(10f64.powi(e)))).collect();
        let bar =
            ColourBar { bounds, colours, ticks, label: format!("{E_TOT} (sensor energy units)"), extend_high: true };
        let ((bx, by), bw, bh) = frame.colour_bar_box(ctx);
        bar.draw(root, ctx, (bx, by), bw, bh)?;
        draw_legend(root, ctx, &frame, &self.legend())
    }
}

/// Fig. 3 (d): every path at tf, with starts, goals, arrivals and detections.
pub(crate) struct PathsMap<'a> {
    pub run: &'a RunOutput,
}

impl PathsMap<'_> {
    fn legend(&self) -> Vec<(Glyph, String)> {
        vec![
            (Glyph::Start, "start".into()),
            (Glyph::Goal(true), "goal, reached".into()),
            (Glyph::Goal(false), "goal, not reached".into()),
            (Glyph::Cross, format!("detection (noisy {E_TOT} ≥ θ)")),
            (Glyph::Sensor, "sensor at tf".into()),
            (Glyph::Line(RGBColor(150, 150, 150), 2, false), "sensor track".into()),
            (Glyph::Obstacle, "obstacle".into()),
        ]
    }
}

impl Plot for PathsMap<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let (w_km, h_km) = region_km(self.run);
        height_with_legend(ctx, &MapFrame::new(ctx, w_km, h_km, false), &self.legend())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w_km, h_km) = region_km(run);
        let frame = MapFrame::new(ctx, w_km, h_km, false);
        let tf = run.t_end();
        let f = &run.metrics.fleet;
        title(
            root,
            ctx,
            &format!("Paths of all vehicles at tf = {}", hours(tf)),
            &format!(
                "{}: {} of {} arrived, {} detected, mean exposure {:.0} E·m per vehicle",
                run.metrics.strategy,
                f.arrivals,
                run.vehicles().len(),
                f.detections,
                f.exposure_mean_e_m
            ),
        )?;
        let chart = frame.chart(root, ctx, w_km, h_km)?;
        obstacles(&chart, ctx, run, None)?;
        sensors(root, &chart, ctx, run, tf, Some(RGBColor(150, 150, 150)))?;
        for v in run.vehicles() {
            let colour = vehicle_colour(v.vehicle);
            let pts = path_px(&chart, run, v.vehicle, tf);
            polyline(root, ctx, &pts, WHITE.stroke_width(ctx.px(7.0) as u32))?;
            polyline(root, ctx, &pts, colour.stroke_width(ctx.px(3.5) as u32))?;
        }
        for v in run.vehicles() {
            let colour = vehicle_colour(v.vehicle);
            let setup = &run.world.vehicles[v.vehicle];
            let m = &run.metrics.vehicles[v.vehicle];
            let start = chart.backend_coord(&km(setup.start));
            start_marker(root, ctx, start, colour)?;
            if let Some(g) = setup.goal {
                goal_marker(root, ctx, chart.backend_coord(&km(g)), colour, m.arrived)?;
            }
            for r in v.rows.iter().filter(|r| r.detection) {
                cross_marker(root, ctx, chart.backend_coord(&km(r.position)), colour)?;
            }
            let font = ctx.bold(21.0).color(&colour);
            let halo = font.color(&WHITE);
            let (lx, ly) = (start.0 + ctx.px(12.0), start.1 - ctx.px(12.0));
            let label = format!("{}", v.vehicle);
            for (dx, dy) in [(-2, 0), (2, 0), (0, -2), (0, 2)] {
                text(root, &label, &halo, (lx + dx, ly + dy), HPos::Left, VPos::Bottom)?;
            }
            text(root, &label, &font, (lx, ly), HPos::Left, VPos::Bottom)?;
        }
        frame.border(root)?;
        draw_legend(root, ctx, &frame, &self.legend())
    }
}
