//! Shadow rays: no acne at any scale, yet small gaps and contact shadows survive.

use glam::{DVec3, Vec3};

use super::{icosphere, place, Rng};
use crate::{Geometry, GeometryBuilder, Hit, OccluderHint, Plane, Ray, Sphere, Triangle};

/// Distance from `c` to the ray `o + t d` (t ≥ 0), in f64.
fn ray_point_distance(o: Vec3, d: Vec3, c: Vec3) -> f64 {
    let (o, d, c) = (o.as_dvec3(), d.as_dvec3().normalize(), c.as_dvec3());
    let t = (c - o).dot(d).max(0.0);
    (o + t * d - c).length()
}

struct Scene {
    g: Geometry,
    /// Bounding spheres of the objects (centre, radius), by PrimId range start.
    sphere: (Vec3, f32),
    ico: (Vec3, f32),
    ico_ids: std::ops::Range<u32>,
}

/// Plane y = 0 (PrimId 0), a sphere above it (1) and an icosphere mesh beside it, at `scale`, moved by `offset`.
fn scene(scale: f32, offset: Vec3) -> Scene {
    let mut b = GeometryBuilder::new();
    b.plane(Plane::new(offset, Vec3::Y));
    let sc = offset + Vec3::new(0.0, 2.0, 0.0) * scale;
    b.sphere(Sphere::new(sc, scale));
    let ic = offset + Vec3::new(3.0, 1.5, 0.0) * scale;
    let ico_ids = b.mesh(&icosphere(2), place(scale, ic));
    Scene {
        g: b.build(),
        sphere: (sc, scale),
        ico: (ic, scale),
        ico_ids,
    }
}

/// Scales and offsets of the acne tests. A 1e-4 scene is not also moved 1e5 away: f32 cannot
/// resolve it there (one ulp at 1e5 is 0.008, i.e. 80 radii).
const PLACEMENTS: [(f32, Vec3); 5] = [
    (1e-4, Vec3::ZERO),
    (1.0, Vec3::ZERO),
    (1e4, Vec3::ZERO),
    (1.0, Vec3::new(1e5, 1e5, 1e5)),
    (1e4, Vec3::new(1e5, -1e5, 1e5)),
];

#[test]
fn no_self_shadowing_at_any_scale() {
    for (scale, offset) in PLACEMENTS {
        let s = scene(scale, offset);
        let mut rng = Rng::new(scale.to_bits() as u64 ^ offset.x.to_bits() as u64);
        let mut tested = [0usize; 3]; // plane, sphere, mesh
        for _ in 0..20_000 {
            // Camera rays from above onto the objects.
            let o = offset + (Vec3::new(0.0, 6.0, 0.0) + rng.unit() * 3.0) * scale;
            let target = offset
                + rng.vec_in_box(Vec3::new(-3.0, 0.0, -3.0), Vec3::new(6.0, 3.0, 3.0)) * scale;
            let Some(h) = s.g.intersect(&Ray::new(o, target - o)) else {
                continue;
            };
            // A light direction that leaves the surface upwards and provably misses everything else.
            let n = h.geometric_normal;
            let mut dir = rng.unit();
            if dir.dot(n) < 0.0 {
                dir = -dir;
            }
            if dir.y <= 0.0 {
                continue;
            }
            let kind = if h.prim == 0 {
                0
            } else if h.prim == 1 {
                1
            } else {
                2
            };
            let clear = |dir: Vec3| {
                let misses =
                    |(c, r): (Vec3, f32)| ray_point_distance(h.point, dir, c) > 1.05 * r as f64;
                match kind {
                    0 => misses(s.sphere) && misses(s.ico),
                    1 => misses(s.ico),
                    _ => misses(s.sphere),
                }
            };
            if !clear(dir) {
                continue;
            }
            assert!(s.ico_ids.contains(&h.prim) || h.prim < 2);
            assert!(
                !s.g.occluded(&h, dir, f32::INFINITY),
                "scale {scale} offset {offset}: acne on {h:?} towards {dir}"
            );
            assert!(!s.g.occluded_brute_force(&h, dir, f32::INFINITY));
            // The offset alone must already avoid acne; skipping `from.prim` is a second guard.
            assert!(
                !s.g.occluded_without_self_skip(&h, dir, f32::INFINITY),
                "scale {scale} offset {offset}: offset too small on {h:?} towards {dir}"
            );
            // Grazing light (almost tangent) too.
            let graze = (dir - n * dir.dot(n) * 0.999).normalize();
            if graze.y > 0.0 && clear(graze) {
                assert!(
                    !s.g.occluded_without_self_skip(&h, graze, f32::INFINITY),
                    "scale {scale} offset {offset}: grazing acne on {h:?} towards {graze}"
                );
            }
            tested[kind] += 1;
        }
        assert!(tested.iter().all(|&n| n > 500), "scale {scale}: {tested:?}");
    }
}

