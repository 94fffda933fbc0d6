//! The marcher's large working arrays, each in its own anonymous mapping
//! backed by transparent huge pages where the OS offers them.
//!
//! Why: a march over a large grid accepts nodes in order of value, which
//! jumps along a front that crosses every row, so its accesses spread over a
//! few thousand 4 KiB pages at once, more than the TLB maps; 2 MiB pages cover
//! the whole front. Measured on the 2048² analytic case, one thread: 0.54–0.57 s
//! with ordinary pages, 0.40–0.43 s with huge pages (BENCHMARKS.md). The advice is
//! a hint: where it is refused, or off Linux, the pages are ordinary ones and
//! only the speed differs.

use std::marker::PhantomData;

use bytemuck::Pod;
use memmap2::MmapMut;

/// Arrays smaller than this are plain vectors: a huge page would not be filled.
const MAPPED_MIN_BYTES: usize = 4 << 20;

/// `len` values of `T`, in a mapping or (small, or where mapping fails) a `Vec`.
pub(super) enum Buffer<T> {
    Mapped { map: MmapMut, len: usize, kind: PhantomData<T> },
    Heap(Vec<T>),
}

impl<T: Pod> Buffer<T> {
    /// `len` copies of `fill`.
    pub(super) fn filled(len: usize, fill: T) -> Self {
        let bytes = len.saturating_mul(size_of::<T>());
        if bytes >= MAPPED_MIN_BYTES {
            if let Ok(map) = MmapMut::map_anon(bytes) {
                #[cfg(target_os = "linux")]
                // A hint only (refused where transparent huge pages are off).
                let _ = map.advise(memmap2::Advice::HugePage);
                let mut buffer = Self::Mapped { map, len, kind: PhantomData };
                buffer.as_mut_slice().fill(fill);
                return buffer;
            }
        }
        Self::Heap(vec![fill; len])
    }

    /// The values.
    pub(super) fn as_mut_slice(&mut self) -> &mut [T] {
        match self {
            // A mapping is page-aligned, so the cast cannot fail.
            Self::Mapped { map, len, .. } => bytemuck::cast_slice_mut(&mut map[..*len * size_of::<T>()]),
            Self::Heap(v) => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_and_large_buffers_hold_what_they_were_filled_with() {
        for len in [0, 3, MAPPED_MIN_BYTES / 8 + 5] {
            let mut b = Buffer::filled(len, 2.5f64);
            assert_eq!(matches!(b, Buffer::Mapped { .. }), len * 8 >= MAPPED_MIN_BYTES);
            let s = b.as_mut_slice();
            assert_eq!(s.len(), len);
            assert!(s.iter().all(|&x| x == 2.5));
            if let Some(last) = s.last_mut() {
                *last = -1.0;
                assert_eq!(b.as_mut_slice()[len - 1], -1.0);
            }
        }
    }
}
