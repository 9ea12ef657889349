//! The acceleration structure over bounded primitives: an 8-wide BVH with plain f32 boxes in
//! structure-of-arrays nodes, built by collapsing the binary BVH (obvhs' `Bvh2` layout) that our parallel
//! binned-SAH builder (`binned/`) makes, with leaves of blocks of four primitives of one kind as
//! structure of arrays. The traversal is in `walk.rs`.
//!
//! Why not obvhs' own CWBVH8 and its traversal: its node test (a) culls every box closer than a
//! fixed `t = 1e-4`, which breaks small scenes and contact shadows, (b) turns a zero direction
//! component into `±1/Real::EPSILON` (and takes -0.0 for a positive direction), which culls rays
//! lying in a box face, and (c) has no rounding slack, so a ray grazing a box edge can miss a
//! triangle whose edge it crosses. With our own test on its quantised nodes it measured 3–4 M
//! primary rays/s per thread on the 1M-triangle benchmark scene: decoding the 8-bit child boxes
//! and the octant-ordered hit masks cost more than the slab tests themselves. Plain f32 boxes need
//! no decoding, eight of them fill one AVX register per plane, and no quantisation rounding has
//! to be covered (see docs/performance-notes.md for the measurements). Eight children rather
//! than four halve the depth, so a ray waits on half as many dependent node fetches.
//!
//! The node test is conservative: boxes are padded by a few ulps of the scene's magnitude at
//! build time, slab distances use `(plane - o) · (1/d)` with pbrt's `1 + 2γ3` slack on the far
//! distance, and zero direction components use an exact containment test instead of infinities.

use super::{Real, Vec3};
use rayon::prelude::*;

use super::shapes::{block_triangle, BlockVertices, BLOCK};
use crate::PrimId;

/// Box padding, in units of Real::EPSILON × the scene's largest coordinate magnitude (per axis).
/// Covers the rounding of the slab distances near box corners with a wide margin, while staying
/// at the f32 resolution of the scene (so no absolute epsilon).
pub(super) const PAD_ULPS: Real = 4.0;

/// pbrt's 1 + 2γ3 (γ3 ≈ 1.5 ε): covers the rounding of (plane - o) * inv on both distances.
pub(super) const FAR_SLACK: Real = 1.0 + 4.0 * Real::EPSILON;

/// Most primitives in a leaf of the binary tree: one block.
pub(super) const MAX_LEAF: u32 = BLOCK as u32;

/// `Node8::meta` of an inner child (and of an empty slot, whose box can never be hit).
pub(super) const INNER: u8 = 0;

/// What a leaf's `Node8::meta` says it holds: its blocks of triangles, then of spheres, then of
/// external primitives, consecutive in `Bvh::blocks` from the leaf's first block.
#[derive(Clone, Copy, Debug)]
pub(super) struct LeafCounts {
    pub(super) tri: usize,
    pub(super) sph: usize,
    pub(super) ext: usize,
}

impl LeafCounts {
    /// Leaf slots hold at most two blocks' worth of primitives (a leaf of the builder, or the two
    /// leaves of a node left unopened merged), so at most 2 blocks of a kind: 2 bits each.
    pub(super) fn meta(tri: usize, sph: usize, ext: usize) -> u8 {
        debug_assert!(tri < 4 && sph < 4 && ext < 4 && tri + sph + ext > 0);
        (tri | (sph << 2) | (ext << 4)) as u8
    }

    #[inline(always)]
    pub(super) fn of(meta: u8) -> LeafCounts {
        LeafCounts {
            tri: (meta & 3) as usize,
            sph: ((meta >> 2) & 3) as usize,
            ext: (meta >> 4) as usize,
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
    pub(super) fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            BvhPrim::Triangle { v, .. } => (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2])),
            BvhPrim::Sphere { center, radius, .. } => {
                (center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
            BvhPrim::External { lo, hi, .. } => (lo, hi),
        }
    }