#[test]
fn a_ray_leaving_a_sphere_inwards_hits_its_far_side() {
    for (scale, offset) in PLACEMENTS {
        let s = scene(scale, offset);
        let (c, r) = s.sphere;
        let mut rng = Rng::new(8);
        let mut n_tested = 0;
        for _ in 0..2000 {
            let o = c + rng.unit() * 3.0 * r;
            let Some(h) = s.g.intersect(&Ray::new(o, c + rng.unit() * 0.9 * r - o)) else {
                continue;
            };
            if h.prim != 1 {
                continue;
            }
            // Straight in: the far side is 2r away.
            let inward = -h.geometric_normal;
            assert!(
                s.g.occluded(&h, inward, f32::INFINITY),
                "scale {scale}: {h:?}"
            );
            assert!(s.g.occluded(&h, inward, 2.1 * r));
            assert!(!s.g.occluded(&h, inward, 1.9 * r));
            assert!(s.g.occluded_brute_force(&h, inward, f32::INFINITY));
            // Other inward directions (not grazing, whose chord is ill-conditioned): chord 2r·cos.
            let d = loop {
                let d = rng.unit();
                if d.dot(h.geometric_normal) < -0.5 {
                    break d;
                }
            };
            let chord = 2.0 * r * -d.dot(h.geometric_normal);
            // The f32 resolution of the coordinates bounds how well the chord end can be placed.
            let margin = 0.01 * chord + 20.0 * h.error.length();
            assert!(
                s.g.occluded(&h, d, chord + margin),
                "scale {scale}: {h:?} {d}"
            );
            assert!(!s.g.occluded(&h, d, chord - margin));
            n_tested += 1;
        }
        assert!(n_tested > 200);
    }
}

/// The gap tests: a lower surface hit from below, light straight or obliquely up, and an
/// occluder `gap` above it.
fn assert_gap_shadows(g: &Geometry, lower: Hit, gap: f32, what: &str) {
    for dir in [
        Vec3::Y,
        Vec3::new(0.3, 1.0, -0.2).normalize(),
        Vec3::new(-0.9, 0.2, 0.1).normalize(),
    ] {
        assert!(
            g.occluded(&lower, dir, f32::INFINITY),
            "{what}: gap {gap} lost its shadow along {dir}"
        );
        assert!(g.occluded_brute_force(&lower, dir, f32::INFINITY));
        // ... but not if the light is nearer than the occluder.
        let reach = gap / dir.y;
        assert!(
            !g.occluded(&lower, dir, reach * 0.5),
            "{what}: occluded too early"
        );
        assert!(g.occluded(&lower, dir, reach * 2.0), "{what}");
    }
}

