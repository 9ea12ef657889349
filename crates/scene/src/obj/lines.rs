//! A mesh file's text as lines and words: what the counting pass, the line scanner and the
//! full rules all read it by.

/// The lines of `text` (split at every `\n`, as `text.split(|&b| b == b'\n')` does: a final
/// `\n` ends with an empty line), found with memchr.
pub(super) fn split_lines(text: &[u8]) -> impl Iterator<Item = &[u8]> {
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
pub(super) fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
}

/// The keyword of a line that starts with `v`, `vn` or `f` and a space, and where its words
/// start; None for any other line (whose first word [`words`] finds).
#[inline(always)]
pub(super) fn plain_keyword(line: &[u8]) -> Option<(&'static [u8], usize)> {
    match line {
        [b'v', b' ', ..] => Some((b"v", 1)),
        [b'v', b'n', b' ', ..] => Some((b"vn", 2)),
        [b'f', b' ', ..] => Some((b"f", 1)),
        _ => None,
    }
}
