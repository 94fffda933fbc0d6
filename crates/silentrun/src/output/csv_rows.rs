//! The rows of every CSV file silentrun writes, as serde records read and
//! written by the `csv` crate (trajectories.csv, the long one, written by its
//! [`CsvRow`] to the same bytes). Numbers are written at a fixed precision per
//! column (positions to the millimetre, E_tot to 7 significant digits), so
//! files are short, diff cleanly and read back to the same text.
//!
//! Column meanings and units are in the README ("Output files"); they are
//! enough to recompute exposure, power and detections independently
//! (`scripts/verify_metrics.py`).

use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// How one column writes its numbers (`serialize_with` helpers).
pub(crate) mod num {
    use super::*;

    use crate::output::number_text::{self, NumberText};

    /// What a serializer returns.
    type Out<S> = std::result::Result<<S as Serializer>::Ok, <S as Serializer>::Error>;

    /// Serializes a number's text (formatted on the stack: a row of trajectories.csv has 21
    /// numbers, and a heap string for each would double the writer's time).
    fn text<S: Serializer>(s: S, t: NumberText) -> Out<S> {
        s.serialize_str(t.as_str())
    }

    /// The shortest text that reads back to the same number (`0`, `21600`, `0.03`).
    pub fn plain<S: Serializer>(v: &f64, s: S) -> Out<S> {
        text(s, number_text::plain(*v))
    }
    /// Three decimals.
    pub fn fixed3<S: Serializer>(v: &f64, s: S) -> Out<S> {
        text(s, number_text::fixed(*v, 3))
    }
    /// Four decimals.
    pub fn fixed4<S: Serializer>(v: &f64, s: S) -> Out<S> {
        text(s, number_text::fixed(*v, 4))
    }
    /// Five decimals.
    pub fn fixed5<S: Serializer>(v: &f64, s: S) -> Out<S> {
        text(s, number_text::fixed(*v, 5))
    }
    /// Seven significant digits, scientific.
    pub fn sci6<S: Serializer>(v: &f64, s: S) -> Out<S> {
        text(s, number_text::scientific(*v, 6))
    }
    /// An optional value written by `f`: empty when absent.
    fn opt<S: Serializer>(v: &Option<f64>, s: S, f: fn(&f64, S) -> Out<S>) -> Out<S> {
        match v {
            Some(x) => f(x, s),
            None => s.serialize_none(),
        }
    }
    /// Optional, one decimal.
    pub fn opt_fixed1<S: Serializer>(v: &Option<f64>, s: S) -> Out<S> {
        opt(v, s, |x, s| text(s, number_text::fixed(*x, 1)))
    }
    /// Optional, three decimals.
    pub fn opt_fixed3<S: Serializer>(v: &Option<f64>, s: S) -> Out<S> {
        opt(v, s, fixed3)
    }
    /// Optional, four decimals.
    pub fn opt_fixed4<S: Serializer>(v: &Option<f64>, s: S) -> Out<S> {
        opt(v, s, fixed4)
    }
    /// Optional, eight decimals (degrees: 1.1 mm).
    pub fn opt_fixed8<S: Serializer>(v: &Option<f64>, s: S) -> Out<S> {
        opt(v, s, |x, s| text(s, number_text::fixed(*x, 8)))
    }
    /// Optional, scientific.
    pub fn opt_sci6<S: Serializer>(v: &Option<f64>, s: S) -> Out<S> {
        opt(v, s, sci6)
    }
    /// A flag as `0` or `1`.
    pub fn bit<S: Serializer>(v: &bool, s: S) -> Out<S> {
        s.serialize_str(if *v { "1" } else { "0" })
    }
    /// Reads a flag written as `0` or `1`.
    pub fn read_bit<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<bool, D::Error> {
        match <&str>::deserialize(d)? {
            "0" => Ok(false),
            "1" => Ok(true),
            other => Err(serde::de::Error::custom(format!("`{other}` is not 0 or 1"))),
        }
    }
}

