//! The line scanner: the fast paths for the lines mesh files are made of (`v`, `vn`, `f`
//! with plain numbers and indices), read in one scan without splitting words. On what they
//! accept they make the same change as the full rules; anything else is left to those.

use lumen_geometry::Vec3;

use super::lines::plain_keyword;
use super::parser::{is_full, Parser};
use super::NONE;

/// The powers of ten [`short_decimal`] divides by, all exact in f32.
pub(super) const POW10: [f32; 8] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];

/// The value of a plain decimal `[+-]digits[.digits]` with at most 7 digits in all, or None
/// for anything else (left to the standard parser).
///
/// Exact, so the same bits as `str::parse`: the digits make an integer below 2^24 and the
/// power of ten is exact in f32, so the one division rounds correctly (Clinger's fast path,
/// which the standard parser takes for these words too). This is what mesh files are made of,
/// and it skips the UTF-8 check and the general parser's set-up, the larger part of reading a
/// `v` line.
#[inline]
pub(super) fn short_decimal(word: &[u8]) -> Option<f32> {
    scan_decimal(word, 0).and_then(|(x, end)| (end == word.len()).then_some(x))
}

/// The [`short_decimal`] at `text[at..]` and where it ends (the first byte that is neither a
/// digit nor its first point).
#[inline(always)]
pub(super) fn scan_decimal(text: &[u8], at: usize) -> Option<(f32, usize)> {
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
pub(super) fn skip_separators(line: &[u8], mut at: usize) -> usize {
    while line.get(at).is_some_and(is_separator) {
        at += 1;
    }
    at
}

/// A space, tab or `\r`: the word separators the one-scan path takes (all ASCII whitespace).
#[inline(always)]
pub(super) fn is_separator(b: &u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r')
}

/// Whether a word read up to `end` ends there: the line ends, or a space, tab or `\r` follows.
#[inline(always)]
pub(super) fn ends_word(line: &[u8], end: usize) -> bool {
    line.get(end).is_none_or(is_separator)
}

impl Parser {
    /// [`Parser::line`] of the lines mesh files are made of, in one scan and without splitting
    /// words: `v x y z`, `vn x y z` and `f` with corners [`Parser::scan_corner`] reads, words
    /// separated by spaces, tabs or a final `\r`, numbers that [`scan_decimal`] reads, within
    /// every limit. Returns false, having changed nothing, for anything else, which
    /// [`Parser::any_line`] reads with the full rules and messages; on what this accepts, both
    /// make the same change.
    #[inline(always)]
    pub(super) fn plain_line(&mut self, line: &[u8]) -> bool {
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
    pub(super) fn plain_vector(&mut self, line: &[u8], mut at: usize, normal: bool) -> bool {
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
    pub(super) fn plain_face(&mut self, line: &[u8], mut at: usize) -> bool {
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

    /// The corner at `text[at..]` and where it ends, for the corners mesh files are made of:
    /// unsigned indices of at most 9 digits, all in range, in one of the four forms, read in
    /// one scan. None for anything else, which [`Parser::any_corner`] reads with the full
    /// rules and messages; on a word this reads to its end, both give the same corner.
    #[inline(always)]
    pub(super) fn scan_corner(&self, text: &[u8], at: usize) -> Option<((u32, u32), usize)> {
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
}
