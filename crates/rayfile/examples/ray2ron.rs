//! Convert a `.ray` file to a RON scene on standard output, listing what was left out:
//! `cargo run -p lumen-rayfile --example ray2ron -- scene.ray`.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: ray2ron FILE.ray");
        return ExitCode::FAILURE;
    };
    match lumen_rayfile::load(&path, lumen_rayfile::Options::default()) {
        Ok(ray) => {
            for report in &ray.unsupported {
                eprintln!("unsupported: {report}");
            }
            match lumen_scene::format::to_string(&ray.scene) {
                Ok(text) => {
                    println!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("{e}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
