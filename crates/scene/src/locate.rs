//! Where things are in a RON text, for error messages.
//!
//! ron reports positions only for the errors it finds itself. For the checks made after
//! deserialization, [`locate`] finds the value at a path such as `objects[2].radius` with
//! one forward pass over a small tokenizer; [`path_at`] goes the other way and names the
//! value around a position ron reported (`objects[2] (Sphere).center[1]`).
//!
//! The tokenizer only has to be right on text ron accepted (for [`locate`]); on broken text
//! it still terminates, allocates little and never panics, but may name a nearby value.

use std::fmt::Write as _;

/// One step of a path from the top value down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Step<'a> {
    /// The field with this name of a struct.
    Field(&'a str),
    /// The n-th element of a list or tuple, or the n-th entry of a map.
    Index(usize),
}

/// A line and column, both counted from 1, columns in characters (as ron counts them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// The location of byte `offset` of `text` (clamped to the text).
pub(crate) fn location(text: &str, offset: usize) -> Location {
    let before = text.get(..offset).unwrap_or(text);
    let line = 1 + before.bytes().filter(|&b| b == b'\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = 1 + before.get(line_start..).map_or(0, |s| s.chars().count());
    Location { line, column }
}

/// The byte offset of `at` in `text` (the end of the line or text if it is past them).
pub(crate) fn offset(text: &str, at: Location) -> usize {
    let mut start = 0;
    for _ in 1..at.line {
        match text.get(start..).and_then(|rest| rest.find('\n')) {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    let line = text.get(start..).unwrap_or("");
    let line = line.split('\n').next().unwrap_or("");
    let within = line
        .char_indices()
        .nth(at.column.saturating_sub(1))
        .map_or(line.len(), |(i, _)| i);
    start + within
}

/// The location of the value at `path`, or of the deepest value on the way to it that the
/// text has (a field left out to take its default has no place of its own).
pub(crate) fn locate(text: &str, path: &[Step]) -> Option<Location> {
    let mut best: Option<(usize, usize)> = None; // (steps matched, offset)
    let mut walker = Walker::new(text);
    while let Some(event) = walker.next_event() {
        let Event::ValueStart { offset, depth } = event else {
            continue;
        };
        let matched = walker.matched(path, depth);
        if matched == depth && best.is_none_or(|(m, _)| matched > m) {
            best = Some((matched, offset));
            if matched == path.len() {
                break;
            }
        }
    }
    best.map(|(_, offset)| location(text, offset))
}

/// A description of the value around `at`, such as `objects[2] (Sphere).center[1]`;
/// empty at the top level.
pub(crate) fn path_at(text: &str, at: Location) -> String {
    let target = offset(text, at);
    let mut walker = Walker::new(text);
    while let Some(token) = walker.peek_start() {
        let is_close = matches!(walker.peek_kind(), Some(Kind::Close));
        if token == target && is_close {
            // At the end of a group: about the group, not its last item.
            if let Some(top) = walker.frames.last_mut() {
                top.key = None;
                top.at_item_start = true;
            }
            break;
        }
        if token > target || walker.next_event().is_none() {
            break;
        }
    }
    walker.describe()
}

/// The deepest nesting the walker tracks; deeper groups are skipped over.
const MAX_DEPTH: usize = 64;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind<'a> {
    Open(u8),
    Close,
    Colon,
    Comma,
    /// An identifier, number or other bare word.
    Word(&'a str),
    /// A string; the text between the quotes, escapes left as written.
    Str(&'a str),
}

#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    kind: Kind<'a>,
    start: usize,
}

/// A forgiving RON tokenizer: whitespace and comments are skipped, strings are one token.
#[derive(Clone)]
struct Lexer<'a> {
    text: &'a str,
    pos: usize,
}

impl<'a> Lexer<'a> {
    fn bytes(&self) -> &'a [u8] {
        self.text.as_bytes()
    }

    fn byte(&self, i: usize) -> Option<u8> {
        self.bytes().get(i).copied()
    }

    fn next_token(&mut self) -> Option<Token<'a>> {
        self.skip_blank();
        let start = self.pos;
        let b = self.byte(start)?;
        let kind = match b {
            b'(' | b'[' | b'{' => {
                self.pos += 1;
                Kind::Open(b)
            }
            b')' | b']' | b'}' => {
                self.pos += 1;
                Kind::Close
            }
            b':' => {
                self.pos += 1;
                Kind::Colon
            }
            b',' => {
                self.pos += 1;
                Kind::Comma
            }
            b'"' => self.string(start + 1, 0),
            b'\'' => self.char_literal(start + 1),
            _ => self.word_or_prefixed(start),
        };
        Some(Token { kind, start })
    }

    fn skip_blank(&mut self) {
        loop {
            match (self.byte(self.pos), self.byte(self.pos + 1)) {
                (Some(b), _) if b.is_ascii_whitespace() => self.pos += 1,
                (Some(b'/'), Some(b'/')) => self.skip_line_comment(),
                (Some(b'/'), Some(b'*')) => self.skip_block_comment(),
                _ => return,
            }
        }
    }

    fn skip_line_comment(&mut self) {
        let rest = self.bytes().get(self.pos..).unwrap_or(&[]);
        self.pos += rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    }

    fn skip_block_comment(&mut self) {
        // ron's block comments nest.
        let mut depth = 0usize;
        while let Some(b) = self.byte(self.pos) {
            let next = self.byte(self.pos + 1);
            if b == b'/' && next == Some(b'*') {
                depth += 1;
                self.pos += 2;
            } else if b == b'*' && next == Some(b'/') {
                depth -= 1;
                self.pos += 2;
                if depth == 0 {
                    return;
                }
            } else {
                self.pos += 1;
            }
        }
    }

    /// A `"..."` string whose content starts at `from`, closed by `"` and `hashes` `#`s
    /// (raw strings) or by an unescaped `"` (`hashes == 0` and not raw).
    fn string(&mut self, from: usize, hashes: usize) -> Kind<'a> {
        let raw = hashes > 0;
        let mut i = from;
        while let Some(b) = self.byte(i) {
            if b == b'\\' && !raw {
                i += 2;
            } else if b == b'"' && self.closes_raw(i + 1, hashes) {
                self.pos = i + 1 + hashes;
                return Kind::Str(self.text.get(from..i).unwrap_or(""));
            } else {
                i += 1;
            }
        }
        self.pos = self.text.len();
        Kind::Str(self.text.get(from..).unwrap_or(""))
    }

    fn closes_raw(&self, from: usize, hashes: usize) -> bool {
        (from..from + hashes).all(|i| self.byte(i) == Some(b'#'))
    }

    fn char_literal(&mut self, from: usize) -> Kind<'a> {
        let mut i = from;
        while let Some(b) = self.byte(i) {
            match b {
                b'\\' => i += 2,
                b'\'' | b'\n' => break,
                _ => i += 1,
            }
        }
        self.pos = (i + 1).min(self.text.len());
        Kind::Word(
            self.text
                .get(from.saturating_sub(1)..self.pos)
                .unwrap_or(""),
        )
    }

    /// A bare word, or a string with a prefix: `b"..."`, `r"..."`, `r#"..."#`, `br#"..."#`.
    fn word_or_prefixed(&mut self, start: usize) -> Kind<'a> {
        let mut i = start;
        if self.byte(i) == Some(b'b') {
            i += 1;
        }
        if self.byte(i) == Some(b'r') {
            let hashes_from = i + 1;
            let mut j = hashes_from;
            while self.byte(j) == Some(b'#') {
                j += 1;
            }
            if self.byte(j) == Some(b'"') {
                return self.string(j + 1, (j - hashes_from).max(1));
            }
        }
        if i > start && self.byte(i) == Some(b'"') {
            return self.string(i + 1, 0);
        }
        if i > start && self.byte(i) == Some(b'\'') {
            return self.char_literal(i + 1);
        }
        self.word(start)
    }

    fn word(&mut self, start: usize) -> Kind<'a> {
        let mut i = start;
        while let Some(b) = self.byte(i) {
            let ends = b.is_ascii_whitespace()
                || matches!(
                    b,
                    b'(' | b')' | b'[' | b']' | b'{' | b'}' | b':' | b',' | b'"'
                )
                || (b == b'/' && matches!(self.byte(i + 1), Some(b'/' | b'*')));
            if ends {
                break;
            }
            i += 1;
        }
        // A lone stray byte still makes progress.
        let end = if i == start {
            self.text
                .get(start..)
                .and_then(|s| s.chars().next())
                .map_or(start + 1, |c| start + c.len_utf8())
        } else {
            i
        };
        self.pos = end;
        Kind::Word(self.text.get(start..end).unwrap_or(""))
    }
}