#[test]
fn tiny_gaps_and_contact_shadows_survive() {
    let placements = [
        (1e-4, Vec3::ZERO),
        (1.0, Vec3::ZERO),
        (1e4, Vec3::ZERO),
        // At 1e5 from the origin, gaps must exceed f32 resolution there (0.008): scale 1e4 → gap 1.
        (1e4, Vec3::new(1e5, 1e5, -1e5)),
    ];
    for (scale, offset) in placements {
        let gap = 1e-4 * scale;
        let probe = |g: &Geometry, x: f32| {
            let o = offset + Vec3::new(x, -1.0, 0.1) * scale;
            g.intersect(&Ray::new(o, Vec3::Y))
                .expect("hit the lower surface")
        };

        // Two planes.
        let mut b = GeometryBuilder::new();
        let lower = b.plane(Plane::new(offset, Vec3::Y));
        b.plane(Plane::new(offset + Vec3::new(0.0, gap, 0.0), Vec3::Y));
        let g = b.build();
        let h = probe(&g, 0.0);
        assert_eq!(h.prim, lower);
        assert_gap_shadows(&g, h, gap, &format!("planes at scale {scale}"));

        // Two triangle quads.
        let quad = |b: &mut GeometryBuilder, y: f32| {
            let p = |x: f32, z: f32| offset + Vec3::new(x * scale, y, z * scale);
            b.triangle(Triangle::new(
                p(-10.0, -10.0),
                p(10.0, -10.0),
                p(10.0, 10.0),
            ));
            b.triangle(Triangle::new(
                p(-10.0, -10.0),
                p(10.0, 10.0),
                p(-10.0, 10.0),
            ));
        };
        let mut b = GeometryBuilder::new();
        quad(&mut b, 0.0);
        quad(&mut b, gap);
        let g = b.build();
        let h = probe(&g, 0.3);
        assert!(h.prim < 2);
        assert_gap_shadows(&g, h, gap, &format!("quads at scale {scale}"));

        // Contact shadow: a sphere floating `gap` above a plane, light straight up.
        let mut b = GeometryBuilder::new();
        let lower = b.plane(Plane::new(offset, Vec3::Y));
        b.sphere(Sphere::new(
            offset + Vec3::new(0.0, gap + scale, 0.0),
            scale,
        ));
        let g = b.build();
        let h = probe(&g, 0.0);
        assert_eq!(h.prim, lower);
        assert!(
            g.occluded(&h, Vec3::Y, f32::INFINITY),
            "contact shadow lost at scale {scale}"
        );
        assert!(!g.occluded(&h, Vec3::Y, gap * 0.5));
        // A little to the side, under the sphere's rim, still in shadow.
        let h2 = probe(&g, 0.5);
        assert!(g.occluded(&h2, Vec3::Y, f32::INFINITY));
        // The offset is at the f32 resolution of the coordinates (a couple of ulps), not more.
        let shift = h.geometric_normal.abs().dot(h.error);
        let coord = h.point.abs().max_element();
        assert!(
            shift <= 2.0 * f32::EPSILON * coord,
            "offset {shift} at {coord}"
        );
    }
}

#[test]
fn hit_error_is_relative_to_the_coordinates() {
    // Same configuration at different scales: the error bound scales with it (no absolute epsilon).
    let e = |scale: f32| {
        let s = scene(scale, Vec3::ZERO);
        let h =
            s.g.intersect(&Ray::new(Vec3::new(0.1, 5.0, 0.2) * scale, -Vec3::Y))
                .unwrap();
        assert_eq!(h.prim, 1);
        h.error.as_dvec3() / scale as f64
    };
    let (a, b) = (e(1e-4), e(1e4));
    let ratio: DVec3 = a / b;
    assert!(
        ratio.cmpgt(DVec3::splat(0.5)).all() && ratio.cmplt(DVec3::splat(2.0)).all(),
        "{a} {b}"
    );
}

#[test]
fn a_hint_from_another_geometry_is_ignored() {
    // A: a floor and a sphere over the origin, which blocks the way up; its slot 0 is the sphere.
    let mut a = GeometryBuilder::new();
    a.plane(Plane::new(Vec3::ZERO, Vec3::Y));
    a.sphere(Sphere::new(Vec3::new(0.0, 3.0, 0.0), 1.0));
    let a = a.build();
    // B: the same floor and, at slot 0, a triangle beside the way up. Read as a sphere (first
    // vertex as the centre, the x of the second as the radius), it would block it.
    let mut b = GeometryBuilder::new();
    b.plane(Plane::new(Vec3::ZERO, Vec3::Y));
    b.triangle(Triangle::new(
        Vec3::new(0.5, 3.0, 0.0),
        Vec3::new(2.0, 3.0, 0.0),
        Vec3::new(2.0, 3.0, 1.0),
    ));
    let b = b.build();
    let down = Ray::new(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y);
    let on_a = a.intersect(&down).unwrap();
    let mut hint = OccluderHint::default();
    assert!(a.occluded_hinted(&on_a, Vec3::Y, f32::INFINITY, &mut hint));
    assert_ne!(hint, OccluderHint::default(), "the sphere is the hint now");
    let on_b = b.intersect(&down).unwrap();
    assert!(!b.occluded_brute_force(&on_b, Vec3::Y, f32::INFINITY));
    assert!(!b.occluded_hinted(&on_b, Vec3::Y, f32::INFINITY, &mut hint));
    // A hint B found itself is used by B: still the same answers.
    let mut own = OccluderHint::default();
    assert!(!b.occluded_hinted(&on_b, Vec3::Y, f32::INFINITY, &mut own));
    assert_eq!(own, OccluderHint::default(), "nothing blocked, so no hint");
}
