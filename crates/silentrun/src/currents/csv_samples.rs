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
//!
//! Checked, each with the file, line, column and value in the error: no
//! column named twice; every cell a finite number; `lat_deg` in [−90, 90],
//! `lon_deg` in [−180, 360]; `u_mps`, `v_mps` at most
//! [`super::MAX_CURRENT_MPS`] in magnitude.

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
    let (h, header) = lines.next().ok_or_else(|| err(file, "the file is empty; expected a header line".into()))?;
    let h = h + 1; // 1-based line of the header
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    for (k, n) in names.iter().enumerate() {
        if let Some(first) = names[..k].iter().position(|m| m == n) {
            return Err(err(
                file,
                format!(
                    "line {h}: column `{n}` appears twice (columns {} and {}); name each column once",
                    first + 1,
                    k + 1
                ),
            ));
        }
    }
    let col = |n: &str| names.iter().position(|c| *c == n);
    let need = |n: &str| {
        col(n).ok_or_else(|| {
            err(file, format!("line {h}: no `{n}` column; the header must name lon_deg,lat_deg or x_m,y_m; t_s or time; u_mps,v_mps (found: {header})"))
        })
    };
    let pos_cols = match (col("lon_deg"), col("lat_deg"), col("x_m"), col("y_m")) {
        (Some(a), Some(b), _, _) => (a, b, true),
        (_, _, Some(a), Some(b)) => (a, b, false),
        _ => {
            return Err(err(
                file,
                format!("line {h}: no position columns: give lon_deg,lat_deg or x_m,y_m (found: {header})"),
            ));
        }
    };
    let time_col = match (col("t_s"), col("time")) {
        (Some(c), _) => (c, false),
        (None, Some(c)) => (c, true),
        _ => return Err(err(file, format!("line {h}: no time column: give t_s or time (found: {header})"))),
    };
    let (u_col, v_col) = (need("u_mps")?, need("v_mps")?);
    let mut out = Vec::new();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(err(file, format!("line {}: {} cells, the header has {}", n + 1, cells.len(), names.len())));
        }
        // Cells: the header has as many names as the row has cells (checked above).
        let cell = |c: usize| cells.get(c).copied().unwrap_or("");
        let name = |c: usize| names.get(c).copied().unwrap_or("?");
        let num = |c: usize| -> Result<f64, DataError> {
            let v: f64 = cell(c)
                .parse()
                .map_err(|_| err(file, format!("line {}, column {}: `{}` is not a number", n + 1, name(c), cell(c))))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(file, format!("line {}, column {}: {v} is not finite", n + 1, name(c))))
            }
        };
        let checked = |c: usize, problem: fn(f64) -> Option<String>| -> Result<f64, DataError> {
            let v = num(c)?;
            match problem(v) {
                Some(p) => Err(err(file, format!("line {}, column {}: {p}", n + 1, name(c)))),
                None => Ok(v),
            }
        };
        let (a, b) = if pos_cols.2 {
            (checked(pos_cols.0, super::longitude_problem)?, checked(pos_cols.1, super::latitude_problem)?)
        } else {
            (num(pos_cols.0)?, num(pos_cols.1)?)
        };
        let position = if pos_cols.2 { SamplePosition::LonLat(a, b) } else { SamplePosition::Metres(a, b) };
        let time = if time_col.1 {
            SampleTime::Unix(parse_utc(cell(time_col.0)).ok_or_else(|| {
                err(
                    file,
                    format!(
                        "line {}, column time: `{}` is not an ISO 8601 UTC time (e.g. 2022-02-21T12:00:00Z)",
                        n + 1,
                        cell(time_col.0)
                    ),
                )
            })?)
        } else {
            SampleTime::Relative(num(time_col.0)?)
        };
        let (u_mps, v_mps) = (checked(u_col, super::velocity_problem)?, checked(v_col, super::velocity_problem)?);
        out.push(CsvSample { position, time, u_mps, v_mps });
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

    #[test]
    fn out_of_range_values_and_duplicate_columns_are_named() {
        let head = "# comment\nlon_deg,lat_deg,time,u_mps,v_mps\n";
        let ok = "-73.4,39.0,2022-02-21T12:00:00Z,0.1,-0.2\n";
        let e = parse_csv_samples(&format!("{head}{ok}-73.4,95,2022-02-21T12:00:00Z,0.1,-0.2\n"), "lat.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("lat.csv: line 4, column lat_deg: latitude 95 is outside [-90, 90]"), "{e}");
        let e = parse_csv_samples(&format!("{head}400,39,2022-02-21T12:00:00Z,0.1,-0.2\n"), "lon.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("lon.csv: line 3, column lon_deg: longitude 400 is outside [-180, 360]"), "{e}");
        let e = parse_csv_samples(&format!("{head}-73.4,39,2022-02-21T12:00:00Z,0.1,1e30\n"), "fast.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fast.csv: line 3, column v_mps: 1e30 m/s"), "{e}");
        assert!(e.contains("at most 10 m/s"), "{e}");
        let e =
            parse_csv_samples("# c\nx_m,y_m,t_s,u_mps,v_mps,u_mps\n1,2,3,4,5,6\n", "dup.csv").unwrap_err().to_string();
        assert!(e.contains("dup.csv: line 2: column `u_mps` appears twice (columns 4 and 6)"), "{e}");
    }
}
