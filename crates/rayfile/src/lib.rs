#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! The course's `.ray` scene format, read into lumen's scene format.
//!
//! [`load`] and [`parse`] turn a `.ray` file (both the `HMCCS155FALL2002` and
//! `HMCCS155FALL2005` versions) into a [`lumen_scene::format::Scene`] — the value a RON file
//! is read into, so [`lumen_scene::check`] validates it and [`lumen_scene::format::to_string`]
//! saves it as RON — plus a list of [`Unsupported`] reports: what the file uses that lies
//! outside lumen's model (textures, bump maps, refraction, boxes, cones, cylinders, tori,
//! unknown directives). The rest still converts; with [`Options::strict`] the first report
//! is an error instead. Every error names the file, line and column.
//!
//! The format, directive by directive (numbers are whitespace-separated; `//` and `/* */`
//! are comments; the flags before `--` are optional where the course's files omit them):
//!
//! | directive | numbers | becomes |
//! |---|---|---|
//! | `#version HMCCS155FALL2002` / `...FALL2005` | | must come first |
//! | `#camera` | position, facing, up, half height angle | `eye`, `look_at = eye + facing`, `up`, `fov_y = 2 · angle`; 640x480 |
//! | `#background` / `#ambient` | r g b | `background` / `ambient` |
//! | `#light_dir -n N --` | colour, direction | `Directional` |
//! | `#light_point -n N --` | colour, position, ca la ga | `Point` (negative coefficients read as 0, all 0 as `(1, 0, 0)`) |
//! | `#light_spot -n N --` | colour, position, direction, ca la ga, cutoff, drop-off | `Spot` |
//! | `#material -n N --` | ambient, diffuse, specular, emissive, kspec, ktrans, refraction index | a material (`k_spec` clamped to 0..1, `k_trans` to 0..1; refraction reported) |
//! | `#sphere -n N -m M --` | centre, radius | `Sphere` |
//! | `#triangle -n N -m M --` | three vertices (with `-t`, each followed by a texture coordinate) | `Triangle` |
//! | `#group_begin -n N --` ... `#group_end` | 2002: 16 numbers, a 4x4 matrix row by row | nested transforms |
//! | `#translate x y z`, `#rotate deg ax ay az`, `#scale sx sy sz` | | 2005: multiply the group's matrix on the right, in order |
//! | `#rayfile_include -n N -f FILE` | | FILE (relative to the including file) under the current transform |
//! | `#rayfile_end` | | the rest of the file is ignored |
//!
//! Objects are placed by the product of the enclosing groups' matrices: triangles (and
//! spheres under a rotation, translation and uniform scale) are transformed here; a sphere
//! under any other affine map keeps a `matrix` and renders as an ellipsoid.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::DAffine3;
use lumen_scene::format::Scene;

mod directive;
mod groups;
mod lex;
mod objects;
mod reader;
mod vectors;

use lex::Token;
use reader::Reader;

/// Largest `.ray` file read, in bytes (64 MiB).
pub const MAX_RAY_BYTES: u64 = 64 << 20;

/// Deepest nesting of `#rayfile_include`.
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Deepest nesting of groups.
pub const MAX_GROUP_DEPTH: usize = 1000;

/// The image size `.ray` scenes get (the format has none).
pub const DEFAULT_SIZE: (u32, u32) = (640, 480);

/// How to read a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Make the first unsupported feature an error instead of a report.
    pub strict: bool,
}

/// A `.ray` file read into lumen's format, with what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct RayScene {
    /// The scene (not yet checked: see [`lumen_scene::check`]).
    pub scene: Scene,
    /// The features outside lumen's model, one report per object or material.
    pub unsupported: Vec<Unsupported>,
    /// Every file read: the scene file, then each `#rayfile_include` in reading order (once
    /// each), for watchers.
    pub files: Vec<PathBuf>,
}

/// One feature outside lumen's model: `file:line:col: #box "b": boxes are ... (skipped)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unsupported {
    /// The file it is in.
    pub file: PathBuf,
    /// Line of the directive or flag.
    pub line: usize,
    /// Column of the directive or flag.
    pub column: usize,
    /// The directive and name it belongs to, `#sphere "ball"`.
    pub item: String,
    /// What is not supported and what was done instead.
    pub feature: String,
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.item,
            self.feature
        )
    }
}

/// Why a file could not be read: `file:line:col: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct RayError {
    /// The file.
    pub file: PathBuf,
    /// Line, when known.
    pub line: Option<usize>,
    /// Column, when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for RayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let (Some(line), Some(column)) = (self.line, self.column) {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Reads the file at `path` and every file it includes.
pub fn load(path: &Path, options: Options) -> Result<RayScene, RayError> {
    let text = read(path, None)?;
    let mut reader = Reader::new(options);
    reader.stack.push(identity_of(path));
    reader.file(&text, path, DAffine3::IDENTITY)?;
    reader.finish(path)
}

/// Reads `.ray` text; `origin` names it in messages, and includes are found relative to
/// its folder.
pub fn parse(text: &str, origin: &Path, options: Options) -> Result<RayScene, RayError> {
    let mut reader = Reader::new(options);
    reader.stack.push(identity_of(origin));
    reader.file(text, origin, DAffine3::IDENTITY)?;
    reader.finish(origin)
}

fn identity_of(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

fn read(path: &Path, at: Option<(&Path, &Token)>) -> Result<String, RayError> {
    let fail = |message: String| match at {
        Some((file, t)) => error(file, t, message),
        None => RayError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            message,
        },
    };
    let shown = path.display();
    // Look before opening: opening a FIFO blocks, and a device never ends.
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if meta.is_dir() {
        return Err(fail(format!("{shown} is a directory, not a file")));
    }
    if !meta.is_file() {
        return Err(fail(format!("{shown} is not a regular file")));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_RAY_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read {shown}: {e}")))?;
    if bytes.len() as u64 > MAX_RAY_BYTES {
        return Err(fail(format!(
            "{shown} is larger than the limit of {MAX_RAY_BYTES} bytes"
        )));
    }
    String::from_utf8(bytes).map_err(|_| fail(format!("{shown} is not UTF-8 text")))
}

fn error(file: &Path, t: &Token, message: impl Into<String>) -> RayError {
    RayError {
        file: file.to_path_buf(),
        line: Some(t.line),
        column: Some(t.column),
        message: message.into(),
    }
}
