//! Leaf blocks and the octant walks: the lane test of a block gives every lane the scalar
//! test's answer bit for bit, the octant-specialised walks (and their AVX2 build) the generic
//! walk's, and leaves of one to four triangles mixed with spheres and external primitives the
//! brute-force answers.

use glam::{Affine3A, DVec3, Vec3};

use super::bvh_vs_brute::{random_scene, rays};
use super::{icosphere, place, Rng};
use crate::{Ellipsoid, GeometryBuilder, Ray, Sphere, Triangle};

/// A hit's bits (so that -0.0 and 0.0 differ).
type Bits = Option<(u64, [u64; 3])>;

fn bits32(h: Option<(f32, [f32; 3])>) -> Bits {
    h.map(|(t, b)| (t.to_bits().into(), b.map(|x| x.to_bits().into())))
}

fn bits64(h: Option<(f64, [f64; 3])>) -> Bits {
    h.map(|(t, b)| (t.to_bits(), b.map(f64::to_bits)))
}

/// Cases of one kind: a ray (origin, direction) and up to four triangles.
type Case = (Vec3, Vec3, Vec<[Vec3; 3]>);

/// Blocks and rays that reach the test's corners: random triangles at scales from 1e-30 to
/// 1e30, rays through their vertices and along their edges (shared by two triangles of the
/// block), axis-parallel rays with +0 and -0 components, huge and tiny (subnormal) triangles,
/// degenerate ones, and partly filled blocks.
fn cases(rng: &mut Rng) -> Vec<Case> {
    let mut out = Vec::new();
    for i in 0..40_000 {
        let scale = 10f32.powi(rng.int(-30, 30));
        let c = rng.vec_in_box(Vec3::splat(-1.0), Vec3::splat(1.0)) * scale;
        let mut p = || c + rng.unit() * scale * rng.range(0.01, 1.0);
        let (a, b) = (p(), p());
        // Two triangles sharing the edge ab, a third sharing a, a fourth elsewhere.
        let mut tris = vec![[a, b, p()], [b, a, p()], [a, p(), p()], [p(), p(), p()]];
        tris.truncate(1 + i % 4);
        let o = c + rng.unit() * scale * 3.0;
        let d = match i % 6 {
            // At a vertex, or at a point of the shared edge.
            0 => a - o,
            1 => a + (b - a) * 0.5 - o,
            // Axis-parallel, the other components +0 or -0.
            2 => {
                let mut d = Vec3::ZERO;
                d[rng.int(0, 2) as usize] = if rng.f32() < 0.5 { 1.0 } else { -1.0 };
                for k in 0..3 {
                    if d[k] == 0.0 && rng.f32() < 0.5 {
                        d[k] = -0.0;
                    }
                }
                d
            }
            // Towards the block's first triangle, somewhere inside or just outside it.
            3 => {
                let [u, v] = [rng.range(-0.1, 1.0), rng.range(-0.1, 1.0)];
                let t = &tris[0];
                t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v * (1.0 - u) - o
            }
            _ => rng.unit(),
        };
        out.push((o, d, tris));
    }
    // Huge and tiny triangles, degenerate ones, and a ray along an edge line itself.
    let big = f32::MAX / 4.0;
    let tiny = f32::from_bits(1 << 10);
    out.push((
        Vec3::new(0.1, 0.2, -1.0),
        Vec3::Z,
        vec![[
            Vec3::new(-big, -big, 0.0),
            Vec3::new(big, -big, 0.0),
            Vec3::new(0.0, big, 0.0),
        ]],
    ));
    out.push((
        Vec3::new(tiny * 0.25, tiny * 0.25, -tiny),
        Vec3::Z,
        vec![
            [
                Vec3::ZERO,
                Vec3::new(tiny, 0.0, 0.0),
                Vec3::new(0.0, tiny, 0.0),
            ],
            [
                Vec3::ZERO,
                Vec3::new(0.0, tiny, 0.0),
                Vec3::new(-tiny, 0.0, 0.0),
            ],
        ],
    ));
    out.push((
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::X,
        vec![
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            [Vec3::ZERO, Vec3::ZERO, Vec3::X],
            [Vec3::ZERO, Vec3::Y, Vec3::new(-1.0, 0.0, 0.0)],
        ],
    ));
    out
}

