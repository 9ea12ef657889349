//! Traversal of the 8-wide BVH: the node test, the nearest-hit and any-hit walks, and the
//! leaf tests.
//!
//! The walks are written so that the processor can run ahead (tinybvh's "branchy" kernels):
//! a ray's direction signs pick one of eight specialised node tests (each child box in one
//! 8-lane test, one AVX instruction per plane where the CPU has AVX2, see `crate::wide`), and
//! the nearest-hit walk pushes the children a node test hits in the order the node stores for
//! that octant, farthest first, each behind a branch on its bit of the hit mask. The child
//! indices and their order are read from the node alone, so when those branches are predicted
//! the next node's address is known before the slab test has finished and its fetch starts
//! early. Leaves go on the stack like inner nodes, so they are tested in that order and skipped
//! once beyond the nearest hit. Rays with a zero direction component take the generic test,
//! which treats those axes as an exact containment test.
//!
//! None of this changes an answer: every primitive test is the same IEEE computation whatever
//! the order, the nearest hit is the nearest t with ties to the lowest PrimId, and the node
//! tests are conservative.

use super::bvh::{
    Best, Bvh, LeafCounts, Node8, EXTERNAL_SLOT, FAR_SLACK, INNER, NO_PRIM, NO_SLOT, SPHERE_SLOT,
    WIDTH,
};
use super::shapes::{
    block_triangle, sphere_t, triangle_t, triangles_intersect, PreparedRay, BLOCK,
};
use super::{Real, Vec3, Vec4};
use crate::PrimId;

/// Every lane of a block.
const ALL_LANES: u32 = (1 << BLOCK) - 1;

/// The bit mask of the lanes of a block where `f` holds.
#[inline(always)]
fn lane_mask(f: impl Fn(usize) -> bool) -> u32 {
    (0..BLOCK).fold(0, |m, l| m | (f(l) as u32) << l)
}

/// A pending node or leaf of a walk: a node's child word and meta, and its entry distance.
#[derive(Clone, Copy, Debug)]
pub(super) struct Entry {
    t: Real,
    child: u32,
    meta: u8,
}

impl Entry {
    const EMPTY: Entry = Entry {
        t: 0.0,
        child: 0,
        meta: INNER,
    };
}

thread_local! {
    /// Each thread's traversal stack, kept from ray to ray: a fresh array per ray would be
    /// zeroed every time (measured: 3.5 % of the instructions of a render).
    static STACK: std::cell::Cell<Vec<Entry>> = const { std::cell::Cell::new(Vec::new()) };
}

/// `a > b ? a : b`, as SSE's `maxps` (and glam's `Vec4::max`) computes it.
#[inline(always)]
fn max_(a: Real, b: Real) -> Real {
    if a > b {
        a
    } else {
        b
    }
}

/// `a < b ? a : b`, as SSE's `minps` computes it.
#[inline(always)]
fn min_(a: Real, b: Real) -> Real {
    if a < b {
        a
    } else {
        b
    }
}

/// The bit mask of the children where `f` holds (for the zero axes of the generic test).
#[inline(always)]
fn mask8(f: impl Fn(usize) -> bool) -> u32 {
    let mut m = 0;
    for i in 0..WIDTH {
        m |= (f(i) as u32) << i;
    }
    m
}

/// A node test's result: each child's entry distance, NaN for a child the ray cannot cross
/// (its box test is conservative, and no entry distance is NaN), and the mask of the others.
///
/// The entries are made in one 8-lane expression (the children's distances, the comparison
/// with the far ones, the select), which the compiler keeps in vector registers, 256 bits wide
/// under AVX2; a bit mask made lane by lane is not, so the mask is read off the entries, four at
/// a time, as SSE's `movmskps` does.
#[inline(always)]
fn entries(
    t_near: &[Real; WIDTH],
    t_far: &[Real; WIDTH],
    inside: impl Fn(usize) -> bool,
) -> (u32, [Real; WIDTH]) {
    let entry: [Real; WIDTH] = std::array::from_fn(|i| {
        if t_near[i] <= t_far[i] * FAR_SLACK && inside(i) {
            t_near[i]
        } else {
            Real::NAN
        }
    });
    let half = |h: usize| {
        !Vec4::from_slice(&entry[4 * h..4 * h + 4])
            .is_nan_mask()
            .bitmask()
            & 0xf
    };
    (half(0) | half(1) << 4, entry)
}

