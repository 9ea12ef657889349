#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! lumen scenes: the RON scene format, its validation, OBJ meshes and the ECS world.
//!
//! A scene file (`docs/scene-format.md`) is read in three steps: [`format`](mod@format) mirrors the
//! file in serde types, validation checks every rule of the contract and loads the meshes
//! into a [`SceneDesc`], and [`SceneDesc::spawn`] turns that into a `bevy_ecs` `World`
//! of entities (objects and lights, see [`components`]) and resources (camera, ambient
//! light, background). [`load`] and [`parse`] do the first two steps; every rejected
//! scene gets a [`SceneError`] naming the file, the line and column, and the offending
//! object or field, such as
//! `scenes/x.ron:12:19: objects[2] (Sphere "ball"): radius must be > 0, got -1`.
//! No input makes loading panic, and every size is limited before it is allocated
//! ([`MAX_SCENE_BYTES`], [`obj::MAX_MESH_BYTES`], [`MAX_TRIANGLES`], [`MAX_IMAGE_SIZE`]).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::Path;

pub mod builder;
pub mod components;
mod desc;
mod error;
mod files;
pub mod format;
mod hash;
mod loaded;
mod locate;
mod meshes;
pub mod obj;
mod recentre;
pub mod sync;
mod validate;

pub use components::*;
pub use desc::{LightDesc, ObjectDesc, SceneDesc};
pub use error::{ErrorKind, Location, SceneError};
pub use hash::{content_hash, HashError};
pub use loaded::Loaded;
pub use meshes::MeshCache;
pub use sync::{SyncReport, SyncedScene};

/// Largest scene file [`load`] reads and [`parse`] accepts, in bytes (64 MiB).
pub const MAX_SCENE_BYTES: u64 = 64 << 20;

/// Largest image width and height, in pixels.
pub const MAX_IMAGE_SIZE: u32 = 16384;

/// Most triangles a scene may have, `Triangle` objects and mesh faces together (a mesh
/// used by several objects counts once per object).
pub const MAX_TRIANGLES: usize = 50_000_000;

/// Reads, checks and completes the scene file at `path`; meshes are found relative to
/// the file's folder.
pub fn load(path: &Path) -> Result<SceneDesc, SceneError> {
    let bytes = files::read_limited(path, MAX_SCENE_BYTES).map_err(|e| read_error(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let valid = bytes.get(..e.valid_up_to()).unwrap_or(&[]);
        let at = locate::location(&String::from_utf8_lossy(valid), valid.len());
        let message = "the file is not UTF-8 text";
        SceneError::new(ErrorKind::Syntax, path, Some(at), message)
    })?;
    parse(text, path)
}

/// Checks and completes the scene in `text`; `origin` names the file in messages, and
/// meshes are found relative to its folder.
pub fn parse(text: &str, origin: &Path) -> Result<SceneDesc, SceneError> {
    parse_with(text, origin, &MeshCache::new())
}

/// [`parse`], reading meshes through `meshes`: those unchanged since its last load are not
/// read again (for views that reload a scene after every save).
pub fn parse_with(text: &str, origin: &Path, meshes: &MeshCache) -> Result<SceneDesc, SceneError> {
    if text.len() as u64 > MAX_SCENE_BYTES {
        let message = format!(
            "the scene has {} bytes, more than the limit of {MAX_SCENE_BYTES}",
            text.len()
        );
        return Err(SceneError::new(ErrorKind::TooLarge, origin, None, message));
    }
    let scene = format::from_str(text).map_err(|e| syntax_error(text, origin, &e))?;
    validate::check(&scene, text, origin, meshes)
}

/// Checks and completes a scene built in memory (errors then carry no line numbers);
/// meshes are found relative to the folder of `origin`.
pub fn check(scene: &format::Scene, origin: &Path) -> Result<SceneDesc, SceneError> {
    check_with(scene, origin, &MeshCache::new())
}

/// [`check`], reading meshes through `meshes` (see [`parse_with`]).
pub fn check_with(
    scene: &format::Scene,
    origin: &Path,
    meshes: &MeshCache,
) -> Result<SceneDesc, SceneError> {
    validate::check(scene, "", origin, meshes)
}

/// The mesh files `scene` reads (paths relative to the folder of `origin`, as
/// [`check`] resolves them), each once, in file order.
pub fn mesh_paths(scene: &format::Scene, origin: &Path) -> Vec<std::path::PathBuf> {
    let base = origin.parent().unwrap_or(Path::new(""));
    let mut paths: Vec<std::path::PathBuf> = Vec::new();
    for object in &scene.objects {
        if let format::Object::Mesh {
            path, data: None, ..
        } = object
        {
            let full = base.join(path);
            if !paths.contains(&full) {
                paths.push(full);
            }
        }
    }
    paths
}

/// Writes `scene` as pretty RON to `path` (readable by [`load`]).
pub fn save(scene: &format::Scene, path: &Path) -> Result<(), SaveError> {
    let text = format::to_string(scene)?;
    std::fs::write(path, text).map_err(|source| SaveError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Why [`save`] failed.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    /// The scene could not be written as RON.
    #[error("cannot write the scene as RON: {0}")]
    Ron(#[from] ron::Error),
    /// The file could not be written.
    #[error("{}: cannot write the file: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
}

fn read_error(path: &Path, e: files::ReadError) -> SceneError {
    let kind = match e {
        files::ReadError::TooLarge { .. } => ErrorKind::TooLarge,
        _ => ErrorKind::Io,
    };
    SceneError::new(kind, path, None, e.to_string())
}

/// ron's error, with the path to the value it is in (`objects[2] (Sphere).center`).
fn syntax_error(text: &str, origin: &Path, e: &ron::error::SpannedError) -> SceneError {
    let at = Location {
        line: e.span.start.line,
        column: e.span.start.col,
    };
    let mut message = lowercase_first(&e.code.to_string());
    let context = locate::path_at(text, at);
    if !context.is_empty() {
        message = format!("{context}: {message}");
    }
    SceneError::new(ErrorKind::Syntax, origin, Some(at), message)
}

fn lowercase_first(s: &str) -> String {
    let mut chars = s.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}
