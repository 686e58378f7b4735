//! The built-in Kraft cell: the Kraft with its gripper (`examples/cells/tools/GARRA.DEF`) in
//! front of a valve panel (`examples/cells/kraft/`), as `examples/cells/kraft.toml` lays
//! them out. The files are embedded, so the supervisor guards against a real cell from any
//! directory; they sit under `examples/` of the source they are laid over, as in the
//! repository, so that a file saved beside them names files that exist in a checkout.

use std::path::Path;
use std::sync::Arc;

use trajeto_io::{Memory, Source};
use trajeto_scene::Cell;

use crate::AppError;

/// The cell file, relative to the source's root.
pub const KRAFT_CELL: &str = "examples/cells/kraft.toml";

/// Files of the repository embedded in the binary, each with its path from the repository's
/// root: `embedded!["examples/…", …]` in a crate's `src/` (the paths are read from three
/// folders up, the workspace's root).
#[macro_export]
macro_rules! embedded {
    ($($path:literal),* $(,)?) => {
        [$(($path, include_bytes!(concat!("../../../", $path)) as &[u8])),*]
    };
}

/// `files` (embedded with [`embedded!`]) laid over `below`, under `root` (where `below` reads
/// relative paths from: `.` for the current directory, or a bounded disk's root).
pub fn lay_over(below: Arc<dyn Source>, root: &Path, files: &[(&str, &[u8])]) -> Memory {
    let mut memory = Memory::over(below);
    for (path, bytes) in files {
        memory.insert(root.join(path), bytes.to_vec());
    }
    memory
}

const FILES: [(&str, &[u8]); 13] = embedded![
    "examples/cells/kraft.toml",
    "examples/cells/tools/GARRA.DEF",
    "examples/cells/tools/GARRA_P.DEF",
    "examples/cells/tools/GARRA_C.DEF",
    "examples/cells/tools/GARRA_1.DEF",
    "examples/cells/tools/GARRA_2.DEF",
    "examples/cells/kraft/PAINEL_K.DEF",
    "examples/cells/kraft/PLACA_K.DEF",
    "examples/cells/kraft/VALV_K1.DEF",
    "examples/cells/kraft/VALV_K2.DEF",
    "examples/cells/kraft/VALV_K3.DEF",
    "examples/cells/kraft/HASTE_K.DEF",
    "examples/cells/kraft/VOLANT_K.DEF",
];

/// The Kraft cell's files, each with its path from the repository's root.
pub fn kraft_cell_files() -> &'static [(&'static str, &'static [u8])] {
    &FILES
}

/// The Kraft cell's files laid over `below`, under `root` (where `below` reads relative
/// paths from: `.` for the current directory, or a bounded disk's root).
pub fn kraft_cell_source(below: Arc<dyn Source>, root: &Path) -> Memory {
    lay_over(below, root, &FILES)
}

/// The built-in Kraft cell, read from the embedded files alone; its
/// [`file`](Cell::file) is [`KRAFT_CELL`].
pub fn kraft_cell() -> Result<Cell, AppError> {
    let source = kraft_cell_source(Arc::new(Memory::new()), Path::new(""));
    Ok(Cell::load_from(&source, Path::new(KRAFT_CELL))?)
}

#[cfg(test)]
mod tests {
    use trajeto_scene::Role;

    #[test]
    fn the_kraft_cell_has_its_gripper_and_its_panel() {
        let cell = super::kraft_cell().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(cell.robot.as_deref(), Some("kraft"));
        assert!(cell.tool().is_some());
        assert_eq!(cell.with_role(Role::Panel).count(), 1);
    }
}