/// One open group (`(`, `[` or `{`) and where the walk is inside it.
#[derive(Clone, Copy, Debug)]
struct Frame<'a> {
    /// The bracket that opened it (0 for the virtual frame around the top value).
    open: u8,
    /// The word written right before the bracket, such as `Sphere` in `Sphere(...)`.
    name: Option<&'a str>,
    /// Index of the current item.
    index: usize,
    /// Key of the current item (`radius:` or `"red":`), if it has one.
    key: Option<&'a str>,
    /// Whether the current item's value has not started yet.
    at_item_start: bool,
    /// The last bare word of the current item (a possible name of a following group).
    last_word: Option<&'a str>,
}

impl<'a> Frame<'a> {
    fn new(open: u8, name: Option<&'a str>) -> Self {
        Frame {
            open,
            name,
            index: 0,
            key: None,
            at_item_start: true,
            last_word: None,
        }
    }

    fn matches(&self, step: &Step) -> bool {
        match *step {
            Step::Field(field) => self.open == b'(' && self.key == Some(field),
            Step::Index(index) => self.index == index && (self.open != b'(' || self.key.is_none()),
        }
    }
}

/// What the walker saw.
enum Event {
    /// A value starts at byte `offset`; the path to it is the walker's first `depth`
    /// frames below the top.
    ValueStart { offset: usize, depth: usize },
    /// Anything else.
    Other,
}

