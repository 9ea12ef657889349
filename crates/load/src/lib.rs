#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! The extension chooses the reader; any other file is read as RON, which says what is wrong
//! with it if it is not. Every reader produces the format's types
//! ([`lumen_scene::format::Scene`]), and [`lumen_scene`] checks them, so validation stays in
//! one place. Warnings (features a reader approximated or skipped) are returned, not printed:
//! the caller decides how to report them.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use lumen_scene::format::Scene;
use lumen_scene::{Loaded, MeshCache, SceneDesc};

mod error;

pub use error::LoadError;

/// How to read a scene, beyond its path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Script parameters, `name=value` each (`-D` on the command line): constants in a
    /// `.rhai` script, refused for other kinds.
    pub defines: Vec<String>,
    /// The script's `frame` constant.
    pub frame: i64,
    /// Refuse features a reader would approximate or skip, instead of warning.
    pub strict: bool,
    /// The camera of a glTF scene, `NAME` or `INDEX` (`--camera`); default the first in node
    /// order. Refused for other kinds.
    pub camera: Option<String>,
    /// Multiplies a glTF scene's light scale `1/π` (`--light-scale`); default 1. Refused for
    /// other kinds.
    pub light_scale: Option<f64>,
}

/// The kinds of scene file, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The RON scene format (also any unknown extension).
    Ron,
    /// A Rhai script.
    Rhai,
    /// The course's `.ray` format.
    Ray,
    /// glTF 2.0: `.glb`, or `.gltf` with `.bin` files or `data:` URIs.
    Gltf,
}

impl Kind {
    /// The kind of the file at `path`, from its extension (case-insensitive).
    pub fn of(path: &Path) -> Kind {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("rhai") => Kind::Rhai,
            Some("ray") => Kind::Ray,
            Some("glb" | "gltf") => Kind::Gltf,
            _ => Kind::Ron,
        }
    }
}

/// Loads the scene at `path`: its format types, the checked scene, the files read and the
/// warnings.
pub fn load(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    load_with(path, options, &Arc::new(MeshCache::new()))
}

/// [`load`], reading meshes through `meshes`: those whose files are unchanged since its last
/// load are not read again (for views that reload after every save).
pub fn load_with(
    path: &Path,
    options: &LoadOptions,
    meshes: &Arc<MeshCache>,
) -> Result<Loaded, LoadError> {
    let (scene, desc, mut files, warnings) = match Kind::of(path) {
        Kind::Ron => {
            refuse_defines(path, options, Kind::Ron)?;
            // One read for both, so that a save in between cannot make them differ.
            let text = read_text(path)?;
            let desc = lumen_scene::parse_with(&text, path, meshes)?;
            let scene =
                lumen_scene::format::from_str(&text).map_err(|source| LoadError::Syntax {
                    file: path.to_path_buf(),
                    source: Box::new(source),
                })?;
            (scene, desc, vec![path.to_path_buf()], Vec::new())
        }
        _ => {
            let read = read_format(path, options)?;
            let desc = lumen_scene::check_with(&read.scene, path, meshes)?;
            (read.scene, desc, read.files, read.warnings)
        }
    };
    files.extend(lumen_scene::mesh_paths(&scene, path));
    Ok(Loaded {
        scene,
        desc,
        files,
        meshes: Arc::clone(meshes),
        warnings,
    })
}

/// Only the checked scene and the warnings: what a render needs (a RON file is parsed once).
pub fn load_desc(
    path: &Path,
    options: &LoadOptions,
) -> Result<(SceneDesc, Vec<String>), LoadError> {
    match Kind::of(path) {
        Kind::Ron => {
            refuse_defines(path, options, Kind::Ron)?;
            Ok((lumen_scene::load(path)?, Vec::new()))
        }
        _ => {
            let read = read_format(path, options)?;
            Ok((lumen_scene::check(&read.scene, path)?, read.warnings))
        }
    }
}

