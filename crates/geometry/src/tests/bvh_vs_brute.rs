//! The BVH must give exactly the brute-force answers (same primitive tests, conservative culling).

use glam::{Affine3A, Vec3};

use super::{place, Rng};
use crate::{
    Ellipsoid, Geometry, GeometryBuilder, Hit, OccluderHint, Plane, Ray, Sphere, Triangle,
    TriangleMesh,
};

/// Integer-cornered boxes (12 triangles each): their faces lie on integer planes, which the
/// in-plane rays below run along exactly.
pub(super) fn box_mesh(lo: Vec3, hi: Vec3) -> TriangleMesh {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let positions = (0..8)
        .map(|i| p(i & 1 != 0, i & 2 != 0, i & 4 != 0))
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let indices = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    TriangleMesh {
        positions,
        normals: None,
        indices,
    }
}

/// A scene of random triangles, spheres, ellipsoids, boxes and planes placed by `xf`; also the
/// boxes (in scene coordinates) and points on or just off the ellipsoids' surfaces (in the
/// world) for rays to aim at.
pub(super) fn random_scene(
    rng: &mut Rng,
    xf: Affine3A,
    scale: f32,
) -> (Geometry, Vec<(Vec3, Vec3)>, Vec<Vec3>) {
    let mut b = GeometryBuilder::new();
    let mut boxes = Vec::new();
    let mut surface = Vec::new();
    for _ in 0..2000 {
        let c = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        let size = 10f32.powf(rng.range(-2.0, 0.5));
        let v = [
            c + rng.unit() * size,
            c + rng.unit() * size,
            c + rng.unit() * size,
        ];
        b.triangle(Triangle::new(
            xf.transform_point3(v[0]),
            xf.transform_point3(v[1]),
            xf.transform_point3(v[2]),
        ));
    }
    for _ in 0..200 {
        let c = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        let r = 10f32.powf(rng.range(-2.0, 0.0));
        b.sphere(Sphere::new(xf.transform_point3(c), r * scale));
    }
    for i in 0..150 {
        // Stretched, sheared and turned spheres, some of them thin as a sheet.
        let c = rng.vec_in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
        let r = 10f32.powf(rng.range(-1.5, 0.0));
        let squash = if i % 5 == 0 {
            1e-3
        } else {
            rng.range(0.2, 1.0)
        };
        let linear = glam::Mat3::from_axis_angle(rng.unit(), rng.range(0.0, 6.0))
            * glam::Mat3::from_cols(
                Vec3::new(rng.range(0.3, 3.0), 0.0, 0.0),
                Vec3::new(rng.range(-0.5, 0.5), squash, 0.0),
                Vec3::new(0.0, 0.0, rng.range(0.3, 3.0)),
            );
        let to_world = xf * Affine3A::from_mat3_translation(linear, c);
        let e = Ellipsoid::new(Sphere::new(Vec3::ZERO, r), to_world);
        b.ellipsoid(e);
        // Points on the surface, or within a relative 1e-5 of it on either side.
        for _ in 0..4 {
            let p = to_world.transform_point3(rng.unit() * r * (1.0 + rng.range(-1e-5, 1e-5)));
            surface.push(p);
        }
    }
    for _ in 0..40 {
        let lo = Vec3::new(
            rng.int(-10, 8) as f32,
            rng.int(-10, 8) as f32,
            rng.int(-10, 8) as f32,
        );
        let hi = lo
            + Vec3::new(
                rng.int(0, 3) as f32,
                rng.int(1, 3) as f32,
                rng.int(1, 3) as f32,
            );
        // Some boxes are flat (zero thickness in x): a box of zero extent along an axis.
        b.mesh(&box_mesh(lo, hi), xf);
        boxes.push((lo, hi));
    }
    // Many identical triangles: ties must resolve to the lowest PrimId on both paths.
    for _ in 0..50 {
        b.triangle(Triangle::new(
            xf.transform_point3(Vec3::new(-1.0, -1.0, 0.5)),
            xf.transform_point3(Vec3::new(1.0, -1.0, 0.5)),
            xf.transform_point3(Vec3::new(0.0, 1.0, 0.5)),
        ));
    }
    b.triangle(Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::X)); // degenerate
    b.plane(Plane::new(
        xf.transform_point3(Vec3::new(0.0, -12.0, 0.0)),
        Vec3::Y,
    ));
    b.plane(Plane::new(
        xf.transform_point3(Vec3::new(0.0, 0.0, 15.0)),
        Vec3::new(0.2, -0.3, -1.0),
    ));
    (b.build(), boxes, surface)
}

