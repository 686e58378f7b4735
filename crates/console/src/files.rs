//! The files in the root, for the home page: each with the page that opens it.

use std::path::{Path, PathBuf};

use serde::Serialize;
use trajeto_io::Source;

/// Most files listed; a root with more (a home directory, say) is cut.
const MAX_LISTED: usize = 2_000;

/// Deepest directory listed below the root.
const MAX_DEPTH: usize = 6;

/// How much of a `.toml` file is read to tell a task from a cell.
const SNIFF_BYTES: u64 = 1 << 20;

/// What a file is, by which the home page sends it to a page.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FileKind {
    /// A joint trajectory (`.ref`): Simula.
    Trajectory,
    /// A spatial trace (`.esp`).
    Trace,
    /// A task program (`.toml` with segments): Trajeto.
    Task,
    /// A cell (`.toml` with objects): Obstáculo.
    Cell,
    /// An object definition (`.def`): Obstáculo.
    Definition,
    /// Anything else (a robot description, say).
    Other,
}

/// One listed file.
#[derive(Debug, Clone, Serialize)]
pub struct Listed {
    /// Relative to the root, with `/`.
    pub path: String,
    pub kind: FileKind,
    /// Read from the program (the disk has no such file): read-only.
    pub built_in: bool,
}

/// A relative path as the page shows it: with `/`.
fn shown(relative: &Path) -> String {
    relative.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// The kind of `path`, by its extension and, for TOML, its tables.
pub fn kind_of(source: &dyn Source, path: &Path) -> FileKind {
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("ref") => FileKind::Trajectory,
        Some("esp") => FileKind::Trace,
        Some("def") => FileKind::Definition,
        Some("toml") => {
            let text =
                source.read(path, SNIFF_BYTES).map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
            let has = |table: &str| text.lines().any(|l| l.trim_start().starts_with(table));
            if has("[[segment]]") {
                FileKind::Task
            } else if ["[tool]", "[[panel]]", "[[obstacle]]", "[module]", "[mobile_base]"].iter().any(|t| has(t)) {
                FileKind::Cell
            } else {
                FileKind::Other
            }
        }
        _ => FileKind::Other,
    }
}

/// The trajectories, tasks, cells and definitions under `root` (hidden directories,
/// `target` and `node_modules` left out; symbolic links not followed) and `built_in` (files
/// the program has and the disk does not), sorted.
pub fn list(source: &dyn Source, root: &Path, built_in: &[PathBuf]) -> Vec<Listed> {
    let mut found = Vec::new();
    let mut pending: Vec<(PathBuf, usize)> = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.filter_map(Result::ok) {
            let name = entry.file_name().to_string_lossy().into_owned();
            let Ok(file_type) = entry.file_type() else { continue };
            if name.starts_with('.') || file_type.is_symlink() {
                continue;
            }
            let path = entry.path();
            if file_type.is_dir() {
                if depth < MAX_DEPTH && name != "target" && name != "node_modules" {
                    pending.push((path, depth + 1));
                }
            } else if found.len() < MAX_LISTED {
                let kind = kind_of(source, &path);
                if kind != FileKind::Other
                    && let Ok(relative) = path.strip_prefix(root)
                {
                    found.push(Listed { path: shown(relative), kind, built_in: false });
                }
            }
        }
    }
    for path in built_in {
        if let Ok(relative) = path.strip_prefix(root) {
            found.push(Listed { path: shown(relative), kind: kind_of(source, path), built_in: true });
        }
    }
    found.sort_by(|a, b| a.path.cmp(&b.path));
    found
}
