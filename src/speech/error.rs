//! What can go wrong in the speech front end: malformed markup (with line and column),
//! unreadable data, bad settings.
//!
//! ```
//! use talking_head::speech::{SpeechError, XmlPosition};
//! let e = SpeechError::Xml {
//!     format: "SSML",
//!     position: XmlPosition::of("<speak>\n  <s>hi</p>", 15),
//!     message: "expected `</s>`, found `</p>`".into(),
//! };
//! assert_eq!(e.to_string(), "malformed SSML at line 2, column 8: expected `</s>`, found `</p>`");
//! ```

use std::fmt;

/// A place in a text: line and column, both counted from 1 (columns in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct XmlPosition {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl XmlPosition {
    /// The position of byte `offset` in `text` (clamped to the text's end and to a character
    /// boundary).
    pub fn of(text: &str, offset: usize) -> Self {
        let mut end = offset.min(text.len());
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let before = &text[..end];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Self { line, column }
    }
}

/// Positions of increasing offsets in one text, found in time linear in the text's length
/// over all calls (each call scans only from the previous offset), where
/// [`XmlPosition::of`] scans from the start every time.
#[derive(Debug, Clone)]
pub struct PositionCursor<'a> {
    text: &'a str,
    offset: usize,
    at: XmlPosition,
}

impl<'a> PositionCursor<'a> {
    /// A cursor at the start of `text`.
    pub fn new(text: &'a str) -> Self {
        Self {
            text,
            offset: 0,
            at: XmlPosition { line: 1, column: 1 },
        }
    }

    /// The position of byte `offset` (clamped like [`XmlPosition::of`]); an offset before the
    /// previous one is found from the start.
    pub fn at(&mut self, offset: usize) -> XmlPosition {
        let mut end = offset.min(self.text.len());
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        if end < self.offset {
            return XmlPosition::of(self.text, end);
        }
        for c in self.text[self.offset..end].chars() {
            if c == '\n' {
                self.at.line += 1;
                self.at.column = 1;
            } else {
                self.at.column += 1;
            }
        }
        self.offset = end;
        self.at
    }
}

impl fmt::Display for XmlPosition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// An error of the speech front end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpeechError {
    /// The markup is not well-formed XML, or not the kind of document it claims to be.
    #[error("malformed {format} at {position}: {message}")]
    Xml {
        /// Which markup: `SSML`, `EmotionML`, `MaryXML`.
        format: &'static str,
        /// Where the problem is.
        position: XmlPosition,
        /// What is wrong.
        message: String,
    },
    /// An emotion in the input could not be resolved.
    #[error("{context}: {source}")]
    Emotion {
        /// Where it was given (for example `inline emotion at line 1, column 5`).
        context: String,
        /// Why it could not be resolved.
        source: crate::emotion::EmotionError,
    },
    /// A built-in or user data file is malformed.
    #[error("{file}: {message}")]
    Data {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A voice is not known.
    #[error("unknown voice `{name}`; known voices: {known}")]
    UnknownVoice {
        /// The name asked for.
        name: String,
        /// The names that exist, comma-separated.
        known: String,
    },
    /// A value in a document is out of range or unreadable.
    #[error("{0}")]
    BadValue(String),
    /// The input is beyond one of the limits of [`crate::limits`] (nesting, duration).
    #[error("{0}")]
    Limit(String),
    /// A value to be written is not a finite number (the MaryXML writer writes none).
    #[error("cannot write {what}: {value} is not a finite number")]
    NotFinite {
        /// What was to be written (`the duration of phone 3 (`aI`)`).
        what: String,
        /// The value.
        value: f64,
    },
}

impl SpeechError {
    /// A data error for `file`.
    pub(crate) fn data(file: &str, message: impl Into<String>) -> Self {
        SpeechError::Data {
            file: file.to_string(),
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lines_and_characters() {
        let text = "ab\ncdé\nfg";
        assert_eq!(XmlPosition::of(text, 0), XmlPosition { line: 1, column: 1 });
        assert_eq!(XmlPosition::of(text, 3), XmlPosition { line: 2, column: 1 });
        // After the two-byte é: column counts characters.
        assert_eq!(XmlPosition::of(text, 7), XmlPosition { line: 2, column: 4 });
        // Inside é (not a boundary) and past the end are clamped.
        assert_eq!(XmlPosition::of(text, 6), XmlPosition { line: 2, column: 3 });
        assert_eq!(
            XmlPosition::of(text, 999),
            XmlPosition { line: 3, column: 3 }
        );
        // The cursor agrees with `of` at every offset, forward and back.
        let mut cursor = PositionCursor::new(text);
        for offset in [0, 2, 3, 6, 7, 9, 999, 1] {
            assert_eq!(cursor.at(offset), XmlPosition::of(text, offset), "{offset}");
        }
    }
}
