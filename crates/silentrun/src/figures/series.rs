//! Time series: E_tot(t) per vehicle with θ and the detections, and the
//! actuators (propeller speed, rudder) of dynamic vehicle models.

use super::Plot;
use super::draw::*;
use super::maps::vehicle_colour;
use crate::output::RunOutput;
use crate::sim::TrajectoryRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// The largest 1, 2 or 5 × 10^k not above `v` (> 0).
fn nice_125_below(v: f64) -> f64 {
    let k = v.log10().floor();
    let m = v / 10f64.powf(k);
    let n = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    n * 10f64.powf(k)
}

/// The smallest 1, 2 or 5 × 10^k not below `v` (> 0).
fn nice_125_above(v: f64) -> f64 {
    let k = v.log10().floor();
    let m = v / 10f64.powf(k);
    let n = if m <= 1.0 + 1e-12 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    n * 10f64.powf(k)
}

/// Ticks of a log axis over [lo, hi]: 1, 2, 5 × 10^k (decades only when that gives more than 10), flagged major at decades.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, bool)> {
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let all: Vec<(f64, bool)> = (k0..=k1)
        .flat_map(|k| [1.0, 2.0, 5.0].map(|m| (m * 10f64.powi(k), m == 1.0)))
        .filter(|(v, _)| within(*v))
        .collect();
    if all.len() > 10 { all.into_iter().filter(|(_, major)| *major).collect() } else { all }
}

/// Min–max decimation: about `buckets` buckets, each kept as its least and
/// largest sample in time order (peaks survive).
fn decimate(rows: &[TrajectoryRow], value: impl Fn(&TrajectoryRow) -> Option<f64>, buckets: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = rows.iter().filter_map(|r| value(r).map(|v| (r.t / 3600.0, v))).collect();
    if pts.len() <= 2 * buckets {
        return pts;
    }
    let per = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for chunk in pts.chunks(per) {
        let lo = chunk.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).expect("chunk");
        let hi = chunk.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)).expect("chunk");
        if lo.0 <= hi.0 {
            out.extend([lo, hi]);
        } else {
            out.extend([hi, lo]);
        }
    }
    if let Some(last) = pts.last() {
        out.push(*last);
    }
    out
}

/// Data points as a pixel polyline without repeated consecutive pixels
/// (zero-length segments of thick lines render as spikes in the bitmap backend).
fn polyline_px(pts: &[(f64, f64)], to_px: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(pts.len());
    for p in pts {
        let q = to_px(p);
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    out
}

fn vehicle_items(run: &RunOutput) -> Vec<(Glyph, String)> {
    run.vehicles()
        .iter()
        .map(|v| (Glyph::Line(vehicle_colour(v.vehicle), 3, false), format!("vehicle {}", v.vehicle)))
        .collect()
}

/// E_tot(t) of every vehicle, log scale, with θ and the detections.
pub(crate) struct EnergySeries<'a> {
    pub run: &'a RunOutput,
}

impl EnergySeries<'_> {
    fn legend(&self) -> Vec<(Glyph, String)> {
        let mut items = vehicle_items(self.run);
        items.push((Glyph::Line(BLACK, 2, true), format!("θ = {}", fmt_tick(self.run.metrics.detection_threshold))));
        items.push((Glyph::Dot(WHITE), format!("detection (noisy {E_TOT} ≥ θ)")));
        items
    }
    const PLOT_H: f64 = 560.0;
}

impl Plot for EnergySeries<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let base = ctx.px(95.0 + Self::PLOT_H + 90.0);
        even(base + legend_height(ctx, &self.legend(), ctx.width as i32 - ctx.px(48.0)) + ctx.px(10.0))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let theta = run.metrics.detection_threshold;
        let tf_h = run.t_end() / 3600.0;
        let all = run.vehicles().iter().flat_map(|v| v.rows.iter().map(|r| r.e_tot)).filter(|e| *e > 0.0);
        let (emin, emax) = all.fold((f64::INFINITY, 0.0f64), |(a, b), e| (a.min(e), b.max(e)));
        let lo = nice_125_below(emin.max(1e-12) / 1.3);
        let hi = nice_125_above(emax.max(theta) * 1.6);
        let (llo, lhi) = (lo.log10(), hi.log10());
        let detections = run.metrics.fleet.detections;
        title(
            root,
            ctx,
            "Received sensor energy along each path",
            &format!(
                "noise-free {E_TOT} at each vehicle's position; {} of {} vehicles detected; strategy {}",
                detections,
                run.vehicles().len(),
                run.metrics.strategy
            ),
        )?;
        let area = root
            .clone()
            .shrink((ctx.px(10.0), ctx.px(95.0)), (ctx.width as i32 - ctx.px(40.0), ctx.px(Self::PLOT_H + 90.0)));
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(ctx.px(80.0))
            .y_label_area_size(ctx.px(110.0))
            .build_cartesian_2d(0.0..tf_h.max(1e-6), llo..lhi)?;
        chart
            .configure_mesh()
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .disable_y_mesh()
            .max_light_lines(4)
            .x_desc("time t (h)")
            .y_desc(format!("{E_TOT} (sensor energy units, log scale)"))
            .x_labels(10)
            .y_labels(0)
            .x_label_formatter(&|v| fmt_tick(*v))
            .y_label_formatter(&|_| String::new())
            .label_style(ctx.tick_font())
            .axis_desc_style(ctx.label_font())
            .set_all_tick_mark_size(ctx.px(8.0))
            .draw()?;
        // Log-scale ticks at 1, 2 and 5 × 10^k, with grid lines.
        let font = ctx.tick_font();
        for (v, major) in log_ticks(lo, hi) {
            let a = chart.backend_coord(&(0.0, v.log10()));
            let b = chart.backend_coord(&(tf_h.max(1e-6), v.log10()));
            let grid = if major { BLACK.mix(0.18) } else { BLACK.mix(0.07) };
            root.draw(&PathElement::new(vec![a, b], grid.stroke_width(1)))?;
            root.draw(&PathElement::new(vec![(a.0 - ctx.px(8.0), a.1), a], BLACK.stroke_width(1)))?;
            text(root, &fmt_tick(v), &font, (a.0 - ctx.px(12.0), a.1), HPos::Right, VPos::Center)?;
        }
        let plot_w = chart.backend_coord(&(tf_h.max(1e-6), llo)).0 - chart.backend_coord(&(0.0, llo)).0;
        for v in run.vehicles() {
            let pts: Vec<(f64, f64)> =
                decimate(&v.rows, |r| (r.e_tot > 0.0).then_some(r.e_tot), plot_w.max(100) as usize)
                    .into_iter()
                    .map(|(t, e)| (t, e.log10()))
                    .collect();
            let line = polyline_px(&pts, |p| chart.backend_coord(p));
            polyline(root, ctx, &line, vehicle_colour(v.vehicle).stroke_width(ctx.px(2.5) as u32))?;
        }
        chart.draw_series(DashedLineSeries::new(
            vec![(0.0, theta.log10()), (tf_h, theta.log10())],
            ctx.px(12.0),
            ctx.px(7.0),
            BLACK.stroke_width(ctx.px(2.0) as u32),
        ))?;
        for v in run.vehicles() {
            for r in v.rows.iter().filter(|r| r.detection) {
                let c = chart.backend_coord(&(r.t / 3600.0, r.e_tot.max(lo).log10()));
                root.draw(&Circle::new(c, ctx.px(9.0), BLACK.filled()))?;
                root.draw(&Circle::new(c, ctx.px(6.0), vehicle_colour(v.vehicle).filled()))?;
            }
        }
        let items = self.legend();
        legend(root, ctx, &items, (ctx.px(24.0), ctx.px(95.0 + Self::PLOT_H + 90.0)), ctx.width as i32 - ctx.px(48.0))
    }
}

