//! The debugging views in the library: vector overlays, term images (AOVs) and the pixel probe.

use glam::Vec3;
use lumen_debug::VectorKind;
use lumen_render::aov::{render_aovs, Aov};
use lumen_render::overlay::{draw_overlay, OverlayOptions};
use lumen_render::{probe, Frame, RenderOptions};

use crate::util::{render, scene, with_view, world_from_text, world_of};

/// A floor seen from 45° above, lit by a directional light falling along (-1, -1, 0):
/// at the centre pixel n = +y points up on screen, the light comes from the right
/// (-ld = (1, 1, 0)/√2) and dr = (-1, 1, 0)/√2 leaves to the left.
const FLOOR: &str = r#"Scene(
    camera: (eye: (0.0, 4.0, 4.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0, width: 161, height: 121),
    ambient: (0.2, 0.2, 0.2),
    materials: { "grey": (ambient: (0.5, 0.5, 0.5), diffuse: (0.3, 0.3, 0.3), specular: (0.3, 0.3, 0.3), k_spec: 0.1) },
    lights: [ Directional(name: "sun", direction: (-1.0, -1.0, 0.0), color: (1.0, 1.0, 1.0)) ],
    objects: [ Plane(name: "floor", point: (0.0, 0.0, 0.0), normal: (0.0, 1.0, 0.0), material: "grey") ],
)"#;

fn rgb_at(rgb: &[u8], width: u32, x: f32, y: f32) -> [u8; 3] {
    let (i, j) = (x.floor() as usize, y.floor() as usize);
    let k = (j * width as usize + i) * 3;
    [rgb[k], rgb[k + 1], rgb[k + 2]]
}

fn near(got: [u8; 3], want: lumen_debug::Color) -> bool {
    let w = [want.r, want.g, want.b];
    got.iter()
        .zip(w)
        .all(|(g, w)| (*g as i32 - w as i32).abs() <= 40)
}

#[test]
fn overlay_draws_n_ld_and_dr_where_they_project() {
    let mut world = world_from_text(FLOOR);
    let frame = render(&mut world);
    let (ci, cj) = (80, 60);
    let options = OverlayOptions {
        pixels: vec![(ci, cj)],
        length: 40.0,
        legend: false,
        light_markers: false,
        ..OverlayOptions::default()
    };
    with_view(&world, |view| {
        let rgb = draw_overlay(view, &frame, &options).unwrap();
        let cam = &view.camera.camera;
        let p = lumen_render::trace(view, &cam.pixel_ray(ci, cj))
            .hit
            .unwrap()
            .point;
        let s = 1.0 / 1024.0;
        let screen = |d: Vec3| {
            let a = cam.project(p).unwrap();
            let b = cam.project(p + d * s).unwrap();
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let l = (dx * dx + dy * dy).sqrt();
            move |k: f32| (a.0 + dx / l * k, a.1 + dy / l * k)
        };
        let n = screen(Vec3::Y);
        let to_light = screen(Vec3::new(1.0, 1.0, 0.0).normalize());
        let dr = screen(Vec3::new(-1.0, 1.0, 0.0).normalize());
        // Along each vector, at 60% of the arrow, the overlay has that vector's colour.
        for (along, kind) in [
            (n, VectorKind::Normal),
            (to_light, VectorKind::Light),
            (dr, VectorKind::Reflection),
        ] {
            let (x, y) = along(0.6 * 40.0);
            let got = rgb_at(&rgb, frame.width, x, y);
            assert!(near(got, kind.color()), "{kind:?} at ({x}, {y}): {got:?}");
        }
        // Below the point (nothing points down) and in the corners: the render untouched.
        let plain = frame.to_rgb8();
        for (x, y) in [(80.5, 90.5), (5.5, 5.5), (155.5, 115.5), (40.5, 100.5)] {
            assert_eq!(
                rgb_at(&rgb, frame.width, x, y),
                rgb_at(&plain, frame.width, x, y),
                "({x}, {y})"
            );
        }
    });
}

