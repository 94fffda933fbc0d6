//! Publication figures of a run or a compare, drawn from their output
//! folders (see [`crate::output`]) as PNG and SVG, after the paper's
//! Figs. 1–4 and Table I:
//!
//! | kind | file | what |
//! |---|---|---|
//! | `currents` | `currents_t4.00h` | Fig. 1: the current field over S, arrows over the speed |
//! | `potential` | `potential_v0_t0.10h` | Fig. 2: U of one vehicle, every vehicle with its heading and dotted path, sensors, obstacles it knew |
//! | `energy` | `energy_t0.10h` | Fig. 3 a–c: E_tot over S (log scale) with the threshold contour and the paths so far |
//! | `paths` | `paths` | Fig. 3 d: every path at tf with starts, goals, arrivals and detections |
//! | `surface` | `surface_v0_t4.00h` | Fig. 4: U as a shaded 3-D surface (boundary repulsion omitted) |
//! | `timeseries` | `timeseries_energy`, `timeseries_actuators` | E_tot(t) per vehicle with θ and the detections; rpm and rudder of dynamic models |
//! | `compare` | `compare` | Table I: per-strategy mean ± std beside the paper's values and the optimal bound |
//!
//! Maps keep equal km scales on x and y. Fields use colour maps of
//! monotone luminance ([`colormap`]), so they read in greyscale. Text uses
//! the DejaVu Sans fonts shipped in `assets/fonts/` (registered from bytes:
//! no system fonts are needed). Every figure is a function of the output
//! files alone: drawing right after a run and drawing later from its
//! folder give the same bytes.

pub mod colormap;
mod compare;
mod draw;
mod field;
mod maps;
mod series;
mod surface;
mod sweep;

use crate::error::{Error, Result};
use crate::output::{CompareOutput, RunOutput};
use draw::{Ctx, Drawn};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The folder, inside an output folder, that figures are written to.
pub const FIGURES_DIR: &str = "figures";

/// The potential and energy figures' default times (the paper's Fig. 2 and 3), s.
pub const DEFAULT_TIMES_S: [f64; 3] = [0.1 * 3600.0, 2.5 * 3600.0, 4.0 * 3600.0];

/// The current field's and the surface's default time (the paper's Fig. 1 and 4), s.
pub const DEFAULT_SNAPSHOT_S: f64 = 4.0 * 3600.0;

/// The default image width, px (text sizes are set for it and scale with it).
pub const DEFAULT_WIDTH_PX: u32 = 1200;

/// A kind of figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FigureKind {
    /// The current field (Fig. 1).
    Currents,
    /// The potential U of one vehicle (Fig. 2).
    Potential,
    /// The received sensor energy (Fig. 3 a–c).
    Energy,
    /// All paths at tf (Fig. 3 d).
    Paths,
    /// U as a 3-D surface (Fig. 4).
    Surface,
    /// E_tot(t) per vehicle; actuators of dynamic models.
    Timeseries,
    /// The strategies compared (Table I), from a compare folder.
    Compare,
}

impl FigureKind {
    /// Every kind, in the order they are drawn.
    pub const ALL: [FigureKind; 7] = [
        FigureKind::Currents,
        FigureKind::Potential,
        FigureKind::Energy,
        FigureKind::Paths,
        FigureKind::Surface,
        FigureKind::Timeseries,
        FigureKind::Compare,
    ];

    /// The kinds drawn from a run folder.
    pub const RUN: [FigureKind; 6] = [
        FigureKind::Currents,
        FigureKind::Potential,
        FigureKind::Energy,
        FigureKind::Paths,
        FigureKind::Surface,
        FigureKind::Timeseries,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Currents => "currents",
            FigureKind::Potential => "potential",
            FigureKind::Energy => "energy",
            FigureKind::Paths => "paths",
            FigureKind::Surface => "surface",
            FigureKind::Timeseries => "timeseries",
            FigureKind::Compare => "compare",
        }
    }

    /// Parses a comma-separated list of kinds; `all` gives every kind.
    pub fn parse_list(s: &str) -> std::result::Result<Vec<FigureKind>, String> {
        let mut out = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            if part == "all" {
                out.extend(Self::ALL);
                continue;
            }
            out.push(part.parse()?);
        }
        if out.is_empty() {
            return Err("no figure kind given".into());
        }
        let mut unique: Vec<FigureKind> = Vec::new();
        for k in out {
            if !unique.contains(&k) {
                unique.push(k);
            }
        }
        Ok(unique)
    }
}