/// Narrows eight children's `[t_near, t_far]` to their slabs between the `near` and `far`
/// planes of one axis.
#[inline(always)]
fn slab(
    t_near: &mut [Real; WIDTH],
    t_far: &mut [Real; WIDTH],
    (near, far): (&[Real; WIDTH], &[Real; WIDTH]),
    o: Real,
    inv: Real,
) {
    for i in 0..WIDTH {
        t_near[i] = max_(t_near[i], (near[i] - o) * inv);
        t_far[i] = min_(t_far[i], (far[i] - o) * inv);
    }
}

/// The planes a ray meets first and last on `axis`: direction-dependent (not min/max of both),
/// so an empty slot's inverted box gives t_near = +inf > t_far = -inf and is never entered.
#[inline(always)]
fn planes(n: &Node8, axis: usize, negative: bool) -> (&[Real; WIDTH], &[Real; WIDTH]) {
    if negative {
        (&n.max[axis], &n.min[axis])
    } else {
        (&n.min[axis], &n.max[axis])
    }
}

/// A conservative test of a node's eight child boxes against one ray.
pub(super) trait ChildTest {
    /// Bit i of the mask is set when child i may be crossed within `[0, t_max]`; also the
    /// (lower-bound) entry distances, NaN where the bit is clear (see [`entries`]).
    fn test(&self, n: &Node8, t_max: Real) -> (u32, [Real; WIDTH]);

    /// The ray's octant (bit k: the direction's component k is negative), which picks the
    /// node's child order.
    fn octant(&self) -> usize;
}

/// Per-ray data of the generic node test, computed once per ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    o: [Real; 3],
    inv: [Real; 3],
    /// Per axis: the direction is negative, so the near plane is the box's max.
    neg: [bool; 3],
    /// Axes whose direction component is zero (or so small its inverse overflows).
    zero: [bool; 3],
    any_zero: bool,
}

impl BoxRay {
    #[inline]
    pub(crate) fn new(r: &PreparedRay) -> BoxRay {
        let inv = r.d.recip();
        let zero = [!inv.x.is_finite(), !inv.y.is_finite(), !inv.z.is_finite()];
        // The inverse of a zero axis is never used, but keep it finite anyway.
        let inv = Vec3::select(inv.is_finite_mask(), inv, Vec3::ZERO);
        BoxRay {
            o: r.o.to_array(),
            inv: inv.to_array(),
            neg: [r.d.x < 0.0, r.d.y < 0.0, r.d.z < 0.0],
            zero,
            any_zero: zero.iter().any(|&z| z),
        }
    }
}

impl ChildTest for BoxRay {
    #[inline(always)]
    fn test(&self, n: &Node8, t_max: Real) -> (u32, [Real; WIDTH]) {
        let mut t_near = [0.0; WIDTH];
        let mut t_far = [t_max; WIDTH];
        let mut inside = u32::MAX;
        for axis in 0..3 {
            let o = self.o[axis];
            if self.zero[axis] {
                // The ray never moves along this axis: the slab is all or nothing.
                inside &= mask8(|i| n.min[axis][i] <= o && n.max[axis][i] >= o);
            } else {
                let p = planes(n, axis, self.neg[axis]);
                slab(&mut t_near, &mut t_far, p, o, self.inv[axis]);
            }
        }
        entries(&t_near, &t_far, |i| inside & (1 << i) != 0)
    }

    #[inline(always)]
    fn octant(&self) -> usize {
        self.neg[0] as usize | (self.neg[1] as usize) << 1 | (self.neg[2] as usize) << 2
    }
}

/// The node test of a ray without zero direction components in octant `O` (bit k: component
/// k negative): the generic test's operations, with its planes chosen at compile time.
#[derive(Clone, Copy, Debug)]
struct OctantRay<const O: usize> {
    o: [Real; 3],
    inv: [Real; 3],
}

