//! A parallel binned-SAH builder of obvhs binary BVHs (replaces obvhs' PLOC `build_bvh2`).
//!
//! Top-down: each node bins its primitives' centroids on all three axes, takes the cheapest SAH
//! split (or makes a leaf when that is cheaper and small enough) and partitions a compact array
//! of 32-byte primitive records in place. Large nodes bin in parallel chunks, and the two
//! children of a node above [`PAR_BUILD`] primitives are built with `rayon::join`.
//!
//! Node layout: the descendants of a node with `m` primitives get a reserved range of `2m - 2`
//! slots (its two children first, then the left child's range, then the right child's), so
//! subtrees are written in parallel, with final indices, without knowing each other's size.
//! Subtrees below [`PAR_BUILD`] fill their range from its start and leave its tail unused.
//! Every choice depends on the input only, never on the scheduling, so the tree is the same
//! whatever the thread count. The reserved node array comes zeroed from the allocator (lazily
//! mapped), so its unused tails cost no memory; the only other temporary is the primitive
//! array (32 bytes per primitive).
//!
//! The tree is left with those gaps (unreachable slots) for the collapse into 8-wide nodes,
//! which only follows child indices: closing them was a sequential copy of the whole array
//! that faulted in fresh pages (35 ms of a 1M-triangle build). [`build_bvh2`] closes them, for
//! the tests and for anything that needs a dense obvhs tree.

use glam::{Vec3A, Vec4};
use obvhs::aabb::Aabb;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::{Bvh2, DEFAULT_MAX_STACK_DEPTH};
use rayon::prelude::*;

/// Most bins per axis; a node of `n` primitives uses `4 + n / 8` up to this (from 224 on).
/// One bin per primitive, as this builder had, found trees 0.2 % cheaper by SAH on the
/// 1M-triangle blob for 13 % more of the build's instructions, most of them in the SAH sweep of
/// nodes of 9–256 primitives (Embree bins `4 + n / 20`: 0.8 % costlier trees here).
const MAX_BINS: usize = 32;

/// Cost of visiting an inner node relative to intersecting one primitive, in the SAH. 2 makes
/// leaves of mostly 2–4 triangles on tessellated meshes (1 makes them 1–2, with 30% more nodes;
/// obvhs' leaf collapse uses 3, which makes them 4–6); the SAH cost of the tree is lower than
/// PLOC's whichever of the three measures it.
const C_TRAV: f32 = 2.0;

/// Nodes of at most this many primitives take the exact SAH split (sorting on each axis)
/// instead of binning, which costs less on so few and finds the best split.
const SMALL: usize = 8;

/// Subtrees with more primitives than this build their two children as parallel tasks.
const PAR_BUILD: usize = 8 * 1024;

/// Nodes with at least this many primitives bin them in parallel chunks.
const PAR_BIN: usize = 64 * 1024;

/// Primitives per chunk of parallel binning and of the parallel bounds passes.
const CHUNK: usize = 16 * 1024;

/// Depth from which nodes split at the object median instead: bounds the depth (to this plus
/// log2 of the primitive count) on inputs where SAH splits peel off a few primitives at a time.
const SAH_DEPTH: u32 = 64;

/// Builds a binary BVH over `boxes` (one per primitive, in primitive order) with leaves of at
/// most `max_leaf` (clamped to 1..=255) primitives, chosen by SAH.
///
/// `nodes[0]` is the root; an inner node (`prim_count == 0`) has its children at `first_index`
/// and `first_index + 1`; a leaf's primitives are `primitive_indices[first_index..][..count]`;
/// every box is the exact union of its primitives' boxes. Children come after their parents.
/// No boxes give an empty BVH. The tree depends on the input only, not on the thread count.
///
/// # Panics
///
/// With 2^30 boxes or more (a record keeps 30 bits of index).
#[allow(dead_code)] // the builder's tests and examples/build_bench.rs use the slice form
pub(crate) fn build_bvh2(boxes: &[Aabb], max_leaf: u32) -> Bvh2 {
    let mut bvh = build_bvh2_with(boxes.len(), |i| boxes[i], max_leaf).0;
    close_gaps(&mut bvh);
    bvh
}

