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

use std::process::ExitCode;

use lumen_tools::blob::{blob, write_obj};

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
    match write_obj(std::path::Path::new(&args.output), &positions, &faces) {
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