/// One row of trajectories.csv: vehicle `vehicle` at t_k (the velocity is
/// that of the step to t_{k+1}; zero on a vehicle's last row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TrajectoryRecord {
    /// t_k, s.
    #[serde(serialize_with = "num::plain")]
    pub t_s: f64,
    /// Vehicle index.
    pub vehicle: usize,
    /// Position east, m.
    #[serde(serialize_with = "num::fixed3")]
    pub x_m: f64,
    /// Position north, m.
    #[serde(serialize_with = "num::fixed3")]
    pub y_m: f64,
    /// Longitude, degrees east (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lon_deg: Option<f64>,
    /// Latitude, degrees north (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lat_deg: Option<f64>,
    /// Course over ground, degrees clockwise from north.
    #[serde(serialize_with = "num::fixed3")]
    pub course_deg: f64,
    /// Speed over ground over [t_k, t_{k+1}], m/s.
    #[serde(serialize_with = "num::fixed4")]
    pub ground_speed_mps: f64,
    /// Ground velocity east, m/s.
    #[serde(serialize_with = "num::fixed5")]
    pub vx_mps: f64,
    /// Ground velocity north, m/s.
    #[serde(serialize_with = "num::fixed5")]
    pub vy_mps: f64,
    /// Current east at (q_k, t_k), m/s.
    #[serde(serialize_with = "num::fixed5")]
    pub current_u_mps: f64,
    /// Current north, m/s.
    #[serde(serialize_with = "num::fixed5")]
    pub current_v_mps: f64,
    /// Noise-free E_tot(q_k, t_k), the sensors' energy units.
    #[serde(serialize_with = "num::sci6")]
    pub e_tot: f64,
    /// E_tot + noise as measured (empty on a vehicle's last row).
    #[serde(serialize_with = "num::opt_sci6")]
    pub e_noisy: Option<f64>,
    /// 1 on the vehicle's detection.
    #[serde(serialize_with = "num::bit", deserialize_with = "num::read_bit")]
    pub detection: bool,
    /// 1 while a random-walk escape steers.
    #[serde(serialize_with = "num::bit", deserialize_with = "num::read_bit")]
    pub escaping: bool,
    /// Obstacles known at t_k.
    pub known_obstacles: usize,
    /// 1 when a step follows (0 on the vehicle's last row).
    #[serde(serialize_with = "num::bit", deserialize_with = "num::read_bit")]
    pub moving: bool,
    /// Propeller speed, rpm (dynamic models).
    #[serde(serialize_with = "num::opt_fixed1")]
    pub rpm: Option<f64>,
    /// Rudder angle, degrees (dynamic models).
    #[serde(serialize_with = "num::opt_fixed3")]
    pub rudder_deg: Option<f64>,
    /// Surge through the water, m/s (dynamic models).
    #[serde(serialize_with = "num::opt_fixed4")]
    pub u_mps: Option<f64>,
    /// Sway through the water, m/s (dynamic models).
    #[serde(serialize_with = "num::opt_fixed4")]
    pub v_mps: Option<f64>,
    /// Yaw rate, degrees per second (dynamic models).
    #[serde(serialize_with = "num::opt_fixed3")]
    pub r_deg_s: Option<f64>,
}

impl TrajectoryRecord {
    /// The record as trajectories.csv reads it back: every number replaced by
    /// the value of its text at its column's precision (what
    /// `from_csv(&to_csv(..))` gives, without writing and parsing the text).
    pub fn at_file_precision(&self) -> Self {
        use super::number_text::{fixed_value, scientific_value};
        let opt = |v: Option<f64>, d: u32| v.map(|x| fixed_value(x, d));
        Self {
            // `plain` is the shortest text that reads back to the same number.
            t_s: self.t_s,
            vehicle: self.vehicle,
            x_m: fixed_value(self.x_m, 3),
            y_m: fixed_value(self.y_m, 3),
            lon_deg: opt(self.lon_deg, 8),
            lat_deg: opt(self.lat_deg, 8),
            course_deg: fixed_value(self.course_deg, 3),
            ground_speed_mps: fixed_value(self.ground_speed_mps, 4),
            vx_mps: fixed_value(self.vx_mps, 5),
            vy_mps: fixed_value(self.vy_mps, 5),
            current_u_mps: fixed_value(self.current_u_mps, 5),
            current_v_mps: fixed_value(self.current_v_mps, 5),
            e_tot: scientific_value(self.e_tot, 6),
            e_noisy: self.e_noisy.map(|x| scientific_value(x, 6)),
            detection: self.detection,
            escaping: self.escaping,
            known_obstacles: self.known_obstacles,
            moving: self.moving,
            rpm: opt(self.rpm, 1),
            rudder_deg: opt(self.rudder_deg, 3),
            u_mps: opt(self.u_mps, 4),
            v_mps: opt(self.v_mps, 4),
            r_deg_s: opt(self.r_deg_s, 3),
        }
    }
}

