//! The acceleration structure over bounded primitives: an 8-wide BVH with plain f32 boxes in
//! structure-of-arrays nodes, built by collapsing the binary BVH (obvhs' `Bvh2` layout) that our parallel
//! binned-SAH builder (`binned/`) makes, and traversed by our own conservative slab test, four
//! boxes at a time.
//!
//! Why not obvhs' own CWBVH8 and its traversal: its node test (a) culls every box closer than a
//! fixed `t = 1e-4`, which breaks small scenes and contact shadows, (b) turns a zero direction
//! component into `±1/Real::EPSILON` (and takes -0.0 for a positive direction), which culls rays
//! lying in a box face, and (c) has no rounding slack, so a ray grazing a box edge can miss a
//! triangle whose edge it crosses. With our own test on its quantised nodes it measured 3–4 M
//! primary rays/s per thread on the 1M-triangle benchmark scene: decoding the 8-bit child boxes
//! and the octant-ordered hit masks cost more than the slab tests themselves. Plain f32 boxes need
//! no decoding, four of them fill one SSE register per plane, and no quantisation rounding has to
//! be covered (see docs/performance-notes.md for the measurements). Eight children rather than four
//! halve the depth, so a ray waits on half as many dependent node fetches: measured on the
//! 1M-triangle scene, the render took 8 % less time for the same instruction count.
//!
//! The test is conservative: boxes are padded by a few ulps of the scene's magnitude at build
//! time, slab distances use `(plane - o) · (1/d)` with pbrt's `1 + 2γ3` slack on the far distance,
//! and zero direction components use an exact containment test instead of infinities.

use super::{f32_box, real3, BVec4, Real, Vec3, Vec4};
use obvhs::bvh2::Bvh2;
use rayon::prelude::*;

use super::shapes::{sphere_t, triangle_intersect, triangle_t, PreparedRay};
use crate::PrimId;

/// Box padding, in units of Real::EPSILON × the scene's largest coordinate magnitude (per axis).
/// Covers the rounding of the slab distances near box corners with a wide margin, while staying
/// at the f32 resolution of the scene (so no absolute epsilon).
const PAD_ULPS: Real = 4.0;

/// pbrt's 1 + 2γ3 (γ3 ≈ 1.5 ε): covers the rounding of (plane - o) * inv on both distances.
pub(super) const FAR_SLACK: Real = 1.0 + 4.0 * Real::EPSILON;

/// Most primitives in a leaf. The SAH makes most leaves 2 or 3; measured on the 1M-triangle
/// scene, a cap of 4 traced as fast as 8 and built slightly faster.
const MAX_LEAF: u32 = 4;

thread_local! {
    /// Each thread's traversal stack, kept from ray to ray: a fresh array per ray would be
    /// zeroed every time (measured: 3.5 % of the instructions of a render).
    static STACK: std::cell::Cell<Vec<(u32, Real)>> = const { std::cell::Cell::new(Vec::new()) };
}

/// `Node8::meta` of an inner child (and of an empty slot, whose box can never be hit).
pub(super) const INNER: u32 = 0;

/// What a leaf's `Node8::meta` says it holds, in this order in `Bvh::prims`.
#[derive(Clone, Copy, Debug)]
pub(super) struct LeafCounts {
    pub(super) tri: usize,
    pub(super) sph: usize,
    pub(super) ext: usize,
}

impl LeafCounts {
    /// Leaf slots hold at most [`MERGED`] primitives, so each count fits 8 bits.
    fn meta(tri: u32, sph: u32, ext: u32) -> u32 {
        tri | (sph << 8) | (ext << 16)
    }

    #[inline(always)]
    pub(super) fn of(meta: u32) -> LeafCounts {
        LeafCounts {
            tri: (meta & 0xff) as usize,
            sph: ((meta >> 8) & 0xff) as usize,
            ext: (meta >> 16) as usize,
        }
    }
}

/// Which kinds of primitive a BVH holds: a leaf of one kind only needs no sorting by kind.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Kinds {
    pub(crate) triangles: bool,
    pub(crate) spheres: bool,
    pub(crate) external: bool,
}

