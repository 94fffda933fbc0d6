//! The library's figures (`silentrun::figures`, plotters: PNG and SVG) of a
//! run or a compare, drawn as `silentrun plot`, `run --plots` and
//! `compare --plots` draw them: the same functions, the same options, the
//! same bytes.

use crate::err;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use silentrun::figures::{FIGURES_DIR, Figure, FigureKind, FigureOptions, ImageFormat, parse_times, write_figures};
use std::path::Path;

/// The figure options of `silentrun plot`'s flags (`--kind`, `--times`, `--vehicle`,
/// `--format`, `--width`), checked as the command line checks them; None takes its default.
pub(crate) fn options(
    kinds: Option<&str>,
    times: Option<&str>,
    vehicle: usize,
    formats: Option<&str>,
    width_px: u32,
) -> PyResult<FigureOptions> {
    if !(400..=6000).contains(&width_px) {
        return Err(err(format!("width_px {width_px}: use 400 to 6000 px")));
    }
    let defaults = FigureOptions::default();
    Ok(FigureOptions {
        kinds: match kinds {
            Some(k) => FigureKind::parse_list(k).map_err(|e| err(format!("kinds: {e}")))?,
            None => defaults.kinds,
        },
        times_s: times.map(parse_times).transpose().map_err(|e| err(format!("times: {e}")))?,
        vehicle,
        formats: match formats {
            Some(f) => ImageFormat::parse_list(f).map_err(|e| err(format!("formats: {e}")))?,
            None => defaults.formats,
        },
        width_px,
    })
}

/// Writes `figures` into the folder `dir` (created if missing; each file atomically, as the
/// command line writes DIR/figures/). Unless `force`, refused before anything is written when a
/// file of the same name is there; other files in `dir` are left alone.
pub(crate) fn write_into(dir: &Path, figures: &[Figure], force: bool) -> silentrun::Result<()> {
    if !force {
        let there: Vec<&str> =
            figures.iter().filter(|f| dir.join(&f.file_name).exists()).map(|f| f.file_name.as_str()).collect();
        if !there.is_empty() {
            return Err(silentrun::Error::Data {
                file: dir.display().to_string(),
                message: format!(
                    "{} already there; give force=True to overwrite the figures (other files are left alone)",
                    there.join(", ")
                ),
            });
        }
    }
    write_figures(dir, figures).map(|_| ())
}

/// Writes `figures` into `folder`/figures/, as `run --plots` and `compare --plots` do.
pub(crate) fn write_plots(folder: &Path, figures: &[Figure]) -> silentrun::Result<()> {
    write_figures(&folder.join(FIGURES_DIR), figures).map(|_| ())
}

/// The figures as (file name, bytes), in the order the library draws them.
pub(crate) fn to_python<'py>(py: Python<'py>, figures: Vec<Figure>) -> Vec<(String, Bound<'py, PyBytes>)> {
    figures.into_iter().map(|f| (f.file_name, PyBytes::new(py, &f.bytes))).collect()
}
