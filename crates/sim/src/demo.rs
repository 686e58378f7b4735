//! The built-in demo: the Manutec R3 in the Simulation 3 cell (two panels, the pin), and its
//! pin-insertion task (§8.1.3). The files are embedded, so the demo runs from any directory;
//! they sit under `examples/` of the source they are laid over, where the repository keeps
//! them, so that a trajectory saved from the demo names files that exist in a checkout.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use trajeto_io::{Memory, Source};

/// The demo's task, relative to the source's root.
pub const DEMO_TASK: &str = "examples/chapter8/pin_insertion.toml";

const FILES: [(&str, &[u8]); 17] = trajeto_app::embedded![
    "examples/chapter8/pin_insertion.toml",
    "examples/cells/simulation3.toml",
    "examples/cells/tools/PINO.DEF",
    "examples/cells/thesis/CILIND1.DEF",
    "examples/cells/thesis/CILIND2.DEF",
    "examples/cells/thesis/CILIND3.DEF",
    "examples/cells/thesis/CILIND_D.DEF",
    "examples/cells/thesis/CILIND_E.DEF",
    "examples/cells/thesis/CILIND_H.DEF",
    "examples/cells/thesis/CILIND_I.DEF",
    "examples/cells/thesis/CILIND_M.DEF",
    "examples/cells/thesis/CILIND_S.DEF",
    "examples/cells/thesis/CILIND_V.DEF",
    "examples/cells/thesis/PAINEL31.DEF",
    "examples/cells/thesis/PAINEL5P.DEF",
    "examples/cells/thesis/PAINEL_1.DEF",
    "examples/cells/thesis/PAINEL_2.DEF",
];

/// The demo's files, each with its path from the repository's root.
pub fn demo_files() -> &'static [(&'static str, &'static [u8])] {
    &FILES
}

/// The demo's files laid over `below`, under `root` (where `below` reads relative paths
/// from: `.` for the current directory, or a bounded disk's root).
pub fn demo_source(below: Arc<dyn Source>, root: &Path) -> Memory {
    trajeto_app::lay_over(below, root, &FILES)
}

/// The demo task's path under `root`.
pub fn demo_task(root: &Path) -> PathBuf {
    root.join(DEMO_TASK)
}
