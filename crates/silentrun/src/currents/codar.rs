//! CODAR Tabular Format (CTF) reader for SeaSonde LLUV files: HF-radar radials
//! (`.ruv`) and totals (`.tuv`).
//!
//! A CTF file is plain text, one item a line:
//!
//! * `%Key: value` lines are keys. Those before the first table and after the
//!   last one form the file header ([`CtfFile::header`]); those between two
//!   tables belong to the following table ([`CtfTable::keys`]).
//! * `%%` lines are comments.
//! * A table is declared by `%TableType:`, `%TableColumns:`,
//!   `%TableColumnTypes:` (the column names, separated by blanks) and
//!   `%TableRows:`, then opened by `%TableStart:` and closed by `%TableEnd:`.
//!   Between the two, each line that is not a comment or a key is one data row
//!   of whitespace-separated numbers. Secondary tables (the `rads` and `rcvr`
//!   diagnostics of a radial file) have their data rows commented out as
//!   `%   -1800   0.2590 ...` (a `%` followed by a blank) so that old readers
//!   skip them; inside a table such lines are read as data rows too.
//!
//! Columns are always looked up by name, never by position, so the reader works
//! with every LLUV table variant (`RDL7`, `RDL9`, `TOT4`, ...).
//!
//! The reader is strict: a row with the wrong number of cells, a cell that is
//! not a number (the literal `nan`, any case, reads as NaN), a table whose row
//! count differs from its `%TableRows`, or a file that ends inside a table is
//! an error naming the file and, where known, the 1-based line. It never
//! panics, whatever the input.

use std::path::Path;

use chrono::NaiveDate;

use super::CurrentSample;

/// The `VFLG` bit (value 128) that CODAR's SeaSonde software sets on a radial
/// vector whose grid point lies in an invalid location: over land, or in an
/// area the site cannot measure (behind a point of land, outside the angular
/// sector of the site's coastline/bearing mask). Such vectors are not used in
/// total-vector calculations; the IOOS QARTOD "valid location" test (and the
/// Rutgers `hfradarpy` implementation of it) fails exactly the rows with
/// `VFLG == 128`.
///
/// In the 48 SEAB files of 2019-01-01/02 the only `VFLG` values are 0
/// (19042 rows) and 128 (13668 rows). The 128s follow a spatial mask, mostly
/// by bearing from the site (antenna bearing 151° True): every vector at
/// bearings 196°–356° and 1°–16° carries it, nearly all at 156°–191°, a few at
/// 21°–61°, none at 66°–151°. The flagged points lie north over Sandy Hook and
/// south to west along and over the New Jersey shore, 1563 of them west of
/// 74.3° W, i.e. well inland. They are not usable ocean currents.
pub const VFLG_INVALID_LOCATION: u32 = 128;

/// The default `reject_flags` for [`CtfFile::samples`]: every bit, so that only
/// vectors with `VFLG == 0` are kept.
///
/// In CODAR LLUV files `VFLG` is a bit field in which 0 means "no problem
/// noted" and each set bit marks a condition that makes the vector unfit for
/// use (the one seen in practice in radial files is
/// [`VFLG_INVALID_LOCATION`], 128, which is *not* a benign "grid code": it
/// marks points over land or in unmeasurable areas). Rejecting any set bit is
/// the conservative reading of that convention; pass a narrower mask (or 0 to
/// keep everything) to override it.
pub const DEFAULT_REJECT_FLAGS: u32 = u32::MAX;

/// A parsed CTF file.
#[derive(Debug, Clone, PartialEq)]
pub struct CtfFile {
    /// The path (or name) the file was read from, used in error messages.
    pub path: String,
    /// The file header: the `%Key: value` lines before the first table and
    /// after the last one, in file order, keys without `%` and `:`, values
    /// trimmed.
    pub header: Vec<(String, String)>,
    /// The tables, in file order.
    pub tables: Vec<CtfTable>,
}

/// One table of a CTF file.
#[derive(Debug, Clone, PartialEq)]
pub struct CtfTable {
    /// The `%TableType` value, e.g. `LLUV RDL9`.
    pub table_type: String,
    /// The column names, from `%TableColumnTypes`.
    pub columns: Vec<String>,
    /// The `%TableRows` value, if the table declared one.
    pub declared_rows: Option<usize>,
    /// The `%Key: value` lines that came between the previous table (for the
    /// first table: its `%TableType`) and this one's `%TableStart`, including
    /// the `%Table...` declarations themselves, plus any key other than
    /// `%TableEnd` found inside the table. Keys without `%` and `:`, values
    /// trimmed.
    pub keys: Vec<(String, String)>,
    /// The data rows; each has `columns.len()` values.
    pub rows: Vec<Vec<f64>>,
    /// The 1-based line number of the first data row (for messages); for a
    /// table without rows, the line after `%TableStart`.
    pub first_line: usize,
}