impl std::str::FromStr for FigureKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            format!(
                "unknown figure kind `{s}`; use currents, potential, energy, paths, surface, timeseries, compare or all"
            )
        })
    }
}

/// An image format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// 8-bit RGB PNG.
    Png,
    /// SVG with text as `<text>` elements.
    Svg,
}

impl ImageFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Svg => "svg",
        }
    }

    /// Parses a comma-separated list of formats.
    pub fn parse_list(s: &str) -> std::result::Result<Vec<ImageFormat>, String> {
        let mut out: Vec<ImageFormat> = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let f = match part {
                "png" => ImageFormat::Png,
                "svg" => ImageFormat::Svg,
                other => return Err(format!("unknown image format `{other}`; use png, svg or png,svg")),
            };
            if !out.contains(&f) {
                out.push(f);
            }
        }
        if out.is_empty() {
            return Err("no image format given".into());
        }
        Ok(out)
    }
}

/// Parses times: a comma-separated list of `2.5h`, `30min`, `900s` or plain seconds.
pub fn parse_times(s: &str) -> std::result::Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (num, factor) = if let Some(n) = part.strip_suffix("min") {
            (n, 60.0)
        } else if let Some(n) = part.strip_suffix('h') {
            (n, 3600.0)
        } else if let Some(n) = part.strip_suffix('s') {
            (n, 1.0)
        } else {
            (part, 1.0)
        };
        let v: f64 = num.trim().parse().map_err(|_| format!("time `{part}`: use e.g. 2.5h, 30min, 900s or 900"))?;
        if !v.is_finite() || v < 0.0 {
            return Err(format!("time `{part}` must be a finite time ≥ 0"));
        }
        out.push(v * factor);
    }
    if out.is_empty() {
        return Err("no time given".into());
    }
    Ok(out)
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureOptions {
    /// The kinds (those that do not apply to the folder are skipped).
    pub kinds: Vec<FigureKind>,
    /// Times of the time-dependent figures, s (None: [`DEFAULT_TIMES_S`] for
    /// potential and energy, [`DEFAULT_SNAPSHOT_S`] for currents and surface),
    /// snapped to the planner step and clipped to the run.
    pub times_s: Option<Vec<f64>>,
    /// The vehicle whose potential is drawn.
    pub vehicle: usize,
    /// The formats.
    pub formats: Vec<ImageFormat>,
    /// Image width, px.
    pub width_px: u32,
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            kinds: FigureKind::ALL.to_vec(),
            times_s: None,
            vehicle: 0,
            formats: vec![ImageFormat::Png, ImageFormat::Svg],
            width_px: DEFAULT_WIDTH_PX,
        }
    }
}

/// One rendered image.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name, e.g. `potential_v0_t2.50h.png`.
    pub file_name: String,
    /// The encoded image.
    pub bytes: Vec<u8>,
}

/// A figure that can be drawn on any plotters backend.
pub(crate) trait Plot {
    /// Image height for the context's width, px.
    fn height(&self, ctx: &Ctx) -> u32;
    /// Draws the figure on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, ctx: &Ctx) -> Drawn
    where
        DB::ErrorType: 'static;
}

static DEJAVU_SANS: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
static DEJAVU_SANS_BOLD: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans-Bold.ttf");

/// Registers the shipped DejaVu Sans fonts with plotters (once; every
/// rendering function calls it).
pub fn register_fonts() -> Result<()> {
    static DONE: std::sync::OnceLock<std::result::Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        for (style, bytes) in [(FontStyle::Normal, DEJAVU_SANS), (FontStyle::Bold, DEJAVU_SANS_BOLD)] {
            plotters::style::register_font(draw::FAMILY, style, bytes)
                .map_err(|_| format!("the shipped font for {} text is not a valid TrueType font", style.as_str()))?;
        }
        Ok(())
    })
    .clone()
    .map_err(|message| Error::Data { file: "assets/fonts".into(), message })
}

