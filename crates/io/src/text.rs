//! Text for parsers and their error messages: decoding, line and column of an offset, short
//! quotes of bad tokens, and an error with its causes on one line.

use std::path::Path;

use crate::FileError;

/// The start of every line of a text, so that the line and column of any offset cost a
/// binary search (parsers that report many positions stay linear in the text's size).
#[derive(Debug, Clone)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Self { starts }
    }

    /// 1-based line and column (in characters) of byte `offset` of `text`, the text this
    /// index was made from.
    pub fn line_column(&self, text: &str, offset: usize) -> (usize, usize) {
        let offset = offset.min(text.len());
        let line = self.starts.partition_point(|&s| s <= offset);
        let start = self.starts[line - 1];
        let column = text.get(start..offset).map_or(offset - start, |s| s.chars().count()) + 1;
        (line, column)
    }
}

/// Line, column and message of a TOML error, the message cut to a readable length (a TOML
/// message may quote a key or value of the input).
pub fn toml_problem(text: &str, error: &toml::de::Error) -> (usize, usize, String) {
    let (line, column) = error.span().map_or((1, 1), |s| LineIndex::new(text).line_column(text, s.start));
    let message = error.message().trim_end();
    let short: String = message.chars().take(MESSAGE_CHARS).collect();
    let message = if short.len() < message.len() { format!("{short}…") } else { short };
    (line, column, message)
}

/// Longest message quoted from a parser, characters.
const MESSAGE_CHARS: usize = 300;

/// UTF-8 text, or [`FileError::NotText`] naming the line of the first bad byte.
pub fn decode_utf8(bytes: Vec<u8>, path: &Path) -> Result<String, FileError> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        FileError::NotText { path: path.to_path_buf(), line }
    })
}

/// Text from the thesis's DOS tools: UTF-8 if it is, else Latin-1; a trailing end-of-file
/// mark (Ctrl-Z) is dropped.
pub fn decode_legacy(bytes: Vec<u8>) -> String {
    let text = String::from_utf8(bytes).unwrap_or_else(|e| e.into_bytes().iter().map(|&b| char::from(b)).collect());
    text.trim_end_matches('\u{1a}').to_string()
}

/// Longest quote of input in an error message, characters.
const EXCERPT_CHARS: usize = 40;

/// A short, printable quote of a bad token for an error message: control characters shown
/// as `\u{…}`, and at most 40 characters, with `…` when cut. A message never carries a whole
/// line of a file that may not be what it was expected to be.
pub fn excerpt(token: &str) -> String {
    let mut out = String::new();
    for (count, c) in token.chars().enumerate() {
        if count == EXCERPT_CHARS {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// An error and its causes on one line, `outer: inner: innermost`, skipping a cause whose
/// message the previous one already ends with.
pub fn message_chain(error: &dyn std::error::Error) -> String {
    let mut out = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !out.ends_with(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
        source = cause.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let text = "ab\ncd\né x";
        let index = LineIndex::new(text);
        assert_eq!(index.line_column(text, 0), (1, 1));
        assert_eq!(index.line_column(text, 4), (2, 2));
        assert_eq!(index.line_column(text, 3), (2, 1));
        assert_eq!(index.line_column(text, text.len()), (3, 4), "é is one column");
        assert_eq!(index.line_column(text, 999), (3, 4));
    }

    #[test]
    fn excerpts_are_short_and_printable() {
        assert_eq!(excerpt("PAVE"), "PAVE");
        assert_eq!(excerpt("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        let long = "x".repeat(1 << 20);
        let e = excerpt(&long);
        assert_eq!(e.chars().count(), 41);
        assert!(e.ends_with('…'));
    }

    #[test]
    fn not_utf8_names_the_line() {
        let e = decode_utf8(b"ok\nok\n\xff\n".to_vec(), Path::new("x.ref")).unwrap_err();
        assert!(matches!(e, FileError::NotText { line: 3, .. }), "{e:?}");
        assert_eq!(decode_legacy(b"ORIENTA\xc7\xc3O\x1a".to_vec()), "ORIENTAÇÃO");
    }

    #[test]
    fn chains_skip_repeated_causes() {
        let io = std::io::Error::new(std::io::ErrorKind::PermissionDenied, "permission denied");
        let e = FileError::Read { path: "a.ref".into(), source: io };
        assert_eq!(message_chain(&e), "a.ref: cannot read: permission denied");
    }
}
