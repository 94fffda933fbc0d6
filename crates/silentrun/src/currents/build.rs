//! From a scenario's `[currents]` to a current field: reads the data files,
//! fits the network when asked, and reports what it found.
//!
//! # A series of files is one space–time field
//!
//! The files of `paths` (a built-in series stands for its files) are one time
//! series: grids are joined, sorted by time, a repeated time keeping its
//! first file's slice. Simulation time t is data time `start_time` + (t − t0)
//! (`start_time` defaults to the first time in the data).
//! - **Time span**: a run whose [t0, tf] is not inside the data's first and
//!   last times is refused ([`Error::Invalid`] naming `currents.start_time`
//!   or `time.end_s`): currents are never extrapolated in time. Data of one
//!   time stamp are a steady field and cover every time. A `network_file`
//!   is checked against the times it was fitted to.
//! - **The hours used**: the slices inside [t0, tf] and the nearest one
//!   before and after ([`GriddedCurrents::time_window`]; for scattered
//!   samples, their own times that cover it). The grid model is built from
//!   them; the network is fitted to their samples with t as an input.
//! - **Gaps** (grid model): a cell missing at one slice takes the linear
//!   interpolation in time between the nearest earlier and later slices where
//!   it holds data, when both exist and are at most
//!   [`MAX_TIME_FILL_SPAN_S`] apart ([`GriddedCurrents::fill_time_gaps`]);
//!   what is still missing is left to [`GridField`]'s spatial mask rule. The
//!   network is fitted to the cells that hold data; nothing is filled.
//! - **Missing times** in a file (fill values, as in the aggregated file of
//!   2019-01-01): those slices are dropped by the reader and reported.

use super::cache::{CurrentCache, Prepared};
use super::codar::{CtfFile, DEFAULT_REJECT_FLAGS};
use super::csv_samples::{SamplePosition, SampleTime, parse_csv_samples};
use super::mlp::Mlp;
use super::netcdf::{DataError, format_utc, join_time_series, parse_utc, read_netcdf, read_netcdf_bytes};
use super::network_field::{NETWORK_FORMAT, NetworkField, NetworkModel, network_inputs};
use super::skill::{Cell, LocatedSample};
use super::trainbr::{EpochRecord, TrainbrOptions, train};
use super::{
    BUILTIN_PREFIX, CurrentField, CurrentModelKind, CurrentsSpec, Domain, DoubleGyre, GridField, GriddedCurrents,
    LonLatBox, NoCurrent, UniformCurrent,
};
use crate::error::{Error, Result};
use crate::frames::{LatLon, LocalFrame};
use crate::geometry::{Region, Vec2};
use rand::SeedableRng;
use std::path::Path;
use std::sync::Arc;

/// A built current field and what building it found.
#[derive(Debug, Clone)]
pub struct BuiltCurrent {
    /// The field.
    pub field: Arc<dyn CurrentField>,
    /// Coverage, warnings and fit summaries, for the user.
    pub notes: Vec<String>,
    /// The fitted or loaded network, when the model is a network.
    pub network: Option<NetworkModel>,
}

/// The geographic frame of S (azimuthal equidistant about its centre) and S's lon/lat box.
pub fn region_frame(domain: &Domain) -> Option<(LocalFrame, Region, LonLatBox)> {
    let frame = LocalFrame::new(domain.centre?);
    let region = domain.region;
    let c = region.centre();
    let mut b = LonLatBox { lon_min: f64::MAX, lon_max: f64::MIN, lat_min: f64::MAX, lat_max: f64::MIN };
    for i in 0..=8 {
        for j in 0..=8 {
            if i % 8 != 0 && j % 8 != 0 {
                continue; // the boundary of S is enough
            }
            let q = Vec2::new(region.width * i as f64 / 8.0, region.height * j as f64 / 8.0) - c;
            let p = frame.to_geographic(q);
            b.lon_min = b.lon_min.min(p.lon_deg);
            b.lon_max = b.lon_max.max(p.lon_deg);
            b.lat_min = b.lat_min.min(p.lat_deg);
            b.lat_max = b.lat_max.max(p.lat_deg);
        }
    }
    Some((frame, region, b))
}

fn data_error(e: DataError) -> Error {
    Error::Data { file: e.file, message: e.message }
}

