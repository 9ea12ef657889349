//! Run a scene script and print the scene it builds as RON:
//! `cargo run -p lumen-script --example script -- scenes/spheres.rhai count=5`.
//!
//! The arguments after the script are `name=value` parameters.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next().map(PathBuf::from) else {
        eprintln!("usage: script FILE.rhai [name=value ...]");
        return ExitCode::FAILURE;
    };
    let pairs: Vec<String> = args.collect();
    let result = lumen_script::Params::parse(&pairs)
        .map_err(|e| e.to_string())
        .and_then(|params| lumen_script::load(&path, &params, 0).map_err(|e| e.to_string()))
        .and_then(|scene| lumen_scene::format::to_string(&scene).map_err(|e| e.to_string()));
    match result {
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
