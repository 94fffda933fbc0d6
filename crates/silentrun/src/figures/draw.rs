//! Drawing helpers shared by every figure: text styles, markers with halos,
//! colour bars, legends and the equal-scale map frame. Everything here works
//! in backend pixels; `s` is the figure's scale (width / 1200 px).

use super::ImageFormat;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Result of a drawing step (plotters' errors, boxed).
pub(crate) type Drawn<T = ()> = std::result::Result<T, Box<dyn std::error::Error>>;

/// E with the subscript "tot" (DejaVu Sans has the subscript letters).
pub(crate) const E_TOT: &str = "Eₜₒₜ";

/// The font family every figure uses (DejaVu Sans, registered from bytes).
pub(crate) const FAMILY: &str = "sans-serif";

/// What a figure is drawn for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx {
    /// Image width, px.
    pub width: u32,
    /// Scale of every size: width / 1200.
    pub s: f64,
    /// The output format (raster resolution of fields differs).
    pub format: ImageFormat,
}

impl Ctx {
    pub fn new(width: u32, format: ImageFormat) -> Self {
        Self { width, s: width as f64 / 1200.0, format }
    }
    /// `v` px at 1200 px width, scaled.
    pub fn px(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }
    /// Font of `size` px (at 1200 px width).
    pub fn font(&self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, size * self.s).into_font()).color(&BLACK)
    }
    pub fn bold(&self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, size * self.s, FontStyle::Bold).into_font()).color(&BLACK)
    }
    pub fn title_font(&self) -> TextStyle<'static> {
        self.bold(30.0)
    }
    pub fn subtitle_font(&self) -> TextStyle<'static> {
        self.font(21.0)
    }
    pub fn label_font(&self) -> TextStyle<'static> {
        self.font(23.0)
    }
    pub fn tick_font(&self) -> TextStyle<'static> {
        self.font(20.0)
    }
    pub fn legend_font(&self) -> TextStyle<'static> {
        self.font(20.0)
    }
}

pub(crate) fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// `c` blended with white: `amount` 0 keeps it, 1 gives white (luminance stays monotone).
pub(crate) fn lighten(c: [u8; 3], amount: f64) -> [u8; 3] {
    let m = |v: u8| (v as f64 + (255.0 - v as f64) * amount).round() as u8;
    [m(c[0]), m(c[1]), m(c[2])]
}

/// Writes `text` anchored at `(x, y)`.
pub(crate) fn text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle<'_>,
    (x, y): (i32, i32),
    h: HPos,
    v: VPos,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    area.draw_text(text, &style.pos(Pos::new(h, v)), (x, y))?;
    Ok(())
}

/// Width of `text` in `style`, px (from the registered font, no backend needed).
pub(crate) fn text_width(text: &str, style: &TextStyle<'_>) -> i32 {
    style
        .font
        .box_size(text)
        .map_or(text.chars().count() as i32 * (style.font.get_size() * 0.55) as i32, |(w, _)| w as i32)
}

/// Title and subtitle, left-aligned at the top.
pub(crate) fn title<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, ctx: &Ctx, title: &str, subtitle: &str) -> Drawn
where
    DB::ErrorType: 'static,
{
    let x = ctx.px(24.0);
    text(area, title, &ctx.title_font(), (x, ctx.px(14.0)), HPos::Left, VPos::Top)?;
    for (k, line) in subtitle.lines().enumerate() {
        let y = ctx.px(52.0 + 28.0 * k as f64);
        text(area, line, &ctx.subtitle_font().color(&RGBColor(60, 60, 60)), (x, y), HPos::Left, VPos::Top)?;
    }
    Ok(())
}

/// A polyline in pixels. The bitmap backend joins thick segments with
/// unlimited mitres, which spike at sharp reversals: in PNG each segment is
/// drawn on its own (no joins); SVG viewers limit mitres themselves.
pub(crate) fn polyline<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    pts: &[(i32, i32)],
    style: ShapeStyle,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    if ctx.format == ImageFormat::Png && style.stroke_width > 1 {
        for w in pts.windows(2).filter(|w| w[0] != w[1]) {
            area.draw(&PathElement::new(vec![w[0], w[1]], style))?;
        }
    } else {
        area.draw(&PathElement::new(pts.to_vec(), style))?;
    }
    Ok(())
}