/// Reads a NetCDF path (or a built-in file, see [`super::builtin`]).
pub fn read_grid_path(path: &str, qc: super::netcdf::QcRule) -> Result<GriddedCurrents> {
    let read = if let Some(name) = path.strip_prefix(BUILTIN_PREFIX) {
        let Some(bytes) = super::builtin::file(name) else {
            let what = if super::builtin::series(name).is_some() {
                "a series of several files, not one file"
            } else {
                "no built-in data of that name"
            };
            return Err(Error::Data {
                file: path.to_string(),
                message: format!("{what}; silentrun ships {}", super::builtin::known()),
            });
        };
        read_netcdf_bytes(bytes, path, qc)
    } else {
        read_netcdf(Path::new(path), qc)
    };
    read.map(|(g, _)| g).map_err(data_error)
}

/// Samples of F in the network's input frame: ([x_east_m, y_north_m, t_s], [u, v]).
pub type TrainingSet = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Everything the data files hold, in geographic form.
struct Loaded {
    grids: Vec<GriddedCurrents>,
    points: Vec<(Pos, Time, f64, f64)>,
}

#[derive(Clone, Copy)]
enum Pos {
    Geo(LatLon),
    Metres(Vec2),
}

#[derive(Clone, Copy)]
enum Time {
    Unix(f64),
    Relative(f64),
}

fn load(paths: &[String], qc: super::netcdf::QcRule) -> Result<Loaded> {
    let mut out = Loaded { grids: Vec::new(), points: Vec::new() };
    for p in &super::builtin::expand(paths) {
        let ext = Path::new(p).extension().and_then(|e| e.to_str()).unwrap_or("").to_lowercase();
        match ext.as_str() {
            "nc" | "nc4" => out.grids.push(read_grid_path(p, qc)?),
            "ruv" | "tuv" => {
                let f =
                    CtfFile::read(Path::new(p)).map_err(|e| Error::Data { file: p.clone(), message: e.to_string() })?;
                let samples = f
                    .samples(DEFAULT_REJECT_FLAGS)
                    .map_err(|e| Error::Data { file: p.clone(), message: e.to_string() })?;
                out.points.extend(samples.iter().map(|s| {
                    (
                        Pos::Geo(LatLon { lat_deg: s.lat_deg, lon_deg: s.lon_deg }),
                        Time::Unix(s.t_unix_s),
                        s.u_mps,
                        s.v_mps,
                    )
                }));
            }
            "csv" => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, "read the samples file", e))?;
                for s in parse_csv_samples(&text, p).map_err(data_error)? {
                    let pos = match s.position {
                        SamplePosition::LonLat(lon, lat) => Pos::Geo(LatLon { lat_deg: lat, lon_deg: lon }),
                        SamplePosition::Metres(x, y) => Pos::Metres(Vec2::new(x, y)),
                    };
                    let t = match s.time {
                        SampleTime::Unix(t) => Time::Unix(t),
                        SampleTime::Relative(t) => Time::Relative(t),
                    };
                    out.points.push((pos, t, s.u_mps, s.v_mps));
                }
            }
            _ => {
                return Err(Error::Data {
                    file: p.clone(),
                    message: "unknown file type; give .nc, .ruv, .tuv or .csv".into(),
                });
            }
        }
    }
    Ok(out)
}

/// Every sample of the files in geographic form, for fitting without a
/// scenario; grids are cut to `bbox` when given (with one cell of margin,
/// [`GriddedCurrents::subset`]), scattered samples kept inside it. CSV rows in
/// scenario metres or relative time need a scenario and are refused.
pub fn geographic_samples(
    paths: &[String],
    qc: super::netcdf::QcRule,
    bbox: Option<&LonLatBox>,
) -> Result<Vec<super::CurrentSample>> {
    Ok(located_samples(paths, qc, bbox)?.into_iter().map(|s| s.sample).collect())
}

