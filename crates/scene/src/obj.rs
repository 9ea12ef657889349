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

use std::path::{Path, PathBuf};

use lumen_geometry::{TriangleMesh, Vec3};
use rayon::prelude::*;

use crate::files::{read_limited, ReadError};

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

/// Parses the text in parallel chunks of whole lines, with the result and first error of
/// [`read_lines`].
///
/// What a line means depends on the lines before it only through how many vertices,
/// normals, texture coordinates and triangles they defined (every `v`, `vn` and `vt` line
/// defines one or is an error). So a cheap first pass counts the `v`, `vn` and `vt` lines
/// of every chunk, and then every chunk is parsed knowing what the chunks before it
/// define. Triangles are only known once those are parsed, so chunks are parsed as if
/// none came before; a chunk whose parse fails, or whose triangles overflow the limit
/// together with the earlier ones, is parsed again with the exact count, which finds the
/// first problem as the line-by-line parse does. Any other chunk's parse is exact: every
/// check it made passes (or fails) with the exact count too.
fn read_chunks(
    bytes: &[u8],
    max_triangles: usize,
    chunk_bytes: usize,
) -> Result<Parser, LineError> {
    let chunks = split_chunks(bytes, chunk_bytes);
    let counts: Vec<(usize, Counts, usize)> =
        chunks.par_iter().map(|chunk| count_lines(chunk)).collect();
    // The first line of each chunk and what the chunks before it define.
    let mut starts = Vec::with_capacity(chunks.len());
    let (mut line, mut before) = (1, Counts::default());
    for (lines, defined, _) in &counts {
        starts.push((line, before));
        line += lines;
        before = before.plus(defined);
    }
    // A chunk's arrays are sized from its counts (a face makes at least one triangle), so they
    // are not regrown, copied and faulted in again as they fill.
    let parse =
        |chunk: &[u8], line: usize, before: Counts, (_, defined, faces): &(_, Counts, _)| {
            let mut parser = Parser::new(max_triangles, before);
            parser.reserve(defined.positions, defined.normals, *faces);
            parser.lines(chunk, line).map(|()| parser)
        };
    let parsed: Vec<Result<Parser, LineError>> = chunks
        .par_iter()
        .zip(&starts)
        .zip(&counts)
        .map(|((chunk, &(line, before)), sizes)| {
            let before = Counts {
                triangles: 0,
                ..before
            };
            parse(chunk, line, before, sizes)
        })
        .collect();
    let mut merged = Parser::new(max_triangles, Counts::default());
    lumen_pages::reserve(&mut merged.positions, before.positions);
    lumen_pages::reserve(&mut merged.normals, before.normals);
    let triangles = parsed.iter().flatten().map(|p| p.triangles.len()).sum();
    lumen_pages::reserve(&mut merged.triangles, triangles);
    for (((chunk, &(line, before)), sizes), result) in
        chunks.iter().zip(&starts).zip(&counts).zip(parsed)
    {
        let triangles = merged.triangles.len();
        let part = match result {
            Ok(part) if triangles.saturating_add(part.triangles.len()) <= max_triangles => part,
            _ => parse(
                chunk,
                line,
                Counts {
                    triangles,
                    ..before
                },
                sizes,
            )?,
        };
        merged.append(part);
    }
    Ok(merged)
}

/// Splits the text at the first `\n` at or after every `chunk_bytes` bytes, dropping
/// those `\n`s: the lines of the chunks are the lines of the text.
fn split_chunks(bytes: &[u8], chunk_bytes: usize) -> Vec<&[u8]> {
    let mut chunks = Vec::new();
    let mut rest = bytes;
    loop {
        let probe = chunk_bytes.saturating_sub(1).min(rest.len());
        let end = rest
            .get(probe..)
            .and_then(|tail| tail.iter().position(|&b| b == b'\n'));
        match end.map(|end| rest.split_at(probe + end)) {
            Some((chunk, [_newline, tail @ ..])) => {
                chunks.push(chunk);
                rest = tail;
            }
            _ => {
                chunks.push(rest);
                return chunks;
            }
        }
    }
}

/// The number of lines of a chunk, of its `v`, `vn` and `vt` lines (as [`Parser::line`]
/// tells them apart) and of its `f` lines.
fn count_lines(chunk: &[u8]) -> (usize, Counts, usize) {
    let mut lines = 0;
    let mut counts = Counts::default();
    let mut faces = 0;
    for line in split_lines(chunk) {
        lines += 1;
        // The first word, read directly where the line starts with it and a space.
        let first = match plain_keyword(line) {
            Some((keyword, _)) => Some(keyword),
            None => words(line).next(),
        };
        match first {
            Some(b"v") => counts.positions += 1,
            Some(b"vn") => counts.normals += 1,
            Some(b"vt") => counts.texcoords += 1,
            Some(b"f") => faces += 1,
            _ => {}
        }
    }
    (lines, counts, faces)
}