/// A triangle of "radius" `r` px centred at `c`, pointing along `angle`
/// (radians counter-clockwise from east; screen y points down).
pub(crate) fn triangle(c: (i32, i32), r: f64, angle: f64, slim: bool) -> Vec<(i32, i32)> {
    let (tip, back) = if slim { (1.25 * r, 0.8 * r) } else { (r, r) };
    let spread: f64 = if slim { 2.45 } else { 2.0 * std::f64::consts::FRAC_PI_3 };
    let at = |a: f64, d: f64| (c.0 + (d * a.cos()).round() as i32, c.1 - (d * a.sin()).round() as i32);
    vec![at(angle, tip), at(angle + spread, back), at(angle - spread, back)]
}

/// A vehicle: a filled black triangle pointing along `heading`, with a white halo.
pub(crate) fn vehicle_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    c: (i32, i32),
    heading: f64,
    fill: RGBColor,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = 13.0 * ctx.s;
    area.draw(&Polygon::new(triangle(c, r + 3.0 * ctx.s, heading, true), WHITE.filled()))?;
    area.draw(&Polygon::new(triangle(c, r, heading, true), fill.filled()))?;
    Ok(())
}

/// A sensor: an open (white) triangle with a black border, pointing up.
pub(crate) fn sensor_marker<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, ctx: &Ctx, c: (i32, i32)) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = 10.0 * ctx.s;
    let pts = triangle(c, r, std::f64::consts::FRAC_PI_2, false);
    area.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
    let mut ring = pts;
    ring.push(ring[0]);
    area.draw(&PathElement::new(ring, BLACK.stroke_width(ctx.px(2.0).max(1) as u32)))?;
    Ok(())
}

/// An arrow from `a` to `b` with a head of `head` px, drawn over a white halo when `halo`.
pub(crate) fn arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    a: (i32, i32),
    b: (i32, i32),
    head: f64,
    width: u32,
    colour: RGBColor,
    halo: bool,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = head.min(0.6 * len);
    let base = (b.0 as f64 - ux * head, b.1 as f64 - uy * head);
    let half = 0.45 * head;
    let p = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    let head_pts = vec![
        p(b.0 as f64, b.1 as f64),
        p(base.0 - uy * half, base.1 + ux * half),
        p(base.0 + uy * half, base.1 - ux * half),
    ];
    let shaft_end = p(base.0 + ux * 0.3 * head, base.1 + uy * 0.3 * head);
    if halo {
        area.draw(&PathElement::new(vec![a, shaft_end], WHITE.stroke_width(width + 4)))?;
        let mut ring = head_pts.clone();
        ring.push(ring[0]);
        area.draw(&PathElement::new(ring, WHITE.stroke_width(4)))?;
    }
    area.draw(&PathElement::new(vec![a, shaft_end], colour.stroke_width(width)))?;
    area.draw(&Polygon::new(head_pts, colour.filled()))?;
    Ok(())
}

/// Dots every `spacing` px along a pixel polyline: black dots on white halos.
pub(crate) fn dotted_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    pts: &[(i32, i32)],
    colour: RGBColor,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let spacing = 9.0 * ctx.s;
    let mut dots = Vec::new();
    let mut carry = 0.0;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let len = (dx * dx + dy * dy).sqrt();
        let mut d = carry;
        while d <= len {
            let f = if len > 0.0 { d / len } else { 0.0 };
            dots.push(((a.0 as f64 + dx * f).round() as i32, (a.1 as f64 + dy * f).round() as i32));
            d += spacing;
        }
        carry = d - len;
    }
    let (outer, inner) = ((3.4 * ctx.s).round().max(2.0) as i32, (2.2 * ctx.s).round().max(1.0) as i32);
    for &p in &dots {
        area.draw(&Circle::new(p, outer, WHITE.filled()))?;
    }
    for &p in &dots {
        area.draw(&Circle::new(p, inner, colour.filled()))?;
    }
    Ok(())
}

/// A five-pointed star (goal marker) of outer radius `r` px.
pub(crate) fn star(c: (i32, i32), r: f64) -> Vec<(i32, i32)> {
    (0..10)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / 5.0;
            let d = if k % 2 == 0 { r } else { 0.45 * r };
            (c.0 + (d * a.cos()).round() as i32, c.1 - (d * a.sin()).round() as i32)
        })
        .collect()
}

