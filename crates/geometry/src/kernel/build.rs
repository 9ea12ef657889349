//! The BVH's build: the direct 8-wide binned-SAH builder (`crate::binned`, `wide.rs`) over
//! the primitives' boxes, writing our nodes through [`Writer8`], then the leaf blocks
//! gathered in leaf order.

use rayon::prelude::*;

use crate::binned::{build_wide, Kid, KidOf, Wide, Writer, WIDE};

use super::bvh::{
    Block, Bvh, BvhPrim, Kinds, LeafCounts, Node8, INNER, MAX_LEAF, NO_NORMALS, PAD_ULPS, WIDTH,
};
use super::shapes::BLOCK;
use super::{f32_box, real3, Real, Vec3};

// The builder's children per node are ours.
const _: () = assert!(WIDE == WIDTH);

/// Scenes of fewer primitives are built in one sequential walk of the nodes (their large
/// splits still bin and split their halves in parallel).
const PARALLEL_BUILD: usize = 16 * 1024;

/// Subtrees of at most this many primitives are built as parallel tasks (see `binned/wide.rs`).
pub(super) fn grain(count: usize) -> Option<usize> {
    (count >= PARALLEL_BUILD).then_some(count / 64)
}

/// Makes [`Node8`]s from the builder's children: boxes padded by `pad` (in the working
/// precision; the f32 build boxes contain the primitives, see `f32_box`), leaves by kind.
pub(super) struct Writer8<'a, P> {
    pub(super) prim_at: &'a P,
    pub(super) kinds: Kinds,
    pub(super) pad: Vec3,
}

impl<P: Fn(usize) -> BvhPrim + Sync> Writer for Writer8<'_, P> {
    type Node = Node8;
    const EMPTY: Node8 = Node8::EMPTY;

    fn mixed(&self) -> bool {
        let k = self.kinds;
        (k.triangles as u8 + k.spheres as u8 + k.external as u8) > 1
    }

    fn rank(&self, i: u32) -> usize {
        match (
            self.kinds.triangles,
            self.kinds.spheres,
            self.kinds.external,
        ) {
            (_, false, false) => 0,
            (false, true, false) => 1,
            (false, false, true) => 2,
            _ => (self.prim_at)(i as usize).rank(),
        }
    }

    fn node(&self, kids: &[Kid]) -> Node8 {
        let mut node = Node8::EMPTY;
        for (slot, kid) in kids.iter().enumerate() {
            let b = kid.bounds;
            let lo = real3(b.min.into()) - self.pad;
            let hi = real3(b.max.into()) + self.pad;
            node.set_box(slot, (lo, hi));
            match kid.of {
                KidOf::Node(child) => node.child[slot] = child,
                KidOf::Leaf { block, counts } => {
                    let blocks = counts.map(|k| (k as usize).div_ceil(BLOCK));
                    node.child[slot] = block;
                    node.meta[slot] = LeafCounts::meta(blocks[0], blocks[1], blocks[2]);
                }
            }
        }
        node.set_order(kids.len());
        node
    }

    fn shift(&self, node: &mut Node8, nodes: u32, blocks: u32) {
        for slot in 0..WIDTH {
            if node.meta[slot] != INNER {
                node.child[slot] += blocks;
            } else if node.child[slot] != 0 {
                // Child 0 is an empty slot: no node's child is its piece's first node.
                node.child[slot] += nodes;
            }
        }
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
        // A block per primitive at most, four slots per block, two flag bits above them.
        assert!(count < 1 << 28, "too many primitives for a BVH");
        let (wide, magnitude) = build_nodes(count, kinds, &prim_at, grain(count))?;
        // No `shrink_to_fit`: its realloc copied the nodes (15 ms for 1M triangles), while the
        // unused tail of the estimate was never touched, so it holds no memory.
        let (blocks, normals) = gather(
            &wide.sources,
            &wide.order,
            &prim_at,
            !normal_pool.is_empty(),
        );
        Some(Bvh {
            nodes: wide.nodes,
            blocks,
            normals,
            normal_pool,
            stack_need: (WIDTH - 1) * wide.depth + 1,
            magnitude,
        })
    }
}

/// The nodes over the `count` primitives `prim_at(0..count)`, and the largest
/// coordinate magnitude of their root box, with the grain of `binned::build_wide` (None
/// when `count` is 0).
pub(super) fn build_nodes<P>(
    count: usize,
    kinds: Kinds,
    prim_at: &P,
    grain: Option<usize>,
) -> Option<(Wide<Node8>, Real)>
where
    P: Fn(usize) -> BvhPrim + Sync,
{
    let box_at = |i: usize| {
        let (lo, hi) = prim_at(i).bounds();
        f32_box(lo, hi)
    };
    let mut magnitude = 0.0;
    // The root box is the exact union of the f32 boxes (which contain the primitives), and
    // every coordinate lies between its corners, so its corners hold the largest
    // magnitudes. Relative to the scene, so no absolute epsilon; see PAD_ULPS. The boxes are
    // padded as the nodes are written, so the build sees the exact boxes.
    let writer = |root: &obvhs::aabb::Aabb| {
        let m = root.min.abs().max(root.max.abs());
        magnitude = m.max_element() as Real;
        Writer8 {
            prim_at,
            kinds,
            pad: real3(m.into()) * (PAD_ULPS * Real::EPSILON),
        }
    };
    let wide = build_wide(count, box_at, MAX_LEAF, grain, writer)?;
    Some((wide, magnitude))
}

/// The blocks of `sources` (ranges of `order`), and their lanes' vertex normal indices when
/// `with_normals`: random access into the caller's table, so in parallel.
fn gather<P>(
    sources: &[(u32, u32)],
    order: &[u32],
    prim_at: &P,
    with_normals: bool,
) -> (Vec<Block>, Vec<[[u32; 3]; BLOCK]>)
where
    P: Fn(usize) -> BvhPrim + Sync,
{
    let block = |&(first, count): &(u32, u32)| {
        let mut b = Block::EMPTY;
        let mut normals = [NO_NORMALS; BLOCK];
        for l in 0..count as usize {
            match prim_at(order[first as usize + l] as usize) {
                BvhPrim::Triangle { v, id, normals: n } => {
                    b.set(l, v, id);
                    normals[l] = n;
                }
                BvhPrim::Sphere { center, radius, id } => {
                    let r = Vec3::new(radius, Real::NAN, Real::NAN);
                    b.set(l, [center, r, Vec3::splat(Real::NAN)], id);
                }
                BvhPrim::External { id, .. } => b.id[l] = id,
            }
        }
        (b, normals)
    };
    let mut blocks: Vec<Block> = lumen_pages::vec_with_capacity(sources.len());
    let mut normals: Vec<[[u32; 3]; BLOCK]> = Vec::new();
    if with_normals {
        normals = lumen_pages::vec_with_capacity(sources.len());
        let mut both = (blocks, normals);
        both.par_extend(sources.par_iter().map(block));
        (blocks, normals) = both;
    } else {
        blocks.par_extend(sources.par_iter().map(|s| block(s).0));
    }
    (blocks, normals)
}
