//! glTF input against independent computations: the depth and normal images of a
//! glTF-Transform scene against the test's own f64 ray cast of its triangles (read with the
//! `gltf` crate directly, placed by the test's own walk of the node tree), and the diffuse
//! image of a lit floor against the contract's formula with the glTF mapping, by hand.

use std::path::Path;

use glam::{DMat4, DQuat, DVec3};

use crate::util::{lumen, root, tmp};

fn gltf_file(name: &str) -> std::path::PathBuf {
    root().join("tests").join("gltf").join(name)
}

fn read_exr(path: &Path) -> image::Rgb32FImage {
    image::open(path).expect("an EXR").to_rgb32f()
}

/// `lumen render SCENE` at `w`x`h` with the AOVs `aovs` (into a temporary folder): their images,
/// in that order.
#[track_caller]
fn render_aovs(scene: &Path, (w, h): (u32, u32), aovs: &[&str]) -> Vec<image::Rgb32FImage> {
    let dir = tmp();
    let out = dir.path().join("img.exr");
    let (w, h, list) = (w.to_string(), h.to_string(), aovs.join(","));
    let run = lumen(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--width",
        &w,
        "--height",
        &h,
        "--aov",
        &list,
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "lumen failed: {stderr}");
    aovs.iter()
        .map(|a| read_exr(&dir.path().join(format!("img.{a}.exr"))))
        .collect()
}

/// A world triangle with its world vertex normals, if the file gives them.
struct Tri {
    v: [DVec3; 3],
    n: Option<[DVec3; 3]>,
}

/// The test's own reading of a `.glb`: the default scene's triangles in world space, and the
/// first camera's eye, forward and up and `yfov`.
struct Reference {
    tris: Vec<Tri>,
    camera: (DVec3, DVec3, DVec3, f64),
}

fn node_matrix(node: &gltf::Node) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        gltf::scene::Transform::Decomposed {
            translation: t,
            rotation: r,
            scale: s,
        } => DMat4::from_scale_rotation_translation(
            DVec3::from_array(s.map(f64::from)),
            DQuat::from_array(r.map(f64::from)),
            DVec3::from_array(t.map(f64::from)),
        ),
    }
}

fn reference(path: &Path) -> Reference {
    let bytes = std::fs::read(path).unwrap();
    let file = gltf::Gltf::from_slice(&bytes).expect("a valid glb");
    let blob = file.blob.clone().expect("a BIN chunk");
    let mut out = Reference {
        tris: Vec::new(),
        camera: (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0),
    };
    let mut first_camera = true;
    let mut stack: Vec<(gltf::Node, DMat4)> = file
        .default_scene()
        .unwrap()
        .nodes()
        .map(|n| (n, DMat4::IDENTITY))
        .collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * node_matrix(&node);
        if let (Some(c), true) = (node.camera(), first_camera) {
            let gltf::camera::Projection::Perspective(p) = c.projection() else {
                panic!("a perspective camera")
            };
            let forward = world.transform_vector3(DVec3::NEG_Z).normalize();
            let up = world.transform_vector3(DVec3::Y).normalize();
            out.camera = (
                world.transform_point3(DVec3::ZERO),
                forward,
                up,
                p.yfov() as f64,
            );
            first_camera = false;
        }
        if let Some(mesh) = node.mesh() {
            let normal_matrix = world.inverse().transpose();
            for p in mesh.primitives() {
                let r = p.reader(|_| Some(&blob));
                let pos: Vec<DVec3> = r
                    .read_positions()
                    .unwrap()
                    .map(|v| world.transform_point3(DVec3::from_array(v.map(f64::from))))
                    .collect();
                let nor: Option<Vec<DVec3>> = r.read_normals().map(|it| {
                    it.map(|v| normal_matrix.transform_vector3(DVec3::from_array(v.map(f64::from))))
                        .collect()
                });
                let idx: Vec<usize> = match r.read_indices() {
                    Some(i) => i.into_u32().map(|i| i as usize).collect(),
                    None => (0..pos.len()).collect(),
                };
                // glTF 2.0 section 3.7.2.1's vertex orders.
                let faces: Vec<[usize; 3]> = match p.mode() {
                    gltf::mesh::Mode::Triangles => {
                        idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
                    }
                    gltf::mesh::Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
                        .map(|i| [idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]])
                        .collect(),
                    gltf::mesh::Mode::TriangleFan => (0..idx.len().saturating_sub(2))
                        .map(|i| [idx[i + 1], idx[i + 2], idx[0]])
                        .collect(),
                    _ => Vec::new(),
                };
                for f in faces {
                    out.tris.push(Tri {
                        v: f.map(|i| pos[i]),
                        n: nor.as_ref().map(|n| f.map(|i| n[i])),
                    });
                }
            }
        }
        let children: Vec<_> = node.children().collect();
        for c in children.into_iter().rev() {
            stack.push((c, world));
        }
    }
    out
}

/// The contract's pixel ray (section 2) in f64.
fn pixel_ray(forward: DVec3, up: DVec3, fov_y: f64, w: u32, h: u32, i: u32, j: u32) -> DVec3 {
    let wv = -forward;
    let u = up.cross(wv).normalize();
    let v = wv.cross(u);
    let half = (fov_y / 2.0).tan();
    let aspect = w as f64 / h as f64;
    let x = (2.0 * (i as f64 + 0.5) / w as f64 - 1.0) * half * aspect;
    let y = (1.0 - 2.0 * (j as f64 + 0.5) / h as f64) * half;
    (-wv + x * u + y * v).normalize()
}

