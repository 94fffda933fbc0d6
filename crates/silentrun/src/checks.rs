//! Field checks shared by every settings type: each subsystem validates its
//! own settings with these, and every failure names the field and the fix.

use crate::error::FieldError;

/// The result of checking one field.
pub type Check = std::result::Result<(), FieldError>;

/// `v` is a finite number.
pub fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FieldError::new(field, format!("{v} is not a finite number"), "give a finite number (no nan or inf)"))
    }
}

/// `v` is finite and > 0.
pub fn positive(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v > 0.0 { Ok(()) } else { Err(FieldError::new(field, format!("{v} is not positive"), "give a value > 0")) }
}

/// `v` is finite and ≥ 0.
pub fn non_negative(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v >= 0.0 { Ok(()) } else { Err(FieldError::new(field, format!("{v} is negative"), "give a value >= 0")) }
}

/// Both coordinates of `p` are finite.
pub fn point(field: &str, p: [f64; 2]) -> Check {
    finite(&format!("{field}[0]"), p[0])?;
    finite(&format!("{field}[1]"), p[1])
}

/// `[min, max]` with 0 ≤ min ≤ max.
pub fn range(field: &str, r: [f64; 2]) -> Check {
    non_negative(&format!("{field}[0]"), r[0])?;
    non_negative(&format!("{field}[1]"), r[1])?;
    if r[0] <= r[1] {
        Ok(())
    } else {
        Err(FieldError::new(field, format!("min {} exceeds max {}", r[0], r[1]), "give [min, max] with min <= max"))
    }
}

/// `v` is finite and in `[lo, hi]`; `unit` is printed after the numbers
/// (e.g. `" km"`), `why` says where the limit comes from.
pub fn within(field: &str, v: f64, lo: f64, hi: f64, unit: &str, why: &str) -> Check {
    finite(field, v)?;
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("{v}{unit} is outside [{lo}, {hi}]{unit} ({why})"),
            format!("give a value in [{lo}, {hi}]{unit}"),
        ))
    }
}

/// A count of at most `max` items; `what` names them.
pub fn count_at_most(field: &str, n: usize, max: usize, what: &str) -> Check {
    if n <= max {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("{n} {what} exceed the limit of {max}"),
            format!("give at most {max} {what} (split the study into several scenarios)"),
        ))
    }
}

/// Serde readers of `[x, y]` pairs that refuse any other length: serde's
/// fixed-size arrays read the first two numbers of `[1, 2, 3]` and drop the
/// third without a word, which hides a typo (or a 3-D point) in a scenario.
pub mod pair {
    use serde::{Deserialize, Deserializer, de::Error};

    fn exact<E: Error>(v: Vec<f64>) -> Result<[f64; 2], E> {
        match v.as_slice() {
            [x, y] => Ok([*x, *y]),
            _ => Err(E::custom(format!("expected 2 numbers [x, y], found {} numbers", v.len()))),
        }
    }

    /// One `[x, y]`.
    pub fn one<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        exact(Vec::<f64>::deserialize(d)?)
    }

    /// An optional `[x, y]` (use with `#[serde(default)]`).
    pub fn optional<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Vec<f64>>::deserialize(d)?.map(exact).transpose()
    }

    /// A list of `[x, y]`.
    pub fn list<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
        Vec::<Vec<f64>>::deserialize(d)?.into_iter().map(exact).collect()
    }
}
