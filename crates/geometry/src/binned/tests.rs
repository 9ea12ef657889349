//! The binned builder against its contract: valid trees, every primitive once, the same
//! tree whatever the thread count, and SAH costs against obvhs' own builder.

use super::*;
use crate::tests::Rng;
use glam::Vec3;
use glam::Vec3A;
use std::collections::HashSet;
use std::time::Duration;

/// Boxes of `n` random triangles of side about `size` in the unit cube.
fn triangles(n: usize, size: f32, seed: u64) -> Vec<Aabb> {
    let mut rng = Rng::new(seed);
    let mut unit = move || rng.vec_in_box(Vec3::ZERO, Vec3::ONE);
    (0..n)
        .map(|_| {
            let c = unit();
            let v = [(); 3].map(|_| Vec3A::from(c + (unit() - 0.5) * size));
            Aabb::from_points(&v)
        })
        .collect()
}

/// Checks the binary tree's invariants, plus obvhs' own validation; returns the
/// leaf sizes.
fn check(bvh: &Bvh2, boxes: &[Aabb], max_leaf: u32) -> Vec<u32> {
    let n = boxes.len();
    assert_eq!(bvh.primitive_indices.len(), n);
    let set: HashSet<u32> = bvh.primitive_indices.iter().copied().collect();
    assert_eq!(set.len(), n, "primitive_indices is not a permutation");
    assert!(set.iter().all(|&i| (i as usize) < n));
    let mut leaves = Vec::new();
    let mut seen = vec![false; bvh.nodes.len()];
    let mut prim_seen = vec![false; n];
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        assert!(!seen[i], "node {i} reached twice");
        seen[i] = true;
        let node = &bvh.nodes[i];
        if node.prim_count > 0 {
            assert!(node.prim_count <= max_leaf.clamp(1, 255));
            let range = node.first_index as usize..(node.first_index + node.prim_count) as usize;
            let mut b = Aabb::empty();
            for &p in &bvh.primitive_indices[range] {
                assert!(!prim_seen[p as usize]);
                prim_seen[p as usize] = true;
                b = b.union(&boxes[p as usize]);
            }
            assert_eq!(b, node.aabb, "leaf {i} bounds");
            leaves.push(node.prim_count);
        } else {
            let f = node.first_index as usize;
            assert!(f > i && f + 1 < bvh.nodes.len(), "children of {i} after it");
            let b = bvh.nodes[f].aabb.union(&bvh.nodes[f + 1].aabb);
            assert_eq!(b, node.aabb, "inner {i} bounds");
            stack.extend([f, f + 1]);
        }
    }
    assert!(seen.iter().all(|&s| s), "unreachable nodes");
    assert!(prim_seen.iter().all(|&s| s));
    bvh.validate(boxes, false, true);
    leaves
}

/// Builds on a pool of `threads` threads.
fn build_on(threads: usize, boxes: &[Aabb], max_leaf: u32) -> Bvh2 {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(|| build_bvh2(boxes, max_leaf))
}

/// Node-by-node equality (Bvh2Node has no PartialEq).
fn same(a: &Bvh2, b: &Bvh2) -> bool {
    a.primitive_indices == b.primitive_indices
        && a.nodes.len() == b.nodes.len()
        && a.nodes.iter().zip(&b.nodes).all(|(x, y)| {
            x.aabb == y.aabb && x.prim_count == y.prim_count && x.first_index == y.first_index
        })
}

#[test]
fn random_boxes_valid() {
    for (n, max_leaf) in [(10, 4), (100, 1), (1000, 4), (5000, 8), (30_000, 255)] {
        let boxes = triangles(n, 0.05, n as u64);
        let bvh = build_bvh2(&boxes, max_leaf);
        let leaves = check(&bvh, &boxes, max_leaf);
        assert_eq!(leaves.iter().sum::<u32>() as usize, n);
        // The gapped form is this tree with unreachable slots: as many reachable nodes.
        let (gapped, reachable) = build_bvh2_with(n, |i| boxes[i], max_leaf, 1);
        assert_eq!(reachable, bvh.nodes.len());
        assert_eq!(gapped.nodes.len(), 2 * n - 1);
        assert_eq!(gapped.primitive_indices, bvh.primitive_indices);
    }
}

#[test]
fn tiny_inputs() {
    assert!(build_bvh2(&[], 4).nodes.is_empty());
    for n in 1..=3 {
        let boxes = triangles(n, 0.1, 7);
        let bvh = build_bvh2(&boxes, 4);
        check(&bvh, &boxes, 4);
        if n == 1 {
            assert_eq!(bvh.nodes.len(), 1);
            assert_eq!(bvh.nodes[0].prim_count, 1);
        }
        // One primitive per leaf forces a full binary tree.
        let bvh = build_bvh2(&boxes, 1);
        assert_eq!(bvh.nodes.len(), 2 * n - 1);
        check(&bvh, &boxes, 1);
    }
}

