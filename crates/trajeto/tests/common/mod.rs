//! Running the `trajeto` binary from tests.

#![allow(dead_code)] // each test file uses its own part of these helpers

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An example file by its path under `examples/`.
pub fn example(path: &str) -> PathBuf {
    root().join("examples").join(path)
}

/// Runs `trajeto` with `args` in `dir`, feeding `stdin`.
pub fn run_in(dir: &Path, args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trajeto"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the trajeto binary runs");
    child.stdin.take().expect("stdin").write_all(stdin.as_bytes()).expect("stdin is written");
    child.wait_with_output().expect("trajeto finishes")
}

pub fn run(args: &[&str], stdin: &str) -> Output {
    run_in(&root(), args, stdin)
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts a failure with a non-zero exit whose message contains every piece.
pub fn assert_fails_with(o: &Output, pieces: &[&str]) {
    assert!(!o.status.success(), "expected failure, got success: {}", stdout(o));
    let text = format!("{}{}", stderr(o), stdout(o));
    for p in pieces {
        assert!(text.contains(p), "message lacks `{p}`:\n{text}");
    }
    assert!(!text.contains("panicked"), "{text}");
}

/// Asserts a usage error: exit 2, and a message with every piece.
pub fn assert_usage_error(o: &Output, pieces: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "expected a usage error (exit 2): {}{}", stderr(o), stdout(o));
    assert_fails_with(o, pieces);
}
