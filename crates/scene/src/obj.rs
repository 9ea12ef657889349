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

use std::path::{Path, PathBuf};

use lumen_geometry::{TriangleMesh, Vec3};

use crate::files::{read_limited, ReadError};

/// Largest OBJ file [`load`] reads, in bytes (1 GiB).
pub const MAX_MESH_BYTES: u64 = 1 << 30;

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
    let error = |line: Option<usize>, message: String| ObjError {
        path: origin.to_path_buf(),
        line,
        message,
    };
    if let Some(at) = bytes.iter().take(1 << 16).position(|&b| b == 0) {
        let message = format!("is a binary file, not OBJ text (a NUL byte at offset {at})");
        return Err(error(None, message));
    }
    let mut parser = Parser::new(max_triangles);
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        parser
            .line(line)
            .map_err(|message| error(Some(i + 1), message))?;
    }
    let mesh = parser.finish().map_err(|message| error(None, message))?;
    mesh.validate()
        .map_err(|e| error(None, format!("invalid mesh: {e}")))?;
    Ok(mesh)
}

/// No normal index for a corner.
const NONE: u32 = u32::MAX;

/// The state of a parse: what has been defined so far.
struct Parser {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: usize,
    /// Position indices of the triangles.
    triangles: Vec<[u32; 3]>,
    /// Normal indices of the triangles, while every corner so far had one.
    triangle_normals: Vec<[u32; 3]>,
    /// Whether every corner so far named a normal.
    all_normals: bool,
    /// Whether every corner so far named the normal with its position's index.
    same_indices: bool,
    max_triangles: usize,
    /// The corners of the current face (position, normal or [`NONE`]).
    corners: Vec<(u32, u32)>,
}

impl Parser {
    fn new(max_triangles: usize) -> Self {
        Parser {
            positions: Vec::new(),
            normals: Vec::new(),
            texcoords: 0,
            triangles: Vec::new(),
            triangle_normals: Vec::new(),
            all_normals: true,
            same_indices: true,
            max_triangles,
            corners: Vec::new(),
        }
    }

    fn line(&mut self, line: &[u8]) -> Result<(), String> {
        let mut words = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        match words.next() {
            Some(b"v") => self.vertex(words),
            Some(b"vn") => self.normal(words),
            Some(b"vt") => self.texcoord(words),
            Some(b"f" | b"l") => self.face(words),
            _ => Ok(()),
        }
    }

