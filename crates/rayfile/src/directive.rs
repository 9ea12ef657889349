//! Directives: the tokens of a file grouped into a directive, its flags (before `--`) and
//! its numbers, with the words the course's reader would read as the number they start with.

use std::path::Path;

use super::lex::Token;
use super::{error, RayError};

/// One directive with its flags and numbers.
pub(super) struct Directive<'t, 'a> {
    pub(super) token: &'t Token<'a>,
    pub(super) flags: Vec<(&'t Token<'a>, Option<&'t Token<'a>>)>,
    pub(super) numbers: Vec<f64>,
    /// Where the numbers start (for count messages).
    pub(super) numbers_at: &'t Token<'a>,
    /// Words read as the number they start with (`1s.0` as 1).
    pub(super) malformed: Vec<(&'t Token<'a>, f64)>,
}

impl Directive<'_, '_> {
    pub(super) fn name(&self) -> &str {
        self.token.text
    }

    pub(super) fn flag(&self, flag: &str) -> Option<&str> {
        self.flags
            .iter()
            .find(|(f, _)| f.text == flag)
            .and_then(|(_, v)| v.map(|v| v.text))
    }

    pub(super) fn has(&self, flag: &str) -> Option<&Token<'_>> {
        self.flags
            .iter()
            .find(|(f, _)| f.text == flag)
            .map(|(f, _)| *f)
    }

    pub(super) fn label(&self) -> String {
        match self.flag("-n") {
            Some(n) => format!("{} {n:?}", self.name()),
            None => self.name().to_string(),
        }
    }
}

/// The longest prefix of `word` that is a finite number, as C's `atof` reads it (`None`
/// unless the word starts like a number).
pub(super) fn leading_number(word: &str) -> Option<f64> {
    if !word.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c)) {
        return None;
    }
    (1..word.len())
        .rev()
        .filter_map(|end| word.get(..end))
        .find_map(|prefix| prefix.parse::<f64>().ok().filter(|x| x.is_finite()))
}

pub(super) fn is_number(t: &str) -> bool {
    t.parse::<f64>().is_ok()
}

/// Groups the tokens into directives.
pub(super) fn directives<'t, 'a>(
    tokens: &'t [Token<'a>],
    file: &Path,
) -> Result<Vec<Directive<'t, 'a>>, RayError> {
    // Nothing after `#rayfile_end` is read.
    let tokens = match tokens.iter().position(|t| t.text == "#rayfile_end") {
        Some(end) => &tokens[..end],
        None => tokens,
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let token = &tokens[i];
        if !token.text.starts_with('#') {
            return Err(error(
                file,
                token,
                format!("expected a directive (#...), got {:?}", token.text),
            ));
        }
        let end = tokens[i + 1..]
            .iter()
            .position(|t| t.text.starts_with('#'))
            .map_or(tokens.len(), |p| i + 1 + p);
        let body = &tokens[i + 1..end];
        if token.text == "#version" {
            out.push(Directive {
                token,
                flags: body.first().map(|v| (v, None)).into_iter().collect(),
                numbers: Vec::new(),
                numbers_at: token,
                malformed: Vec::new(),
            });
            i = end;
            continue;
        }
        let (flag_part, number_part) = match body.iter().position(|t| t.text == "--") {
            Some(dd) => (&body[..dd], &body[dd + 1..]),
            None => {
                let first = body
                    .iter()
                    .position(|t| is_number(t.text))
                    .unwrap_or(body.len());
                (&body[..first], &body[first..])
            }
        };
        let mut flags = Vec::new();
        let mut k = 0;
        while k < flag_part.len() {
            let f = &flag_part[k];
            if !f.text.starts_with('-') {
                return Err(error(
                    file,
                    f,
                    format!(
                        "{}: expected a flag (-n, -m, ...), got {:?}",
                        token.text, f.text
                    ),
                ));
            }
            let next = flag_part
                .get(k + 1)
                .filter(|v| !v.text.starts_with('-') || is_number(v.text));
            let takes = matches!(f.text, "-n" | "-m" | "-f");
            if takes && next.is_none() {
                return Err(error(
                    file,
                    f,
                    format!("{}: {} needs a value", token.text, f.text),
                ));
            }
            let value = if takes || matches!(f.text, "-t" | "-u") {
                next
            } else {
                None
            };
            k += 1 + usize::from(value.is_some());
            flags.push((f, value));
        }
        let mut numbers = Vec::with_capacity(number_part.len());
        let mut malformed = Vec::new();
        for t in number_part {
            match t.text.parse::<f64>() {
                Ok(x) if x.is_finite() => numbers.push(x),
                // Like C's atof, as the course's reader: the longest number the word starts with.
                _ if leading_number(t.text).is_some() => {
                    let x = leading_number(t.text).unwrap_or(0.0);
                    numbers.push(x);
                    malformed.push((t, x));
                }
                _ => {
                    return Err(error(
                        file,
                        t,
                        format!("{}: expected a number, got {:?}", token.text, t.text),
                    ))
                }
            }
        }
        out.push(Directive {
            token,
            flags,
            numbers,
            numbers_at: number_part.first().unwrap_or(token),
            malformed,
        });
        i = end;
    }
    Ok(out)
}
