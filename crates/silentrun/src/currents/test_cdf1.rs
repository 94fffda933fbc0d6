//! Test support: a minimal writer of NetCDF-3 classic (CDF-1) files, so that
//! tests can build small hostile files without a NetCDF library. Only what
//! the tests need: dimensions (one of them may be the record dimension),
//! text and double attributes, and double variables. Shared by the library's
//! unit tests and the CLI's integration tests (included by `#[path]`).
#![allow(dead_code)]

/// An attribute value.
pub enum Att {
    /// NC_CHAR.
    Text(&'static str),
    /// NC_DOUBLE.
    Doubles(Vec<f64>),
}

/// A variable: name, dimension names, attributes, values (row-major).
pub struct Var {
    /// Name.
    pub name: &'static str,
    /// Dimension names, in order.
    pub dims: Vec<&'static str>,
    /// Attributes.
    pub atts: Vec<(&'static str, Att)>,
    /// Values, row-major over the dimensions.
    pub data: Vec<f64>,
}

fn name(out: &mut Vec<u8>, s: &str) {
    out.extend((s.len() as u32).to_be_bytes());
    out.extend(s.as_bytes());
    pad(out);
}

fn pad(out: &mut Vec<u8>) {
    while out.len() % 4 != 0 {
        out.push(0);
    }
}

fn atts(out: &mut Vec<u8>, list: &[(&'static str, Att)]) {
    if list.is_empty() {
        out.extend([0u8; 8]);
        return;
    }
    out.extend(12u32.to_be_bytes()); // NC_ATTRIBUTE
    out.extend((list.len() as u32).to_be_bytes());
    for (n, a) in list {
        name(out, n);
        match a {
            Att::Text(t) => {
                out.extend(2u32.to_be_bytes());
                out.extend((t.len() as u32).to_be_bytes());
                out.extend(t.as_bytes());
                pad(out);
            }
            Att::Doubles(v) => {
                out.extend(6u32.to_be_bytes());
                out.extend((v.len() as u32).to_be_bytes());
                for x in v {
                    out.extend(x.to_be_bytes());
                }
            }
        }
    }
}

/// The bytes of a CDF-1 file. `dims` are (name, length); `record` names the
/// record (unlimited) dimension, if any, whose length is the record count and
/// which must come first in every variable that uses it.
pub fn cdf1(dims: &[(&'static str, usize)], record: Option<&str>, vars: &[Var]) -> Vec<u8> {
    let dim_id = |n: &str| dims.iter().position(|d| d.0 == n).expect("known dimension");
    let dim_len = |n: &str| dims[dim_id(n)].1;
    let is_rec = |v: &Var| record.is_some_and(|r| v.dims.first() == Some(&r));
    let numrecs = record.map_or(0, dim_len);
    // Bytes of one variable (non-record) or of one record of it (record).
    let vsize = |v: &Var| {
        let skip = usize::from(is_rec(v));
        8 * v.dims.iter().skip(skip).map(|d| dim_len(d)).product::<usize>()
    };
    let header = |begins: &[usize]| {
        let mut out = b"CDF\x01".to_vec();
        out.extend((numrecs as u32).to_be_bytes());
        out.extend(10u32.to_be_bytes()); // NC_DIMENSION
        out.extend((dims.len() as u32).to_be_bytes());
        for (n, len) in dims {
            name(&mut out, n);
            let stored = if record == Some(*n) { 0 } else { *len };
            out.extend((stored as u32).to_be_bytes());
        }
        out.extend([0u8; 8]); // no global attributes
        out.extend(11u32.to_be_bytes()); // NC_VARIABLE
        out.extend((vars.len() as u32).to_be_bytes());
        for (v, begin) in vars.iter().zip(begins) {
            name(&mut out, v.name);
            out.extend((v.dims.len() as u32).to_be_bytes());
            for d in &v.dims {
                out.extend((dim_id(d) as u32).to_be_bytes());
            }
            atts(&mut out, &v.atts);
            out.extend(6u32.to_be_bytes()); // NC_DOUBLE
            out.extend((vsize(v) as u32).to_be_bytes());
            out.extend((*begin as u32).to_be_bytes());
        }
        out
    };
    // The header's length does not depend on the offsets' values.
    let len = header(&vec![0; vars.len()]).len();
    let mut begins = vec![0; vars.len()];
    let mut at = len;
    for (k, v) in vars.iter().enumerate() {
        if !is_rec(v) {
            begins[k] = at;
            at += vsize(v);
        }
    }
    let record_size: usize = vars.iter().filter(|v| is_rec(v)).map(vsize).sum();
    let mut rec_at = at;
    for (k, v) in vars.iter().enumerate() {
        if is_rec(v) {
            begins[k] = rec_at;
            rec_at += vsize(v);
        }
    }
    let mut out = header(&begins);
    for v in vars.iter().filter(|v| !is_rec(v)) {
        for x in &v.data {
            out.extend(x.to_be_bytes());
        }
    }
    for r in 0..numrecs {
        for v in vars.iter().filter(|v| is_rec(v)) {
            let n = vsize(v) / 8;
            for x in &v.data[r * n..(r + 1) * n] {
                out.extend(x.to_be_bytes());
            }
        }
    }
    debug_assert_eq!(out.len(), at + numrecs * record_size);
    out
}

/// A small totals file: u, v (m/s) on `lat × lon` at `times` (seconds since
/// 1970), dimensions (time, lat, lon), time the record dimension. `u` and
/// `v` give the values row-major; `None` fills them with 0.1 and −0.2. An
/// empty lat or lon axis becomes the record dimension instead (CDF-1 has one
/// zero-length dimension at most: the record dimension with no records), and
/// comes first in u and v.
pub fn totals(times: &[f64], lat: &[f64], lon: &[f64], u: Option<Vec<f64>>, v: Option<Vec<f64>>) -> Vec<u8> {
    let n = times.len() * lat.len() * lon.len();
    let (record, order) = if lat.is_empty() {
        ("lat", vec!["lat", "time", "lon"])
    } else if lon.is_empty() {
        ("lon", vec!["lon", "time", "lat"])
    } else {
        ("time", vec!["time", "lat", "lon"])
    };
    let vel = |name: &'static str, std: &'static str, data: Vec<f64>| Var {
        name,
        dims: order.clone(),
        atts: vec![("standard_name", Att::Text(std)), ("units", Att::Text("m s-1"))],
        data,
    };
    cdf1(
        &[("time", times.len()), ("lat", lat.len()), ("lon", lon.len())],
        Some(record),
        &[
            Var {
                name: "lat",
                dims: vec!["lat"],
                atts: vec![("units", Att::Text("degrees_north"))],
                data: lat.to_vec(),
            },
            Var {
                name: "lon",
                dims: vec!["lon"],
                atts: vec![("units", Att::Text("degrees_east"))],
                data: lon.to_vec(),
            },
            Var {
                name: "time",
                dims: vec!["time"],
                atts: vec![("units", Att::Text("seconds since 1970-01-01"))],
                data: times.to_vec(),
            },
            vel("u", "surface_eastward_sea_water_velocity", u.unwrap_or_else(|| vec![0.1; n])),
            vel("v", "surface_northward_sea_water_velocity", v.unwrap_or_else(|| vec![-0.2; n])),
        ],
    )
}