/// Rays of many kinds in scene coordinates (before `xf`).
pub(super) fn rays(rng: &mut Rng, boxes: &[(Vec3, Vec3)]) -> Vec<Ray> {
    let mut rays = Vec::new();
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for _ in 0..3000 {
        let o = rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0));
        rays.push(Ray::new(o, rng.unit()));
    }
    for _ in 0..1500 {
        // Axis-aligned, origin on integer coordinates sometimes; other components +0 or -0.
        let mut o = rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0));
        for k in 0..3 {
            if rng.f32() < 0.5 {
                o[k] = rng.int(-10, 10) as f32;
            }
        }
        let a = rng.int(0, 2) as usize;
        let mut d = axes[a] * if rng.f32() < 0.5 { 1.0 } else { -1.0 };
        for k in 0..3 {
            if k != a && rng.f32() < 0.5 {
                d[k] = -0.0;
            }
        }
        rays.push(Ray { origin: o, dir: d });
    }
    for _ in 0..2000 {
        // In a box face's plane, moving within it (zero component of the direction).
        let (lo, hi) = boxes[rng.int(0, boxes.len() as i32 - 1) as usize];
        let k = rng.int(0, 2) as usize;
        let mut o = rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0));
        o[k] = if rng.f32() < 0.5 { lo[k] } else { hi[k] };
        let mut d = rng.unit();
        d[k] = if rng.f32() < 0.5 { 0.0 } else { -0.0 };
        if rng.f32() < 0.3 {
            // Also along a face edge: two zero components.
            let k2 = (k + 1) % 3;
            o[k2] = lo[k2];
            d[k2] = 0.0;
        }
        rays.push(Ray::new(o, d));
    }
    for _ in 0..1000 {
        // Aimed at box corners and edge points.
        let (lo, hi) = boxes[rng.int(0, boxes.len() as i32 - 1) as usize];
        let mut t = Vec3::select(
            glam::BVec3::new(rng.f32() < 0.5, rng.f32() < 0.5, rng.f32() < 0.5),
            lo,
            hi,
        );
        if rng.f32() < 0.5 {
            let k = rng.int(0, 2) as usize;
            t[k] = lo[k] + (hi[k] - lo[k]) * rng.f32();
        }
        let o = rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0));
        rays.push(Ray::new(o, t - o));
    }
    rays
}

fn same(a: &Option<Hit>, b: &Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => a == b && a.t.to_bits() == b.t.to_bits(),
        _ => false,
    }
}

