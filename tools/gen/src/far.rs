//! Scenes for the far-from-origin checks: a random scene of the foundation's kind around the
//! origin, and the same scene moved as a whole (lumen-render's `tests/far.rs`, `lumen-far`).

use lumen_scene::format::{Camera, Light, Material, Materials, Object, Scene, Transform, Triple};

use crate::SplitMix;

/// A triple of numbers in `[lo, hi)`.
fn triple(rng: &mut SplitMix, lo: f64, hi: f64) -> Triple {
    (
        rng.range_f64(lo, hi),
        rng.range_f64(lo, hi),
        rng.range_f64(lo, hi),
    )
}

/// A random scene of the foundation's kind: spheres, triangles, a plane, the shipped OBJ mesh
/// (`meshes/blob.obj`, relative to the scene file, as in `scenes/`), two directional lights
/// and a point light, around the origin, 160x120.
pub fn random_scene(seed: u64) -> Scene {
    let mut rng = SplitMix(seed);
    let mut materials = Vec::new();
    for k in 0..4 {
        let m = Material {
            ambient: triple(&mut rng, 0.0, 0.3),
            diffuse: triple(&mut rng, 0.2, 0.9),
            specular: triple(&mut rng, 0.0, 0.8),
            k_spec: rng.range_f64(0.05, 0.5),
            k_trans: if k == 3 { 0.4 } else { 0.0 },
            ..Material::default()
        };
        materials.push((format!("m{k}"), m));
    }
    let material = |rng: &mut SplitMix| format!("m{}", rng.below(4));
    let mut objects = Vec::new();
    for _ in 0..6 {
        objects.push(Object::Sphere {
            name: None,
            center: (
                rng.range_f64(-2.0, 2.0),
                rng.range_f64(0.2, 1.5),
                rng.range_f64(-2.0, 1.0),
            ),
            radius: rng.range_f64(0.15, 0.6),
            material: material(&mut rng),
            matrix: None,
        });
    }
    for _ in 0..3 {
        let a = (
            rng.range_f64(-2.0, 2.0),
            rng.range_f64(0.0, 2.0),
            rng.range_f64(-2.5, 0.5),
        );
        let jitter = |rng: &mut SplitMix, p: Triple| {
            (
                p.0 + rng.range_f64(-0.8, 0.8),
                p.1 + rng.range_f64(-0.8, 0.8),
                p.2 + rng.range_f64(-0.8, 0.8),
            )
        };
        objects.push(Object::Triangle {
            name: None,
            a,
            b: jitter(&mut rng, a),
            c: jitter(&mut rng, a),
            material: material(&mut rng),
            matrix: None,
        });
    }
    objects.push(Object::Plane {
        name: None,
        point: (0.0, 0.0, 0.0),
        normal: (rng.range_f64(-0.1, 0.1), 1.0, rng.range_f64(-0.1, 0.1)),
        material: material(&mut rng),
        matrix: None,
    });
    objects.push(Object::Mesh {
        name: None,
        path: "meshes/blob.obj".into(),
        data: None,
        material: material(&mut rng),
        transform: Transform {
            translate: (rng.range_f64(-1.0, 1.0), 0.8, rng.range_f64(-2.0, -1.0)),
            rotate: triple(&mut rng, 0.0, 90.0),
            scale: rng.range_f64(0.4, 0.8),
        },
        matrix: None,
    });
    let lights = vec![
        Light::Directional {
            name: None,
            direction: (rng.range_f64(-1.0, 1.0), -1.0, rng.range_f64(-1.0, 0.0)),
            color: (0.7, 0.7, 0.6),
        },
        Light::Directional {
            name: None,
            direction: (rng.range_f64(-1.0, 1.0), -0.6, rng.range_f64(-1.0, 1.0)),
            color: (0.3, 0.3, 0.4),
        },
        Light::Point {
            name: None,
            position: (rng.range_f64(-2.0, 2.0), 3.0, rng.range_f64(-1.0, 2.0)),
            color: (0.8, 0.8, 0.8),
            attenuation: (1.0, 0.1, 0.02),
        },
    ];
    Scene {
        camera: Camera {
            eye: (rng.range_f64(-1.0, 1.0), rng.range_f64(1.0, 2.5), 6.0),
            look_at: (0.0, 0.6, -0.5),
            up: (0.0, 1.0, 0.0),
            fov_y: 45.0,
            width: 160,
            height: 120,
        },
        background: (0.05, 0.05, 0.1),
        ambient: (0.2, 0.2, 0.2),
        materials: Materials(materials),
        lights,
        objects,
    }
}

/// `p + o`.
pub fn add(p: Triple, o: Triple) -> Triple {
    (p.0 + o.0, p.1 + o.1, p.2 + o.2)
}

/// The scene with every position moved by `o`: camera, lights, objects, mesh placements.
pub fn moved(scene: &Scene, o: Triple) -> Scene {
    let mut s = scene.clone();
    s.camera.eye = add(s.camera.eye, o);
    s.camera.look_at = add(s.camera.look_at, o);
    for l in &mut s.lights {
        match l {
            Light::Directional { .. } => {}
            Light::Point { position, .. } | Light::Spot { position, .. } => {
                *position = add(*position, o)
            }
        }
    }
    for object in &mut s.objects {
        match object {
            Object::Sphere { center, .. } => *center = add(*center, o),
            Object::Plane { point, .. } => *point = add(*point, o),
            Object::Triangle { a, b, c, .. } => {
                *a = add(*a, o);
                *b = add(*b, o);
                *c = add(*c, o);
            }
            Object::Mesh { transform, .. } => transform.translate = add(transform.translate, o),
        }
    }
    s
}
