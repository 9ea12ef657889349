use glam::{Affine3A, Quat, Vec3};

use super::Rng;
use crate::{Geometry, GeometryBuilder, Hit, Plane, Ray, Sphere, Triangle, TriangleMesh};

fn one_sphere(center: Vec3, radius: f32) -> Geometry {
    let mut b = GeometryBuilder::new();
    b.sphere(Sphere::new(center, radius));
    b.build()
}

/// Reference ray/sphere distance in f64 from the same f32 inputs (nearest root > 0).
fn sphere_t_f64(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<f64> {
    let (o, d, c, r) = (o.as_dvec3(), d.as_dvec3(), c.as_dvec3(), r as f64);
    let f = o - c;
    let a = d.dot(d);
    let b = f.dot(d);
    let disc = b * b - a * (f.dot(f) - r * r);
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = ((-b - s) / a, (-b + s) / a);
    if t0 > 0.0 {
        Some(t0)
    } else if t1 > 0.0 {
        Some(t1)
    } else {
        None
    }
}

fn assert_finite(h: &Hit) {
    assert!(h.t.is_finite() && h.t > 0.0);
    assert!(h.point.is_finite() && h.normal.is_finite() && h.geometric_normal.is_finite());
    assert!(h.error.is_finite() && h.error.cmpge(Vec3::ZERO).all());
    assert!((h.normal.length() - 1.0).abs() < 1e-5);
    assert!((h.geometric_normal.length() - 1.0).abs() < 1e-5);
}

#[test]
fn sphere_from_outside() {
    let g = one_sphere(Vec3::new(0.0, 0.0, -5.0), 1.0);
    let h = g.intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)).unwrap();
    // f = (0,0,5), b = -5, c = 24, l = 0, disc = 1, q = 6: t = c/q = 4 exactly.
    assert_eq!(h.t, 4.0);
    assert_eq!(h.point, Vec3::new(0.0, 0.0, -4.0));
    assert_eq!(h.normal, Vec3::Z);
    assert_eq!(h.geometric_normal, Vec3::Z);
    assert_eq!(h.prim, 0);
    assert_finite(&h);

    // Off-centre by 0.6: the chord's half-height is 0.8, so t = 5 - 0.8.
    let h = g
        .intersect(&Ray::new(Vec3::new(0.6, 0.0, 0.0), -Vec3::Z))
        .unwrap();
    assert!((h.t - 4.2).abs() < 1e-6);
    assert!((h.normal - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6);
    // Behind the ray: no hit.
    assert_eq!(g.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)), None);
}

#[test]
fn sphere_from_inside_is_the_far_root() {
    let g = one_sphere(Vec3::new(0.0, 0.0, -5.0), 1.0);
    let h = g
        .intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::X))
        .unwrap();
    assert_eq!(h.t, 1.0);
    assert_eq!(h.normal, Vec3::X); // geometric, not face-forwarded
    let h = g
        .intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.5), -Vec3::Z))
        .unwrap();
    assert!((h.t - 0.5).abs() < 1e-6);
    assert!((h.normal + Vec3::Z).length() < 1e-6);
    let h = g
        .intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.5), Vec3::Z))
        .unwrap();
    assert!((h.t - 1.5).abs() < 1e-6);
    assert!((h.normal - Vec3::Z).length() < 1e-6);
}

#[test]
fn sphere_tangent_and_miss() {
    let g = one_sphere(Vec3::new(0.0, 0.0, -5.0), 1.0);
    // Just outside the silhouette: miss.
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(1.0 + 1e-4, 0.0, 0.0), -Vec3::Z)),
        None
    );
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(0.0, -1.001, 0.0), -Vec3::Z)),
        None
    );
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(5.0, 5.0, 0.0), -Vec3::Z)),
        None
    );
    // Just inside: a grazing hit, t = 5 - sqrt(1 - x²).
    let x = 1.0f32 - 1e-4;
    let h = g
        .intersect(&Ray::new(Vec3::new(x, 0.0, 0.0), -Vec3::Z))
        .unwrap();
    let want = 5.0 - (1.0 - (x as f64).powi(2)).sqrt();
    assert!((h.t as f64 - want).abs() < 1e-5, "{} vs {want}", h.t);
    assert_finite(&h);
}

