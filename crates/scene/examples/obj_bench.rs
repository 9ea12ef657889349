//! Times the OBJ loader on a generated mesh of about a million triangles:
//! `cargo run --release -p lumen-scene --example obj_bench [-- --no-normals | --split]`.
//!
//! `--split` writes normal indices that differ from the position indices, which takes
//! the slower path that splits vertices.

use std::fmt::Write as _;
use std::time::Instant;

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let n = 708; // an n × n grid of vertices: 2 (n - 1)² = 999 698 triangles
    let text = grid(n, &mode);
    let dir = std::env::temp_dir().join(format!("lumen-obj-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let path = dir.join("grid.obj");
    std::fs::write(&path, &text).expect("the mesh is written");

    let start = Instant::now();
    let mesh = lumen_scene::obj::load(&path, lumen_scene::MAX_TRIANGLES);
    let elapsed = start.elapsed();
    let _ = std::fs::remove_dir_all(&dir);
    match mesh {
        Ok(mesh) => println!(
            "{} triangles, {} vertices, normals: {}, {} MB: loaded in {elapsed:?}",
            mesh.triangle_count(),
            mesh.positions.len(),
            mesh.normals.is_some(),
            text.len() / 1_000_000,
        ),
        Err(e) => eprintln!("{e}"),
    }
}

fn grid(n: usize, mode: &str) -> String {
    let mut s = String::new();
    for j in 0..n {
        for i in 0..n {
            let h = ((i * 7 + j * 13) % 17) as f32 * 0.01;
            let _ = writeln!(
                s,
                "v {:.6} {:.6} {:.6}",
                i as f32 / n as f32,
                h,
                j as f32 / n as f32
            );
        }
    }
    if mode != "--no-normals" {
        for _ in 0..n * n {
            s.push_str("vn 0.000000 1.000000 0.000000\n");
        }
    }
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i + 1;
            let (b, c, d) = (a + 1, a + n, a + n + 1);
            match mode {
                "--no-normals" => {
                    let _ = writeln!(s, "f {a} {b} {d}\nf {a} {d} {c}");
                }
                "--split" => {
                    let _ = writeln!(s, "f {a}//1 {b}//2 {d}//3\nf {a}//4 {d}//5 {c}//6");
                }
                _ => {
                    let _ = writeln!(
                        s,
                        "f {a}//{a} {b}//{b} {d}//{d}\nf {a}//{a} {d}//{d} {c}//{c}"
                    );
                }
            }
        }
    }
    s
}
