//! The collapse of the binary BVH into 8-wide nodes, in pre-order (a node, then each child's
//! whole subtree), so every subtree is one contiguous run of nodes and of blocks.
//!
//! In parallel, the same tree bit for bit: a first walk collapses the top of the tree (the
//! skeleton) and leaves each subtree of at most `grain` primitives as a task; each task counts
//! the nodes and blocks it will write, which places every task and skeleton item where the
//! single walk would have written it; then the tasks write their subtrees straight into
//! their slices of the final arrays (no second copy, no fresh pages beside the final ones),
//! and the skeleton's items are copied to theirs with their children's final indices.

use obvhs::bvh2::Bvh2;
use rayon::prelude::*;

use super::bvh::{BvhPrim, Kinds, LeafCounts, Node8, INNER, MERGED, WIDTH};
use super::shapes::BLOCK;
use super::{real3, Vec3};

/// A skeleton's `Node8::child` that stands for a task's subtree: the task's index below it
/// (node indices stay below 2^28, see `Bvh::build`).
const TASK: u32 = 1 << 31;

/// The collapsed tree.
pub(super) struct Collapsed {
    /// 8-wide nodes in pre-order, the root first.
    pub(super) nodes: Vec<Node8>,
    /// The builder's leaf order, each leaf slot's range sorted by kind.
    pub(super) order: Vec<u32>,
    /// Each block's primitives: a range `(first, count)` of `order`.
    pub(super) sources: Vec<(u32, u32)>,
    /// Depth of the deepest node (the root is 1).
    pub(super) depth: usize,
}

/// A subtree left for a task by the skeleton walk.
struct Task {
    b2: usize,
    depth: usize,
    /// The skeleton's node and block counts when the walk reached it: what it had written
    /// by then comes before the subtree in pre-order, the rest after.
    node_at: usize,
    block_at: usize,
}

/// Where a walk writes: a growing vector (the single walk, the skeleton), or a task's slice
/// of the final array, whose first item has the final index `base`.
enum Sink<'a, T> {
    Grow(Vec<T>),
    Fill {
        items: &'a mut [T],
        len: usize,
        base: usize,
    },
}

impl<T> Sink<'_, T> {
    /// The final index the next item gets.
    fn next(&self) -> usize {
        match self {
            Sink::Grow(v) => v.len(),
            Sink::Fill { len, base, .. } => base + len,
        }
    }

    /// Appends `item`; returns its final index.
    fn push(&mut self, item: T) -> usize {
        let at = self.next();
        match self {
            Sink::Grow(v) => v.push(item),
            Sink::Fill { items, len, .. } => {
                items[*len] = item;
                *len += 1;
            }
        }
        at
    }

    /// The item of final index `at`.
    fn at(&mut self, at: usize) -> &mut T {
        match self {
            Sink::Grow(v) => &mut v[at],
            Sink::Fill { items, base, .. } => &mut items[at - *base],
        }
    }

    /// Whether a task's slice was filled exactly (its count pass agreed with its walk).
    fn is_full(&self) -> bool {
        match self {
            Sink::Grow(_) => true,
            Sink::Fill { items, len, .. } => items.len() == *len,
        }
    }

    /// The vector of a growing sink.
    fn into_vec(self) -> Vec<T> {
        match self {
            Sink::Grow(v) => v,
            Sink::Fill { .. } => unreachable!("only the top walk's sinks are taken"),
        }
    }
}

/// What a walk writes.
struct Out<'a> {
    nodes: Sink<'a, Node8>,
    blocks: Sink<'a, (u32, u32)>,
    /// Leaf slot ranges of `order` holding more than one kind, to sort by kind.
    mixed: Vec<(u32, u32)>,
    max_depth: usize,
}

impl<'a> Out<'a> {
    fn new(nodes: Sink<'a, Node8>, blocks: Sink<'a, (u32, u32)>) -> Self {
        Out {
            nodes,
            blocks,
            mixed: Vec::new(),
            max_depth: 0,
        }
    }
}

/// A node's children: (binary node, its leaf range if it becomes a leaf slot), and how many.
type Kids = ([(usize, Option<(u32, u32)>); WIDTH], usize);

