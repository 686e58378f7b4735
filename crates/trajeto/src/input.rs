//! Joints and poses from the command line or, in batch mode, from standard input.

use std::io::{BufRead, IsTerminal, Read};

use trajeto_kin::{JointVector, Pose, Robot};

use crate::error::{CliError, CliResult};
use crate::output::{note, warn};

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

/// Calls `each(line_number, line)` for every non-blank line of standard input; an `Err`
/// from `each` is that line's failure, counted, and the next line is read. Telling a person
/// at a terminal that input is awaited.
pub fn for_each_stdin_line(what: &str, mut each: impl FnMut(usize, &str) -> CliResult<bool>) -> CliResult<Batch> {
    let stdin = std::io::stdin();
    if stdin.is_terminal() {
        note(&format!("reading {what} from standard input, one per line (Ctrl-D ends)"));
    }
    let mut lines = stdin.lock();
    let mut buf = Vec::new();
    let mut batch = Batch::default();
    let mut number = 0;
    loop {
        buf.clear();
        let read = (&mut lines).take(MAX_LINE_BYTES + 1).read_until(b'\n', &mut buf)?;
        if read == 0 {
            return Ok(batch);
        }
        number += 1;
        if buf.len() as u64 > MAX_LINE_BYTES {
            return Err(CliError::message(format!("standard input line {number}: longer than {MAX_LINE_BYTES} bytes")));
        }
        let line = std::str::from_utf8(&buf)
            .map_err(|_| CliError::message(format!("standard input line {number}: not UTF-8 text")))?
            .trim();
        if line.is_empty() {
            continue;
        }
        batch.lines += 1;
        if !each(number, line)? {
            batch.failed += 1;
        }
    }
}

/// Whitespace- or comma-separated numbers of a plain batch line.
pub fn numbers(line: &str) -> Result<Vec<f64>, String> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().map_err(|_| format!("`{}` is not a number", trajeto_io::excerpt(s))))
        .collect()
}
