//! The command line's side of loading: the flags, and warnings printed as `lumen: warning:`.
//! Reading a path by its kind is `lumen_load`'s.

use std::path::Path;

use lumen_load::LoadOptions;
use lumen_render::request::MAX_SIDE;
use lumen_scene::{Loaded, SceneDesc};

use crate::CliError;

/// The command line's options for reading scenes (flattened into the subcommands).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct InputArgs {
    /// Script parameter, `-D name=value` (repeatable): a constant in a .rhai script.
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    pub defines: Vec<String>,
    /// Refuse .ray and glTF features outside lumen's model instead of reporting them.
    #[arg(long)]
    pub strict: bool,
    /// A glTF scene's camera, by name (of the camera or its node) or index into `cameras`;
    /// default the first in node order.
    #[arg(long, value_name = "NAME|INDEX")]
    pub camera: Option<String>,
    /// Multiplies a glTF scene's light scale 1/π (π/683 = 0.0046 gives Blender's files back
    /// their watts: it writes candela = W x 683/4π, lux = W/m² x 683).
    #[arg(long, value_name = "F")]
    pub light_scale: Option<f64>,
    /// Do not print warnings (set from the subcommand's --quiet).
    #[arg(skip)]
    pub quiet: bool,
}

/// `--width` and `--height` (flattened into the subcommands that make an image).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct SizeArgs {
    /// Image width in pixels, overriding the scene's camera.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub width: Option<u32>,
    /// Image height in pixels, overriding the scene's camera.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub height: Option<u32>,
}

impl InputArgs {
    /// The same options, printing no warnings if `quiet`.
    pub fn quiet(&self, quiet: bool) -> InputArgs {
        InputArgs {
            quiet,
            ..self.clone()
        }
    }

    /// The loader's options for frame `frame`.
    pub fn options(&self, frame: i64) -> LoadOptions {
        LoadOptions {
            defines: self.defines.clone(),
            frame,
            strict: self.strict,
            camera: self.camera.clone(),
            light_scale: self.light_scale,
        }
    }

    /// Prints `warnings` unless quiet.
    pub fn report(&self, warnings: &[String]) {
        if !self.quiet {
            for w in warnings {
                eprintln!("lumen: warning: {w}");
            }
        }
    }
}

/// Loads the scene at `path`; `frame` is the script's `frame` constant.
pub fn load_scene_with(path: &Path, input: &InputArgs, frame: i64) -> Result<SceneDesc, CliError> {
    let (desc, warnings) = lumen_load::load_desc(path, &input.options(frame))?;
    input.report(&warnings);
    Ok(desc)
}

/// Loads the scene at `path` with its format types and files (for the watcher and the hash).
pub fn load_all(
    path: &Path,
    input: &InputArgs,
    meshes: &std::sync::Arc<lumen_scene::MeshCache>,
) -> Result<Loaded, lumen_load::LoadError> {
    let loaded = lumen_load::load_with(path, &input.options(0), meshes)?;
    input.report(&loaded.warnings);
    Ok(loaded)
}

/// The scene at `path` as the RON format's types (unchecked), from any of the formats:
/// what `lumen convert` writes.
pub fn load_format(
    path: &Path,
    input: &InputArgs,
    frame: i64,
) -> Result<lumen_scene::format::Scene, CliError> {
    let read = lumen_load::load_format(path, &input.options(frame))?;
    input.report(&read.warnings);
    Ok(read.scene)
}