/// A primitive the BVH is built over, as the geometry hands it in.
#[derive(Clone, Copy, Debug)]
pub(crate) enum BvhPrim {
    /// A non-degenerate triangle.
    Triangle {
        /// Vertices.
        v: [Vec3; 3],
        /// Its PrimId.
        id: PrimId,
        /// Indices of its vertex normals in the pool passed to [`Bvh::build`], or `NO_NORMALS`.
        normals: [u32; 3],
    },
    /// A valid sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: Real,
        /// Its PrimId.
        id: PrimId,
    },
    /// A primitive the caller stores and tests itself (an ellipsoid), by its box.
    External {
        /// Its bounds (containing every point its test can report).
        lo: Vec3,
        hi: Vec3,
        /// Its PrimId, which the traversal hands to the caller's test.
        id: PrimId,
    },
}

impl BvhPrim {
    fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            BvhPrim::Triangle { v, .. } => (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2])),
            BvhPrim::Sphere { center, radius, .. } => {
                (center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
            BvhPrim::External { lo, hi, .. } => (lo, hi),
        }
    }
}

/// `BvhPrim::Triangle::normals` of a triangle without vertex normals.
pub(crate) const NO_NORMALS: [u32; 3] = [u32::MAX; 3];

/// A primitive in leaf order, 40 bytes: a triangle's vertices, a sphere as `v[0]` = centre
/// and `v[1].x` = radius, or just the PrimId of an external one (a leaf says how many of each
/// it holds).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LeafPrim {
    pub(crate) v: [Vec3; 3],
    pub(crate) id: PrimId,
}

impl LeafPrim {
    /// The any-hit test of a shadow ray: the primitive (a sphere if `sphere`) is not `skip` and
    /// is hit with t < t_max.
    #[inline(always)]
    fn blocks(&self, sphere: bool, r: &PreparedRay, t_max: Real, skip: PrimId) -> bool {
        self.id != skip
            && if sphere {
                sphere_t(r, self.v[0], self.v[1].x) < t_max
            } else {
                triangle_t(r, &self.v) < t_max
            }
    }
}

/// Most primitives in a merged leaf slot: an inner binary node whose two children are leaves
/// of at most this many primitives together becomes one leaf slot of its 8-wide parent rather
/// than a node of two leaves (half the nodes at 1M triangles were such). Measured on the
/// 1M-triangle scene: 20 MB less and the render 2 % faster, the smaller scenes unchanged; up
/// to 6 or 8, the smaller scenes rendered 2–8 % slower.
const MERGED: u32 = 5;

/// Children per node.
pub(super) const WIDTH: usize = 8;

/// Eight child boxes as structure of arrays, each plane in two halves of four (one SSE register
/// each): 256 bytes, four cache lines, fetched together.
///
/// `child[i]` is a node index when `meta[i] == INNER`; otherwise the child is a leaf whose
/// primitives start at `prims[child[i]]`: `meta[i] & 0xff` triangles, then
/// `(meta[i] >> 8) & 0xff` spheres, then `meta[i] >> 16` external primitives (see
/// [`LeafCounts`]). Empty slots have inverted boxes.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Node8 {
    pub(super) min: [[Vec4; 2]; 3],
    pub(super) max: [[Vec4; 2]; 3],
    pub(super) child: [u32; WIDTH],
    pub(super) meta: [u32; WIDTH],
}

impl Node8 {
    const EMPTY: Node8 = Node8 {
        min: [[Vec4::INFINITY; 2]; 3],
        max: [[Vec4::NEG_INFINITY; 2]; 3],
        child: [0; WIDTH],
        meta: [INNER; WIDTH],
    };

    fn set_box(&mut self, slot: usize, (min, max): (Vec3, Vec3)) {
        for axis in 0..3 {
            self.min[axis][slot / 4][slot % 4] = min[axis];
            self.max[axis][slot / 4][slot % 4] = max[axis];
        }
    }
}

/// The BVH and its primitives in leaf order.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    pub(super) nodes: Vec<Node8>,
    prims: Vec<LeafPrim>,
    /// Indices into `normal_pool` of each leaf slot's vertex normals (`NO_NORMALS` where a
    /// primitive has none); empty when no triangle has any.
    normals: Vec<[u32; 3]>,
    /// Vertex normals, shared by the faces of a mesh (zero ones shade as no normals).
    normal_pool: Vec<Vec3>,
    /// Largest stack the traversal can need (`WIDTH - 1` per level + 1).
    pub(super) stack_need: usize,
    /// The largest coordinate magnitude of the root box (what the box padding is relative to).
    pub(super) magnitude: Real,
}

