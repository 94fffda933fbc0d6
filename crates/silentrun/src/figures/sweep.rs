//! A weight sweep: exposure against power per goal-reaching vehicle of the
//! first strategy at every point, the Pareto front among the points whose
//! vehicles arrive, and the baseline when it was swept too.

use super::Plot;
use super::colormap::OKABE_ITO;
use super::draw::*;
use crate::experiment::{ARRIVAL_FLAG, BASELINE, SweepReport};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// The sweep's figure.
pub(crate) struct SweepPlot<'a> {
    pub report: &'a SweepReport,
}

impl SweepPlot<'_> {
    const PLOT_H: f64 = 760.0;

    fn legend(&self) -> Vec<(Glyph, String)> {
        let focus = &self.report.strategies[0];
        let mut items = vec![
            (Glyph::Dot(rgb(OKABE_ITO[5])), format!("{focus}, ≥ {:.0} % arrived", 100.0 * ARRIVAL_FLAG)),
            (Glyph::Dot(rgb([170, 170, 170])), format!("{focus}, fewer arrived (not on the front)")),
            (Glyph::Line(rgb(OKABE_ITO[6]), 3, false), "Pareto front (less exposure and less power)".to_string()),
        ];
        if self.report.strategies.iter().any(|s| s == BASELINE) {
            items.push((Glyph::Box(BLACK), format!("{BASELINE} at each point")));
        }
        // The points are numbered on the plot (their labels would overlap); the key names them.
        for (i, p) in self.report.points.iter().enumerate() {
            let arrived = 100.0 * p.summary[0].arrival_rate;
            items.push((Glyph::Tag(i + 1), format!("{} ({arrived:.0} % arrived)", self.label(&p.values))));
        }
        items
    }

    /// The point's parameters as `name=value` (last path component).
    fn label(&self, values: &[f64]) -> String {
        let r = self.report;
        r.axes
            .iter()
            .zip(values)
            .map(|(a, v)| format!("{}={}", a.path.rsplit('.').next().unwrap_or(&a.path), fmt_tick(*v)))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

impl Plot for SweepPlot<'_> {
    fn height(&self, ctx: &Ctx) -> u32 {
        let w = ctx.width as i32 - ctx.px(48.0);
        even(ctx.px(95.0 + Self::PLOT_H) + legend_height(ctx, &self.legend(), w) + ctx.px(10.0))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let r = self.report;
        let axes: Vec<&str> = r.axes.iter().map(|a| a.path.rsplit('.').next().unwrap_or(&a.path)).collect();
        title(
            root,
            ctx,
            &format!("Weight sweep of {}", r.strategies[0]),
            &format!(
                "{} points of {}, {} random scenarios each (seed {}); means over the vehicles that arrived",
                r.points.len(),
                axes.join(" × "),
                r.runs,
                r.seed
            ),
        )?;
        let baseline = r.strategies.iter().position(|s| s == BASELINE).filter(|&i| i > 0);
        let pick = |p: &crate::experiment::SweepPoint, i: usize| {
            let s = &p.summary[i];
            Some((s.power_arrived_m2_per_s?.mean, s.exposure_arrived_e_m?.mean))
        };
        let mut all: Vec<(f64, f64)> = r.points.iter().filter_map(|p| pick(p, 0)).collect();
        if let Some(b) = baseline {
            all.extend(r.points.iter().filter_map(|p| pick(p, b)));
        }
        let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for &(x, y) in &all {
            (x0, x1, y1) = (x0.min(x), x1.max(x), y1.max(y));
        }
        if all.is_empty() {
            (x0, x1, y1) = (0.0, 1.0, 1.0);
        }
        let pad = ((x1 - x0) * 0.12).max(0.02 * x1.abs()).max(1.0);
        let area =
            root.clone().shrink((ctx.px(10.0), ctx.px(95.0)), (ctx.width as i32 - ctx.px(20.0), ctx.px(Self::PLOT_H)));
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(ctx.px(80.0))
            .y_label_area_size(ctx.px(110.0))
            .margin_right(ctx.px(30.0))
            .margin_top(ctx.px(20.0))
            .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..(y1 * 1.15).max(1.0))?;
        chart
            .configure_mesh()
            .light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.12))
            .x_desc("power required per arrived vehicle (m²/s)")
            .y_desc("exposure per arrived vehicle (E·m)")
            .x_label_formatter(&|v| fmt_tick(*v))
            .y_label_formatter(&|v| fmt_tick(*v))
            .label_style(ctx.tick_font())
            .axis_desc_style(ctx.label_font())
            .set_all_tick_mark_size(ctx.px(8.0))
            .draw()?;
        // The front, joined in order of power.
        let mut front: Vec<(f64, f64)> = r.points.iter().filter(|p| p.pareto).filter_map(|p| pick(p, 0)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let front_colour = rgb(OKABE_ITO[6]);
        chart.draw_series(std::iter::once(PathElement::new(front, front_colour.stroke_width(ctx.px(3.0) as u32))))?;
        let radius = ctx.px(7.0);
        for (i, p) in r.points.iter().enumerate() {
            if let Some(b) = baseline.and_then(|b| pick(p, b)) {
                let c = chart.backend_coord(&b);
                let h = radius - ctx.px(1.0);
                root.draw(&Rectangle::new([(c.0 - h, c.1 - h), (c.0 + h, c.1 + h)], BLACK.filled()))?;
            }
            let Some(xy) = pick(p, 0) else { continue };
            let arrived = p.summary[0].arrival_rate >= ARRIVAL_FLAG;
            let colour = if arrived { rgb(OKABE_ITO[5]) } else { rgb([170, 170, 170]) };
            let c = chart.backend_coord(&xy);
            root.draw(&Circle::new(c, radius, colour.filled()))?;
            root.draw(&Circle::new(c, radius, BLACK.stroke_width(1)))?;
            if p.pareto {
                root.draw(&Circle::new(c, radius + ctx.px(4.0), front_colour.stroke_width(ctx.px(2.0) as u32)))?;
            }
            let font = ctx.font(14.0);
            text(root, &(i + 1).to_string(), &font, (c.0 + radius + ctx.px(6.0), c.1), HPos::Left, VPos::Center)?;
        }
        let at = (ctx.px(24.0), ctx.px(95.0 + Self::PLOT_H));
        legend(root, ctx, &self.legend(), at, ctx.width as i32 - ctx.px(48.0))
    }
}