impl<const O: usize> OctantRay<O> {
    #[inline(always)]
    fn new(br: &BoxRay) -> Self {
        debug_assert!(!br.any_zero && br.octant() == O);
        OctantRay {
            o: br.o,
            inv: br.inv,
        }
    }
}

impl<const O: usize> ChildTest for OctantRay<O> {
    #[inline(always)]
    fn test(&self, n: &Node8, t_max: Real) -> (u32, [Real; WIDTH]) {
        let mut t_near = [0.0; WIDTH];
        let mut t_far = [t_max; WIDTH];
        for axis in 0..3 {
            let p = planes(n, axis, O >> axis & 1 != 0);
            slab(&mut t_near, &mut t_far, p, self.o[axis], self.inv[axis]);
        }
        entries(&t_near, &t_far, |_| true)
    }

    #[inline(always)]
    fn octant(&self) -> usize {
        O
    }
}

/// `$body` with `$t` bound to the ray's node test: the octant's own when no direction component
/// is zero, else the generic one (a macro rather than a closure, so that the walk is inlined
/// into each arm, and into `crate::wide`'s AVX2 build).
macro_rules! by_octant {
    ($br:expr, $t:ident => $body:expr) => {
        by_octant!($br, $t => $body; 0 1 2 3 4 5 6)
    };
    // One arm per octant but the last, which `_` takes.
    ($br:expr, $t:ident => $body:expr; $($octant:literal)*) => {{
        let br: &BoxRay = $br;
        if br.any_zero {
            let $t = br;
            $body
        } else {
            match br.octant() {
                $(
                    $octant => {
                        let $t = &OctantRay::<$octant>::new(br);
                        $body
                    }
                )*
                _ => {
                    let $t = &OctantRay::<7>::new(br);
                    $body
                }
            }
        }
    }};
}

impl Bvh {
    /// Runs `f` with a traversal stack big enough for this tree (the thread's own, reused).
    #[inline(always)]
    fn with_stack<R>(&self, f: impl FnOnce(&mut [Entry]) -> R) -> R {
        STACK.with(|cell| {
            let mut stack = cell.take();
            if stack.len() < self.stack_need {
                stack.resize(self.stack_need, Entry::EMPTY);
            }
            let result = f(&mut stack);
            cell.set(stack);
            result
        })
    }

    /// Lowers `(best_t, best_id)` to the nearest hit (ties: lowest PrimId, as brute force),
    /// setting `best_slot` to its leaf slot when it comes from here (to `NO_SLOT` for an
    /// external primitive, which `external(id)` tests: its distance along `r`, +inf on a miss).
    #[inline]
    pub(crate) fn closest(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        best: &mut Best,
        external: impl Fn(PrimId) -> Real,
    ) {
        // The closures are inlined (into `crate::wide`'s AVX2 build too), not called.
        self.with_stack(
            #[inline(always)]
            |stack| {
                crate::wide(
                    #[inline(always)]
                    || by_octant!(br, t => self.closest_walk(t, r, best, &external, stack)),
                )
            },
        );
    }

    /// [`Bvh::closest`] with the generic node test whatever the ray (for tests: the octant
    /// walks must give its answers).
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn closest_generic(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        best: &mut Best,
        external: impl Fn(PrimId) -> Real,
    ) {
        self.with_stack(|stack| crate::wide(|| self.closest_walk(br, r, best, &external, stack)));
    }

    #[inline(always)]
    fn closest_walk<T: ChildTest>(
        &self,
        test: &T,
        r: &PreparedRay,
        best: &mut Best,
        external: &impl Fn(PrimId) -> Real,
        stack: &mut [Entry],
    ) {
        let octant = test.octant();
        let mut len = 0;
        let mut node = &self.nodes[0];
        loop {
            let (mask, t_near) = test.test(node, best.t);
            // Farthest first, so the nearest is popped next. The slots and their words come
            // from the node alone; only the branches wait for the test.
            let order = node.order(octant);
            for k in (0..WIDTH).rev() {
                let slot = (order >> (3 * k)) as usize & (WIDTH - 1);
                if mask & (1 << slot) != 0 {
                    stack[len] = Entry {
                        t: t_near[slot],
                        child: node.child[slot],
                        meta: node.meta[slot],
                    };
                    len += 1;
                }
            }
            // Pop the nearest pending entry still in range: a node to open, or a leaf to test.
            loop {
                if len == 0 {
                    return;
                }
                len -= 1;
                let e = stack[len];
                if !(e.t <= best.t * FAR_SLACK) {
                    continue;
                }
                if e.meta == INNER {
                    node = &self.nodes[e.child as usize];
                    break;
                }
                self.leaf_closest(e.child, e.meta, r, best, external);
            }
        }
    }

