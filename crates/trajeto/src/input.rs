//! Reading joints and poses from the command line or, in batch mode, from standard input.

use std::io::BufRead;

use miette::{IntoDiagnostic, Result, miette};
use trajeto_kin::{JointVector, Robot};

/// Checks a joint vector from the user: count, finiteness, and limits (a warning, or an
/// error with `strict`). `place` says where it came from in messages.
pub fn joints(robot: &Robot, q_deg: &[f64], strict: bool, place: &str) -> Result<JointVector> {
    let q = robot.joints_from_deg(q_deg).map_err(|e| miette!("{place}: {e}"))?;
    if let Err(e) = robot.check_limits(&q) {
        if strict {
            return Err(miette!("{place}: {e}"));
        }
        warn(&format!("{place}: {e}"));
    }
    Ok(q)
}

/// A warning on standard error.
#[allow(clippy::print_stderr)]
pub fn warn(message: &str) {
    eprintln!("warning: {message}");
}

/// Calls `each(line_number, line)` for every non-blank line of standard input.
pub fn for_each_stdin_line(mut each: impl FnMut(usize, &str) -> Result<()>) -> Result<()> {
    let stdin = std::io::stdin();
    let mut lines = stdin.lock();
    let mut buf = String::new();
    let mut number = 0;
    loop {
        buf.clear();
        if lines.read_line(&mut buf).into_diagnostic()? == 0 {
            return Ok(());
        }
        number += 1;
        let line = buf.trim();
        if !line.is_empty() {
            each(number, line)?;
        }
    }
}

/// Whitespace- or comma-separated numbers of a plain batch line; the caller names the line.
pub fn numbers(line: &str) -> Result<Vec<f64>, String> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().map_err(|_| format!("`{s}` is not a number")))
        .collect()
}
