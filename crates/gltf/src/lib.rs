#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! glTF 2.0 in and out of lumen's scene format.
//!
//! [`load`] and [`from_slice`] read a `.glb`, a `.gltf` with `.bin` files or a `.gltf` with
//! `data:` URIs into a [`lumen_scene::format::Scene`] — the value a RON file is read into, so
//! [`lumen_scene::check`] validates it and [`lumen_scene::format::to_string`] saves it as RON —
//! plus a list of [`Report`]s: every approximation and every skipped feature, naming the file
//! and the glTF object. With [`Options::strict`] the first report is an error instead.
//! [`write()`] turns a lumen scene into glTF bytes (`.glb`, or `.gltf` with the buffer as a
//! `data:` URI). `docs/gltf.md` in the repository gives the mapping in full; in short:
//!
//! - **Geometry**: every triangle (lists, strips, fans; indexed or not) of every primitive of
//!   every node of the default scene, each `(mesh, primitive)` one shared
//!   [`MeshData`](lumen_scene::format::MeshData) placed by its nodes' world matrices; vertex
//!   normals where given. Points and lines are reported and skipped.
//! - **Camera**: the first camera in node order (depth first) or [`Options::camera`]; eye at
//!   the node's world origin looking along its −Z, +Y up, `fov_y = yfov`; the image
//!   `round(480 · aspectRatio)` x 480 (640x480 without an aspect ratio). None: one that frames
//!   the scene's bounds, with a report. Orthographic cameras are refused.
//! - **Lights** (`KHR_lights_punctual`): colour `color · intensity · s` with
//!   `s = light_scale / π`; directional and point lights exactly, spot cones fitted
//!   ([`spot_drop_off`]), `range` reported.
//! - **Materials**: `diffuse = ambient = baseColor · (1 − metallic)`, `emission =
//!   emissiveFactor · emissive_strength`, `k_trans = transmission`, unlit as pure emission,
//!   specular from metallic, roughness, IOR and `KHR_materials_specular`
//!   ([`specular_of`]).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::fmt;
use std::path::{Path, PathBuf};

use lumen_scene::format::Scene;

mod accessor;
mod camera;
mod container;
mod extras;
mod lights;
mod materials;
mod mesh;
mod reader;
mod writer;

pub use lights::spot_drop_off;
pub use materials::{roughness_of, specular_of};
pub use writer::{write, WriteError, WriteFormat, PLANE_EXTENT, SPHERE_SEGMENTS};

/// Largest asset read, in bytes: the `.glb` or `.gltf` file, and each buffer file (1 GiB, the
/// OBJ reader's limit).
pub const MAX_GLTF_BYTES: u64 = lumen_scene::obj::MAX_MESH_BYTES;

/// Largest JSON part of an asset, in bytes (the RON scene limit).
pub const MAX_JSON_BYTES: u64 = lumen_scene::MAX_SCENE_BYTES;

/// Which camera to use: a name (of the camera or of its node) or an index into `cameras`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraChoice {
    /// The camera, or the node placing it, of this name.
    Name(String),
    /// `cameras[i]` of the file.
    Index(usize),
}

impl CameraChoice {
    /// `"2"` is an index, anything else a name.
    pub fn parse(text: &str) -> CameraChoice {
        match text.parse() {
            Ok(i) => CameraChoice::Index(i),
            Err(_) => CameraChoice::Name(text.to_string()),
        }
    }
}

/// How to read a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The camera to use; default the first in node order.
    pub camera: Option<CameraChoice>,
    /// Multiplies the light scale `s = 1/π` (Blender's files, in watts × 683/4π, need a
    /// small one); default 1.
    pub light_scale: f64,
    /// Make the first report an error.
    pub strict: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            camera: None,
            light_scale: 1.0,
            strict: false,
        }
    }
}

/// A glTF asset read into lumen's format, with what was approximated or left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Gltf {
    /// The scene (not yet checked: see [`lumen_scene::check`]).
    pub scene: Scene,
    /// Every file read: the asset, then each buffer file (once each), for watchers.
    pub files: Vec<PathBuf>,
    /// The approximations and skipped features, in the order met.
    pub reports: Vec<Report>,
}

/// One approximation or skipped feature: `scene.glb: lights[2] "Spot": smooth cone ...`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// The asset.
    pub file: PathBuf,
    /// The glTF object, `materials[0] "Red"`.
    pub item: String,
    /// What was approximated or skipped, and what was done instead.
    pub message: String,
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}: {}",
            self.file.display(),
            self.item,
            self.message
        )
    }
}

/// What kind of problem a [`GltfError`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A file could not be read.
    Io,
    /// The GLB container or a buffer's URI is malformed.
    Container,
    /// The JSON is not glTF 2.0 (syntax, schema, references, required extensions).
    Json,
    /// Geometry data is malformed (bounds, indices, non-finite values).
    Data,
    /// Something lumen cannot render at all (an orthographic camera, an unknown camera).
    Unsupported,
    /// A size limit was exceeded.
    TooLarge,
    /// A report, refused under [`Options::strict`].
    Strict,
}

/// Why an asset could not be read: `file: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}: {message}", file.display())]
pub struct GltfError {
    /// What kind of problem.
    pub kind: ErrorKind,
    /// The file.
    pub file: PathBuf,
    /// What is wrong, naming the glTF object.
    pub message: String,
}

impl GltfError {
    pub(crate) fn new(kind: ErrorKind, file: &Path, message: impl Into<String>) -> GltfError {
        GltfError {
            kind,
            file: file.to_path_buf(),
            message: message.into(),
        }
    }
}

/// How messages name a glTF object: `nodes[3] "Lamp"`, or `nodes[3]` without a name.
pub(crate) fn item(array: &str, index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("{array}[{index}] {name:?}"),
        None => format!("{array}[{index}]"),
    }
}

/// Reads the asset at `path` (`.glb` or `.gltf`) and the buffer files it names.
pub fn load(path: &Path, options: &Options) -> Result<Gltf, GltfError> {
    let bytes = container::read_file(path, path)?;
    let base = path.parent().unwrap_or(Path::new(""));
    reader::read(&bytes, path, Some(base), options)
}

/// Reads an asset from memory; `origin` names it in messages. Buffers must be in the GLB's
/// BIN chunk or `data:` URIs (a file URI is an error: there is no folder to look in).
pub fn from_slice(bytes: &[u8], origin: &Path, options: &Options) -> Result<Gltf, GltfError> {
    if bytes.len() as u64 > MAX_GLTF_BYTES {
        let message = format!(
            "the asset has {} bytes, more than the limit of {MAX_GLTF_BYTES}",
            bytes.len()
        );
        return Err(GltfError::new(ErrorKind::TooLarge, origin, message));
    }
    reader::read(bytes, origin, None, options)
}
