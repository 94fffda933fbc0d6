//! Colour maps with monotone luminance, so a figure still reads printed in
//! greyscale, as small tables interpolated linearly in sRGB.
//!
//! The anchors are samples of matplotlib's `viridis` and `cividis` tables
//! (`lib/matplotlib/_cm_listed.py`; viridis by Stéfan van der Walt and
//! Nathaniel Smith, CC0; cividis by Nuñez, Anderton and Renslow, PLOS ONE
//! 13(7): e0199239, 2018): viridis at 0, 0.1, …, 1 (entries 0, 25.5, …, 255
//! of the 256-entry table), cividis at entries 0, 32, …, 224 and 255.

/// A colour map: anchors evenly (or explicitly) spaced over [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Colormap {
    /// Name, for legends and documentation.
    pub name: &'static str,
    /// (position in [0, 1], sRGB colour), positions increasing from 0 to 1.
    pub anchors: &'static [(f64, [u8; 3])],
}

/// matplotlib's viridis, 11 anchors.
pub const VIRIDIS: Colormap = Colormap {
    name: "viridis",
    anchors: &[
        (0.0, [0x44, 0x01, 0x54]),
        (0.1, [0x48, 0x24, 0x75]),
        (0.2, [0x41, 0x44, 0x87]),
        (0.3, [0x35, 0x5f, 0x8d]),
        (0.4, [0x2a, 0x78, 0x8e]),
        (0.5, [0x21, 0x91, 0x8c]),
        (0.6, [0x22, 0xa8, 0x84]),
        (0.7, [0x44, 0xbf, 0x70]),
        (0.8, [0x7a, 0xd1, 0x51]),
        (0.9, [0xbd, 0xdf, 0x26]),
        (1.0, [0xfd, 0xe7, 0x25]),
    ],
};

/// matplotlib's cividis, 9 anchors (entries 0, 32, …, 224, 255 of its table).
pub const CIVIDIS: Colormap = Colormap {
    name: "cividis",
    anchors: &[
        (0.0, [0, 34, 78]),
        (32.0 / 255.0, [26, 56, 111]),
        (64.0 / 255.0, [67, 78, 108]),
        (96.0 / 255.0, [97, 101, 111]),
        (128.0 / 255.0, [125, 124, 120]),
        (160.0 / 255.0, [155, 148, 118]),
        (192.0 / 255.0, [188, 174, 108]),
        (224.0 / 255.0, [222, 201, 88]),
        (1.0, [254, 232, 56]),
    ],
};

impl Colormap {
    /// The colour at `f` (clamped to [0, 1]; NaN gives the low end).
    pub fn at(&self, f: f64) -> [u8; 3] {
        let f = if f.is_nan() { 0.0 } else { f.clamp(0.0, 1.0) };
        let a = self.anchors;
        let i = a.partition_point(|(p, _)| *p <= f).clamp(1, a.len() - 1);
        let (p0, c0) = a[i - 1];
        let (p1, c1) = a[i];
        let w = if p1 > p0 { (f - p0) / (p1 - p0) } else { 0.0 };
        let mix = |k: usize| (c0[k] as f64 + (c1[k] as f64 - c0[k] as f64) * w).round() as u8;
        [mix(0), mix(1), mix(2)]
    }
}

/// Relative luminance (ITU-R BT.709 weights on linearised sRGB), in [0, 1].
pub fn luminance(c: [u8; 3]) -> f64 {
    let lin = |v: u8| {
        let v = v as f64 / 255.0;
        if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
    };
    0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
}

/// The Okabe–Ito palette (Okabe & Ito, "Color Universal Design", 2008),
/// distinguishable with colour-vision deficiencies; vehicles cycle through it
/// (paths also carry their vehicle's label, for greyscale prints).
pub const OKABE_ITO: [[u8; 3]; 7] = [
    [0, 114, 178],   // blue
    [213, 94, 0],    // vermillion
    [0, 158, 115],   // bluish green
    [204, 121, 167], // reddish purple
    [230, 159, 0],   // orange
    [86, 180, 233],  // sky blue
    [0, 0, 0],       // black
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_have_monotone_luminance_and_hit_their_ends() {
        for map in [VIRIDIS, CIVIDIS] {
            assert_eq!(map.at(0.0), map.anchors[0].1);
            assert_eq!(map.at(1.0), map.anchors[map.anchors.len() - 1].1);
            let mut last = -1.0;
            for k in 0..=100 {
                let l = luminance(map.at(k as f64 / 100.0));
                assert!(l > last, "{} at {k}%", map.name);
                last = l;
            }
        }
        assert_eq!(VIRIDIS.at(f64::NAN), VIRIDIS.at(0.0));
        assert_eq!(VIRIDIS.at(0.5), [0x21, 0x91, 0x8c]);
    }
}