/// The lines of `text` (split at every `\n`, as `text.split(|&b| b == b'\n')` does: a final
/// `\n` ends with an empty line), found with memchr.
fn split_lines(text: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut rest = Some(text);
    std::iter::from_fn(move || {
        let text = rest?;
        match memchr::memchr(b'\n', text) {
            Some(end) => {
                rest = text.get(end + 1..);
                text.get(..end)
            }
            None => rest.take(),
        }
    })
}

/// The words of a line.
fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
}

/// How many of each thing the lines before a part of the file define.
#[derive(Clone, Copy, Default)]
struct Counts {
    /// `v` lines.
    positions: usize,
    /// `vn` lines.
    normals: usize,
    /// `vt` lines.
    texcoords: usize,
    /// Triangles of faces.
    triangles: usize,
}

impl Counts {
    /// Both counts together.
    fn plus(self, other: &Counts) -> Counts {
        Counts {
            positions: self.positions + other.positions,
            normals: self.normals + other.normals,
            texcoords: self.texcoords + other.texcoords,
            triangles: self.triangles + other.triangles,
        }
    }
}

/// The state of a parse: what has been defined so far (in this part of the file, after
/// what `before` counts).
#[derive(Clone)]
struct Parser {
    /// What the lines before this part define (all zero for a whole file).
    before: Counts,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: usize,
    /// Position indices of the triangles.
    triangles: Vec<[u32; 3]>,
    /// Normal indices of the triangles, while every corner so far had one; empty while
    /// `same_indices` holds (they are then `triangles`: 12 bytes a triangle not written twice).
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
    /// A parse of the part of a file after what `before` counts.
    fn new(max_triangles: usize, before: Counts) -> Self {
        Parser {
            before,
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

    /// Makes room for this many positions, normals and triangles.
    fn reserve(&mut self, positions: usize, normals: usize, triangles: usize) {
        self.positions.reserve(positions);
        self.normals.reserve(normals);
        self.triangles.reserve(triangles);
    }

    /// Parses every line of `text`, the first of which is line `first` of the file.
    fn lines(&mut self, text: &[u8], first: usize) -> Result<(), LineError> {
        for (i, line) in split_lines(text).enumerate() {
            self.line(line).map_err(|message| (first + i, message))?;
        }
        Ok(())
    }

    /// Parses one line.
    #[inline]
    fn line(&mut self, line: &[u8]) -> Result<(), String> {
        if self.plain_line(line) {
            return Ok(());
        }
        self.any_line(line)
    }

    /// [`Parser::line`] of the lines mesh files are made of, in one scan and without splitting
    /// words: `v x y z`, `vn x y z` and `f` with corners [`Parser::scan_corner`] reads, words
    /// separated by spaces, tabs or a final `\r`, numbers that [`scan_decimal`] reads, within
    /// every limit. Returns false, having changed nothing, for anything else, which
    /// [`Parser::any_line`] reads with the full rules and messages; on what this accepts, both
    /// make the same change.
    #[inline(always)]
    fn plain_line(&mut self, line: &[u8]) -> bool {
        match plain_keyword(line) {
            Some((b"v", at)) => self.plain_vector(line, at, false),
            Some((b"vn", at)) => self.plain_vector(line, at, true),
            Some((_, at)) => self.plain_face(line, at),
            None => false,
        }
    }

    /// [`Parser::plain_line`] of a `v` (or with `normal`, a `vn`) line whose numbers start
    /// at `at`.
    #[inline(always)]
    fn plain_vector(&mut self, line: &[u8], mut at: usize, normal: bool) -> bool {
        let mut xyz = [0.0f32; 3];
        for x in &mut xyz {
            at = skip_separators(line, at);
            let Some((value, end)) = scan_decimal(line, at) else {
                return false;
            };
            if !ends_word(line, end) {
                return false;
            }
            *x = value;
            at = end;
        }
        let (list, before) = if normal {
            (&mut self.normals, self.before.normals)
        } else {
            (&mut self.positions, self.before.positions)
        };
        if skip_separators(line, at) != line.len() || is_full(list, before) {
            return false;
        }
        list.push(Vec3::from_array(xyz));
        true
    }

    /// [`Parser::plain_line`] of an `f` line.
    #[inline(always)]
    fn plain_face(&mut self, line: &[u8], mut at: usize) -> bool {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        let plain = loop {
            at = skip_separators(line, at);
            if at == line.len() {
                // `add_fan` checks the count and the limit before it changes anything.
                break self.add_fan(&corners).is_ok();
            }
            match self.scan_corner(line, at) {
                Some((corner, end)) if ends_word(line, end) => {
                    corners.push(corner);
                    at = end;
                }
                _ => break false,
            }
            if self.too_many_corners(corners.len()) {
                break false;
            }
        };
        self.corners = corners;
        plain
    }

    /// [`Parser::line`] of any line.
    #[inline(never)]
    fn any_line(&mut self, line: &[u8]) -> Result<(), String> {
        let mut words = words(line);
        match words.next() {
            Some(b"v") => self.vertex(words),
            Some(b"vn") => self.normal(words),
            Some(b"vt") => self.texcoord(words),
            Some(b"f" | b"l") => self.face(words),
            _ => Ok(()),
        }
    }

    /// A `v` line.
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
        push_limited(&mut self.positions, self.before.positions, p, "vertices")
    }

    /// A `vn` line.
    fn normal<'a>(&mut self, mut words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        let n = three_numbers(&mut words, "normal")?;
        if !n.is_finite() {
            return Err(format!("the normal {n} is not finite"));
        }
        push_limited(&mut self.normals, self.before.normals, n, "normals")
    }