/// Errors of the CTF reader. They name the file and the 1-based line where
/// known, and say what was expected.
#[derive(Debug, thiserror::Error)]
pub enum CtfError {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a CTF file at all (empty, or not starting with a
    /// `%Key: value` line).
    #[error("{path}: not a CODAR CTF file: {message}")]
    NotCtf {
        /// The file.
        path: String,
        /// What was wrong.
        message: String,
    },
    /// A structural problem at a given line.
    #[error("{path}: line {line}: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// The 1-based line.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// A data row with the wrong number of cells.
    #[error("{path}: line {line}: expected {expected} numbers (columns {columns}), found {found}")]
    RowLength {
        /// The file.
        path: String,
        /// The 1-based line of the row.
        line: usize,
        /// The number of columns of the table.
        expected: usize,
        /// The column names, separated by blanks.
        columns: String,
        /// The number of cells found.
        found: usize,
    },
    /// A data cell that is not a number.
    #[error("{path}: line {line}, column {column}: `{text}` is not a number")]
    NotANumber {
        /// The file.
        path: String,
        /// The 1-based line of the row.
        line: usize,
        /// The name of the cell's column.
        column: String,
        /// The cell's text (shortened if very long).
        text: String,
    },
    /// A table whose number of rows differs from its `%TableRows`.
    #[error(
        "{path}: table {table} ({table_type}) ends at line {line} with {found} rows but %TableRows says {declared}"
    )]
    RowCount {
        /// The file.
        path: String,
        /// The 1-based number of the table in the file.
        table: usize,
        /// The table's `%TableType`.
        table_type: String,
        /// The 1-based line of its `%TableEnd`.
        line: usize,
        /// The number of data rows read.
        found: usize,
        /// The `%TableRows` value.
        declared: usize,
    },
    /// The file ends between a `%TableStart` and its `%TableEnd`.
    #[error("{path}: file ends inside table {table} ({table_type}, started at line {start_line}; no %TableEnd)")]
    Unterminated {
        /// The file.
        path: String,
        /// The 1-based number of the table in the file.
        table: usize,
        /// The table's `%TableType`.
        table_type: String,
        /// The 1-based line of its `%TableStart`.
        start_line: usize,
    },
    /// A column needed by the caller is not in the table.
    #[error("{path}: column {column} not found in table {table_type} (columns: {columns})")]
    MissingColumn {
        /// The file.
        path: String,
        /// The missing column.
        column: String,
        /// The table's `%TableType`.
        table_type: String,
        /// The table's column names, separated by blanks.
        columns: String,
    },
    /// The file has no table whose type starts with `LLUV`.
    #[error("{path}: no LLUV table (tables: {tables})")]
    NoLluvTable {
        /// The file.
        path: String,
        /// The types of the tables present, separated by commas.
        tables: String,
    },
    /// A header key that is missing or cannot be read.
    #[error("{path}: %{key}: {message}")]
    Header {
        /// The file.
        path: String,
        /// The key, without `%` and `:`.
        key: String,
        /// What was expected and what was found.
        message: String,
    },
    /// A `VFLG` cell that is not a bit field (negative, fractional or too big).
    #[error(
        "{path}: table {table_type}, data row {row}: VFLG value {value} is not a vector-flag bit field (a whole number from 0 to 4294967295)"
    )]
    BadFlag {
        /// The file.
        path: String,
        /// The table's `%TableType`.
        table_type: String,
        /// The 1-based number of the row in the table.
        row: usize,
        /// The value found.
        value: f64,
    },
    /// A kept row whose position or velocity is physically impossible.
    #[error("{path}: table {table_type}, data row {row}, column {column}: {problem}")]
    OutOfRange {
        /// The file.
        path: String,
        /// The table's `%TableType`.
        table_type: String,
        /// The 1-based number of the row in the table.
        row: usize,
        /// The column.
        column: &'static str,
        /// What is wrong and the valid range.
        problem: String,
    },
}

impl CtfTable {
    /// The index of the column called `name` (exact, case-sensitive match), if
    /// any.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// All values of the column called `name`, in row order, if the table has
    /// that column.
    pub fn values(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.column(name)?;
        Some(self.rows.iter().map(|row| row.get(j).copied().unwrap_or(f64::NAN)).collect())
    }

    /// The first value of key `key` among the table's keys (trimmed), if any.
    pub fn key_value(&self, key: &str) -> Option<&str> {
        self.keys.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn column_list(&self) -> String {
        self.columns.join(" ")
    }
}

impl CtfFile {
    /// Parses the text of a CTF file; `path` names it in error messages and is
    /// kept in [`CtfFile::path`].
    ///
    /// Line breaks may be `\n`, `\r\n` or a lone `\r` (old Macintosh files). A
    /// leading UTF-8 byte-order mark is skipped. Blank lines are ignored.
    pub fn parse(text: &str, path: &str) -> Result<CtfFile, CtfError> {
        Parser::new(path).run(text)
    }