/// Möller-Trumbore in f64: `(t, b1, b2)` of the hit, if any.
fn hit(o: DVec3, d: DVec3, v: &[DVec3; 3]) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - v[0];
    let b1 = s.dot(p) / det;
    let q = s.cross(e1);
    let b2 = d.dot(q) / det;
    let t = e2.dot(q) / det;
    (b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 && t > 0.0).then_some((t, b1, b2))
}

#[test]
fn depth_and_normals_match_an_independent_ray_cast_of_the_files_triangles() {
    let scene = gltf_file("transform-scene.glb");
    let r = reference(&scene);
    assert!(r.tris.len() > 20, "{} triangles", r.tris.len());
    let (w, h) = (160u32, 120u32);
    let images = render_aovs(&scene, (w, h), &["depth", "normal"]);
    let (depth, normal) = (&images[0], &images[1]);
    let (eye, forward, up, fov) = r.camera;
    let (mut compared, mut hits) = (0, 0);
    for j in 0..h {
        for i in 0..w {
            let d = pixel_ray(forward, up, fov, w, h, i, j);
            let mut best: Option<(f64, f64, f64, &Tri)> = None;
            for t in &r.tris {
                if let Some((s, b1, b2)) = hit(eye, d, &t.v) {
                    if best.is_none_or(|b| s < b.0) {
                        best = Some((s, b1, b2, t));
                    }
                }
            }
            let got_depth = depth.get_pixel(i, j).0[0] as f64;
            let got_n = DVec3::from_array(normal.get_pixel(i, j).0.map(f64::from));
            let Some((t, b1, b2, tri)) = best else {
                assert_eq!(
                    got_depth, 0.0,
                    "pixel ({i}, {j}) hits nothing in the reference"
                );
                continue;
            };
            // Pixels whose ray passes within a hair of a triangle's edge may meet its
            // neighbour in f32: they are left out.
            let b0 = 1.0 - b1 - b2;
            if b0.min(b1).min(b2) < 1e-3 {
                continue;
            }
            compared += 1;
            assert!(
                (got_depth - t).abs() <= 1e-4 * t,
                "pixel ({i}, {j}): depth {got_depth}, reference {t}"
            );
            let n = match tri.n {
                Some(n) => (n[0] * b0 + n[1] * b1 + n[2] * b2).normalize(),
                None => (tri.v[1] - tri.v[0]).cross(tri.v[2] - tri.v[0]).normalize(),
            };
            let n = if n.dot(d) > 0.0 { -n } else { n };
            assert!(
                (got_n - n).abs().max_element() < 1e-4,
                "pixel ({i}, {j}): normal {got_n}, reference {n}"
            );
            hits += 1;
        }
    }
    assert!(
        compared > 5000 && hits == compared,
        "{compared} pixels compared"
    );
}

/// tools/gltf/transform.mjs's lit floor, restated: y = 0, |x|, |z| <= 3, base colour
/// (0.8, 0.6, 0.4), metallic 0.25; a sun of colour (1, 0.9, 0.8), intensity 2, its node turned
/// −60° about X; a point light of colour (0.5, 0.7, 1), intensity 6 at (1, 2, 0.5); the camera
/// at (0, 4, 5) turned −atan2(4, 5) about X, yfov 50°, aspect ratio 1.5.
#[test]
fn the_diffuse_image_of_a_lit_floor_is_the_contracts_formula_with_the_mapping() {
    let pi = std::f64::consts::PI;
    let diffuse = DVec3::new(0.8, 0.6, 0.4) * (1.0 - 0.25);
    let (t60, a) = (60f64.to_radians(), 4f64.atan2(5.0));
    let sun_dir = DVec3::new(0.0, -t60.sin(), -t60.cos());
    let sun = DVec3::new(1.0, 0.9, 0.8) * 2.0 / pi;
    let bulb_at = DVec3::new(1.0, 2.0, 0.5);
    let bulb = DVec3::new(0.5, 0.7, 1.0) * 6.0 / pi;
    let eye = DVec3::new(0.0, 4.0, 5.0);
    let forward = DVec3::new(0.0, -a.sin(), -a.cos());
    let up = DVec3::new(0.0, a.cos(), -a.sin());
    let (w, h) = (150u32, 100u32);
    for name in ["transform-lit.gltf", "transform-lit-embedded.gltf"] {
        let img = render_aovs(&gltf_file(name), (w, h), &["diffuse"]).remove(0);
        let mut compared = 0;
        for j in 0..h {
            for i in 0..w {
                let d = pixel_ray(forward, up, 50f64.to_radians(), w, h, i, j);
                let got = DVec3::from_array(img.get_pixel(i, j).0.map(f64::from));
                let t = -eye.y / d.y;
                let p = eye + d * t;
                if t.is_nan() || t <= 0.0 || p.x.abs() > 3.0 || p.z.abs() > 3.0 {
                    assert_eq!(got, DVec3::ZERO, "pixel ({i}, {j}) misses the floor");
                    continue;
                }
                if p.x.abs() > 2.99 || p.z.abs() > 2.99 {
                    continue; // the floor's edge, where f32 may decide otherwise
                }
                let n = DVec3::Y;
                let mut want = diffuse * sun * n.dot(-sun_dir).max(0.0);
                let to = p - bulb_at;
                let ld = to.normalize();
                want += diffuse * bulb * (1.0 / to.length_squared()) * n.dot(-ld).max(0.0);
                let err = (got - want).abs().max_element();
                assert!(
                    err <= 2e-5 * want.max_element().max(1.0),
                    "{name} pixel ({i}, {j}): {got}, by hand {want}"
                );
                compared += 1;
            }
        }
        assert!(compared > 8000, "{compared}");
    }
}
