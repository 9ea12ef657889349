//! The recursion: how a node is split (leaf, small-node sorts, binned SAH, median), and the
//! parallel and sequential builds of the subtrees into their reserved node ranges.

use glam::{Vec3A, Vec4};
use obvhs::bvh2::node::Bvh2Node;
use rayon::prelude::*;

use super::bins::{partition, Binning, Bins};
use super::refs::{span_of, Bounds, Ref, Span};
use super::{CHUNK, C_TRAV, MAX_BINS, PAR_BIN, PAR_BUILD, SAH_DEPTH, SMALL};

/// What a node becomes.
#[derive(Clone, Copy)]
pub(super) enum Split {
    /// A leaf of all its primitives.
    Leaf,
    /// An inner node: the first `.0` primitives (after partitioning) go left.
    Inner(usize, Span, Span),
}

/// Bins reused by every node of a task, one set per size class (small nodes only clear the few
/// bins they use).
pub(super) struct Scratch {
    /// Up to 8 bins per axis.
    pub(super) small: Bins<8>,
    /// Up to 16 bins per axis.
    pub(super) medium: Bins<16>,
    /// Up to `MAX_BINS` bins per axis.
    pub(super) large: Bins<MAX_BINS>,
}

impl Scratch {
    /// Fresh bins (on the heap: a few kB that recursion frames need not carry).
    pub(super) fn new() -> Box<Scratch> {
        Box::new(Scratch {
            small: Bins::new(),
            medium: Bins::new(),
            large: Bins::new(),
        })
    }
}

/// The build's settings.
pub(super) struct Builder {
    /// Most primitives per leaf.
    pub(super) max_leaf: usize,
    /// Primitives the SAH counts as one intersection cost (a leaf's block).
    pub(super) block: usize,
}

impl Builder {
    /// The SAH's intersection cost of `n` primitives: their blocks.
    #[inline(always)]
    pub(super) fn blocks(&self, n: usize) -> f32 {
        n.div_ceil(self.block) as f32
    }

    /// Decides the node over `refs` (bounded by `span`, at `depth`), partitioning `refs` when
    /// it splits.
    pub(super) fn split(
        &self,
        span: &Span,
        refs: &mut [Ref],
        depth: u32,
        scratch: &mut Scratch,
    ) -> Split {
        let n = refs.len();
        if n == 1 {
            return Split::Leaf;
        }
        let can_leaf = n <= self.max_leaf;
        if depth >= SAH_DEPTH {
            return if can_leaf {
                Split::Leaf
            } else {
                median_split(span, refs)
            };
        }
        if n <= SMALL {
            return self.split_small(span, refs);
        }
        let count = n.min(MAX_BINS).min(4 + n / 8);
        let extent = span.cent.hi - span.cent.lo;
        let mut scale = Vec3A::splat(count as f32) / extent;
        // An axis without centroid extent (or so little that its scale overflows) cannot split.
        for axis in 0..3 {
            if !(extent[axis] > 0.0 && scale[axis].is_finite()) {
                scale[axis] = 0.0;
            }
        }
        if scale == Vec3A::ZERO {
            // All centroids coincide: no position can separate them.
            return if can_leaf { Split::Leaf } else { halve(refs) };
        }
        let binning = Binning {
            origin: span.cent.lo,
            scale,
            count,
        };
        // Bin arrays sized to the node: small nodes would spend more on clearing bins than on
        // binning.
        match count {
            0..=8 => self.split_binned(span, refs, &binning, &mut scratch.small),
            9..=16 => self.split_binned(span, refs, &binning, &mut scratch.medium),
            _ => self.split_binned(span, refs, &binning, &mut scratch.large),
        }
    }

