//! Joints and poses from the command line or, in batch mode, from standard input.

use std::io::{BufRead, IsTerminal, Read, Write};

use serde::Serialize;
use trajeto_io::short_message;
use trajeto_kin::{JointVector, Pose, Robot};

use crate::error::{CliError, CliResult};
use crate::output::{Out, note, warn};

/// Longest line of batch input, bytes: a line without an end (`/dev/zero`) is refused here
/// instead of filling the memory.
pub const MAX_LINE_BYTES: u64 = 1 << 20;

/// Checks a joint vector from the user: count, finiteness, and limits (a warning, or an
/// error with `strict`). `place` says where it came from in messages.
pub fn joints(robot: &Robot, q_deg: &[f64], strict: bool, place: &str) -> Result<JointVector, String> {
    let q = robot.joints_from_deg(q_deg).map_err(|e| format!("{place}: {e}"))?;
    if let Err(e) = robot.check_limits(&q) {
        if strict {
            return Err(format!("{place}: {e}"));
        }
        warn(&format!("{place}: {e}"));
    }
    Ok(q)
}

/// A pose from `x y z ψ θ φ` given by a user.
pub fn pose(v: &[f64]) -> Result<Pose, String> {
    let a: [f64; 6] = v.try_into().map_err(|_| format!("expected 6 numbers (x y z ψ θ φ), got {}", v.len()))?;
    Pose::try_from_array(a).map_err(|e| e.to_string())
}

/// What a batch command did with its input lines.
#[derive(Debug, Default)]
pub struct Batch {
    pub lines: usize,
    pub failed: usize,
}

impl Batch {
    /// An error when any line failed: every line was still answered, in order.
    pub fn outcome(&self) -> CliResult<()> {
        if self.failed == 0 {
            return Ok(());
        }
        Err(CliError::message(format!(
            "{} of {} input lines failed (each is answered in place)",
            self.failed, self.lines
        )))
    }
}

/// Answers every non-blank line of standard input with `answer(out, line)`, in order. A line
/// that `answer` refuses (`Ok(Err(message))`), or that is not UTF-8, is answered in place
/// with its message (a JSON `{"ok":false,"error":…}` with `json`), and the next line is read;
/// every message names its line. Reading stops early when the reader of standard output has
/// gone, and at a line longer than [`MAX_LINE_BYTES`]. A person at a terminal is told that
/// input is awaited.
pub fn for_each_stdin_line(
    what: &str,
    out: &mut Out,
    json: bool,
    mut answer: impl FnMut(&mut Out, &str) -> CliResult<Result<(), String>>,
) -> CliResult<Batch> {
    let stdin = std::io::stdin();
    if stdin.is_terminal() {
        note(&format!("reading {what} from standard input, one per line (Ctrl-D ends)"));
    }
    let mut lines = stdin.lock();
    let mut buf = Vec::new();
    let mut batch = Batch::default();
    let mut number = 0;
    while !out.is_closed() {
        buf.clear();
        let read = (&mut lines).take(MAX_LINE_BYTES + 1).read_until(b'\n', &mut buf)?;
        if read == 0 {
            break;
        }
        number += 1;
        if buf.len() as u64 > MAX_LINE_BYTES {
            return Err(CliError::message(format!("standard input line {number}: longer than {MAX_LINE_BYTES} bytes")));
        }
        let answered = match std::str::from_utf8(&buf).map(str::trim) {
            Ok("") => continue,
            Ok(line) => answer(out, line)?,
            Err(_) => Err("not UTF-8 text".to_string()),
        };
        batch.lines += 1;
        if let Err(message) = answered {
            batch.failed += 1;
            answer_failure(out, json, &format!("line {number}: {}", short_message(&message)))?;
        }
    }
    Ok(batch)
}

/// A line that could not be answered, as JSON.
#[derive(Serialize)]
struct Failed<'a> {
    ok: bool,
    error: &'a str,
}

/// A batch line's failure, in place of its answer.
fn answer_failure(out: &mut Out, json: bool, error: &str) -> CliResult<()> {
    if json {
        serde_json::to_writer(&mut *out, &Failed { ok: false, error })?;
        writeln!(out)?;
    } else {
        writeln!(out, "error: {error}")?;
    }
    Ok(())
}

/// Whitespace- or comma-separated numbers of a plain batch line.
pub fn numbers(line: &str) -> Result<Vec<f64>, String> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().map_err(|_| format!("`{}` is not a number", trajeto_io::excerpt(s))))
        .collect()
}
