//! The displaced cube sphere (used by `gen-mesh` and the benchmarks), written as OBJ with
//! vertex normals.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use crate::SplitMix;
use glam::Vec3;

/// Not TAU: the value the shipped meshes were made with, kept so seeds give the same meshes.
#[allow(clippy::approx_constant)]
const PHASE_SCALE: f32 = 6.283;

/// The displaced cube sphere with `n × n` cells per face (`12 n²` triangles).
pub fn blob(n: u32, seed: u64, amplitude: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut rng = SplitMix(seed);
    let waves: Vec<(Vec3, f32)> = (0..6)
        .map(|_| {
            let dir = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            (
                dir.normalize_or(Vec3::X) * (2.0 + 3.0 * rng.next_f32()),
                PHASE_SCALE * rng.next_f32(),
            )
        })
        .collect();
    let displace = |p: Vec3| {
        let s: f32 = waves.iter().map(|(k, ph)| (k.dot(p) + ph).sin()).sum();
        p * (1.0 + amplitude * s / waves.len() as f32)
    };
    // Vertices are keyed by their quantised cube position so faces share edge vertices.
    let mut index: HashMap<(i64, i64, i64), u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |c: Vec3| -> u32 {
        let key = (
            (c.x * n as f32 * 2.0).round() as i64,
            (c.y * n as f32 * 2.0).round() as i64,
            (c.z * n as f32 * 2.0).round() as i64,
        );
        *index.entry(key).or_insert_with(|| {
            positions.push(displace(c.normalize()));
            positions.len() as u32 - 1
        })
    };
    let mut faces = Vec::with_capacity(12 * (n * n) as usize);
    let axes = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    for (normal, a, b) in axes {
        let grid = |i: u32, j: u32| {
            normal + a * (2.0 * i as f32 / n as f32 - 1.0) + b * (2.0 * j as f32 / n as f32 - 1.0)
        };
        for i in 0..n {
            for j in 0..n {
                let q = [
                    grid(i, j),
                    grid(i + 1, j),
                    grid(i + 1, j + 1),
                    grid(i, j + 1),
                ];
                let v = q.map(&mut vertex);
                // Wind counter-clockwise seen from outside.
                let outward = (q[1] - q[0]).cross(q[2] - q[0]).dot(normal) > 0.0;
                let (t1, t2) = if outward {
                    ([v[0], v[1], v[2]], [v[0], v[2], v[3]])
                } else {
                    ([v[0], v[2], v[1]], [v[0], v[3], v[2]])
                };
                faces.push(t1);
                faces.push(t2);
            }
        }
    }
    (positions, faces)
}

fn vertex_normals(positions: &[Vec3], faces: &[[u32; 3]]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i as usize]);
        let face = (b - a).cross(c - a); // area-weighted
        for i in f {
            normals[*i as usize] += face;
        }
    }
    normals.iter().map(|n| n.normalize_or(Vec3::Y)).collect()
}

/// Writes the mesh as OBJ (`v`, `vn`, `f a//a ...`), streamed so a 4M-triangle mesh never
/// sits in memory as text.
pub fn write_obj(path: &Path, positions: &[Vec3], faces: &[[u32; 3]]) -> std::io::Result<()> {
    let normals = vertex_normals(positions, faces);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut line = String::new();
    writeln!(
        out,
        "# displaced cube sphere by lumen's gen-mesh: {} triangles",
        faces.len()
    )?;
    for p in positions {
        line.clear();
        let _ = writeln!(line, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
        out.write_all(line.as_bytes())?;
    }
    for n in &normals {
        line.clear();
        let _ = writeln!(line, "vn {:.6} {:.6} {:.6}", n.x, n.y, n.z);
        out.write_all(line.as_bytes())?;
    }
    for f in faces {
        let [a, b, c] = f.map(|i| i + 1);
        line.clear();
        let _ = writeln!(line, "f {a}//{a} {b}//{b} {c}//{c}");
        out.write_all(line.as_bytes())?;
    }
    out.flush()
}

/// The peers' blob scene (`shared/peers/scene.json`, as `to_ron.py` converts it) around the OBJ
/// file `mesh`, at `width` x `height`, with [`GROUND_OBJ`] as `ground.obj` beside it.
pub fn scene_ron(mesh: &str, width: u32, height: u32) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0, 1.8, 4.6), look_at: (0, 0.95, 0), up: (0, 1, 0), fov_y: 40, width: {width}, height: {height}),
    ambient: (1, 1, 1),
    materials: {{
        "ground": (ambient: (0.035, 0.035, 0.035), diffuse: (0.56, 0.56, 0.56), specular: (0, 0, 0), k_spec: 0.0078125),
        "blob": (ambient: (0.04, 0.0175, 0.0125), diffuse: (0.64, 0.28, 0.2), specular: (0.3, 0.3, 0.3), k_spec: 0.3125),
    }},
    lights: [
        Directional(direction: (-0.4, -1, -0.3), color: (0.6, 0.6, 0.55)),
        Point(position: (2.5, 3, 2), color: (0.9, 0.85, 0.8), attenuation: (1, 0, 0.05)),
        Spot(position: (-3, 4, 1.5), direction: (3, -3, -1.5), color: (0.7, 0.8, 1), attenuation: (1, 0, 0.02), cutoff: 22, drop_off: 0.03125),
    ],
    objects: [
        Mesh(path: "ground.obj", material: "ground"),
        Mesh(path: "{mesh}", material: "blob", transform: (translate: (0, 1.1, 0))),
    ],
)
"#
    )
}

/// The 200 × 200 ground quad of the peers' scene, two triangles.
pub const GROUND_OBJ: &str = "v -100 0 -100\nv 100 0 -100\nv 100 0 100\nv -100 0 100\n\
vn 0 1 0\nvn 0 1 0\nvn 0 1 0\nvn 0 1 0\nf 1//1 4//4 3//3\nf 1//1 3//3 2//2\n";

#[cfg(test)]
mod scene_tests {
    #[test]
    fn the_blob_scene_reads_as_ron_at_the_size_asked() {
        let scene = lumen_scene::format::from_str(&super::scene_ron("m.obj", 960, 540)).unwrap();
        assert_eq!((scene.camera.width, scene.camera.height), (960, 540));
        assert_eq!(scene.objects.len(), 2);
    }
}