#[test]
fn identical_boxes() {
    let b = Aabb::new(Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(2.0, 3.0, 5.0));
    let boxes = vec![b; 1000];
    for max_leaf in [1, 4, 255] {
        let bvh = build_bvh2(&boxes, max_leaf);
        check(&bvh, &boxes, max_leaf);
    }
    // Point boxes (all at one point, and at -0.0 / 0.0) too.
    let p = Aabb::from_point(Vec3A::ZERO);
    let q = Aabb::from_point(Vec3A::new(-0.0, 0.0, -0.0));
    let boxes: Vec<Aabb> = (0..500).map(|i| if i % 2 == 0 { p } else { q }).collect();
    check(&build_bvh2(&boxes, 4), &boxes, 4);
}

#[test]
fn empty_boxes() {
    // Inverted boxes (their centroids are NaN) among real ones, and alone.
    let mut boxes = triangles(3000, 0.05, 9);
    for b in boxes.iter_mut().step_by(7) {
        *b = Aabb::empty();
    }
    for max_leaf in [1, 4] {
        check(&build_bvh2(&boxes, max_leaf), &boxes, max_leaf);
    }
    let boxes = vec![Aabb::empty(); 100];
    check(&build_bvh2(&boxes, 4), &boxes, 4);
}

#[test]
fn degenerate_layouts() {
    // Centroids on a line, on a plane, and spread exponentially (SAH peels one at a time:
    // the depth limit has to hold).
    let line: Vec<Aabb> = (0..3000)
        .map(|i| {
            let x = i as f32 * 0.01;
            Aabb::new(Vec3A::new(x, 0.0, 0.0), Vec3A::new(x + 0.02, 0.01, 0.01))
        })
        .collect();
    let mut rng = Rng::new(3);
    let plane: Vec<Aabb> = (0..3000)
        .map(|_| {
            let p = Vec3A::new(rng.f32(), rng.f32(), 0.5);
            Aabb::new(p, p + Vec3A::new(0.01, 0.01, 0.0))
        })
        .collect();
    let expo: Vec<Aabb> = (0..2000)
        .map(|i| Aabb::from_point(Vec3A::new(1.01f32.powi(i), 0.0, 0.0)))
        .collect();
    for boxes in [&line, &plane, &expo] {
        for max_leaf in [1, 4] {
            let bvh = build_bvh2(boxes, max_leaf);
            check(&bvh, boxes, max_leaf);
            assert!(bvh.depth(0) < SAH_DEPTH as usize + 16);
        }
    }
}

#[test]
fn large_deterministic() {
    // Above PAR_BUILD and PAR_BIN, so the parallel paths run.
    let boxes = triangles(200_000, 0.01, 11);
    let a = build_on(2, &boxes, 4);
    check(&a, &boxes, 4);
    let b = build_on(2, &boxes, 4);
    let c = build_on(1, &boxes, 4);
    let d = build_on(3, &boxes, 4);
    assert!(same(&a, &b) && same(&a, &c) && same(&a, &d));
}

#[test]
fn quality_vs_obvhs_fast_build() {
    let boxes = triangles(50_000, 0.02, 5);
    let params = obvhs::BvhBuildParams::fast_build();
    let theirs = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Duration::default());
    let ours = build_bvh2(&boxes, 8);
    check(&ours, &boxes, 8);
    for c_trav in [1.0, 3.0] {
        let (o, t) = (sah_cost(&ours, c_trav), sah_cost(&theirs, c_trav));
        assert!(o <= t * 1.05, "SAH (c_trav {c_trav}) {o} vs obvhs {t}");
    }
}

#[test]
fn small_sorts_are_stable_sorts() {
    // The sorting network of small nodes against a stable sort of each axis, on few distinct
    // coordinates (so many ties, which must keep the input order) and some empty boxes (NaN
    // centroids, which sort as +inf).
    let mut rng = Rng::new(21);
    for n in 2..=SMALL {
        for _ in 0..2000 {
            let recs: Vec<refs::Ref> = (0..n)
                .map(|i| {
                    let b = if rng.f32() < 0.1 {
                        Aabb::empty()
                    } else {
                        let p = Vec3A::new(rng.f32(), rng.f32(), rng.f32()) * 3.0;
                        let p = Vec3A::new(p.x.floor(), p.y.floor(), p.z.floor());
                        Aabb::new(p, p + Vec3A::splat((rng.f32() * 2.0).floor()))
                    };
                    refs::Ref::new(&b, i as u32)
                })
                .collect();
            let orders = split::sorted_orders(&recs);
            for (axis, order) in orders.iter().enumerate() {
                let key = |i: usize| {
                    let c = recs[i].centroid2()[axis];
                    if c.is_nan() {
                        f32::INFINITY
                    } else {
                        c
                    }
                };
                let mut expect: Vec<usize> = (0..n).collect();
                expect.sort_by(|&a, &b| key(a).partial_cmp(&key(b)).expect("no NaN"));
                let got: Vec<usize> = order[..n].iter().map(|&i| i as usize).collect();
                assert_eq!(got, expect, "axis {axis} of {n}");
            }
        }
    }
}
