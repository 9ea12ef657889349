//! The parallel parse and its merge: chunks parsed side by side from their counts, re-parsed
//! where the first problem may lie, and appended in order; then the finished mesh, with one
//! vertex per distinct (position, normal) pair where the file's indices differ.

use lumen_geometry::{TriangleMesh, Vec3};
use rayon::prelude::*;

use super::count::{count_lines, split_chunks, Counts};
use super::parser::Parser;
use super::{mesh, LineError, NONE};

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
pub(super) fn read_chunks(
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

/// Builds the split vertices: the vertices made for one position form a short chain, so
/// finding a (position, normal) pair takes a few steps and no hashing.
pub(super) struct Splitter<'a> {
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

impl Parser {
    /// Adds the parse of the next part of the file, as if its lines had been parsed here.
    pub(super) fn append(&mut self, mut part: Parser) {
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
    pub(super) fn materialize_normals(&mut self) {
        if self.all_normals && self.same_indices && self.triangle_normals.is_empty() {
            // Room for the rest of the part's triangles too, as `triangles` has.
            self.triangle_normals = Vec::with_capacity(self.triangles.capacity());
            self.triangle_normals.extend_from_slice(&self.triangles);
        }
    }

    /// The mesh of the whole file, once every line is parsed.
    pub(super) fn finish(self) -> Result<TriangleMesh, String> {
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
    pub(super) fn split_vertices(self) -> TriangleMesh {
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