/// pbrt's `γ(n) = n u / (1 - n u)` for f32's unit roundoff `u = 2^-24`, and for f64's.
fn gamma32(n: f64) -> f64 {
    let u = f32::EPSILON as f64 / 2.0;
    n * u / (1.0 - n * u)
}

fn gamma64(n: f64) -> f64 {
    let u = f64::EPSILON / 2.0;
    n * u / (1.0 - n * u)
}

/// What the f32 `sphere_t` (kernel/shapes.rs) and the f64 `sphere_t_f64` can be off by, from
/// the roundings of their own operations (first order), for a ray from `o` along `d` to a
/// sphere at `c` of radius `r` with `o` outside it (both start from these f32 values): the error
/// of `r² - |l|²` (`l`: the centre's offset from the ray's closest approach), whose sign decides
/// hit or miss, and the relative error of the near root `t`.
fn sphere_t_errors(o: Vec3, d: Vec3, c: Vec3, r: f32) -> (f64, f64) {
    let (f, d, r) = (o.as_dvec3() - c.as_dvec3(), d.as_dvec3(), r as f64);
    let (nf, a) = (f.length(), d.length_squared());
    let b = f.dot(d);
    let l = (f - d * (b / a)).length();
    // f32: `f` rounded once, `b` and `a` after a dot product, their quotient, its product with
    // `d` and the difference once each: `l` is at most γ11 |f| off (|b| / a · |d| <= |f|).
    let el = gamma32(11.0) * nf;
    // Then `r·r - l·l`: r² rounded, the dot product of the rounded `l`, the difference.
    let disc32 = gamma32(2.0) * r * r + gamma32(4.0) * (l + el).powi(2) + 2.0 * l * el + el * el;
    // f64: `b² - a (f·f - r²)` from exact f32 products, the sums rounded (divided by `a`, as
    // `b² - ac = a (r² - |l|²)`), and the test's own `|l|²`.
    let disc64 = gamma64(8.0) * (b * b / a + 2.0 * (nf * nf + r * r));
    // The near root `c / q`, `q = |b| + sqrt(disc)`, `c = |f|² - r²`: |√x - √y| <= √|x - y|.
    let disc = a * (r * r - l * l).max(0.0);
    let q = b.abs() + disc.sqrt();
    let c = nf * nf - r * r;
    let e_sqrt = (a * disc32 + gamma32(1.0) * disc).sqrt() + gamma32(1.0) * disc.sqrt();
    let rel32 = gamma32(4.0) * (nf * nf + r * r) / c
        + (gamma32(4.0) * nf * a.sqrt() + e_sqrt + gamma32(1.0) * q) / q
        + gamma32(1.0);
    let rel64 = (a * disc64).sqrt() / q + gamma64(8.0);
    (disc32 + disc64, rel32 + rel64)
}

/// The chance that a ray aimed at a uniform point within `reach` radii of a sphere's centre
/// (seen from far) misses it: the target at radius fraction `s` and angle `θ` to the ray
/// misses when `s sin θ > 1`, whose chance is `sqrt(1 - 1/s²)` (`cos θ` is uniform).
fn miss_chance(reach: f64) -> f64 {
    let steps = 100_000;
    let h = (reach - 1.0) / steps as f64;
    let sum: f64 = (0..steps)
        .map(|k| {
            let s = 1.0 + (k as f64 + 0.5) * h;
            (1.0 - 1.0 / (s * s)).sqrt()
        })
        .sum();
    sum * h / reach
}

