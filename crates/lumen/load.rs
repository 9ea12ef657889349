//! Reading a scene file, whatever its format, into a checked scene description.
//!
//! The extension chooses the reader: `.ron` (the scene format), `.rhai` (a script, see
//! `docs/scripting.md`) or `.ray` (the course's format). This is the only place that turns
//! a scene path into a [`SceneDesc`].

use std::path::Path;

use lumen_scene::SceneDesc;

use crate::CliError;

/// The command line's options for reading scenes (flattened into the subcommands).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct InputArgs {
    /// Script parameter, `-D name=value` (repeatable): a constant in a .rhai script.
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    pub defines: Vec<String>,
    /// Refuse .ray features outside lumen's model instead of reporting and skipping them.
    #[arg(long)]
    pub strict: bool,
}

/// Why a scene could not be read, for the formats other than RON.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A script failed.
    #[error(transparent)]
    Script(#[from] lumen_script::ScriptError),
    /// A `-D` parameter is malformed.
    #[error("-D: {0}")]
    Param(#[from] lumen_script::ParamError),
    /// `-D` was given for a scene that is not a script.
    #[error("{0}: -D parameters are for .rhai scripts only")]
    NotAScript(String),
}

/// Loads the scene at `path` with no parameters, frame 0.
pub fn load_scene(path: &Path) -> Result<SceneDesc, CliError> {
    load_scene_with(path, &InputArgs::default(), 0)
}

/// Loads the scene at `path`; `frame` is the script's `frame` constant.
pub fn load_scene_with(path: &Path, input: &InputArgs, frame: i64) -> Result<SceneDesc, CliError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let is_script = ext.as_deref() == Some("rhai");
    if !is_script && !input.defines.is_empty() {
        return Err(LoadError::NotAScript(path.display().to_string()).into());
    }
    match ext.as_deref() {
        Some("rhai") => {
            let params = lumen_script::Params::parse(&input.defines).map_err(LoadError::from)?;
            let scene = lumen_script::load(path, &params, frame).map_err(LoadError::from)?;
            Ok(lumen_scene::check(&scene, path)?)
        }
        // Any other file is read as RON, which says what is wrong with it if it is not.
        _ => Ok(lumen_scene::load(path)?),
    }
}