/// Per-ray data of the node test, computed once per ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    o: [Vec4; 3],
    inv: [Vec4; 3],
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
            o: [Vec4::splat(r.o.x), Vec4::splat(r.o.y), Vec4::splat(r.o.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            neg: [r.d.x < 0.0, r.d.y < 0.0, r.d.z < 0.0],
            zero,
            any_zero: zero.iter().any(|&z| z),
        }
    }

    /// Conservative ray/child-boxes test: bit i of the mask is set when child i may be crossed
    /// within `[0, t_max]`; also returns the (lower-bound) entry distances.
    #[inline(always)]
    pub(super) fn test(&self, n: &Node8, t_max: Real) -> (u32, [Real; WIDTH]) {
        let (lo, t_lo) = self.test_half(n, 0, t_max);
        let (hi, t_hi) = self.test_half(n, 1, t_max);
        let mut t_near = [0.0; WIDTH];
        t_near[..4].copy_from_slice(&t_lo.to_array());
        t_near[4..].copy_from_slice(&t_hi.to_array());
        (lo | (hi << 4), t_near)
    }

    /// [`BoxRay::test`] of children `4 * half .. 4 * half + 4`.
    #[inline(always)]
    fn test_half(&self, n: &Node8, half: usize, t_max: Real) -> (u32, Vec4) {
        let mut t_near = Vec4::ZERO;
        let mut t_far = Vec4::splat(t_max);
        if !self.any_zero {
            for axis in 0..3 {
                self.slab(n, axis, half, &mut t_near, &mut t_far);
            }
            return ((t_near.cmple(t_far * FAR_SLACK)).bitmask(), t_near);
        }
        let mut inside = BVec4::splat(true);
        for axis in 0..3 {
            if self.zero[axis] {
                // The ray never moves along this axis: the slab is all or nothing.
                inside &=
                    n.min[axis][half].cmple(self.o[axis]) & n.max[axis][half].cmpge(self.o[axis]);
            } else {
                self.slab(n, axis, half, &mut t_near, &mut t_far);
            }
        }
        ((t_near.cmple(t_far * FAR_SLACK) & inside).bitmask(), t_near)
    }

    /// Narrows four children's `[t_near, t_far]` to their slabs on `axis`.
    #[inline(always)]
    fn slab(&self, n: &Node8, axis: usize, half: usize, t_near: &mut Vec4, t_far: &mut Vec4) {
        // Direction-dependent planes (not min/max of both): an empty slot's inverted box then
        // gives t_near = +inf > t_far = -inf and is never entered.
        let (near, far) = if self.neg[axis] {
            (n.max[axis][half], n.min[axis][half])
        } else {
            (n.min[axis][half], n.max[axis][half])
        };
        *t_near = t_near.max((near - self.o[axis]) * self.inv[axis]);
        *t_far = t_far.min((far - self.o[axis]) * self.inv[axis]);
    }
}

/// Collapses the binary `bvh` below `b2` into 8-wide nodes; returns the index of the node made.
struct Collapser<'a, P> {
    bvh: &'a Bvh2,
    /// The primitive of a build index.
    prim_at: &'a P,
    /// The builder's leaf order of the primitives (leaves are contiguous ranges), which becomes ours.
    order: Vec<u32>,
    /// What kinds `prims` holds.
    kinds: Kinds,
    pad: Vec3,
    nodes: Vec<Node8>,
    max_depth: usize,
}

