//! `lumen convert IN -o OUT`: any scene (.ray, .rhai, .ron, .glb, .gltf) as a RON scene file,
//! or, for `OUT.glb` / `OUT.gltf`, as glTF 2.0.

use std::path::PathBuf;

use crate::load::{load_format, InputArgs};
use crate::CliError;

/// Arguments of `lumen convert`.
#[derive(clap::Args)]
pub struct ConvertArgs {
    /// The scene to convert (.ron, .rhai, .ray, .glb or .gltf).
    scene: PathBuf,
    /// The file to write: .glb or .gltf for glTF 2.0 (a .gltf holds its buffer as a data:
    /// URI), anything else RON.
    #[arg(short, long)]
    output: PathBuf,
    /// Frame number for a script's `frame` constant.
    #[arg(long, default_value_t = 0)]
    frame: i64,
    #[command(flatten)]
    size: crate::load::SizeArgs,
    #[command(flatten)]
    input: InputArgs,
}

/// Reads, checks and writes the scene; a RON file keeps mesh paths as they are.
pub fn convert(args: &ConvertArgs) -> Result<(), CliError> {
    let mut scene = load_format(&args.scene, &args.input, args.frame)?;
    scene.camera.width = args.size.width.unwrap_or(scene.camera.width);
    scene.camera.height = args.size.height.unwrap_or(scene.camera.height);
    // Refuse to write a scene lumen would not load.
    let desc = lumen_scene::check(&scene, &args.scene)?;
    match lumen_gltf::WriteFormat::from_path(&args.output) {
        Some(format) => {
            let bytes = lumen_gltf::write(&desc, format).map_err(|source| CliError::Gltf {
                path: args.output.clone(),
                source,
            })?;
            Ok(lumen_render::output::write_atomically(
                &args.output,
                &bytes,
            )?)
        }
        None => Ok(lumen_scene::save(&scene, &args.output)?),
    }
}
