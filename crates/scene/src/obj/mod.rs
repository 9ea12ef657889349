//! Wavefront OBJ meshes into one [`TriangleMesh`].
//!
//! All objects and groups of a file are merged into one mesh; faces with more than three
//! vertices are split into a fan `(a, b, c), (a, c, d), ...` (`l` lines are read like
//! faces, as `tobj` does); point and two-vertex faces,
//! texture coordinates, vertex colours, materials (`mtllib`, `usemtl`) and every other
//! statement are ignored. Vertex normals are kept only if every vertex of every face
//! names one (`f a//na b//nb c//nc`), and are then used as written (interpolation
//! normalizes them).
//!
//! The accepted language is that of `tobj` with `triangulate`, `single_index`,
//! `ignore_points` and `ignore_lines` (the crate's tests check this file by file), with
//! stricter checks: an index must refer to a vertex defined on an earlier line (negative
//! indices count back from there), index 0 is an error, and every coordinate must be
//! finite. The parser is our own so that every problem comes with its line number, no
//! input can make it panic, and a million triangles load in a fraction of a second.
//!
//! Files over 1 MiB are parsed in parallel, in chunks of whole lines, with the
//! same result and the same first error as the line-by-line parse (see `read_chunks`).

mod count;
mod full;
mod lines;
mod merge;
mod parser;
mod plain;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use lumen_geometry::{TriangleMesh, Vec3};

use crate::files::{read_limited, ReadError};
use count::Counts;
use merge::read_chunks;
use parser::Parser;
#[cfg(test)]
use plain::short_decimal;

/// Largest OBJ file [`load`] reads, in bytes (1 GiB).
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// Size of the chunks larger files are parsed in, in bytes: big enough that the work per
/// chunk dwarfs rayon's overhead, small enough for an even share between threads.
/// Files up to this size are parsed line by line on one thread.
const CHUNK_BYTES: usize = 1 << 20;

/// Why an OBJ file was rejected: `path:line: problem`, or `path: problem`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}: {message}", Place(path, line))]
pub struct ObjError {
    /// The OBJ file.
    pub path: PathBuf,
    /// The line of the problem, from 1, when it is about one line.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// Reads the OBJ file at `path` (at most [`MAX_MESH_BYTES`]) with up to `max_triangles`
/// triangles.
pub fn load(path: &Path, max_triangles: usize) -> Result<TriangleMesh, ObjError> {
    // Only regular files are opened: opening a FIFO would block until someone writes to it,
    // and a device such as /dev/zero would be read up to the limit. (`stat` never blocks.)
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() && !meta.is_dir() {
            return Err(ObjError {
                path: path.to_path_buf(),
                line: None,
                message: "is not a regular file (a device, FIFO or socket)".to_string(),
            });
        }
    }
    let bytes = read_limited(path, MAX_MESH_BYTES).map_err(|e| ObjError {
        path: path.to_path_buf(),
        line: None,
        message: match e {
            ReadError::Directory => "is a directory, not an OBJ file".to_string(),
            other => other.to_string(),
        },
    })?;
    parse(&bytes, path, max_triangles)
}

/// Parses OBJ text with up to `max_triangles` triangles; `origin` names it in errors.
pub fn parse(bytes: &[u8], origin: &Path, max_triangles: usize) -> Result<TriangleMesh, ObjError> {
    let chunk_bytes = (bytes.len() > CHUNK_BYTES).then_some(CHUNK_BYTES);
    parse_in_chunks(bytes, origin, max_triangles, chunk_bytes)
}

/// [`parse`], in parallel chunks of about `chunk_bytes` (whole lines), or line by line
/// with `None`; the result is the same either way.
fn parse_in_chunks(
    bytes: &[u8],
    origin: &Path,
    max_triangles: usize,
    chunk_bytes: Option<usize>,
) -> Result<TriangleMesh, ObjError> {
    let error = |line: Option<usize>, message: String| ObjError {
        path: origin.to_path_buf(),
        line,
        message,
    };
    if let Some(at) = bytes.iter().take(1 << 16).position(|&b| b == 0) {
        let message = format!("is a binary file, not OBJ text (a NUL byte at offset {at})");
        return Err(error(None, message));
    }
    let parser = match chunk_bytes {
        Some(size) => read_chunks(bytes, max_triangles, size),
        None => read_lines(bytes, max_triangles),
    };
    let parser = parser.map_err(|(line, message)| error(Some(line), message))?;
    let mesh = parser.finish().map_err(|message| error(None, message))?;
    mesh.validate()
        .map_err(|e| error(None, format!("invalid mesh: {e}")))?;
    Ok(mesh)
}

/// No normal index for a corner.
const NONE: u32 = u32::MAX;

/// The first problem of a parse: its line (from 1) and what is wrong.
type LineError = (usize, String);

/// Parses the whole text line by line.
fn read_lines(bytes: &[u8], max_triangles: usize) -> Result<Parser, LineError> {
    let mut parser = Parser::new(max_triangles, Counts::default());
    parser.lines(bytes, 1)?;
    Ok(parser)
}

/// The mesh of these parts.
fn mesh(positions: Vec<Vec3>, normals: Option<Vec<Vec3>>, indices: Vec<[u32; 3]>) -> TriangleMesh {
    TriangleMesh {
        positions,
        normals,
        indices,
    }
}

/// `path` or `path:line`.
struct Place<'a>(&'a Path, &'a Option<usize>);

impl std::fmt::Display for Place<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.1 {
            Some(line) => write!(f, "{}:{line}", self.0.display()),
            None => write!(f, "{}", self.0.display()),
        }
    }
}
