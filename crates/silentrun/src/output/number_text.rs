//! Numbers as the text the CSV files keep — the bytes of `format!("{v:.3}")`,
//! `format!("{v:.6e}")` and `format!("{v}")` — written without `core::fmt`'s
//! float machinery, and the value each text reads back to.
//!
//! Why not `format!`: a trajectories.csv row holds 21 numbers, and std's
//! fixed-precision formatting (Grisu in exact mode, falling back to Dragon4
//! with big integers) was most of `silentrun run`'s time. The files'
//! format is kept byte for byte (they are hashed by `tests/regression.rs`
//! and diffed by users), so each routine here gives exactly std's text:
//! - **Fixed decimals** are exact integer arithmetic: the double is
//!   `mant · 2^e`, so `v · 10^n` is `mant · 10^n` (below 2^80: a `u128`)
//!   shifted by `e`, rounded half to even on the bits shifted out — std's
//!   rule (`{:.1}` of 0.25 is `0.2`).
//! - **Scientific** is the same integer arithmetic where `|v| · 10^shift`
//!   fits (the exponent estimated by `log10` and corrected by the digit
//!   count). Elsewhere it starts from the shortest round-trip digits (`ryu`) and
//!   rounds them to the significant digits asked. That is std's exact
//!   rounding unless the shortest digits end in a 5 exactly at the first
//!   dropped place (then the double itself decides, and std is asked): a
//!   decimal midpoint strictly between the double and its shortest digits
//!   would be a shorter representation inside the round-trip interval.
//!   Shorter digits than asked are padded with zeros, which is exact while
//!   the decimal step is wider than the double's spacing (normal doubles,
//!   at most 15 significant digits; std formats the rest).
//! - **Plain** (`{v}`, the shortest text without exponent) takes integers
//!   below 2^53 from integer formatting and leaves everything else to std
//!   (only a handful of columns of a few rows use it).
//!
//! Anything outside these paths (non-finite values, huge magnitudes) is
//! formatted by std, so the text is always std's. The tests compare every
//! path with std on random and adversarial values.

use std::fmt::Write as _;

/// Exact powers of ten as doubles (10²² is the largest exact one).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Powers of ten as integers, 10^0 to 10^19.
const POW10_INT: [u64; 20] = {
    let mut p = [1u64; 20];
    let mut k = 1;
    while k < 20 {
        p[k] = p[k - 1] * 10;
        k += 1;
    }
    p
};

/// Largest integer every smaller one of which a double holds exactly.
const EXACT_INT: u64 = 1 << 53;

/// Text of one number: on the stack when it fits (every number of the files
/// does), else on the heap (`{:.3}` of 1e300 is 305 bytes). Only ASCII and
/// std's own (UTF-8) text are ever written into it.
pub(crate) struct NumberText {
    bytes: [u8; 40],
    len: usize,
    heap: Option<Vec<u8>>,
}

impl std::fmt::Write for NumberText {
    fn write_str(&mut self, t: &str) -> std::fmt::Result {
        self.push_bytes(t.as_bytes());
        Ok(())
    }
}

impl NumberText {
    fn new() -> Self {
        Self { bytes: [0; 40], len: 0, heap: None }
    }

    /// The text.
    pub(crate) fn as_str(&self) -> &str {
        std::str::from_utf8(self.as_bytes()).unwrap_or_default()
    }

    /// The text's bytes (ASCII or std's UTF-8).
    pub(crate) fn as_bytes(&self) -> &[u8] {
        self.heap.as_deref().unwrap_or(&self.bytes[..self.len])
    }

    fn push_bytes(&mut self, b: &[u8]) {
        if let Some(h) = &mut self.heap {
            h.extend_from_slice(b);
            return;
        }
        let end = self.len + b.len();
        match self.bytes.get_mut(self.len..end) {
            Some(room) => {
                room.copy_from_slice(b);
                self.len = end;
            }
            None => {
                let mut h = Vec::with_capacity(end * 2);
                h.extend_from_slice(&self.bytes[..self.len]);
                h.extend_from_slice(b);
                self.heap = Some(h);
            }
        }
    }

    fn push(&mut self, b: u8) {
        self.push_bytes(&[b]);
    }