    /// A `vt` line.
    fn texcoord<'a>(&mut self, mut words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        for _ in 0..2 {
            let word = words.next().ok_or("a texture coordinate needs u and v")?;
            number(word, "texture coordinate")?;
        }
        self.texcoords += 1;
        Ok(())
    }

    /// An `f` or `l` line.
    fn face<'a>(&mut self, words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        for word in words {
            if self.too_many_corners(corners.len()) {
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

    /// Whether a face of `n` corners so far is already past the triangle limit (it makes
    /// n - 2 triangles): a huge one is stopped early.
    #[inline(always)]
    fn too_many_corners(&self, n: usize) -> bool {
        n > self.max_triangles.saturating_add(2)
    }

    /// One `v`, `v/vt`, `v//vn` or `v/vt/vn` of a face.
    #[inline]
    fn corner(&self, word: &[u8]) -> Result<(u32, u32), String> {
        match self.scan_corner(word, 0) {
            Some((corner, end)) if end == word.len() => Ok(corner),
            _ => self.any_corner(word),
        }
    }

    /// The corner at `text[at..]` and where it ends, for the corners mesh files are made of:
    /// unsigned indices of at most 9 digits, all in range, in one of the four forms, read in
    /// one scan. None for anything else, which [`Parser::any_corner`] reads with the full
    /// rules and messages; on a word this reads to its end, both give the same corner.
    #[inline(always)]
    fn scan_corner(&self, text: &[u8], at: usize) -> Option<((u32, u32), usize)> {
        // An index of 1 to 9 digits at `text[at..]`, in 1..=defined: (0-based index, end).
        let index = |at: usize, defined: usize| -> Option<(u32, usize)> {
            let mut n: u64 = 0;
            let mut end = at;
            while let Some(&d) = text.get(end) {
                if !d.is_ascii_digit() {
                    break;
                }
                if end - at == 9 {
                    return None;
                }
                n = n * 10 + u64::from(d - b'0');
                end += 1;
            }
            let ok = end > at && n >= 1 && n <= defined as u64;
            ok.then(|| ((n - 1) as u32, end))
        };
        let b = &self.before;
        let (v, end) = index(at, b.positions + self.positions.len())?;
        if text.get(end) != Some(&b'/') {
            return Some(((v, NONE), end));
        }
        let vn_at = if text.get(end + 1) == Some(&b'/') {
            end + 2
        } else {
            let (_, end) = index(end + 1, b.texcoords + self.texcoords)?;
            if text.get(end) != Some(&b'/') {
                return Some(((v, NONE), end));
            }
            end + 1
        };
        let (vn, end) = index(vn_at, b.normals + self.normals.len())?;
        Some(((v, vn), end))
    }

    /// [`Parser::corner`] of any word.
    #[inline(never)]
    fn any_corner(&self, word: &[u8]) -> Result<(u32, u32), String> {
        // One pass over the `/`-separated parts: the first three, and whether a later one
        // is not empty.
        let mut first = [&word[..0]; 3];
        let mut count = 0;
        for part in word.split(|&b| b == b'/') {
            match first.get_mut(count) {
                Some(slot) => *slot = part,
                None if !part.is_empty() => {
                    return Err(format!(
                        "face vertex `{}` has more than three indices",
                        show(word)
                    ))
                }
                None => {}
            }
            count += 1;
        }
        let mut parts = first[..count.min(3)].iter().copied();
        let v = parts.next().filter(|p| !p.is_empty());
        let v = v.ok_or_else(|| format!("face vertex `{}` has no position index", show(word)))?;
        let v = resolve(
            v,
            self.before.positions + self.positions.len(),
            "vertex",
            "vertices",
        )?;
        if let Some(vt) = parts.next().filter(|p| !p.is_empty()) {
            resolve(
                vt,
                self.before.texcoords + self.texcoords,
                "texture coordinate",
                "texture coordinates",
            )?;
        }
        let vn = match parts.next().filter(|p| !p.is_empty()) {
            Some(vn) => resolve(
                vn,
                self.before.normals + self.normals.len(),
                "normal",
                "normals",
            )?,
            None => NONE,
        };
        Ok((v, vn))
    }

    /// The triangles of a face's fan, within the limit.
    fn add_fan(&mut self, corners: &[(u32, u32)]) -> Result<(), String> {
        let (first, rest) = match corners {
            [] => return Err("a face needs vertices".to_string()),
            [_] | [_, _] => return Ok(()), // points and lines are ignored
            [first, rest @ ..] => (*first, rest),
        };
        let new = rest.len() - 1;
        let before = self.before.triangles.saturating_add(self.triangles.len());
        if before.saturating_add(new) > self.max_triangles {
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

    /// One triangle, keeping its normal indices while every corner has one.
    fn add_triangle(&mut self, corners: [(u32, u32); 3]) {
        if self.all_normals {
            if corners.iter().any(|c| c.1 == NONE) {
                self.all_normals = false;
                self.triangle_normals = Vec::new();
            } else if !self.same_indices || corners.iter().any(|c| c.0 != c.1) {
                // The first differing face writes out the earlier ones' (implicit) indices.
                self.materialize_normals();
                self.same_indices = false;
                self.triangle_normals.push(corners.map(|c| c.1));
            }
        }
        self.triangles.push(corners.map(|c| c.0));
    }

    /// Adds the parse of the next part of the file, as if its lines had been parsed here.
    fn append(&mut self, mut part: Parser) {
        // `same_indices` matters only while every corner so far named a normal.
        if self.all_normals && part.all_normals {
            if !(self.same_indices && part.same_indices) {
                self.materialize_normals();
                part.materialize_normals();
                self.triangle_normals.append(&mut part.triangle_normals);
            }
            self.same_indices &= part.same_indices;
        } else {
            self.all_normals = false;
            self.triangle_normals = Vec::new();
        }
        // The two largest copies side by side.
        rayon::join(
            || {
                self.positions.append(&mut part.positions);
                self.normals.append(&mut part.normals);
            },
            || self.triangles.append(&mut part.triangles),
        );
        self.texcoords += part.texcoords;
    }

    /// Writes out `triangle_normals` when they are the position indices (kept implicit
    /// while `same_indices` holds, as in most files).
    fn materialize_normals(&mut self) {
        if self.all_normals && self.same_indices && self.triangle_normals.is_empty() {
            // Room for the rest of the part's triangles too, as `triangles` has.
            self.triangle_normals = Vec::with_capacity(self.triangles.capacity());
            self.triangle_normals.extend_from_slice(&self.triangles);
        }
    }

    /// The mesh of the whole file, once every line is parsed.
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
        let mut parser = self;
        parser.materialize_normals();
        Ok(parser.split_vertices())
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

    /// No split vertices yet.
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

/// The mesh of these parts.
fn mesh(positions: Vec<Vec3>, normals: Option<Vec<Vec3>>, indices: Vec<[u32; 3]>) -> TriangleMesh {
    TriangleMesh {
        positions,
        normals,
        indices,
    }
}

/// Pushes `value` unless the list (after `before` entries in earlier parts of the file)
/// already has as many entries as a `u32` index can name.
fn push_limited(
    list: &mut Vec<Vec3>,
    before: usize,
    value: Vec3,
    what: &str,
) -> Result<(), String> {
    if is_full(list, before) {
        return Err(format!("more than {NONE} {what}"));
    }
    list.push(value);
    Ok(())
}

/// Whether the list (after `before` entries in earlier parts of the file) has as many entries
/// as a `u32` index can name.
#[inline(always)]
fn is_full(list: &[Vec3], before: usize) -> bool {
    before + list.len() >= NONE as usize
}

/// The next three words as the numbers of a `what`.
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

/// A word as an `f32`, for a `what`.
fn number(word: &[u8], what: &str) -> Result<f32, String> {
    if let Some(x) = short_decimal(word) {
        return Ok(x);
    }
    std::str::from_utf8(word)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("`{}` is not a number ({what})", show(word)))
}

/// The powers of ten [`short_decimal`] divides by, all exact in f32.
const POW10: [f32; 8] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];

/// The value of a plain decimal `[+-]digits[.digits]` with at most 7 digits in all, or None
/// for anything else (left to the standard parser).
///
/// Exact, so the same bits as `str::parse`: the digits make an integer below 2^24 and the
/// power of ten is exact in f32, so the one division rounds correctly (Clinger's fast path,
/// which the standard parser takes for these words too). This is what mesh files are made of,
/// and it skips the UTF-8 check and the general parser's set-up, the larger part of reading a
/// `v` line.
#[inline]
fn short_decimal(word: &[u8]) -> Option<f32> {
    scan_decimal(word, 0).and_then(|(x, end)| (end == word.len()).then_some(x))
}

/// The [`short_decimal`] at `text[at..]` and where it ends (the first byte that is neither a
/// digit nor its first point).
#[inline(always)]
fn scan_decimal(text: &[u8], at: usize) -> Option<(f32, usize)> {
    let (negative, start) = match text.get(at) {
        Some(b'-') => (true, at + 1),
        Some(b'+') => (false, at + 1),
        _ => (false, at),
    };
    let mut mantissa: u32 = 0;
    let mut digits = 0;
    let mut fraction: Option<usize> = None;
    let mut end = start;
    while let Some(&b) = text.get(end) {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa * 10 + u32::from(b - b'0');
                digits += 1;
                if digits > 7 {
                    return None;
                }
                if let Some(f) = &mut fraction {
                    *f += 1;
                }
            }
            b'.' if fraction.is_none() => fraction = Some(0),
            _ => break,
        }
        end += 1;
    }
    if digits == 0 {
        return None;
    }
    // At most 7 digits: mantissa < 10^7 < 2^24, and at most 7 of them after the point.
    let value = mantissa as f32 / POW10[fraction.unwrap_or(0)];
    Some((if negative { -value } else { value }, end))
}