    /// `split` of 2 to `SMALL` primitives: the exact SAH over the centroid order on each axis.
    pub(super) fn split_small(&self, span: &Span, refs: &mut [Ref]) -> Split {
        let n = refs.len();
        let area = span.bounds.half_area();
        let can_leaf = n <= self.max_leaf;
        let one = |r: &Ref| Span {
            bounds: r.bounds(),
            cent: Bounds {
                lo: r.centroid2(),
                hi: r.centroid2(),
            },
        };
        if n == 2 {
            // The most common node by far: one split, the same on every axis.
            let (a, b) = (one(&refs[0]), one(&refs[1]));
            let cost = a.bounds.half_area() + b.bounds.half_area();
            if can_leaf && area * self.blocks(2) <= area * C_TRAV + cost {
                return Split::Leaf;
            }
            return Split::Inner(1, a, b);
        }
        if can_leaf {
            // Every split costs at least the sum of the primitives' own areas over the block
            // size (a child of `m` primitives costs its area, at least each one's, times
            // `ceil(m / block)`), so when even that bound makes a leaf cheaper, the sorts below
            // would find the same leaf. The margin covers the rounding of both sums (a few
            // ulps), so the tree is the one they would make.
            let own: f32 = refs.iter().map(|r| r.bounds().half_area()).sum();
            let bound = own / self.block as f32 * (1.0 - 1e-5);
            if area * self.blocks(n) <= area * C_TRAV + bound {
                return Split::Leaf;
            }
        }
        let mut boxes = [Bounds::EMPTY; SMALL];
        for (b, r) in boxes.iter_mut().zip(refs.iter()) {
            *b = r.bounds();
        }
        let orders = sorted_orders(refs);
        // (cost, left count, primitive order on the best axis)
        let mut best = (f32::INFINITY, 0, [0u8; SMALL]);
        for order in orders {
            let mut right_cost = [0f32; SMALL];
            let mut acc = Bounds::EMPTY;
            for k in (1..n).rev() {
                acc = acc.union(boxes[order[k] as usize]);
                right_cost[k] = acc.half_area() * self.blocks(n - k);
            }
            let mut acc = Bounds::EMPTY;
            for k in 1..n {
                acc = acc.union(boxes[order[k - 1] as usize]);
                let cost = acc.half_area() * self.blocks(k) + right_cost[k];
                if cost < best.0 {
                    best = (cost, k, order);
                }
            }
        }
        let (cost, k, order) = best;
        if can_leaf && area * self.blocks(n) <= area * C_TRAV + cost {
            return Split::Leaf;
        }
        if k == 0 {
            // No finite cost (empty boxes): any split will do.
            return halve(refs);
        }
        let mut sorted = [refs[0]; SMALL];
        for (s, &i) in sorted.iter_mut().zip(&order[..n]) {
            *s = refs[i as usize];
        }
        refs.copy_from_slice(&sorted[..n]);
        Split::Inner(k, span_of(&refs[..k]), span_of(&refs[k..]))
    }

    /// `split` with `binning` over `B >= binning.count` bins per axis.
    pub(super) fn split_binned<const B: usize>(
        &self,
        span: &Span,
        refs: &mut [Ref],
        binning: &Binning,
        bins: &mut Bins<B>,
    ) -> Split {
        let n = refs.len();
        let can_leaf = n <= self.max_leaf;
        if n >= PAR_BIN {
            *bins = refs
                .par_chunks(CHUNK)
                .map(|c| {
                    let mut bins = Bins::<B>::new();
                    bins.fill(c, binning);
                    bins
                })
                .reduce(Bins::new, |mut a, b| {
                    a.merge(&b);
                    a
                });
        } else {
            bins.clear(binning.count);
            bins.fill(refs, binning);
        }
        let Some((cost, axis, s)) = bins.best(binning, self.block as u32) else {
            // Unreachable with a positive scale (the extreme centroids land in the end bins),
            // but never worth a panic.
            return if can_leaf { Split::Leaf } else { halve(refs) };
        };
        let area = span.bounds.half_area();
        if can_leaf && area * self.blocks(n) <= area * C_TRAV + cost {
            return Split::Leaf;
        }
        // One copy of the partition per axis: the bin of the split axis is then one lane of
        // `bin_bits`, not a lookup through the stack by a runtime index.
        let s32 = s as u32;
        let (k, lc, rc) = match axis {
            0 => partition(refs, |c| binning.bin_bits(c)[0] < s32),
            1 => partition(refs, |c| binning.bin_bits(c)[1] < s32),
            _ => partition(refs, |c| binning.bin_bits(c)[2] < s32),
        };
        debug_assert!(k > 0 && k < n);
        let left = Span {
            bounds: bins.union(axis, 0..s),
            cent: lc,
        };
        let right = Span {
            bounds: bins.union(axis, s..binning.count),
            cent: rc,
        };
        Split::Inner(k, left, right)
    }

