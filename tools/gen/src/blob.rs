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
