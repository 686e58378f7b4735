//! The header that every `.ref` and `.esp` starts with (Annex XI.6): two title lines, eight
//! named links to the files of the cell, two more title lines.

use std::path::Path;

use serde::{Deserialize, Serialize};
use trajeto_io::excerpt;

use super::TrajectoryFileError;

/// The word the legacy files write for "no file".
pub const NONE_WORD: &str = "NULO____";

/// Appended to the name of a trajectory whose planning stopped early. The legacy header has
/// no slot for it; a suffix on the name keeps the layout, so old readers still load the file
/// (they show the marker as part of the name) and nothing that links by file name breaks:
/// links name other files, never this field.
pub const INCOMPLETE_MARK: &str = "[INCOMPLETA]";

const TITLE: &str = "---   TRAJETORIA   ---";
const POINTS_TITLE: &str = "---   PONTOS   )   ---";
const RULE: &str = "=====";
/// Labels are padded to this width before the `: `.
const LABEL_WIDTH: usize = 24;

/// The labels of the eight header lines, in file order.
pub const LABELS: [&str; 8] = [
    "nome da trajetoria",
    "trajetoria precedente",
    "correcao posicionamento",
    "modulo de atuacao",
    "painel",
    "arquivo obstaculos",
    "nome da ferramenta",
    "base movel",
];

/// The header of a trajectory file: the trajectory's name and the files Simula loads with it.
/// `None` is written `NULO____`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Header {
    /// `nome da trajetoria`.
    pub name: Option<String>,
    /// `trajetoria precedente`: the trajectory Simula's "Anterior" loads.
    pub previous: Option<String>,
    /// `correcao posicionamento`: the base correction identified for the real cell.
    pub positioning_correction: Option<String>,
    /// `modulo de atuacao`: the work module.
    pub actuation_module: Option<String>,
    /// `painel`: the actuation panel.
    pub panel: Option<String>,
    /// `arquivo obstaculos`: the obstacles file.
    pub obstacles: Option<String>,
    /// `nome da ferramenta`: the tool carried on the flange.
    pub tool: Option<String>,
    /// `base movel`: the mobile base.
    pub mobile_base: Option<String>,
    /// Planning stopped before the end of the task; written as [`INCOMPLETE_MARK`] after the
    /// name.
    pub incomplete: bool,
}

impl Header {
    /// A header with only a name.
    pub fn named(name: impl Into<String>) -> Self {
        Self { name: Some(name.into()), ..Self::default() }
    }

    /// The eight links in file order (see [`LABELS`]).
    pub fn fields(&self) -> [&Option<String>; 8] {
        [
            &self.name,
            &self.previous,
            &self.positioning_correction,
            &self.actuation_module,
            &self.panel,
            &self.obstacles,
            &self.tool,
            &self.mobile_base,
        ]
    }

    fn fields_mut(&mut self) -> [&mut Option<String>; 8] {
        [
            &mut self.name,
            &mut self.previous,
            &mut self.positioning_correction,
            &mut self.actuation_module,
            &mut self.panel,
            &mut self.obstacles,
            &mut self.tool,
            &mut self.mobile_base,
        ]
    }

    /// Checks that every value can be written and read back as itself: one line, no
    /// surrounding blanks, not the `NULO____` word, and a name that does not end with the
    /// incomplete mark.
    pub(crate) fn validate(&self, file: &Path) -> Result<(), TrajectoryFileError> {
        for (label, value) in LABELS.iter().zip(self.fields()) {
            let Some(value) = value else { continue };
            let reason = if value.is_empty() {
                Some("it is empty (use None for no file)")
            } else if value.contains(['\n', '\r']) {
                Some("it spans several lines")
            } else if value.trim() != value {
                Some("it starts or ends with blanks")
            } else if value.eq_ignore_ascii_case(NONE_WORD) {
                Some("it is the word for no file (use None)")
            } else if *label == LABELS[0] && ends_with_mark(value) {
                Some("it ends with the incomplete mark (set `incomplete` instead)")
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(TrajectoryFileError::BadHeaderValue {
                    file: file.to_path_buf(),
                    field: label,
                    value: value.clone(),
                    reason,
                });
            }
        }
        Ok(())
    }

