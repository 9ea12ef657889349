//! The counting pass of the parallel parse: the text split into chunks of whole lines, and
//! how many `v`, `vn`, `vt` and `f` lines each chunk has (what a chunk's parse needs to know
//! of the chunks before it).

use super::lines::{plain_keyword, split_lines, words};

/// Splits the text at the first `\n` at or after every `chunk_bytes` bytes, dropping
/// those `\n`s: the lines of the chunks are the lines of the text.
pub(super) fn split_chunks(bytes: &[u8], chunk_bytes: usize) -> Vec<&[u8]> {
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
pub(super) fn count_lines(chunk: &[u8]) -> (usize, Counts, usize) {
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

/// How many of each thing the lines before a part of the file define.
#[derive(Clone, Copy, Default)]
pub(super) struct Counts {
    /// `v` lines.
    pub(super) positions: usize,
    /// `vn` lines.
    pub(super) normals: usize,
    /// `vt` lines.
    pub(super) texcoords: usize,
    /// Triangles of faces.
    pub(super) triangles: usize,
}

impl Counts {
    /// Both counts together.
    pub(super) fn plus(self, other: &Counts) -> Counts {
        Counts {
            positions: self.positions + other.positions,
            normals: self.normals + other.normals,
            texcoords: self.texcoords + other.texcoords,
            triangles: self.triangles + other.triangles,
        }
    }
}