#[test]
fn bvh_matches_brute_force_at_all_scales() {
    let configs = [
        (1.0, Vec3::ZERO),
        (1e-4, Vec3::ZERO),
        (1e4, Vec3::ZERO),
        (1.0, Vec3::new(1e5, 0.0, 0.0)),
        (1e4, Vec3::new(1e5, -1e5, 1e5)),
        (1e-3, Vec3::new(-3.0, 2.0, 1.0)),
    ];
    let mut carried_over = OccluderHint::default();
    for (ci, (scale, offset)) in configs.into_iter().enumerate() {
        let mut rng = Rng::new(1000 + ci as u64);
        let xf = place(scale, offset);
        let (g, boxes, surface) = random_scene(&mut rng, xf, scale);
        // World rays aimed at points on or just off the ellipsoids' surfaces, from anywhere:
        // with the ellipsoids' exact boxes instead of `padded_bounds`, some of them disagree.
        let at_surface: Vec<Ray> = surface
            .iter()
            .map(|&p| {
                let o = xf.transform_point3(rng.vec_in_box(Vec3::splat(-12.0), Vec3::splat(12.0)));
                Ray::new(o, p - o)
            })
            .collect();
        let (mut hits, mut occ, mut free) = (0, 0, 0);
        // One hint carried from query to query, as the renderer keeps one per light, and
        // counts of the queries it answered before any traversal.
        let mut foreign = carried_over;
        let mut carried = OccluderHint::default();
        let mut answered_by_hint = 0;
        let scene_rays = rays(&mut rng, &boxes).into_iter().map(|ray| Ray {
            origin: xf.transform_point3(ray.origin),
            dir: ray.dir,
        });
        for ray in scene_rays.chain(at_surface) {
            let a = g.intersect(&ray);
            let b = g.intersect_brute_force(&ray);
            assert!(
                same(&a, &b),
                "scale {scale} offset {offset}: {ray:?}\n bvh   {a:?}\n brute {b:?}"
            );
            let Some(h) = a else { continue };
            hits += 1;
            for _ in 0..2 {
                let dir = rng.unit();
                let t_max = if rng.f32() < 0.5 {
                    f32::INFINITY
                } else {
                    rng.range(0.0, 5.0) * scale
                };
                let o1 = g.occluded(&h, dir, t_max);
                let o2 = g.occluded_brute_force(&h, dir, t_max);
                assert_eq!(
                    o1, o2,
                    "scale {scale}: occluded from {h:?} along {dir} to {t_max}"
                );
                // Hints change only the work: a carried one, one carried over from the
                // previous scale's geometry (whose slots hold other primitives, spheres where
                // this one has triangles), and any build and slot at all.
                let before = carried;
                assert_eq!(g.occluded_hinted(&h, dir, t_max, &mut carried), o2);
                let mut fresh = OccluderHint::default();
                g.occluded_hinted(&h, dir, t_max, &mut fresh);
                // The BVH holds a blocker (no plane answered first), yet the carried hint did
                // not move: it was the one tested first.
                if o2 && fresh != OccluderHint::default() && carried == before {
                    answered_by_hint += 1;
                }
                assert_eq!(g.occluded_hinted(&h, dir, t_max, &mut foreign), o2);
                let mut junk = OccluderHint {
                    build: rng.next_u64(),
                    slot: rng.next_u64() as u32,
                };
                assert_eq!(g.occluded_hinted(&h, dir, t_max, &mut junk), o2);
                if o1 {
                    occ += 1
                } else {
                    free += 1
                }
            }
            // Also a segment query from an arbitrary point (no surface, no error).
            let from = Hit {
                point: ray.origin,
                error: Vec3::ZERO,
                prim: u32::MAX,
                ..h
            };
            let t_max = h.t * rng.range(0.5, 1.5);
            assert_eq!(
                g.occluded(&from, ray.dir, t_max),
                g.occluded_brute_force(&from, ray.dir, t_max)
            );
        }
        assert!(
            hits > 4000 && occ > 1000 && free > 1000 && answered_by_hint > 0,
            "{hits} {occ} {free} {answered_by_hint}"
        );
        carried_over = carried;
    }
}

#[test]
fn ties_go_to_the_lowest_prim_id() {
    let mut b = GeometryBuilder::new();
    let tri = Triangle::new(
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    );
    b.sphere(Sphere::new(Vec3::new(5.0, 5.0, 5.0), 1.0));
    for _ in 0..100 {
        b.triangle(tri);
    }
    let g = b.build();
    let h = g
        .intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z))
        .unwrap();
    assert_eq!((h.prim, h.t), (1, 1.0));
}

#[test]
fn tiny_geometries_work() {
    // One bounded primitive, two, and none (planes only).
    let mut b = GeometryBuilder::new();
    b.triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y));
    let g = b.build();
    let r = Ray::new(Vec3::new(0.1, 0.1, 1.0), -Vec3::Z);
    assert_eq!(g.intersect(&r).map(|h| h.prim), Some(0));

    let mut b = GeometryBuilder::new();
    b.sphere(Sphere::new(Vec3::new(0.0, 0.0, -3.0), 1.0));
    b.sphere(Sphere::new(Vec3::new(0.0, 0.0, -6.0), 1.0));
    let g = b.build();
    let h = g.intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)).unwrap();
    assert_eq!((h.prim, h.t), (0, 2.0));
    assert!(g.occluded(&h, -Vec3::Z, f32::INFINITY)); // far side of itself, then the other one

    let mut b = GeometryBuilder::new();
    b.plane(Plane::new(Vec3::ZERO, Vec3::Y));
    let g = b.build();
    let h = g.intersect(&Ray::new(Vec3::Y, -Vec3::Y)).unwrap();
    assert_eq!(h.prim, 0);
    assert!(!g.occluded(&h, Vec3::Y, f32::INFINITY));
    assert!(!g.occluded(&h, -Vec3::Y, f32::INFINITY)); // a plane never blocks rays leaving it

    let g = GeometryBuilder::new().build();
    let fake = Hit {
        t: 1.0,
        prim: 0,
        point: Vec3::ZERO,
        normal: Vec3::Y,
        geometric_normal: Vec3::Y,
        error: Vec3::ZERO,
    };
    assert!(!g.occluded(&fake, Vec3::Y, f32::INFINITY));
    assert!(!g.occluded_brute_force(&fake, Vec3::Y, f32::INFINITY));
}