#[test]
fn tiny_and_distant_spheres_are_accurate() {
    let mut rng = Rng::new(11);
    // (centre, radius, origin) configurations; rays are aimed at random points of the silhouette.
    let configs = [
        (Vec3::new(0.0, 0.0, -1.0), 1e-4, Vec3::ZERO),
        (Vec3::new(0.3, -0.2, 0.7), 1e-4, Vec3::new(0.1, 0.2, -0.4)),
        (Vec3::new(1e5, 0.0, 0.0), 1.0, Vec3::ZERO),
        (Vec3::new(-4e4, 7e4, 5e4), 3.0, Vec3::new(1.0, 2.0, 3.0)),
        (Vec3::new(1e5, 1e5, 1e5), 1e3, Vec3::ZERO),
    ];
    let (rays, reach) = (2000, 1.2);
    // Misses are binomial: six standard deviations either side of the expected count.
    let p = miss_chance(reach);
    let spread = 6.0 * (rays as f64 * p * (1.0 - p)).sqrt();
    for (c, r, o) in configs {
        let g = one_sphere(c, r);
        let (mut hits, mut misses, mut grazing) = (0, 0, 0);
        for _ in 0..rays {
            // A point within `reach` radii of the centre, seen from the origin.
            let target = c + rng.unit() * r * rng.range(0.0, reach as f32);
            let d = (target - o).normalize();
            let got = g.intersect(&Ray { origin: o, dir: d });
            let (disc_error, t_error) = sphere_t_errors(o, d, c, r);
            match (got, sphere_t_f64(o, d, c, r)) {
                (Some(h), Some(t)) => {
                    let rel = (h.t as f64 - t).abs() / t;
                    assert!(
                        rel <= t_error,
                        "centre {c} r {r}: t {} vs {t} (rel {rel}, bound {t_error})",
                        h.t
                    );
                    // The reprojected point is on the sphere to f32 precision.
                    let dist = (h.point.as_dvec3() - c.as_dvec3()).length();
                    assert!((dist - r as f64).abs() <= h.error.length() as f64 + 1e-12);
                    assert_finite(&h);
                    hits += 1;
                }
                (None, None) => misses += 1,
                (got, want) => {
                    // Only a ray whose discriminant is within the two computations' rounding
                    // error of zero may disagree with f64.
                    let (dc, dd) = ((c.as_dvec3() - o.as_dvec3()), d.as_dvec3());
                    let miss = (dc - dd * (dc.dot(dd) / dd.length_squared())).length();
                    let off = (r as f64 * r as f64 - miss * miss).abs();
                    assert!(
                        off <= disc_error,
                        "centre {c} r {r}: {got:?} vs {want:?} (|r² - l²| {off}, bound {disc_error})"
                    );
                    grazing += 1;
                }
            }
        }
        let expected = rays as f64 * p;
        assert!(
            (misses as f64 - expected).abs() <= spread + grazing as f64,
            "{hits} hits {misses} misses {grazing} grazing, {expected:.0} misses expected"
        );
    }
}