fn render_error(name: &str, e: Box<dyn std::error::Error>) -> Error {
    Error::Data { file: name.to_string(), message: format!("cannot draw the figure: {e}") }
}

/// Renders `plot` as `format` at `width` px.
fn encode<P: Plot>(plot: &P, name: &str, width: u32, format: ImageFormat) -> Result<Figure> {
    register_fonts()?;
    let ctx = Ctx::new(width, format);
    let height = plot.height(&ctx);
    let file_name = format!("{name}.{}", format.extension());
    let bytes = match format {
        ImageFormat::Png => {
            let mut buf = vec![255u8; width as usize * height as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
                let drawn: Drawn = (|| {
                    root.fill(&WHITE)?;
                    plot.draw(&root, &ctx)?;
                    root.present()?;
                    Ok(())
                })();
                drawn.map_err(|e| render_error(&file_name, e))?;
            }
            encode_png(&buf, width, height).map_err(|e| render_error(&file_name, e))?
        }
        ImageFormat::Svg => {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
                let drawn: Drawn = (|| {
                    root.fill(&WHITE)?;
                    plot.draw(&root, &ctx)?;
                    root.present()?;
                    Ok(())
                })();
                drawn.map_err(|e| render_error(&file_name, e))?;
            }
            s.into_bytes()
        }
    };
    Ok(Figure { file_name, bytes })
}

fn encode_png(rgb: &[u8], width: u32, height: u32) -> Drawn<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.add_text_chunk("Software".into(), format!("silentrun {}", env!("CARGO_PKG_VERSION")))?;
        let mut w = enc.write_header()?;
        w.write_image_data(rgb)?;
        w.finish()?;
    }
    Ok(out)
}

/// A time in file names: hours with two decimals when exact (0.10h), seconds otherwise (95s).
fn time_label(t: f64) -> String {
    let centi_hours = t / 36.0;
    if (centi_hours - centi_hours.round()).abs() < 1e-9 { format!("{:.2}h", t / 3600.0) } else { format!("{}s", t) }
}

/// `times` snapped to the planner steps of the run and clipped to [t0, end], without repeats.
pub fn snap_times(run: &RunOutput, times: &[f64]) -> Vec<f64> {
    let (t0, dt, end) = (run.world.t0, run.world.dt, run.t_end());
    let mut out: Vec<f64> = Vec::new();
    for &t in times {
        let k = ((t.clamp(t0, end) - t0) / dt).round();
        let snapped = (t0 + k * dt).min(end);
        if !out.iter().any(|o| (o - snapped).abs() < 1e-9) {
            out.push(snapped);
        }
    }
    out
}

