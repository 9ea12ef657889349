//! Antialiasing: stratified samples with a box filter, and adaptive refinement.

use glam::Vec3;
use lumen_render::sampling::Sampling;
use lumen_render::{Frame, RenderSettings};

use crate::util::{render, scene, world_from_text, world_of};

/// A camera at z = 1 looking at the z = 0 plane with fov 90° over a 4 × 4 image: the view
/// spans x, y in [-1, 1] there, so pixel column 1 covers x in [-0.5, 0]. An emissive
/// triangle covers everything left of x = -0.25, the middle of that column.
const HALF: &str = r#"Scene(
    camera: (eye: (0.0, 0.0, 1.0), look_at: (0.0, 0.0, 0.0), fov_y: 90.0, width: 4, height: 4),
    materials: { "glow": (emission: (1.0, 1.0, 1.0)) },
    objects: [ Triangle(a: (-0.25, -10.0, 0.0), b: (-0.25, 10.0, 0.0), c: (-20.0, 0.0, 0.0), material: "glow") ],
)"#;

fn with_sampling(text_or_world: &mut bevy_ecs::world::World, sampling: Sampling) -> Frame {
    text_or_world.insert_resource(RenderSettings {
        options: lumen_render::RenderOptions {
            threads: None,
            sampling,
            ..Default::default()
        },
    });
    render(text_or_world)
}

/// With 4 × 4 cells, the samples of column 1 sit at x = -0.4375, -0.3125, -0.1875, -0.0625:
/// two of four columns of samples are covered, so the pixel is exactly 0.5. Column 0 is
/// fully covered (1), columns 2 and 3 not at all (0).
#[test]
fn box_filter_gives_exact_coverage() {
    let mut world = world_from_text(HALF);
    let f = with_sampling(&mut world, Sampling::Stratified(16));
    for j in 0..4 {
        assert_eq!(f.pixel(0, j), Vec3::ONE);
        assert_eq!(f.pixel(1, j), Vec3::splat(0.5));
        assert_eq!(f.pixel(2, j), Vec3::ZERO);
        assert_eq!(f.pixel(3, j), Vec3::ZERO);
    }
    // 2 x 2 cells: samples at x = -0.375 (covered) and -0.125 (not): also 0.5.
    let f = with_sampling(&mut world, Sampling::Stratified(4));
    assert_eq!(f.pixel(1, 2), Vec3::splat(0.5));
}

#[test]
fn one_sample_is_the_pixel_centre() {
    let mut a = world_of(&scene("showcase.ron"));
    let mut b = world_of(&scene("showcase.ron"));
    let centre = with_sampling(&mut a, Sampling::Center);
    let one = with_sampling(&mut b, Sampling::Stratified(1));
    assert_eq!(centre, one);
}

#[test]
fn adaptive_refines_only_where_neighbours_differ() {
    let text = HALF.replace("width: 4, height: 4", "width: 8, height: 8");
    let mut world = world_from_text(&text);
    let centre = with_sampling(&mut world, Sampling::Center);
    let full = with_sampling(&mut world, Sampling::Stratified(16));
    let adaptive = with_sampling(
        &mut world,
        Sampling::Adaptive {
            max_spp: 16,
            threshold: 0.1,
        },
    );
    // At 8 x 8 a pixel spans 0.25 at z = 0, so the edge x = -0.25 is the boundary between
    // columns 2 (covered) and 3 (empty): only the pixels on either side of it are refined.
    let marks = lumen_render::sampling::needs_more(&centre.pixels, 8, 8, 0.1);
    for (k, &marked) in marks.iter().enumerate() {
        let want = if marked {
            full.pixels[k]
        } else {
            centre.pixels[k]
        };
        assert_eq!(adaptive.pixels[k], want, "pixel {k}");
    }
    assert!(marks.iter().any(|m| *m) && !marks.iter().all(|m| *m));
    // A threshold nothing exceeds leaves the centre image as it is.
    let lazy = with_sampling(
        &mut world,
        Sampling::Adaptive {
            max_spp: 16,
            threshold: 10.0,
        },
    );
    assert_eq!(lazy, centre);
}

#[test]
fn supersampled_images_do_not_depend_on_the_thread_count() {
    let mut frames = Vec::new();
    for threads in [1, 2, 3] {
        let mut world = world_of(&scene("spot.ron"));
        world.insert_resource(RenderSettings {
            options: lumen_render::RenderOptions {
                threads: Some(threads),
                sampling: Sampling::Adaptive {
                    max_spp: 9,
                    threshold: 0.02,
                },
                ..Default::default()
            },
        });
        frames.push(render(&mut world));
    }
    assert_eq!(frames[0], frames[1]);
    assert_eq!(frames[1], frames[2]);
}