/// A goal: a star, filled when reached, outlined otherwise.
pub(crate) fn goal_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    c: (i32, i32),
    colour: RGBColor,
    reached: bool,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = 14.0 * ctx.s;
    area.draw(&Polygon::new(star(c, r + 3.0 * ctx.s), WHITE.filled()))?;
    let pts = star(c, r);
    if reached {
        area.draw(&Polygon::new(pts.clone(), colour.filled()))?;
    } else {
        area.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
    }
    let mut ring = pts;
    ring.push(ring[0]);
    area.draw(&PathElement::new(ring, colour.stroke_width(ctx.px(2.5).max(1) as u32)))?;
    Ok(())
}

/// A cross (×) of half-size `r` px.
pub(crate) fn cross_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    c: (i32, i32),
    colour: RGBColor,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = (8.0 * ctx.s).round() as i32;
    for (w, col) in [(ctx.px(7.0) as u32, WHITE), (ctx.px(3.0) as u32, colour)] {
        area.draw(&PathElement::new(vec![(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)], col.stroke_width(w)))?;
        area.draw(&PathElement::new(vec![(c.0 - r, c.1 + r), (c.0 + r, c.1 - r)], col.stroke_width(w)))?;
    }
    Ok(())
}

/// A start: an open circle.
pub(crate) fn start_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    c: (i32, i32),
    colour: RGBColor,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = (8.0 * ctx.s).round() as i32;
    area.draw(&Circle::new(c, r + ctx.px(2.0), WHITE.filled()))?;
    area.draw(&Circle::new(c, r, colour.stroke_width(ctx.px(3.0).max(1) as u32)))?;
    Ok(())
}

/// What a legend entry shows.
#[derive(Debug, Clone)]
pub(crate) enum Glyph {
    /// A vehicle (filled triangle).
    Vehicle,
    /// A sensor (open triangle).
    Sensor,
    /// A filled obstacle.
    Obstacle,
    /// An obstacle not yet sensed (outline).
    ObstacleOutline,
    /// A dotted path.
    Dots,
    /// A heading arrow.
    Arrow,
    /// A line of the colour and width (dashed when the flag is set).
    Line(RGBColor, u32, bool),
    /// A goal star (filled when the flag is set).
    Goal(bool),
    /// A start circle.
    Start,
    /// A detection cross.
    Cross,
    /// A filled circle of the colour.
    Dot(RGBColor),
    /// A filled box of the colour.
    Box(RGBColor),
    /// A diamond (the paper's value).
    Diamond,
    /// A quiver arrow of the length in px.
    QuiverArrow(i32),
    /// A point's number, as written beside it on the plot.
    Tag(usize),
}

/// The height of a legend of `items` laid out in rows `width` px wide.
pub(crate) fn legend_height(ctx: &Ctx, items: &[(Glyph, String)], width: i32) -> i32 {
    if items.is_empty() {
        return 0;
    }
    legend_rows(ctx, items, width).len() as i32 * ctx.px(34.0) + ctx.px(8.0)
}

fn glyph_width(ctx: &Ctx, g: &Glyph) -> i32 {
    match g {
        Glyph::QuiverArrow(len) => *len + ctx.px(8.0),
        Glyph::Line(..) | Glyph::Dots | Glyph::Arrow => ctx.px(46.0),
        _ => ctx.px(28.0),
    }
}

fn legend_rows(ctx: &Ctx, items: &[(Glyph, String)], width: i32) -> Vec<Vec<usize>> {
    let font = ctx.legend_font();
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut x = 0;
    for (i, (g, label)) in items.iter().enumerate() {
        let w = glyph_width(ctx, g) + ctx.px(8.0) + text_width(label, &font) + ctx.px(30.0);
        if x + w > width && !rows.last().is_some_and(Vec::is_empty) {
            rows.push(Vec::new());
            x = 0;
        }
        rows.last_mut().expect("a row").push(i);
        x += w;
    }
    rows
}