/// [`geographic_samples`] with each sample's cell (for holding cells out,
/// [`super::skill`]): a grid sample's column and row in its file's grid
/// (files of the same axes share a grid id), a scattered sample's position.
pub fn located_samples(
    paths: &[String],
    qc: super::netcdf::QcRule,
    bbox: Option<&LonLatBox>,
) -> Result<Vec<LocatedSample>> {
    let l = load(paths, qc)?;
    let mut out = Vec::new();
    let mut axes: Vec<(&[f64], &[f64])> = Vec::new();
    for g in &l.grids {
        let key = (&g.lon_deg[..], &g.lat_deg[..]);
        let grid = axes.iter().position(|a| *a == key).unwrap_or_else(|| {
            axes.push(key);
            axes.len() - 1
        });
        let ((i0, i1), (j0, j1)) = match bbox {
            Some(b) => match g.subset_ranges(b) {
                Some(r) => r,
                None => continue,
            },
            None if g.lon_deg.is_empty() || g.lat_deg.is_empty() => continue,
            None => ((0, g.lon_deg.len() - 1), (0, g.lat_deg.len() - 1)),
        };
        for (k, &t) in g.times_unix_s.iter().enumerate() {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if g.is_valid(k, j, i) {
                        let n = g.index(k, j, i);
                        out.push(LocatedSample {
                            sample: super::CurrentSample {
                                lon_deg: g.lon_deg[i],
                                lat_deg: g.lat_deg[j],
                                t_unix_s: t,
                                u_mps: g.u_mps[n],
                                v_mps: g.v_mps[n],
                            },
                            cell: Cell::Grid { grid, i, j },
                        });
                    }
                }
            }
        }
    }
    for (pos, t, u, v) in &l.points {
        let (Pos::Geo(p), Time::Unix(t)) = (pos, t) else {
            return Err(Error::Data {
                file: paths.join(", "),
                message: "samples given in x_m/y_m or t_s need a scenario's frame; give lon_deg, lat_deg and time"
                    .into(),
            });
        };
        if bbox.is_none_or(|b| b.contains(*p)) {
            out.push(LocatedSample::scattered(super::CurrentSample {
                lon_deg: p.lon_deg,
                lat_deg: p.lat_deg,
                t_unix_s: *t,
                u_mps: *u,
                v_mps: *v,
            }));
        }
    }
    Ok(out)
}

/// The earliest time in the data (Unix s), if any sample carries an absolute time.
fn earliest(l: &Loaded) -> Option<f64> {
    let g = l.grids.iter().flat_map(|g| g.times_unix_s.iter().copied());
    let p = l.points.iter().filter_map(|(_, t, _, _)| if let Time::Unix(t) = t { Some(*t) } else { None });
    g.chain(p).reduce(f64::min)
}

/// The first and last time of the data (Unix s); relative times count from `epoch`.
fn data_span(l: &Loaded, epoch: f64) -> Option<(f64, f64)> {
    let g = l.grids.iter().flat_map(|g| g.times_unix_s.iter().copied());
    let p = l.points.iter().map(|(_, t, _, _)| unix(*t, epoch));
    g.chain(p).fold(None, |acc, t| Some(acc.map_or((t, t), |(a, b): (f64, f64)| (a.min(t), b.max(t)))))
}

fn unix(t: Time, epoch: f64) -> f64 {
    match t {
        Time::Unix(t) => t,
        Time::Relative(t) => epoch + t,
    }
}

/// Builds the training set of the network over S from the loaded data: the
/// times that cover `window` (Unix s: those inside it and the nearest before
/// and after, per data set), network time t counted from `epoch`. Samples
/// outside S's lon/lat box (grids: one cell of margin) are left out.
#[allow(clippy::too_many_arguments)]
fn training_set(
    l: &Loaded,
    frame: &LocalFrame,
    region: Region,
    bbox: &LonLatBox,
    epoch: f64,
    window: (f64, f64),
    periods: &[f64],
) -> TrainingSet {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    let c = region.centre();
    for g in &l.grids {
        for s in g.time_window(window.0, window.1).subset(bbox).samples() {
            let q = frame.to_local(LatLon { lat_deg: s.lat_deg, lon_deg: s.lon_deg });
            x.push(network_inputs(q.x, q.y, s.t_unix_s - epoch, periods));
            y.push(vec![s.u_mps, s.v_mps]);
        }
    }
    // The scattered samples' own times that cover the window.
    let times: Vec<f64> = l.points.iter().map(|p| unix(p.1, epoch)).collect();
    let below = times.iter().copied().filter(|&t| t <= window.0).reduce(f64::max);
    let above = times.iter().copied().filter(|&t| t >= window.1).reduce(f64::min);
    let (lo, hi) = (below.unwrap_or(f64::NEG_INFINITY), above.unwrap_or(f64::INFINITY));
    for ((pos, _, u, v), t) in l.points.iter().zip(times) {
        if !(lo..=hi).contains(&t) {
            continue;
        }
        let q = match pos {
            Pos::Geo(p) if bbox.contains(*p) => frame.to_local(*p),
            Pos::Geo(_) => continue,
            Pos::Metres(m) => m - c,
        };
        x.push(network_inputs(q.x, q.y, t - epoch, periods));
        y.push(vec![*u, *v]);
    }
    (x, y)
}