impl<P: Fn(usize) -> BvhPrim> Collapser<'_, P> {
    /// A leaf's (child, meta): its range of `order`, triangles put first, then spheres, then
    /// external primitives.
    fn leaf(&mut self, (first, count): (u32, u32)) -> (u32, u32) {
        let Kinds {
            triangles,
            spheres,
            external,
        } = self.kinds;
        let meta = match (triangles, spheres, external) {
            (_, false, false) => LeafCounts::meta(count, 0, 0),
            (false, true, false) => LeafCounts::meta(0, count, 0),
            (false, false, true) => LeafCounts::meta(0, 0, count),
            _ => {
                let prim_at = self.prim_at;
                let rank = |i: u32| match prim_at(i as usize) {
                    BvhPrim::Triangle { .. } => 0u32,
                    BvhPrim::Sphere { .. } => 1,
                    BvhPrim::External { .. } => 2,
                };
                let range = &mut self.order[first as usize..(first + count) as usize];
                range.sort_by_key(|&i| rank(i));
                let mut n = [0u32; 3];
                for &i in range.iter() {
                    n[rank(i) as usize] += 1;
                }
                LeafCounts::meta(n[0], n[1], n[2])
            }
        };
        (first, meta)
    }

    /// The primitives (first, count) of binary node `k` if it becomes a leaf slot: a leaf, or
    /// an inner node whose two children are leaves of at most [`MERGED`] primitives together.
    fn leaf_range(&self, k: usize) -> Option<(u32, u32)> {
        let node = &self.bvh.nodes[k];
        if node.prim_count > 0 {
            return Some((node.first_index, node.prim_count));
        }
        let f = node.first_index as usize;
        let (a, b) = (&self.bvh.nodes[f], &self.bvh.nodes[f + 1]);
        let merge = a.prim_count > 0
            && b.prim_count > 0
            && a.prim_count + b.prim_count <= MERGED
            && a.first_index + a.prim_count == b.first_index;
        merge.then_some((a.first_index, a.prim_count + b.prim_count))
    }

    /// The node's box, padded (in the working precision; the f32 build boxes contain the
    /// primitives, see `f32_box`).
    fn padded(&self, b2: usize) -> (Vec3, Vec3) {
        let b = self.bvh.nodes[b2].aabb;
        (
            real3(b.min.into()) - self.pad,
            real3(b.max.into()) + self.pad,
        )
    }

    fn node(&mut self, b2: usize, depth: usize) -> u32 {
        self.max_depth = self.max_depth.max(depth);
        let index = self.nodes.len();
        self.nodes.push(Node8::EMPTY);
        // Open the largest inner child until there are eight (the usual BVH2 -> BVH8 collapse).
        // Each kid's leaf range (None for one still to open) is found once, when it is added.
        let nodes = &self.bvh.nodes;
        let mut kids = [(0usize, None); WIDTH];
        let mut n_kids = if nodes[b2].prim_count > 0 {
            kids[0] = (b2, self.leaf_range(b2));
            1
        } else {
            let f = nodes[b2].first_index as usize;
            kids[0] = (f, self.leaf_range(f));
            kids[1] = (f + 1, self.leaf_range(f + 1));
            2
        };
        while n_kids < WIDTH {
            let mut best = None;
            let mut best_area = f32::NEG_INFINITY;
            for (i, &(k, range)) in kids[..n_kids].iter().enumerate() {
                let area = nodes[k].aabb.half_area();
                if range.is_none() && area > best_area {
                    best_area = area;
                    best = Some(i);
                }
            }
            let Some(i) = best else { break };
            let f = nodes[kids[i].0].first_index as usize;
            kids[i] = (f, self.leaf_range(f));
            kids[n_kids] = (f + 1, self.leaf_range(f + 1));
            n_kids += 1;
        }
        for (slot, &(k, range)) in kids[..n_kids].iter().enumerate() {
            let b = self.padded(k);
            self.nodes[index].set_box(slot, b);
            if let Some(range) = range {
                let (child, meta) = self.leaf(range);
                let n = &mut self.nodes[index];
                n.child[slot] = child;
                n.meta[slot] = meta;
            } else {
                let child = self.node(k, depth + 1);
                self.nodes[index].child[slot] = child;
            }
        }
        index as u32
    }
}

