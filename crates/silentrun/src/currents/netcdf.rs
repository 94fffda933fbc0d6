//! CF NetCDF gridded surface currents (HF-radar totals, ocean-model output),
//! read in pure Rust with `netcdf-reader` (NetCDF-3 and NetCDF-4/HDF5).
//!
//! Variables are found by CF `standard_name` (or common names), dimensions are
//! recognised in any order, fill values and valid ranges are masked and
//! scale_factor/add_offset applied by the reader, velocities are converted
//! to m/s from their `units`, and quality-control flags, when present, keep
//! only good values (see [`QcRule`]).

use super::GriddedCurrents;
use netcdf_reader::{NcFile, NcVariable};

const U_STANDARD_NAMES: [&str; 5] = [
    "surface_eastward_sea_water_velocity",
    "eastward_sea_water_velocity",
    "sea_water_x_velocity",
    "barotropic_eastward_sea_water_velocity",
    "eastward_sea_water_velocity_assuming_no_tide",
];
const V_STANDARD_NAMES: [&str; 5] = [
    "surface_northward_sea_water_velocity",
    "northward_sea_water_velocity",
    "sea_water_y_velocity",
    "barotropic_northward_sea_water_velocity",
    "northward_sea_water_velocity_assuming_no_tide",
];
const U_NAMES: [&str; 5] = ["u", "water_u", "uo", "ucur", "u_current"];
const V_NAMES: [&str; 5] = ["v", "water_v", "vo", "vcur", "v_current"];

/// Which quality-control flags to honour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QcRule {
    /// Keep every finite value.
    None,
    /// When the file has a primary QC flag variable (IOOS QARTOD, e.g.
    /// `qc_primary_flag` listed in u's `ancillary_variables`), keep only cells
    /// flagged `pass` or `not_evaluated` (drop `suspect`, `fail`,
    /// `missing_data`); files without one keep every finite value.
    #[default]
    Primary,
}

/// What a reader could not accept, naming the file and variable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct DataError {
    /// The file.
    pub file: String,
    /// What was wrong and what was expected.
    pub message: String,
}

fn err(file: &str, message: impl Into<String>) -> DataError {
    DataError { file: file.to_string(), message: message.into() }
}

fn text_attr(v: &NcVariable, name: &str) -> Option<String> {
    v.attribute(name).and_then(|a| a.value.as_string()).map(|s| s.trim().to_string())
}

/// Roles of the dimensions of a velocity variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Time,
    Depth,
    Lat,
    Lon,
    Singleton,
}

fn classify(file: &NcFile, dim: &str, size: u64, path: &str) -> Result<Axis, DataError> {
    let coord = file.variable(dim).ok();
    let std = coord.and_then(|c| text_attr(c, "standard_name")).unwrap_or_default();
    let axis = coord.and_then(|c| text_attr(c, "axis")).unwrap_or_default().to_uppercase();
    let units = coord.and_then(|c| text_attr(c, "units")).unwrap_or_default();
    let name = dim.to_lowercase();
    let is = |names: &[&str]| names.contains(&name.as_str());
    Ok(if std == "time" || axis == "T" || units.contains(" since ") || is(&["time", "t", "ocean_time"]) {
        Axis::Time
    } else if std == "latitude" || axis == "Y" || units == "degrees_north" || is(&["lat", "latitude", "y"]) {
        Axis::Lat
    } else if std == "longitude" || axis == "X" || units == "degrees_east" || is(&["lon", "longitude", "x"]) {
        Axis::Lon
    } else if std == "depth" || std == "altitude" || axis == "Z" || is(&["z", "depth", "lev", "level", "deptht"]) {
        Axis::Depth
    } else if size == 1 {
        Axis::Singleton
    } else {
        return Err(err(
            path,
            format!("dimension `{dim}` (size {size}) is neither time, depth, latitude nor longitude"),
        ));
    })
}

fn find_velocity<'a>(
    file: &'a NcFile,
    std_names: &[&str],
    names: &[&str],
    what: &str,
    path: &str,
) -> Result<&'a NcVariable, DataError> {
    let vars = file.variables().map_err(|e| err(path, e.to_string()))?;
    vars.iter()
        .find(|v| text_attr(v, "standard_name").is_some_and(|s| std_names.contains(&s.as_str())))
        .or_else(|| vars.iter().find(|v| names.contains(&v.name())))
        .ok_or_else(|| {
            err(
                path,
                format!(
                    "no {what} velocity variable: looked for standard_name {} or a variable named {}",
                    std_names.join(" / "),
                    names.join(" / ")
                ),
            )
        })
}