#[test]
fn plane_hits_and_parallel_rays() {
    let mut b = GeometryBuilder::new();
    // A non-unit normal is normalised by the builder.
    b.plane(Plane {
        point: Vec3::new(0.0, -1.0, 0.0),
        normal: Vec3::new(0.0, 3.0, 0.0),
    });
    let g = b.build();
    let h = g
        .intersect(&Ray::new(Vec3::new(2.0, 1.0, 3.0), -Vec3::Y))
        .unwrap();
    assert_eq!(h.t, 2.0);
    assert_eq!(h.point, Vec3::new(2.0, -1.0, 3.0));
    assert_eq!(h.normal, Vec3::Y);
    assert_finite(&h);
    // From below: the same normal (not face-forwarded).
    let h = g
        .intersect(&Ray::new(Vec3::new(0.0, -4.0, 0.0), Vec3::Y))
        .unwrap();
    assert_eq!((h.t, h.normal), (3.0, Vec3::Y));
    // Parallel, above and exactly in the plane: no hit, no NaN.
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::X)),
        None
    );
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(0.0, -1.0, 0.0), Vec3::X)),
        None
    );
    assert_eq!(
        g.intersect(&Ray::new(
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(1.0, 1e-9, 0.0)
        )),
        None
    );
    // Facing away.
    assert_eq!(g.intersect(&Ray::new(Vec3::ZERO, Vec3::Y)), None);
    // Oblique: t = 2 / cos.
    let d = Vec3::new(1.0, -1.0, 0.0).normalize();
    let h = g.intersect(&Ray::new(Vec3::new(0.0, 1.0, 0.0), d)).unwrap();
    assert!((h.t - 2.0 * 2f32.sqrt()).abs() < 1e-6);
    assert!((h.point - Vec3::new(2.0, -1.0, 0.0)).length() < 1e-6);
}

#[test]
fn triangle_interpolated_normal_by_hand() {
    let n = [Vec3::Z, Vec3::X, Vec3::Y];
    let mut b = GeometryBuilder::new();
    b.triangle(Triangle::with_normals([Vec3::ZERO, Vec3::X, Vec3::Y], n));
    let g = b.build();
    let h = g
        .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
        .unwrap();
    // Barycentrics at (0.25, 0.25): b0 = 0.5, b1 = 0.25, b2 = 0.25 → n ∝ (0.25, 0.25, 0.5).
    assert_eq!(h.t, 1.0);
    assert!((h.point - Vec3::new(0.25, 0.25, 0.0)).length() < 1e-7);
    let want = Vec3::new(1.0, 1.0, 2.0) / 6f32.sqrt();
    assert!((h.normal - want).length() < 1e-6, "{}", h.normal);
    assert_eq!(h.geometric_normal, Vec3::Z);
    // From below: same normals (not face-forwarded).
    let h = g
        .intersect(&Ray::new(Vec3::new(0.5, 0.25, -2.0), Vec3::Z))
        .unwrap();
    // b0 = 0.25, b1 = 0.5, b2 = 0.25 → n ∝ (0.5, 0.25, 0.25).
    assert!((h.normal - Vec3::new(2.0, 1.0, 1.0) / 6f32.sqrt()).length() < 1e-6);
    assert_eq!(h.geometric_normal, Vec3::Z);

    // Flat triangle, clockwise seen from +Z: face normal -Z.
    let mut b = GeometryBuilder::new();
    b.triangle(Triangle::new(Vec3::ZERO, Vec3::Y, Vec3::X));
    let g = b.build();
    let h = g
        .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
        .unwrap();
    assert_eq!((h.normal, h.geometric_normal), (-Vec3::Z, -Vec3::Z));
    // Outside the triangle.
    assert_eq!(
        g.intersect(&Ray::new(Vec3::new(0.6, 0.6, 1.0), -Vec3::Z)),
        None
    );
}