/// Draws a legend with its top-left corner at `(x, y)`, rows `width` px wide.
pub(crate) fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ctx: &Ctx,
    items: &[(Glyph, String)],
    (x0, y0): (i32, i32),
    width: i32,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let font = ctx.legend_font();
    let row_h = ctx.px(34.0);
    for (r, row) in legend_rows(ctx, items, width).iter().enumerate() {
        let cy = y0 + r as i32 * row_h + row_h / 2;
        let mut x = x0;
        for &i in row {
            let (g, label) = &items[i];
            let gw = glyph_width(ctx, g);
            let c = (x + gw / 2, cy);
            draw_glyph(area, ctx, g, c, gw)?;
            x += gw + ctx.px(8.0);
            text(area, label, &font, (x, cy), HPos::Left, VPos::Center)?;
            x += text_width(label, &font) + ctx.px(30.0);
        }
    }
    Ok(())
}

fn draw_glyph<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, ctx: &Ctx, g: &Glyph, c: (i32, i32), gw: i32) -> Drawn
where
    DB::ErrorType: 'static,
{
    let half = gw / 2;
    match g {
        Glyph::Vehicle => vehicle_marker(area, ctx, c, 0.0, BLACK)?,
        Glyph::Sensor => sensor_marker(area, ctx, c)?,
        Glyph::Obstacle | Glyph::ObstacleOutline => {
            let r = ctx.px(9.0);
            let rect = [(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)];
            if matches!(g, Glyph::Obstacle) {
                area.draw(&Rectangle::new(rect, OBSTACLE.filled()))?;
            } else {
                area.draw(&Rectangle::new(rect, OBSTACLE.stroke_width(ctx.px(2.0) as u32)))?;
            }
        }
        Glyph::Dots => dotted_path(area, ctx, &[(c.0 - half, c.1), (c.0 + half, c.1)], BLACK)?,
        Glyph::Arrow => {
            arrow(area, (c.0 - half, c.1), (c.0 + half, c.1), 14.0 * ctx.s, ctx.px(3.0) as u32, BLACK, false)?
        }
        Glyph::Line(col, w, dashed) => {
            if *dashed {
                let dash = ctx.px(8.0);
                let mut x = c.0 - half;
                while x < c.0 + half {
                    let e = (x + dash).min(c.0 + half);
                    area.draw(&PathElement::new(vec![(x, c.1), (e, c.1)], col.stroke_width(*w)))?;
                    x += 2 * dash - dash / 3;
                }
            } else {
                area.draw(&PathElement::new(vec![(c.0 - half, c.1), (c.0 + half, c.1)], col.stroke_width(*w)))?;
            }
        }
        Glyph::Goal(filled) => goal_marker(area, ctx, c, BLACK, *filled)?,
        Glyph::Start => start_marker(area, ctx, c, BLACK)?,
        Glyph::Cross => cross_marker(area, ctx, c, BLACK)?,
        Glyph::Dot(col) => {
            area.draw(&Circle::new(c, ctx.px(7.0), BLACK.filled()))?;
            area.draw(&Circle::new(c, ctx.px(5.0), col.filled()))?;
        }
        Glyph::Box(col) => {
            let r = ctx.px(10.0);
            area.draw(&Rectangle::new([(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)], col.filled()))?;
            area.draw(&Rectangle::new([(c.0 - r, c.1 - r), (c.0 + r, c.1 + r)], BLACK.stroke_width(1)))?;
        }
        Glyph::Diamond => diamond(area, ctx, c)?,
        Glyph::QuiverArrow(len) => {
            arrow(area, (c.0 - len / 2, c.1), (c.0 + len / 2, c.1), 10.0 * ctx.s, ctx.px(2.0) as u32, BLACK, false)?
        }
        Glyph::Tag(n) => text(area, &n.to_string(), &ctx.legend_font(), c, HPos::Center, VPos::Center)?,
    }
    Ok(())
}

/// The paper's value: a white diamond with a black border.
pub(crate) fn diamond<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, ctx: &Ctx, c: (i32, i32)) -> Drawn
where
    DB::ErrorType: 'static,
{
    let r = ctx.px(10.0);
    let pts = vec![(c.0, c.1 - r), (c.0 + r, c.1), (c.0, c.1 + r), (c.0 - r, c.1)];
    area.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
    let mut ring = pts;
    ring.push(ring[0]);
    area.draw(&PathElement::new(ring, BLACK.stroke_width(ctx.px(2.5) as u32)))?;
    Ok(())
}