/// Seconds per unit of a CF time unit word.
fn unit_seconds(word: &str) -> Option<f64> {
    Some(match word.to_lowercase().trim_end_matches('s') {
        "second" | "sec" | "s" => 1.0,
        "minute" | "min" => 60.0,
        "hour" | "hr" | "h" => 3600.0,
        "day" | "d" => 86_400.0,
        _ => return None,
    })
}

/// Parses CF time units `UNIT since DATE[ TIME][ TZ]` into (seconds per unit, epoch in Unix seconds).
pub fn parse_time_units(units: &str) -> Option<(f64, f64)> {
    let (unit, since) = units.split_once(" since ")?;
    let scale = unit_seconds(unit.trim())?;
    let epoch = parse_utc(since.trim())?;
    Some((scale, epoch))
}

/// Parses an ISO 8601 / CF date-time in UTC ("2022-02-21", "2022-02-21 12:00:00",
/// "2022-02-21T12:00:00Z", "1970-01-01 00:00:00 UTC") into Unix seconds.
pub fn parse_utc(text: &str) -> Option<f64> {
    let t = text.trim().trim_end_matches("UTC").trim_end_matches('Z').trim().replace('T', " ");
    let t = t.strip_suffix("+00:00").unwrap_or(&t).trim().to_string();
    for fmt in ["%Y-%m-%d %H:%M:%S%.f", "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M", "%Y-%m-%d %H"] {
        if let Ok(dt) = chrono::NaiveDateTime::parse_from_str(&t, fmt) {
            return Some(dt.and_utc().timestamp_millis() as f64 / 1000.0);
        }
    }
    chrono::NaiveDate::parse_from_str(&t, "%Y-%m-%d")
        .ok()
        .map(|d| d.and_hms_opt(0, 0, 0).expect("midnight").and_utc().timestamp() as f64)
}

/// Formats Unix seconds as ISO 8601 UTC (`2022-02-21T12:00:00Z`).
pub fn format_utc(t_unix_s: f64) -> String {
    chrono::DateTime::from_timestamp(t_unix_s.floor() as i64, 0)
        .map_or_else(|| format!("{t_unix_s} s"), |d| d.format("%Y-%m-%dT%H:%M:%SZ").to_string())
}

fn velocity_scale(v: &NcVariable, path: &str) -> Result<f64, DataError> {
    let units = text_attr(v, "units").unwrap_or_else(|| "m/s".into());
    match units.replace(' ', "").as_str() {
        "m/s" | "ms-1" | "m.s-1" | "meter/second" | "meters/second" | "m/sec" => Ok(1.0),
        "cm/s" | "cms-1" | "cm.s-1" | "centimeter/second" | "centimeters/second" => Ok(0.01),
        other => Err(err(path, format!("variable `{}` has units `{other}`; expected m/s or cm/s", v.name()))),
    }
}

/// Which values of a QARTOD-style flag variable are good.
fn good_flags(flag: &NcVariable) -> Vec<f64> {
    let values = flag.attribute("flag_values").and_then(|a| a.value.as_f64_vec()).unwrap_or_default();
    let meanings = text_attr(flag, "flag_meanings").unwrap_or_default();
    let good: Vec<f64> = values
        .iter()
        .zip(meanings.split_whitespace())
        .filter(|(_, m)| matches!(*m, "pass" | "good" | "not_evaluated" | "good_data"))
        .map(|(v, _)| *v)
        .collect();
    if good.is_empty() { vec![1.0, 2.0] } else { good }
}

fn primary_flag<'a>(file: &'a NcFile, u: &NcVariable) -> Option<&'a NcVariable> {
    let ancillary = text_attr(u, "ancillary_variables").unwrap_or_default();
    ancillary
        .split_whitespace()
        .filter(|n| n.contains("primary"))
        .chain(["qc_primary_flag"])
        .find_map(|n| file.variable(n).ok())
        .filter(|f| f.dimensions() == u.dimensions())
}

/// What a NetCDF file holds, for `silentrun currents info`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetcdfReport {
    /// Each variable: name, dimension names, standard_name, units.
    pub variables: Vec<(String, Vec<String>, String, String)>,
    /// The velocity variables used.
    pub u_name: String,
    /// The velocity variables used.
    pub v_name: String,
    /// Cells with finite u and v before quality control.
    pub finite_cells: usize,
    /// The QC flag variable applied, if any, and the good values.
    pub qc: Option<(String, Vec<f64>)>,
}

