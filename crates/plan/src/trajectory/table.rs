//! The table of points after the header: a line of column names, then six numbers per line.
//! `.ref` and `.esp` share it and differ only in the column names.

use std::io::{self, Write};
use std::path::Path;

use trajeto_io::excerpt;

use super::TrajectoryFileError;
use super::decimal::push_fixed4;
use super::header::{Header, same_words};

/// Numbers per line.
pub(crate) const COLUMNS: usize = 6;

/// Token after the six numbers that marks a point flagged by the collision checker, written
/// only when asked for ([`super::RefStyle::Marked`]). Legacy files never have it, so they
/// read and write back unchanged.
pub(crate) const COLLIDING_MARK: &str = "*";

/// Values are left-aligned and padded to this width, with at least one blank between columns
/// (`0.0000  ` and `-0.0573 ` are both eight characters, as in Annex XI).
const CELL_WIDTH: usize = 8;

/// Flush the output buffer to the writer when it reaches this size.
const CHUNK_BYTES: usize = 1 << 16;

/// The column names of a table: `R1 … R6` or `X Y Z - - -`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Columns(pub(crate) &'static str);

pub(crate) const JOINT_COLUMNS: Columns = Columns("R1      R2      R3      R4      R5      R6");
pub(crate) const SPACE_COLUMNS: Columns = Columns("X       Y       Z       -       -       -");

/// What a trajectory file holds, before it is given its type.
#[derive(Debug)]
pub(crate) struct Table {
    pub(crate) header: Header,
    pub(crate) rows: Vec<[f64; COLUMNS]>,
    pub(crate) colliding: Vec<bool>,
}

/// Parses a whole file. Blank lines (and a DOS end-of-file `^Z`) are skipped anywhere; line
/// numbers in errors are the file's.
pub(crate) fn parse(text: &str, file: &Path, columns: Columns) -> Result<Table, TrajectoryFileError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line))
        .filter(|(_, line)| !line.trim_matches(|c: char| c.is_ascii_whitespace() || c == '\u{1a}').is_empty());
    // Only needed to report a file that ends too early.
    let end_line = || text.lines().count() + 1;
    let header = Header::parse(&mut lines, file, end_line)?;
    let (n, names) = lines.next().ok_or_else(|| TrajectoryFileError::Truncated {
        file: file.to_path_buf(),
        line: end_line(),
        expected: columns.0,
    })?;
    if !same_words(names, columns.0) {
        return Err(TrajectoryFileError::Header {
            file: file.to_path_buf(),
            line: n,
            expected: columns.0,
            found: excerpt(names),
        });
    }

    let estimate = text.len() / (CELL_WIDTH * COLUMNS);
    let mut rows = Vec::with_capacity(estimate);
    let mut colliding = Vec::with_capacity(estimate);
    for (n, line) in lines {
        let (row, flag) = parse_row(line, n, file)?;
        rows.push(row);
        colliding.push(flag);
    }
    Ok(Table { header, rows, colliding })
}

fn parse_row(line: &str, n: usize, file: &Path) -> Result<([f64; COLUMNS], bool), TrajectoryFileError> {
    let mut row = [0.0; COLUMNS];
    let mut tokens = line.split_ascii_whitespace();
    let mut count = 0;
    for (column, slot) in row.iter_mut().enumerate() {
        let Some(token) = tokens.next() else { break };
        count += 1;
        let value: f64 = token.parse().map_err(|_| TrajectoryFileError::BadNumber {
            file: file.to_path_buf(),
            line: n,
            column: column + 1,
            text: excerpt(token),
        })?;
        if !value.is_finite() {
            return Err(TrajectoryFileError::NonFinite {
                file: file.to_path_buf(),
                line: n,
                column: column + 1,
                text: excerpt(token),
            });
        }
        *slot = value;
    }
    let flag = match tokens.next() {
        None => false,
        Some(COLLIDING_MARK) if count == COLUMNS => true,
        Some(token) if count == COLUMNS && token.parse::<f64>().is_err() => {
            return Err(TrajectoryFileError::BadMark { file: file.to_path_buf(), line: n, text: excerpt(token) });
        }
        Some(_) => {
            count += 1;
            false
        }
    };
    let extra = tokens.count();
    if count != COLUMNS || extra > 0 {
        return Err(TrajectoryFileError::ColumnCount {
            file: file.to_path_buf(),
            line: n,
            expected: COLUMNS,
            found: count + extra,
        });
    }
    Ok((row, flag))
}

/// A table to write, borrowed from a trajectory or a spatial trace. Rows narrower than the
/// six columns are padded with zeros (the `- - -` columns of an `.esp`).
#[derive(Debug)]
pub(crate) struct TableRef<'a, const N: usize> {
    pub(crate) header: &'a Header,
    pub(crate) columns: Columns,
    pub(crate) rows: &'a [[f64; N]],
    pub(crate) colliding: &'a [bool],
    /// Append the colliding mark to flagged rows (an extension; off for legacy files).
    pub(crate) marks: bool,
}

impl<const N: usize> TableRef<'_, N> {
    /// Everything that could make the text unreadable is caught before a byte is written.
    pub(crate) fn validate(&self, file: &Path) -> Result<(), TrajectoryFileError> {
        self.header.validate(file)?;
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(column) = row.iter().position(|v| !v.is_finite()) {
                return Err(TrajectoryFileError::NonFiniteValue {
                    file: file.to_path_buf(),
                    point: i + 1,
                    column: column + 1,
                    value: row[column],
                });
            }
        }
        Ok(())
    }

    /// Writes a table [`TableRef::validate`] accepted.
    pub(crate) fn write(&self, out: &mut dyn Write) -> io::Result<()> {
        let mut buffer = Vec::with_capacity(CHUNK_BYTES + 256);
        self.header.write(&mut buffer);
        buffer.extend_from_slice(self.columns.0.as_bytes());
        buffer.push(b'\n');
        for (row, &colliding) in self.rows.iter().zip(self.colliding) {
            for column in 0..COLUMNS {
                let start = buffer.len();
                push_fixed4(&mut buffer, row.get(column).copied().unwrap_or(0.0));
                if column + 1 < COLUMNS {
                    let pad = CELL_WIDTH.saturating_sub(buffer.len() - start).max(1);
                    buffer.extend(std::iter::repeat_n(b' ', pad));
                }
            }
            if colliding && self.marks {
                buffer.push(b' ');
                buffer.extend_from_slice(COLLIDING_MARK.as_bytes());
            }
            buffer.push(b'\n');
            if buffer.len() >= CHUNK_BYTES {
                out.write_all(&buffer)?;
                buffer.clear();
            }
        }
        out.write_all(&buffer)?;
        out.flush()
    }
}
