//! A scene as a loader gives it: the format's types, the checked scene and where it came from.

use std::path::PathBuf;
use std::sync::Arc;

use crate::{format, MeshCache, SceneDesc};

/// What loading a scene's files produced.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scene in the format's types, as the files say (what edits change and tools write).
    pub scene: format::Scene,
    /// The same scene, checked, with its meshes loaded.
    pub desc: SceneDesc,
    /// Every file the scene was read from (scene, includes, script, buffers, meshes), to watch.
    pub files: Vec<PathBuf>,
    /// The meshes the loader read through; edits check the scene through it too, so an
    /// unchanged mesh file is not read again.
    pub meshes: Arc<MeshCache>,
    /// What the reader approximated or skipped (`file:line:column: ...`), to report.
    pub warnings: Vec<String>,
}
