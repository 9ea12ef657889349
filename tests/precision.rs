//! The f64 reference path (`--precision f64`): the same renderer in double precision.
//!
//! The hard cases compare it with the analytic reference (`hard.rs`, bound 1e-7); here it is
//! checked against the f32 image of every shipped scene, through the ECS schedule and the CLI,
//! and its BVH against brute force.

use bevy_ecs::world::World;
use glam::DVec3;
use lumen_geometry::double::{Geometry, GeometryBuilder, Ray, Sphere, Triangle};
use lumen_render::{Frame, Precision, RebuildCounts, RenderOptions, RenderSettings};

use crate::util::{render, render_cli, root, scene, tmp, world_of};

fn set_precision(world: &mut World, precision: Precision) {
    world.insert_resource(RenderSettings {
        options: RenderOptions {
            precision,
            ..Default::default()
        },
    });
}

/// Largest channel difference, and the share of pixels whose 8-bit value differs.
fn difference(a: &Frame, b: &Frame) -> (f32, f64) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut max = 0.0f32;
    let mut differ = 0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        max = max.max((*p - *q).abs().max_element());
        let eight = |v: glam::Vec3| v.to_array().map(Frame::to_u8);
        differ += (eight(*p) != eight(*q)) as usize;
    }
    (max, differ as f64 / a.pixels.len() as f64)
}

/// Every shipped scene renders in f64 with the same 8-bit image as in f32 but for a few
/// pixels on edges, and within f32 rounding elsewhere.
#[test]
fn shipped_scenes_agree_in_f32_and_f64() {
    for name in crate::util::SHIPPED_RON {
        let mut world = world_of(&scene(name));
        let single = render(&mut world);
        set_precision(&mut world, Precision::F64);
        let double = render(&mut world);
        assert!(double.pixels.iter().all(|p| p.is_finite()), "{name}");
        let (max, differ) = difference(&single, &double);
        println!(
            "precision {name}: max |f32 - f64| {max:.2e}, 8-bit pixels differing {:.3} %",
            100.0 * differ
        );
        assert!(
            differ < 0.002,
            "{name}: {:.3} % of pixels differ",
            100.0 * differ
        );
    }
}

/// Switching precision rebuilds the BVH in the new precision (and only that one exists), then
/// renders; switching back does the same; with no edit nothing is rebuilt.
#[test]
fn switching_precision_rebuilds_the_geometry_once() {
    let mut world = world_of(&scene("directional.ron"));
    let f32_frame = render(&mut world);
    let before = *world.resource::<RebuildCounts>();
    set_precision(&mut world, Precision::F64);
    render(&mut world);
    let after = *world.resource::<RebuildCounts>();
    assert_eq!(after.geometry, before.geometry + 1);
    assert_eq!(after.frames, before.frames + 1);
    assert_eq!((after.lights, after.camera), (before.lights, before.camera));
    assert!(world
        .get_resource::<lumen_render::RenderGeometry>()
        .is_none());
    assert!(world
        .get_resource::<lumen_render::double::RenderGeometry>()
        .is_some());
    lumen_render::run(&mut world);
    assert_eq!(*world.resource::<RebuildCounts>(), after);
    set_precision(&mut world, Precision::F32);
    let back = render(&mut world);
    assert_eq!(back, f32_frame);
    assert_eq!(
        world.resource::<RebuildCounts>().geometry,
        after.geometry + 1
    );
    assert!(world
        .get_resource::<lumen_render::double::RenderGeometry>()
        .is_none());
}

/// `--precision f64` on the command line writes the f64 image; AOVs are refused with it.
#[test]
fn cli_precision_f64() {
    let dir = tmp();
    let out = dir.path().join("wide.exr");
    let o = render_cli(&scene("spot.ron"), &out, &["--precision", "f64", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut world = world_of(&scene("spot.ron"));
    set_precision(&mut world, Precision::F64);
    let want = render(&mut world);
    let img = image::open(&out).unwrap().into_rgb32f();
    let got: Vec<f32> = img.into_raw();
    assert_eq!(got, want.to_rgb32f());

    let o = render_cli(
        &scene("spot.ron"),
        &dir.path().join("a.png"),
        &["--precision", "f64", "--aov", "diffuse"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--aov"));
    assert!(!dir.path().join("a.png").exists());

    let o = render_cli(
        &root().join("scenes/spot.ron"),
        &dir.path().join("b.png"),
        &["--precision", "f16"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("f64"));
}

/// A small deterministic generator (xorshift), so the test needs no extra crate.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn in_box(&mut self, half: f64) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next()) * (2.0 * half) - half
    }
}

/// The f64 BVH gives exactly the brute-force hit on random rays against random spheres and
/// triangles, including axis-aligned rays and rays along the scene's box faces.
#[test]
fn f64_bvh_matches_brute_force() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut b = GeometryBuilder::new();
    for _ in 0..300 {
        let c = rng.in_box(5.0);
        b.sphere(Sphere {
            center: c,
            radius: 0.05 + 0.3 * rng.next(),
        });
        let (p, q, r) = (rng.in_box(0.6), rng.in_box(0.6), rng.in_box(0.6));
        let o = rng.in_box(5.0);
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
        rays.push(Ray::new(rng.in_box(8.0), rng.in_box(1.0)));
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
            rays.push(Ray::new(rng.in_box(6.0), axis));
        }
    }
    for _ in 0..500 {
        // In the plane z = 6 of the quad.
        let o = DVec3::new(rng.next() * 12.0 - 6.0, -7.0, 6.0);
        rays.push(Ray::new(o, DVec3::new(rng.next() - 0.5, 1.0, 0.0)));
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