    /// 0 for a triangle, 1 for a sphere, 2 for an external primitive: their order in a leaf.
    pub(super) fn rank(&self) -> usize {
        match self {
            BvhPrim::Triangle { .. } => 0,
            BvhPrim::Sphere { .. } => 1,
            BvhPrim::External { .. } => 2,
        }
    }
}

/// `BvhPrim::Triangle::normals` of a triangle without vertex normals.
pub(crate) const NO_NORMALS: [u32; 3] = [u32::MAX; 3];

/// A primitive of a leaf slot, as [`Bvh::prim`] reads it from its block: a triangle's
/// vertices, a sphere as `v[0]` = centre and `v[1].x` = radius, or just the PrimId of an
/// external one (the slot's kind is the caller's to know); `id` is `NO_PRIM` for an empty lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LeafPrim {
    pub(crate) v: [Vec3; 3],
    pub(crate) id: PrimId,
}

/// Four primitives of one kind in leaf order, structure of arrays: a triangle's vertex `k` is
/// `v[k][axis][lane]`; a sphere's centre is `v[0][axis][lane]` and its radius `v[1][0][lane]`;
/// an external primitive has only its PrimId. Empty lanes hold NaN and `NO_PRIM`, which no
/// test hits. 160 bytes in f32, as four 40-byte primitives were.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Block {
    pub(crate) v: BlockVertices,
    pub(crate) id: [PrimId; BLOCK],
}

impl Block {
    /// A block of no primitives: NaN vertices (no test hits them), no PrimId.
    pub(super) const EMPTY: Block = Block {
        v: [[[Real::NAN; BLOCK]; 3]; 3],
        id: [NO_PRIM; BLOCK],
    };

    /// Lane `l` as a [`LeafPrim`].
    #[inline(always)]
    pub(crate) fn lane(&self, l: usize) -> LeafPrim {
        LeafPrim {
            v: block_triangle(&self.v, l),
            id: self.id[l],
        }
    }

    /// A sphere's centre and radius in lane `l`.
    #[inline(always)]
    pub(crate) fn sphere(&self, l: usize) -> (Vec3, Real) {
        let c = Vec3::new(self.v[0][0][l], self.v[0][1][l], self.v[0][2][l]);
        (c, self.v[1][0][l])
    }

    /// Puts primitive `id` with vertices `v` in lane `l`.
    pub(super) fn set(&mut self, l: usize, v: [Vec3; 3], id: PrimId) {
        for (k, p) in v.iter().enumerate() {
            for axis in 0..3 {
                self.v[k][axis][l] = p[axis];
            }
        }
        self.id[l] = id;
    }
}

/// Children per node.
pub(super) const WIDTH: usize = 8;

/// Eight child boxes as structure of arrays (each plane's eight values contiguous: one AVX
/// register, or two SSE ones): 256 bytes in f32, four cache lines, fetched together.
///
/// `child[i]` is a node index when `meta[i] == INNER`; otherwise the child is a leaf whose
/// blocks start at `blocks[child[i]]` ([`LeafCounts`] says how many of each kind). Empty slots
/// have inverted boxes. `order` holds, per ray octant, the slots from nearest to farthest (by
/// their box centres along the octant's diagonal): 3 bits per slot, 24 bits per octant.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Node8 {
    pub(super) min: [[Real; WIDTH]; 3],
    pub(super) max: [[Real; WIDTH]; 3],
    pub(super) child: [u32; WIDTH],
    pub(super) meta: [u8; WIDTH],
    order: [u8; 3 * WIDTH],
}

impl Node8 {
    pub(super) const EMPTY: Node8 = Node8 {
        min: [[Real::INFINITY; WIDTH]; 3],
        max: [[Real::NEG_INFINITY; WIDTH]; 3],
        child: [0; WIDTH],
        meta: [INNER; WIDTH],
        order: [0; 3 * WIDTH],
    };

    pub(super) fn set_box(&mut self, slot: usize, (min, max): (Vec3, Vec3)) {
        for axis in 0..3 {
            self.min[axis][slot] = min[axis];
            self.max[axis][slot] = max[axis];
        }
    }