/// Builds the current field of `settings` over `domain`, through the
/// process's cache ([`CurrentCache::process`]: none unless a front end set
/// one). `file` names the scenario in messages; `progress` sees every
/// training epoch when a network is fitted.
pub fn build_current(
    settings: &CurrentsSpec,
    domain: &Domain,
    file: &str,
    progress: &mut dyn FnMut(&EpochRecord),
) -> Result<BuiltCurrent> {
    build_current_in(settings, domain, file, progress, &CurrentCache::process())
}

/// [`build_current`] through `cache`: a stored preparation of the same
/// data, settings, domain and version is read back instead of preparing
/// again (the same field, bit for bit); a fresh preparation is stored.
pub fn build_current_in(
    settings: &CurrentsSpec,
    domain: &Domain,
    file: &str,
    progress: &mut dyn FnMut(&EpochRecord),
    cache: &CurrentCache,
) -> Result<BuiltCurrent> {
    let key = cache.dir().and_then(|_| CurrentCache::key(settings, domain));
    if let Some(built) = key.as_ref().and_then(|k| cache.load(k, domain)) {
        return Ok(built);
    }
    let (built, prepared) = prepare(settings, domain, file, progress)?;
    if let (Some(key), Some(prepared)) = (key, prepared) {
        cache.store(&key, &built, prepared);
    }
    Ok(built)
}