/// A scene in the format's types, unchecked, with the scene files read (the file itself and
/// any `.ray` includes; meshes are listed by [`lumen_scene::mesh_paths`]) and the warnings.
#[derive(Clone, Debug)]
pub struct FormatScene {
    /// The scene.
    pub scene: Scene,
    /// The scene files read.
    pub files: Vec<PathBuf>,
    /// What the reader approximated or skipped.
    pub warnings: Vec<String>,
}

/// The scene at `path` as the format's types, from any of the kinds: what `lumen convert`
/// writes. A RON file is validated first, so its errors name lines and columns.
pub fn load_format(path: &Path, options: &LoadOptions) -> Result<FormatScene, LoadError> {
    match Kind::of(path) {
        Kind::Ron => {
            refuse_defines(path, options, Kind::Ron)?;
            lumen_scene::load(path)?;
            let text = read_text(path)?;
            let scene =
                lumen_scene::format::from_str(&text).map_err(|source| LoadError::Syntax {
                    file: path.to_path_buf(),
                    source: Box::new(source),
                })?;
            Ok(FormatScene {
                scene,
                files: vec![path.to_path_buf()],
                warnings: Vec::new(),
            })
        }
        _ => read_format(path, options),
    }
}

/// A script or `.ray` file read into the format's types.
fn read_format(path: &Path, options: &LoadOptions) -> Result<FormatScene, LoadError> {
    let kind = Kind::of(path);
    refuse_defines(path, options, kind)?;
    match kind {
        Kind::Rhai => {
            let params = lumen_script::Params::parse(&options.defines)?;
            let scene = lumen_script::load(path, &params, options.frame)?;
            Ok(FormatScene {
                scene,
                files: vec![path.to_path_buf()],
                warnings: Vec::new(),
            })
        }
        Kind::Gltf => {
            let gltf_options = lumen_gltf::Options {
                camera: options
                    .camera
                    .as_deref()
                    .map(lumen_gltf::CameraChoice::parse),
                light_scale: options.light_scale.unwrap_or(1.0),
                strict: options.strict,
            };
            let gltf = lumen_gltf::load(path, &gltf_options)?;
            Ok(FormatScene {
                scene: gltf.scene,
                files: gltf.files,
                warnings: gltf.reports.iter().map(|r| r.to_string()).collect(),
            })
        }
        Kind::Ray => {
            let ray = lumen_rayfile::load(
                path,
                lumen_rayfile::Options {
                    strict: options.strict,
                },
            )?;
            Ok(FormatScene {
                scene: ray.scene,
                files: ray.files,
                warnings: ray.unsupported.iter().map(|u| u.to_string()).collect(),
            })
        }
        Kind::Ron => load_format(path, options),
    }
}

/// The text of a RON scene file, within the scene size limit (else [`lumen_scene::load`]'s
/// error, which says what is wrong).
fn read_text(path: &Path) -> Result<String, LoadError> {
    let small = std::fs::metadata(path).is_ok_and(|m| m.len() <= lumen_scene::MAX_SCENE_BYTES);
    let text = small
        .then(|| std::fs::read(path).ok())
        .flatten()
        .and_then(|bytes| String::from_utf8(bytes).ok());
    match text {
        Some(text) => Ok(text),
        None => Err(match lumen_scene::load(path) {
            Err(e) => LoadError::Scene(e),
            Ok(_) => LoadError::Changed(path.to_path_buf()),
        }),
    }
}

/// `-D` only means something to scripts, `--camera` and `--light-scale` to glTF files:
/// refuse them for any other file.
fn refuse_defines(path: &Path, options: &LoadOptions, kind: Kind) -> Result<(), LoadError> {
    if kind != Kind::Rhai && !options.defines.is_empty() {
        return Err(LoadError::NotAScript(path.to_path_buf()));
    }
    if kind != Kind::Gltf && (options.camera.is_some() || options.light_scale.is_some()) {
        return Err(LoadError::NotGltf(path.to_path_buf()));
    }
    if let Some(scale) = options.light_scale {
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(LoadError::LightScale(scale));
        }
    }
    Ok(())
}