    /// The slots of a ray of `octant` (bit k set: the direction's component k is negative),
    /// nearest first: slot of position `k` in bits `3k..3k + 3`.
    #[inline(always)]
    pub(super) fn order(&self, octant: usize) -> u32 {
        let o = &self.order[3 * octant..3 * octant + 3];
        u32::from(o[0]) | u32::from(o[1]) << 8 | u32::from(o[2]) << 16
    }

    /// Fills `order` for the first `used` slots (the others, empty, go last).
    pub(super) fn set_order(&mut self, used: usize) {
        // Each slot's centre sums, once, rather than per comparison of the sort.
        let sums: [[Real; 3]; WIDTH] =
            std::array::from_fn(|s| std::array::from_fn(|axis| self.min[axis][s] + self.max[axis][s]));
        for octant in 0..8 {
            let keys: [Real; WIDTH] = std::array::from_fn(|s| {
                (0..3)
                    .map(|axis| {
                        let c = sums[s][axis];
                        if octant >> axis & 1 != 0 {
                            -c
                        } else {
                            c
                        }
                    })
                    .sum::<Real>()
            });
            let mut slots: [usize; WIDTH] = std::array::from_fn(|s| s);
            slots[..used].sort_by(|&a, &b| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)));
            let bits =
                (slots.iter().enumerate()).fold(0u32, |b, (k, &s)| b | (s as u32) << (3 * k));
            self.order[3 * octant..3 * octant + 3].copy_from_slice(&bits.to_le_bytes()[..3]);
        }
    }
}

#[cfg(test)]
impl Node8 {
    /// Every field's bits, to compare nodes exactly.
    pub(super) fn bits(&self) -> (Vec<u64>, [u32; WIDTH], [u8; WIDTH], [u8; 3 * WIDTH]) {
        let boxes = self.min.iter().chain(&self.max).flatten();
        let boxes = boxes.map(|&v| f64::from(v).to_bits()).collect();
        (boxes, self.child, self.meta, self.order)
    }
}

/// The BVH and its primitives in leaf order.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    pub(super) nodes: Vec<Node8>,
    pub(super) blocks: Vec<Block>,
    /// Indices into `normal_pool` of each block lane's vertex normals (`NO_NORMALS` where a
    /// primitive has none); empty when no triangle has any.
    pub(super) normals: Vec<[[u32; 3]; BLOCK]>,
    /// Vertex normals, shared by the faces of a mesh (zero ones shade as no normals).
    pub(super) normal_pool: Vec<Vec3>,
    /// Largest stack the traversal can need (`WIDTH - 1` per level + 1).
    pub(super) stack_need: usize,
    /// The largest coordinate magnitude of the root box (what the box padding is relative to).
    pub(super) magnitude: Real,
}

impl Bvh {
    /// The primitive in leaf slot `slot` (block `slot / 4`, lane `slot % 4`), read from its
    /// block (by value: the block holds it as structure of arrays).
    #[inline]
    pub(crate) fn prim(&self, slot: u32) -> LeafPrim {
        self.blocks[slot as usize / BLOCK].lane(slot as usize % BLOCK)
    }

    /// The vertices of the triangle in leaf slot `slot`.
    #[inline]
    pub(crate) fn triangle(&self, slot: u32) -> [Vec3; 3] {
        block_triangle(&self.blocks[slot as usize / BLOCK].v, slot as usize % BLOCK)
    }

    /// The centre and radius of the sphere in leaf slot `slot`.
    #[inline]
    pub(crate) fn sphere(&self, slot: u32) -> (Vec3, Real) {
        self.blocks[slot as usize / BLOCK].sphere(slot as usize % BLOCK)
    }