/// Collapses the binary `bvh` below `b2` into 8-wide nodes; returns the index of the node made.
struct Collapser<'a, 'o, P> {
    bvh: &'a Bvh2,
    /// The primitive of a build index.
    prim_at: &'a P,
    /// The builder's leaf order of the primitives (leaves are contiguous ranges), which becomes ours.
    order: &'a [u32],
    /// What kinds `prims` holds.
    kinds: Kinds,
    pad: Vec3,
    /// Subtrees of at most this many primitives (by their leaves' span) become tasks.
    grain: Option<u32>,
    tasks: Vec<Task>,
    out: Out<'o>,
}

impl<P: Fn(usize) -> BvhPrim> Collapser<'_, '_, P> {
    /// How many primitives of each kind a leaf's range of `order` holds, and whether it holds
    /// more than one kind.
    fn kind_counts(&self, (first, count): (u32, u32)) -> ([usize; 3], bool) {
        let mut n = [0usize; 3];
        match (
            self.kinds.triangles,
            self.kinds.spheres,
            self.kinds.external,
        ) {
            (_, false, false) => n[0] = count as usize,
            (false, true, false) => n[1] = count as usize,
            (false, false, true) => n[2] = count as usize,
            _ => {
                for &i in &self.order[first as usize..(first + count) as usize] {
                    n[(self.prim_at)(i as usize).rank()] += 1;
                }
                return (n, true);
            }
        }
        (n, false)
    }

    /// A leaf's (first block, meta): its range of `order`, triangles put first, then spheres,
    /// then external primitives, each kind in blocks of [`BLOCK`]. A range of several kinds
    /// is noted in `mixed` and sorted once the collapse is done (the counts do not need it).
    fn leaf(&mut self, (first, count): (u32, u32)) -> (u32, u8) {
        let (n, mixed) = self.kind_counts((first, count));
        if mixed {
            self.out.mixed.push((first, count));
        }
        let start = self.out.blocks.next() as u32;
        let mut at = first;
        for &k in &n {
            let mut left = k as u32;
            while left > 0 {
                let take = left.min(BLOCK as u32);
                self.out.blocks.push((at, take));
                at += take;
                left -= take;
            }
        }
        let blocks = n.map(|k| k.div_ceil(BLOCK));
        (start, LeafCounts::meta(blocks[0], blocks[1], blocks[2]))
    }

    /// The primitives (first, count) of binary node `k` if it is a leaf.
    fn leaf_range(&self, k: usize) -> Option<(u32, u32)> {
        let node = &self.bvh.nodes[k];
        (node.prim_count > 0).then_some((node.first_index, node.prim_count))
    }