    /// The nearest-hit test of one leaf (`first`, `meta` as a node holds them).
    ///
    /// Not inlined: the walks are built once per octant and per instruction set, and each
    /// copy of the leaf tests (six axis permutations of the lane test) would be kilobytes of
    /// code; the call costs a few cycles of a test that takes a hundred.
    #[inline(never)]
    pub(super) fn leaf_closest(
        &self,
        first: u32,
        meta: u8,
        r: &PreparedRay,
        best: &mut Best,
        external: &impl Fn(PrimId) -> Real,
    ) {
        let first = first as usize;
        let n = LeafCounts::of(meta);
        for b in first..first + n.tri {
            let block = &self.blocks[b];
            let hits = triangles_intersect(r, &block.v, ALL_LANES);
            let mut m = hits.mask;
            while m != 0 {
                let l = m.trailing_zeros() as usize & (BLOCK - 1);
                m &= m - 1;
                let slot = (b * BLOCK + l) as u32;
                best.consider_triangle(Some(hits.lane(l)), block.id[l], slot);
            }
        }
        if n.sph > 0 {
            let at = first + n.tri;
            for b in at..at + n.sph {
                let block = &self.blocks[b];
                for l in 0..BLOCK {
                    if block.id[l] != NO_PRIM {
                        let (c, radius) = block.sphere(l);
                        let slot = (b * BLOCK + l) as u32 | SPHERE_SLOT;
                        best.consider(sphere_t(r, c, radius), block.id[l], slot);
                    }
                }
            }
        }
        if n.ext > 0 {
            let at = first + n.tri + n.sph;
            for block in &self.blocks[at..at + n.ext] {
                for &id in &block.id {
                    if id != NO_PRIM {
                        best.consider(external(id), id, NO_SLOT);
                    }
                }
            }
        }
    }

    /// The leaf slot of a primitive other than `skip` hit with t < t_max, or `NO_SLOT`; stops at
    /// the first one (its slot carries `SPHERE_SLOT` for a sphere, `EXTERNAL_SLOT` for an
    /// external primitive, which `external(id)` tests as in [`Bvh::closest`]).
    #[inline]
    pub(crate) fn any(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        t_max: Real,
        skip: PrimId,
        external: impl Fn(PrimId) -> Real,
    ) -> u32 {
        self.with_stack(
            #[inline(always)]
            |stack| {
                crate::wide(
                    #[inline(always)]
                    || by_octant!(br, t => self.any_walk(t, r, t_max, skip, &external, stack)),
                )
            },
        )
    }

    /// [`Bvh::any`] with the generic node test whatever the ray (for tests).
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn any_generic(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        t_max: Real,
        skip: PrimId,
        external: impl Fn(PrimId) -> Real,
    ) -> u32 {
        self.with_stack(|stack| crate::wide(|| self.any_walk(br, r, t_max, skip, &external, stack)))
    }

    #[inline(always)]
    fn any_walk<T: ChildTest>(
        &self,
        test: &T,
        r: &PreparedRay,
        t_max: Real,
        skip: PrimId,
        external: &impl Fn(PrimId) -> Real,
        stack: &mut [Entry],
    ) -> u32 {
        let mut len = 0;
        let mut node = &self.nodes[0];
        loop {
            let (mut mask, _) = test.test(node, t_max);
            while mask != 0 {
                // `& 7` tells the compiler the slot is in range (the mask has eight bits).
                let slot = (mask.trailing_zeros() & 7) as usize;
                mask &= mask - 1;
                let meta = node.meta[slot];
                if meta == INNER {
                    // Any order will do for a yes/no answer, so inner children go straight on
                    // the stack (sorting them by distance measured slower: 1M-triangle scene,
                    // 1.46 s against 1.41 s for the whole render). The distance is not needed.
                    stack[len] = Entry {
                        t: 0.0,
                        child: node.child[slot],
                        meta,
                    };
                    len += 1;
                    continue;
                }
                let found = self.leaf_any(node.child[slot], meta, r, t_max, skip, external);
                if found != NO_SLOT {
                    return found;
                }
            }
            if len == 0 {
                return NO_SLOT;
            }
            len -= 1;
            node = &self.nodes[stack[len].child as usize];
        }
    }