#[test]
fn block_test_is_the_scalar_test_bit_for_bit() {
    let mut rng = Rng::new(41);
    let (mut hits, mut zero_edges, mut lanes) = (0, 0, 0);
    for (o, d, tris) in cases(&mut rng) {
        let Some(single) = crate::single::lanes_against_scalar(o, d, &tris) else {
            continue;
        };
        let wide = |v: Vec3| v.as_dvec3();
        let tris64: Vec<[DVec3; 3]> = tris.iter().map(|t| t.map(wide)).collect();
        let double = crate::double::lanes_against_scalar(wide(o), wide(d), &tris64)
            .expect("a ray that f32 prepares, f64 prepares too");
        for (l, ([lane, scalar], [lane64, scalar64])) in single.into_iter().zip(double).enumerate()
        {
            assert_eq!(
                bits32(lane),
                bits32(scalar),
                "f32 lane {l}: {o} {d} {tris:?}"
            );
            assert_eq!(
                bits64(lane64),
                bits64(scalar64),
                "f64 lane {l}: {o} {d} {tris:?}"
            );
            assert!(l < tris.len() || scalar.is_none(), "an empty lane was hit");
            lanes += 1;
            if let Some((_, b)) = scalar {
                hits += 1;
                // A zero barycentric is an exact zero edge function: the f64 re-evaluation.
                zero_edges += b.contains(&0.0) as usize;
            }
        }
    }
    assert!(
        lanes > 100_000 && hits > 10_000 && zero_edges > 1_000,
        "{lanes} lanes, {hits} hits, {zero_edges} on an edge"
    );
}

#[test]
fn octant_walks_are_the_generic_walk() {
    let mut checked = 0;
    for (scale, offset) in [(1.0, Vec3::ZERO), (1e-3, Vec3::new(1e5, -3.0, 2.0))] {
        let mut rng = Rng::new(77);
        let xf = place(scale, offset);
        let (g, boxes, _) = random_scene(&mut rng, xf, scale);
        for ray in rays(&mut rng, &boxes) {
            let ray = Ray {
                origin: xf.transform_point3(ray.origin),
                dir: ray.dir,
            };
            let t_max = if rng.f32() < 0.5 {
                f32::INFINITY
            } else {
                rng.range(0.0, 20.0) * scale
            };
            let Some(w) = g.walks(&ray, t_max) else {
                continue;
            };
            let raw = |((t, id, slot, b), any): ((f32, u32, u32, [f32; 3]), u32)| {
                (t.to_bits(), id, slot, b.map(f32::to_bits), any)
            };
            for k in 1..4 {
                assert_eq!(raw(w[k]), raw(w[0]), "walk {k}: {ray:?} to {t_max}");
            }
            checked += 1;
        }
    }
    assert!(checked > 10_000, "{checked}");
}

#[test]
fn mixed_leaves_match_brute_force() {
    // Clusters of one to four triangles around spheres and ellipsoids at the same spots, so
    // that leaves hold several kinds and blocks one to four lanes.
    let mut rng = Rng::new(5);
    let mut b = GeometryBuilder::new();
    let mut centres = Vec::new();
    for i in 0..300 {
        let c = rng.vec_in_box(Vec3::splat(-8.0), Vec3::splat(8.0));
        centres.push(c);
        for _ in 0..1 + i % 4 {
            let s = 0.3 * rng.range(0.2, 1.0);
            b.triangle(Triangle::new(
                c + rng.unit() * s,
                c + rng.unit() * s,
                c + rng.unit() * s,
            ));
        }
        if i % 3 != 0 {
            b.sphere(Sphere::new(c + rng.unit() * 0.1, 0.15));
        }
        if i % 2 == 0 {
            let m = Affine3A::from_scale(Vec3::new(0.2, 0.1, 0.3)) * Affine3A::from_rotation_z(1.0);
            b.ellipsoid(Ellipsoid::new(
                Sphere::new(Vec3::ZERO, 1.0),
                Affine3A::from_translation(c) * m,
            ));
        }
    }
    b.mesh(&icosphere(1), place(0.5, Vec3::new(0.0, -9.0, 0.0)));
    let g = b.build();
    let (fill, mixed, occupied) = g.census().expect("a BVH");
    assert!(fill[1..].iter().all(|&n| n > 0), "block fill {fill:?}");
    assert!(mixed > 10, "{mixed} mixed leaves");
    assert_eq!(occupied, g.prim_count(), "every primitive in one slot");
    let (mut hits, mut occluded) = (0, 0);
    for _ in 0..20_000 {
        let c = centres[rng.int(0, centres.len() as i32 - 1) as usize];
        let o = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        let ray = Ray::new(o, c + rng.unit() * 0.2 - o);
        let (a, b) = (g.intersect(&ray), g.intersect_brute_force(&ray));
        assert_eq!(a, b, "{ray:?}");
        assert_eq!(a.map(|h| h.t.to_bits()), b.map(|h| h.t.to_bits()));
        let Some(h) = a else { continue };
        hits += 1;
        let dir = rng.unit();
        let t_max = rng.range(0.0, 10.0);
        let blocked = g.occluded(&h, dir, t_max);
        assert_eq!(
            blocked,
            g.occluded_brute_force(&h, dir, t_max),
            "{h:?} {dir}"
        );
        occluded += blocked as usize;
    }
    assert!(hits > 10_000 && occluded > 1_000, "{hits} {occluded}");
}