/// Prepares the field afresh, and what of it a cache can keep (for data files).
fn prepare(
    settings: &CurrentsSpec,
    domain: &Domain,
    file: &str,
    progress: &mut dyn FnMut(&EpochRecord),
) -> Result<(BuiltCurrent, Option<Prepared>)> {
    let region = domain.region;
    let simple = |f: Arc<dyn CurrentField>| Ok((BuiltCurrent { field: f, notes: Vec::new(), network: None }, None));
    let CurrentsSpec::File {
        paths,
        model,
        qc,
        start_time,
        grid_spacing_m,
        hidden,
        fit_seed,
        error_space,
        tidal_inputs,
        network_file,
    } = settings
    else {
        return match settings {
            CurrentsSpec::None => simple(Arc::new(NoCurrent)),
            CurrentsSpec::Uniform { velocity_mps } => {
                simple(Arc::new(UniformCurrent(Vec2::new(velocity_mps[0], velocity_mps[1]))))
            }
            CurrentsSpec::DoubleGyre { peak_speed_mps, epsilon, period_s } => {
                simple(Arc::new(DoubleGyre::new(region, *peak_speed_mps, *epsilon, *period_s)))
            }
            CurrentsSpec::File { .. } => unreachable!(),
        };
    };
    let Some((frame, region, bbox)) = region_frame(domain) else {
        return Err(Error::Invalid { file: file.to_string(), error: super::settings::needs_placement() });
    };
    let t_start = domain.start_s;
    let sim = (domain.start_s, domain.end_s);
    let start = start_time.as_deref().and_then(parse_utc);
    let start_given = start.is_some();

    if let Some(nf) = network_file {
        let m = NetworkModel::load(Path::new(nf)).map_err(data_error)?;
        let t0 = start.unwrap_or(m.epoch_unix_s) - t_start;
        let s = &m.network.input_scaling;
        if let (Some(&lo), Some(&hi)) = (s.min.get(2), s.max.get(2)) {
            let span = (m.epoch_unix_s + lo, m.epoch_unix_s + hi);
            check_time_window(span, (t0 + sim.0, t0 + sim.1), start_given, &format!("the network {nf}"), file)?;
        }
        let notes = vec![format!(
            "currents: network {nf} ({} hidden units, fitted to {} samples)",
            m.network.n_hidden, m.samples
        )];
        let field = NetworkField::new(m.clone(), &frame, region, t0);
        return Ok((BuiltCurrent { field: Arc::new(field), notes, network: Some(m) }, None));
    }

    let mut loaded = load(paths, *qc)?;
    if loaded.grids.len() > 1 {
        // Several grid files are one time series: sorted, duplicate times dropped.
        let (joined, _) = join_time_series(std::mem::take(&mut loaded.grids)).map_err(data_error)?;
        loaded.grids = vec![joined];
    }
    let first = earliest(&loaded);
    // Simulation time t corresponds to data time t0_unix + t.
    let t0_unix = start.or(first).unwrap_or(0.0) - t_start;
    let epoch = t0_unix + t_start;
    // The data times the run needs, Unix s; refused unless the data cover them (or hold one time).
    let window = (t0_unix + sim.0, t0_unix + sim.1);
    let span = data_span(&loaded, epoch);
    if let Some(span) = span {
        check_time_window(span, window, start_given, &paths.join(", "), file)?;
    }
    let one_time = span.is_some_and(|(a, b)| a == b);
    let mut notes = Vec::new();
    if let (Some((a, b)), false) = (span, one_time) {
        notes.push(format!(
            "currents: the data cover {} to {}; the run uses {} to {}",
            format_utc(a),
            format_utc(b),
            format_utc(window.0),
            format_utc(window.1)
        ));
    }
    match model {
        CurrentModelKind::Grid => {
            let grid = loaded.grids.pop().ok_or_else(|| Error::Data {
                file: paths.join(", "),
                message: "model = \"grid\" needs NetCDF grid files".into(),
            })?;
            let all_slices = grid.times_unix_s.len();
            // Gaps in time are filled from neighbours up to MAX_TIME_FILL_SPAN_S away, inside or outside the window.
            let near = grid.subset(&bbox).time_window(window.0 - MAX_TIME_FILL_SPAN_S, window.1 + MAX_TIME_FILL_SPAN_S);
            let before = near.time_window(window.0, window.1);
            let grid = near.fill_time_gaps(MAX_TIME_FILL_SPAN_S).0.time_window(window.0, window.1);
            let filled = grid.valid_cells() - before.valid_cells();
            let (field, report) =
                GridField::new(&grid, &frame, region, *grid_spacing_m, t0_unix, sim).map_err(data_error)?;
            notes.insert(
                0,
                format!(
                    "currents: grid from {}: {} of {} time slices, resampled at {} m: {:.1} % of S covered",
                    grid.source,
                    report.slices,
                    all_slices,
                    grid_spacing_m,
                    100.0 * report.coverage
                ),
            );
            if filled > 0 {
                notes.push(format!(
                    "currents: {filled} cell-slices without data filled by linear interpolation in time (neighbours at most {:.0} h apart)",
                    MAX_TIME_FILL_SPAN_S / 3600.0
                ));
            }
            notes.extend(report.warnings);
            let (lattice, times, _, _) = field.parts();
            let prepared = Prepared::Grid {
                origin_m: [lattice.origin().x, lattice.origin().y],
                spacing_m: [lattice.dx(), lattice.dy()],
                nodes: [lattice.nx(), lattice.ny()],
                times_s: times.to_vec(),
            };
            Ok((BuiltCurrent { field: Arc::new(field), notes, network: None }, Some(prepared)))
        }
        CurrentModelKind::Network => {
            let sources: Vec<String> = paths.clone();
            let periods = super::fit::tidal_periods(*tidal_inputs);
            let (x, y) = training_set(&loaded, &frame, region, &bbox, epoch, window, &periods);
            if x.is_empty() {
                return Err(Error::Data {
                    file: paths.join(", "),
                    message: format!(
                        "no samples inside S (lon {:.3}..{:.3}, lat {:.3}..{:.3}); check region.centre_lat_deg / centre_lon_deg",
                        bbox.lon_min, bbox.lon_max, bbox.lat_min, bbox.lat_max
                    ),
                });
            }
            check_fit_size(x.len(), *hidden, &paths.join(", "))?;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(*fit_seed);
            let options = TrainbrOptions { error_space: *error_space, ..TrainbrOptions::default() };
            let (net, report) = train(&x, &y, *hidden, &options, &mut rng, progress).map_err(|e| Error::Data {
                file: paths.join(", "),
                message: format!("fitting the current network: {e}"),
            })?;
            let m = NetworkModel {
                format: NETWORK_FORMAT.to_string(),
                origin: frame.origin(),
                epoch_unix_s: epoch,
                sources,
                samples: x.len(),
                network: net,
                training: report,
                holdout: None,
                tidal_periods_s: periods,
                hidden_candidates: Vec::new(),
            };
            let mut times: Vec<f64> = x.iter().map(|s| s[2]).collect();
            times.sort_by(f64::total_cmp);
            times.dedup();
            notes.insert(
                0,
                format!(
                    "currents: network with {} hidden units{} fitted by trainbr to {} samples at {} times: γ = {:.1} of {} weights, RMSE u {:.4} m/s, v {:.4} m/s ({} after {} epochs)",
                    hidden,
                    if *tidal_inputs { " and tidal inputs (M2, K1)" } else { "" },
                    m.samples,
                    times.len(),
                    m.training.gamma,
                    m.training.n_weights,
                    m.training.rmse_train[0],
                    m.training.rmse_train[1],
                    m.training.stop,
                    m.training.epochs
                ),
            );
            if times.len() == 1 {
                notes.push(format!(
                    "currents: the data hold one time ({}); the fitted field is the same at every time",
                    format_utc(epoch + times[0])
                ));
            }
            let field = NetworkField::new(m.clone(), &frame, region, t0_unix);
            let prepared = Prepared::Network { model: Box::new(m.clone()), t0_unix_s: t0_unix };
            Ok((BuiltCurrent { field: Arc::new(field), notes, network: Some(m) }, Some(prepared)))
        }
    }
}

