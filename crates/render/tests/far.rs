//! Far from the origin: a scene moved as a whole renders as it does at the origin (the
//! contract's §1), in f32 and in f64, for scenes written in RON, for `.ray` input and for meshes
//! placed far away by their transform.
//!
//! A pixel is compared only where its outcome (the object hit and whether each light is
//! occluded) is the same under a 0.01-pixel jitter of its ray: on an edge the moved scene may
//! legitimately land on the other side. The reference for that mask is the f64 render of the
//! scene at the origin.

use std::path::Path;

use bevy_ecs::world::World;
use lumen_render::{double, Frame, Precision, RenderOptions, RenderSettings};
use lumen_scene::format::{Light, Object, Scene, Triple};
use lumen_tools::far::{add, moved, random_scene};

use crate::util::{render, root, tmp};

/// Offsets of the issue: per axis, different signs.
const OFFSETS: [(f64, f64, f64); 3] = [(1e5, -3e4, 7e4), (-1e6, 4e5, 1e6), (1e7, 1e7, -1e7)];

/// Allowed exceptions among the stable pixels.
const EXCEPTIONS: f64 = 0.001;

fn world(scene: &Scene, precision: Precision) -> World {
    let desc = match lumen_scene::check(scene, &root().join("scenes").join("far.ron")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let mut world = desc.to_world();
    world.insert_resource(RenderSettings {
        options: RenderOptions {
            precision,
            ..Default::default()
        },
    });
    world
}

/// The pixels whose outcome a 0.01-pixel jitter does not change (a world rendered in f64).
fn stable_pixels(world: &World) -> Vec<bool> {
    double::with_view(world, |view| double::stable_pixels(view, 0.01))
        .expect("the world was rendered in f64")
}

/// Wrong stable pixels (any channel off by more than `tol` abs + `tol` rel), their share of
/// the stable pixels, and the largest error.
fn compare(a: &Frame, b: &Frame, stable: &[bool], tol: f32) -> (usize, f64, f32) {
    let mut wrong = 0;
    let mut worst = 0.0f32;
    let mut count = 0;
    for ((p, q), &s) in a.pixels.iter().zip(&b.pixels).zip(stable) {
        if !s {
            continue;
        }
        count += 1;
        let err = (*p - *q).abs();
        worst = worst.max(err.max_element());
        let bound = tol + tol * q.abs();
        wrong += usize::from(err.cmpgt(bound).any());
    }
    (wrong, wrong as f64 / count.max(1) as f64, worst)
}

/// Renders `scene` at the origin and moved by each offset, in `precision`, and checks every
/// moved image against the unmoved one.
fn check_moves(label: &str, scene: &Scene, precision: Precision, tol: f32) {
    let mut reference = world(scene, Precision::F64);
    let stable = {
        render(&mut reference);
        stable_pixels(&reference)
    };
    let share = stable.iter().filter(|s| **s).count() as f64 / stable.len() as f64;
    assert!(
        share > 0.8,
        "{label}: only {share:.2} of the pixels are stable"
    );
    let at_origin = render(&mut world(scene, precision));
    for offset in OFFSETS {
        let far = render(&mut world(&moved(scene, offset), precision));
        let (wrong, fraction, worst) = compare(&far, &at_origin, &stable, tol);
        println!(
            "far {label} {precision:?} offset {offset:?}: {wrong} wrong pixels ({:.3} %), largest error {worst:.2e}",
            100.0 * fraction
        );
        assert!(
            fraction <= EXCEPTIONS,
            "{label} {precision:?} moved by {offset:?}: {wrong} wrong pixels ({:.3} %), largest error {worst}",
            100.0 * fraction
        );
    }
}

#[test]
fn random_scenes_render_the_same_far_from_the_origin_in_f32() {
    for seed in 1..=3 {
        check_moves(
            &format!("scene {seed}"),
            &random_scene(seed),
            Precision::F32,
            2e-3,
        );
    }
}

#[test]
fn random_scenes_render_the_same_far_from_the_origin_in_f64() {
    for seed in 1..=3 {
        check_moves(
            &format!("scene {seed}"),
            &random_scene(seed),
            Precision::F64,
            1e-6,
        );
    }
}

/// The same scene as a course `.ray` file: spheres, triangles and lights written out moved,
/// and one sphere and the mesh-free content placed by a group's `#translate`.
fn ray_text(scene: &Scene, offset: Triple) -> String {
    use std::fmt::Write as _;
    let c = &scene.camera;
    let eye = add(c.eye, offset);
    let facing = (
        c.look_at.0 - c.eye.0,
        c.look_at.1 - c.eye.1,
        c.look_at.2 - c.eye.2,
    );
    let v = |t: Triple| format!("{} {} {}", t.0, t.1, t.2);
    let mut s = String::from("#version HMCCS155FALL2005\n");
    let _ = writeln!(s, "#background {}", v(scene.background));
    let _ = writeln!(s, "#ambient {}", v(scene.ambient));
    let _ = writeln!(
        s,
        "#camera {} {} {} {}",
        v(eye),
        v(facing),
        v(c.up),
        c.fov_y
    );
    for l in &scene.lights {
        match l {
            Light::Directional {
                direction, color, ..
            } => {
                let _ = writeln!(s, "#light_dir --\n{}\n{}", v(*color), v(*direction));
            }
            Light::Point {
                position,
                color,
                attenuation,
                ..
            } => {
                let at = v(add(*position, offset));
                let _ = writeln!(
                    s,
                    "#light_point --\n{}\n{at}\n{}",
                    v(*color),
                    v(*attenuation)
                );
            }
            Light::Spot { .. } => {}
        }
    }
    for (name, m) in &scene.materials.0 {
        let _ = writeln!(
            s,
            "#material -n {name} --\n{}\n{}\n{}\n{}\n{} {}\n1.0",
            v(m.ambient),
            v(m.diffuse),
            v(m.specular),
            v(m.emission),
            m.k_spec,
            m.k_trans
        );
    }
    // Half of the objects written at their moved coordinates, half inside a moving group.
    let _ = writeln!(s, "#group_begin --\n#translate {}", v(offset));
    let mut grouped = String::new();
    let mut direct = String::new();
    for (k, o) in scene.objects.iter().enumerate() {
        let (out, shift) = if k % 2 == 0 {
            (&mut grouped, (0.0, 0.0, 0.0))
        } else {
            (&mut direct, offset)
        };
        match o {
            Object::Sphere {
                center,
                radius,
                material,
                ..
            } => {
                let _ = writeln!(
                    out,
                    "#sphere -m {material} --\n{}\n{radius}",
                    v(add(*center, shift))
                );
            }
            Object::Triangle {
                a, b, c, material, ..
            } => {
                let _ = writeln!(
                    out,
                    "#triangle -m {material} --\n{}\n{}\n{}",
                    v(add(*a, shift)),
                    v(add(*b, shift)),
                    v(add(*c, shift))
                );
            }
            _ => {}
        }
    }
    s.push_str(&grouped);
    s.push_str("#group_end\n");
    s.push_str(&direct);
    s.push_str("#rayfile_end\n");
    s
}

fn ray_world(text: &str, dir: &Path, precision: Precision) -> World {
    let path = dir.join("far.ray");
    std::fs::write(&path, text).expect("write the .ray file");
    let scene = match lumen_rayfile::load(&path, lumen_rayfile::Options::default()) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut s = scene.scene;
    s.camera.width = 160;
    s.camera.height = 120;
    world(&s, precision)
}

#[test]
fn ray_files_render_the_same_far_from_the_origin() {
    let tmp = tmp();
    let dir = tmp.path();
    for seed in [4, 5] {
        let scene = random_scene(seed);
        for (precision, tol) in [(Precision::F32, 2e-3), (Precision::F64, 1e-6)] {
            let mut reference = ray_world(&ray_text(&scene, (0.0, 0.0, 0.0)), dir, Precision::F64);
            render(&mut reference);
            let stable = stable_pixels(&reference);
            let at_origin = render(&mut ray_world(
                &ray_text(&scene, (0.0, 0.0, 0.0)),
                dir,
                precision,
            ));
            for offset in OFFSETS {
                let far = render(&mut ray_world(&ray_text(&scene, offset), dir, precision));
                let (wrong, fraction, worst) = compare(&far, &at_origin, &stable, tol);
                println!(
                    "far .ray scene {seed} {precision:?} offset {offset:?}: {wrong} wrong pixels ({:.3} %), largest error {worst:.2e}",
                    100.0 * fraction
                );
                assert!(
                    fraction <= EXCEPTIONS,
                    "{seed} {precision:?} {offset:?}: {wrong} wrong, largest {worst}"
                );
            }
        }
    }
}
