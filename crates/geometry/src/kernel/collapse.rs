//! The collapse of the binary BVH into 8-wide nodes, in pre-order (a node, then each child's
//! whole subtree), so every subtree is one contiguous run of nodes and of blocks.
//!
//! In parallel, the same tree bit for bit: a first walk collapses the top of the tree (the
//! skeleton) and leaves each subtree of at most `grain` primitives as a task; the tasks
//! collapse into their own vectors (indices relative to their start), and the splice puts
//! them where the single walk would have written them, adding the offsets.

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

/// A collapsed subtree (or the skeleton), node and block indices relative to its start.
#[derive(Default)]
struct Part {
    nodes: Vec<Node8>,
    blocks: Vec<(u32, u32)>,
    /// Leaf slot ranges of `order` holding more than one kind, to sort by kind.
    mixed: Vec<(u32, u32)>,
    max_depth: usize,
}

/// Collapses the binary `bvh` below `b2` into 8-wide nodes; returns the index of the node made.
struct Collapser<'a, P> {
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
    out: Part,
}

impl<P: Fn(usize) -> BvhPrim> Collapser<'_, P> {
    /// A leaf's (first block, meta): its range of `order`, triangles put first, then spheres,
    /// then external primitives, each kind in blocks of [`BLOCK`]. A range of several kinds
    /// is noted in `mixed` and sorted once the collapse is done (the counts do not need it).
    fn leaf(&mut self, (first, count): (u32, u32)) -> (u32, u8) {
        let Kinds {
            triangles,
            spheres,
            external,
        } = self.kinds;
        let mut n = [0usize; 3];
        match (triangles, spheres, external) {
            (_, false, false) => n[0] = count as usize,
            (false, true, false) => n[1] = count as usize,
            (false, false, true) => n[2] = count as usize,
            _ => {
                let range = &self.order[first as usize..(first + count) as usize];
                for &i in range {
                    n[(self.prim_at)(i as usize).rank()] += 1;
                }
                self.out.mixed.push((first, count));
            }
        }
        let start = self.out.blocks.len() as u32;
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

    fn node(&mut self, b2: usize, depth: usize) -> u32 {
        self.out.max_depth = self.out.max_depth.max(depth);
        let index = self.out.nodes.len();
        self.out.nodes.push(Node8::EMPTY);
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
        for (slot, &(k, range)) in kids[..n_kids].iter().enumerate() {
            let b = self.padded(k);
            self.out.nodes[index].set_box(slot, b);
            if let Some(range) = range {
                let (child, meta) = self.leaf(range);
                let n = &mut self.out.nodes[index];
                n.child[slot] = child;
                n.meta[slot] = meta;
            } else if self.grain.is_some_and(|g| self.span(k) <= g) {
                self.tasks.push(Task {
                    b2: k,
                    depth: depth + 1,
                    node_at: self.out.nodes.len(),
                    block_at: self.out.blocks.len(),
                });
                self.out.nodes[index].child[slot] = TASK | (self.tasks.len() - 1) as u32;
            } else {
                let child = self.node(k, depth + 1);
                self.out.nodes[index].child[slot] = child;
            }
        }
        self.out.nodes[index].set_order(n_kids);
        index as u32
    }
}