/// [`build_bvh2`] over the `n` boxes `box_at(0..n)`, each asked for once (in parallel), so the
/// caller need not hold them in an array of its own: the 32-byte records are the only copy.
///
/// The node array keeps the unused tails of the reserved ranges (see the module doc): nodes
/// not reachable from the root, which is all that differs from [`build_bvh2`]'s tree. Also
/// returns the number of reachable nodes.
pub(crate) fn build_bvh2_with(
    n: usize,
    box_at: impl Fn(usize) -> Aabb + Sync,
    max_leaf: u32,
) -> (Bvh2, usize) {
    if n == 0 {
        return (Bvh2::default(), 0);
    }
    // Node indices (up to 2n - 1) are u32, and a record keeps 30 bits of index.
    assert!(n < INDEX_TAG as usize, "too many primitives for a Bvh2");
    let mut refs: Vec<Ref> = lumen_pages::vec_with_capacity(n);
    refs.par_extend(
        (0..n)
            .into_par_iter()
            .map(|i| Ref::new(&box_at(i), i as u32)),
    );
    let span = span_of(&refs);
    // Zeroed by the allocator: the slots no subtree uses are never touched, so never mapped.
    let mut bvh = Bvh2::zeroed(n);
    // Not advised to use huge pages: its unused tails would then be backed too (measured:
    // 35 MB more at the peak of a 1M-triangle build, and slower).
    let builder = Builder {
        max_leaf: max_leaf.clamp(1, 255) as usize,
    };
    let (root, used, depth) = builder.par(span, &mut refs, 0, 0, &mut bvh.nodes[1..], 1);
    bvh.nodes[0] = root;
    bvh.primitive_indices
        .par_iter_mut()
        .zip(refs.par_iter())
        .for_each(|(o, r)| *o = r.index());
    drop(refs);
    bvh.max_depth = DEFAULT_MAX_STACK_DEPTH.max(depth as usize + 1);
    bvh.children_are_ordered_after_parents = true;
    (bvh, 1 + used)
}

/// Drops the unreachable slots of a tree from [`build_bvh2_with`], children still adjacent
/// and after their parents (breadth first).
fn close_gaps(bvh: &mut Bvh2) {
    if bvh.nodes.is_empty() {
        return;
    }
    let mut dense = vec![bvh.nodes[0]];
    let mut next = 0;
    while next < dense.len() {
        let node = dense[next];
        if node.prim_count == 0 {
            let f = node.first_index as usize;
            dense[next].first_index = dense.len() as u32;
            dense.extend([bvh.nodes[f], bvh.nodes[f + 1]]);
        }
        next += 1;
    }
    bvh.nodes = dense;
}

/// A primitive as the build moves it around: its box and its index, 32 bytes, read as two
/// aligned SSE loads (building the vectors from three floats each was 8 % of the build's
/// instructions).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct Ref {
    /// Box minimum; `w` holds the index's bits, tagged with [`INDEX_TAG`].
    lo: Vec4,
    /// Box maximum; `w` is 0.
    hi: Vec4,
}

/// Set in the bits of `Ref::lo.w` above the index, so that the lane the box arithmetic carries
/// along is never a subnormal float (slow on x86) whatever the index.
const INDEX_TAG: u32 = 1 << 30;

impl Ref {
    /// The record of primitive `index` (below 2^30) with box `b`; `+ 0.0` turns -0.0 into 0.0
    /// so that min/max give the same bits whatever order they combine in.
    fn new(b: &Aabb, index: u32) -> Ref {
        let lo = b.min + 0.0;
        let hi = b.max + 0.0;
        Ref {
            lo: lo.extend(f32::from_bits(index | INDEX_TAG)),
            hi: hi.extend(0.0),
        }
    }

    /// Index of the primitive in the input.
    #[inline(always)]
    fn index(&self) -> u32 {
        self.lo.w.to_bits() & !INDEX_TAG
    }

