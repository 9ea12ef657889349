//! Reading a scene file, whatever its format, into a checked scene description.

use std::path::Path;

use lumen_scene::SceneDesc;

use crate::CliError;

/// Loads the scene at `path`; the extension chooses the reader (`.ron` for now).
pub fn load_scene(path: &Path) -> Result<SceneDesc, CliError> {
    Ok(lumen_scene::load(path)?)
}