    fn push_uint(&mut self, n: u64) {
        let mut digits = [0u8; 20];
        let mut k = digits.len();
        let mut n = n;
        loop {
            k -= 1;
            digits[k] = b'0' + (n % 10) as u8;
            n /= 10;
            if n == 0 {
                break;
            }
        }
        self.push_bytes(&digits[k..]);
    }

    fn push_int(&mut self, n: i64) {
        if n < 0 {
            self.push(b'-');
        }
        self.push_uint(n.unsigned_abs());
    }

    /// `[-]m / 10^decimals` (see [`decimal_fill`]).
    fn decimal(negative: bool, m: u64, decimals: u32) -> Self {
        let mut t = Self::new();
        t.len = decimal_len(negative, m, decimals);
        decimal_fill(&mut t.bytes[..t.len], m, decimals);
        t
    }

    fn std(args: std::fmt::Arguments<'_>) -> Self {
        let mut t = Self::new();
        let _ = t.write_fmt(args);
        t
    }
}

/// Length of the text of `[-]m / 10^decimals`: at most 21 bytes (a sign,
/// 19 digits and the point; `decimals` ≤ 19).
fn decimal_len(negative: bool, m: u64, decimals: u32) -> usize {
    let digits = m.checked_ilog10().map_or(1, |l| l as usize + 1).max(decimals as usize + 1);
    usize::from(negative) + digits + usize::from(decimals > 0)
}

