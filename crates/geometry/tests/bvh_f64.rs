//! lumen-geometry's integration tests: the f64 BVH against brute force.

use glam::DVec3;
use lumen_geometry::double::{Geometry, GeometryBuilder, Ray, Sphere, Triangle};
use lumen_testkit_base::SplitMix;

/// A point in the cube `[-half, half)³`.
fn in_box(rng: &mut SplitMix, half: f64) -> DVec3 {
    rng.dvec3_in(DVec3::splat(-half), DVec3::splat(half))
}

/// The f64 BVH gives exactly the brute-force hit on random rays against random spheres and
/// triangles, including axis-aligned rays and rays along the scene's box faces.
#[test]
fn f64_bvh_matches_brute_force() {
    let mut rng = SplitMix(0x9e37_79b9_7f4a_7c15);
    let mut b = GeometryBuilder::new();
    for _ in 0..300 {
        let c = in_box(&mut rng, 5.0);
        b.sphere(Sphere {
            center: c,
            radius: 0.05 + 0.3 * rng.next_f64(),
        });
        let (p, q, r) = (
            in_box(&mut rng, 0.6),
            in_box(&mut rng, 0.6),
            in_box(&mut rng, 0.6),
        );
        let o = in_box(&mut rng, 5.0);
        b.triangle(Triangle {
            v: [o + p, o + q, o + r],
            normals: None,
        });
    }
    // An axis-aligned quad whose face a box is flush with.
    b.triangle(Triangle {
        v: [
            DVec3::new(-6.0, -6.0, 6.0),
            DVec3::new(6.0, -6.0, 6.0),
            DVec3::new(6.0, 6.0, 6.0),
        ],
        normals: None,
    });
    let g: Geometry = b.build();
    let mut rays = Vec::new();
    for _ in 0..3000 {
        rays.push(Ray::new(in_box(&mut rng, 8.0), in_box(&mut rng, 1.0)));
    }
    for axis in [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
    ] {
        for _ in 0..300 {
            rays.push(Ray::new(in_box(&mut rng, 6.0), axis));
        }
    }
    for _ in 0..500 {
        // In the plane z = 6 of the quad.
        let o = DVec3::new(rng.next_f64() * 12.0 - 6.0, -7.0, 6.0);
        rays.push(Ray::new(o, DVec3::new(rng.next_f64() - 0.5, 1.0, 0.0)));
    }
    let mut hits = 0;
    for ray in &rays {
        let (fast, brute) = (g.intersect(ray), g.intersect_brute_force(ray));
        assert_eq!(
            fast.map(|h| (h.prim, h.t)),
            brute.map(|h| (h.prim, h.t)),
            "{ray:?}"
        );
        hits += fast.is_some() as usize;
    }
    println!(
        "f64 BVH vs brute force: {} rays, {hits} hits, 0 differences",
        rays.len()
    );
    assert!(hits > 800);
}