/// The header of trajectories.csv.
pub const TRAJECTORY_HEADER: &str = "t_s,vehicle,x_m,y_m,lon_deg,lat_deg,course_deg,ground_speed_mps,vx_mps,vy_mps,current_u_mps,current_v_mps,e_tot,e_noisy,detection,escaping,known_obstacles,moving,rpm,rudder_deg,u_mps,v_mps,r_deg_s";

/// One row of sensors.csv: a waypoint of sensor `sensor` with its model;
/// the trajectory over [t0, tf] is the linear interpolation of its waypoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SensorRecord {
    /// Sensor index.
    pub sensor: usize,
    /// K, energy units · km^α (the paper's kilometre convention).
    #[serde(serialize_with = "num::plain")]
    pub k: f64,
    /// α.
    #[serde(serialize_with = "num::plain")]
    pub alpha: f64,
    /// σ of the sensor's noise, energy units.
    #[serde(serialize_with = "num::plain")]
    pub noise_sigma: f64,
    /// Waypoint time, s.
    #[serde(serialize_with = "num::plain")]
    pub t_s: f64,
    /// Position east, m.
    #[serde(serialize_with = "num::fixed3")]
    pub x_m: f64,
    /// Position north, m.
    #[serde(serialize_with = "num::fixed3")]
    pub y_m: f64,
    /// Longitude, degrees east (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lon_deg: Option<f64>,
    /// Latitude, degrees north (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lat_deg: Option<f64>,
}

/// The header of sensors.csv.
pub const SENSOR_HEADER: &str = "sensor,k,alpha,noise_sigma,t_s,x_m,y_m,lon_deg,lat_deg";

/// One row of obstacles.csv: a vertex of an obstacle, counter-clockwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ObstacleRecord {
    /// Obstacle index.
    pub obstacle: usize,
    /// Vertex index.
    pub vertex: usize,
    /// East, m.
    #[serde(serialize_with = "num::fixed3")]
    pub x_m: f64,
    /// North, m.
    #[serde(serialize_with = "num::fixed3")]
    pub y_m: f64,
    /// Longitude, degrees east (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lon_deg: Option<f64>,
    /// Latitude, degrees north (WGS84; empty when S is not placed on the Earth).
    #[serde(serialize_with = "num::opt_fixed8")]
    pub lat_deg: Option<f64>,
}

/// The header of obstacles.csv.
pub const OBSTACLE_HEADER: &str = "obstacle,vertex,x_m,y_m,lon_deg,lat_deg";

/// One point of an optimal path (optimal_paths.csv).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct OptimalPathRecord {
    /// Vehicle index.
    pub vehicle: usize,
    /// Time, s.
    #[serde(serialize_with = "num::plain")]
    pub t_s: f64,
    /// East, m.
    #[serde(serialize_with = "num::fixed3")]
    pub x_m: f64,
    /// North, m.
    #[serde(serialize_with = "num::fixed3")]
    pub y_m: f64,
}

/// One point of a breach-analysis path (breach_paths.csv).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BreachPathRecord {
    /// `least-exposure` or `maximal-breach`.
    pub path: String,
    /// East, m.
    #[serde(serialize_with = "num::fixed3")]
    pub x_m: f64,
    /// North, m.
    #[serde(serialize_with = "num::fixed3")]
    pub y_m: f64,
}

