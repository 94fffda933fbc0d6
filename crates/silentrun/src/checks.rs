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