/// Reads one NetCDF file from its bytes; `path` names it in messages.
pub fn read_netcdf_bytes(bytes: &[u8], path: &str, qc: QcRule) -> Result<(GriddedCurrents, NetcdfReport), DataError> {
    let file = NcFile::from_bytes(bytes).map_err(|e| err(path, format!("not a readable NetCDF file: {e}")))?;
    let u_var = find_velocity(&file, &U_STANDARD_NAMES, &U_NAMES, "eastward", path)?;
    let v_var = find_velocity(&file, &V_STANDARD_NAMES, &V_NAMES, "northward", path)?;
    if u_var.dimensions() != v_var.dimensions() {
        return Err(err(path, format!("`{}` and `{}` have different dimensions", u_var.name(), v_var.name())));
    }
    let dims = u_var.dimensions().to_vec();
    let axes: Vec<Axis> = dims.iter().map(|d| classify(&file, &d.name, d.size, path)).collect::<Result<_, _>>()?;
    let find = |a: Axis| axes.iter().position(|x| *x == a);
    let (Some(lat_ax), Some(lon_ax)) = (find(Axis::Lat), find(Axis::Lon)) else {
        return Err(err(
            path,
            format!(
                "`{}` needs latitude and longitude dimensions; it has {:?}",
                u_var.name(),
                dims.iter().map(|d| &d.name).collect::<Vec<_>>()
            ),
        ));
    };
    let time_ax = find(Axis::Time);
    let read_f64 = |name: &str| -> Result<Vec<f64>, DataError> {
        file.read_variable_unpacked_masked(name)
            .map(|a| a.iter().copied().collect())
            .map_err(|e| err(path, format!("variable `{name}`: {e}")))
    };
    let axis_values = |d: usize, what: &str| -> Result<Vec<f64>, DataError> {
        let name = &dims[d].name;
        let vals = read_f64(name)
            .map_err(|_| err(path, format!("no coordinate variable `{name}` for the {what} dimension")))?;
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(err(path, format!("coordinate variable `{name}` has missing values")));
        }
        Ok(vals)
    };
    let lat = axis_values(lat_ax, "latitude")?;
    let lon = axis_values(lon_ax, "longitude")?;
    let times: Vec<f64> = match time_ax {
        Some(t) => {
            let name = &dims[t].name;
            let raw = axis_values(t, "time")?;
            let units = file.variable(name).ok().and_then(|v| text_attr(v, "units")).unwrap_or_default();
            let (scale, epoch) = parse_time_units(&units).ok_or_else(|| {
                err(path, format!("time variable `{name}` has units `{units}`; expected \"<seconds|minutes|hours|days> since <date>\""))
            })?;
            raw.iter().map(|x| epoch + scale * x).collect()
        }
        None => {
            return Err(err(path, format!("`{}` has no time dimension; a time coordinate is needed", u_var.name())));
        }
    };
    let u_scale = velocity_scale(u_var, path)?;
    let v_scale = velocity_scale(v_var, path)?;
    let u_all = read_f64(u_var.name())?;
    let v_all = read_f64(v_var.name())?;
    let flags = match qc {
        QcRule::None => None,
        QcRule::Primary => primary_flag(&file, u_var).map(|f| {
            let vals: Vec<f64> =
                file.read_variable_as_f64(f.name()).map(|a| a.iter().copied().collect()).unwrap_or_default();
            (f.name().to_string(), good_flags(f), vals)
        }),
    };

    // Strides of the stored (row-major) array; depth and singleton axes take index 0.
    let shape: Vec<usize> = dims.iter().map(|d| d.size as usize).collect();
    let mut strides = vec![1usize; shape.len()];
    for d in (0..shape.len().saturating_sub(1)).rev() {
        strides[d] = strides[d + 1] * shape[d + 1];
    }
    // Order both horizontal axes increasingly.
    let lat_order: Vec<usize> =
        if lat.first() > lat.last() { (0..lat.len()).rev().collect() } else { (0..lat.len()).collect() };
    let lon_order: Vec<usize> =
        if lon.first() > lon.last() { (0..lon.len()).rev().collect() } else { (0..lon.len()).collect() };
    let lat_sorted: Vec<f64> = lat_order.iter().map(|&j| lat[j]).collect();
    let lon_sorted: Vec<f64> = lon_order.iter().map(|&i| lon[i]).collect();
    for (axis, name) in [(&lat_sorted, &dims[lat_ax].name), (&lon_sorted, &dims[lon_ax].name)] {
        if axis.windows(2).any(|w| w[1] <= w[0]) {
            return Err(err(path, format!("coordinate `{name}` is not strictly monotonic")));
        }
    }
    let n_t = times.len();
    let mut u = Vec::with_capacity(n_t * lat.len() * lon.len());
    let mut v = Vec::with_capacity(u.capacity());
    let mut finite = 0;
    for k in 0..n_t {
        for &j in &lat_order {
            for &i in &lon_order {
                let mut off = j * strides[lat_ax] + i * strides[lon_ax];
                if let Some(t) = time_ax {
                    off += k * strides[t];
                }
                let (mut uu, mut vv) = (u_all[off] * u_scale, v_all[off] * v_scale);
                if uu.is_finite() && vv.is_finite() {
                    finite += 1;
                    if let Some((_, good, vals)) = &flags {
                        if !vals.get(off).is_some_and(|f| good.contains(f)) {
                            uu = f64::NAN;
                            vv = f64::NAN;
                        }
                    }
                } else {
                    uu = f64::NAN;
                    vv = f64::NAN;
                }
                u.push(uu);
                v.push(vv);
            }
        }
    }
    let variables = file
        .variables()
        .map_err(|e| err(path, e.to_string()))?
        .iter()
        .map(|x| {
            (
                x.name().to_string(),
                x.dimensions().iter().map(|d| d.name.clone()).collect(),
                text_attr(x, "standard_name").unwrap_or_default(),
                text_attr(x, "units").unwrap_or_default(),
            )
        })
        .collect();
    let report = NetcdfReport {
        variables,
        u_name: u_var.name().to_string(),
        v_name: v_var.name().to_string(),
        finite_cells: finite,
        qc: flags.map(|(n, g, _)| (n, g)),
    };
    let grid = GriddedCurrents {
        source: path.to_string(),
        lon_deg: lon_sorted,
        lat_deg: lat_sorted,
        times_unix_s: times,
        u_mps: u,
        v_mps: v,
    };
    Ok((grid, report))
}