/// One row of sweep.csv: one strategy at one point of a weight sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SweepRecord {
    /// The point's parameters, `path=value` joined by `;`.
    pub point: String,
    /// The strategy.
    pub strategy: String,
    /// Fraction of vehicles that reached their goal.
    pub arrival_rate: f64,
    /// Mean exposure per arrived vehicle, E·m (empty: none arrived).
    pub exposure_arrived_e_m: Option<f64>,
    /// Mean power per arrived vehicle, m²/s.
    pub power_arrived_m2_per_s: Option<f64>,
    /// Detected vehicles per run.
    pub detections_per_run: f64,
    /// Exposure ratio to minimum energy over the vehicles both brought to their goal.
    pub exposure_ratio: Option<f64>,
    /// Detection ratio to minimum energy over those vehicles.
    pub detection_ratio: Option<f64>,
    /// Power ratio to minimum energy over those vehicles.
    pub power_ratio: Option<f64>,
    /// 1 when the point is on the first strategy's Pareto front (that strategy's rows only).
    #[serde(serialize_with = "num::bit", deserialize_with = "num::read_bit")]
    pub pareto: bool,
}

/// A row that writes its own line of CSV: the bytes [`to_csv`] gives for
/// it, without serde and the csv crate's per-byte quoting scan. Only for rows
/// of numbers and flags, whose text never needs quoting (digits, `.`, `-`,
/// `e`, `inf`, `NaN`): for those the csv crate's work per field (dispatch,
/// scan, copy) cost as much as formatting the number.
pub trait CsvRow: Sync {
    /// The header line's fields, comma-separated (the serde field names).
    const HEADER: &'static str;
    /// Appends the row's fields and its `\n`.
    fn write_row(&self, out: &mut Vec<u8>);
}

impl CsvRow for TrajectoryRecord {
    const HEADER: &'static str = TRAJECTORY_HEADER;

    fn write_row(&self, out: &mut Vec<u8>) {
        use crate::output::number_text::{fixed_into, plain, scientific_into};
        // Each field followed by its separator; the columns and their precisions are the
        // `serialize_with` of the struct's fields (a test holds the two to the same bytes).
        let fixed = |out: &mut Vec<u8>, v: f64, d: u32| {
            fixed_into(out, v, d);
            out.push(b',');
        };
        let opt = |out: &mut Vec<u8>, v: Option<f64>, d: u32| {
            if let Some(v) = v {
                fixed_into(out, v, d);
            }
            out.push(b',');
        };
        let sci = |out: &mut Vec<u8>, v: Option<f64>| {
            if let Some(v) = v {
                scientific_into(out, v, 6);
            }
            out.push(b',');
        };
        let int = |out: &mut Vec<u8>, n: usize| {
            out.extend_from_slice(itoa::Buffer::new().format(n).as_bytes());
            out.push(b',');
        };
        let bit = |out: &mut Vec<u8>, b: bool| out.extend_from_slice(if b { b"1," } else { b"0," });
        let r = self;
        out.extend_from_slice(plain(r.t_s).as_bytes());
        out.push(b',');
        int(out, r.vehicle);
        fixed(out, r.x_m, 3);
        fixed(out, r.y_m, 3);
        opt(out, r.lon_deg, 8);
        opt(out, r.lat_deg, 8);
        fixed(out, r.course_deg, 3);
        fixed(out, r.ground_speed_mps, 4);
        fixed(out, r.vx_mps, 5);
        fixed(out, r.vy_mps, 5);
        fixed(out, r.current_u_mps, 5);
        fixed(out, r.current_v_mps, 5);
        sci(out, Some(r.e_tot));
        sci(out, r.e_noisy);
        bit(out, r.detection);
        bit(out, r.escaping);
        int(out, r.known_obstacles);
        bit(out, r.moving);
        opt(out, r.rpm, 1);
        opt(out, r.rudder_deg, 3);
        opt(out, r.u_mps, 4);
        opt(out, r.v_mps, 4);
        opt(out, r.r_deg_s, 3);
        // The last field ends the line.
        if let Some(last) = out.last_mut() {
            *last = b'\n';
        }
    }
}

/// Rows per chunk that [`write_csv`] formats on one thread.
const CSV_CHUNK_ROWS: usize = 2048;
/// Chunks [`write_csv`] formats at once: the text held in memory stays near
/// 16 × 2048 rows (≈ 4 MB of a run's trajectories), however long the file.
const CSV_BATCH_CHUNKS: usize = 16;

