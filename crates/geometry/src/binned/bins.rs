//! Binning: the centroid bins of a node on all three axes, the SAH sweep over them, and
//! the in-place partition of the records by the chosen split.

use glam::Vec3A;

use super::refs::{Bounds, Ref};

/// How centroids map to bins in one node.
#[derive(Clone, Copy, Debug)]
pub(super) struct Binning {
    /// Centroid minimum (doubled, like the centroids).
    pub(super) origin: Vec3A,
    /// Bins per unit of doubled centroid, per axis; 0 on axes that cannot be split.
    pub(super) scale: Vec3A,
    /// Bins in use per axis.
    pub(super) count: usize,
}

impl Binning {
    /// Bin coordinates of doubled centroid `c` on each axis: clamped to the bins (a NaN goes
    /// to 0: SSE's max returns its second operand), rounded by adding 2^23 (whose float has an
    /// ulp of 1) and read from the mantissa, which is cheaper than a saturating cast.
    #[inline(always)]
    pub(super) fn bin_bits(&self, c: Vec3A) -> [u32; 3] {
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
    pub(super) fn bins<const B: usize>(&self, c: Vec3A) -> [usize; 3] {
        const { assert!(B.is_power_of_two()) };
        self.bin_bits(c).map(|b| b as usize & (B - 1))
    }
}

/// Bins per axis: the union of each bin's boxes and its primitive count.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bins<const B: usize> {
    /// Union of the boxes in each bin.
    pub(super) bounds: [[Bounds; B]; 3],
    /// Primitives in each bin.
    pub(super) counts: [[u32; B]; 3],
}

impl<const B: usize> Bins<B> {
    /// Empty bins.
    pub(super) fn new() -> Self {
        Bins {
            bounds: [[Bounds::EMPTY; B]; 3],
            counts: [[0; B]; 3],
        }
    }

    /// Empties the first `count` bins of each axis (the others stay unused).
    pub(super) fn clear(&mut self, count: usize) {
        for axis in 0..3 {
            self.bounds[axis][..count].fill(Bounds::EMPTY);
            self.counts[axis][..count].fill(0);
        }
    }

    /// Adds `refs` binned by `binning`.
    pub(super) fn fill(&mut self, refs: &[Ref], binning: &Binning) {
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
    pub(super) fn add(&mut self, r: &Ref, binning: &Binning) {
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
    pub(super) fn merge(&mut self, o: &Self) {
        for axis in 0..3 {
            for i in 0..B {
                self.bounds[axis][i] = self.bounds[axis][i].union(o.bounds[axis][i]);
                self.counts[axis][i] += o.counts[axis][i];
            }
        }
    }

    /// The cheapest split: (SAH cost without the node's own term, axis, first right bin), each
    /// side's primitives counted in blocks of `block`.
    ///
    /// The three axes are swept side by side: their chains of box unions are independent, so
    /// they overlap (one axis after the other, the sweep of a node of 9–32 primitives took
    /// as long as binning them). Ties keep the lowest axis, then the lowest bin.
    pub(super) fn best(&self, binning: &Binning, block: u32) -> Option<(f32, usize, usize)> {
        let blocks = |n: u32| n.div_ceil(block) as f32;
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
                    acc[axis].half_area() * blocks(n[axis])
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
                let cost = acc[axis].half_area() * blocks(n[axis]) + right[axis];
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
    pub(super) fn union(&self, axis: usize, range: std::ops::Range<usize>) -> Bounds {
        self.bounds[axis][range]
            .iter()
            .fold(Bounds::EMPTY, |a, b| a.union(*b))
    }
}

/// Splits `refs` in place into `refs[..k]` and `refs[k..]` by `is_left` (Hoare partition),
/// returning `k` and the doubled-centroid bounds of each side.
pub(super) fn partition(
    refs: &mut [Ref],
    is_left: impl Fn(Vec3A) -> bool,
) -> (usize, Bounds, Bounds) {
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