    /// Box minimum.
    #[inline(always)]
    fn lo(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo)
    }

    /// Box maximum.
    #[inline(always)]
    fn hi(&self) -> Vec3A {
        Vec3A::from_vec4(self.hi)
    }

    /// Twice the centroid (the halving is left out everywhere).
    #[inline(always)]
    fn centroid2(&self) -> Vec3A {
        self.lo() + self.hi()
    }

    /// The box.
    #[inline(always)]
    fn bounds(&self) -> Bounds {
        Bounds {
            lo: self.lo(),
            hi: self.hi(),
        }
    }
}

/// A box, empty when inverted.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    /// Minimum.
    lo: Vec3A,
    /// Maximum.
    hi: Vec3A,
}

impl Bounds {
    /// The empty box, identity of `union`.
    const EMPTY: Bounds = Bounds {
        lo: Vec3A::INFINITY,
        hi: Vec3A::NEG_INFINITY,
    };

    /// Grows to contain point `p`; a NaN `p` (the centroid of an empty box) is ignored
    /// (SSE min/max return their second operand when either is NaN).
    #[inline(always)]
    fn grow(&mut self, p: Vec3A) {
        self.lo = p.min(self.lo);
        self.hi = p.max(self.hi);
    }

    /// Grows to contain the box of `r`.
    #[inline(always)]
    fn grow_ref(&mut self, r: &Ref) {
        self.lo = self.lo.min(r.lo());
        self.hi = self.hi.max(r.hi());
    }