/// Reads one NetCDF file.
pub fn read_netcdf(path: &std::path::Path, qc: QcRule) -> Result<(GriddedCurrents, NetcdfReport), DataError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| err(&name, format!("cannot read the file: {e}")))?;
    read_netcdf_bytes(&bytes, &name, qc)
}

/// Joins grids of several files into one time series: the grids must match;
/// slices are sorted by time and a time seen twice keeps its first file's
/// slice. Returns the joined grid and how many duplicate slices were dropped.
pub fn join_time_series(mut grids: Vec<GriddedCurrents>) -> Result<(GriddedCurrents, usize), DataError> {
    let first = grids.first().ok_or_else(|| err("<no files>", "no current files given"))?.clone();
    let same = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
    for g in &grids[1..] {
        if !same(&g.lon_deg, &first.lon_deg) || !same(&g.lat_deg, &first.lat_deg) {
            return Err(err(
                &g.source,
                format!("its grid differs from that of {}; files of one series must share a grid", first.source),
            ));
        }
    }
    let per = first.cells_per_slice();
    let mut slices: Vec<(f64, usize, usize)> = Vec::new(); // (time, grid, slice)
    for (gi, g) in grids.iter().enumerate() {
        for (k, &t) in g.times_unix_s.iter().enumerate() {
            slices.push((t, gi, k));
        }
    }
    slices.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let before = slices.len();
    slices.dedup_by(|b, a| a.0 == b.0);
    let dropped = before - slices.len();
    let mut out = GriddedCurrents {
        source: grids.iter().map(|g| g.source.as_str()).collect::<Vec<_>>().join(", "),
        lon_deg: first.lon_deg.clone(),
        lat_deg: first.lat_deg.clone(),
        times_unix_s: Vec::new(),
        u_mps: Vec::new(),
        v_mps: Vec::new(),
    };
    for (t, gi, k) in slices {
        let g = &mut grids[gi];
        out.times_unix_s.push(t);
        out.u_mps.extend_from_slice(&g.u_mps[k * per..(k + 1) * per]);
        out.v_mps.extend_from_slice(&g.v_mps[k * per..(k + 1) * per]);
    }
    Ok((out, dropped))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::currents::LonLatBox;

    pub(crate) fn maracoos_path() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/codar/totals/hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc")
    }

    const PAPER_BOX: LonLatBox = LonLatBox { lon_min: -74.1, lon_max: -72.7, lat_min: 38.6, lat_max: 39.5 };

    #[test]
    fn maracoos_totals_read_as_published() {
        let (g, report) = read_netcdf(&maracoos_path(), QcRule::None).unwrap();
        assert_eq!((g.lon_deg.len(), g.lat_deg.len(), g.times_unix_s.len()), (196, 187, 1));
        assert_eq!(report.u_name, "u");
        assert_eq!(g.valid_cells(), 5_336);
        assert_eq!(g.cells_per_slice(), 36_652);
        assert_eq!(g.times_unix_s[0], 1_645_444_800.0); // 2022-02-21 12:00 UTC
        let range = |x: &[f64]| {
            x.iter().filter(|v| v.is_finite()).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)))
        };
        let (ulo, uhi) = range(&g.u_mps);
        let (vlo, vhi) = range(&g.v_mps);
        assert!((ulo + 0.45).abs() < 1e-6 && (uhi - 1.14).abs() < 1e-6, "u in [{ulo}, {uhi}]");
        assert!((vlo + 0.50).abs() < 1e-6 && (vhi - 1.69).abs() < 1e-6, "v in [{vlo}, {vhi}]");
        // The paper's region: 24 columns × 17 rows, every cell valid.
        let c = g.coverage(&PAPER_BOX);
        assert_eq!((c.columns, c.rows, c.valid_per_time[0]), (24, 17, 408));
        // Values at named cells, as read by an independent reader (h5py 3, raw
        // float32 × scale_factor 0.01): (lat index, lon index) → (u, v) m/s.
        for (j, i, u, v) in [(100, 100, -0.11, -0.10), (97, 78, -0.12, 0.04), (90, 70, -0.07, 0.05)] {
            let n = g.index(0, j, i);
            assert!((g.u_mps[n] - u).abs() < 1e-6 && (g.v_mps[n] - v).abs() < 1e-6, "cell ({j}, {i})");
        }
        assert!((g.lat_deg[97] - 39.0507).abs() < 1e-4 && (g.lon_deg[78] + 73.376114).abs() < 1e-5);
    }

    #[test]
    fn primary_qc_flag_keeps_pass_only() {
        let (g, report) = read_netcdf(&maracoos_path(), QcRule::Primary).unwrap();
        let (name, good) = report.qc.unwrap();
        assert_eq!(name, "qc_primary_flag");
        assert_eq!(good, vec![1.0, 2.0]);
        assert_eq!(report.finite_cells, 5_336);
        assert_eq!(g.valid_cells(), 3_213);
        assert_eq!(g.coverage(&PAPER_BOX).valid_per_time[0], 392);
    }

    #[test]
    fn subset_keeps_a_margin_and_joining_sorts_and_deduplicates() {
        let (g, _) = read_netcdf(&maracoos_path(), QcRule::None).unwrap();
        let s = g.subset(&PAPER_BOX);
        assert_eq!((s.lon_deg.len(), s.lat_deg.len()), (26, 19));
        assert!(s.lon_deg[0] < -74.1 && *s.lon_deg.last().unwrap() > -72.7);
        let mut later = s.clone();
        later.times_unix_s = vec![s.times_unix_s[0] + 3600.0];
        later.source = "later".into();
        let (joined, dropped) = join_time_series(vec![later.clone(), s.clone(), s.clone()]).unwrap();
        assert_eq!(dropped, 1);
        assert_eq!(joined.times_unix_s, vec![s.times_unix_s[0], s.times_unix_s[0] + 3600.0]);
        let mut other = s.clone();
        other.lon_deg[0] += 0.5;
        other.source = "other.nc".into();
        assert!(join_time_series(vec![s, other]).unwrap_err().to_string().contains("other.nc"));
    }

    #[test]
    fn corrupt_or_foreign_files_are_named() {
        let e = read_netcdf_bytes(b"definitely not netcdf", "junk.nc", QcRule::Primary).unwrap_err();
        assert!(e.to_string().starts_with("junk.nc: not a readable NetCDF file"), "{e}");
        let bytes = std::fs::read(maracoos_path()).unwrap();
        let e = read_netcdf_bytes(&bytes[..bytes.len() / 2], "half.nc", QcRule::Primary).unwrap_err();
        assert!(e.to_string().starts_with("half.nc:"), "{e}");
        let e = read_netcdf(std::path::Path::new("/no/such/file.nc"), QcRule::Primary).unwrap_err();
        assert!(e.to_string().contains("/no/such/file.nc"), "{e}");
    }

    #[test]
    fn time_units() {
        assert_eq!(parse_time_units("seconds since 1970-01-01"), Some((1.0, 0.0)));
        assert_eq!(parse_time_units("hours since 1970-01-02 00:00:00"), Some((3600.0, 86_400.0)));
        assert_eq!(parse_time_units("days since 2000-01-01T00:00:00Z"), Some((86_400.0, 946_684_800.0)));
        assert_eq!(parse_utc("2022-02-21T12:00:00Z"), Some(1_645_444_800.0));
        assert_eq!(parse_time_units("fortnights since 1970-01-01"), None);
    }
}