/// The colour of obstacles.
pub(crate) const OBSTACLE: RGBColor = RGBColor(40, 40, 40);

/// A vertical colour bar: `bounds` (n + 1 increasing values, in the bar's
/// coordinate: log10 of the value for log scales), `colours` (n), ticks at
/// bar coordinates with their labels, and the bar's label.
pub(crate) struct ColourBar {
    pub bounds: Vec<f64>,
    pub colours: Vec<[u8; 3]>,
    pub ticks: Vec<(f64, String)>,
    pub label: String,
    /// Values above the top bound share the top colour (a triangle marks it).
    pub extend_high: bool,
}

impl ColourBar {
    /// Draws the bar in the pixel box `x, y` (top) with size `w × h`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        ctx: &Ctx,
        (x, y): (i32, i32),
        w: i32,
        h: i32,
    ) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        let lo = self.bounds[0];
        let hi = *self.bounds.last().expect("bounds");
        let (top, h) = if self.extend_high { (y + w, h - w) } else { (y, h) };
        let to_y = |v: f64| top + h - ((v - lo) / (hi - lo) * h as f64).round() as i32;
        for (i, c) in self.colours.iter().enumerate() {
            let (y0, y1) = (to_y(self.bounds[i + 1]), to_y(self.bounds[i]));
            area.draw(&Rectangle::new([(x, y0), (x + w, y1)], rgb(*c).filled()))?;
        }
        if self.extend_high {
            let c = rgb(*self.colours.last().expect("colours"));
            let tri = vec![(x, top), (x + w, top), (x + w / 2, y)];
            area.draw(&Polygon::new(tri.clone(), c.filled()))?;
            let mut ring = tri;
            ring.push(ring[0]);
            area.draw(&PathElement::new(ring, BLACK.stroke_width(1)))?;
        }
        area.draw(&Rectangle::new([(x, top), (x + w, top + h)], BLACK.stroke_width(1)))?;
        let font = ctx.tick_font();
        let tick = ctx.px(8.0);
        let mut widest = 0;
        for (v, label) in &self.ticks {
            if *v < lo - 1e-9 || *v > hi + 1e-9 {
                continue;
            }
            let ty = to_y(*v);
            area.draw(&PathElement::new(vec![(x + w, ty), (x + w + tick, ty)], BLACK.stroke_width(1)))?;
            text(area, label, &font, (x + w + tick + ctx.px(4.0), ty), HPos::Left, VPos::Center)?;
            widest = widest.max(text_width(label, &font));
        }
        let lx = x + w + tick + ctx.px(14.0) + widest;
        let style = ctx.label_font().transform(FontTransform::Rotate270);
        text(area, &self.label, &style, (lx, top + h / 2), HPos::Center, VPos::Top)?;
        Ok(())
    }
}

/// "Nice" tick step for a range: 1, 2 or 5 × 10^k giving about `n` ticks.
pub(crate) fn nice_step(range: f64, n: usize) -> f64 {
    let raw = (range / n.max(1) as f64).abs().max(1e-300);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// A number for a tick label: no trailing zeros, thousands without exponent.
pub(crate) fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        return if (m.abs() - 1.0).abs() < 1e-9 {
            format!("{}10{}", if m < 0.0 { "−" } else { "" }, superscript(e))
        } else {
            format!("{}×10{}", trim(format!("{m:.2}")), superscript(e))
        };
    }
    let s = if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    };
    trim(s).replace('-', "−")
}

