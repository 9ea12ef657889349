//! The direct 8-wide build: the binned-SAH splits of `split.rs`, made straight into 8-wide
//! nodes with no binary node array and no collapse pass.
//!
//! A node starts from its own split and opens its largest (by box area) child that is not a
//! leaf, by that child's split, until it has eight children, as the usual binary-to-8-wide
//! collapse opens the binary tree (and as Embree's BVH8 builder does). A child left
//! unopened whose two halves would both be leaves, of at most `2 block` primitives together,
//! becomes one leaf slot of both. Every choice depends on the input only.
//!
//! Nodes come out in pre-order, a node's own leaf blocks before its children's subtrees. In
//! parallel: subtrees of at most `grain` primitives are built sequentially as tasks into
//! vectors of their own (indices local to the task); the nodes above them (the skeleton) hold
//! their children's pieces; once all are built, each piece's place in the final arrays follows
//! from the sizes, and the pieces are copied there in parallel, their indices shifted. The
//! tasks and the skeleton lay out their nodes and blocks alike, so the result depends on
//! neither the thread count nor the grain.

use obvhs::aabb::Aabb;
use rayon::prelude::*;

use super::refs::{records, span_of, Ref, Span, INDEX_TAG};
use super::split::{Builder, Scratch, Split};
use super::PAR_BUILD;

/// Children per node.
pub(crate) const WIDE: usize = 8;

/// A child of a node, as the [`Writer`] gets it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Kid {
    /// Exact union of its primitives' boxes.
    pub(crate) bounds: Aabb,
    /// What it is.
    pub(crate) of: KidOf,
}

/// An inner child or a leaf slot.
#[derive(Clone, Copy, Debug)]
pub(crate) enum KidOf {
    /// The node of this index (local to the piece being built until [`Writer::shift`]).
    Node(u32),
    /// A leaf: its blocks start at `block` (local like `Node`'s index), `counts[r]`
    /// primitives of rank `r`, one kind after another, `block` at most per block.
    Leaf {
        /// First block.
        block: u32,
        /// Primitives of each rank.
        counts: [u32; 3],
    },
}

/// Makes the caller's nodes from the builder's decisions.
pub(crate) trait Writer: Sync {
    /// A node.
    type Node: Copy + Send + Sync;
    /// A node with no children (a placeholder until its children are built).
    const EMPTY: Self::Node;
    /// Whether the primitives are of more than one rank (leaves must then group them).
    fn mixed(&self) -> bool;
    /// The rank (0, 1 or 2) of primitive `i`: a leaf holds its ranks in that order.
    fn rank(&self, i: u32) -> usize;
    /// The node of `kids` (1 to [`WIDE`]), in slot order.
    fn node(&self, kids: &[Kid]) -> Self::Node;
    /// Adds `nodes` to the node's inner child indices and `blocks` to its leaves' blocks.
    fn shift(&self, node: &mut Self::Node, nodes: u32, blocks: u32);
}

/// The built tree.
pub(crate) struct Wide<N> {
    /// Nodes in pre-order, the root first.
    pub(crate) nodes: Vec<N>,
    /// Each block's primitives: a range `(first, count)` of `order`.
    pub(crate) sources: Vec<(u32, u32)>,
    /// The primitives in leaf order.
    pub(crate) order: Vec<u32>,
    /// Depth of the deepest node (the root is 1).
    pub(crate) depth: usize,
}