impl Bvh {
    /// Builds over the `count` primitives `prim_at(0..count)` (whose triangles index
    /// `normal_pool`; `kinds`: which kinds there are); None when there is nothing to bound.
    ///
    /// The primitives are read through `prim_at` rather than from a slice so that the caller's
    /// own table is the only copy of them until the leaves are written (a 1M-triangle mesh
    /// would otherwise hold a second 48 MB array during the whole build).
    pub(crate) fn build<P>(
        count: usize,
        kinds: Kinds,
        prim_at: P,
        normal_pool: Vec<Vec3>,
    ) -> Option<Bvh>
    where
        P: Fn(usize) -> BvhPrim + Sync,
    {
        if count == 0 {
            return None;
        }
        let box_at = |i: usize| {
            let (lo, hi) = prim_at(i).bounds();
            f32_box(lo, hi)
        };
        let (mut bvh2, bvh2_nodes) = crate::binned::build_bvh2_with(count, box_at, MAX_LEAF);
        // The root box is the exact union of the f32 boxes (which contain the primitives), and
        // every coordinate lies between its corners, so its corners hold the largest
        // magnitudes. Relative to the scene, so no absolute epsilon; see PAD_ULPS. The leaf
        // boxes are padded when the 8-wide nodes are written, so the build sees the exact boxes.
        let root = bvh2.nodes[0].aabb;
        let magnitude = root.min.abs().max(root.max.abs());
        let pad = real3(magnitude.into()) * (PAD_ULPS * Real::EPSILON);
        let order = std::mem::take(&mut bvh2.primitive_indices);
        let mut c = Collapser {
            bvh: &bvh2,
            prim_at: &prim_at,
            order,
            kinds,
            pad,
            // Every node opens at least one inner binary node (or is the single-leaf root), so
            // this bound is never passed: no growth copies. Its untouched tail holds no memory.
            nodes: lumen_pages::vec_with_capacity(bvh2_nodes / 2 + 1),
            max_depth: 0,
        };
        c.node(0, 1);
        let (nodes, order, depth) = (c.nodes, c.order, c.max_depth);
        drop(bvh2);
        // No `shrink_to_fit`: its realloc copied the nodes (15 ms for 1M triangles), while the
        // unused tail of the estimate was never touched, so it holds no memory.
        // The gather into leaf order is random access into `prims`: done in parallel.
        let leaf = |i: u32| match prim_at(i as usize) {
            BvhPrim::Triangle { v, id, normals } => (LeafPrim { v, id }, normals),
            BvhPrim::Sphere { center, radius, id } => (
                LeafPrim {
                    v: [center, Vec3::new(radius, 0.0, 0.0), Vec3::ZERO],
                    id,
                },
                NO_NORMALS,
            ),
            BvhPrim::External { id, .. } => (
                LeafPrim {
                    v: [Vec3::ZERO; 3],
                    id,
                },
                NO_NORMALS,
            ),
        };
        // One gather (random access into the caller's table) for both arrays when there are
        // normals to keep.
        let mut leaf_prims: Vec<LeafPrim> = lumen_pages::vec_with_capacity(order.len());
        let mut leaf_normals: Vec<[u32; 3]> = Vec::new();
        if normal_pool.is_empty() {
            leaf_prims.par_extend(order.par_iter().map(|&i| leaf(i).0));
        } else {
            leaf_normals = lumen_pages::vec_with_capacity(order.len());
            let mut both = (leaf_prims, leaf_normals);
            both.par_extend(order.par_iter().map(|&i| leaf(i)));
            (leaf_prims, leaf_normals) = both;
        }
        Some(Bvh {
            nodes,
            prims: leaf_prims,
            normals: leaf_normals,
            normal_pool,
            stack_need: (WIDTH - 1) * depth + 1,
            magnitude: magnitude.max_element() as Real,
        })
    }