#[test]
fn degenerate_triangles_are_never_hit() {
    let mut rng = Rng::new(5);
    let bad = [
        Triangle::new(Vec3::ZERO, Vec3::ONE, Vec3::splat(2.0)), // collinear
        Triangle::new(Vec3::X, Vec3::X, Vec3::Y),               // repeated vertex
        Triangle::new(Vec3::ONE, Vec3::ONE, Vec3::ONE),         // a point
        Triangle::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X, Vec3::Y),
        Triangle::new(Vec3::new(f32::INFINITY, 0.0, 0.0), Vec3::X, Vec3::Y),
        Triangle::new(
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(-3.0, 0.0, 0.0),
        ),
    ];
    let mut b = GeometryBuilder::new();
    let ids: Vec<_> = bad.iter().map(|&t| b.triangle(t)).collect();
    assert_eq!(ids, (0..bad.len() as u32).collect::<Vec<_>>());
    let good = b.triangle(Triangle::new(
        Vec3::new(0.0, 0.0, -5.0),
        Vec3::new(1.0, 0.0, -5.0),
        Vec3::new(0.0, 1.0, -5.0),
    ));
    let g = b.build();
    assert_eq!(g.prim_count(), bad.len() + 1);
    for _ in 0..5000 {
        // Aim at vertices and random points of the degenerate ones, from random places.
        let t = bad[rng.int(0, 3) as usize];
        let target = t.v[rng.int(0, 2) as usize].lerp(t.v[rng.int(0, 2) as usize], rng.f32());
        let o = rng.vec_in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
        let ray = Ray::new(o, target - o);
        for h in [g.intersect(&ray), g.intersect_brute_force(&ray)]
            .into_iter()
            .flatten()
        {
            assert_eq!(h.prim, good);
            assert_finite(&h);
        }
    }
    // Along the degenerate line itself.
    assert_eq!(g.intersect(&Ray::new(Vec3::splat(-1.0), Vec3::ONE)), None);
}

#[test]
fn invalid_inputs_give_no_hit_and_no_nan() {
    let mut b = GeometryBuilder::new();
    b.sphere(Sphere::new(Vec3::ZERO, 0.0));
    b.sphere(Sphere::new(Vec3::ZERO, -1.0));
    b.sphere(Sphere::new(Vec3::NAN, 1.0));
    b.plane(Plane {
        point: Vec3::ZERO,
        normal: Vec3::ZERO,
    });
    b.plane(Plane {
        point: Vec3::NAN,
        normal: Vec3::Y,
    });
    let g = b.build();
    assert_eq!(g.prim_count(), 5);
    let mut rng = Rng::new(3);
    for _ in 0..1000 {
        let ray = Ray::new(
            rng.vec_in_box(Vec3::splat(-2.0), Vec3::splat(2.0)),
            rng.unit(),
        );
        assert_eq!(g.intersect(&ray), None);
        assert_eq!(g.intersect_brute_force(&ray), None);
    }
    // Degenerate rays.
    let g = one_sphere(Vec3::ZERO, 1.0);
    assert_eq!(
        g.intersect(&Ray {
            origin: Vec3::Z * 3.0,
            dir: Vec3::ZERO
        }),
        None
    );
    assert_eq!(
        g.intersect(&Ray {
            origin: Vec3::NAN,
            dir: Vec3::Z
        }),
        None
    );
    assert_eq!(
        g.intersect(&Ray {
            origin: Vec3::Z * 3.0,
            dir: Vec3::NAN
        }),
        None
    );
    // Empty geometry.
    let empty = GeometryBuilder::new().build();
    assert_eq!(empty.prim_count(), 0);
    assert_eq!(empty.intersect(&Ray::new(Vec3::ZERO, Vec3::X)), None);
}

#[test]
fn mesh_transform_places_points_and_normals() {
    let mesh = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: Some(vec![Vec3::new(1.0, 1.0, 0.0).normalize(); 3]),
        indices: vec![[0, 1, 2]],
    };
    let mut b = GeometryBuilder::new();
    let s = b.sphere(Sphere::new(Vec3::splat(100.0), 1.0));
    // Non-uniform scale (2, 1, 1), then a translation.
    let xf = Affine3A::from_scale_rotation_translation(
        Vec3::new(2.0, 1.0, 1.0),
        Quat::IDENTITY,
        Vec3::new(0.0, 0.0, -3.0),
    );
    let r = b.mesh(&mesh, xf);
    assert_eq!((s, r.clone()), (0, 1..2));
    // Mirror in z: the face normal must stay the transformed one (-Z), so the winding is swapped.
    let mirror = Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0));
    let flat = TriangleMesh {
        normals: None,
        ..mesh.clone()
    };
    let r2 = b.mesh(
        &flat,
        mirror * Affine3A::from_translation(Vec3::new(5.0, 0.0, 1.0)),
    );
    assert_eq!(r2, 2..3);
    let g = b.build();

    let h = g
        .intersect(&Ray::new(Vec3::new(0.5, 0.25, 0.0), -Vec3::Z))
        .unwrap();
    assert_eq!(h.prim, 1);
    assert_eq!(h.t, 3.0);
    // Normals transform by the inverse transpose: (1,1,0) → (1/2, 1, 0).
    let want = Vec3::new(0.5, 1.0, 0.0).normalize();
    assert!((h.normal - want).length() < 1e-6, "{}", h.normal);
    assert_eq!(h.geometric_normal, Vec3::Z);

    let h = g
        .intersect(&Ray::new(Vec3::new(5.25, 0.25, 0.0), -Vec3::Z))
        .unwrap();
    assert_eq!(h.prim, 2);
    assert_eq!(h.t, 1.0);
    assert_eq!(h.geometric_normal, -Vec3::Z);
}

