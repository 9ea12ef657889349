//! `gen-scene`: writes a generated scene as RON, deterministically from a seed.
//!
//! ```text
//! gen-scene spheres --count 500 --seed 3 -o field.ron
//! gen-scene lights --nx 8 --nz 8 --seed 1 -o grid.ron
//! ```

use std::process::ExitCode;

use lumen_tools::{light_grid, sphere_field, to_ron, LightGrid, SphereField};

const USAGE: &str = "usage: gen-scene spheres [--count N] [--seed S] [--extent E] [--materials M] [--width W] [--height H] -o FILE.ron\n       gen-scene lights [--nx N] [--nz N] [--seed S] [--spacing D] [--width W] [--height H] -o FILE.ron";

fn parse<T: std::str::FromStr>(flag: &str, v: Option<String>) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    let v = v.ok_or(format!("{flag} needs a value"))?;
    v.parse().map_err(|e| format!("{flag} {v}: {e}"))
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let kind = args.next().ok_or(USAGE)?;
    let mut field = SphereField::default();
    let mut grid = LightGrid::default();
    let mut output = None;
    while let Some(flag) = args.next() {
        let v = args.next();
        match (kind.as_str(), flag.as_str()) {
            (_, "-o" | "--output") => output = Some(v.ok_or("-o needs a value")?),
            ("spheres", "--count") => field.count = parse(&flag, v)?,
            ("spheres", "--seed") => field.seed = parse(&flag, v)?,
            ("spheres", "--extent") => field.extent = parse(&flag, v)?,
            ("spheres", "--materials") => field.materials = parse(&flag, v)?,
            ("spheres", "--width") => field.width = parse(&flag, v)?,
            ("spheres", "--height") => field.height = parse(&flag, v)?,
            ("lights", "--nx") => grid.nx = parse(&flag, v)?,
            ("lights", "--nz") => grid.nz = parse(&flag, v)?,
            ("lights", "--seed") => grid.seed = parse(&flag, v)?,
            ("lights", "--spacing") => grid.spacing = parse(&flag, v)?,
            ("lights", "--width") => grid.width = parse(&flag, v)?,
            ("lights", "--height") => grid.image_height = parse(&flag, v)?,
            _ => return Err(format!("unknown argument {flag}\n{USAGE}")),
        }
    }
    let scene = match kind.as_str() {
        "spheres" => sphere_field(&field),
        "lights" => light_grid(&grid),
        _ => return Err(USAGE.into()),
    };
    let output = output.ok_or(format!("missing -o FILE.ron\n{USAGE}"))?;
    std::fs::write(&output, to_ron(&scene)).map_err(|e| format!("{output}: {e}"))
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gen-scene: {e}");
            ExitCode::FAILURE
        }
    }
}