/// Writes `rows` as CSV (header first) to `out`: the same bytes as
/// [`to_csv`] without the text whole in memory (a run's trajectories are
/// ~10 MB; building them first cost page faults and a copy). Chunks of rows
/// are formatted in parallel and written in order — the trajectories are
/// the longest file of a run and were its slowest step on one thread.
pub fn write_csv<T: CsvRow>(out: &mut dyn std::io::Write, rows: &[T]) -> std::io::Result<()> {
    let format = |first: bool, chunk: &[T]| -> Vec<u8> {
        let mut text = Vec::with_capacity(chunk.len() * 160 + T::HEADER.len() + 1);
        // As the csv writer: the header before the first record (none for no rows).
        if first {
            text.extend_from_slice(T::HEADER.as_bytes());
            text.push(b'\n');
        }
        for r in chunk {
            r.write_row(&mut text);
        }
        text
    };
    for (b, batch) in rows.chunks(CSV_CHUNK_ROWS * CSV_BATCH_CHUNKS).enumerate() {
        let texts: Vec<Vec<u8>> =
            batch.par_chunks(CSV_CHUNK_ROWS).enumerate().map(|(c, chunk)| format(b == 0 && c == 0, chunk)).collect();
        for text in texts {
            out.write_all(&text)?;
        }
    }
    out.flush()
}

/// The rows' lines of CSV text, without the header: a piece of what
/// [`write_csv`] writes, for [`write_csv_lines`] to write later (a run's
/// trajectories are formatted beside the simulation, on the core it leaves).
pub fn csv_lines<T: CsvRow>(rows: &[T]) -> Vec<u8> {
    let mut text = Vec::with_capacity(rows.len() * 160);
    for r in rows {
        r.write_row(&mut text);
    }
    text
}

/// Writes the pieces of [`csv_lines`] in order, the header of `T` first
/// when there is any row: the bytes [`write_csv`] writes of those rows.
pub fn write_csv_lines<T: CsvRow>(out: &mut dyn std::io::Write, pieces: &[Vec<u8>]) -> std::io::Result<()> {
    if pieces.iter().any(|p| !p.is_empty()) {
        out.write_all(T::HEADER.as_bytes())?;
        out.write_all(b"\n")?;
        for piece in pieces {
            out.write_all(piece)?;
        }
    }
    out.flush()
}

/// The rows as CSV text, header first.
pub fn to_csv<T: Serialize>(rows: &[T]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::with_capacity(rows.len() * 96 + 256));
    for r in rows {
        w.serialize(r).expect("a record of numbers and names always serialises");
    }
    let bytes = w.into_inner().expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("the records are UTF-8")
}

