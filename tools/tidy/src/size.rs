//! The size gate: no Rust source file over [`MAX_FILE_LINES`] lines and no function over
//! [`MAX_FN_LINES`], tests exempt. Test code is a file under a `tests/` folder, a `tests.rs`,
//! anything under `fuzz/`, or an inline `#[cfg(test)]` item (its lines do not count towards
//! the file). Comments, strings and char literals are blanked first, so only code braces count.

/// The most lines a source file may have outside its tests.
pub const MAX_FILE_LINES: usize = 900;
/// The most lines a function may span, outside tests.
pub const MAX_FN_LINES: usize = 150;

/// Whether `path` (relative to the workspace root, `/`-separated) is test code as a whole.
pub fn is_test_file(path: &str) -> bool {
    let parts: Vec<&str> = path.split('/').collect();
    let (file, dirs) = parts.split_last().expect("split gives one part at least");
    dirs.contains(&"tests") || *file == "tests.rs" || path.starts_with("fuzz/")
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The length of a raw string's opening (`r#"`, `br"`, `cr##"`) at the start of `s`, and its
/// number of `#`s.
fn raw_open(s: &[char]) -> Option<(usize, usize)> {
    let mut i = usize::from(matches!(s.first(), Some('b' | 'c')));
    if s.get(i) != Some(&'r') {
        return None;
    }
    i += 1;
    let hashes = s[i..].iter().take_while(|c| **c == '#').count();
    (s.get(i + hashes) == Some(&'"')).then_some((i + hashes + 1, hashes))
}

/// The length of a char literal at the start of `s` (`'a'`, `'\n'`, `'\x7f'`, `'\u{1F600}'`),
/// or None for a lifetime or a label. The old gate's pattern, alternatives tried in its order:
/// `'(\\(x..|u\{[0-9a-fA-F]+\}|.)|[^\\'])'`.
fn char_literal(s: &[char]) -> Option<usize> {
    let closed = |body: usize| (s.get(body + 1) == Some(&'\'')).then_some(body + 2);
    match *s.get(1)? {
        '\\' => {
            let escape = *s.get(2)?;
            let x = escape == 'x' && s.len() > 4 && s[3] != '\n' && s[4] != '\n';
            let digits = s
                .iter()
                .skip(4)
                .take_while(|c| c.is_ascii_hexdigit())
                .count();
            let u = escape == 'u'
                && s.get(3) == Some(&'{')
                && digits > 0
                && s.get(4 + digits) == Some(&'}');
            let long = if x {
                closed(4)
            } else if u {
                closed(4 + digits)
            } else {
                None
            };
            // Else the escape is one char (`.`, not a newline), as the pattern backtracks to.
            long.or_else(|| if escape == '\n' { None } else { closed(2) })
        }
        '\'' => None,
        _ => closed(1),
    }
}

/// `text` with comments, strings and char literals blanked (newlines kept), so braces are code.
pub fn strip(text: &str) -> String {
    let t: Vec<char> = text.chars().collect();
    let n = t.len();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, span: &[char]| {
        out.extend(span.iter().map(|&c| if c == '\n' { '\n' } else { ' ' }));
    };
    let mut i = 0;
    while i < n {
        let c = t[i];
        let next = t.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            let j = t[i..].iter().position(|&c| c == '\n').map_or(n, |k| i + k);
            blank(&mut out, &t[i..j]);
            i = j;
        } else if c == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < n && depth > 0 {
                if t[j] == '/' && t.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if t[j] == '*' && t.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            let j = j.min(n);
            blank(&mut out, &t[i..j]);
            i = j;
        } else if let Some((open, hashes)) = raw_open(&t[i..n.min(i + 12)])
            .filter(|_| i == 0 || !is_word(t[i - 1]))
            .and_then(|_| raw_open(&t[i..]))
        {
            let close: Vec<char> = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            let from = i + open;
            let end = (from..n).find(|&k| t[k..].starts_with(&close));
            let j = end.map_or(n, |e| e + 1 + hashes);
            blank(&mut out, &t[i..j]);
            i = j;
        } else if c == '"' {
            let mut j = i + 1;
            while j < n && t[j] != '"' {
                j += if t[j] == '\\' { 2 } else { 1 };
            }
            let j = (j + 1).min(n);
            blank(&mut out, &t[i..j]);
            i = j;
        } else if c == '\'' {
            match char_literal(&t[i..]) {
                Some(len) => {
                    blank(&mut out, &t[i..i + len]);
                    i += len;
                }
                None => {
                    out.push(c); // a lifetime or a label
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The names of the functions declared on `line` (`fn NAME`, not inside a longer word).
fn fn_names(line: &str) -> Vec<String> {
    let c: Vec<char> = line.chars().collect();
    let mut names = Vec::new();
    let mut i = 0;
    while i + 2 <= c.len() {
        let starts = c[i] == 'f' && c[i + 1] == 'n' && (i == 0 || !is_word(c[i - 1]));
        let spaces = c[i + 2..].iter().take_while(|c| c.is_whitespace()).count();
        let name_at = i + 2 + spaces;
        let named = c
            .get(name_at)
            .is_some_and(|c| c.is_ascii_alphabetic() || *c == '_');
        if starts && spaces > 0 && named {
            let len = c[name_at..]
                .iter()
                .take_while(|c| c.is_ascii_alphanumeric() || **c == '_')
                .count();
            names.push(c[name_at..name_at + len].iter().collect());
            i = name_at + len;
        } else {
            i += 1;
        }
    }
    names
}

/// What one file measures: its lines outside tests, and each function's span outside tests
/// as (lines, `path:line name`).
pub fn measure(path: &str, text: &str) -> (usize, Vec<(usize, String)>) {
    // The old gate read files with Python's universal newlines.
    let code = strip(&text.replace("\r\n", "\n").replace('\r', "\n"));
    let mut lines: Vec<&str> = code.split('\n').collect();
    if lines.last() == Some(&"") {
        lines.pop();
    }
    // Inline test modules: from `#[cfg(test)]` through the end of the item that follows.
    let (mut test_lines, mut depth, mut in_test, mut opened, mut test_depth) =
        (0, 0, false, false, 0);
    let mut fns = Vec::new();
    let mut stack: Vec<(String, usize, Option<i64>)> = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        let no = k + 1;
        if !in_test && line.trim_start().starts_with("#[cfg(test)]") {
            (in_test, opened, test_depth) = (true, false, depth);
        }
        if in_test {
            test_lines += 1;
        } else {
            stack.extend(fn_names(line).into_iter().map(|name| (name, no, None)));
        }
        for ch in line.chars() {
            match ch {
                '{' => {
                    depth += 1;
                    opened |= in_test;
                    for f in stack.iter_mut().filter(|f| f.2.is_none()) {
                        f.2 = Some(depth);
                    }
                }
                '}' => {
                    stack.retain(|f| {
                        let ends = f.2 == Some(depth);
                        if ends {
                            fns.push((no - f.1 + 1, format!("{path}:{} {}", f.1, f.0)));
                        }
                        !ends
                    });
                    depth -= 1;
                }
                // A declaration without a body (trait method, extern fn).
                ';' => stack.retain(|f| f.2.is_some()),
                _ => {}
            }
        }
        if in_test && opened && depth == test_depth {
            in_test = false;
        } else if in_test
            && !opened
            && line.trim_end().ends_with(';')
            && !line.trim().starts_with('#')
        {
            in_test = false; // `#[cfg(test)] use ...;` and the like
        }
    }
    (lines.len() - test_lines, fns)
}

/// The size gate's findings over a set of files.
#[derive(Debug, Default)]
pub struct Report {
    /// The longest file outside tests: (lines, path).
    pub longest_file: (usize, String),
    /// The longest function outside tests: (lines, `path:line name`).
    pub longest_fn: (usize, String),
    /// Every file and function over its limit, as the old gate printed them.
    pub violations: Vec<String>,
}

/// Measures every `(path, text)` that is not test code against the limits.
pub fn check<'a>(files: impl IntoIterator<Item = (&'a str, &'a str)>) -> Report {
    let mut report = Report::default();
    for (path, text) in files {
        if is_test_file(path) {
            continue;
        }
        let (size, fns) = measure(path, text);
        if size > report.longest_file.0 {
            report.longest_file = (size, path.to_string());
        }
        if size > MAX_FILE_LINES {
            report.violations.push(format!(
                "{path}: {size} lines outside tests (limit {MAX_FILE_LINES})"
            ));
        }
        for (length, name) in fns {
            if length > report.longest_fn.0 {
                report.longest_fn = (length, name.clone());
            }
            if length > MAX_FN_LINES {
                report
                    .violations
                    .push(format!("{name}: {length} lines (limit {MAX_FN_LINES})"));
            }
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_code_is_exempt_by_place() {
        assert!(is_test_file("tests/hard.rs"));
        assert!(is_test_file("crates/scene/tests/obj.rs"));
        assert!(is_test_file("crates/scene/src/obj/tests.rs"));
        assert!(is_test_file("fuzz/fuzz_targets/obj.rs"));
        assert!(!is_test_file("crates/scene/src/tests_helper.rs"));
        assert!(!is_test_file("tests.rs/x.rs"));
    }

    #[test]
    fn comments_strings_and_chars_are_blanked_but_lifetimes_kept() {
        let src =
            "a { // }\n/* { /* } */ } */ b\n\"{\\\"}\" r#\"}\"# '{' '\\u{7b}' '\\'' <'a> br\"}\"";
        let out = strip(src);
        assert_eq!(out.len(), src.len());
        assert_eq!(out.matches('\n').count(), 2);
        assert_eq!(out.matches('{').count(), 1, "{out}");
        assert!(!out.contains('}'), "{out}");
        assert!(out.contains("<'a>"), "{out}");
        // A raw string needs a word boundary before its `r`: `bar"` is a name and a string.
        assert_eq!(strip("bar\"x\""), "bar   ");
    }

    #[test]
    fn functions_are_measured_from_fn_to_their_closing_brace() {
        let src = "fn one() {\n    if x {\n    }\n}\ntrait T {\n    fn decl(&self);\n    fn two() {}\n}\n";
        let (lines, fns) = measure("f.rs", src);
        assert_eq!(lines, 8);
        assert_eq!(
            fns,
            [(4, "f.rs:1 one".to_string()), (1, "f.rs:7 two".to_string())]
        );
        assert_eq!(fn_names("fn a() { fn b() {} } // fnord fn_c"), ["a", "b"]);
    }

    #[test]
    fn inline_test_modules_do_not_count() {
        let src = "fn a() {}\n#[cfg(test)]\nuse x;\n#[cfg(test)]\nmod tests {\n    fn long() {\n    }\n}\nfn b() {}\n";
        let (lines, fns) = measure("f.rs", src);
        assert_eq!(
            lines, 2,
            "the two #[cfg(test)] items' seven lines do not count"
        );
        assert_eq!(
            fns,
            [(1, "f.rs:1 a".to_string()), (1, "f.rs:9 b".to_string())]
        );
    }

    #[test]
    fn the_limits_are_reported_as_the_old_gate_did() {
        let long_fn = format!("fn big() {{\n{}}}\n", "    x;\n".repeat(MAX_FN_LINES - 1));
        let long_file = "x;\n".repeat(MAX_FILE_LINES + 1);
        let r = check([
            ("src/a.rs", long_fn.as_str()),
            ("src/b.rs", long_file.as_str()),
            ("tests/c.rs", long_file.as_str()),
        ]);
        assert_eq!(
            r.violations,
            [
                format!("src/a.rs:1 big: {} lines (limit 150)", MAX_FN_LINES + 1),
                format!(
                    "src/b.rs: {} lines outside tests (limit 900)",
                    MAX_FILE_LINES + 1
                ),
            ]
        );
        assert_eq!(r.longest_file, (MAX_FILE_LINES + 1, "src/b.rs".to_string()));
    }
}