#[test]
fn the_five_term_images_add_up_to_the_beauty_image() {
    for name in crate::util::SHIPPED_RON {
        let mut world = world_of(&scene(name));
        let frame = render(&mut world);
        with_view(&world, |view| {
            let set = render_aovs(view, &RenderOptions::default(), true);
            let [e, a, d, s, t] = [
                Aov::Emission,
                Aov::Ambient,
                Aov::Diffuse,
                Aov::Specular,
                Aov::Transmission,
            ]
            .map(|aov| set.values(aov));
            for (k, beauty) in frame.pixels.iter().enumerate() {
                let hit = set.traces[k].hit.is_some();
                let sum = e.pixels[k] + a.pixels[k] + d.pixels[k] + s.pixels[k] + t.pixels[k];
                if hit {
                    assert_eq!(sum, *beauty, "{name}: pixel {k}");
                } else {
                    assert_eq!(sum, Vec3::ZERO);
                    assert_eq!(*beauty, view.camera.background);
                }
            }
            // Per-light images add up to their term (summed in another order: within rounding).
            for aov in [Aov::Diffuse, Aov::Specular, Aov::Transmission] {
                let total = set.values(aov);
                let lights: Vec<Frame> = (0..set.light_count)
                    .map(|l| set.light_values(aov, l).unwrap())
                    .collect();
                for k in 0..total.pixels.len() {
                    let sum: Vec3 = lights.iter().map(|f| f.pixels[k]).sum();
                    let err = (sum - total.pixels[k]).abs().max_element();
                    assert!(
                        err <= 1e-6 * (1.0 + total.pixels[k].max_element()),
                        "{name} {aov}: {err}"
                    );
                }
            }
        });
    }
}

#[test]
fn clip_aov_marks_values_above_one() {
    let mut world = world_of(&scene("point.ron"));
    let frame = render(&mut world);
    with_view(&world, |view| {
        let set = render_aovs(view, &RenderOptions::default(), false);
        let clip = set.preview(Aov::Clip);
        let mut marked = 0;
        for (v, c) in frame.pixels.iter().zip(&clip.pixels) {
            if v.max_element() > 1.0 {
                assert_eq!(*c, Vec3::new(1.0, 0.0, 0.0));
                marked += 1;
            } else {
                assert_eq!(*c, 0.5 * *v);
            }
        }
        assert!(marked > 0, "point.ron has a pool above 1 under its bulb");
    });
}

#[test]
fn probe_equals_the_rendered_pixel_for_every_light_kind() {
    for name in [
        "directional.ron",
        "point.ron",
        "spot.ron",
        "transmission.ron",
        "showcase.ron",
    ] {
        let mut world = world_of(&scene(name));
        let frame = render(&mut world);
        with_view(&world, |view| {
            let mut kinds_seen = std::collections::HashSet::new();
            for j in (0..frame.height).step_by(7) {
                for i in (0..frame.width).step_by(11) {
                    let p = probe(view, i, j);
                    assert_eq!(p.value(), frame.pixel(i, j), "{name} ({i}, {j})");
                    // The probe's per-light terms are what the total is made of.
                    let lit: Vec3 = p
                        .lights
                        .iter()
                        .map(|l| l.eval.contribution().specular)
                        .sum();
                    assert!((lit - p.trace.terms.specular).abs().max_element() <= 1e-6);
                    for l in &p.lights {
                        kinds_seen.insert(std::mem::discriminant(&view.lights[l.eval.light]));
                    }
                }
            }
            assert_eq!(
                kinds_seen.len(),
                match name {
                    "showcase.ron" => 3,
                    _ => 1,
                }
            );
        });
    }
}

#[test]
fn probe_names_the_occluder() {
    // directional.ron: the ball's shadow centre on the floor (see scenes.rs).
    let mut world = world_of(&scene("directional.ron"));
    render(&mut world);
    let (i, j) = crate::util::pixel_of(&world, Vec3::new(1.0392305, 0.0, 0.0));
    with_view(&world, |view| {
        let p = probe(view, i, j);
        let l = &p.lights[0];
        assert!(l.eval.occluded);
        let ball = l.occluder.expect("an occluder").object;
        let label = world
            .get::<lumen_scene::Label>(view.geometry.objects[ball as usize])
            .unwrap();
        assert_eq!(label.0, "ball");
    });
}