    /// Builds the subtree over `refs` (the primitives from `prim_base` on) into `out`, its
    /// descendants' reserved range (`2 len - 2` slots from slot `out_start`, the root's
    /// children first): returns its root, the number of slots written and its deepest depth.
    pub(super) fn par(
        &self,
        span: Span,
        refs: &mut [Ref],
        prim_base: u32,
        depth: u32,
        out: &mut [Bvh2Node],
        out_start: usize,
    ) -> (Bvh2Node, usize, u32) {
        let n = refs.len();
        if n <= PAR_BUILD {
            let mut task = Task {
                out,
                base: out_start as u32,
                used: 0,
                max_depth: depth,
                scratch: Scratch::new(),
            };
            let root = self.seq(span, refs, prim_base, depth, &mut task);
            return (root, task.used, task.max_depth);
        }
        let Split::Inner(k, ls, rs) = self.split(&span, refs, depth, &mut Scratch::new()) else {
            // Not reached (a parallel node is larger than any leaf), but harmless.
            return (leaf(&span, n, prim_base), 0, depth);
        };
        let (l, r) = refs.split_at_mut(k);
        let (pair, rest) = out.split_at_mut(2);
        let (lo, ro) = rest.split_at_mut(2 * k - 2);
        let ((ln, lu, ld), (rn, ru, rd)) = rayon::join(
            || self.par(ls, l, prim_base, depth + 1, lo, out_start + 2),
            || {
                self.par(
                    rs,
                    r,
                    prim_base + k as u32,
                    depth + 1,
                    ro,
                    out_start + 2 * k,
                )
            },
        );
        // The children's own children start their ranges, which is where they point already.
        pair[0] = ln;
        pair[1] = rn;
        let root = Bvh2Node::new(span.bounds.aabb(), 0, out_start as u32);
        (root, 2 + lu + ru, ld.max(rd))
    }

    /// Builds the subtree over `refs` sequentially, appending its descendants to `task.out`
    /// (children adjacent); returns its root.
    pub(super) fn seq(
        &self,
        span: Span,
        refs: &mut [Ref],
        prim_base: u32,
        depth: u32,
        task: &mut Task,
    ) -> Bvh2Node {
        task.max_depth = task.max_depth.max(depth);
        match self.split(&span, refs, depth, &mut task.scratch) {
            Split::Leaf => leaf(&span, refs.len(), prim_base),
            Split::Inner(k, ls, rs) => {
                let first = task.used;
                task.used += 2;
                let (l, r) = refs.split_at_mut(k);
                task.out[first] = self.seq(ls, l, prim_base, depth + 1, task);
                task.out[first + 1] = self.seq(rs, r, prim_base + k as u32, depth + 1, task);
                Bvh2Node::new(span.bounds.aabb(), 0, task.base + first as u32)
            }
        }
    }
}

/// Comparators of a sorting network of 4 inputs.
const NET4: [(usize, usize); 5] = [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)];

