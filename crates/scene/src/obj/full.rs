//! The full rules: any line, word by word, with every check of the accepted language and
//! the messages that name the problem.

use lumen_geometry::Vec3;

use super::lines::words;
use super::parser::{push_limited, Parser};
use super::plain::short_decimal;
use super::NONE;

/// The next three words as the numbers of a `what`.
pub(super) fn three_numbers<'a>(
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
pub(super) fn number(word: &[u8], what: &str) -> Result<f32, String> {
    if let Some(x) = short_decimal(word) {
        return Ok(x);
    }
    std::str::from_utf8(word)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("`{}` is not a number ({what})", show(word)))
}

/// The 0-based index an OBJ index (1-based, or negative counting back) refers to.
#[inline]
pub(super) fn resolve(
    word: &[u8],
    defined: usize,
    what: &str,
    plural: &str,
) -> Result<u32, String> {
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
pub(super) fn resolve_other(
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
pub(super) fn split_sign(word: &[u8]) -> (bool, &[u8]) {
    match word {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, word),
    }
}

/// A decimal integer with an optional sign and at most 18 digits (so it cannot overflow;
/// larger indices are out of range anyway).
#[inline]
pub(super) fn integer(word: &[u8]) -> Option<i64> {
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
pub(super) fn show(word: &[u8]) -> String {
    let text = String::from_utf8_lossy(word);
    let mut shown: String = text.chars().take(40).collect();
    if text.chars().nth(40).is_some() {
        shown.push_str("...");
    }
    shown
}

impl Parser {
    /// [`Parser::line`] of any line.
    #[inline(never)]
    pub(super) fn any_line(&mut self, line: &[u8]) -> Result<(), String> {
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
    pub(super) fn vertex<'a>(
        &mut self,
        mut words: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), String> {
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
    pub(super) fn normal<'a>(
        &mut self,
        mut words: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), String> {
        let n = three_numbers(&mut words, "normal")?;
        if !n.is_finite() {
            return Err(format!("the normal {n} is not finite"));
        }
        push_limited(&mut self.normals, self.before.normals, n, "normals")
    }

    /// A `vt` line.
    pub(super) fn texcoord<'a>(
        &mut self,
        mut words: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), String> {
        for _ in 0..2 {
            let word = words.next().ok_or("a texture coordinate needs u and v")?;
            number(word, "texture coordinate")?;
        }
        self.texcoords += 1;
        Ok(())
    }

    /// An `f` or `l` line.
    pub(super) fn face<'a>(&mut self, words: impl Iterator<Item = &'a [u8]>) -> Result<(), String> {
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

    /// One `v`, `v/vt`, `v//vn` or `v/vt/vn` of a face.
    #[inline]
    pub(super) fn corner(&self, word: &[u8]) -> Result<(u32, u32), String> {
        match self.scan_corner(word, 0) {
            Some((corner, end)) if end == word.len() => Ok(corner),
            _ => self.any_corner(word),
        }
    }

    /// [`Parser::corner`] of any word.
    #[inline(never)]
    pub(super) fn any_corner(&self, word: &[u8]) -> Result<(u32, u32), String> {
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
}