/// Builds over the `n` boxes `box_at(0..n)` with leaves of at most `block` (clamped to
/// 1..=255) primitives, counted by the SAH as one block each, and leaf slots of up to two
/// blocks; `writer` makes the writer from the root box. Subtrees of at most `grain`
/// primitives are parallel tasks (None: one sequential build). None when `n` is 0.
///
/// # Panics
///
/// With 2^30 boxes or more (a record keeps 30 bits of index).
pub(crate) fn build_wide<W: Writer>(
    n: usize,
    box_at: impl Fn(usize) -> Aabb + Sync,
    block: u32,
    grain: Option<usize>,
    writer: impl FnOnce(&Aabb) -> W,
) -> Option<Wide<W::Node>> {
    if n == 0 {
        return None;
    }
    assert!(
        n < INDEX_TAG as usize,
        "too many primitives for the builder"
    );
    let mut refs = records(n, box_at);
    let span = span_of(&refs);
    let root = span.bounds.aabb();
    let w = writer(&root);
    let block = block.clamp(1, 255) as usize;
    let b = Wider {
        builder: Builder {
            max_leaf: block,
            block,
        },
        merged: 2 * block,
        w: &w,
    };
    let split = b.builder.split(&span, &mut refs, 0, &mut Scratch::new());
    let root = Open {
        top: Top { span, split },
        lo: 0,
        len: n,
        depth: 0,
    };
    let grain = grain.unwrap_or(n).max(1);
    let piece = b.par(root, &mut refs, 0, 1, grain);
    let mut order: Vec<u32> = lumen_pages::vec_with_capacity(n);
    order.par_extend(refs.par_iter().map(Ref::index));
    // Before the pieces are copied: the records are the build's largest temporary.
    drop(refs);
    let depth = piece.depth();
    let (nodes, sources) = match piece {
        Piece::Task(t) => (t.nodes, t.sources),
        skeleton => flatten(&w, &skeleton),
    };
    Some(Wide {
        nodes,
        sources,
        order,
        depth,
    })
}

/// A node's primitives and their split, already applied to them.
#[derive(Clone, Copy)]
struct Top {
    span: Span,
    split: Split,
}

/// A child while its node opens: `len` records from `lo` (in the node's records), its split
/// decided (and applied), at binary depth `depth`.
#[derive(Clone, Copy)]
struct Open {
    top: Top,
    lo: usize,
    len: usize,
    depth: u32,
}

impl Open {
    /// The area the opening compares; leaves are never opened.
    fn openable(&self) -> Option<f32> {
        matches!(self.top.split, Split::Inner(..)).then(|| self.top.span.bounds.half_area())
    }
}

/// A child once its node is open.
#[derive(Clone, Copy)]
enum Final {
    /// A leaf slot of its records.
    Leaf(Open),
    /// An inner node, built from its split.
    Node(Open),
}

/// A sequential task's output, its indices local to it.
struct TaskOut<N> {
    nodes: Vec<N>,
    sources: Vec<(u32, u32)>,
    depth: usize,
    scratch: Box<Scratch>,
}

/// A built subtree: a task's, or a skeleton node with its own leaves' blocks and its inner
/// children's pieces (in the order they follow it).
enum Piece<N> {
    Task(TaskOut<N>),
    Skeleton {
        node: N,
        sources: Vec<(u32, u32)>,
        kids: Vec<Piece<N>>,
        nodes: usize,
        blocks: usize,
        depth: usize,
    },
}

impl<N> Piece<N> {
    /// Nodes of the whole piece.
    fn nodes(&self) -> usize {
        match self {
            Piece::Task(t) => t.nodes.len(),
            Piece::Skeleton { nodes, .. } => *nodes,
        }
    }

    /// Blocks of the whole piece.
    fn blocks(&self) -> usize {
        match self {
            Piece::Task(t) => t.sources.len(),
            Piece::Skeleton { blocks, .. } => *blocks,
        }
    }

    /// Deepest node of the piece.
    fn depth(&self) -> usize {
        match self {
            Piece::Task(t) => t.depth,
            Piece::Skeleton { depth, .. } => *depth,
        }
    }
}

/// The builder with its writer.
struct Wider<'w, W> {
    builder: Builder,
    /// Most primitives in a leaf slot of two blocks.
    merged: usize,
    w: &'w W,
}

