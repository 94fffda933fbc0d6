//! The fast-marching front: an indexed 4-ary min-heap with decrease-key.
//!
//! Written by hand because no maintained crate offers what the march needs:
//! one entry per node (lowering a node's value moves its entry instead of
//! adding a stale duplicate, so the front holds half as many entries and every
//! pop is live), 8-byte entries, and a child scan without data-dependent
//! branches (the pop's cost on a large front is mispredicted comparisons, not
//! arithmetic). Measured on the 2048² analytic case, one thread (`silentrun
//! bench --suite eikonal`, BENCHMARKS.md): 0.84–0.96 s with
//! `std::collections::BinaryHeap` and lazy deletion, 0.54–0.57 s with this
//! queue and the one-array node state of the marcher.

/// No entry for the node (the value to fill a slot array with).
pub(super) const ABSENT: u32 = u32::MAX;

/// Bits of the node index in a key: fronts of up to 2³¹ nodes.
const NODE_BITS: u32 = 31;

/// Largest number of nodes a front can hold.
pub(super) const MAX_NODES: usize = 1 << NODE_BITS;

/// The front's ordering key of `(t, node)`, for `t ≥ 0`: the high 33 bits of
/// `t`'s IEEE pattern below the (zero) sign bit — all 11 exponent bits and 22
/// of the mantissa, so the whole range of `f64` at a resolution of 2⁻²² — and
/// the node in the low 31 bits. For non-negative floats the bit patterns order
/// as integers, so keys order as the values do; values within 2.4·10⁻⁷
/// relative of each other are taken in node order.
#[inline(always)]
fn key(t: f64, node: u32) -> u64 {
    debug_assert!(t >= 0.0 && (node as usize) < MAX_NODES);
    ((t.to_bits() >> (63 - 33)) << NODE_BITS) | u64::from(node)
}

#[inline(always)]
fn node_of(key: u64) -> u32 {
    (key & ((1 << NODE_BITS) - 1)) as u32
}

/// Trial nodes by increasing value.
pub(super) struct Front<'a> {
    heap: Vec<u64>,
    /// Position of each node's entry in `heap`, [`ABSENT`] when it has none.
    slot: &'a mut [u32],
}

impl<'a> Front<'a> {
    /// An empty front over the nodes of `slot`, which must all be [`ABSENT`].
    pub(super) fn new(slot: &'a mut [u32]) -> Self {
        assert!(slot.len() <= MAX_NODES, "fast marching: grids of more than 2³¹ nodes are not supported");
        debug_assert!(slot.iter().all(|&s| s == ABSENT));
        Self { heap: Vec::with_capacity(1024), slot }
    }

    /// Inserts `node` with value `t ≥ 0`, or lowers its entry to `t` (the
    /// caller only ever lowers a node's value).
    #[inline(always)]
    pub(super) fn insert_or_lower(&mut self, node: usize, t: f64) {
        let k = key(t, node as u32);
        let at = match self.slot[node] {
            ABSENT => {
                self.heap.push(k);
                self.heap.len() - 1
            }
            at => at as usize,
        };
        self.sift_up(at, k);
    }

    /// Removes and returns the node of smallest value.
    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<usize> {
        let last = self.heap.pop()?;
        let n = self.heap.len();
        if n == 0 {
            self.slot[node_of(last) as usize] = ABSENT;
            return Some(node_of(last) as usize);
        }
        let top = self.heap[0];
        self.slot[node_of(top) as usize] = ABSENT;
        // Move the hole at the root down to a leaf along the smaller children
        // (Floyd's trick: no comparison with `last` on the way down), then
        // sift `last` up from there.
        let mut hole = 0;
        loop {
            let c = 4 * hole + 1;
            if c + 3 < n {
                let kids = &self.heap[c..c + 4];
                let (a, ia) = if kids[1] < kids[0] { (kids[1], 1) } else { (kids[0], 0) };
                let (b, ib) = if kids[3] < kids[2] { (kids[3], 3) } else { (kids[2], 2) };
                let (m, im) = if b < a { (b, ib) } else { (a, ia) };
                self.place(hole, m);
                hole = c + im;
            } else {
                if c < n {
                    let (mut m, mut im) = (self.heap[c], c);
                    for (j, &x) in self.heap.iter().enumerate().take(n).skip(c + 1) {
                        if x < m {
                            (m, im) = (x, j);
                        }
                    }
                    self.place(hole, m);
                    hole = im;
                }
                break;
            }
        }
        self.sift_up(hole, last);
        Some(node_of(top) as usize)
    }

    #[inline(always)]
    fn place(&mut self, at: usize, k: u64) {
        self.heap[at] = k;
        self.slot[node_of(k) as usize] = at as u32;
    }

    #[inline(always)]
    fn sift_up(&mut self, mut at: usize, k: u64) {
        while at > 0 {
            let parent = (at - 1) / 4;
            let pk = self.heap[parent];
            if pk <= k {
                break;
            }
            self.place(at, pk);
            at = parent;
        }
        self.place(at, k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random inserts, lowerings and pops against a sorted reference.
    #[test]
    fn pops_in_order_of_the_lowest_value_given() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 500;
        let mut slots = vec![ABSENT; n];
        let mut front = Front::new(&mut slots);
        let mut value: Vec<Option<f64>> = vec![None; n];
        let mut popped = Vec::new();
        for round in 0..20_000 {
            if rng.random_bool(0.6) {
                let node = rng.random_range(0..n);
                let t: f64 = rng.random_range(0.0..100.0);
                match value[node] {
                    Some(old) if t >= old => {}
                    _ => {
                        value[node] = Some(t);
                        front.insert_or_lower(node, t);
                    }
                }
            } else if let Some(node) = front.pop() {
                let t = value[node].take().expect("popped a node that has no entry");
                let min = value.iter().flatten().fold(f64::INFINITY, |a, &b| a.min(b));
                assert!(key(t, 0) <= key(min, 0), "round {round}: popped {t}, {min} is waiting");
                assert!(t <= min * (1.0 + 2f64.powi(-21)), "round {round}: popped {t}, {min} is waiting");
                popped.push(t);
            } else {
                assert!(value.iter().all(Option::is_none));
            }
        }
        assert!(popped.len() > 1000);
    }

    /// Keys order as the values over the whole range of `f64`.
    #[test]
    fn keys_order_as_the_values_do() {
        let values = [0.0, 1e-300, 1e-30, 0.5, 1.0, 1.0 + 1e-6, 3.0, 1e30, 1e300, f64::MAX];
        for w in values.windows(2) {
            assert!(key(w[0], 7) < key(w[1], 3), "{} against {}", w[0], w[1]);
        }
        assert_eq!(node_of(key(2.5, (MAX_NODES - 1) as u32)), (MAX_NODES - 1) as u32);
    }
}