/// The first byte at or after `at` that is not a space, tab or `\r` (all ASCII whitespace,
/// so word boundaries as [`words`] finds them).
#[inline(always)]
fn skip_separators(line: &[u8], mut at: usize) -> usize {
    while line.get(at).is_some_and(is_separator) {
        at += 1;
    }
    at
}

/// A space, tab or `\r`: the word separators the one-scan path takes (all ASCII whitespace).
#[inline(always)]
fn is_separator(b: &u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r')
}

/// Whether a word read up to `end` ends there: the line ends, or a space, tab or `\r` follows.
#[inline(always)]
fn ends_word(line: &[u8], end: usize) -> bool {
    line.get(end).is_none_or(is_separator)
}

/// The keyword of a line that starts with `v`, `vn` or `f` and a space, and where its words
/// start; None for any other line (whose first word [`words`] finds).
#[inline(always)]
fn plain_keyword(line: &[u8]) -> Option<(&'static [u8], usize)> {
    match line {
        [b'v', b' ', ..] => Some((b"v", 1)),
        [b'v', b'n', b' ', ..] => Some((b"vn", 2)),
        [b'f', b' ', ..] => Some((b"f", 1)),
        _ => None,
    }
}

/// The 0-based index an OBJ index (1-based, or negative counting back) refers to.
#[inline]
fn resolve(word: &[u8], defined: usize, what: &str, plural: &str) -> Result<u32, String> {
    let index = integer(word);
    match index {
        // The usual case inline: a positive index in range.
        Some(i) if i > 0 && i.unsigned_abs() <= defined as u64 && i - 1 <= i64::from(u32::MAX) => {
            Ok((i - 1) as u32)
        }
        _ => resolve_other(word, index, defined, what, plural),
    }
}

