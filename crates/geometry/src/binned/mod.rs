//! A parallel binned-SAH builder: of obvhs binary BVHs (replaces obvhs' PLOC `build_bvh2`;
//! the tests and `examples/build_bench.rs`), and straight into 8-wide nodes (`wide.rs`, what
//! the BVH is built with), both from the same node splits (`split.rs`).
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
//! [`build_bvh2_with`] leaves those gaps (unreachable slots); [`build_bvh2`] closes them, for
//! the tests and for anything that needs a dense obvhs tree.

mod bins;
mod refs;
mod split;
#[cfg(test)]
mod tests;
mod wide;

use obvhs::aabb::Aabb;
use obvhs::bvh2::{Bvh2, DEFAULT_MAX_STACK_DEPTH};
use rayon::prelude::*;

use refs::{records, span_of, INDEX_TAG};
use split::Builder;
pub(crate) use wide::{build_wide, Kid, KidOf, Wide, Writer, WIDE};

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
    let mut bvh = build_bvh2_with(boxes.len(), |i| boxes[i], max_leaf, 1).0;
    close_gaps(&mut bvh);
    bvh
}

/// [`build_bvh2`] over the `n` boxes `box_at(0..n)`, each asked for once (in parallel), so the
/// caller need not hold them in an array of its own: the 32-byte records are the only copy.
///
/// The node array keeps the unused tails of the reserved ranges (see the module doc): nodes
/// not reachable from the root, which is all that differs from [`build_bvh2`]'s tree. Also
/// returns the number of reachable nodes.
///
/// The SAH counts a leaf's primitives in blocks of `block` (clamped to 1..=max_leaf), each
/// costing as much as one primitive: Embree's count for leaves tested `block` at a time
/// (`build_bvh2` counts every primitive, `block` 1).
pub(crate) fn build_bvh2_with(
    n: usize,
    box_at: impl Fn(usize) -> Aabb + Sync,
    max_leaf: u32,
    block: u32,
) -> (Bvh2, usize) {
    if n == 0 {
        return (Bvh2::default(), 0);
    }
    // Node indices (up to 2n - 1) are u32, and a record keeps 30 bits of index.
    assert!(n < INDEX_TAG as usize, "too many primitives for a Bvh2");
    let mut refs = records(n, box_at);
    let span = span_of(&refs);
    // Zeroed by the allocator: the slots no subtree uses are never touched, so never mapped.
    let mut bvh = Bvh2::zeroed(n);
    // Not advised to use huge pages: its unused tails would then be backed too (measured:
    // 35 MB more at the peak of a 1M-triangle build, and slower).
    let max_leaf = max_leaf.clamp(1, 255);
    let builder = Builder {
        max_leaf: max_leaf as usize,
        block: block.clamp(1, max_leaf) as usize,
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
