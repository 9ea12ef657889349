//! The builder's primitive records (32 bytes: box and index), the bounds it grows from
//! them, and the span of a node (its records' box and centroid box).

use glam::{Vec3A, Vec4};
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use super::{CHUNK, PAR_BIN};

/// A primitive as the build moves it around: its box and its index, 32 bytes, read as two
/// aligned SSE loads (building the vectors from three floats each was 8 % of the build's
/// instructions).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(super) struct Ref {
    /// Box minimum; `w` holds the index's bits, tagged with [`INDEX_TAG`].
    pub(super) lo: Vec4,
    /// Box maximum; `w` is 0.
    pub(super) hi: Vec4,
}

/// Set in the bits of `Ref::lo.w` above the index, so that the lane the box arithmetic carries
/// along is never a subnormal float (slow on x86) whatever the index.
pub(super) const INDEX_TAG: u32 = 1 << 30;

impl Ref {
    /// The record of primitive `index` (below 2^30) with box `b`; `+ 0.0` turns -0.0 into 0.0
    /// so that min/max give the same bits whatever order they combine in.
    pub(super) fn new(b: &Aabb, index: u32) -> Ref {
        let lo = b.min + 0.0;
        let hi = b.max + 0.0;
        Ref {
            lo: lo.extend(f32::from_bits(index | INDEX_TAG)),
            hi: hi.extend(0.0),
        }
    }

    /// Index of the primitive in the input.
    #[inline(always)]
    pub(super) fn index(&self) -> u32 {
        self.lo.w.to_bits() & !INDEX_TAG
    }

    /// Box minimum.
    #[inline(always)]
    pub(super) fn lo(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo)
    }

    /// Box maximum.
    #[inline(always)]
    pub(super) fn hi(&self) -> Vec3A {
        Vec3A::from_vec4(self.hi)
    }

    /// Twice the centroid (the halving is left out everywhere).
    #[inline(always)]
    pub(super) fn centroid2(&self) -> Vec3A {
        self.lo() + self.hi()
    }

    /// The box.
    #[inline(always)]
    pub(super) fn bounds(&self) -> Bounds {
        Bounds {
            lo: self.lo(),
            hi: self.hi(),
        }
    }
}

/// A box, empty when inverted.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bounds {
    /// Minimum.
    pub(super) lo: Vec3A,
    /// Maximum.
    pub(super) hi: Vec3A,
}

impl Bounds {
    /// The empty box, identity of `union`.
    pub(super) const EMPTY: Bounds = Bounds {
        lo: Vec3A::INFINITY,
        hi: Vec3A::NEG_INFINITY,
    };

    /// Grows to contain point `p`; a NaN `p` (the centroid of an empty box) is ignored
    /// (SSE min/max return their second operand when either is NaN).
    #[inline(always)]
    pub(super) fn grow(&mut self, p: Vec3A) {
        self.lo = p.min(self.lo);
        self.hi = p.max(self.hi);
    }

    /// Grows to contain the box of `r`.
    #[inline(always)]
    pub(super) fn grow_ref(&mut self, r: &Ref) {
        self.lo = self.lo.min(r.lo());
        self.hi = self.hi.max(r.hi());
    }

    /// The smallest box containing both.
    #[inline(always)]
    pub(super) fn union(self, o: Bounds) -> Bounds {
        Bounds {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Half the surface area (what the SAH compares); callers never ask an empty box.
    #[inline(always)]
    pub(super) fn half_area(&self) -> f32 {
        let d = self.hi - self.lo;
        (d.x + d.y) * d.z + d.x * d.y
    }

    /// As an obvhs box.
    pub(super) fn aabb(&self) -> Aabb {
        Aabb::new(self.lo, self.hi)
    }
}

/// The primitives of a node: bounds of their boxes and of their (doubled) centroids.
#[derive(Clone, Copy, Debug)]
pub(super) struct Span {
    /// Union of the boxes.
    pub(super) bounds: Bounds,
    /// Bounds of `Ref::centroid2`.
    pub(super) cent: Bounds,
}

/// One record per box `box_at(0..n)`, each asked for once, in parallel (`n` below
/// [`INDEX_TAG`], as both builders check).
pub(super) fn records(n: usize, box_at: impl Fn(usize) -> Aabb + Sync) -> Vec<Ref> {
    let mut refs: Vec<Ref> = lumen_pages::vec_with_capacity(n);
    refs.par_extend(
        (0..n)
            .into_par_iter()
            .map(|i| Ref::new(&box_at(i), i as u32)),
    );
    refs
}

/// Box and centroid bounds of `refs` (in parallel chunks when large; min/max do not depend on
/// the order they combine in).
pub(super) fn span_of(refs: &[Ref]) -> Span {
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
