//! Positions in source text, for error messages that name a line and a column. Shared by
//! every TOML reader of the workspace (robots, tasks, cells).

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |nl| before.len() - nl - 1) + 1;
    (line, column)
}

/// Line and column where a TOML error starts (1, 1 when it has no position).
pub fn toml_error_position(text: &str, error: &toml::de::Error) -> (usize, usize) {
    error.span().map_or((1, 1), |s| line_column(text, s.start))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("ab", 0), (1, 1));
        assert_eq!(line_column("ab", 99), (1, 3));
    }
}
