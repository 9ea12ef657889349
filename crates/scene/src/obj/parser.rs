//! The state of a parse and what every line kind adds to it: faces as fans of triangles,
//! within the triangle and index limits.

use lumen_geometry::Vec3;

use super::count::Counts;
use super::lines::split_lines;
use super::{LineError, NONE};

/// The state of a parse: what has been defined so far (in this part of the file, after
/// what `before` counts).
#[derive(Clone)]
pub(super) struct Parser {
    /// What the lines before this part define (all zero for a whole file).
    pub(super) before: Counts,
    pub(super) positions: Vec<Vec3>,
    pub(super) normals: Vec<Vec3>,
    pub(super) texcoords: usize,
    /// Position indices of the triangles.
    pub(super) triangles: Vec<[u32; 3]>,
    /// Normal indices of the triangles, while every corner so far had one; empty while
    /// `same_indices` holds (they are then `triangles`: 12 bytes a triangle not written twice).
    pub(super) triangle_normals: Vec<[u32; 3]>,
    /// Whether every corner so far named a normal.
    pub(super) all_normals: bool,
    /// Whether every corner so far named the normal with its position's index.
    pub(super) same_indices: bool,
    pub(super) max_triangles: usize,
    /// The corners of the current face (position, normal or [`NONE`]).
    pub(super) corners: Vec<(u32, u32)>,
}

/// Pushes `value` unless the list (after `before` entries in earlier parts of the file)
/// already has as many entries as a `u32` index can name.
pub(super) fn push_limited(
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
pub(super) fn is_full(list: &[Vec3], before: usize) -> bool {
    before + list.len() >= NONE as usize
}

impl Parser {
    /// A parse of the part of a file after what `before` counts.
    pub(super) fn new(max_triangles: usize, before: Counts) -> Self {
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
    pub(super) fn reserve(&mut self, positions: usize, normals: usize, triangles: usize) {
        self.positions.reserve(positions);
        self.normals.reserve(normals);
        self.triangles.reserve(triangles);
    }

    /// Parses every line of `text`, the first of which is line `first` of the file.
    pub(super) fn lines(&mut self, text: &[u8], first: usize) -> Result<(), LineError> {
        for (i, line) in split_lines(text).enumerate() {
            self.line(line).map_err(|message| (first + i, message))?;
        }
        Ok(())
    }

    /// Parses one line.
    #[inline]
    pub(super) fn line(&mut self, line: &[u8]) -> Result<(), String> {
        if self.plain_line(line) {
            return Ok(());
        }
        self.any_line(line)
    }

    /// Whether a face of `n` corners so far is already past the triangle limit (it makes
    /// n - 2 triangles): a huge one is stopped early.
    #[inline(always)]
    pub(super) fn too_many_corners(&self, n: usize) -> bool {
        n > self.max_triangles.saturating_add(2)
    }

    /// The triangles of a face's fan, within the limit.
    pub(super) fn add_fan(&mut self, corners: &[(u32, u32)]) -> Result<(), String> {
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
    pub(super) fn add_triangle(&mut self, corners: [(u32, u32); 3]) {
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
}