fn trim(s: String) -> String {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// An integer in Unicode superscript digits (10⁻³).
pub(crate) fn superscript(e: i32) -> String {
    const D: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(D[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// The pixel layout of a map of S at equal km scales on both axes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MapFrame {
    /// Left edge of the plot area, px.
    pub left: i32,
    /// Top edge of the plot area, px.
    pub top: i32,
    /// Plot area width, px.
    pub w: i32,
    /// Plot area height, px.
    pub h: i32,
    /// Width of the y tick label area, px.
    pub y_label: i32,
    /// Height of the x tick label area, px.
    pub x_label: i32,
    /// Image height without the legend, px.
    pub base_height: i32,
}

impl MapFrame {
    /// A map of a region `w_km × h_km`, with room for a colour bar when `colour_bar`.
    pub fn new(ctx: &Ctx, w_km: f64, h_km: f64, colour_bar: bool) -> Self {
        let left = ctx.px(112.0);
        let right = if colour_bar { ctx.px(205.0) } else { ctx.px(40.0) };
        let mut w = ctx.width as i32 - left - right;
        let mut h = (w as f64 * h_km / w_km).round() as i32;
        let max_h = (1.15 * ctx.width as f64) as i32;
        if h > max_h {
            h = max_h;
            w = (h as f64 * w_km / h_km).round() as i32;
        }
        let top = ctx.px(92.0);
        let x_label = ctx.px(78.0);
        Self { left, top, w, h, y_label: ctx.px(100.0), x_label, base_height: top + h + x_label + ctx.px(6.0) }
    }

    /// The pixel box of the colour bar to the right of the plot.
    pub fn colour_bar_box(&self, ctx: &Ctx) -> ((i32, i32), i32, i32) {
        ((self.left + self.w + ctx.px(30.0), self.top), ctx.px(28.0), self.h)
    }

    /// The chart over this frame's plot area (x, y in km).
    pub fn chart<'a, DB: DrawingBackend>(
        &self,
        root: &'a DrawingArea<DB, Shift>,
        ctx: &Ctx,
        w_km: f64,
        h_km: f64,
    ) -> Drawn<
        ChartContext<
            'a,
            DB,
            Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
        >,
    >
    where
        DB::ErrorType: 'static,
    {
        let area =
            root.clone().shrink((self.left - self.y_label, self.top), (self.y_label + self.w, self.h + self.x_label));
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(self.x_label)
            .y_label_area_size(self.y_label)
            .build_cartesian_2d(0.0..w_km, 0.0..h_km)?;
        let step_x = nice_step(w_km, 9);
        let step_y = nice_step(h_km, 8);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(((w_km / step_x).floor() as usize + 1).max(2))
            .y_labels(((h_km / step_y).floor() as usize + 1).max(2))
            .x_label_formatter(&|v| fmt_tick(*v))
            .y_label_formatter(&|v| fmt_tick(*v))
            .label_style(ctx.tick_font())
            .axis_desc_style(ctx.label_font())
            .x_desc("x (km, east)")
            .y_desc("y (km, north)")
            .set_all_tick_mark_size(ctx.px(8.0))
            .draw()?;
        Ok(chart)
    }

    /// The frame around the plot area.
    pub fn border<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn
    where
        DB::ErrorType: 'static,
    {
        root.draw(&Rectangle::new(
            [(self.left, self.top), (self.left + self.w, self.top + self.h)],
            BLACK.stroke_width(2),
        ))?;
        Ok(())
    }
}

/// Image heights are rounded up to an even number of pixels.
pub(crate) fn even(v: i32) -> u32 {
    (v.max(2) as u32).div_ceil(2) * 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_keep_equal_km_scales_on_both_axes() {
        for (w_km, h_km) in [(90.0, 82.51), (24.0, 20.0), (10.0, 40.0), (200.0, 20.0)] {
            for width in [800, 1200, 2400] {
                for bar in [true, false] {
                    let ctx = Ctx::new(width, ImageFormat::Png);
                    let f = MapFrame::new(&ctx, w_km, h_km, bar);
                    let (sx, sy) = (f.w as f64 / w_km, f.h as f64 / h_km);
                    // Equal up to the rounding of the shorter side to whole pixels.
                    let tolerance = 1.0 / f.w.min(f.h) as f64;
                    assert!((sx / sy - 1.0).abs() <= tolerance, "{w_km}×{h_km} at {width}: {sx} vs {sy} px/km");
                    assert!(f.left + f.w < width as i32, "the plot fits");
                }
            }
        }
    }

    #[test]
    fn ticks_read_well() {
        assert_eq!(fmt_tick(0.0), "0");
        assert_eq!(fmt_tick(0.1), "0.1");
        assert_eq!(fmt_tick(2.5), "2.5");
        assert_eq!(fmt_tick(1500.0), "1500");
        assert_eq!(fmt_tick(-12.0), "−12");
        assert_eq!(fmt_tick(1e-5), "10⁻⁵");
        assert_eq!(fmt_tick(2e7), "2×10⁷");
        assert_eq!(nice_step(90.0, 9), 10.0);
        assert_eq!(nice_step(0.16, 8), 0.02);
    }
}