    /// The smallest box containing both.
    #[inline(always)]
    fn union(self, o: Bounds) -> Bounds {
        Bounds {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Half the surface area (what the SAH compares); callers never ask an empty box.
    #[inline(always)]
    fn half_area(&self) -> f32 {
        let d = self.hi - self.lo;
        (d.x + d.y) * d.z + d.x * d.y
    }

    /// As an obvhs box.
    fn aabb(&self) -> Aabb {
        Aabb::new(self.lo, self.hi)
    }
}

/// The primitives of a node: bounds of their boxes and of their (doubled) centroids.
#[derive(Clone, Copy, Debug)]
struct Span {
    /// Union of the boxes.
    bounds: Bounds,
    /// Bounds of `Ref::centroid2`.
    cent: Bounds,
}

/// Box and centroid bounds of `refs` (in parallel chunks when large; min/max do not depend on
/// the order they combine in).
fn span_of(refs: &[Ref]) -> Span {
    let seq = |refs: &[Ref]| {
        let mut s = Span {
            bounds: Bounds::EMPTY,
            cent: Bounds::EMPTY,
        };
        for r in refs {
            s.bounds.grow_ref(r);
            s.cent.grow(r.centroid2());
        }
        s
    };
    if refs.len() < PAR_BIN {
        return seq(refs);
    }
    refs.par_chunks(CHUNK).map(seq).reduce(
        || Span {
            bounds: Bounds::EMPTY,
            cent: Bounds::EMPTY,
        },
        |a, b| Span {
            bounds: a.bounds.union(b.bounds),
            cent: a.cent.union(b.cent),
        },
    )
}

/// How centroids map to bins in one node.
#[derive(Clone, Copy, Debug)]
struct Binning {
    /// Centroid minimum (doubled, like the centroids).
    origin: Vec3A,
    /// Bins per unit of doubled centroid, per axis; 0 on axes that cannot be split.
    scale: Vec3A,
    /// Bins in use per axis.
    count: usize,
}

impl Binning {
    /// Bin coordinates of doubled centroid `c` on each axis: clamped to the bins (a NaN goes
    /// to 0: SSE's max returns its second operand), rounded by adding 2^23 (whose float has an
    /// ulp of 1) and read from the mantissa, which is cheaper than a saturating cast.
    #[inline(always)]
    fn bin_bits(&self, c: Vec3A) -> [u32; 3] {
        let last = (self.count - 1) as f32;
        let t = ((c - self.origin) * self.scale - 0.5)
            .max(Vec3A::ZERO)
            .min(Vec3A::splat(last))
            + (1 << 23) as f32;
        t.to_array().map(|t| t.to_bits() & 0x7f_ffff)
    }

    /// Bin of doubled centroid `c` on each axis, as an index into arrays of `B >= count` bins
    /// (a power of two): the mask changes no index (they are below `count`), but it lets the
    /// compiler drop the bounds checks of the bin updates.
    #[inline(always)]
    fn bins<const B: usize>(&self, c: Vec3A) -> [usize; 3] {
        const { assert!(B.is_power_of_two()) };
        self.bin_bits(c).map(|b| b as usize & (B - 1))
    }

    /// Bin of doubled centroid `c` on `axis` (the one `bins` gives).
    #[inline(always)]
    fn bin(&self, c: Vec3A, axis: usize) -> usize {
        self.bin_bits(c)[axis] as usize
    }
}

/// Bins per axis: the union of each bin's boxes and its primitive count.
#[derive(Clone, Copy, Debug)]
struct Bins<const B: usize> {
    /// Union of the boxes in each bin.
    bounds: [[Bounds; B]; 3],
    /// Primitives in each bin.
    counts: [[u32; B]; 3],
}

impl<const B: usize> Bins<B> {
    /// Empty bins.
    fn new() -> Self {
        Bins {
            bounds: [[Bounds::EMPTY; B]; 3],
            counts: [[0; B]; 3],
        }
    }

    /// Empties the first `count` bins of each axis (the others stay unused).
    fn clear(&mut self, count: usize) {
        for axis in 0..3 {
            self.bounds[axis][..count].fill(Bounds::EMPTY);
            self.counts[axis][..count].fill(0);
        }
    }

    /// Adds `refs` binned by `binning`.
    fn fill(&mut self, refs: &[Ref], binning: &Binning) {
        if refs.len() < 256 {
            for r in refs {
                self.add(r, binning);
            }
            return;
        }
        // Neighbours in a mesh mostly land in the same bins: alternating two sets of bins
        // halves the chains of dependent updates through the same bin.
        let mut odd = Bins::<B>::new();
        let mut pairs = refs.chunks_exact(2);
        for p in &mut pairs {
            self.add(&p[0], binning);
            odd.add(&p[1], binning);
        }
        for r in pairs.remainder() {
            self.add(r, binning);
        }
        self.merge(&odd);
    }

    /// Adds one primitive.
    #[inline(always)]
    fn add(&mut self, r: &Ref, binning: &Binning) {
        let (lo, hi) = (r.lo(), r.hi());
        let b = binning.bins::<B>(lo + hi);
        for (axis, &i) in b.iter().enumerate() {
            let bin = &mut self.bounds[axis][i];
            bin.lo = bin.lo.min(lo);
            bin.hi = bin.hi.max(hi);
            self.counts[axis][i] += 1;
        }
    }

    /// Adds bins `o` (exact and order-independent: min, max and integer counts).
    fn merge(&mut self, o: &Self) {
        for axis in 0..3 {
            for i in 0..B {
                self.bounds[axis][i] = self.bounds[axis][i].union(o.bounds[axis][i]);
                self.counts[axis][i] += o.counts[axis][i];
            }
        }
    }

    /// The cheapest split: (SAH cost without the node's own term, axis, first right bin).
    ///
    /// The three axes are swept side by side: their chains of box unions are independent, so
    /// they overlap (one axis after the other, the sweep of a node of 9–32 primitives took
    /// as long as binning them). Ties keep the lowest axis, then the lowest bin.
    fn best(&self, binning: &Binning) -> Option<(f32, usize, usize)> {
        let nb = binning.count;
        // Right-side costs for each first right bin, from the right.
        let mut right_cost = [[0f32; 3]; B];
        let mut acc = [Bounds::EMPTY; 3];
        let mut n = [0u32; 3];
        for s in (1..nb).rev() {
            for axis in 0..3 {
                acc[axis] = acc[axis].union(self.bounds[axis][s]);
                n[axis] += self.counts[axis][s];
                right_cost[s][axis] = if n[axis] == 0 {
                    f32::INFINITY
                } else {
                    acc[axis].half_area() * n[axis] as f32
                };
            }
        }
        // Each axis's cheapest first right bin (strictly lower: ties keep the first).
        let mut best = [(f32::INFINITY, 0usize); 3];
        let mut acc = [Bounds::EMPTY; 3];
        let mut n = [0u32; 3];
        for (s, right) in right_cost.iter().enumerate().take(nb).skip(1) {
            for axis in 0..3 {
                acc[axis] = acc[axis].union(self.bounds[axis][s - 1]);
                n[axis] += self.counts[axis][s - 1];
                if n[axis] == 0 {
                    continue;
                }
                let cost = acc[axis].half_area() * n[axis] as f32 + right[axis];
                if cost < best[axis].0 {
                    best[axis] = (cost, s);
                }
            }
        }
        let mut found: Option<(f32, usize, usize)> = None;
        for (axis, &(cost, s)) in best.iter().enumerate() {
            // An axis without extent has all its primitives in bin 0.
            if binning.scale[axis] != 0.0 && cost < found.map_or(f32::INFINITY, |b| b.0) {
                found = Some((cost, axis, s));
            }
        }
        found
    }

    /// Union of the boxes in bins `range` of `axis`.
    fn union(&self, axis: usize, range: std::ops::Range<usize>) -> Bounds {
        self.bounds[axis][range]
            .iter()
            .fold(Bounds::EMPTY, |a, b| a.union(*b))
    }
}

/// Splits `refs` in place into `refs[..k]` and `refs[k..]` by `is_left` (Hoare partition),
/// returning `k` and the doubled-centroid bounds of each side.
fn partition(refs: &mut [Ref], is_left: impl Fn(Vec3A) -> bool) -> (usize, Bounds, Bounds) {
    let (mut lc, mut rc) = (Bounds::EMPTY, Bounds::EMPTY);
    let (mut i, mut j) = (0, refs.len());
    loop {
        // Each record is classified exactly once, so each side's bounds see each record once.
        while i < j {
            let c = refs[i].centroid2();
            if !is_left(c) {
                break;
            }
            lc.grow(c);
            i += 1;
        }
        while i < j {
            let c = refs[j - 1].centroid2();
            if is_left(c) {
                break;
            }
            rc.grow(c);
            j -= 1;
        }
        if i >= j {
            return (i, lc, rc);
        }
        // refs[i] belongs right and refs[j - 1] left, neither counted yet.
        rc.grow(refs[i].centroid2());
        lc.grow(refs[j - 1].centroid2());
        refs.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

/// What a node becomes.
enum Split {
    /// A leaf of all its primitives.
    Leaf,
    /// An inner node: the first `.0` primitives (after partitioning) go left.
    Inner(usize, Span, Span),
}

/// Bins reused by every node of a task, one set per size class (small nodes only clear the few
/// bins they use).
struct Scratch {
    /// Up to 8 bins per axis.
    small: Bins<8>,
    /// Up to 16 bins per axis.
    medium: Bins<16>,
    /// Up to `MAX_BINS` bins per axis.
    large: Bins<MAX_BINS>,
}

impl Scratch {
    /// Fresh bins (on the heap: a few kB that recursion frames need not carry).
    fn new() -> Box<Scratch> {
        Box::new(Scratch {
            small: Bins::new(),
            medium: Bins::new(),
            large: Bins::new(),
        })
    }
}

/// The build's settings.
struct Builder {
    /// Most primitives per leaf.
    max_leaf: usize,
}

impl Builder {
    /// Decides the node over `refs` (bounded by `span`, at `depth`), partitioning `refs` when
    /// it splits.
    fn split(&self, span: &Span, refs: &mut [Ref], depth: u32, scratch: &mut Scratch) -> Split {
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
    fn split_small(&self, span: &Span, refs: &mut [Ref]) -> Split {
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
            if can_leaf && area * 2.0 <= area * C_TRAV + cost {
                return Split::Leaf;
            }
            return Split::Inner(1, a, b);
        }
        if can_leaf {
            // Every split costs at least the sum of the primitives' own areas (each lies in
            // one child, whose box contains its box), so when even that bound makes a leaf
            // cheaper, the sorts below would find the same leaf. The margin covers the
            // rounding of both sums (a few ulps), so the tree is the one they would make.
            let own: f32 = refs.iter().map(|r| r.bounds().half_area()).sum();
            if area * n as f32 <= area * C_TRAV + own * (1.0 - 1e-5) {
                return Split::Leaf;
            }
        }
        let mut boxes = [Bounds::EMPTY; SMALL];
        let mut cents = [Vec3A::ZERO; SMALL];
        for (i, r) in refs.iter().enumerate() {
            boxes[i] = r.bounds();
            cents[i] = r.centroid2();
        }
        // (cost, left count, primitive order on the best axis)
        let mut best = (f32::INFINITY, 0, [0u8; SMALL]);
        for axis in 0..3 {
            let mut order = [0u8; SMALL];
            // Insertion sort: stable, so ties keep the input order (deterministic).
            let key = cents.map(|c| c[axis]);
            for i in 1..n {
                let k = key[i];
                let mut j = i;
                while j > 0 && key[order[j - 1] as usize] > k {
                    order[j] = order[j - 1];
                    j -= 1;
                }
                order[j] = i as u8;
            }
            let mut right_cost = [0f32; SMALL];
            let mut acc = Bounds::EMPTY;
            for k in (1..n).rev() {
                acc = acc.union(boxes[order[k] as usize]);
                right_cost[k] = acc.half_area() * (n - k) as f32;
            }
            let mut acc = Bounds::EMPTY;
            for k in 1..n {
                acc = acc.union(boxes[order[k - 1] as usize]);
                let cost = acc.half_area() * k as f32 + right_cost[k];
                if cost < best.0 {
                    best = (cost, k, order);
                }
            }
        }
        let (cost, k, order) = best;
        if can_leaf && area * n as f32 <= area * C_TRAV + cost {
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
    fn split_binned<const B: usize>(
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
        let Some((cost, axis, s)) = bins.best(binning) else {
            // Unreachable with a positive scale (the extreme centroids land in the end bins),
            // but never worth a panic.
            return if can_leaf { Split::Leaf } else { halve(refs) };
        };
        let area = span.bounds.half_area();
        if can_leaf && area * n as f32 <= area * C_TRAV + cost {
            return Split::Leaf;
        }
        let (k, lc, rc) = partition(refs, |c| binning.bin(c, axis) < s);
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
    fn par(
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
    fn seq(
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

/// A subtree built sequentially.
struct Task<'a> {
    /// Its descendants' reserved slots.
    out: &'a mut [Bvh2Node],
    /// Index of `out[0]` in the whole node array (child indices are written final).
    base: u32,
    /// Slots written so far.
    used: usize,
    /// Deepest node so far.
    max_depth: u32,
    /// Bins for its nodes.
    scratch: Box<Scratch>,
}

/// A leaf of `count` primitives from `prim_base`.
fn leaf(span: &Span, count: usize, prim_base: u32) -> Bvh2Node {
    Bvh2Node::new(span.bounds.aabb(), count as u32, prim_base)
}

/// Splits `refs` into halves as they lie (for primitives whose centroids all coincide).
fn halve(refs: &mut [Ref]) -> Split {
    let k = refs.len() / 2;
    Split::Inner(k, span_of(&refs[..k]), span_of(&refs[k..]))
}

/// Splits `refs` at the object median of the widest centroid axis (bounds the depth).
fn median_split(span: &Span, refs: &mut [Ref]) -> Split {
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

/// SAH cost of `bvh` normalised by its root's half area: inner nodes cost `c_trav`, each
/// primitive 1. Measures a tree's quality (the tests and `examples/build_bench.rs`).
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn sah_cost(bvh: &Bvh2, c_trav: f64) -> f64 {
    let cost: f64 = bvh
        .nodes
        .iter()
        .map(|n| {
            let a = n.aabb.half_area() as f64;
            if n.prim_count > 0 {
                a * n.prim_count as f64
            } else {
                a * c_trav
            }
        })
        .sum();
    cost / bvh.nodes[0].aabb.half_area() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::Rng;
    use glam::Vec3;
    use std::collections::HashSet;
    use std::time::Duration;

    /// Boxes of `n` random triangles of side about `size` in the unit cube.
    fn triangles(n: usize, size: f32, seed: u64) -> Vec<Aabb> {
        let mut rng = Rng::new(seed);
        let mut unit = move || rng.vec_in_box(Vec3::ZERO, Vec3::ONE);
        (0..n)
            .map(|_| {
                let c = unit();
                let v = [(); 3].map(|_| Vec3A::from(c + (unit() - 0.5) * size));
                Aabb::from_points(&v)
            })
            .collect()
    }

    /// Checks everything the collapser relies on, plus obvhs' own validation; returns the
    /// leaf sizes.
    fn check(bvh: &Bvh2, boxes: &[Aabb], max_leaf: u32) -> Vec<u32> {
        let n = boxes.len();
        assert_eq!(bvh.primitive_indices.len(), n);
        let set: HashSet<u32> = bvh.primitive_indices.iter().copied().collect();
        assert_eq!(set.len(), n, "primitive_indices is not a permutation");
        assert!(set.iter().all(|&i| (i as usize) < n));
        let mut leaves = Vec::new();
        let mut seen = vec![false; bvh.nodes.len()];
        let mut prim_seen = vec![false; n];
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            assert!(!seen[i], "node {i} reached twice");
            seen[i] = true;
            let node = &bvh.nodes[i];
            if node.prim_count > 0 {
                assert!(node.prim_count <= max_leaf.clamp(1, 255));
                let range =
                    node.first_index as usize..(node.first_index + node.prim_count) as usize;
                let mut b = Aabb::empty();
                for &p in &bvh.primitive_indices[range] {
                    assert!(!prim_seen[p as usize]);
                    prim_seen[p as usize] = true;
                    b = b.union(&boxes[p as usize]);
                }
                assert_eq!(b, node.aabb, "leaf {i} bounds");
                leaves.push(node.prim_count);
            } else {
                let f = node.first_index as usize;
                assert!(f > i && f + 1 < bvh.nodes.len(), "children of {i} after it");
                let b = bvh.nodes[f].aabb.union(&bvh.nodes[f + 1].aabb);
                assert_eq!(b, node.aabb, "inner {i} bounds");
                stack.extend([f, f + 1]);
            }
        }
        assert!(seen.iter().all(|&s| s), "unreachable nodes");
        assert!(prim_seen.iter().all(|&s| s));
        bvh.validate(boxes, false, true);
        leaves
    }

    /// Builds on a pool of `threads` threads.
    fn build_on(threads: usize, boxes: &[Aabb], max_leaf: u32) -> Bvh2 {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
            .install(|| build_bvh2(boxes, max_leaf))
    }

    /// Node-by-node equality (Bvh2Node has no PartialEq).
    fn same(a: &Bvh2, b: &Bvh2) -> bool {
        a.primitive_indices == b.primitive_indices
            && a.nodes.len() == b.nodes.len()
            && a.nodes.iter().zip(&b.nodes).all(|(x, y)| {
                x.aabb == y.aabb && x.prim_count == y.prim_count && x.first_index == y.first_index
            })
    }

    #[test]
    fn random_boxes_valid() {
        for (n, max_leaf) in [(10, 4), (100, 1), (1000, 4), (5000, 8), (30_000, 255)] {
            let boxes = triangles(n, 0.05, n as u64);
            let bvh = build_bvh2(&boxes, max_leaf);
            let leaves = check(&bvh, &boxes, max_leaf);
            assert_eq!(leaves.iter().sum::<u32>() as usize, n);
            // The tree the collapse reads is this one with gaps: as many reachable nodes.
            let (gapped, reachable) = build_bvh2_with(n, |i| boxes[i], max_leaf);
            assert_eq!(reachable, bvh.nodes.len());
            assert_eq!(gapped.nodes.len(), 2 * n - 1);
            assert_eq!(gapped.primitive_indices, bvh.primitive_indices);
        }
    }

    #[test]
    fn tiny_inputs() {
        assert!(build_bvh2(&[], 4).nodes.is_empty());
        for n in 1..=3 {
            let boxes = triangles(n, 0.1, 7);
            let bvh = build_bvh2(&boxes, 4);
            check(&bvh, &boxes, 4);
            if n == 1 {
                assert_eq!(bvh.nodes.len(), 1);
                assert_eq!(bvh.nodes[0].prim_count, 1);
            }
            // One primitive per leaf forces a full binary tree.
            let bvh = build_bvh2(&boxes, 1);
            assert_eq!(bvh.nodes.len(), 2 * n - 1);
            check(&bvh, &boxes, 1);
        }
    }

    #[test]
    fn identical_boxes() {
        let b = Aabb::new(Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(2.0, 3.0, 5.0));
        let boxes = vec![b; 1000];
        for max_leaf in [1, 4, 255] {
            let bvh = build_bvh2(&boxes, max_leaf);
            check(&bvh, &boxes, max_leaf);
        }
        // Point boxes (all at one point, and at -0.0 / 0.0) too.
        let p = Aabb::from_point(Vec3A::ZERO);
        let q = Aabb::from_point(Vec3A::new(-0.0, 0.0, -0.0));
        let boxes: Vec<Aabb> = (0..500).map(|i| if i % 2 == 0 { p } else { q }).collect();
        check(&build_bvh2(&boxes, 4), &boxes, 4);
    }

    #[test]
    fn empty_boxes() {
        // Inverted boxes (their centroids are NaN) among real ones, and alone.
        let mut boxes = triangles(3000, 0.05, 9);
        for b in boxes.iter_mut().step_by(7) {
            *b = Aabb::empty();
        }
        for max_leaf in [1, 4] {
            check(&build_bvh2(&boxes, max_leaf), &boxes, max_leaf);
        }
        let boxes = vec![Aabb::empty(); 100];
        check(&build_bvh2(&boxes, 4), &boxes, 4);
    }

    #[test]
    fn degenerate_layouts() {
        // Centroids on a line, on a plane, and spread exponentially (SAH peels one at a time:
        // the depth limit has to hold).
        let line: Vec<Aabb> = (0..3000)
            .map(|i| {
                let x = i as f32 * 0.01;
                Aabb::new(Vec3A::new(x, 0.0, 0.0), Vec3A::new(x + 0.02, 0.01, 0.01))
            })
            .collect();
        let mut rng = Rng::new(3);
        let plane: Vec<Aabb> = (0..3000)
            .map(|_| {
                let p = Vec3A::new(rng.f32(), rng.f32(), 0.5);
                Aabb::new(p, p + Vec3A::new(0.01, 0.01, 0.0))
            })
            .collect();
        let expo: Vec<Aabb> = (0..2000)
            .map(|i| Aabb::from_point(Vec3A::new(1.01f32.powi(i), 0.0, 0.0)))
            .collect();
        for boxes in [&line, &plane, &expo] {
            for max_leaf in [1, 4] {
                let bvh = build_bvh2(boxes, max_leaf);
                check(&bvh, boxes, max_leaf);
                assert!(bvh.depth(0) < SAH_DEPTH as usize + 16);
            }
        }
    }

    #[test]
    fn large_deterministic() {
        // Above PAR_BUILD and PAR_BIN, so the parallel paths run.
        let boxes = triangles(200_000, 0.01, 11);
        let a = build_on(2, &boxes, 4);
        check(&a, &boxes, 4);
        let b = build_on(2, &boxes, 4);
        let c = build_on(1, &boxes, 4);
        let d = build_on(3, &boxes, 4);
        assert!(same(&a, &b) && same(&a, &c) && same(&a, &d));
    }

    #[test]
    fn quality_vs_obvhs_fast_build() {
        let boxes = triangles(50_000, 0.02, 5);
        let params = obvhs::BvhBuildParams::fast_build();
        let theirs = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Duration::default());
        let ours = build_bvh2(&boxes, 8);
        check(&ours, &boxes, 8);
        for c_trav in [1.0, 3.0] {
            let (o, t) = (sah_cost(&ours, c_trav), sah_cost(&theirs, c_trav));
            assert!(o <= t * 1.05, "SAH (c_trav {c_trav}) {o} vs obvhs {t}");
        }
    }
}
