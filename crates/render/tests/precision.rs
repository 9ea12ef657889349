//! The f64 reference path (`--precision f64`): the same renderer in double precision.
//!
//! The hard cases compare it with the analytic reference (`hard.rs`, bound 1e-7); here it is
//! checked against the f32 image of every shipped scene through the ECS schedule (the CLI's
//! `--precision f64` in the end-to-end tests, its BVH against brute force in lumen-geometry's).

use lumen_render::{Frame, Precision, RebuildCounts};

use crate::util::{render, scene, set_precision, world_of};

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