/// Comparators of a sorting network of 8 inputs (19, the fewest known; depth 6).
const NET8: [(usize, usize); 19] = [
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (2, 4),
    (3, 5),
    (1, 4),
    (3, 6),
    (1, 2),
    (3, 4),
    (5, 6),
];

/// The order of `refs` (2 to `SMALL` records) by doubled centroid on each axis, ties in input
/// order (a stable sort), as `orders[axis][rank] = index`; a NaN centroid (an empty box) sorts
/// as +inf.
///
/// One sorting network sorts the three axes at once, lane by lane, on (key, index) pairs, so
/// that ties are broken by index as a stable sort breaks them: without branches, where the
/// insertion sort of each axis mispredicted (its loop was most of the small nodes' time).
pub(super) fn sorted_orders(refs: &[Ref]) -> [[u8; SMALL]; 3] {
    debug_assert!((2..=SMALL).contains(&refs.len()));
    // Unused slots sort last: +inf ties with a real key are broken by their larger index.
    let mut key = [Vec4::INFINITY; SMALL];
    let mut idx: [Vec4; SMALL] = std::array::from_fn(|i| Vec4::splat(i as f32));
    for (k, r) in key.iter_mut().zip(refs) {
        let c = r.centroid2().extend(0.0);
        *k = Vec4::select(c.is_nan_mask(), Vec4::INFINITY, c);
    }
    if refs.len() <= 4 {
        network(&NET4, &mut key, &mut idx);
    } else {
        network(&NET8, &mut key, &mut idx);
    }
    let mut orders = [[0u8; SMALL]; 3];
    for (rank, i) in idx.iter().enumerate() {
        for (axis, order) in orders.iter_mut().enumerate() {
            order[rank] = i[axis] as u8;
        }
    }
    orders
}

/// Runs the comparators `net` over the (key, index) pairs of each lane.
#[inline(always)]
fn network<const L: usize>(
    net: &[(usize, usize); L],
    key: &mut [Vec4; SMALL],
    idx: &mut [Vec4; SMALL],
) {
    for &(a, b) in net {
        let (ka, kb, ia, ib) = (key[a], key[b], idx[a], idx[b]);
        let swap = ka.cmpgt(kb) | (ka.cmpeq(kb) & ia.cmpgt(ib));
        key[a] = Vec4::select(swap, kb, ka);
        key[b] = Vec4::select(swap, ka, kb);
        idx[a] = Vec4::select(swap, ib, ia);
        idx[b] = Vec4::select(swap, ia, ib);
    }
}

/// A subtree built sequentially.
pub(super) struct Task<'a> {
    /// Its descendants' reserved slots.
    pub(super) out: &'a mut [Bvh2Node],
    /// Index of `out[0]` in the whole node array (child indices are written final).
    pub(super) base: u32,
    /// Slots written so far.
    pub(super) used: usize,
    /// Deepest node so far.
    pub(super) max_depth: u32,
    /// Bins for its nodes.
    pub(super) scratch: Box<Scratch>,
}

/// A leaf of `count` primitives from `prim_base`.
pub(super) fn leaf(span: &Span, count: usize, prim_base: u32) -> Bvh2Node {
    Bvh2Node::new(span.bounds.aabb(), count as u32, prim_base)
}

/// Splits `refs` into halves as they lie (for primitives whose centroids all coincide).
pub(super) fn halve(refs: &mut [Ref]) -> Split {
    let k = refs.len() / 2;
    Split::Inner(k, span_of(&refs[..k]), span_of(&refs[k..]))
}

/// Splits `refs` at the object median of the widest centroid axis (bounds the depth).
pub(super) fn median_split(span: &Span, refs: &mut [Ref]) -> Split {
    let extent = span.cent.hi - span.cent.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let k = refs.len() / 2;
    refs.select_nth_unstable_by(k, |a, b| {
        a.centroid2()[axis].total_cmp(&b.centroid2()[axis])
    });
    Split::Inner(k, span_of(&refs[..k]), span_of(&refs[k..]))
}
