//! The BVH's build: the binary SAH builder (`crate::binned`) over the primitives' boxes, the
//! collapse into 8-wide nodes (`collapse.rs`), then the leaf blocks gathered in leaf order.

use rayon::prelude::*;

use super::bvh::{Block, Bvh, BvhPrim, Kinds, MAX_LEAF, NO_NORMALS, PAD_ULPS, WIDTH};
use super::collapse::{collapse, Collapsed};
use super::shapes::BLOCK;
use super::{f32_box, real3, Real, Vec3};

/// Scenes of fewer primitives are collapsed in one walk (a parallel pass would cost more than
/// it saves).
const PARALLEL_COLLAPSE: usize = 16 * 1024;

/// Subtrees of at most this many primitives are collapsed as parallel tasks (see `collapse`).
pub(super) fn grain(count: usize) -> Option<u32> {
    (count >= PARALLEL_COLLAPSE).then_some((count / 64) as u32)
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
        let box_at = |i: usize| {
            let (lo, hi) = prim_at(i).bounds();
            f32_box(lo, hi)
        };
        let (mut bvh2, bvh2_nodes) =
            crate::binned::build_bvh2_with(count, box_at, MAX_LEAF, BLOCK as u32);
        // The root box is the exact union of the f32 boxes (which contain the primitives), and
        // every coordinate lies between its corners, so its corners hold the largest
        // magnitudes. Relative to the scene, so no absolute epsilon; see PAD_ULPS. The leaf
        // boxes are padded when the 8-wide nodes are written, so the build sees the exact boxes.
        let root = bvh2.nodes[0].aabb;
        let magnitude = root.min.abs().max(root.max.abs());
        let pad = real3(magnitude.into()) * (PAD_ULPS * Real::EPSILON);
        let order = std::mem::take(&mut bvh2.primitive_indices);
        // Every node opens at least one inner binary node (or is the single-leaf root).
        let node_capacity = bvh2_nodes / 2 + 1;
        let Collapsed {
            nodes,
            order,
            sources,
            depth,
        } = collapse(
            bvh2,
            &prim_at,
            order,
            (kinds, pad),
            grain(count),
            node_capacity,
        );
        // No `shrink_to_fit`: its realloc copied the nodes (15 ms for 1M triangles), while the
        // unused tail of the estimate was never touched, so it holds no memory.
        let (blocks, normals) = gather(&sources, &order, &prim_at, !normal_pool.is_empty());
        Some(Bvh {
            nodes,
            blocks,
            normals,
            normal_pool,
            stack_need: (WIDTH - 1) * depth + 1,
            magnitude: magnitude.max_element() as Real,
        })
    }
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