/// Reads the rows of `text` (with the header `header`); `file` names it in
/// errors, which give the line, the column and the value.
pub fn from_csv<T: DeserializeOwned>(text: &str, header: &str, file: &str) -> Result<Vec<T>> {
    let err = |message: String| Error::Data { file: file.to_string(), message };
    let mut r = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let found = r.headers().map_err(|e| err(format!("line 1: {e}")))?.iter().collect::<Vec<_>>().join(",");
    if found != header {
        return Err(err(format!(
            "line 1: the header is `{found}`, expected `{header}` (a file of this version of silentrun)"
        )));
    }
    let columns: Vec<&str> = header.split(',').collect();
    let mut out = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match r.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line());
                return Err(match e.kind() {
                    csv::ErrorKind::UnequalLengths { len, .. } => {
                        err(format!("line {line}: {len} cells, expected {}", columns.len()))
                    }
                    _ => err(format!("line {line}: {e}")),
                });
            }
        }
        let line = record.position().map_or(0, |p| p.line());
        if record.iter().all(str::is_empty) {
            continue;
        }
        let row: T = record.deserialize(None).map_err(|e| {
            let (col, what) = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => (err.field().map(|f| f as usize), err.to_string()),
                _ => (None, e.to_string()),
            };
            match col {
                Some(c) => {
                    let name = columns.get(c).copied().unwrap_or("?");
                    let value = record.get(c).unwrap_or("");
                    err(format!(
                        "line {line}, column `{name}`: `{value}` is not a number or flag of that column ({what})"
                    ))
                }
                None => err(format!("line {line}: {what}")),
            }
        })?;
        out.push(row);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Trajectory rows of every kind: dynamic and kinematic, on the Earth and
    /// not, energies over 24 decades, negative noisy ones, flags and counts.
    fn random_records(n: usize, seed: u64) -> Vec<TrajectoryRecord> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut x = |scale: f64| rng.random_range(-scale..scale);
        (0..n)
            .map(|k| {
                let dynamic = k % 2 == 0;
                let tel = |v: f64| dynamic.then_some(v);
                TrajectoryRecord {
                    t_s: (k / 5) as f64 * 12.5,
                    vehicle: k % 5,
                    x_m: x(1e5),
                    y_m: x(1e5),
                    lon_deg: (k % 3 != 0).then(|| -73.0 + x(1.0)),
                    lat_deg: (k % 3 != 0).then(|| 39.0 + x(1.0)),
                    course_deg: x(360.0).abs(),
                    ground_speed_mps: x(3.0).abs(),
                    vx_mps: x(3.0),
                    vy_mps: x(3.0),
                    current_u_mps: x(0.5),
                    current_v_mps: x(0.5),
                    e_tot: 10f64.powf(x(12.0)),
                    e_noisy: (k % 7 != 0).then(|| 10f64.powf(x(12.0)) * x(1.0).signum()),
                    detection: k % 11 == 0,
                    escaping: k % 13 == 0,
                    known_obstacles: k % 4 + (k % 3) * 1000,
                    moving: k % 17 != 0,
                    rpm: tel(x(1600.0)),
                    rudder_deg: tel(x(15.0)),
                    u_mps: tel(x(2.5)),
                    v_mps: tel(x(0.5)),
                    r_deg_s: tel(x(10.0)),
                }
            })
            .collect()
    }

    /// The direct row writer gives the csv crate's bytes for the same records
    /// (serde's `serialize_with` columns), also for values std formats itself
    /// (non-finite, huge, subnormal, −0).
    #[test]
    fn write_row_is_the_csv_crates_text() {
        let mut rows = random_records(5000, 11);
        let odd = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e-310, -0.0, 0.5, 2.5e-7, 123456.0];
        for (i, &v) in odd.iter().enumerate() {
            let r = &mut rows[i];
            (r.t_s, r.x_m, r.course_deg, r.e_tot, r.e_noisy, r.lon_deg, r.rpm) =
                (v, v, v, v, Some(v), Some(v), Some(v));
        }
        let mut direct = TRAJECTORY_HEADER.as_bytes().to_vec();
        direct.push(b'\n');
        for r in &rows {
            r.write_row(&mut direct);
        }
        assert_eq!(String::from_utf8(direct).unwrap(), to_csv(&rows));
    }

    /// The parallel chunked writer gives `to_csv`'s bytes at every size around
    /// its chunk and batch boundaries, whatever the thread count.
    #[test]
    fn write_csv_is_to_csv_in_chunks() {
        let big = CSV_CHUNK_ROWS * CSV_BATCH_CHUNKS;
        let rows = random_records(big * 2 + 3, 5);
        for n in [0, 1, CSV_CHUNK_ROWS - 1, CSV_CHUNK_ROWS, CSV_CHUNK_ROWS + 1, big, big + 1, rows.len()] {
            let expected = to_csv(&rows[..n]);
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut out = Vec::new();
                pool.install(|| write_csv(&mut out, &rows[..n])).unwrap();
                assert_eq!(String::from_utf8(out).unwrap(), expected, "{n} rows, {threads} threads");
            }
            // The same rows formatted in uneven pieces beforehand (and empty ones among them).
            let pieces: Vec<Vec<u8>> =
                [0, n / 3, n / 3, n / 2, n].windows(2).map(|w| csv_lines(&rows[w[0]..w[1]])).collect();
            let mut out = Vec::new();
            write_csv_lines::<TrajectoryRecord>(&mut out, &pieces).unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), expected, "{n} rows in pieces");
        }
    }

    /// `at_file_precision` is what writing and reading the file gives, for rows of every kind.
    #[test]
    fn file_precision_is_what_the_file_reads_back() {
        let rows = random_records(5000, 3);
        let back: Vec<TrajectoryRecord> = from_csv(&to_csv(&rows), TRAJECTORY_HEADER, "t.csv").unwrap();
        let rounded: Vec<TrajectoryRecord> = rows.iter().map(TrajectoryRecord::at_file_precision).collect();
        assert_eq!(rounded, back);
    }
}