    /// Reads and parses the file at `path`. Bytes that are not valid UTF-8
    /// (e.g. a Latin-1 `°` in a comment line) are replaced, not rejected; they
    /// only matter if they fall in a data cell, which then is not a number.
    pub fn read(path: &Path) -> Result<CtfFile, CtfError> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| CtfError::Io { path: name.clone(), source })?;
        let text = String::from_utf8_lossy(&bytes);
        CtfFile::parse(&text, &name)
    }

    /// The first header value of key `key` (trimmed), if any.
    pub fn header_value(&self, key: &str) -> Option<&str> {
        self.header.iter().find(|(k, _)| k == key).map(|(_, v)| v.trim())
    }

    /// The first table whose type starts with `LLUV` (the current vectors).
    pub fn lluv_table(&self) -> Option<&CtfTable> {
        self.tables.iter().find(|t| t.table_type.starts_with("LLUV"))
    }

    /// The file's `%TimeStamp` (`YYYY MM DD hh mm ss`, seconds may have a
    /// fraction) as seconds since 1970-01-01T00:00:00Z.
    ///
    /// The time stamp is in the zone of `%TimeZone` (e.g.
    /// `"UTC" +0.000 0 "Atlantic/Reykjavik"`: a name, the offset in hours from
    /// UTC, a daylight-saving indicator, an optional zone name); UTC is the
    /// stamp minus the offset. Without `%TimeZone`, or without an offset in
    /// it, the stamp is taken as UTC. The daylight-saving indicator is ignored:
    /// the offset is taken to be the one in effect.
    pub fn timestamp_unix_s(&self) -> Result<f64, CtfError> {
        let header_err =
            |key: &str, message: String| CtfError::Header { path: self.path.clone(), key: key.to_string(), message };
        let stamp = self
            .header_value("TimeStamp")
            .ok_or_else(|| header_err("TimeStamp", "missing from the header".to_string()))?;
        let local = parse_timestamp(stamp).ok_or_else(|| {
            header_err("TimeStamp", format!("`{}` is not a date and time `YYYY MM DD hh mm ss`", shorten(stamp)))
        })?;
        let offset_h = match self.header_value("TimeZone") {
            None => 0.0,
            Some(zone) => parse_zone_offset_h(zone).ok_or_else(|| {
                header_err(
                    "TimeZone",
                    format!(
                        "`{}`: expected a zone name then its offset from UTC in hours, e.g. `\"UTC\" +0.000 0`",
                        shorten(zone)
                    ),
                )
            })?,
        };
        Ok(local - offset_h * 3600.0)
    }

    /// The `%Origin` (the radar site, or the grid origin of a totals file) as
    /// `(lat_deg, lon_deg)`, if present and readable.
    pub fn origin(&self) -> Option<(f64, f64)> {
        let mut it = self.header_value("Origin")?.split_ascii_whitespace();
        let lat = parse_cell(it.next()?)?;
        let lon = parse_cell(it.next()?)?;
        (lat.is_finite() && lon.is_finite()).then_some((lat, lon))
    }

    /// The current vectors of the LLUV table as samples, velocities converted
    /// from cm/s to m/s, all at the file's time stamp
    /// ([`CtfFile::timestamp_unix_s`]).
    ///
    /// Uses columns `LOND`, `LATD`, `VELU`, `VELV` by name (an error naming the
    /// file and the missing column if one is absent). If a `VFLG` column
    /// exists, rows whose flag has any of the bits of `reject_flags` set are
    /// dropped ([`DEFAULT_REJECT_FLAGS`] drops every flagged row, keeping only
    /// `VFLG == 0`; [`VFLG_INVALID_LOCATION`] drops the over-land/unmeasurable
    /// ones; 0 keeps all). Rows with a NaN (or an infinity) in any column used
    /// (including `VFLG`) are dropped. A `VFLG` that is not a whole number from
    /// 0 to `u32::MAX` is an error.
    pub fn samples(&self, reject_flags: u32) -> Result<Vec<CurrentSample>, CtfError> {
        let table = self.lluv_table().ok_or_else(|| CtfError::NoLluvTable {
            path: self.path.clone(),
            tables: if self.tables.is_empty() {
                "none".to_string()
            } else {
                self.tables.iter().map(|t| t.table_type.as_str()).collect::<Vec<_>>().join(", ")
            },
        })?;
        let col = |name: &str| {
            table.column(name).ok_or_else(|| CtfError::MissingColumn {
                path: self.path.clone(),
                column: name.to_string(),
                table_type: table.table_type.clone(),
                columns: table.column_list(),
            })
        };
        let (jlon, jlat, ju, jv) = (col("LOND")?, col("LATD")?, col("VELU")?, col("VELV")?);
        let jflag = table.column("VFLG");
        let t = self.timestamp_unix_s()?;
        let mut out = Vec::with_capacity(table.rows.len());
        for (i, row) in table.rows.iter().enumerate() {
            let cell = |j: usize| row.get(j).copied().unwrap_or(f64::NAN);
            let (lon, lat, u, v) = (cell(jlon), cell(jlat), cell(ju), cell(jv));
            if !(lon.is_finite() && lat.is_finite() && u.is_finite() && v.is_finite()) {
                continue;
            }
            if let Some(jf) = jflag {
                let f = cell(jf);
                if !f.is_finite() {
                    continue;
                }
                if f < 0.0 || f.fract() != 0.0 || f > f64::from(u32::MAX) {
                    return Err(CtfError::BadFlag {
                        path: self.path.clone(),
                        table_type: table.table_type.clone(),
                        row: i + 1,
                        value: f,
                    });
                }
                // In range and whole, so the conversion is exact.
                if (f as u32) & reject_flags != 0 {
                    continue;
                }
            }
            let (u, v) = (u / 100.0, v / 100.0); // cm/s to m/s
            let problem = [
                ("LOND", super::longitude_problem(lon)),
                ("LATD", super::latitude_problem(lat)),
                ("VELU", super::velocity_problem(u)),
                ("VELV", super::velocity_problem(v)),
            ]
            .into_iter()
            .find_map(|(c, p)| p.map(|p| (c, p)));
            if let Some((column, problem)) = problem {
                return Err(CtfError::OutOfRange {
                    path: self.path.clone(),
                    table_type: table.table_type.clone(),
                    row: i + 1,
                    column,
                    problem,
                });
            }
            out.push(CurrentSample { lon_deg: lon, lat_deg: lat, t_unix_s: t, u_mps: u, v_mps: v });
        }
        Ok(out)
    }
}

/// `YYYY MM DD hh mm ss[.fff]` as seconds since the epoch (in whatever zone
/// the stamp is in).
fn parse_timestamp(stamp: &str) -> Option<f64> {
    let f: Vec<&str> = stamp.split_ascii_whitespace().collect();
    let [y, mo, d, h, mi, s] = f.as_slice() else {
        return None;
    };
    let s: f64 = parse_cell(s)?;
    if !(0.0..61.0).contains(&s) {
        return None;
    }
    let date = NaiveDate::from_ymd_opt(y.parse().ok()?, mo.parse().ok()?, d.parse().ok()?)?;
    let dt = date.and_hms_opt(h.parse().ok()?, mi.parse().ok()?, 0)?;
    Some(dt.and_utc().timestamp() as f64 + s)
}

