//! `gen-mesh`: writes a displaced sphere as a Wavefront OBJ, deterministically.
//!
//! The sphere is a cube sphere (six grids of `n × n` quads pushed onto the unit sphere, two
//! triangles each, so `12 n²` triangles), displaced along the normal by a sum of low-frequency
//! sines whose phases come from `--seed`. Vertex normals are written (`vn`), computed as the
//! normalised sum of the adjacent face normals, so the mesh shades smoothly.
//!
//! ```text
//! gen-mesh --triangles 6000 --seed 1 -o scenes/meshes/blob.obj
//! ```

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::process::ExitCode;

use glam::Vec3;

struct Args {
    triangles: u64,
    seed: u64,
    amplitude: f32,
    output: String,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        triangles: 6000,
        seed: 1,
        amplitude: 0.12,
        output: String::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--triangles" => args.triangles = value()?.parse().map_err(|e| format!("{e}"))?,
            "--seed" => args.seed = value()?.parse().map_err(|e| format!("{e}"))?,
            "--amplitude" => args.amplitude = value()?.parse().map_err(|e| format!("{e}"))?,
            "-o" | "--output" => args.output = value()?,
            "-h" | "--help" => {
                return Err(
                    "usage: gen-mesh [--triangles N] [--seed S] [--amplitude A] -o FILE.obj".into(),
                )
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if args.output.is_empty() {
        return Err("missing -o FILE.obj".into());
    }
    Ok(args)
}

/// A small deterministic generator (splitmix64), so meshes are identical everywhere.
struct SplitMix(u64);

impl SplitMix {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Not TAU: the shipped meshes were generated with this value.
#[allow(clippy::approx_constant)]
const PHASE_SCALE: f32 = 6.283;

/// The displaced cube sphere: positions and triangles (shared vertices along cube edges).
fn blob(n: u32, seed: u64, amplitude: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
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
    let mut faces = Vec::new();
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

fn write_obj(path: &str, positions: &[Vec3], faces: &[[u32; 3]]) -> std::io::Result<()> {
    let normals = vertex_normals(positions, faces);
    let mut text = String::with_capacity(faces.len() * 60);
    let _ = writeln!(
        text,
        "# displaced cube sphere by lumen's gen-mesh: {} triangles",
        faces.len()
    );
    for p in positions {
        let _ = writeln!(text, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
    }
    for n in &normals {
        let _ = writeln!(text, "vn {:.6} {:.6} {:.6}", n.x, n.y, n.z);
    }
    for f in faces {
        let [a, b, c] = f.map(|i| i + 1);
        let _ = writeln!(text, "f {a}//{a} {b}//{b} {c}//{c}");
    }
    let mut file = std::fs::File::create(path)?;
    file.write_all(text.as_bytes())
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("gen-mesh: {e}");
            return ExitCode::FAILURE;
        }
    };
    // 12 n² triangles: pick the n that comes closest to the request.
    let n = ((args.triangles as f64 / 12.0).sqrt().round() as u32).max(1);
    let (positions, faces) = blob(n, args.seed, args.amplitude);
    match write_obj(&args.output, &positions, &faces) {
        Ok(()) => {
            eprintln!(
                "gen-mesh: wrote {} ({} triangles)",
                args.output,
                faces.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gen-mesh: {}: {e}", args.output);
            ExitCode::FAILURE
        }
    }
}