    fn vertex<'a>(&mut self, mut words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        let p = three_numbers(&mut words, "vertex")?;
        let extra = [words.next(), words.next(), words.next(), words.next()];
        let p = match extra {
            // x y z r g b: the colour is ignored.
            [None, ..] | [Some(_), Some(_), Some(_), None] => p,
            [Some(w), None, ..] => {
                let w = number(w, "w of the vertex")?;
                if w == 0.0 {
                    return Err("the vertex has w = 0".to_string());
                }
                p / w
            }
            _ => return Err("a vertex needs x y z, x y z w or x y z r g b".to_string()),
        };
        if !p.is_finite() {
            return Err(format!("the vertex {p} is not finite"));
        }
        push_limited(&mut self.positions, p, "vertices")
    }

    fn normal<'a>(&mut self, mut words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        let n = three_numbers(&mut words, "normal")?;
        if !n.is_finite() {
            return Err(format!("the normal {n} is not finite"));
        }
        push_limited(&mut self.normals, n, "normals")
    }

    fn texcoord<'a>(&mut self, mut words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        for _ in 0..2 {
            let word = words.next().ok_or("a texture coordinate needs u and v")?;
            number(word, "texture coordinate")?;
        }
        self.texcoords += 1;
        Ok(())
    }

    fn face<'a>(&mut self, words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        for word in words {
            // A face of n corners makes n - 2 triangles: stop a huge one early.
            if corners.len() > self.max_triangles.saturating_add(2) {
                return Err(format!(
                    "more than {} triangles, the limit",
                    self.max_triangles
                ));
            }
            corners.push(self.corner(word)?);
        }
        let result = self.add_fan(&corners);
        self.corners = corners;
        result
    }

    /// One `v`, `v/vt`, `v//vn` or `v/vt/vn` of a face.
    fn corner(&self, word: &[u8]) -> Result<(u32, u32), String> {
        let mut parts = word.split(|&b| b == b'/');
        if parts.clone().skip(3).any(|p| !p.is_empty()) {
            return Err(format!(
                "face vertex `{}` has more than three indices",
                show(word)
            ));
        }
        let v = parts.next().filter(|p| !p.is_empty());
        let v = v.ok_or_else(|| format!("face vertex `{}` has no position index", show(word)))?;
        let v = resolve(v, self.positions.len(), "vertex", "vertices")?;
        if let Some(vt) = parts.next().filter(|p| !p.is_empty()) {
            resolve(
                vt,
                self.texcoords,
                "texture coordinate",
                "texture coordinates",
            )?;
        }
        let vn = match parts.next().filter(|p| !p.is_empty()) {
            Some(vn) => resolve(vn, self.normals.len(), "normal", "normals")?,
            None => NONE,
        };
        Ok((v, vn))
    }

    fn add_fan(&mut self, corners: &[(u32, u32)]) -> Result<(), String> {
        let (first, rest) = match corners {
            [] => return Err("a face needs vertices".to_string()),
            [_] | [_, _] => return Ok(()), // points and lines are ignored
            [first, rest @ ..] => (*first, rest),
        };
        let new = rest.len() - 1;
        if self.triangles.len().saturating_add(new) > self.max_triangles {
            return Err(format!(
                "more than {} triangles, the limit",
                self.max_triangles
            ));
        }
        for pair in rest.windows(2) {
            if let [b, c] = pair {
                self.add_triangle([first, *b, *c]);
            }
        }
        Ok(())
    }

    fn add_triangle(&mut self, corners: [(u32, u32); 3]) {
        self.triangles.push(corners.map(|c| c.0));
        if !self.all_normals {
            return;
        }
        if corners.iter().any(|c| c.1 == NONE) {
            self.all_normals = false;
            self.triangle_normals = Vec::new();
            return;
        }
        self.same_indices &= corners.iter().all(|c| c.0 == c.1);
        self.triangle_normals.push(corners.map(|c| c.1));
    }

    fn finish(self) -> Result<TriangleMesh, String> {
        if self.triangles.is_empty() {
            return Err("the file has no faces with three or more vertices".to_string());
        }
        if !self.all_normals {
            return Ok(mesh(self.positions, None, self.triangles));
        }
        if self.same_indices && self.normals.len() == self.positions.len() {
            return Ok(mesh(self.positions, Some(self.normals), self.triangles));
        }
        Ok(self.split_vertices())
    }

    /// One vertex per distinct (position, normal) pair, as `tobj`'s `single_index` does.
    fn split_vertices(self) -> TriangleMesh {
        let mut split = Splitter::new(&self.positions, &self.normals);
        let indices = self
            .triangles
            .iter()
            .zip(&self.triangle_normals)
            .map(|(tri, normals)| [0, 1, 2].map(|k| split.vertex(tri[k], normals[k])))
            .collect();
        mesh(split.positions, Some(split.normals), indices)
    }
}

/// Builds the split vertices: the vertices made for one position form a short chain, so
/// finding a (position, normal) pair takes a few steps and no hashing.
struct Splitter<'a> {
    source_positions: &'a [Vec3],
    source_normals: &'a [Vec3],
    /// Per source position: the first vertex made for it, or [`NONE`].
    first: Vec<u32>,
    /// Per vertex: the next vertex with the same position, or [`NONE`].
    next: Vec<u32>,
    /// Per vertex: its source normal index.
    normal_index: Vec<u32>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
}

impl<'a> Splitter<'a> {
    /// Chains are searched this far; beyond, a pair may get a duplicate vertex (harmless),
    /// so that no file can make the split quadratic.
    const CHAIN: usize = 8;