/// The offset in hours from a `%TimeZone` value: `"NAME" +h.hhh dst ...` (the
/// name may also be a bare word). `Some(0.0)` if there is no offset field.
fn parse_zone_offset_h(zone: &str) -> Option<f64> {
    let zone = zone.trim();
    let rest = if let Some(quoted) = zone.strip_prefix('"') {
        let close = quoted.find('"')?;
        &quoted[close + 1..]
    } else {
        match zone.split_once(|c: char| c.is_ascii_whitespace()) {
            Some((_, rest)) => rest,
            None => "",
        }
    };
    match rest.split_ascii_whitespace().next() {
        None => Some(0.0),
        Some(tok) => parse_cell(tok).filter(|h| h.is_finite() && h.abs() <= 24.0),
    }
}

/// One data cell: a decimal number (`-73.97`, `+46.`, `1e-3`, ...) or the
/// literal `nan` in any case. Infinity spellings are not accepted (a number
/// too big for `f64`, like `1e999`, reads as an infinity).
fn parse_cell(tok: &str) -> Option<f64> {
    let v: f64 = tok.parse().ok()?;
    if v.is_finite() {
        // Only digits, signs, `.` and `e` can spell a finite value.
        return Some(v);
    }
    if v.is_nan() {
        return tok.eq_ignore_ascii_case("nan").then_some(v);
    }
    // An infinity: accept overflowing numbers, not `inf`/`infinity`.
    tok.bytes().all(|b| !b.is_ascii_alphabetic() || b == b'e' || b == b'E').then_some(v)
}

/// ASCII whitespace, as in `str::split_ascii_whitespace`. The parser's hot
/// paths use these byte loops rather than the generic `str` helpers so that
/// it stays fast in unoptimised (debug) builds.
fn is_blank(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\n' || b == b'\r' || b == b'\x0c'
}

/// `s` without leading and trailing ASCII whitespace.
fn trim_blank(s: &str) -> &str {
    let b = s.as_bytes();
    let (mut i, mut j) = (0, b.len());
    while i < j && is_blank(b[i]) {
        i += 1;
    }
    while j > i && is_blank(b[j - 1]) {
        j -= 1;
    }
    // `i` and `j` sit next to ASCII bytes (or at the ends): char boundaries.
    &s[i..j]
}

/// Pushes the whitespace-separated cells of `s` onto `out`.
fn split_cells<'a>(s: &'a str, out: &mut Vec<&'a str>) {
    let b = s.as_bytes();
    let n = b.len();
    let mut i = 0;
    loop {
        while i < n && is_blank(b[i]) {
            i += 1;
        }
        if i >= n {
            return;
        }
        let start = i;
        while i < n && !is_blank(b[i]) {
            i += 1;
        }
        out.push(&s[start..i]);
    }
}

/// Text for an error message: at most 60 characters.
fn shorten(s: &str) -> String {
    const MAX: usize = 60;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let mut out: String = s.chars().take(MAX).collect();
        out.push_str("...");
        out
    }
}

/// Lines split at `\n`, `\r\n` or a lone `\r`; a final line break does not
/// start an extra empty line.
struct Lines<'a> {
    rest: &'a str,
}

impl<'a> Iterator for Lines<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let b = self.rest.as_bytes();
        if b.is_empty() {
            return None;
        }
        let mut i = 0;
        while i < b.len() && b[i] != b'\n' && b[i] != b'\r' {
            i += 1;
        }
        let line = &self.rest[..i];
        let skip = if i + 1 < b.len() && b[i] == b'\r' && b[i + 1] == b'\n' { 2 } else { 1 };
        self.rest = &self.rest[(i + skip).min(b.len())..];
        Some(line)
    }
}

/// What one line is.
enum Line<'a> {
    /// Blank, `%%` comment, or a `%` line that is neither a key nor data.
    Comment,
    /// `%Key: value` (value trimmed).
    Key(&'a str, &'a str),
    /// `%` then a blank then text: a commented-out data row (secondary tables).
    CommentedData(&'a str),
    /// Anything not starting with `%` (trimmed).
    Data(&'a str),
}

fn classify(line: &str) -> Line<'_> {
    let trimmed = trim_blank(line);
    let Some(rest) = trimmed.strip_prefix('%') else {
        return if trimmed.is_empty() { Line::Comment } else { Line::Data(trimmed) };
    };
    match rest.as_bytes().first() {
        None | Some(b'%') => Line::Comment,
        Some(&c) if is_blank(c) => Line::CommentedData(trim_blank(rest)),
        Some(_) => {
            let (key, value) = match rest.split_once(':') {
                Some((key, value)) => (key, trim_blank(value)),
                None => (rest, ""),
            };
            if key.is_empty() || key.bytes().any(is_blank) { Line::Comment } else { Line::Key(key, value) }
        }
    }
}

/// A table between its `%TableStart` and `%TableEnd`.
struct OpenTable {
    /// 1-based number of the table in the file.
    number: usize,
    start_line: usize,
    table: CtfTable,
}

struct Parser<'p> {
    path: &'p str,
    header: Vec<(String, String)>,
    tables: Vec<CtfTable>,
    /// Keys since the last `%TableEnd` (or, before the first table, since the
    /// first `%TableType`), with their lines.
    pending: Vec<(String, String, usize)>,
    /// Whether a `%TableType` has been seen since the last table (or ever,
    /// before the first one): its line.
    declared_at: Option<usize>,
    open: Option<OpenTable>,
}

impl<'p> Parser<'p> {
    fn new(path: &'p str) -> Self {
        Parser { path, header: Vec::new(), tables: Vec::new(), pending: Vec::new(), declared_at: None, open: None }
    }

    fn syntax(&self, line: usize, message: String) -> CtfError {
        CtfError::Syntax { path: self.path.to_string(), line, message }
    }

