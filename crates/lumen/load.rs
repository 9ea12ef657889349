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
    /// Do not print warnings (set from the subcommand's --quiet).
    #[arg(skip)]
    pub quiet: bool,
}

impl InputArgs {
    /// The same options, printing no warnings if `quiet`.
    pub fn quiet(&self, quiet: bool) -> InputArgs {
        InputArgs {
            quiet,
            ..self.clone()
        }
    }
}

/// Why a scene could not be read, for the formats other than RON.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A script failed.
    #[error(transparent)]
    Script(#[from] lumen_script::ScriptError),
    /// A `.ray` file could not be read.
    #[error(transparent)]
    Ray(#[from] lumen_rayfile::RayError),
    /// A file could not be read.
    #[error("{0}: cannot read the file: {1}")]
    Read(String, std::io::Error),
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
    match extension(path).as_deref() {
        Some("rhai") | Some("ray") => {
            let scene = load_format(path, input, frame)?;
            Ok(lumen_scene::check(&scene, path)?)
        }
        // Any other file is read as RON, which says what is wrong with it if it is not.
        other => {
            refuse_defines(path, input, other)?;
            Ok(lumen_scene::load(path)?)
        }
    }
}

/// Loads the scene at `path` for a live view (`lumen serve`, `render --watch`): the format's
/// types (what in-memory edits change), the checked scene, and every file read (the scene,
/// its `.ray` includes, the meshes), for the watcher. Meshes whose files are unchanged since
/// the last load are taken from `meshes`.
pub fn load_live(
    path: &Path,
    input: &InputArgs,
    meshes: &std::sync::Arc<lumen_scene::MeshCache>,
) -> Result<lumen_serve::Loaded, CliError> {
    let (scene, desc, mut files) = match extension(path).as_deref() {
        Some("rhai") | Some("ray") => {
            let (scene, files) = load_format_files(path, input, 0)?;
            let desc = lumen_scene::check_with(&scene, path, meshes)?;
            (scene, desc, files)
        }
        other => {
            refuse_defines(path, input, other)?;
            // One read for both, so that a save in between cannot make them differ.
            let text = read_small(path).ok_or_else(|| match lumen_scene::load(path) {
                Err(e) => CliError::from(e),
                Ok(_) => CliError::Render(format!("{}: cannot read the file", path.display())),
            })?;
            let desc = lumen_scene::parse_with(&text, path, meshes)?;
            let scene = lumen_scene::format::from_str(&text)
                .map_err(|e| CliError::Render(format!("{}: {e}", path.display())))?;
            (scene, desc, vec![path.to_path_buf()])
        }
    };
    files.extend(lumen_scene::mesh_paths(&scene, path));
    Ok(lumen_serve::Loaded {
        scene,
        desc,
        files,
        meshes: std::sync::Arc::clone(meshes),
    })
}

/// The text of `path` if it is a readable UTF-8 file within the scene size limit (else
/// [`lumen_scene::load`] says what is wrong).
fn read_small(path: &Path) -> Option<String> {
    let len = std::fs::metadata(path).ok()?.len();
    if len > lumen_scene::MAX_SCENE_BYTES {
        return None;
    }
    String::from_utf8(std::fs::read(path).ok()?).ok()
}

/// The RON file at `path` in the format's types, unchecked.
fn parse_ron(path: &Path) -> Result<lumen_scene::format::Scene, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| LoadError::Read(path.display().to_string(), e))?;
    lumen_scene::format::from_str(&text)
        .map_err(|e| CliError::Render(format!("{}: {e}", path.display())))
}

/// The lower-case extension of `path`, which chooses the reader.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// `-D` only means something to scripts: refuse it for any other file.
fn refuse_defines(path: &Path, input: &InputArgs, ext: Option<&str>) -> Result<(), CliError> {
    if ext != Some("rhai") && !input.defines.is_empty() {
        return Err(LoadError::NotAScript(path.display().to_string()).into());
    }
    Ok(())
}

/// The scene at `path` as the RON format's types (unchecked), from any of the formats:
/// what `lumen convert` writes. A `.ray` file's unsupported features are reported on
/// standard error (or refused with `--strict`).
pub fn load_format(
    path: &Path,
    input: &InputArgs,
    frame: i64,
) -> Result<lumen_scene::format::Scene, CliError> {
    Ok(load_format_files(path, input, frame)?.0)
}

/// [`load_format`], with the scene files it read (the file itself and any `.ray` includes;
/// meshes are found from the scene by [`lumen_scene::mesh_paths`]).
fn load_format_files(
    path: &Path,
    input: &InputArgs,
    frame: i64,
) -> Result<(lumen_scene::format::Scene, Vec<std::path::PathBuf>), CliError> {
    let ext = extension(path);
    refuse_defines(path, input, ext.as_deref())?;
    match ext.as_deref() {
        Some("rhai") => {
            let params = lumen_script::Params::parse(&input.defines).map_err(LoadError::from)?;
            let scene = lumen_script::load(path, &params, frame).map_err(LoadError::from)?;
            Ok((scene, vec![path.to_path_buf()]))
        }
        Some("ray") => {
            let options = lumen_rayfile::Options {
                strict: input.strict,
            };
            let ray = lumen_rayfile::load(path, options).map_err(LoadError::from)?;
            if !input.quiet {
                for report in &ray.unsupported {
                    eprintln!("lumen: warning: {report}");
                }
            }
            Ok((ray.scene, ray.files))
        }
        _ => {
            // Validate first (within the size limit): its messages name lines and columns.
            lumen_scene::load(path)?;
            Ok((parse_ron(path)?, vec![path.to_path_buf()]))
        }
    }
}