/// Collapses `bvh` (whose leaf order is `order`) into 8-wide nodes with boxes padded by `pad`:
/// in one walk when `grain` is None, else subtrees of at most `grain` primitives as parallel
/// tasks. The result does not depend on `grain` or on the thread count. `node_capacity`
/// bounds the node count (see `Bvh::build`).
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
    let mut top = walker(grain, Part::default());
    if grain.is_none() {
        // Every node opens at least one inner binary node (or is the single-leaf root), so
        // this bound is never passed: no growth copies. Its untouched tail holds no memory.
        top.out.nodes = lumen_pages::vec_with_capacity(node_capacity);
        // Usually a block per three or four primitives (never more than one per primitive).
        top.out.blocks = Vec::with_capacity(count / 3 + 1);
    }
    top.node(0, 1);
    let (mut skeleton, tasks) = (top.out, top.tasks);
    let parts: Vec<Part> = tasks
        .par_iter()
        .map(|t| {
            // The same bounds as the whole tree's, for the task's span of primitives.
            let span = walker(None, Part::default()).span(t.b2) as usize;
            let out = Part {
                nodes: Vec::with_capacity(span / 2 + 1),
                blocks: Vec::with_capacity(span / 3 + 1),
                ..Part::default()
            };
            let mut c = walker(None, out);
            c.node(t.b2, t.depth);
            c.out
        })
        .collect();
    drop(bvh);
    let depth = (parts.iter().map(|p| p.max_depth)).fold(skeleton.max_depth, usize::max);
    let mut mixed = std::mem::take(&mut skeleton.mixed);
    mixed.extend(parts.iter().flat_map(|p| p.mixed.iter().copied()));
    let (nodes, sources) = if parts.is_empty() {
        (skeleton.nodes, skeleton.blocks)
    } else {
        splice(skeleton, &tasks, &parts)
    };
    drop(parts);
    sort_by_kind(&mut order, mixed, prim_at);
    Collapsed {
        nodes,
        order,
        sources,
        depth,
    }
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
            if len > 0 {
                l.starts.push(l.total);
                l.pieces.push(Err(t));
                l.total += len;
            }
        }
        skeleton_to(&mut l, skeleton);
        l
    }

    /// The final index of skeleton item `i`.
    fn of_skeleton(&self, i: usize) -> usize {
        let (s, start) = self.skeleton[self.skeleton.partition_point(|&(s, _)| s <= i) - 1];
        start + (i - s)
    }

    /// The piece holding final item `j`, and `j`'s index in it.
    fn piece(&self, j: usize) -> (Result<usize, usize>, usize) {
        let p = self.starts.partition_point(|&s| s <= j) - 1;
        (self.pieces[p], j - self.starts[p])
    }
}

/// The skeleton's and the parts' nodes and blocks, in pre-order, with final indices.
fn splice(skeleton: Part, tasks: &[Task], parts: &[Part]) -> (Vec<Node8>, Vec<(u32, u32)>) {
    let lens = |f: fn(&Part) -> usize| parts.iter().map(f).collect::<Vec<_>>();
    let nodes = Layout::new(
        skeleton.nodes.len(),
        |t| tasks[t].node_at,
        &lens(|p| p.nodes.len()),
    );
    let blocks = Layout::new(
        skeleton.blocks.len(),
        |t| tasks[t].block_at,
        &lens(|p| p.blocks.len()),
    );
    let mut out_nodes: Vec<Node8> = lumen_pages::vec_with_capacity(nodes.total);
    out_nodes.par_extend((0..nodes.total).into_par_iter().with_min_len(64).map(|j| {
        let (piece, i) = nodes.piece(j);
        let mut node = match piece {
            Ok(s) => skeleton.nodes[s + i],
            Err(t) => parts[t].nodes[i],
        };
        for slot in 0..WIDTH {
            let c = node.child[slot] as usize;
            node.child[slot] = match piece {
                // An empty slot (child 0, and no node's child is the root) stays as it is.
                _ if node.meta[slot] == INNER && c == 0 => continue,
                Ok(_) if node.meta[slot] == INNER && c & TASK as usize != 0 => {
                    nodes.task_start[c & !(TASK as usize)]
                }
                Ok(_) if node.meta[slot] == INNER => nodes.of_skeleton(c),
                Ok(_) => blocks.of_skeleton(c),
                Err(t) if node.meta[slot] == INNER => nodes.task_start[t] + c,
                Err(t) => blocks.task_start[t] + c,
            } as u32;
        }
        node
    }));
    let mut out_blocks: Vec<(u32, u32)> = Vec::with_capacity(blocks.total);
    out_blocks.par_extend(
        (0..blocks.total)
            .into_par_iter()
            .with_min_len(256)
            .map(|j| match blocks.piece(j) {
                (Ok(s), i) => skeleton.blocks[s + i],
                (Err(t), i) => parts[t].blocks[i],
            }),
    );
    (out_nodes, out_blocks)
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
                for grain in [super::super::bvh::grain(n).unwrap(), 500] {
                    let tasks = pool.install(|| collapsed(&prims, kinds, Some(grain)));
                    assert!(tasks == serial, "{threads} threads, grain {grain}");
                }
            }
        }
    }
}