/// Walks the tokens, keeping the stack of open groups.
struct Walker<'a> {
    lexer: Lexer<'a>,
    frames: Vec<Frame<'a>>,
    /// Groups open beyond [`MAX_DEPTH`], not tracked.
    hidden: usize,
}

impl<'a> Walker<'a> {
    fn new(text: &'a str) -> Self {
        Walker {
            lexer: Lexer { text, pos: 0 },
            frames: vec![Frame::new(0, None)],
            hidden: 0,
        }
    }

    /// How many leading steps of `path` the current items of the first `depth` frames
    /// below the top match.
    fn matched(&self, path: &[Step], depth: usize) -> usize {
        if self.hidden > 0 {
            return 0;
        }
        let frames = self.frames.get(1..).unwrap_or(&[]);
        frames
            .iter()
            .take(depth)
            .zip(path)
            .take_while(|(frame, step)| frame.matches(step))
            .count()
    }

    fn peek_token(&self) -> Option<Token<'a>> {
        self.lexer.clone().next_token()
    }

    fn peek_start(&self) -> Option<usize> {
        self.peek_token().map(|t| t.start)
    }

    fn peek_kind(&self) -> Option<Kind<'a>> {
        self.peek_token().map(|t| t.kind)
    }

    fn next_event(&mut self) -> Option<Event> {
        let token = self.lexer.next_token()?;
        if self.hidden > 0 {
            self.hidden_token(token.kind);
            return Some(Event::Other);
        }
        let top = self.frames.last_mut()?;
        Some(match token.kind {
            Kind::Open(open) => self.open(open, token.start),
            Kind::Close => {
                if self.frames.len() > 1 {
                    self.frames.pop();
                }
                Event::Other
            }
            Kind::Comma => {
                top.index += 1;
                top.key = None;
                top.at_item_start = true;
                top.last_word = None;
                Event::Other
            }
            Kind::Colon => Event::Other,
            Kind::Word(text) | Kind::Str(text) => self.word(token, text),
        })
    }

    fn hidden_token(&mut self, kind: Kind) {
        match kind {
            Kind::Open(_) => self.hidden += 1,
            Kind::Close => self.hidden -= 1,
            _ => {}
        }
    }

    fn open(&mut self, open: u8, start: usize) -> Event {
        let depth = self.frames.len() - 1;
        let Some(top) = self.frames.last_mut() else {
            return Event::Other;
        };
        let event = value_start(top, start, depth);
        let name = top.last_word.take();
        if self.frames.len() > MAX_DEPTH {
            self.hidden = 1;
        } else {
            self.frames.push(Frame::new(open, name));
        }
        event
    }

    fn word(&mut self, token: Token<'a>, text: &'a str) -> Event {
        let next_is_colon = matches!(self.peek_kind(), Some(Kind::Colon));
        let is_top = self.frames.len() == 1;
        let depth = self.frames.len() - 1;
        let Some(top) = self.frames.last_mut() else {
            return Event::Other;
        };
        if is_top && text.starts_with('#') {
            // `#![enable(...)]` before the top value.
            self.skip_attribute();
            return Event::Other;
        }
        if top.at_item_start && next_is_colon && !is_top {
            top.key = Some(text);
            self.lexer.next_token(); // the colon
            return Event::Other;
        }
        let event = value_start(top, token.start, depth);
        if matches!(token.kind, Kind::Word(_)) {
            top.last_word = Some(text);
        }
        event
    }

    fn skip_attribute(&mut self) {
        let mut depth = 0usize;
        while let Some(token) = self.lexer.next_token() {
            match token.kind {
                Kind::Open(_) => depth += 1,
                Kind::Close => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        return;
                    }
                }
                _ => {}
            }
        }
    }

    /// The path to the current position, as a message prefix.
    fn describe(&self) -> String {
        let mut out = String::new();
        let frames = self.frames.get(1..).unwrap_or(&[]);
        for (i, frame) in frames.iter().enumerate() {
            let inner_name = frames.get(i + 1).and_then(|f| f.name);
            describe_frame(&mut out, frame);
            if let Some(name) = inner_name {
                let _ = write!(out, " ({name})");
            }
        }
        out
    }
}