/// Propeller speed and rudder angle of every vehicle (dynamic models only).
pub(crate) struct ActuatorSeries<'a> {
    pub run: &'a RunOutput,
}

impl ActuatorSeries<'_> {
    const PANEL_H: f64 = 380.0;
}

impl Plot for ActuatorSeries<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let base = ctx.px(95.0 + 2.0 * Self::PANEL_H + 60.0);
        even(base + legend_height(ctx, &vehicle_items(self.run), ctx.width as i32 - ctx.px(48.0)) + ctx.px(10.0))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let tf_h = run.t_end() / 3600.0;
        title(
            root,
            ctx,
            "Actuators of the vehicle model",
            &format!(
                "propeller speed and rudder angle at each planner step ({} model)",
                run.world.vehicle_model.label()
            ),
        )?;
        type Pick = fn(&TrajectoryRow) -> Option<f64>;
        let panels: [(&str, Pick); 2] = [
            ("propeller speed (rpm)", |r| r.telemetry.map(|d| d.rpm)),
            ("rudder angle (deg, + to port)", |r| r.telemetry.map(|d| d.rudder_deg)),
        ];
        for (k, (label, pick)) in panels.iter().enumerate() {
            let top = ctx.px(95.0 + k as f64 * Self::PANEL_H);
            let last = k + 1 == panels.len();
            let h = ctx.px(Self::PANEL_H) + if last { ctx.px(60.0) } else { 0 };
            let area = root.clone().shrink((ctx.px(10.0), top), (ctx.width as i32 - ctx.px(40.0), h));
            let series: Vec<Vec<(f64, f64)>> = run.vehicles().iter().map(|v| decimate(&v.rows, pick, 1500)).collect();
            let (mut lo, mut hi) =
                series.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
            if !lo.is_finite() {
                (lo, hi) = (0.0, 1.0);
            }
            let pad = ((hi - lo) * 0.06).max(1e-3);
            let mut chart = ChartBuilder::on(&area)
                .x_label_area_size(if last { ctx.px(80.0) } else { ctx.px(20.0) })
                .y_label_area_size(ctx.px(110.0))
                .margin_bottom(ctx.px(if last { 0.0 } else { 14.0 }))
                .build_cartesian_2d(0.0..tf_h.max(1e-6), (lo - pad)..(hi + pad))?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(BLACK.mix(0.05))
                .max_light_lines(4)
                .bold_line_style(BLACK.mix(0.15))
                .y_desc(*label)
                .x_labels(10)
                .y_labels(6)
                .x_label_formatter(&|v| fmt_tick(*v))
                .y_label_formatter(&|v| fmt_tick(*v))
                .label_style(ctx.tick_font())
                .axis_desc_style(ctx.label_font())
                .set_all_tick_mark_size(ctx.px(8.0));
            if last {
                mesh.x_desc("time t (h)");
            } else {
                mesh.x_label_formatter(&|_| String::new());
            }
            mesh.draw()?;
            for (v, pts) in run.vehicles().iter().zip(series) {
                let line = polyline_px(&pts, |p| chart.backend_coord(p));
                polyline(root, ctx, &line, vehicle_colour(v.vehicle).stroke_width(ctx.px(2.0).max(1) as u32))?;
            }
        }
        let y = ctx.px(95.0 + 2.0 * Self::PANEL_H + 60.0);
        legend(root, ctx, &vehicle_items(run), (ctx.px(24.0), y), ctx.width as i32 - ctx.px(48.0))
    }
}