impl<W: Writer> Wider<'_, W> {
    /// The splits of both halves of a split (`k` records go left), in parallel when large.
    fn halves(
        &self,
        refs: &mut [Ref],
        (k, ls, rs): (usize, Span, Span),
        depth: u32,
        scratch: &mut Scratch,
    ) -> (Top, Top) {
        let large = refs.len() > PAR_BUILD;
        let (l, r) = refs.split_at_mut(k);
        let b = &self.builder;
        let (a, c) = if large {
            rayon::join(
                || b.split(&ls, l, depth, &mut Scratch::new()),
                || b.split(&rs, r, depth, &mut Scratch::new()),
            )
        } else {
            (
                b.split(&ls, l, depth, scratch),
                b.split(&rs, r, depth, scratch),
            )
        };
        (Top { span: ls, split: a }, Top { span: rs, split: c })
    }

    /// The children of the node `node` over `refs` (all of its records).
    fn open(&self, node: Open, refs: &mut [Ref], scratch: &mut Scratch) -> ([Final; WIDE], usize) {
        let whole = Open {
            lo: 0,
            len: refs.len(),
            ..node
        };
        let mut kids = [whole; WIDE];
        let mut n = 1;
        // A node that is a leaf (only ever the root) is a node of one leaf slot.
        while n < WIDE {
            let mut best = None;
            let mut best_area = f32::NEG_INFINITY;
            for (i, kid) in kids[..n].iter().enumerate() {
                if let Some(area) = kid.openable() {
                    if area > best_area || best.is_none() {
                        (best, best_area) = (Some(i), area);
                    }
                }
            }
            let Some(i) = best else { break };
            let o = kids[i];
            let Split::Inner(k, ls, rs) = o.top.split else {
                unreachable!("only inner children are opened")
            };
            let sub = &mut refs[o.lo..o.lo + o.len];
            let (a, b) = self.halves(sub, (k, ls, rs), o.depth + 1, scratch);
            let d = o.depth + 1;
            kids[i] = Open {
                top: a,
                lo: o.lo,
                len: k,
                depth: d,
            };
            kids[n] = Open {
                top: b,
                lo: o.lo + k,
                len: o.len - k,
                depth: d,
            };
            n += 1;
        }
        let mut out = [Final::Leaf(whole); WIDE];
        for (f, kid) in out.iter_mut().zip(&kids[..n]) {
            *f = self.finish(*kid, &mut refs[kid.lo..kid.lo + kid.len], scratch);
        }
        (out, n)
    }

    /// Whether a child stays a leaf, becomes one leaf slot of its two halves (both leaves,
    /// of at most `merged` primitives together: a node of two leaves otherwise, half of all
    /// nodes on tessellated meshes), or is an inner node.
    fn finish(&self, kid: Open, refs: &mut [Ref], scratch: &mut Scratch) -> Final {
        let Split::Inner(k, ls, rs) = kid.top.split else {
            return Final::Leaf(kid);
        };
        // Halves larger than a leaf cannot be leaves: no need to split them to know.
        let max_leaf = self.builder.max_leaf;
        if kid.len <= self.merged && k <= max_leaf && kid.len - k <= max_leaf {
            let (a, b) = self.halves(refs, (k, ls, rs), kid.depth + 1, scratch);
            if matches!((a.split, b.split), (Split::Leaf, Split::Leaf)) {
                return Final::Leaf(kid);
            }
        }
        Final::Node(kid)
    }

    /// Groups a leaf's records by rank and appends its blocks (`base`: the leaf order index
    /// of `refs[0]`).
    fn leaf(&self, refs: &mut [Ref], base: u32, sources: &mut Vec<(u32, u32)>) -> KidOf {
        let mut counts = [0u32; 3];
        if self.w.mixed() {
            // At most `merged` records: an insertion sort, stable, by rank.
            let rank = |r: &Ref| self.w.rank(r.index());
            for i in 1..refs.len() {
                let mut j = i;
                while j > 0 && rank(&refs[j - 1]) > rank(&refs[j]) {
                    refs.swap(j - 1, j);
                    j -= 1;
                }
            }
            for r in refs.iter() {
                counts[rank(r)] += 1;
            }
        } else {
            counts[self.w.rank(refs[0].index())] = refs.len() as u32;
        }
        let block = sources.len() as u32;
        let mut at = base;
        for &c in &counts {
            let mut left = c;
            while left > 0 {
                let take = left.min(self.builder.block as u32);
                sources.push((at, take));
                at += take;
                left -= take;
            }
        }
        KidOf::Leaf { block, counts }
    }

    /// Builds the subtree of `node` over `refs` (all its records, leaf order from `base`, node
    /// depth `wd`) sequentially into `t`; returns its root's index in `t`.
    fn seq(
        &self,
        node: Open,
        refs: &mut [Ref],
        base: u32,
        wd: usize,
        t: &mut TaskOut<W::Node>,
    ) -> u32 {
        t.depth = t.depth.max(wd);
        let (kids, n) = self.open(node, refs, &mut t.scratch);
        let index = t.nodes.len();
        t.nodes.push(W::EMPTY);
        let mut out = [Kid {
            bounds: Aabb::empty(),
            of: KidOf::Node(0),
        }; WIDE];
        for (o, kid) in out.iter_mut().zip(&kids[..n]) {
            if let Final::Leaf(k) = *kid {
                let sub = &mut refs[k.lo..k.lo + k.len];
                *o = Kid {
                    bounds: k.top.span.bounds.aabb(),
                    of: self.leaf(sub, base + k.lo as u32, &mut t.sources),
                };
            }
        }
        for (o, kid) in out.iter_mut().zip(&kids[..n]) {
            if let Final::Node(k) = *kid {
                let sub = &mut refs[k.lo..k.lo + k.len];
                let child = self.seq(k, sub, base + k.lo as u32, wd + 1, t);
                *o = Kid {
                    bounds: k.top.span.bounds.aabb(),
                    of: KidOf::Node(child),
                };
            }
        }
        t.nodes[index] = self.w.node(&out[..n]);
        index as u32
    }

    /// Builds the subtree over `refs` (as `seq`): as one task when it has at most `grain`
    /// primitives, else as a skeleton node whose inner children are built in parallel.
    fn par(
        &self,
        node: Open,
        refs: &mut [Ref],
        base: u32,
        wd: usize,
        grain: usize,
    ) -> Piece<W::Node> {
        let m = refs.len();
        if m <= grain {
            let mut t = TaskOut {
                // About one node per eight primitives and a block per three: never grown
                // in practice, and the untouched tails hold no memory.
                nodes: Vec::with_capacity(m / 4 + 1),
                sources: Vec::with_capacity(m / 2 + 1),
                depth: wd,
                scratch: Scratch::new(),
            };
            self.seq(node, refs, base, wd, &mut t);
            return Piece::Task(t);
        }
        let (kids, n) = self.open(node, refs, &mut Scratch::new());
        let mut out = [Kid {
            bounds: Aabb::empty(),
            of: KidOf::Node(0),
        }; WIDE];
        let mut sources = Vec::new();
        let mut inner = Vec::with_capacity(WIDE);
        for (slot, (o, kid)) in out.iter_mut().zip(&kids[..n]).enumerate() {
            let (Final::Leaf(k) | Final::Node(k)) = *kid;
            o.bounds = k.top.span.bounds.aabb();
            match *kid {
                Final::Leaf(k) => {
                    let sub = &mut refs[k.lo..k.lo + k.len];
                    o.of = self.leaf(sub, base + k.lo as u32, &mut sources);
                }
                Final::Node(k) => inner.push((slot, k)),
            }
        }
        // Disjoint record slices for the inner children, in slot order.
        let mut subs: Vec<(usize, Open, &mut [Ref])> = Vec::with_capacity(inner.len());
        let mut sorted = inner.clone();
        sorted.sort_by_key(|(_, k)| k.lo);
        let (mut rest, mut at) = (&mut refs[..], 0);
        for (slot, k) in sorted {
            let (_, tail) = rest.split_at_mut(k.lo - at);
            let (sub, tail) = tail.split_at_mut(k.len);
            subs.push((slot, k, sub));
            (rest, at) = (tail, k.lo + k.len);
        }
        subs.sort_by_key(|(slot, _, _)| *slot);
        let kids: Vec<Piece<W::Node>> = subs
            .into_par_iter()
            .map(|(_, k, sub)| self.par(k, sub, base + k.lo as u32, wd + 1, grain))
            .collect();
        let (mut nodes, mut blocks, mut deepest) = (1, sources.len(), wd);
        for (&(slot, _), piece) in inner.iter().zip(&kids) {
            out[slot].of = KidOf::Node(nodes as u32);
            nodes += piece.nodes();
            blocks += piece.blocks();
            deepest = deepest.max(piece.depth());
        }
        Piece::Skeleton {
            node: self.w.node(&out[..n]),
            sources,
            kids,
            nodes,
            blocks,
            depth: deepest,
        }
    }
}

