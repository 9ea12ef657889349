//! Checks scene files: `cargo run -p lumen-scene --example check_scene -- a.ron b.ron ...`.
//!
//! Prints a summary of every valid scene and the error of every invalid one; exits with
//! status 1 if any scene is invalid.

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut status = ExitCode::SUCCESS;
    for arg in std::env::args().skip(1) {
        match lumen_scene::load(Path::new(&arg)) {
            Ok(scene) => {
                let triangles: usize = scene
                    .objects
                    .iter()
                    .map(|o| match &o.shape {
                        lumen_scene::Shape::Mesh(m) => m.triangle_count(),
                        _ => 0,
                    })
                    .sum();
                println!(
                    "{arg}: ok: {}x{} pixels, {} materials, {} lights, {} objects ({triangles} mesh triangles)",
                    scene.camera.width,
                    scene.camera.height,
                    scene.materials.len(),
                    scene.lights.len(),
                    scene.objects.len(),
                );
            }
            Err(e) => {
                eprintln!("{e}");
                status = ExitCode::FAILURE;
            }
        }
    }
    status
}