/// "00", "01", …, "99": two digits per division (the chain of divisions is
/// what the numbers' text waits on).
const DIGIT_PAIRS: [u8; 200] = {
    let mut t = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        t[2 * i] = b'0' + (i / 10) as u8;
        t[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    t
};

/// Writes `[-]m / 10^decimals` with `decimals` digits after the point (at
/// least one before it) into `buf`, which is [`decimal_len`] long, right to
/// left. The files' hot path: digits go straight where they stay (built
/// elsewhere and copied, the copy's wide loads of narrow stores stalled).
fn decimal_fill(buf: &mut [u8], m: u64, decimals: u32) {
    let mut m = m;
    let mut k = buf.len();
    fn pair(buf: &mut [u8], k: &mut usize, m: &mut u64) {
        let d = (*m % 100) as usize;
        *m /= 100;
        *k -= 2;
        buf[*k..*k + 2].copy_from_slice(&DIGIT_PAIRS[2 * d..2 * d + 2]);
    }
    let mut fraction = decimals;
    while fraction >= 2 {
        pair(buf, &mut k, &mut m);
        fraction -= 2;
    }
    if fraction == 1 {
        k -= 1;
        buf[k] = b'0' + (m % 10) as u8;
        m /= 10;
    }
    if decimals > 0 {
        k -= 1;
        buf[k] = b'.';
    }
    while m >= 10 {
        pair(buf, &mut k, &mut m);
    }
    if m > 0 || k == buf.len() || buf[k] == b'.' {
        k -= 1;
        buf[k] = b'0' + m as u8;
    }
    if k > 0 {
        buf[0] = b'-';
    }
}

/// Appends `[-]m / 10^decimals` to `out`.
fn decimal_into(out: &mut Vec<u8>, negative: bool, m: u64, decimals: u32) {
    let start = out.len();
    out.resize(start + decimal_len(negative, m, decimals), b'0');
    decimal_fill(&mut out[start..], m, decimals);
}

/// `v · 10^decimals` rounded half to even, exactly, with v's sign; None when
/// v is not finite or the result does not fit 64 bits.
fn scaled_integer(v: f64, decimals: u32) -> Option<(bool, u64)> {
    if !v.is_finite() || decimals > 19 {
        return None;
    }
    // The fast path: |v|·10^d as one rounded product, whose integer is the
    // exact one unless the product lies near a half (the exact path decides
    // those). 10^d ≤ 10^19 is exact as a double; below 2^40 the product is
    // within 2^-13 of |v|·10^d, so a product more than 0.5 − 2^-12 from a half
    // integer rounds as the exact value does.
    let p = v.abs() * POW10[decimals as usize];
    if p < (1u64 << 40) as f64 {
        let r = p.round();
        if (p - r).abs() < 0.5 - 1.0 / 4096.0 {
            return Some((v.is_sign_negative(), r as u64));
        }
    }
    let bits = v.to_bits();
    let negative = bits >> 63 == 1;
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    // v = mant · 2^e exactly.
    let (mant, e) = if biased == 0 { (fraction, -1074) } else { (fraction | (1 << 52), biased - 1075) };
    let scaled = u128::from(mant) * u128::from(POW10_INT[decimals as usize]); // < 2^53 · 10^19 < 2^117
    let m = if e >= 0 {
        let e = e as u32;
        if e >= scaled.leading_zeros() {
            return None;
        }
        scaled << e
    } else {
        let s = e.unsigned_abs();
        if s >= 128 {
            0 // scaled < 2^117 is below half of 2^s
        } else {
            let q = scaled >> s;
            let r = scaled & ((1u128 << s) - 1);
            let half = 1u128 << (s - 1);
            if r > half || (r == half && q & 1 == 1) { q + 1 } else { q }
        }
    };
    u64::try_from(m).ok().map(|m| (negative, m))
}

/// `format!("{v:.decimals$}")`.
pub(crate) fn fixed(v: f64, decimals: u32) -> NumberText {
    let Some((negative, m)) = scaled_integer(v, decimals) else {
        return NumberText::std(format_args!("{v:.prec$}", prec = decimals as usize));
    };
    // std writes the sign of -0.0 and of values rounding to zero.
    NumberText::decimal(negative, m, decimals)
}

/// Appends `fixed(v, decimals)` to `out` (the CSV writers' path: no copy).
pub(crate) fn fixed_into(out: &mut Vec<u8>, v: f64, decimals: u32) {
    match scaled_integer(v, decimals) {
        Some((negative, m)) => decimal_into(out, negative, m, decimals),
        None => out.extend_from_slice(fixed(v, decimals).as_bytes()),
    }
}

/// What `fixed(v, decimals)` reads back to (`str::parse::<f64>` of it).
pub(crate) fn fixed_value(v: f64, decimals: u32) -> f64 {
    match scaled_integer(v, decimals) {
        // One correctly rounded division of two exact doubles: the double nearest the decimal, as parsing gives.
        Some((negative, m)) if m < EXACT_INT && (decimals as usize) < POW10.len() => {
            let x = m as f64 / POW10[decimals as usize];
            if negative { -x } else { x }
        }
        _ => parse_back(fixed(v, decimals).as_str(), v),
    }
}

/// The significant digits of v rounded to `1 + decimals` of them (as an
/// integer) and the decimal exponent of the first; None where std must decide.
fn scientific_digits(v: f64, decimals: u32) -> Option<(bool, u64, i32)> {
    let negative = v.is_sign_negative();
    if v == 0.0 {
        return Some((negative, 0, 0));
    }
    // Shortest digits of fewer than `1 + decimals` digits are the answer only while the decimal
    // step there is wider than the double's own spacing: normal doubles (a subnormal's 5e-324 is
    // 4.94…e-324) and at most 15 significant digits (2^-52 ≈ 2.2e-16).
    if !v.is_normal() || decimals > 14 {
        return None;
    }
    if let Some(exact) = scientific_exact(v, decimals) {
        return Some(exact);
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(v.abs()).as_bytes();
    // ryu writes `d.ddd`, `0.000ddd` or `d.ddde±x`: one pass keeps the first `keep` significant
    // digits in m, the first one dropped and whether any later one is not zero.
    let keep = decimals + 1;
    let (mut m, mut kept, mut point, mut seen_point) = (0u64, 0u32, 0i32, false);
    let (mut first_dropped, mut rest_nonzero) = (None::<u8>, false);
    let mut exp = 0i32;
    for (i, &b) in text.iter().enumerate() {
        match b {
            b'.' => seen_point = true,
            b'0'..=b'9' => {
                let d = b - b'0';
                if kept == 0 && d == 0 {
                    point -= i32::from(seen_point); // a leading zero after the point: the first digit moves right
                    continue;
                }
                point += i32::from(!seen_point);
                if kept < keep {
                    m = m * 10 + u64::from(d);
                    kept += 1;
                } else if first_dropped.is_none() {
                    first_dropped = Some(d);
                } else {
                    rest_nonzero |= d != 0;
                }
            }
            b'e' | b'E' => {
                exp = std::str::from_utf8(&text[i + 1..]).ok()?.parse().ok()?;
                break;
            }
            _ => return None,
        }
    }
    if kept == 0 {
        return None;
    }
    m *= POW10_INT[(keep - kept) as usize]; // fewer digits than asked: zeros follow
    // v = 0.d1d2… · 10^(point + exp) = d1.d2… · 10^(point + exp − 1).
    let mut exp10 = point + exp - 1;
    match first_dropped {
        Some(5) if !rest_nonzero => return None, // the shortest digits are a midpoint: only the exact double decides
        Some(d) if d >= 5 => {
            m += 1;
            if m == POW10_INT[keep as usize] {
                m /= 10;
                exp10 += 1;
            }
        }
        _ => {}
    }
    Some((negative, m, exp10))
}

/// The digits of [`scientific_digits`] by exact integer arithmetic, for the
/// magnitudes where `|v| · 10^shift` (shift = decimals − exponent) needs a
/// shift of 0 to 19 (1e-13 to 1e7 at 6 decimals: every energy of the files):
/// the exponent estimated from `log10`, corrected by the digit count.
fn scientific_exact(v: f64, decimals: u32) -> Option<(bool, u64, i32)> {
    let keep = decimals as usize + 1;
    let a = v.abs();
    let mut exp10 = a.log10().floor() as i32;
    for _ in 0..3 {
        let shift = u32::try_from(decimals as i32 - exp10).ok().filter(|s| *s <= 19)?;
        let (_, m) = scaled_integer(a, shift)?;
        if m == POW10_INT[keep] {
            // Rounded up to the next power of ten: 9.9999996 is 1.000000e1.
            return Some((v.is_sign_negative(), m / 10, exp10 + 1));
        }
        if m > POW10_INT[keep] {
            exp10 += 1; // log10 estimated low
        } else if m < POW10_INT[keep - 1] {
            exp10 -= 1; // estimated high
        } else {
            return Some((v.is_sign_negative(), m, exp10));
        }
    }
    None
}

/// `format!("{v:.decimals$e}")`.
pub(crate) fn scientific(v: f64, decimals: u32) -> NumberText {
    let Some((negative, m, exp10)) = scientific_digits(v, decimals) else {
        return NumberText::std(format_args!("{v:.prec$e}", prec = decimals as usize));
    };
    let mut t = NumberText::decimal(negative, m, decimals);
    t.push(b'e');
    t.push_int(i64::from(exp10));
    t
}

/// Appends `scientific(v, decimals)` to `out` (the CSV writers' path: no copy).
pub(crate) fn scientific_into(out: &mut Vec<u8>, v: f64, decimals: u32) {
    match scientific_digits(v, decimals) {
        Some((negative, m, exp10)) => {
            decimal_into(out, negative, m, decimals);
            out.push(b'e');
            out.extend_from_slice(itoa::Buffer::new().format(exp10).as_bytes());
        }
        None => out.extend_from_slice(scientific(v, decimals).as_bytes()),
    }
}

/// What `scientific(v, decimals)` reads back to.
pub(crate) fn scientific_value(v: f64, decimals: u32) -> f64 {
    if let Some((negative, m, exp10)) = scientific_digits(v, decimals) {
        // m · 10^k with both exact: one correctly rounded operation, as parsing gives.
        let k = exp10 - decimals as i32;
        let x = match usize::try_from(k.unsigned_abs()).ok().and_then(|a| POW10.get(a)) {
            Some(p) if m < EXACT_INT && k >= 0 => Some(m as f64 * p),
            Some(p) if m < EXACT_INT => Some(m as f64 / p),
            _ => None,
        };
        if let Some(x) = x {
            return if negative { -x } else { x };
        }
    }
    parse_back(scientific(v, decimals).as_str(), v)
}

/// `format!("{v}")`.
pub(crate) fn plain(v: f64) -> NumberText {
    if v.fract() == 0.0 && v.abs() < EXACT_INT as f64 && !(v == 0.0 && v.is_sign_negative()) {
        let mut t = NumberText::new();
        t.push_int(v as i64); // exact: an integer below 2^53
        return t;
    }
    NumberText::std(format_args!("{v}"))
}

/// The number a text of ours reads back to (`v` itself if it does not
/// parse, which std's float text always does).
fn parse_back(text: &str, v: f64) -> f64 {
    text.parse().unwrap_or(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Values where rounding is decided: exact ties, near-ties, carries, signs, subnormals, extremes.
    fn adversarial() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            0.25,
            0.125,
            -0.125,
            0.0005,
            -0.0005,
            0.00015,
            9.9995,
            9.99995,
            99999.9995,
            -0.0001,
            1e-7,
            2.5e-8,
            1e21,
            1e22,
            1e23,
            123456.0,
            4.35,
            2.675,
            1.0000005,
            // Around the fast path's bound (|v|·10^d < 2^40) at 3 decimals.
            1_099_511_627.775_5,
            1_099_511_627.776,
            1_099_511_627.776_5,
            (2f64.powi(40) - 0.5) / 1000.0,
            9.9999995,
            9.9999996,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
            f64::EPSILON,
            1.0 / 3.0,
            2.0f64.powi(53),
            2.0f64.powi(64),
            1.8446744073709552e19,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Decimal midpoints at every precision the files use, and their neighbours.
        for d in [1, 3, 4, 5, 6, 8] {
            for k in [1u64, 5, 15, 25, 125, 12345, 99995, 7_000_005] {
                let x = (k as f64 + 0.5) / 10f64.powi(d);
                v.extend([x, f64::from_bits(x.to_bits() + 1), f64::from_bits(x.to_bits() - 1), -x]);
            }
        }
        v
    }

    fn random(n: usize) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let x = match rng.random_range(0..4) {
                // Every bit pattern (any exponent).
                0 => f64::from_bits(rng.random()),
                // The files' ranges: positions, speeds, energies.
                1 => rng.random_range(-1e5..1e5),
                2 => rng.random_range(-3.0..3.0),
                _ => 10f64.powf(rng.random_range(-20.0..5.0)) * if rng.random() { 1.0 } else { -1.0 },
            };
            out.push(x);
        }
        out
    }

    /// For every test value and each of `decimals`: `text` gives std's
    /// `reference` text, and `value` the number that text reads back to.
    fn is_std_text_and_reads_back(
        decimals: &[u32],
        text: impl Fn(f64, u32) -> NumberText,
        value: impl Fn(f64, u32) -> f64,
        reference: impl Fn(f64, usize) -> String,
    ) {
        for v in adversarial().into_iter().chain(random(300_000)) {
            for &d in decimals {
                let std = reference(v, d as usize);
                assert_eq!(text(v, d).as_str(), std, "{v:e} at {d} decimals");
                if v.is_finite() {
                    let back: f64 = std.parse().unwrap();
                    assert_eq!(value(v, d).to_bits(), back.to_bits(), "{v:e} at {d} decimals");
                }
            }
        }
    }

    #[test]
    fn fixed_is_std_text_and_reads_back() {
        is_std_text_and_reads_back(&[0, 1, 3, 4, 5, 8], fixed, fixed_value, |v, d| format!("{v:.d$}"));
    }

    #[test]
    fn scientific_is_std_text_and_reads_back() {
        is_std_text_and_reads_back(&[0, 1, 3, 6, 9], scientific, scientific_value, |v, d| format!("{v:.d$e}"));
    }

    #[test]
    fn plain_is_std_text() {
        for v in adversarial().into_iter().chain(random(100_000)).chain((0..2000).map(|k| k as f64 * 25.0)) {
            assert_eq!(plain(v).as_str(), format!("{v}"), "{v:e}");
        }
    }

    /// The CSV writers' appending forms give std's text too, at every number of decimals (the
    /// digit pairs' even and odd counts, a zero integer part, 19 decimals).
    #[test]
    fn appended_text_is_std_text() {
        let mut out = Vec::new();
        for v in adversarial().into_iter().chain(random(20_000)) {
            for d in 0..=19usize {
                out.clear();
                out.extend_from_slice(b"x,");
                fixed_into(&mut out, v, d as u32);
                assert_eq!(std::str::from_utf8(&out).unwrap(), format!("x,{v:.d$}"), "{v:e}, {d} decimals");
            }
            for d in 0..=14usize {
                out.clear();
                scientific_into(&mut out, v, d as u32);
                assert_eq!(std::str::from_utf8(&out).unwrap(), format!("{v:.d$e}"), "{v:e}, {d} decimals");
            }
        }
    }

    #[test]
    fn long_text_goes_to_the_heap() {
        assert_eq!(fixed(1e300, 3).as_str(), format!("{:.3}", 1e300));
        assert_eq!(fixed_value(1e300, 3), 1e300);
    }
}