fn describe_frame(out: &mut String, frame: &Frame) {
    match (frame.open, frame.key) {
        (b'(', Some(key)) => {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(key);
        }
        (b'{', Some(key)) => {
            let _ = write!(out, "[\"{key}\"]");
        }
        (_, None) if !frame.at_item_start => {
            let _ = write!(out, "[{}]", frame.index);
        }
        _ => {}
    }
}

fn value_start(top: &mut Frame, offset: usize, depth: usize) -> Event {
    if top.at_item_start {
        top.at_item_start = false;
        Event::ValueStart { offset, depth }
    } else {
        Event::Other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "#![enable(implicit_some)]
Scene( // a comment with ( and \"
    camera: (eye: (0, 1, 2), fov_y: 40),
    materials: { \"re\\\"d\": (k_spec: 1), r#\"b\"#: () },
    objects: [
        Sphere(center: (0, 0, 0), radius: 1, material: \"x\"),
        /* nested /* comment */ ) */
        Plane(point: (1, 2, 3), normal: (0, 1, 0)),
    ],
)";

    fn at(line: usize, column: usize) -> Option<Location> {
        Some(Location { line, column })
    }

    #[test]
    fn finds_fields_elements_and_entries() {
        use Step::*;
        assert_eq!(locate(TEXT, &[]), at(2, 1));
        assert_eq!(locate(TEXT, &[Field("camera"), Field("fov_y")]), at(3, 37));
        assert_eq!(
            locate(TEXT, &[Field("camera"), Field("eye"), Index(2)]),
            at(3, 26)
        );
        assert_eq!(locate(TEXT, &[Field("materials"), Index(1)]), at(4, 48));
        assert_eq!(locate(TEXT, &[Field("objects"), Index(1)]), at(8, 9));
        let normal = [Field("objects"), Index(1), Field("normal"), Index(1)];
        assert_eq!(locate(TEXT, &normal), at(8, 45));
    }

    #[test]
    fn falls_back_to_the_deepest_value_present() {
        use Step::*;
        let missing = [Field("objects"), Index(0), Field("name")];
        assert_eq!(locate(TEXT, &missing), at(6, 9));
        assert_eq!(locate(TEXT, &[Field("lights"), Index(0)]), at(2, 1));
    }

    #[test]
    fn names_the_value_around_a_position() {
        assert_eq!(
            path_at(
                TEXT,
                Location {
                    line: 6,
                    column: 31
                }
            ),
            "objects[0] (Sphere).center[2]"
        );
        assert_eq!(path_at(TEXT, Location { line: 3, column: 5 }), "camera");
        assert_eq!(
            path_at(
                TEXT,
                Location {
                    line: 4,
                    column: 36
                }
            ),
            "materials[\"re\\\"d\"].k_spec"
        );
        // At the closing parenthesis of the plane, the plane itself.
        assert_eq!(
            path_at(
                TEXT,
                Location {
                    line: 8,
                    column: 50
                }
            ),
            "objects[1] (Plane)"
        );
    }

    #[test]
    fn survives_broken_text() {
        for text in [
            "",
            "(",
            ")))",
            "Scene(objects: [\"abc",
            "/* open",
            "r#\"x",
            "'",
            "#![",
            "\u{e9}(a:",
            "b",
            "br#",
        ] {
            let _ = locate(text, &[Step::Field("objects"), Step::Index(0)]);
            let _ = path_at(text, Location { line: 1, column: 3 });
        }
        let deep = "[".repeat(100_000);
        // Only the first MAX_DEPTH levels are tracked.
        assert_eq!(locate(&deep, &[Step::Index(0); 80]), at(1, MAX_DEPTH));
        assert_eq!(
            path_at(
                &deep,
                Location {
                    line: 1,
                    column: 99_999
                }
            )
            .len(),
            3 * MAX_DEPTH
        );
    }

    #[test]
    fn converts_between_offsets_and_locations() {
        let text = "ab\nc\u{e9}d\n";
        assert_eq!(location(text, 0), Location { line: 1, column: 1 });
        assert_eq!(location(text, 3), Location { line: 2, column: 1 });
        assert_eq!(location(text, 6), Location { line: 2, column: 3 });
        assert_eq!(offset(text, Location { line: 2, column: 3 }), 6);
        assert_eq!(offset(text, Location { line: 9, column: 1 }), text.len());
    }
}
