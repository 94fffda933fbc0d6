//! A plain CSV of scattered current samples F, for users whose forecast is a
//! list of points.
//!
//! Header (any column order; names are case-sensitive):
//! - position: `lon_deg,lat_deg` (WGS84 degrees) **or** `x_m,y_m` (metres in
//!   the scenario's S frame: x east, y north from S's south-west corner);
//! - time: `t_s` (seconds since the scenario's `start_time`) **or** `time`
//!   (ISO 8601 UTC, e.g. `2022-02-21T12:00:00Z`);
//! - velocity: `u_mps,v_mps` (east, north, m/s).
//!
//! Lines starting with `#` and blank lines are skipped. The format is plain
//! numbers separated by commas (no quoting), so it is parsed here directly.

use super::netcdf::{DataError, parse_utc};

/// Where a CSV sample is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SamplePosition {
    /// Longitude and latitude, degrees.
    LonLat(f64, f64),
    /// Metres in the scenario's S frame.
    Metres(f64, f64),
}

/// When a CSV sample is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SampleTime {
    /// Seconds since the scenario's start time.
    Relative(f64),
    /// Seconds since 1970-01-01T00:00:00Z.
    Unix(f64),
}

/// One row of the CSV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvSample {
    /// Position.
    pub position: SamplePosition,
    /// Time.
    pub time: SampleTime,
    /// East velocity, m/s.
    pub u_mps: f64,
    /// North velocity, m/s.
    pub v_mps: f64,
}

fn err(file: &str, message: String) -> DataError {
    DataError { file: file.to_string(), message }
}

/// Parses the CSV text; `file` names it in messages.
pub fn parse_csv_samples(text: &str, file: &str) -> Result<Vec<CsvSample>, DataError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| err(file, "the file is empty; expected a header line".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |n: &str| names.iter().position(|c| *c == n);
    let need = |n: &str| {
        col(n).ok_or_else(|| {
            err(file, format!("line 1: no `{n}` column; the header must name lon_deg,lat_deg or x_m,y_m; t_s or time; u_mps,v_mps (found: {header})"))
        })
    };
    let pos_cols = match (col("lon_deg"), col("lat_deg"), col("x_m"), col("y_m")) {
        (Some(a), Some(b), _, _) => (a, b, true),
        (_, _, Some(a), Some(b)) => (a, b, false),
        _ => {
            return Err(err(
                file,
                format!("line 1: no position columns: give lon_deg,lat_deg or x_m,y_m (found: {header})"),
            ));
        }
    };
    let time_col = match (col("t_s"), col("time")) {
        (Some(c), _) => (c, false),
        (None, Some(c)) => (c, true),
        _ => return Err(err(file, format!("line 1: no time column: give t_s or time (found: {header})"))),
    };
    let (u_col, v_col) = (need("u_mps")?, need("v_mps")?);
    let mut out = Vec::new();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(err(file, format!("line {}: {} cells, the header has {}", n + 1, cells.len(), names.len())));
        }
        let num = |c: usize| -> Result<f64, DataError> {
            let v: f64 = cells[c].parse().map_err(|_| {
                err(file, format!("line {}, column {}: `{}` is not a number", n + 1, names[c], cells[c]))
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(file, format!("line {}, column {}: {v} is not finite", n + 1, names[c])))
            }
        };
        let (a, b) = (num(pos_cols.0)?, num(pos_cols.1)?);
        let position = if pos_cols.2 { SamplePosition::LonLat(a, b) } else { SamplePosition::Metres(a, b) };
        let time = if time_col.1 {
            SampleTime::Unix(parse_utc(cells[time_col.0]).ok_or_else(|| {
                err(
                    file,
                    format!(
                        "line {}, column time: `{}` is not an ISO 8601 UTC time (e.g. 2022-02-21T12:00:00Z)",
                        n + 1,
                        cells[time_col.0]
                    ),
                )
            })?)
        } else {
            SampleTime::Relative(num(time_col.0)?)
        };
        out.push(CsvSample { position, time, u_mps: num(u_col)?, v_mps: num(v_col)? });
    }
    if out.is_empty() {
        return Err(err(file, "no samples after the header".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_position_and_time_conventions() {
        let a = parse_csv_samples(
            "# forecast\nlon_deg,lat_deg,time,u_mps,v_mps\n-73.4,39.0,2022-02-21T12:00:00Z,0.1,-0.2\n",
            "a.csv",
        )
        .unwrap();
        assert_eq!(a[0].position, SamplePosition::LonLat(-73.4, 39.0));
        assert_eq!(a[0].time, SampleTime::Unix(1_645_444_800.0));
        let b = parse_csv_samples("t_s,x_m,y_m,v_mps,u_mps\n60,1000,2000,0.5,0.25\n", "b.csv").unwrap();
        assert_eq!(
            b[0],
            CsvSample {
                position: SamplePosition::Metres(1000.0, 2000.0),
                time: SampleTime::Relative(60.0),
                u_mps: 0.25,
                v_mps: 0.5
            }
        );
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = parse_csv_samples("x_m,y_m,t_s,u_mps\n1,2,3,4\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("f.csv") && e.contains("v_mps"), "{e}");
        let e = parse_csv_samples("x_m,y_m,t_s,u_mps,v_mps\n1,2,3,4,5\n1,2,x,4,5\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("f.csv: line 3, column t_s"), "{e}");
        let e = parse_csv_samples("x_m,y_m,t_s,u_mps,v_mps\n1,2,3,4\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("4 cells"), "{e}");
        let e = parse_csv_samples("x_m,y_m,t_s,u_mps,v_mps\n1,2,3,nan,5\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }
}