/// Renders the figures of a run folder. Kinds that need a compare folder are
/// skipped; `timeseries` adds the actuator figure when the rows carry telemetry.
pub fn render_run(run: &RunOutput, opts: &FigureOptions) -> Result<Vec<Figure>> {
    let n = run.vehicles().len();
    if opts.vehicle >= n {
        return Err(Error::Data {
            file: run.dir.as_ref().map_or("run".into(), |d| d.display().to_string()),
            message: format!("no vehicle {}: the run has vehicles 0 to {}", opts.vehicle, n.saturating_sub(1)),
        });
    }
    let times = |default: &[f64]| snap_times(run, opts.times_s.as_deref().unwrap_or(default));
    let j = opts.vehicle;
    // What vehicle j's steering followed at every time a potential is drawn, from one re-run.
    let mut steered_at: Vec<f64> = Vec::new();
    if opts.kinds.contains(&FigureKind::Potential) {
        steered_at.extend(times(&DEFAULT_TIMES_S));
    }
    if opts.kinds.contains(&FigureKind::Surface) {
        steered_at.extend(times(&[DEFAULT_SNAPSHOT_S]));
    }
    let potentials = if steered_at.is_empty() { Vec::new() } else { run.steering_potentials(j, &steered_at)? };
    let potential_at = |t: f64| {
        let i = steered_at.iter().position(|s| *s == t).expect("every drawn time was probed");
        &potentials[i]
    };
    let mut out = Vec::new();
    for &kind in &opts.kinds {
        for &format in &opts.formats {
            let w = opts.width_px;
            match kind {
                FigureKind::Currents => {
                    for t in times(&[DEFAULT_SNAPSHOT_S]) {
                        let name = format!("currents_t{}", time_label(t));
                        out.push(encode(&maps::CurrentsMap { run, t }, &name, w, format)?);
                    }
                }
                FigureKind::Potential => {
                    for t in times(&DEFAULT_TIMES_S) {
                        let name = format!("potential_v{j}_t{}", time_label(t));
                        let plot = maps::PotentialMap { run, t, vehicle: j, potential: potential_at(t) };
                        out.push(encode(&plot, &name, w, format)?);
                    }
                }
                FigureKind::Energy => {
                    for t in times(&DEFAULT_TIMES_S) {
                        let name = format!("energy_t{}", time_label(t));
                        out.push(encode(&maps::EnergyMap { run, t }, &name, w, format)?);
                    }
                }
                FigureKind::Paths => out.push(encode(&maps::PathsMap { run }, "paths", w, format)?),
                FigureKind::Surface => {
                    for t in times(&[DEFAULT_SNAPSHOT_S]) {
                        let name = format!("surface_v{j}_t{}", time_label(t));
                        let plot = surface::SurfacePlot { run, t, vehicle: j, potential: potential_at(t) };
                        out.push(encode(&plot, &name, w, format)?);
                    }
                }
                FigureKind::Timeseries => {
                    out.push(encode(&series::EnergySeries { run }, "timeseries_energy", w, format)?);
                    if run.has_telemetry() {
                        out.push(encode(&series::ActuatorSeries { run }, "timeseries_actuators", w, format)?);
                    }
                }
                FigureKind::Compare => {}
            }
        }
    }
    Ok(out)
}

/// Renders the figures of a compare folder (the `compare` kind; others are skipped).
pub fn render_compare(compare: &CompareOutput, opts: &FigureOptions) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    if opts.kinds.contains(&FigureKind::Compare) {
        for &format in &opts.formats {
            out.push(encode(&compare::ComparePlot { compare }, "compare", opts.width_px, format)?);
        }
    }
    Ok(out)
}

/// Renders the figure of a weight sweep (`sweep.png`, `sweep.svg`).
pub fn render_sweep(report: &crate::experiment::SweepReport, opts: &FigureOptions) -> Result<Vec<Figure>> {
    opts.formats.iter().map(|&f| encode(&sweep::SweepPlot { report }, "sweep", opts.width_px, f)).collect()
}

/// Writes `figures` into `dir` (created if missing), each atomically;
/// returns the paths written.
pub fn write_figures(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the figures folder", e))?;
    figures
        .iter()
        .map(|f| {
            let p = dir.join(&f.file_name);
            crate::output::write_atomic(&p, &f.bytes).map(|()| p)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_kinds_formats_and_times() {
        assert_eq!(FigureKind::parse_list("all").unwrap(), FigureKind::ALL.to_vec());
        assert_eq!(
            FigureKind::parse_list("energy, paths,energy").unwrap(),
            vec![FigureKind::Energy, FigureKind::Paths]
        );
        assert!(FigureKind::parse_list("heat").unwrap_err().contains("unknown figure kind `heat`"));
        assert_eq!(ImageFormat::parse_list("svg,png").unwrap(), vec![ImageFormat::Svg, ImageFormat::Png]);
        assert!(ImageFormat::parse_list("jpg").is_err());
        assert_eq!(parse_times("0.1h,2.5h, 4h").unwrap(), vec![360.0, 9000.0, 14400.0]);
        assert_eq!(parse_times("30min,900s,5").unwrap(), vec![1800.0, 900.0, 5.0]);
        assert!(parse_times("soon").is_err());
        assert!(parse_times("-1h").is_err());
        assert_eq!(time_label(360.0), "0.10h");
        assert_eq!(time_label(14400.0), "4.00h");
        assert_eq!(time_label(95.0), "95s");
    }
}
