//! The one error of loading, whatever the reader: each says `file:line:column: ...` where it
//! knows them, and gives them to callers that show them otherwise (the Python package).

use std::path::{Path, PathBuf};

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The scene is invalid (any kind: every reader's scene is checked by lumen-scene).
    #[error(transparent)]
    Scene(#[from] lumen_scene::SceneError),
    /// A script failed.
    #[error(transparent)]
    Script(#[from] lumen_script::ScriptError),
    /// A `.ray` file could not be read.
    #[error(transparent)]
    Ray(#[from] lumen_rayfile::RayError),
    /// A glTF file could not be read.
    #[error(transparent)]
    Gltf(#[from] lumen_gltf::GltfError),
    /// A file changed between its check and its read.
    #[error("{}: cannot read the file: it changed while it was read", .0.display())]
    Changed(PathBuf),
    /// A `-D` parameter is malformed.
    #[error("-D: {0}")]
    Param(#[from] lumen_script::ParamError),
    /// `-D` was given for a scene that is not a script.
    #[error("{}: -D parameters are for .rhai scripts only", .0.display())]
    NotAScript(PathBuf),
    /// `--camera` or `--light-scale` was given for a scene that is not glTF.
    #[error("{}: --camera and --light-scale are for glTF scenes (.glb, .gltf) only", .0.display())]
    NotGltf(PathBuf),
    /// `--light-scale` is negative or not finite.
    #[error("--light-scale must be a finite number >= 0, got {0}")]
    LightScale(f64),
    /// A file that validated did not parse the second time (it changed in between).
    #[error("{}: {source}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// The RON reader's error (boxed: it is large).
        source: Box<lumen_scene::format::SyntaxError>,
    },
}

impl LoadError {
    /// The file the problem is in, when there is one.
    pub fn file(&self) -> Option<&Path> {
        match self {
            LoadError::Scene(e) => Some(&e.file),
            LoadError::Script(e) => Some(&e.file),
            LoadError::Ray(e) => Some(&e.file),
            LoadError::Gltf(e) => Some(&e.file),
            LoadError::Changed(path) | LoadError::NotAScript(path) | LoadError::NotGltf(path) => {
                Some(path)
            }
            // (The RON reader's place is not given to callers, as before.)
            LoadError::Syntax { .. } | LoadError::Param(_) | LoadError::LightScale(_) => None,
        }
    }

    /// The line of the problem (1-based), when known.
    pub fn line(&self) -> Option<usize> {
        match self {
            LoadError::Scene(e) => e.location.map(|l| l.line),
            LoadError::Script(e) => e.line,
            LoadError::Ray(e) => e.line,
            _ => None,
        }
    }

    /// The column of the problem (1-based), when known.
    pub fn column(&self) -> Option<usize> {
        match self {
            LoadError::Scene(e) => e.location.map(|l| l.column),
            LoadError::Script(e) => e.column,
            LoadError::Ray(e) => e.column,
            _ => None,
        }
    }
}