    fn run(mut self, text: &str) -> Result<CtfFile, CtfError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut seen_first = false;
        let mut cells: Vec<&str> = Vec::new();
        for (i, line) in (Lines { rest: text }).enumerate() {
            let n = i + 1;
            let kind = classify(line);
            if !seen_first {
                match kind {
                    Line::Comment => continue,
                    Line::Key(..) => seen_first = true,
                    Line::Data(_) | Line::CommentedData(_) => {
                        return Err(CtfError::NotCtf {
                            path: self.path.to_string(),
                            message: format!(
                                "line {n}: expected a `%Key: value` line (CTF files start with `%CTF:`), found `{}`",
                                shorten(line.trim())
                            ),
                        });
                    }
                }
            }
            match kind {
                Line::Comment => {}
                Line::Key(key, value) => self.key(n, key, value)?,
                Line::CommentedData(data) => {
                    if self.open.is_some() {
                        self.row(n, data, &mut cells)?;
                    }
                }
                Line::Data(data) => {
                    if self.open.is_some() {
                        self.row(n, data, &mut cells)?;
                    } else {
                        let where_ =
                            if self.tables.is_empty() { "before any %TableStart" } else { "after a %TableEnd" };
                        return Err(self.syntax(
                            n,
                            format!(
                                "data row outside a table ({where_}); expected `%Key: value`, `%%` comment or %TableStart, found `{}`",
                                shorten(data)
                            ),
                        ));
                    }
                }
            }
        }
        if !seen_first {
            let message = if text.trim().is_empty() { "the file is empty" } else { "no `%Key: value` line" };
            return Err(CtfError::NotCtf { path: self.path.to_string(), message: message.to_string() });
        }
        if let Some(open) = self.open.take() {
            return Err(CtfError::Unterminated {
                path: self.path.to_string(),
                table: open.number,
                table_type: open.table.table_type,
                start_line: open.start_line,
            });
        }
        if let Some(line) = self.declared_at {
            return Err(self.syntax(
                line,
                "table declared by this %TableType never starts: file ends without %TableStart".to_string(),
            ));
        }
        self.header.extend(self.pending.drain(..).map(|(k, v, _)| (k, v)));
        Ok(CtfFile { path: self.path.to_string(), header: self.header, tables: self.tables })
    }

    fn key(&mut self, n: usize, key: &str, value: &str) -> Result<(), CtfError> {
        if let Some(open) = &mut self.open {
            match key {
                "TableEnd" => {}
                "TableStart" | "TableType" => {
                    let message = format!(
                        "%{key} inside table {} ({}, started at line {}): expected %TableEnd first",
                        open.number, open.table.table_type, open.start_line
                    );
                    return Err(CtfError::Syntax { path: self.path.to_string(), line: n, message });
                }
                _ => {
                    open.table.keys.push((key.to_string(), value.to_string()));
                    return Ok(());
                }
            }
            return self.end_table(n);
        }
        match key {
            "TableStart" => self.start_table(n),
            "TableEnd" => Err(self.syntax(n, "%TableEnd without a matching %TableStart".to_string())),
            _ => {
                if key == "TableType" && self.declared_at.is_none() {
                    self.declared_at = Some(n);
                }
                if self.tables.is_empty() && self.declared_at.is_none() {
                    self.header.push((key.to_string(), value.to_string()));
                } else {
                    self.pending.push((key.to_string(), value.to_string(), n));
                }
                Ok(())
            }
        }
    }

    fn start_table(&mut self, n: usize) -> Result<(), CtfError> {
        let number = self.tables.len() + 1;
        let last = |name: &str| self.pending.iter().rev().find(|(k, _, _)| k == name).map(|(_, v, l)| (v.as_str(), *l));
        let Some((table_type, _)) = last("TableType") else {
            return Err(self.syntax(n, format!("%TableStart of table {number} without a %TableType before it")));
        };
        let table_type = table_type.to_string();
        let Some((names, names_line)) = last("TableColumnTypes") else {
            return Err(self.syntax(
                n,
                format!("%TableStart of table {number} ({table_type}) without %TableColumnTypes before it (the column names)"),
            ));
        };
        let columns: Vec<String> = names.split_ascii_whitespace().map(str::to_string).collect();
        if columns.is_empty() {
            return Err(
                self.syntax(names_line, format!("%TableColumnTypes of table {number} ({table_type}) names no column"))
            );
        }
        if let Some((count, line)) = last("TableColumns") {
            match count.parse::<usize>() {
                Ok(c) if c == columns.len() => {}
                Ok(c) => {
                    return Err(self.syntax(
                        line,
                        format!(
                            "%TableColumns says {c} but %TableColumnTypes (line {names_line}) names {} columns",
                            columns.len()
                        ),
                    ));
                }
                Err(_) => {
                    return Err(self.syntax(line, format!("%TableColumns: `{}` is not a column count", shorten(count))));
                }
            }
        }
        let declared_rows = match last("TableRows") {
            None => None,
            Some((count, line)) => match count.parse::<usize>() {
                Ok(r) => Some(r),
                Err(_) => return Err(self.syntax(line, format!("%TableRows: `{}` is not a row count", shorten(count)))),
            },
        };
        let keys = self.pending.drain(..).map(|(k, v, _)| (k, v)).collect();
        self.declared_at = None;
        let capacity = declared_rows.unwrap_or(0).min(100_000);
        self.open = Some(OpenTable {
            number,
            start_line: n,
            table: CtfTable {
                table_type,
                columns,
                declared_rows,
                keys,
                rows: Vec::with_capacity(capacity),
                first_line: n + 1,
            },
        });
        Ok(())
    }

    fn end_table(&mut self, n: usize) -> Result<(), CtfError> {
        let Some(open) = self.open.take() else {
            return Err(self.syntax(n, "%TableEnd without a matching %TableStart".to_string()));
        };
        if let Some(declared) = open.table.declared_rows
            && declared != open.table.rows.len()
        {
            return Err(CtfError::RowCount {
                path: self.path.to_string(),
                table: open.number,
                table_type: open.table.table_type,
                line: n,
                found: open.table.rows.len(),
                declared,
            });
        }
        self.tables.push(open.table);
        Ok(())
    }

    fn row<'a>(&mut self, n: usize, data: &'a str, cells: &mut Vec<&'a str>) -> Result<(), CtfError> {
        let Some(open) = &mut self.open else {
            return Ok(());
        };
        let table = &mut open.table;
        cells.clear();
        split_cells(data, cells);
        if cells.len() != table.columns.len() {
            return Err(CtfError::RowLength {
                path: self.path.to_string(),
                line: n,
                expected: table.columns.len(),
                columns: table.column_list(),
                found: cells.len(),
            });
        }
        let mut row = Vec::with_capacity(cells.len());
        for (j, tok) in cells.iter().enumerate() {
            match parse_cell(tok) {
                Some(v) => row.push(v),
                None => {
                    return Err(CtfError::NotANumber {
                        path: self.path.to_string(),
                        line: n,
                        column: table.columns[j].clone(),
                        text: shorten(tok),
                    });
                }
            }
        }
        if table.rows.is_empty() {
            table.first_line = n;
        }
        table.rows.push(row);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    const SEAB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/codar/radials/SEAB");
    const FIRST: &str = "RDLi_SEAB_2019_01_01_0000.ruv";

    fn seab_files() -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(SEAB)
            .expect("SEAB data directory")
            .map(|e| e.expect("dir entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "ruv"))
            .collect();
        files.sort();
        files
    }

    fn first_text() -> String {
        std::fs::read_to_string(Path::new(SEAB).join(FIRST)).expect("first SEAB file")
    }

    /// The 1-based line numbers of the LLUV table's data rows in `text`.
    fn lluv_data_lines(text: &str) -> Vec<usize> {
        let mut inside = false;
        let mut out = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if line.starts_with("%TableStart") {
                inside = out.is_empty();
            } else if line.starts_with("%TableEnd") {
                inside = false;
            } else if inside && !line.starts_with('%') && !line.trim().is_empty() {
                out.push(i + 1);
            }
        }
        out
    }

    /// `text` with cell `j` of line `line` replaced by `value`.
    fn set_cell(text: &str, line: usize, j: usize, value: &str) -> String {
        replace_line(text, line, |l| {
            let mut cells: Vec<&str> = l.split_whitespace().collect();
            cells[j] = value;
            cells.join("  ")
        })
    }

    fn replace_line(text: &str, line: usize, f: impl Fn(&str) -> String) -> String {
        text.lines().enumerate().map(|(i, l)| if i + 1 == line { f(l) } else { l.to_string() } + "\n").collect()
    }

    #[test]
    fn all_seab_files_parse() {
        let files = seab_files();
        assert_eq!(files.len(), 48);
        let t0 = 1_546_300_800.0;
        let start = std::time::Instant::now();
        for (k, path) in files.iter().enumerate() {
            let f = CtfFile::read(path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(f.tables.len(), 3, "{}", path.display());
            let types: Vec<&str> = f.tables.iter().map(|t| t.table_type.as_str()).collect();
            assert_eq!(types, ["LLUV RDL9", "rads rad1", "rcvr rcv3"]);
            let lluv = f.lluv_table().expect("LLUV table");
            assert_eq!(Some(lluv.rows.len()), lluv.declared_rows);
            assert_eq!(lluv.key_value("TableRows").and_then(|v| v.parse().ok()), Some(lluv.rows.len()));
            assert!(lluv.rows.len() > 500);
            assert_eq!(lluv.columns.len(), 18);
            assert!(lluv.rows.iter().all(|r| r.len() == 18));
            for t in &f.tables {
                assert_eq!(Some(t.rows.len()), t.declared_rows);
            }
            assert_eq!(f.timestamp_unix_s().unwrap(), t0 + 3600.0 * k as f64, "{}", path.display());
            assert_eq!(f.origin(), Some((40.3668167, -73.9735333)));
            assert_eq!(f.header_value("Site"), Some("SEAB \"\""));
            assert_eq!(f.header_value("FileType"), Some("LLUV rdls \"RadialMap\""));
            assert_eq!(f.header_value("End"), Some(""));
            assert!(f.header_value("TableType").is_none());
        }
        let elapsed = start.elapsed();
        assert!(elapsed.as_secs_f64() < 5.0, "parsing 48 files took {elapsed:?}");
    }

    #[test]
    fn structure_of_first_file() {
        let f = CtfFile::parse(&first_text(), FIRST).unwrap();
        assert_eq!(f.header.first().map(|(k, v)| (k.as_str(), v.as_str())), Some(("CTF", "1.00")));
        assert_eq!(f.header.last().map(|(k, _)| k.as_str()), Some("End"));
        // Trailer keys after the last table belong to the header.
        assert_eq!(f.header.iter().filter(|(k, _)| k == "ProcessingTool").count(), 5);
        let lluv = &f.tables[0];
        assert_eq!(lluv.first_line, 55);
        assert_eq!(lluv.rows.len(), 745);
        assert_eq!(lluv.keys.first().map(|(k, _)| k.as_str()), Some("TableType"));
        let rads = &f.tables[1];
        assert_eq!(rads.first_line, 810);
        assert_eq!(rads.rows.len(), 7);
        assert_eq!(rads.values("TIME").unwrap(), [-1800.0, -1200.0, -600.0, 0.0, 600.0, 1200.0, 1800.0]);
        assert_eq!(rads.key_value("TableType"), Some("rads rad1"));
        assert_eq!(rads.key_value("TableRows"), Some("7"));
        assert_eq!(rads.keys.len(), 4);
        assert_eq!(f.tables[2].values("TSEC").unwrap().len(), 13);
        assert_eq!(lluv.column("VELU"), Some(2));
        assert_eq!(lluv.column("velu"), None);
        assert!(lluv.values("NOPE").is_none());
    }

    #[test]
    fn samples_in_mps_and_flag_rule() {
        let f = CtfFile::parse(&first_text(), FIRST).unwrap();
        let all = f.samples(0).unwrap();
        assert_eq!(all.len(), 745);
        let s = all[0];
        assert_eq!((s.lon_deg, s.lat_deg), (-73.9722911, 40.4212075));
        assert!((s.u_mps - -0.0006).abs() < 1e-12, "{}", s.u_mps);
        assert!((s.v_mps - -0.03421).abs() < 1e-12, "{}", s.v_mps);
        assert_eq!(s.t_unix_s, 1_546_300_800.0);
        // That first row has VFLG 128 (invalid location): dropped by default.
        let kept = f.samples(DEFAULT_REJECT_FLAGS).unwrap();
        assert!(kept.len() < all.len());
        assert_eq!(f.samples(VFLG_INVALID_LOCATION).unwrap(), kept);
        let flags = f.lluv_table().unwrap().values("VFLG").unwrap();
        assert_eq!(kept.len(), flags.iter().filter(|&&v| v == 0.0).count());

        let (mut rows, mut n_kept, mut n128) = (0, 0, 0);
        let mut values = std::collections::BTreeMap::new();
        for path in seab_files() {
            let f = CtfFile::read(&path).unwrap();
            let lluv = f.lluv_table().unwrap();
            rows += lluv.rows.len();
            for v in lluv.values("VFLG").unwrap() {
                *values.entry(v as i64).or_insert(0usize) += 1;
                n128 += usize::from(v == 128.0);
            }
            let all = f.samples(0).unwrap();
            assert_eq!(all.len(), lluv.rows.len());
            assert!(all.iter().all(|s| s.u_mps.abs() < 2.0 && s.v_mps.abs() < 2.0));
            n_kept += f.samples(DEFAULT_REJECT_FLAGS).unwrap().len();
        }
        println!("SEAB: {rows} LLUV rows, VFLG values {values:?}, {n_kept} kept with DEFAULT_REJECT_FLAGS");
        assert_eq!(values.keys().copied().collect::<Vec<_>>(), [0, 128]);
        assert_eq!(n_kept + n128, rows);
    }

    #[test]
    fn nan_cells_are_read_and_dropped() {
        let text = first_text();
        let line = lluv_data_lines(&text)[0];
        let bad = set_cell(&text, line, 3, "NaN");
        let f = CtfFile::parse(&bad, FIRST).unwrap();
        assert!(f.tables[0].rows[0][3].is_nan());
        assert_eq!(f.samples(0).unwrap().len(), 744);
    }

    #[test]
    fn impossible_positions_and_speeds_are_errors() {
        let text = first_text();
        let line = lluv_data_lines(&text)[4];
        let fast = CtfFile::parse(&set_cell(&text, line, 2, "1e30"), FIRST).unwrap();
        let msg = fast.samples(0).unwrap_err().to_string();
        assert!(msg.starts_with(FIRST) && msg.contains("data row 5, column VELU: 1e28 m/s"), "{msg}");
        assert!(msg.contains("at most 10 m/s"), "{msg}");
        let north = CtfFile::parse(&set_cell(&text, line, 1, "95"), FIRST).unwrap();
        let msg = north.samples(0).unwrap_err().to_string();
        assert!(msg.contains("data row 5, column LATD: latitude 95 is outside [-90, 90]"), "{msg}");
    }

    #[test]
    fn truncated_table_is_an_error() {
        let text = first_text();
        let cut = lluv_data_lines(&text)[400];
        let truncated: String = text.lines().take(cut - 1).map(|l| format!("{l}\n")).collect();
        let e = CtfFile::parse(&truncated, FIRST).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with(FIRST), "{msg}");
        assert!(msg.contains("file ends inside table 1 (LLUV RDL9, started at line 52"), "{msg}");
        assert!(msg.contains("no %TableEnd"), "{msg}");
    }

    #[test]
    fn deleted_row_is_an_error() {
        let text = first_text();
        let del = lluv_data_lines(&text)[10];
        let short: String =
            text.lines().enumerate().filter(|(i, _)| i + 1 != del).map(|(_, l)| format!("{l}\n")).collect();
        let msg = CtfFile::parse(&short, FIRST).unwrap_err().to_string();
        assert!(msg.starts_with(FIRST), "{msg}");
        assert!(msg.contains("table 1 (LLUV RDL9) ends at line 799 with 744 rows but %TableRows says 745"), "{msg}");
    }

    #[test]
    fn renamed_column_is_an_error_in_samples() {
        let text = first_text().replacen(" VELU ", " XXXX ", 1);
        let f = CtfFile::parse(&text, FIRST).unwrap();
        let msg = f.samples(DEFAULT_REJECT_FLAGS).unwrap_err().to_string();
        assert!(msg.starts_with(FIRST), "{msg}");
        assert!(msg.contains("column VELU not found in table LLUV RDL9 (columns: LOND LATD XXXX VELV"), "{msg}");
    }

    #[test]
    fn non_number_is_an_error_with_line_and_column() {
        let text = first_text();
        let line = lluv_data_lines(&text)[5];
        assert_eq!(line, 60);
        let bad = set_cell(&text, line, 3, "abc");
        let msg = CtfFile::parse(&bad, FIRST).unwrap_err().to_string();
        assert_eq!(msg, format!("{FIRST}: line 60, column VELV: `abc` is not a number"));
        let inf = set_cell(&text, line, 4, "inf");
        let msg = CtfFile::parse(&inf, FIRST).unwrap_err().to_string();
        assert!(msg.contains("line 60, column VFLG: `inf` is not a number"), "{msg}");
    }

    #[test]
    fn missing_cell_is_an_error_with_line() {
        let text = first_text();
        let line = lluv_data_lines(&text)[2];
        let bad = replace_line(&text, line, |l| {
            let cells: Vec<&str> = l.split_whitespace().collect();
            cells[..17].join("  ")
        });
        let msg = CtfFile::parse(&bad, FIRST).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{FIRST}: line {line}: expected 18 numbers (columns LOND LATD")), "{msg}");
        assert!(msg.ends_with("HEAD SPRC), found 17"), "{msg}");
        // Same in a commented-out secondary table row.
        let bad = replace_line(&text, 813, |l| l.trim_end().rsplit_once(' ').unwrap().0.to_string());
        let msg = CtfFile::parse(&bad, FIRST).unwrap_err().to_string();
        assert!(msg.contains("line 813: expected 31 numbers"), "{msg}");
    }

    #[test]
    fn time_zone_offset_and_line_endings() {
        let text = first_text().replace("%TimeZone: \"UTC\" +0.000 0", "%TimeZone: \"EST\" -5.000 0");
        let f = CtfFile::parse(&text, FIRST).unwrap();
        assert_eq!(f.timestamp_unix_s().unwrap(), 1_546_300_800.0 + 5.0 * 3600.0);
        let crlf = first_text().replace('\n', "\r\n");
        let cr = first_text().replace('\n', "\r");
        let lf = CtfFile::parse(&first_text(), FIRST).unwrap();
        assert_eq!(CtfFile::parse(&crlf, FIRST).unwrap(), lf);
        assert_eq!(CtfFile::parse(&cr, FIRST).unwrap(), lf);
        let bad = first_text().replace("%TimeStamp: 2019 01 01  00 00 00", "%TimeStamp: 2019 13 01  00 00 00");
        let msg = CtfFile::parse(&bad, FIRST).unwrap().timestamp_unix_s().unwrap_err().to_string();
        assert!(msg.contains("%TimeStamp: `2019 13 01  00 00 00` is not a date"), "{msg}");
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let cases: Vec<String> = vec![
            String::new(),
            "\n\n  \n".to_string(),
            "\u{0}\u{1}\u{7f}garbage\u{fffd}\n%%".to_string(),
            "%CTF: 1.00\n%TableType: LLUV X\n%TableRows: 1\n%TableStart:\n1 2 3\n%TableEnd:\n".to_string(),
            "%CTF: 1.00\n1 2 3\n".to_string(),
            "%CTF: 1.00\n%TableType: LLUV X\n%TableColumnTypes: A B\n".to_string(),
            "%CTF: 1.00\n%TableEnd:\n".to_string(),
            "%CTF: 1.00\n%TableType: T\n%TableColumnTypes: A B\n%TableStart:\n1 2\n%TableType: U\n".to_string(),
            "%CTF: 1.00\n%TableType: T\n%TableColumns: 3\n%TableColumnTypes: A B\n%TableStart:\n".to_string(),
            "%CTF: 1.00\n%TableType: T\n%TableColumnTypes: A B\n%TableRows: x\n%TableStart:\n".to_string(),
        ];
        for text in &cases {
            let e = CtfFile::parse(text, "g.ruv").unwrap_err();
            assert!(e.to_string().starts_with("g.ruv: "), "{e}");
        }
        assert!(CtfFile::parse("", "g.ruv").unwrap_err().to_string().contains("empty"));
        let msg = CtfFile::parse(&cases[3], "g.ruv").unwrap_err().to_string();
        assert!(msg.contains("without %TableColumnTypes"), "{msg}");

        // Every prefix of a real file, and some byte mangling, must not panic.
        let text = first_text();
        for cut in (0..text.len()).step_by(331) {
            if text.is_char_boundary(cut) {
                let _ = CtfFile::parse(&text[..cut], FIRST).map(|f| (f.samples(0), f.timestamp_unix_s(), f.origin()));
            }
        }
        let mut bytes = text.into_bytes();
        for i in (0..bytes.len()).step_by(131) {
            bytes[i] = bytes[i].wrapping_mul(31).wrapping_add(7);
        }
        let mangled = String::from_utf8_lossy(&bytes);
        let _ = CtfFile::parse(&mangled, FIRST).map(|f| (f.samples(0), f.timestamp_unix_s(), f.origin()));

        // A header-only file parses, but has no LLUV table.
        let f = CtfFile::parse("%CTF: 1.00\n%TimeStamp: 2019 01 01 00 00 00\n", "h.ruv").unwrap();
        let msg = f.samples(DEFAULT_REJECT_FLAGS).unwrap_err().to_string();
        assert_eq!(msg, "h.ruv: no LLUV table (tables: none)");
        assert_eq!(f.timestamp_unix_s().unwrap(), 1_546_300_800.0);
        assert_eq!(f.origin(), None);
    }

    #[test]
    fn read_missing_file_names_it() {
        let msg = CtfFile::read(Path::new("/nonexistent/RDLi_X.ruv")).unwrap_err().to_string();
        assert!(msg.starts_with("/nonexistent/RDLi_X.ruv: cannot read file"), "{msg}");
    }

    #[test]
    fn bad_flag_is_an_error() {
        let text = first_text();
        let line = lluv_data_lines(&text)[0];
        let bad = set_cell(&text, line, 4, "-1");
        let msg = CtfFile::parse(&bad, FIRST).unwrap().samples(0).unwrap_err().to_string();
        assert!(msg.contains("data row 1: VFLG value -1"), "{msg}");
    }
}