/// How far apart (s) the two slices around a gap in time may be for the gap
/// to be filled by linear interpolation between them (hourly data: gaps of
/// up to two missing hours). A quarter of the semidiurnal tide's 12.42 h:
/// over longer gaps a straight line between the ends misses the tide.
pub const MAX_TIME_FILL_SPAN_S: f64 = 3.0 * 3600.0;

/// Refuses a run whose data times `window` (Unix s) are not inside the data's
/// time span `span`, naming the field to change; data of one time (a steady
/// field) cover every time. `data` names the data, `file` the scenario.
fn check_time_window(span: (f64, f64), window: (f64, f64), start_given: bool, data: &str, file: &str) -> Result<()> {
    const SLACK_S: f64 = 1e-3;
    let ((a, b), (lo, hi)) = (span, window);
    if a == b || (lo >= a - SLACK_S && hi <= b + SLACK_S) {
        return Ok(());
    }
    let hours = |s: f64| format!("{:.2} h", s / 3600.0);
    let field =
        if start_given && (lo < a - SLACK_S || hi - lo <= b - a) { "currents.start_time" } else { "time.end_s" };
    let fix = if hi - lo > b - a + SLACK_S {
        format!("the data cover {}: shorten [t0, tf] to at most that", hours(b - a))
    } else {
        format!(
            "give currents.start_time from {} to {} (for the run's {}), or shorten [t0, tf]",
            format_utc(a),
            format_utc(b - (hi - lo)),
            hours(hi - lo)
        )
    };
    Err(Error::Invalid {
        file: file.to_string(),
        error: crate::error::FieldError::new(
            field,
            format!(
                "the run needs currents from {} to {} (currents.start_time, then [t0, tf]) but {data} cover {} to {}; currents are not extrapolated in time",
                format_utc(lo),
                format_utc(hi),
                format_utc(a),
                format_utc(b)
            ),
            fix,
        ),
    })
}

/// A network of `hidden` units fitted to `set` (for `silentrun currents
/// fit`); `file` names the data in messages.
pub fn fit_network(
    set: &TrainingSet,
    hidden: usize,
    seed: u64,
    options: &TrainbrOptions,
    file: &str,
    progress: &mut dyn FnMut(&EpochRecord),
) -> Result<(Mlp, super::trainbr::TrainingReport)> {
    check_fit_size(set.0.len(), hidden, file)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    train(&set.0, &set.1, hidden, options, &mut rng, progress)
        .map_err(|e| Error::Data { file: file.to_string(), message: format!("fitting the current network: {e}") })
}

/// Weights and biases of the current network (3 inputs, 2 outputs) with
/// `hidden` units: N = 3s + s + 2s + 2.
pub fn current_network_weights(hidden: usize) -> usize {
    hidden.saturating_mul(6).saturating_add(2)
}

