//! Splitting `.ray` text into tokens with their line and column, dropping comments.

/// One whitespace-separated word of the file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token<'a> {
    pub text: &'a str,
    pub line: usize,
    pub column: usize,
}

/// The tokens of `text`; `//` runs to the end of the line, `/* */` may span lines. An
/// unterminated `/*` is reported with its position.
pub(crate) fn tokens<'a>(text: &'a str) -> Result<Vec<Token<'a>>, (usize, usize)> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let (mut i, mut line, mut column) = (0usize, 1usize, 1usize);
    let mut start: Option<(usize, usize, usize)> = None;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'/' && bytes.get(i + 1) == Some(&b'/') {
            flush(text, &mut out, &mut start, i);
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if b == b'/' && bytes.get(i + 1) == Some(&b'*') {
            flush(text, &mut out, &mut start, i);
            let (l0, c0) = (line, column);
            i += 2;
            column += 2;
            loop {
                match bytes.get(i) {
                    None => return Err((l0, c0)),
                    Some(b'*') if bytes.get(i + 1) == Some(&b'/') => {
                        i += 2;
                        column += 2;
                        break;
                    }
                    Some(b'\n') => {
                        i += 1;
                        line += 1;
                        column = 1;
                    }
                    Some(_) => {
                        i += 1;
                        column += 1;
                    }
                }
            }
            continue;
        }
        if b.is_ascii_whitespace() {
            flush(text, &mut out, &mut start, i);
            if b == b'\n' {
                line += 1;
                column = 1;
            } else {
                column += 1;
            }
            i += 1;
            continue;
        }
        if start.is_none() {
            start = Some((i, line, column));
        }
        // Columns count characters: skip the continuation bytes of UTF-8.
        i += 1;
        while i < bytes.len() && (bytes[i] & 0xC0) == 0x80 {
            i += 1;
        }
        column += 1;
    }
    flush(text, &mut out, &mut start, bytes.len());
    Ok(out)
}

fn flush<'a>(
    text: &'a str,
    out: &mut Vec<Token<'a>>,
    start: &mut Option<(usize, usize, usize)>,
    end: usize,
) {
    if let Some((s, line, column)) = start.take() {
        if let Some(word) = text.get(s..end) {
            out.push(Token {
                text: word,
                line,
                column,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_are_dropped_and_positions_kept() {
        let t = tokens("#a 1 // x y\n /* 2\n 3 */ 4\n\t-n b").unwrap();
        let got: Vec<_> = t.iter().map(|t| (t.text, t.line, t.column)).collect();
        assert_eq!(
            got,
            [
                ("#a", 1, 1),
                ("1", 1, 4),
                ("4", 3, 7),
                ("-n", 4, 2),
                ("b", 4, 5)
            ]
        );
        assert_eq!(tokens("1 /* never closed"), Err((1, 3)));
    }
}