    /// The any-hit test of one leaf (`first`, `meta` as a node holds them): the slot of its
    /// first primitive other than `skip` hit with t < t_max (flagged as [`Bvh::any`] flags
    /// it), or `NO_SLOT`. Not inlined, as [`Bvh::leaf_closest`].
    #[inline(never)]
    pub(super) fn leaf_any(
        &self,
        first: u32,
        meta: u8,
        r: &PreparedRay,
        t_max: Real,
        skip: PrimId,
        external: &impl Fn(PrimId) -> Real,
    ) -> u32 {
        let first = first as usize;
        let n = LeafCounts::of(meta);
        for b in first..first + n.tri {
            let block = &self.blocks[b];
            // The primitive the ray leaves is not tested at all (it passes the edge tests).
            let lanes = lane_mask(|l| block.id[l] != skip);
            let hits = triangles_intersect(r, &block.v, lanes);
            let mut m = hits.mask;
            while m != 0 {
                let l = m.trailing_zeros() as usize & (BLOCK - 1);
                m &= m - 1;
                if hits.t[l] < t_max {
                    return (b * BLOCK + l) as u32;
                }
            }
        }
        if n.sph > 0 {
            let at = first + n.tri;
            for b in at..at + n.sph {
                for l in 0..BLOCK {
                    let slot = (b * BLOCK + l) as u32;
                    if self.sphere_blocks(slot, r, t_max, skip) {
                        return slot | SPHERE_SLOT;
                    }
                }
            }
        }
        if n.ext > 0 {
            let at = first + n.tri + n.sph;
            for b in at..at + n.ext {
                for (l, &id) in self.blocks[b].id.iter().enumerate() {
                    if id != NO_PRIM && id != skip && external(id) < t_max {
                        return (b * BLOCK + l) as u32 | EXTERNAL_SLOT;
                    }
                }
            }
        }
        NO_SLOT
    }

    /// Whether the sphere in slot `slot` (unflagged, in range) is not `skip` and is hit with
    /// t < t_max (an empty lane never is: its radius is NaN).
    #[inline(always)]
    fn sphere_blocks(&self, slot: u32, r: &PreparedRay, t_max: Real, skip: PrimId) -> bool {
        let block = &self.blocks[slot as usize / BLOCK];
        let l = slot as usize % BLOCK;
        let (c, radius) = block.sphere(l);
        block.id[l] != skip && sphere_t(r, c, radius) < t_max
    }

    /// Whether the primitive in leaf slot `slot` (as [`Bvh::any`] returns it), if it is one of
    /// ours and not `skip`, is hit with t < t_max: the same test traversal would make of it.
    #[inline]
    pub(crate) fn slot_blocks(
        &self,
        slot: u32,
        r: &PreparedRay,
        t_max: Real,
        skip: PrimId,
        external: impl Fn(PrimId) -> Real,
    ) -> bool {
        let raw = slot & !(SPHERE_SLOT | EXTERNAL_SLOT);
        let Some(block) = self.blocks.get(raw as usize / BLOCK) else {
            return false;
        };
        let l = raw as usize % BLOCK;
        let id = block.id[l];
        if id == NO_PRIM || id == skip {
            return false;
        }
        if slot & EXTERNAL_SLOT != 0 {
            external(id) < t_max
        } else if slot & SPHERE_SLOT != 0 {
            self.sphere_blocks(raw, r, t_max, skip)
        } else {
            triangle_t(r, &block_triangle(&block.v, l)) < t_max
        }
    }
}