#[test]
fn mesh_with_bad_indices_keeps_ids() {
    let mesh = TriangleMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: None,
        indices: vec![[0, 1, 9], [0, 1, 2]],
    };
    assert!(mesh.validate().is_err());
    let mut b = GeometryBuilder::new();
    let r = b.mesh(&mesh, Affine3A::IDENTITY);
    assert_eq!(r, 0..2);
    let g = b.build();
    let h = g
        .intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z))
        .unwrap();
    assert_eq!(h.prim, 1);
}

#[test]
fn hit_point_error_bounds_hold_against_f64() {
    // The true surface point of the f32 ray, computed in f64, lies within point ± error (per axis),
    // up to the distance along the surface that reprojection may move it (so compare along n).
    let mut rng = Rng::new(99);
    for scale in [1e-4f32, 1.0, 1e4] {
        let off = Vec3::new(1e5, -2e4, 3e3) * if scale < 1.0 { 0.0 } else { 1.0 };
        let c = off + Vec3::new(0.0, 2.0, 0.0) * scale;
        let mut b = GeometryBuilder::new();
        b.sphere(Sphere::new(c, scale));
        b.plane(Plane::new(off, Vec3::new(0.1, 1.0, -0.2)));
        let tri = [
            off + Vec3::new(-3.0, 0.5, -3.0) * scale,
            off + Vec3::new(3.0, 0.7, -3.0) * scale,
            off + Vec3::new(0.0, 0.6, 3.0) * scale,
        ];
        b.triangle(Triangle::new(tri[0], tri[1], tri[2]));
        let g = b.build();
        let tri_n = {
            let a = tri[0].as_dvec3();
            (tri[1].as_dvec3() - a)
                .cross(tri[2].as_dvec3() - a)
                .normalize()
        };
        let plane_n = Plane::new(off, Vec3::new(0.1, 1.0, -0.2)).normal.as_dvec3();
        for _ in 0..3000 {
            let o = off + (rng.unit() * 8.0 + Vec3::new(0.0, 10.0, 0.0)) * scale;
            let target =
                off + rng.vec_in_box(Vec3::new(-4.0, 0.0, -4.0), Vec3::new(4.0, 3.0, 4.0)) * scale;
            let ray = Ray::new(o, target - o);
            let Some(h) = g.intersect(&ray) else { continue };
            let p = h.point.as_dvec3();
            let e = h.error.as_dvec3();
            // Signed distance from p to the surface along its normal, in f64.
            let dist = match h.prim {
                0 => (p - c.as_dvec3()).length() - scale as f64,
                1 => (p - off.as_dvec3()).dot(plane_n),
                _ => (p - tri[0].as_dvec3()).dot(tri_n),
            };
            let n = h.geometric_normal.as_dvec3().abs();
            let bound = n.dot(e);
            assert!(
                dist.abs() <= bound,
                "prim {} scale {scale}: |{dist}| > {bound}",
                h.prim
            );
        }
    }
}