    /// Every occupied leaf slot and its PrimId, in parallel and in no particular order (the
    /// empty lanes of partly filled blocks are skipped).
    pub(crate) fn par_slots(&self) -> impl ParallelIterator<Item = (u32, PrimId)> + '_ {
        (0..self.prim_count() as u32)
            .into_par_iter()
            .with_min_len(4096)
            .map(|slot| (slot, self.prim(slot).id))
            .filter(|&(_, id)| id != NO_PRIM)
    }

    /// Vertex normals of the triangle in leaf slot `slot`, if it has any.
    #[inline]
    pub(crate) fn normals(&self, slot: u32) -> Option<[Vec3; 3]> {
        let idx = self
            .normals
            .get(slot as usize / BLOCK)
            .map(|b| b[slot as usize % BLOCK])
            .filter(|n| *n != NO_NORMALS)?;
        let n = idx.map(|k| {
            self.normal_pool
                .get(k as usize)
                .copied()
                .unwrap_or(Vec3::ZERO)
        });
        (n[0] != Vec3::ZERO || n[1] != Vec3::ZERO || n[2] != Vec3::ZERO).then_some(n)
    }

    /// Number of leaf slots, four per block, empty lanes included (slots are
    /// `0..prim_count()`; [`Bvh::par_slots`] lists the occupied ones).
    pub(crate) fn prim_count(&self) -> usize {
        self.blocks.len() * BLOCK
    }

    /// Number of BVH nodes (for diagnostics).
    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes held by the tree, its leaf blocks and their normals.
    pub(crate) fn memory_bytes(&self) -> usize {
        // Nodes by length: the rest of their allocation is never touched (see `build`).
        self.nodes.len() * std::mem::size_of::<Node8>()
            + self.blocks.capacity() * std::mem::size_of::<Block>()
            + self.normals.capacity() * std::mem::size_of::<[[u32; 3]; BLOCK]>()
            + self.normal_pool.capacity() * std::mem::size_of::<Vec3>()
    }
}

impl Bvh {
    /// For tests: how many blocks hold 0..=4 primitives, how many leaf slots hold more than
    /// one kind, and how many slots are occupied.
    #[cfg(test)]
    #[allow(dead_code)] // used by the f32 tests only
    pub(crate) fn census(&self) -> ([usize; BLOCK + 1], usize, usize) {
        let mut fill = [0; BLOCK + 1];
        for b in &self.blocks {
            fill[b.id.iter().filter(|&&id| id != NO_PRIM).count()] += 1;
        }
        let mixed = (self.nodes.iter())
            .flat_map(|n| n.meta)
            .filter(|&m| {
                let c = LeafCounts::of(m);
                (c.tri > 0) as u8 + (c.sph > 0) as u8 + (c.ext > 0) as u8 > 1
            })
            .count();
        (fill, mixed, self.par_slots().count())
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

/// Set in `Best::slot` when the slot holds a sphere (slots stay below 2^30: at most four per
/// primitive, as the builder checks).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::Rng;

    /// The order of one octant by the definition: slots sorted by their centre's key along the
    /// octant's diagonal, computed afresh for every comparison, ties by slot.
    fn order_by_definition(n: &Node8, used: usize, octant: usize) -> Vec<usize> {
        let key = |s: usize| -> Real {
            let c = |axis: usize| {
                let c = n.min[axis][s] + n.max[axis][s];
                if octant >> axis & 1 != 0 {
                    -c
                } else {
                    c
                }
            };
            // `sum` as the builder has always summed (its signed zero decides ties).
            (0..3).map(c).sum::<Real>()
        };
        let mut slots: Vec<usize> = (0..used).collect();
        slots.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        slots
    }

    #[test]
    fn child_orders_sort_slots_along_each_octants_diagonal() {
        let mut rng = Rng::new(7);
        for round in 0..500 {
            let used = 1 + round % WIDTH;
            let mut n = Node8::EMPTY;
            for s in 0..used {
                // Coarse values, so that ties between slots happen and are broken by slot.
                let lo = Vec3::new(
                    rng.int(-4, 4) as Real,
                    rng.int(-4, 4) as Real,
                    rng.int(-4, 4) as Real,
                );
                n.set_box(s, (lo, lo + Vec3::splat(rng.int(0, 2) as Real)));
            }
            n.set_order(used);
            for octant in 0..8 {
                let bits = n.order(octant);
                let got: Vec<usize> = (0..used).map(|k| (bits >> (3 * k)) as usize & 7).collect();
                assert_eq!(got, order_by_definition(&n, used, octant), "round {round}");
            }
        }
    }
}
