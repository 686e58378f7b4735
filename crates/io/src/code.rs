//! What an error is, exactly: a stable snake_case id and the values its message is made of,
//! for a caller that words the error itself (a page in the operator's language) rather than
//! showing the English message. Every error type of the workspace has a `code()` beside its
//! `kind()`.

use std::path::Path;

/// One value of an error's message.
#[derive(Debug, Clone, PartialEq)]
pub enum Param {
    Text(String),
    Number(f64),
    Count(u64),
}

/// An error's id (snake_case; the console's README lists them) and its params, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorCode {
    pub id: &'static str,
    pub params: Vec<(&'static str, Param)>,
}

impl ErrorCode {
    pub fn new(id: &'static str) -> Self {
        Self { id, params: Vec::new() }
    }

    pub fn text(mut self, name: &'static str, value: impl std::fmt::Display) -> Self {
        self.params.push((name, Param::Text(value.to_string())));
        self
    }

    pub fn path(self, name: &'static str, path: &Path) -> Self {
        self.text(name, path.display())
    }

    pub fn number(mut self, name: &'static str, value: f64) -> Self {
        self.params.push((name, Param::Number(value)));
        self
    }

    pub fn count(mut self, name: &'static str, value: usize) -> Self {
        self.params.push((name, Param::Count(value as u64)));
        self
    }

    /// `beyond_limit` {joint (1-based), value_deg, min_deg, max_deg}: a joint value outside
    /// its limits, as the kinematics, a session and the control loop refuse it.
    pub fn beyond_limit(joint: usize, value_deg: f64, min_deg: f64, max_deg: f64) -> Self {
        Self::new("beyond_limit")
            .count("joint", joint)
            .number("value_deg", value_deg)
            .number("min_deg", min_deg)
            .number("max_deg", max_deg)
    }

    /// `bad_file` {path, problem, line?}: a file that does not read as its format, with
    /// `message` (the error's whole message) stripped of the `path:line:column:` it starts with.
    pub fn bad_file(path: &str, line: Option<usize>, message: &str) -> Self {
        let problem = message.strip_prefix(path).map_or(message, |rest| {
            let rest = rest.trim_start_matches(|c: char| c == ':' || c.is_ascii_digit());
            rest.trim_start()
        });
        let code = Self::new("bad_file").text("path", path).text("problem", problem);
        match line {
            Some(line) => code.count("line", line),
            None => code,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_file_keeps_its_problem_without_the_place() {
        let code = ErrorCode::bad_file("a/b.def", Some(3), "a/b.def:3:7: missing the radius");
        assert_eq!(code.id, "bad_file");
        assert_eq!(code.params[1], ("problem", Param::Text("missing the radius".into())));
        assert_eq!(code.params[2], ("line", Param::Count(3)));
    }
}