/// [`resolve`] of every other word, `index` being its [`integer`]: the full rules and the
/// messages (a positive index in range gives the same result as the inline case).
#[cold]
#[inline(never)]
fn resolve_other(
    word: &[u8],
    index: Option<i64>,
    defined: usize,
    what: &str,
    plural: &str,
) -> Result<u32, String> {
    let index = index.ok_or_else(|| format!("`{}` is not a {what} index", show(word)))?;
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

/// Whether a number's word starts with `-`, and the word after its sign (`-` or `+`).
#[inline]
fn split_sign(word: &[u8]) -> (bool, &[u8]) {
    match word {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, word),
    }
}

/// A decimal integer with an optional sign and at most 18 digits (so it cannot overflow;
/// larger indices are out of range anyway).
#[inline]
fn integer(word: &[u8]) -> Option<i64> {
    let (negative, digits) = split_sign(word);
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

/// The chunked parse against the line-by-line one.
#[cfg(test)]
mod tests {
    /// Calls `f` with every word of 1 to `max_len` bytes over `alphabet`.
    fn every_word(alphabet: &[u8], max_len: u32, mut f: impl FnMut(&[u8])) {
        let mut word = Vec::new();
        for len in 1..=max_len {
            for mut code in 0..alphabet.len().pow(len) {
                word.clear();
                for _ in 0..len {
                    word.push(alphabet[code % alphabet.len()]);
                    code /= alphabet.len();
                }
                f(&word);
            }
        }
    }

    /// A xorshift64 generator: reproducible words and lines, not good randomness.
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// What a parse has made so far.
    fn made(p: &Parser) -> impl PartialEq + std::fmt::Debug {
        (
            (p.positions.clone(), p.normals.clone(), p.texcoords),
            (p.triangles.clone(), p.triangle_normals.clone()),
            (p.all_normals, p.same_indices),
        )
    }

    #[test]
    fn plain_lines_match_the_full_rules() {
        // Random lines over a mesh alphabet (with separators the fast path does not take, and
        // broken words), each read by a parse with some vertices, normals and texture
        // coordinates defined, by `line` and by `any_line` alone: the same result and the same
        // parse after it. Limits are tested with a parse at its triangle limit.
        let pieces: [&[u8]; 22] = [
            b"v", b"vn", b"f", b"vt", b"l", b" ", b" ", b"  ", b"\t", b"\r", b"\x0c", b"\x0b",
            b"1", b"2", b"12", b"0.5", b"-1.25", b"+3", b"1e3", b"/", b"//", b"x",
        ];
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let before = Counts {
            positions: 5,
            normals: 2,
            texcoords: 1,
            triangles: 0,
        };
        let mut start = Parser::new(1_000, before);
        start.positions = vec![Vec3::ONE; 9];
        start.normals = vec![Vec3::X; 12];
        start.texcoords = 2;
        let mut full = Parser::new(3, before);
        full.positions = vec![Vec3::ONE; 9];
        full.triangles = vec![[0, 1, 2]; 3];
        let (mut fast, mut answered) = (0, 0);
        let mut line = Vec::new();
        let numbers: [&[u8]; 8] = [
            b"0",
            b"1.5",
            b"-0.25",
            b"+2",
            b"1234567",
            b"12345678",
            b"1.",
            b".5",
        ];
        let corners: [&[u8]; 10] = [
            b"1", b"9", b"14", b"15", b"2/1", b"3/3", b"4//1", b"5/2/12", b"6//13", b"7/1/",
        ];
        let seps: [&[u8]; 4] = [b" ", b"  ", b"\t", b" \r"];
        let mut pick = |list: &[&'static [u8]]| list[(next() % list.len() as u64) as usize];
        for _ in 0..100_000 {
            line.clear();
            match pick(&[b"junk", b"vector", b"face"]) {
                b"vector" => {
                    line.extend_from_slice(pick(&[b"v", b"vn"]));
                    for _ in 0..3 + (pick(&[b"", b"", b"", b"x"]).len()) {
                        line.extend_from_slice(pick(&seps));
                        line.extend_from_slice(pick(&numbers));
                    }
                }
                b"face" => {
                    line.push(b'f');
                    for _ in 0..pick(&[b"", b"x", b"xx", b"xxx", b"xxxx", b"xxxxx"]).len() {
                        line.extend_from_slice(pick(&seps));
                        line.extend_from_slice(pick(&corners));
                    }
                }
                _ => {
                    // Mostly well-formed starts, so that the fast path is tried.
                    line.extend_from_slice(pick(&[b"v ", b"vn ", b"f ", b""]));
                    for _ in 0..pick(&[b"", b"x", b"xx", b"xxx", b"xxxx", b"xxxxxxxx"]).len() {
                        line.extend_from_slice(pick(&pieces));
                        line.extend_from_slice(pick(&[b" ", b""]));
                    }
                }
            }
            if pick(&[b"", b"", b"", b"\r"]) == b"\r" {
                line.push(b'\r');
            }
            for base in [&start, &full] {
                let (mut a, mut b) = (base.clone(), base.clone());
                let took = a.clone().plain_line(&line);
                let (ra, rb) = (a.line(&line), b.any_line(&line));
                let shown = String::from_utf8_lossy(&line);
                assert_eq!(ra, rb, "{shown:?}");
                assert_eq!(made(&a), made(&b), "{shown:?}");
                fast += took as u32;
                answered += ra.is_ok() as u32;
            }
        }
        // Both paths are exercised, and the fast one on a good part of the lines.
        assert!(
            fast > 30_000 && answered > fast + 10_000,
            "{fast} {answered}"
        );
        // And the lines of a mesh file are taken.
        let mut p = start.clone();
        for l in [
            &b"v 1 2 3"[..],
            b"vn -0.5 0 1\r",
            b"f 1 2 3",
            b"f 1//1 2//2 3//3 4//4",
            b"f 1/1/1\t 2/2/2 3/1/3 ",
        ] {
            assert!(p.plain_line(l), "{}", String::from_utf8_lossy(l));
        }
        assert_eq!(p.triangles.len(), 4);
    }

    #[test]
    fn scan_corner_matches_the_full_rules() {
        // Every word of up to 6 characters over a small alphabet, against a parse that defined
        // 12 positions, 3 texture coordinates and no normals or 5 (in this part and before
        // it): wherever the fast path answers, the full rules give the same corner.
        let alphabet = b"0129/-+ x";
        for (normals_before, normals_here) in [(0, 0), (3, 2)] {
            let before = Counts {
                positions: 10,
                normals: normals_before,
                texcoords: 1,
                triangles: 0,
            };
            let mut p = Parser::new(100, before);
            p.positions = vec![Vec3::ZERO; 2];
            p.normals = vec![Vec3::ZERO; normals_here];
            p.texcoords = 2;
            let plain = |w: &[u8]| {
                p.scan_corner(w, 0)
                    .and_then(|(c, end)| (end == w.len()).then_some(c))
            };
            let mut answered = 0;
            every_word(alphabet, 6, |word| {
                if let Some(corner) = plain(word) {
                    let full = p.any_corner(word);
                    assert_eq!(Ok(corner), full, "{:?}", String::from_utf8_lossy(word));
                    answered += 1;
                }
            });
            assert!(answered > 100, "{answered}");
            // The usual forms are answered (0-based indices out); a normal index with no
            // normals defined is left to the full rules, which report it.
            let vn = |n: u32| if normals_here > 0 { Some(n) } else { None };
            let usual = [
                ("12", Some((11, NONE))),
                ("2/3", Some((1, NONE))),
                ("9//5", vn(4).map(|n| (8, n))),
                ("10/1/5", vn(4).map(|n| (9, n))),
            ];
            for (w, expected) in usual {
                assert_eq!(plain(w.as_bytes()), expected, "{w}");
            }
            // Beyond 9 digits the full rules decide (and nothing overflows).
            for w in [
                "1234567890",
                "00000000001",
                "99999999999999999999999",
                "1/1/12345678901",
            ] {
                assert_eq!(plain(w.as_bytes()), None, "{w}");
            }
        }
    }

    /// The fast path gives the standard parser's bits wherever it answers, and answers for
    /// the plain decimals meshes are written with: every word of up to 4 characters over
    /// `0-9 . - +`, and 200,000 seeded random decimals of up to 9 digits.
    #[test]
    fn short_decimal_matches_std_parse() {
        let check = |w: &[u8]| {
            let std = std::str::from_utf8(w)
                .ok()
                .and_then(|s| s.parse::<f32>().ok());
            match super::short_decimal(w) {
                Some(x) => {
                    let std = std.unwrap_or_else(|| panic!("std rejects {w:?}"));
                    assert_eq!(
                        x.to_bits(),
                        std.to_bits(),
                        "{:?}",
                        String::from_utf8_lossy(w)
                    );
                    true
                }
                None => false,
            }
        };
        let alphabet = b"0123456789.-+";
        let mut answered = 0;
        every_word(alphabet, 4, |word| answered += check(word) as u32);
        let mut word = Vec::new();
        assert!(answered > 10_000, "{answered}");
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut fast = 0;
        for _ in 0..200_000 {
            let r = next();
            let digits = 1 + (r % 9) as usize;
            let point = (r >> 8) as usize % (digits + 2);
            word.clear();
            if r >> 20 & 1 == 1 {
                word.push(b'-');
            }
            for k in 0..digits {
                if k == point {
                    word.push(b'.');
                }
                word.push(b'0' + (next() % 10) as u8);
            }
            fast += check(&word) as u32;
        }
        // Words of at most 7 digits (7 of the 9 lengths) take the fast path.
        assert!(fast > 140_000, "{fast}");
    }

    use super::*;

    /// Parses `text` line by line and in chunks of every size `sizes` gives, and checks
    /// that every chunked parse gives the same mesh or the same error.
    fn check_chunked(text: &[u8], max_triangles: usize, sizes: impl Iterator<Item = usize>) {
        let origin = Path::new("m.obj");
        let lines = parse_in_chunks(text, origin, max_triangles, None);
        for size in sizes {
            let chunked = parse_in_chunks(text, origin, max_triangles, Some(size));
            assert_eq!(
                chunked,
                lines,
                "chunks of {size} bytes of\n{}",
                String::from_utf8_lossy(text)
            );
        }
    }

    /// Every chunk size from 1 byte to the whole text.
    fn every_size(text: &str, max_triangles: usize) -> Result<TriangleMesh, ObjError> {
        check_chunked(text.as_bytes(), max_triangles, 0..=text.len() + 1);
        parse_in_chunks(text.as_bytes(), Path::new("m.obj"), max_triangles, None)
    }

    /// Small texts, accepted and rejected, in chunks of every size.
    #[test]
    fn chunks_read_what_lines_read() {
        let accepted = [
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            // Negative indices, quads, comments, no newline at the end.
            "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n# two\nv 0 0 1\nf 1 -1 2",
            // Normals on every corner, with the positions' indices and not.
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nvn 1 0 0\nf 1//1 2//2 3//3\nf 1//3 3//2 2//1\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nvn 1 0 0\nf 1//1 2//2 3//3\nf -3//-1 -1//-2 -2//-3\n",
            // Normals on some corners only, texture coordinates, CRLF line ends.
            "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nvn 0 0 1\r\nf 1/1/1 2/1/1 3/1/1\r\nf 1 2/1 3//1\r\n",
            "v 0 0 0\r\nvn 0 0 1\r\nv 1 0 0\r\nv 0 1 0\r\nf 1//1 2 3//1\r\nv 1 1 0\r\nf 2//1 4//1 3//1",
            // Colours, w, lines, points and other statements.
            "o a\nv 0 0 0 1 0 0\nv 2 0 0 2\ng b\nv 0 1 0\nusemtl m\nl 1 2\nf 1\nf 1 2 3\n\n\n",
        ];
        for text in accepted {
            assert!(every_size(text, 100).is_ok(), "{text}");
        }
        let rejected = [
            // An error on the first, a middle and the last line.
            "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 3/4/5/6",
            // Indices to later vertices, normals and texture coordinates; index 0.
            "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\nvn 0 0 1\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\nvt 0 0\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\nv 1 1 0\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 0 1 2\n",
            // Within one line: the first failing corner, and its parts in order.
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 9 x\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/9/x 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2/1/x 3\nf 9 1 2\n",
            // No faces.
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
            "",
            "\n",
        ];
        for text in rejected {
            assert!(every_size(text, 100).is_err(), "{text}");
        }
        // Too many triangles: in one quad, over several faces, in a huge face.
        let many =
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 4\nf 1 2 3\nf 1 2 3 4 1 2 3 4\n";
        for max in 0..8 {
            let _ = every_size(many, max);
        }
        let late = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nf 1 2 3\nf 1 2 x\n";
        assert!(every_size(late, 1).is_err());
    }

    /// Every OBJ file of the repository and the fuzz corpus, in chunks of many sizes.
    #[test]
    fn chunks_read_the_shipped_files_as_lines_do() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut files = Vec::new();
        let mut folders = vec![
            root.join("scenes"),
            root.join("tests"),
            root.join("fuzz/corpus/obj"),
        ];
        while let Some(folder) = folders.pop() {
            let Ok(entries) = std::fs::read_dir(&folder) else {
                continue;
            };
            for entry in entries.flatten() {
                let path = entry.path();
                if path.is_dir() {
                    folders.push(path);
                } else if path.extension().is_some_and(|e| e == "obj")
                    || path.starts_with(root.join("fuzz/corpus/obj"))
                {
                    files.push(path);
                }
            }
        }
        assert!(files.len() > 10, "found {files:?}");
        for path in files {
            let text = std::fs::read(&path).unwrap_or_default();
            let len = text.len();
            let sizes = (1..64).chain([100, 1000, 10_000, len / 3, len / 2, len]);
            check_chunked(&text, 100_000, sizes.clone());
            check_chunked(&text, 10, sizes);
        }
    }

    /// Checks and times the parse of a large file: `cargo test --release -p lumen-scene -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore]
    fn time_a_large_file() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bench/blob_n289_s12345.obj");
        let Ok(bytes) = std::fs::read(&path) else {
            return;
        };
        let lines = parse_in_chunks(&bytes, &path, 10_000_000, None);
        assert!(lines.is_ok());
        assert!(parse_in_chunks(&bytes, &path, 10_000_000, Some(CHUNK_BYTES)) == lines);
        for chunk_bytes in [None, Some(CHUNK_BYTES)] {
            let mut times = Vec::new();
            for _ in 0..5 {
                let start = std::time::Instant::now();
                let mesh = parse_in_chunks(&bytes, &path, 10_000_000, chunk_bytes);
                times.push(start.elapsed());
                assert!(mesh.is_ok());
            }
            times.sort();
            println!("{chunk_bytes:?}: median {:?} of {times:?}", times[2]);
        }
    }
}