/// A piece's own items and where they go: its node (a skeleton's) or nodes (a task's) and
/// blocks, from final indices `node_at` and `block_at`.
struct Job<'p, N> {
    piece: &'p Piece<N>,
    node_at: usize,
    block_at: usize,
}

/// Lists the pieces under `piece` (placed at `node_at`, `block_at`) in pre-order.
fn jobs<'p, N>(piece: &'p Piece<N>, node_at: usize, block_at: usize, out: &mut Vec<Job<'p, N>>) {
    out.push(Job {
        piece,
        node_at,
        block_at,
    });
    if let Piece::Skeleton { sources, kids, .. } = piece {
        let (mut n, mut b) = (node_at + 1, block_at + sources.len());
        for kid in kids {
            jobs(kid, n, b, out);
            n += kid.nodes();
            b += kid.blocks();
        }
    }
}

/// The final arrays of a skeleton: each piece's items at their place, its local indices
/// shifted by where it lands; written once each, in parallel, into fresh memory.
fn flatten<W: Writer>(w: &W, root: &Piece<W::Node>) -> (Vec<W::Node>, Vec<(u32, u32)>) {
    let mut list = Vec::new();
    jobs(root, 0, 0, &mut list);
    let nodes = placed(
        &list,
        root.nodes(),
        256,
        |j| j.node_at,
        |job, k| {
            let mut node = match job.piece {
                Piece::Task(t) => t.nodes[k],
                Piece::Skeleton { node, .. } => *node,
            };
            w.shift(&mut node, job.node_at as u32, job.block_at as u32);
            node
        },
    );
    // Pieces without blocks of their own share their first index with the next piece.
    let sources = placed(
        &list,
        root.blocks(),
        1024,
        |j| j.block_at,
        |job, k| {
            let own = match job.piece {
                Piece::Task(t) => &t.sources,
                Piece::Skeleton { sources, .. } => sources,
            };
            own[k]
        },
    );
    (nodes, sources)
}

/// The `total` items of one final array, in parallel (at least `min_len` per work item): item
/// `i` is `item(job, k)` of the job holding it (the last whose first index `at(job)` is not
/// above `i`), `k` its index within that job's items.
fn placed<N: Sync, T: Send>(
    list: &[Job<'_, N>],
    total: usize,
    min_len: usize,
    at: impl Fn(&Job<'_, N>) -> usize + Sync,
    item: impl Fn(&Job<'_, N>, usize) -> T + Sync,
) -> Vec<T> {
    let mut out: Vec<T> = lumen_pages::vec_with_capacity(total);
    out.par_extend((0..total).into_par_iter().with_min_len(min_len).map(|i| {
        let job = &list[list.partition_point(|j| at(j) <= i) - 1];
        item(job, i - at(job))
    }));
    out
}
