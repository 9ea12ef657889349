//! Tests of the direct 8-wide build: the tree is valid (every primitive in one leaf slot,
//! every box containing what lies below it, leaves grouped by kind) and the same bit for bit
//! whatever the grain and the thread count. That it finds the hits brute force finds is
//! `tests/bvh_vs_brute.rs`'s (through `Geometry`, which builds with it).

use super::build::build_nodes;
use super::bvh::{Bvh, BvhPrim, Kinds, LeafCounts, Node8, INNER, NO_NORMALS, NO_PRIM, WIDTH};
use super::{real3, Real, Vec3};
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
                    radius: r().x * Real::from(rng.range(0.1, 1.0)),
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

/// Every mix of kinds, one at a time or together.
fn all_kinds() -> impl Iterator<Item = Kinds> {
    (1..8).map(|m| Kinds {
        triangles: m & 1 != 0,
        spheres: m & 2 != 0,
        external: m & 4 != 0,
    })
}

/// Everything a build gives, as bits.
type Digest = (
    Vec<(Vec<u64>, [u32; 8], [u8; 8], [u8; 24])>,
    Vec<(u32, u32)>,
    Vec<u32>,
    usize,
);

fn built(prims: &[BvhPrim], kinds: Kinds, grain: Option<usize>) -> Digest {
    let prim_at = |i: usize| prims[i];
    let (w, _) = build_nodes(prims.len(), kinds, &prim_at, grain).unwrap();
    let nodes = w.nodes.iter().map(Node8::bits).collect();
    (nodes, w.sources, w.order, w.depth)
}

fn pools() -> Vec<rayon::ThreadPool> {
    [1, 2, 7]
        .map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        })
        .into()
}

/// The parallel build gives the sequential one's tree bit for bit, whatever the grain and
/// the thread count, on every size from 1 to 64 primitives and every mix of kinds.
#[test]
fn tasks_give_the_sequential_tree_on_small_inputs() {
    let mut rng = Rng::new(32);
    let pools = pools();
    let mut split = 0;
    for n in 1..=64 {
        for kinds in all_kinds() {
            let prims = random_prims(&mut rng, n, kinds);
            let serial = built(&prims, kinds, None);
            for grain in [1, 2, 4, 9, 20, 1000] {
                for pool in &pools {
                    let tasks = pool.install(|| built(&prims, kinds, Some(grain)));
                    assert_eq!(tasks, serial, "{n} primitives, grain {grain}");
                }
            }
            split += (serial.0.len() > 1) as usize;
        }
    }
    // Trees of more than one node: the small grains then make skeletons of several pieces.
    assert!(split > 100, "{split}");
}

/// The same on 200,000 mixed primitives, with the grain `Bvh::build` uses and a finer one.
#[test]
fn tasks_give_the_sequential_tree_on_a_large_input() {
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
        let serial = built(&prims, kinds, None);
        assert!(serial.0.len() > 5_000, "{}", serial.0.len());
        for pool in &pools() {
            for grain in [super::build::grain(n).unwrap(), 500] {
                let tasks = pool.install(|| built(&prims, kinds, Some(grain)));
                assert!(tasks == serial, "grain {grain}");
            }
        }
    }
}

/// Whether box `a` lies in box `b`.
fn inside(a: (Vec3, Vec3), b: (Vec3, Vec3)) -> bool {
    a.0.cmpge(b.0).all() && a.1.cmple(b.1).all()
}

/// The box of slot `s` of `node`.
fn slot_box(node: &Node8, s: usize) -> (Vec3, Vec3) {
    let at = |p: &[[Real; WIDTH]; 3]| Vec3::new(p[0][s], p[1][s], p[2][s]);
    (at(&node.min), at(&node.max))
}

/// Walks `bvh` from its root: every node reached once, every inner slot's box holding its
/// node's boxes, every leaf slot's blocks of the kinds its meta says, holding primitives whose
/// boxes lie in the slot's; returns how often each PrimId was found.
fn check(bvh: &Bvh, prims: &[BvhPrim]) -> Vec<u32> {
    let mut seen = vec![0u32; prims.len()];
    let mut reached = vec![0u32; bvh.nodes.len()];
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        reached[i] += 1;
        let node = &bvh.nodes[i];
        for s in 0..WIDTH {
            let b = slot_box(node, s);
            if !(b.0.x <= b.1.x) {
                continue; // an empty slot
            }
            let c = node.child[s] as usize;
            if node.meta[s] == INNER {
                let kid = &bvh.nodes[c];
                for t in (0..WIDTH).filter(|&t| kid.min[0][t] <= kid.max[0][t]) {
                    assert!(inside(slot_box(kid, t), b), "node {i} slot {s}");
                }
                stack.push(c);
                continue;
            }
            let n = LeafCounts::of(node.meta[s]);
            let ranks = [(0, n.tri), (1, n.sph), (2, n.ext)];
            let kinds = ranks.iter().flat_map(|&(r, k)| std::iter::repeat_n(r, k));
            for (k, rank) in kinds.enumerate() {
                for &id in &bvh.blocks[c + k].id {
                    if id == NO_PRIM {
                        continue;
                    }
                    let p = &prims[id as usize];
                    assert_eq!(p.rank(), rank, "primitive {id}'s kind");
                    assert!(inside(p.bounds(), b), "primitive {id} outside its slot");
                    seen[id as usize] += 1;
                }
            }
        }
    }
    assert!(reached.iter().all(|&r| r == 1), "a node reached twice or never");
    seen
}

/// Every primitive lies in exactly one leaf slot, inside every box above it, grouped by kind,
/// and every node is reached once; on sizes up to 64 and on 100,000, every mix of kinds.
#[test]
fn every_primitive_lies_once_inside_its_boxes() {
    let mut rng = Rng::new(9);
    for n in (1..=64).chain([100_000]) {
        for kinds in all_kinds() {
            let prims = random_prims(&mut rng, n, kinds);
            let bvh = Bvh::build(n, kinds, |i| prims[i], Vec::new()).unwrap();
            let seen = check(&bvh, &prims);
            assert!(seen.iter().all(|&s| s == 1), "{n} primitives");
            // Leaf slots of up to two blocks: never more blocks than primitives.
            assert!(bvh.blocks.len() <= n, "{} blocks", bvh.blocks.len());
        }
    }
}