    fn new(source_positions: &'a [Vec3], source_normals: &'a [Vec3]) -> Self {
        Splitter {
            source_positions,
            source_normals,
            first: vec![NONE; source_positions.len()],
            next: Vec::new(),
            normal_index: Vec::new(),
            positions: Vec::new(),
            normals: Vec::new(),
        }
    }

    /// The vertex for position `v` with normal `n`, made if it does not exist yet.
    fn vertex(&mut self, v: u32, n: u32) -> u32 {
        let mut at = self.first.get(v as usize).copied().unwrap_or(NONE);
        let mut last = NONE;
        for _ in 0..Self::CHAIN {
            if at == NONE {
                break;
            }
            if self.normal_index.get(at as usize) == Some(&n) {
                return at;
            }
            last = at;
            at = self.next.get(at as usize).copied().unwrap_or(NONE);
        }
        // Fewer vertices than corners, and corner counts fit in u32.
        let new = self.positions.len() as u32;
        let source = |list: &[Vec3], i: u32| list.get(i as usize).copied().unwrap_or(Vec3::ZERO);
        self.positions.push(source(self.source_positions, v));
        self.normals.push(source(self.source_normals, n));
        self.normal_index.push(n);
        self.next.push(NONE);
        if at == NONE {
            let link = match last {
                NONE => self.first.get_mut(v as usize),
                last => self.next.get_mut(last as usize),
            };
            if let Some(link) = link {
                *link = new;
            }
        }
        new
    }
}

fn mesh(positions: Vec<Vec3>, normals: Option<Vec<Vec3>>, indices: Vec<[u32; 3]>) -> TriangleMesh {
    TriangleMesh {
        positions,
        normals,
        indices,
    }
}

/// Pushes `value` unless the list already has as many entries as a `u32` index can name.
fn push_limited(list: &mut Vec<Vec3>, value: Vec3, what: &str) -> Result<(), String> {
    if list.len() >= NONE as usize {
        return Err(format!("more than {NONE} {what}"));
    }
    list.push(value);
    Ok(())
}

fn three_numbers<'a>(
    words: &mut impl Iterator<Item = &'a [u8]>,
    what: &str,
) -> Result<Vec3, String> {
    let mut xyz = [0.0f32; 3];
    for slot in &mut xyz {
        let word = words
            .next()
            .ok_or_else(|| format!("a {what} needs three numbers"))?;
        *slot = number(word, what)?;
    }
    Ok(Vec3::from_array(xyz))
}

fn number(word: &[u8], what: &str) -> Result<f32, String> {
    std::str::from_utf8(word)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("`{}` is not a number ({what})", show(word)))
}

/// The 0-based index an OBJ index (1-based, or negative counting back) refers to.
fn resolve(word: &[u8], defined: usize, what: &str, plural: &str) -> Result<u32, String> {
    let index = integer(word).ok_or_else(|| format!("`{}` is not a {what} index", show(word)))?;
    let resolved = match index {
        0 => {
            return Err(format!(
                "{what} index 0 is invalid (OBJ indices start at 1)"
            ))
        }
        i if i > 0 => i - 1,
        i => i64::try_from(defined).unwrap_or(i64::MAX).saturating_add(i),
    };
    match usize::try_from(resolved) {
        Ok(r) if r < defined => {
            u32::try_from(r).map_err(|_| format!("{what} index {index} is too large"))
        }
        _ => Err(format!(
            "{what} index {index} is out of range: {defined} {plural} defined before this line"
        )),
    }
}

/// A decimal integer with an optional sign and at most 18 digits (so it cannot overflow;
/// larger indices are out of range anyway).
fn integer(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, word),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut n: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        n = n * 10 + i64::from(d - b'0');
    }
    Some(if negative { -n } else { n })
}

/// A word of the file for a message, shortened and made printable.
fn show(word: &[u8]) -> String {
    let text = String::from_utf8_lossy(word);
    let mut shown: String = text.chars().take(40).collect();
    if text.chars().nth(40).is_some() {
        shown.push_str("...");
    }
    shown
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