    /// Appends the twelve header lines, each ending in `\n`.
    pub(crate) fn write(&self, out: &mut Vec<u8>) {
        for line in [TITLE, RULE] {
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
        for (label, value) in LABELS.iter().zip(self.fields()) {
            let mut line = format!("{label:<LABEL_WIDTH$}: {}", value.as_deref().unwrap_or(NONE_WORD));
            if *label == LABELS[0] && self.incomplete {
                line.push(' ');
                line.push_str(INCOMPLETE_MARK);
            }
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
        for line in [POINTS_TITLE, RULE] {
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }

    /// Reads the twelve header lines from `lines` (numbered, blank lines already skipped).
    pub(crate) fn parse<'a>(
        lines: &mut impl Iterator<Item = (usize, &'a str)>,
        file: &Path,
        end_line: impl Fn() -> usize,
    ) -> Result<Header, TrajectoryFileError> {
        let mut next = |expected: &'static str| {
            lines.next().ok_or_else(|| TrajectoryFileError::Truncated {
                file: file.to_path_buf(),
                line: end_line(),
                expected,
            })
        };
        let mismatch = |line: usize, expected: &'static str, found: &str| TrajectoryFileError::Header {
            file: file.to_path_buf(),
            line,
            expected,
            found: excerpt(found),
        };

        let title = |(n, text): (usize, &str), expected: &'static str| {
            let matches = if expected == RULE { is_rule(text) } else { same_words(text, expected) };
            if matches { Ok(()) } else { Err(mismatch(n, expected, text)) }
        };

        // A first line that is not the title: not a trajectory file, whose lines are not ours
        // to quote.
        let (_, first) = next(TITLE)?;
        if !same_words(first, TITLE) {
            return Err(TrajectoryFileError::NotATrajectory { file: file.to_path_buf() });
        }
        title(next(RULE)?, RULE)?;
        let mut header = Header::default();
        for (label, field) in LABELS.iter().zip(header.fields_mut()) {
            let (n, text) = next(label)?;
            let (found, value) = text.split_once(':').ok_or_else(|| mismatch(n, label, text))?;
            if !same_words(found, label) {
                return Err(mismatch(n, label, text));
            }
            let value = value.trim();
            if value.is_empty() {
                return Err(TrajectoryFileError::MissingValue { file: file.to_path_buf(), line: n, field: label });
            }
            *field = (!value.eq_ignore_ascii_case(NONE_WORD)).then(|| value.to_string());
        }
        if let Some(name) = header.name.take() {
            header.incomplete = ends_with_mark(&name);
            let name = if header.incomplete { name[..name.len() - INCOMPLETE_MARK.len()].trim_end() } else { &name };
            header.name = (!name.is_empty() && !name.eq_ignore_ascii_case(NONE_WORD)).then(|| name.to_string());
        }
        for expected in [POINTS_TITLE, RULE] {
            title(next(expected)?, expected)?;
        }
        Ok(header)
    }
}

fn ends_with_mark(name: &str) -> bool {
    name.len() >= INCOMPLETE_MARK.len()
        && name.is_char_boundary(name.len() - INCOMPLETE_MARK.len())
        && name[name.len() - INCOMPLETE_MARK.len()..].eq_ignore_ascii_case(INCOMPLETE_MARK)
}

/// Same words, any blanks between them, any case (the files come from DOS).
pub(crate) fn same_words(text: &str, expected: &str) -> bool {
    let mut found = text.split_ascii_whitespace();
    let mut wanted = expected.split_ascii_whitespace();
    loop {
        match (found.next(), wanted.next()) {
            (None, None) => return true,
            (Some(a), Some(b)) if a.eq_ignore_ascii_case(b) => {}
            _ => return false,
        }
    }
}

fn is_rule(text: &str) -> bool {
    let text = text.trim();
    !text.is_empty() && text.bytes().all(|b| b == b'=')
}
