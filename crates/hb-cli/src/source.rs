//! A spec file's text with its name, and positions in it: byte offsets to `line:column` and
//! a caret snippet for error messages.

use std::fmt;
use std::ops::Range;

/// A position in a file, 1-based, the column counted in characters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file name as given on the command line.
    pub file: String,
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1, in characters.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// A spec file's name and contents.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The name used in messages (the path as given).
    pub name: String,
    /// The whole text.
    pub text: String,
}

impl SourceFile {
    /// A source from its name and text.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            text: text.into(),
        }
    }

    /// The largest char boundary at or before `offset` (clamped to the text).
    fn boundary(&self, offset: usize) -> usize {
        let mut o = offset.min(self.text.len());
        while !self.text.is_char_boundary(o) {
            o -= 1;
        }
        o
    }

    /// The location of byte `offset`.
    pub fn locate(&self, offset: usize) -> Location {
        let o = self.boundary(offset);
        let before = &self.text[..o];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            file: self.name.clone(),
            line: before.matches('\n').count() + 1,
            column: self.text[line_start..o].chars().count() + 1,
        }
    }

    /// The source line holding `span.start` with carets under the span (on that line), for
    /// messages. Empty when the span does not point into the text.
    pub fn snippet(&self, span: &Range<usize>) -> String {
        if self.text.is_empty() {
            return String::new();
        }
        let start = self.boundary(span.start);
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[start..]
            .find('\n')
            .map_or(self.text.len(), |i| start + i);
        let line = self.text[line_start..line_end].trim_end_matches('\r');
        let end = self
            .boundary(span.end.max(span.start))
            .min(line_start + line.len());
        let pad = self.text[line_start..start].chars().count();
        let width = self.text[start..end.max(start)].chars().count().max(1);
        let number = self.locate(start).line.to_string();
        let gutter = " ".repeat(number.len());
        format!(
            "\n{gutter} |\n{number} | {line}\n{gutter} | {}{}",
            " ".repeat(pad),
            "^".repeat(width)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_become_lines_and_columns() {
        let s = SourceFile::new("a.toml", "[x]\nαb = 1\n");
        assert_eq!(s.locate(0).to_string(), "a.toml:1:1");
        assert_eq!(s.locate(4).to_string(), "a.toml:2:1");
        // `b` follows a two-byte character: column 2
        assert_eq!(s.locate(6).to_string(), "a.toml:2:2");
        assert_eq!(s.locate(1000).line, 3);
        assert!(s.snippet(&(6..7)).contains("2 | αb = 1"));
    }
}