    /// Runs `f` with a traversal stack big enough for this tree (the thread's own, reused).
    #[inline(always)]
    fn with_stack<R>(&self, f: impl FnOnce(&mut [(u32, Real)]) -> R) -> R {
        STACK.with(|cell| {
            let mut stack = cell.take();
            if stack.len() < self.stack_need {
                stack.resize(self.stack_need, (0, 0.0));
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
        self.with_stack(|stack| self.closest_in(r, br, best, &external, stack));
    }

    #[inline(always)]
    fn closest_in(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        best: &mut Best,
        external: &impl Fn(PrimId) -> Real,
        stack: &mut [(u32, Real)],
    ) {
        let mut len = 0;
        let mut current = 0u32;
        loop {
            let node = &self.nodes[current as usize];
            let (mut mask, t_near) = br.test(node, best.t);
            // Inner children hit, to visit nearest first; leaves are tested right away.
            let mut inner = [(0u32, 0.0); WIDTH];
            let mut n_inner = 0;
            while mask != 0 {
                // `& 7` tells the compiler the slot is in range (the mask has eight bits).
                let slot = (mask.trailing_zeros() & 7) as usize;
                mask &= mask - 1;
                let meta = node.meta[slot];
                if meta == INNER {
                    inner[n_inner] = (node.child[slot], t_near[slot]);
                    n_inner += 1;
                } else {
                    self.leaf_closest(node.child[slot], meta, r, best, external);
                }
            }
            // A leaf may have lowered best.t: drop children now known to be too far.
            let cap = best.t * FAR_SLACK;
            let mut kept = 0;
            for i in 0..n_inner {
                if inner[i].1 <= cap {
                    inner[kept] = inner[i];
                    kept += 1;
                }
            }
            if kept > 0 {
                sort_far_first(&mut inner[..kept]);
                for &e in &inner[..kept - 1] {
                    stack[len] = e;
                    len += 1;
                }
                current = inner[kept - 1].0;
                continue;
            }
            // Pop the nearest pending node still in range.
            loop {
                if len == 0 {
                    return;
                }
                len -= 1;
                let (n, t) = stack[len];
                if t <= best.t * FAR_SLACK {
                    current = n;
                    break;
                }
            }
        }
    }

    #[inline(always)]
    pub(super) fn leaf_closest(
        &self,
        first: u32,
        meta: u32,
        r: &PreparedRay,
        best: &mut Best,
        external: &impl Fn(PrimId) -> Real,
    ) {
        let first = first as usize;
        let n = LeafCounts::of(meta);
        for (k, p) in self.prims[first..first + n.tri].iter().enumerate() {
            best.consider_triangle(triangle_intersect(r, &p.v), p.id, (first + k) as u32);
        }
        if n.sph > 0 {
            let at = first + n.tri;
            for (k, p) in self.prims[at..at + n.sph].iter().enumerate() {
                let t = sphere_t(r, p.v[0], p.v[1].x);
                best.consider(t, p.id, (at + k) as u32 | SPHERE_SLOT);
            }
        }
        if n.ext > 0 {
            let at = first + n.tri + n.sph;
            for p in &self.prims[at..at + n.ext] {
                best.consider(external(p.id), p.id, NO_SLOT);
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
        self.with_stack(|stack| self.any_in(r, br, t_max, skip, &external, stack))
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
        let Some(p) = self
            .prims
            .get((slot & !(SPHERE_SLOT | EXTERNAL_SLOT)) as usize)
        else {
            return false;
        };
        if slot & EXTERNAL_SLOT != 0 {
            p.id != skip && external(p.id) < t_max
        } else {
            p.blocks(slot & SPHERE_SLOT != 0, r, t_max, skip)
        }
    }

    #[inline(always)]
    fn any_in(
        &self,
        r: &PreparedRay,
        br: &BoxRay,
        t_max: Real,
        skip: PrimId,
        external: &impl Fn(PrimId) -> Real,
        stack: &mut [(u32, Real)],
    ) -> u32 {
        let mut len = 0;
        let mut current = 0u32;
        loop {
            let node = &self.nodes[current as usize];
            let (mut mask, _) = br.test(node, t_max);
            while mask != 0 {
                // `& 7` tells the compiler the slot is in range (the mask has eight bits).
                let slot = (mask.trailing_zeros() & 7) as usize;
                mask &= mask - 1;
                let meta = node.meta[slot];
                if meta == INNER {
                    // Any order will do for a yes/no answer, so inner children go straight on
                    // the stack (sorting them by distance measured slower: 1M-triangle scene,
                    // 1.46 s against 1.41 s for the whole render). The distance is not needed.
                    stack[len] = (node.child[slot], 0.0);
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
            current = stack[len].0;
        }
    }

    /// The any-hit test of one leaf (`first`, `meta` as a node holds them): the slot of its
    /// first primitive other than `skip` hit with t < t_max (flagged as [`Bvh::any`] flags
    /// it), or `NO_SLOT`.
    #[inline(always)]
    pub(super) fn leaf_any(
        &self,
        first: u32,
        meta: u32,
        r: &PreparedRay,
        t_max: Real,
        skip: PrimId,
        external: &impl Fn(PrimId) -> Real,
    ) -> u32 {
        let first = first as usize;
        let n = LeafCounts::of(meta);
        for (k, p) in self.prims[first..first + n.tri].iter().enumerate() {
            if p.blocks(false, r, t_max, skip) {
                return (first + k) as u32;
            }
        }
        if n.sph > 0 {
            let at = first + n.tri;
            for (k, p) in self.prims[at..at + n.sph].iter().enumerate() {
                if p.blocks(true, r, t_max, skip) {
                    return (at + k) as u32 | SPHERE_SLOT;
                }
            }
        }
        if n.ext > 0 {
            let at = first + n.tri + n.sph;
            for (k, p) in self.prims[at..at + n.ext].iter().enumerate() {
                if p.id != skip && external(p.id) < t_max {
                    return (at + k) as u32 | EXTERNAL_SLOT;
                }
            }
        }
        NO_SLOT
    }

    /// The primitive in leaf slot `slot`.
    #[inline]
    pub(crate) fn prim(&self, slot: u32) -> &LeafPrim {
        &self.prims[slot as usize]
    }

    /// Vertex normals of the triangle in leaf slot `slot`, if it has any.
    #[inline]
    pub(crate) fn normals(&self, slot: u32) -> Option<[Vec3; 3]> {
        let idx = self
            .normals
            .get(slot as usize)
            .filter(|n| **n != NO_NORMALS)?;
        let n = idx.map(|k| {
            self.normal_pool
                .get(k as usize)
                .copied()
                .unwrap_or(Vec3::ZERO)
        });
        (n[0] != Vec3::ZERO || n[1] != Vec3::ZERO || n[2] != Vec3::ZERO).then_some(n)
    }

    /// Number of primitives in leaf order (slots are `0..prim_count()`).
    pub(crate) fn prim_count(&self) -> usize {
        self.prims.len()
    }

    /// Number of BVH nodes (for diagnostics).
    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes held by the tree, its leaf-ordered primitives and their normals.
    pub(crate) fn memory_bytes(&self) -> usize {
        // Nodes by length: the rest of their allocation is never touched (see `build`).
        self.nodes.len() * std::mem::size_of::<Node8>()
            + self.prims.capacity() * std::mem::size_of::<LeafPrim>()
            + self.normals.capacity() * std::mem::size_of::<[u32; 3]>()
            + self.normal_pool.capacity() * std::mem::size_of::<Vec3>()
    }
}

/// Sorts by entry distance, farthest first (the last one is visited next, the rest pushed).
#[inline(always)]
fn sort_far_first(e: &mut [(u32, Real)]) {
    for i in 1..e.len() {
        let mut j = i;
        while j > 0 && e[j - 1].1 < e[j].1 {
            e.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// The nearest hit so far: distance, PrimId, (when it is in the BVH) leaf slot, and (for a
/// triangle) the barycentrics its test found, so the winner need not be tested again.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Best {
    pub(crate) t: Real,
    pub(crate) id: PrimId,
    pub(crate) slot: u32,
    pub(crate) bary: [Real; 3],
}

/// No primitive (never a valid PrimId of a hit): `Best::id` before any hit.
pub(crate) const NO_PRIM: PrimId = PrimId::MAX;

/// `Best::slot` of a hit that is not in the BVH (a plane), or of no hit.
pub(crate) const NO_SLOT: u32 = u32::MAX;

/// Set in `Best::slot` when the slot holds a sphere (slots stay below 2^30: one per primitive,
/// as the builder checks).
pub(crate) const SPHERE_SLOT: u32 = 1 << 31;

/// Set in a slot [`Bvh::any`] returns when it holds an external primitive.
pub(crate) const EXTERNAL_SLOT: u32 = 1 << 30;

impl Best {
    /// Keeps the nearest of (t, id), ties to the lowest id (the order brute force would give).
    #[inline(always)]
    pub(crate) fn consider(&mut self, t: Real, id: PrimId, slot: u32) {
        if self.beaten_by(t, id) {
            self.t = t;
            self.id = id;
            self.slot = slot;
        }
    }

    /// [`Best::consider`] for a triangle test's result, keeping its barycentrics.
    #[inline(always)]
    pub(crate) fn consider_triangle(
        &mut self,
        hit: Option<(Real, [Real; 3])>,
        id: PrimId,
        slot: u32,
    ) {
        if let Some((t, bary)) = hit {
            if self.beaten_by(t, id) {
                self.t = t;
                self.id = id;
                self.slot = slot;
                self.bary = bary;
            }
        }
    }

    /// Whether a hit at `t` of primitive `id` is nearer, or as near with a lower PrimId.
    #[inline(always)]
    fn beaten_by(&self, t: Real, id: PrimId) -> bool {
        t < self.t || (t == self.t && t < Real::INFINITY && id < self.id)
    }

    /// No hit yet.
    pub(crate) const NONE: Best = Best {
        t: Real::INFINITY,
        id: NO_PRIM,
        slot: NO_SLOT,
        bary: [0.0; 3],
    };
}