/// Fewest samples a current network with `hidden` units is fitted to: at
/// least [`MIN_FIT_SAMPLES`], and no fewer error terms (2 per sample) than
/// weights N, so that the data, not the prior alone, decide the weights.
pub fn min_fit_samples(hidden: usize) -> usize {
    MIN_FIT_SAMPLES.max(current_network_weights(hidden).div_ceil(2))
}

/// The absolute minimum of samples for a fit (see [`min_fit_samples`]).
pub const MIN_FIT_SAMPLES: usize = 10;

/// Refuses a fit of `hidden` units to `samples` samples that is too small
/// to mean anything or too large for memory, before anything is allocated.
pub fn check_fit_size(samples: usize, hidden: usize, file: &str) -> Result<()> {
    let data = |message: String| Error::Data { file: file.to_string(), message };
    if hidden == 0 || hidden > super::trainbr::MAX_HIDDEN {
        let n = current_network_weights(hidden);
        let bytes = super::trainbr::memory_estimate(samples, 3, hidden, 2);
        return Err(data(format!(
            "{hidden} hidden units: the valid range is 1 to {} (this one has {n} weights and would need about {} of memory; the limit is {}); give fewer hidden units",
            super::trainbr::MAX_HIDDEN,
            super::trainbr::format_bytes(bytes),
            super::trainbr::format_bytes(super::trainbr::MEMORY_LIMIT_BYTES)
        )));
    }
    let need = min_fit_samples(hidden);
    if samples < need {
        return Err(data(format!(
            "{samples} training samples for a network of {hidden} hidden units ({} weights): a fit needs at least {need} (at least {MIN_FIT_SAMPLES}, and 2 error terms per sample no fewer than the weights); give more data or fewer hidden units",
            current_network_weights(hidden)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::LatLon;
    use crate::scenario::ScenarioSpec;

    fn build(spec: &ScenarioSpec, file: &str) -> Result<BuiltCurrent> {
        build_current(&spec.currents, &spec.current_domain(), file, &mut |_| {})
    }

    /// RMSE (m/s, over u and v) of `field` against the cells of `grid` inside S, slice k
    /// compared at simulation time `time(k)`; and the cells compared.
    fn rmse_over_s(
        built: &BuiltCurrent,
        spec: &ScenarioSpec,
        grid: &GriddedCurrents,
        time: impl Fn(usize) -> f64,
    ) -> (f64, usize) {
        let (frame, region, _) = region_frame(&spec.current_domain()).unwrap();
        let c = region.centre();
        let (mut se, mut n) = (0.0, 0);
        for s in grid.samples() {
            let k = grid.times_unix_s.iter().position(|t| *t == s.t_unix_s).unwrap();
            let q = frame.to_local(LatLon { lat_deg: s.lat_deg, lon_deg: s.lon_deg }) + c;
            if !(0.0..=region.width).contains(&q.x) || !(0.0..=region.height).contains(&q.y) {
                continue;
            }
            let v = built.field.velocity(q, time(k));
            se += (v.x - s.u_mps).powi(2) + (v.y - s.v_mps).powi(2);
            n += 1;
        }
        ((se / (2 * n) as f64).sqrt(), n)
    }

    /// The default scenario with the paper's network as its current model
    /// (the default itself uses the grid model, of better held-out skill).
    fn with_network(mut spec: ScenarioSpec) -> ScenarioSpec {
        if let CurrentsSpec::File { model, .. } = &mut spec.currents {
            *model = CurrentModelKind::Network;
        }
        spec
    }

    /// The built-in default with `model = "network"`: the network is fitted across the seven hours that cover the run
    /// (06:00–12:00 UTC of 2019-01-01, t an input) and reproduces them.
    #[test]
    fn default_network_fits_the_hours_of_the_run() {
        let spec = with_network(ScenarioSpec::paper_default());
        let built = build(&spec, "default").unwrap();
        let m = built.network.as_ref().unwrap();
        assert_eq!(m.network.n_hidden, 10);
        let (_, _, bbox) = region_frame(&spec.current_domain()).unwrap();
        let hours: Vec<GriddedCurrents> = (6..=12)
            .map(|h| {
                read_grid_path(
                    &format!("builtin:RU_MARA_20190101T{h:02}0000Z.nc"),
                    super::super::netcdf::QcRule::Primary,
                )
                .unwrap()
            })
            .collect();
        let (grid, _) = join_time_series(hours).unwrap();
        let grid = grid.subset(&bbox);
        assert_eq!(m.samples, grid.valid_cells()); // every valid cell of S (one cell of margin) at the 7 hours
        assert!(built.notes[0].contains("at 7 times"), "{:?}", built.notes);
        let (rmse, n) = rmse_over_s(&built, &spec, &grid, |k| 3600.0 * k as f64);
        assert!(n > 7 * 200 && rmse < 0.04, "{n} cells, RMSE {rmse} m/s");
    }

    /// The single hour of 2022-02-21: fitted to one time stamp, the network holds at every time
    /// (it never extrapolates along t).
    #[test]
    fn a_network_fitted_to_one_hour_holds_in_time() {
        let mut spec = with_network(ScenarioSpec::paper_default());
        if let CurrentsSpec::File { paths, start_time, .. } = &mut spec.currents {
            *paths = vec![format!("{BUILTIN_PREFIX}{}", super::super::builtin::MARACOOS_2022_NAME)];
            *start_time = None;
        }
        let built = build(&spec, "default").unwrap();
        let m = built.network.as_ref().unwrap();
        assert!(m.samples > 250, "{} samples", m.samples); // QC-passed cells of S plus one cell of margin
        assert!(built.notes.iter().any(|n| n.contains("one time")), "{:?}", built.notes);
        let (frame, region, bbox) = region_frame(&spec.current_domain()).unwrap();
        let c = region.centre();
        let grid = read_grid_path(&spec_path(&spec), super::super::netcdf::QcRule::Primary).unwrap().subset(&bbox);
        for s in grid.samples() {
            let q = frame.to_local(LatLon { lat_deg: s.lat_deg, lon_deg: s.lon_deg }) + c;
            assert!((built.field.velocity(q, 0.0) - built.field.velocity(q, 21_600.0)).norm() < 1e-12);
        }
        let (rmse, n) = rmse_over_s(&built, &spec, &grid, |_| 0.0);
        assert!(n > 200 && rmse < 0.04, "{n} cells, RMSE {rmse} m/s");
    }

    fn spec_path(spec: &ScenarioSpec) -> String {
        match &spec.currents {
            CurrentsSpec::File { paths, .. } => paths[0].clone(),
            _ => unreachable!(),
        }
    }

    #[test]
    fn grid_model_of_the_default_covers_s_and_changes_in_time() {
        let spec = ScenarioSpec::paper_default();
        assert!(matches!(spec.currents, CurrentsSpec::File { model: CurrentModelKind::Grid, .. }));
        let built = build(&spec, "default").unwrap();
        assert!(
            built.notes[0].contains(": 7 of 24 time slices") && built.notes[0].contains("% of S covered"),
            "{:?}",
            built.notes
        );
        assert!(built.notes.iter().any(|n| n.contains("filled by linear interpolation in time")), "{:?}", built.notes);
        // Centre of S (39.05 N, 73.4 W) lies next to the cell (39.0507 N, 73.3761 W): u −0.01, v 0.09
        // at 06:00 (t0), u 0.25, v −0.06 at 12:00 (tf).
        let q = Vec2::new(45_000.0 + 2_065.0, 41_255.0 + 78.0);
        let v = built.field.velocity(q, 0.0);
        assert!((v.x + 0.01).abs() < 0.02 && (v.y - 0.09).abs() < 0.02, "{v:?}");
        let v = built.field.velocity(q, 21_600.0);
        assert!((v.x - 0.25).abs() < 0.02 && (v.y + 0.06).abs() < 0.02, "{v:?}");
    }

    #[test]
    fn unknown_builtin_and_missing_files_are_named() {
        let qc = super::super::netcdf::QcRule::Primary;
        let e = read_grid_path("builtin:nope.nc", qc).unwrap_err().to_string();
        assert!(e.contains("builtin:nope.nc") && e.contains("builtin:maracoos-2019-01-01"), "{e}");
        let e = read_grid_path("builtin:maracoos-2019-01-01", qc).unwrap_err().to_string();
        assert!(e.contains("a series of several files"), "{e}");
        let mut spec = ScenarioSpec::paper_default();
        if let CurrentsSpec::File { paths, .. } = &mut spec.currents {
            *paths = vec!["/no/such/totals.nc".into()];
        }
        let e = build(&spec, "s.toml").unwrap_err().to_string();
        assert!(e.contains("/no/such/totals.nc"), "{e}");
    }
}