    /// The primitives (first, count) of binary node `k` if it is an inner node whose two
    /// children are leaves of at most [`MERGED`] primitives together.
    fn pair_range(&self, k: usize) -> Option<(u32, u32)> {
        let node = &self.bvh.nodes[k];
        if node.prim_count > 0 {
            return None;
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

    /// How many primitives the subtree of `b2` holds, by the span from its first leaf's
    /// first to its last leaf's end: exact for the builder's trees (each subtree a range of
    /// the order), and only a task size otherwise, which the tree made does not depend on.
    fn span(&self, b2: usize) -> u32 {
        let nodes = &self.bvh.nodes;
        let (mut a, mut b) = (b2, b2);
        while nodes[a].prim_count == 0 {
            a = nodes[a].first_index as usize;
        }
        while nodes[b].prim_count == 0 {
            b = nodes[b].first_index as usize + 1;
        }
        (nodes[b].first_index + nodes[b].prim_count).saturating_sub(nodes[a].first_index)
    }

    /// The children of the 8-wide node made from binary node `b2`.
    fn kids(&self, b2: usize) -> Kids {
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
        // A kid left unopened that is just two leaves would become a node of two children
        // (half of all nodes at 1M triangles): it becomes one leaf slot of both instead.
        for kid in &mut kids[..n_kids] {
            if kid.1.is_none() {
                kid.1 = self.pair_range(kid.0);
            }
        }
        (kids, n_kids)
    }

    /// How many nodes and blocks `node(b2, _)` writes (with no grain).
    fn count(&self, b2: usize) -> (usize, usize) {
        let (kids, n_kids) = self.kids(b2);
        (kids[..n_kids].iter()).fold((1, 0), |(nodes, blocks), &(k, range)| {
            let (n, b) = match range {
                Some(range) => {
                    let per_kind = self.kind_counts(range).0;
                    (0, per_kind.iter().map(|k| k.div_ceil(BLOCK)).sum())
                }
                None => self.count(k),
            };
            (nodes + n, blocks + b)
        })
    }

    fn node(&mut self, b2: usize, depth: usize) -> u32 {
        self.out.max_depth = self.out.max_depth.max(depth);
        let index = self.out.nodes.push(Node8::EMPTY);
        let (kids, n_kids) = self.kids(b2);
        for (slot, &(k, range)) in kids[..n_kids].iter().enumerate() {
            let b = self.padded(k);
            self.out.nodes.at(index).set_box(slot, b);
            if let Some(range) = range {
                let (child, meta) = self.leaf(range);
                let n = self.out.nodes.at(index);
                n.child[slot] = child;
                n.meta[slot] = meta;
            } else if self.grain.is_some_and(|g| self.span(k) <= g) {
                self.tasks.push(Task {
                    b2: k,
                    depth: depth + 1,
                    node_at: self.out.nodes.next(),
                    block_at: self.out.blocks.next(),
                });
                self.out.nodes.at(index).child[slot] = TASK | (self.tasks.len() - 1) as u32;
            } else {
                let child = self.node(k, depth + 1);
                self.out.nodes.at(index).child[slot] = child;
            }
        }
        self.out.nodes.at(index).set_order(n_kids);
        index as u32
    }
}

/// Collapses `bvh` (whose leaf order is `order`) into 8-wide nodes with boxes padded by `pad`:
/// in one walk when `grain` is None, else subtrees of at most `grain` primitives as parallel
/// tasks, each counting its nodes and blocks first, then writing them in place. The result
/// does not depend on `grain` or on the thread count. `node_capacity` bounds the node count
/// (see `Bvh::build`).
pub(super) fn collapse<P>(
    bvh: Bvh2,
    prim_at: &P,
    mut order: Vec<u32>,
    (kinds, pad): (Kinds, Vec3),
    grain: Option<u32>,
    node_capacity: usize,
) -> Collapsed
where
    P: Fn(usize) -> BvhPrim + Sync,
{
    let count = order.len();
    let walker = |grain, out| Collapser {
        bvh: &bvh,
        prim_at,
        order: &order,
        kinds,
        pad,
        grain,
        tasks: Vec::new(),
        out,
    };
    let (nodes, blocks) = if grain.is_none() {
        // Every node opens at least one inner binary node (or is the single-leaf root), so
        // this bound is never passed: no growth copies. Its untouched tail holds no memory.
        // Usually a block per three or four primitives (never more than one per primitive).
        let nodes = lumen_pages::vec_with_capacity(node_capacity);
        (nodes, Vec::with_capacity(count / 3 + 1))
    } else {
        (Vec::new(), Vec::new())
    };
    let mut top = walker(grain, Out::new(Sink::Grow(nodes), Sink::Grow(blocks)));
    top.node(0, 1);
    let (skeleton, tasks) = (top.out, top.tasks);
    let mut depth = skeleton.max_depth;
    let mut mixed = skeleton.mixed;
    let (skeleton_nodes, skeleton_blocks) = (skeleton.nodes.into_vec(), skeleton.blocks.into_vec());
    let (nodes, sources) = if tasks.is_empty() {
        (skeleton_nodes, skeleton_blocks)
    } else {
        let sizes: Vec<(usize, usize)> = (tasks.par_iter())
            .map(|t| {
                walker(
                    None,
                    Out::new(Sink::Grow(Vec::new()), Sink::Grow(Vec::new())),
                )
                .count(t.b2)
            })
            .collect();
        let node_sizes: Vec<usize> = sizes.iter().map(|s| s.0).collect();
        let block_sizes: Vec<usize> = sizes.iter().map(|s| s.1).collect();
        let node_layout = Layout::new(skeleton_nodes.len(), |t| tasks[t].node_at, &node_sizes);
        let block_layout = Layout::new(skeleton_blocks.len(), |t| tasks[t].block_at, &block_sizes);
        // Written twice, but first in parallel: that is where the fresh pages are faulted in.
        let mut nodes: Vec<Node8> = lumen_pages::vec_with_capacity(node_layout.total);
        let empty = (0..node_layout.total).into_par_iter().with_min_len(1024);
        nodes.par_extend(empty.map(|_| Node8::EMPTY));
        let mut blocks = vec![(0u32, 0u32); block_layout.total];
        let (skeleton_node_slices, task_nodes) = node_layout.split(&mut nodes);
        let (skeleton_block_slices, task_blocks) = block_layout.split(&mut blocks);
        for (s, slice) in skeleton_block_slices {
            slice.copy_from_slice(&skeleton_blocks[s..s + slice.len()]);
        }
        for (s, slice) in skeleton_node_slices {
            for (i, node) in slice.iter_mut().enumerate() {
                *node = final_skeleton_node(&skeleton_nodes[s + i], &node_layout, &block_layout);
            }
        }
        let jobs = (tasks.par_iter().enumerate()).zip(task_nodes.into_par_iter().zip(task_blocks));
        let done: Vec<(usize, Vec<(u32, u32)>)> = jobs
            .map(|((t, task), (nodes, blocks))| {
                let nodes = Sink::Fill {
                    items: nodes,
                    len: 0,
                    base: node_layout.task_start[t],
                };
                let blocks = Sink::Fill {
                    items: blocks,
                    len: 0,
                    base: block_layout.task_start[t],
                };
                let mut c = walker(None, Out::new(nodes, blocks));
                c.node(task.b2, task.depth);
                let full = c.out.nodes.is_full() && c.out.blocks.is_full();
                assert!(full, "a task's count and walk disagree");
                (c.out.max_depth, c.out.mixed)
            })
            .collect();
        for (d, m) in done {
            depth = depth.max(d);
            mixed.extend(m);
        }
        (nodes, blocks)
    };
    drop(bvh);
    sort_by_kind(&mut order, mixed, prim_at);
    Collapsed {
        nodes,
        order,
        sources,
        depth,
    }
}

/// A skeleton node with its children's final indices.
fn final_skeleton_node(node: &Node8, nodes: &Layout, blocks: &Layout) -> Node8 {
    let mut node = *node;
    for slot in 0..WIDTH {
        let c = node.child[slot] as usize;
        node.child[slot] = if node.meta[slot] != INNER {
            blocks.of_skeleton(c)
        } else if c & TASK as usize != 0 {
            nodes.task_start[c & !(TASK as usize)]
        } else if c != 0 {
            nodes.of_skeleton(c)
        } else {
            // An empty slot (child 0: no node's child is the root) stays as it is.
            continue;
        } as u32;
    }
    node
}

/// Where each piece of the pre-order goes: the skeleton's items before the first task, the
/// first task's, the skeleton's up to the second task, and so on.
struct Layout {
    /// Final index of each piece's first item, ascending.
    starts: Vec<usize>,
    /// Per piece: `Ok(skeleton index of its first item)` or `Err(task)`.
    pieces: Vec<Result<usize, usize>>,
    /// The skeleton's pieces: (skeleton index, final index) of their first items, ascending.
    skeleton: Vec<(usize, usize)>,
    /// Final index of each task's first item.
    task_start: Vec<usize>,
    /// Items in all.
    total: usize,
}

impl Layout {
    /// The layout of `skeleton` items and of `len.len()` tasks, task `t` of `len[t]` items
    /// placed where the skeleton walk had written `at(t)` of its own.
    fn new(skeleton: usize, at: impl Fn(usize) -> usize, len: &[usize]) -> Layout {
        let mut l = Layout {
            starts: Vec::new(),
            pieces: Vec::new(),
            skeleton: Vec::new(),
            task_start: Vec::with_capacity(len.len()),
            total: 0,
        };
        let mut next = 0;
        let mut skeleton_to = |l: &mut Layout, end: usize| {
            if end > next {
                l.starts.push(l.total);
                l.pieces.push(Ok(next));
                l.skeleton.push((next, l.total));
                l.total += end - next;
                next = end;
            }
        };
        for (t, &len) in len.iter().enumerate() {
            skeleton_to(&mut l, at(t));
            l.task_start.push(l.total);
            l.starts.push(l.total);
            l.pieces.push(Err(t));
            l.total += len;
        }
        skeleton_to(&mut l, skeleton);
        l
    }

    /// The final index of skeleton item `i`.
    fn of_skeleton(&self, i: usize) -> usize {
        let (s, start) = self.skeleton[self.skeleton.partition_point(|&(s, _)| s <= i) - 1];
        start + (i - s)
    }

    /// `items` (`total` of them) cut into the pieces: the skeleton's, with the skeleton index
    /// of their first items, and each task's, in task order.
    #[allow(clippy::type_complexity)]
    fn split<'a, T>(
        &self,
        mut items: &'a mut [T],
    ) -> (Vec<(usize, &'a mut [T])>, Vec<&'a mut [T]>) {
        let mut skeleton = Vec::with_capacity(self.skeleton.len());
        let mut tasks = Vec::with_capacity(self.task_start.len());
        let ends = self.starts.iter().skip(1).copied().chain([self.total]);
        for ((&piece, &start), end) in self.pieces.iter().zip(&self.starts).zip(ends) {
            let (head, rest) = items.split_at_mut(end - start);
            items = rest;
            match piece {
                Ok(s) => skeleton.push((s, head)),
                Err(_) => tasks.push(head),
            }
        }
        (skeleton, tasks)
    }
}

/// Sorts each leaf slot range of `order` in `ranges` (disjoint) by kind, triangles first,
/// then spheres, then external primitives.
fn sort_by_kind<P>(order: &mut [u32], mut ranges: Vec<(u32, u32)>, prim_at: &P)
where
    P: Fn(usize) -> BvhPrim + Sync,
{
    ranges.sort_unstable();
    let mut slices = Vec::with_capacity(ranges.len());
    let (mut rest, mut at) = (order, 0);
    for (first, count) in ranges {
        let (_, tail) = rest.split_at_mut((first - at) as usize);
        let (range, tail) = tail.split_at_mut(count as usize);
        slices.push(range);
        (rest, at) = (tail, first + count);
    }
    slices
        .par_iter_mut()
        .with_min_len(64)
        .for_each(|range| range.sort_by_key(|&i| prim_at(i as usize).rank()));
}

#[cfg(test)]
mod tests {
    use super::super::bvh::{MAX_LEAF, NO_NORMALS};
    use super::super::f32_box;
    use super::*;
    use crate::tests::Rng;

    /// `n` random primitives of the kinds `kinds` allows (triangles, some of them degenerate,
    /// spheres, external boxes), small against the unit cube they are spread over.
    fn random_prims(rng: &mut Rng, n: usize, kinds: Kinds) -> Vec<BvhPrim> {
        let allowed: Vec<usize> = [kinds.triangles, kinds.spheres, kinds.external]
            .iter()
            .enumerate()
            .filter_map(|(k, &on)| on.then_some(k))
            .collect();
        let size = 2.0 / (n as f32).cbrt();
        (0..n)
            .map(|i| {
                let id = i as u32;
                let c = real3(rng.vec_in_box(glam::Vec3::ZERO, glam::Vec3::ONE));
                let r = || real3(glam::Vec3::splat(size)) * 0.5;
                let d = real3(rng.vec_in_box(glam::Vec3::splat(-size), glam::Vec3::splat(size)));
                match allowed[rng.int(0, allowed.len() as i32 - 1) as usize] {
                    // One triangle in eight has its three vertices on a line.
                    0 if i % 8 == 0 => BvhPrim::Triangle {
                        v: [c, c + d, c + d * 2.0],
                        id,
                        normals: NO_NORMALS,
                    },
                    0 => {
                        let e = real3(
                            rng.vec_in_box(glam::Vec3::splat(-size), glam::Vec3::splat(size)),
                        );
                        BvhPrim::Triangle {
                            v: [c, c + d, c + e],
                            id,
                            normals: [id, id + 1, id + 2],
                        }
                    }
                    1 => BvhPrim::Sphere {
                        center: c,
                        radius: r().x * super::super::Real::from(rng.range(0.1, 1.0)),
                        id,
                    },
                    _ => BvhPrim::External {
                        lo: c - r(),
                        hi: c + d.abs() + r(),
                        id,
                    },
                }
            })
            .collect()
    }

    /// Everything a collapse gives, as bits.
    type Digest = (
        Vec<(Vec<u64>, [u32; 8], [u8; 8], [u8; 24])>,
        Vec<u32>,
        Vec<(u32, u32)>,
        usize,
    );

    fn collapsed(prims: &[BvhPrim], kinds: Kinds, grain: Option<u32>) -> Digest {
        let prim_at = |i: usize| prims[i];
        let box_at = |i: usize| {
            let (lo, hi) = prims[i].bounds();
            f32_box(lo, hi)
        };
        let (mut bvh2, bvh2_nodes) =
            crate::binned::build_bvh2_with(prims.len(), box_at, MAX_LEAF, BLOCK as u32);
        let order = std::mem::take(&mut bvh2.primitive_indices);
        let pad = real3(glam::Vec3::splat(1e-6));
        let c = collapse(
            bvh2,
            &prim_at,
            order,
            (kinds, pad),
            grain,
            bvh2_nodes / 2 + 1,
        );
        let nodes = c.nodes.iter().map(Node8::bits).collect();
        (nodes, c.order, c.sources, c.depth)
    }

    /// Every mix of kinds, one at a time or together.
    fn all_kinds() -> impl Iterator<Item = Kinds> {
        (1..8).map(|m| Kinds {
            triangles: m & 1 != 0,
            spheres: m & 2 != 0,
            external: m & 4 != 0,
        })
    }

    /// The parallel collapse gives the single walk's tree bit for bit, whatever the grain
    /// and the thread count, on every size from 1 to 64 primitives and every mix of kinds.
    #[test]
    fn tasks_give_the_single_walks_tree_on_small_inputs() {
        let mut rng = Rng::new(32);
        let pools: Vec<_> = [1, 2, 7]
            .map(|n| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .unwrap()
            })
            .into();
        let mut split = 0;
        for n in 1..=64 {
            for kinds in all_kinds() {
                let prims = random_prims(&mut rng, n, kinds);
                let serial = collapsed(&prims, kinds, None);
                // An inner node spans at least 2: every inner child of the root is a task at 1000.
                for grain in [2, 4, 9, 20, 1000] {
                    for pool in &pools {
                        let tasks = pool.install(|| collapsed(&prims, kinds, Some(grain)));
                        assert_eq!(tasks, serial, "{n} primitives, grain {grain}");
                    }
                }
                split += (serial.0.len() > 1) as usize;
            }
        }
        // A tree of more than one node has an inner child below the root: a task at grain 1000.
        assert!(split > 100, "{split}");
    }

    /// The same on 200,000 mixed primitives, with the grain `Bvh::build` uses and finer ones.
    #[test]
    fn tasks_give_the_single_walks_tree_on_a_large_input() {
        let mut rng = Rng::new(7);
        let n = 200_000;
        for kinds in [
            Kinds {
                triangles: true,
                ..Kinds::default()
            },
            Kinds {
                triangles: true,
                spheres: true,
                external: true,
            },
        ] {
            let prims = random_prims(&mut rng, n, kinds);
            let serial = collapsed(&prims, kinds, None);
            assert!(serial.0.len() > 5_000, "{}", serial.0.len());
            for threads in [1, 2, 7] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                for grain in [super::super::build::grain(n).unwrap(), 500] {
                    let tasks = pool.install(|| collapsed(&prims, kinds, Some(grain)));
                    assert!(tasks == serial, "{threads} threads, grain {grain}");
                }
            }
        }
    }
}
