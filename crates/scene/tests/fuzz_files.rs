//! Fuzz pass of the cell and definition file parsers: the example cells and `.def` files,
//! mutated, give a scene or a short error, never a panic (issue 8). The files a mutated
//! cell or definition names are read from the examples, as they would be on disk.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use proptest::prelude::*;
use trajeto_io::fuzz::{assert_bounded, config, mutated, seeds_in};
use trajeto_io::{Disk, Memory, message_chain};
use trajeto_scene::{Cell, read_def_from};

fn cells_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cells")
}

fn defs() -> Vec<Vec<u8>> {
    [seeds_in(&cells_dir().join("thesis"), &["def"]), seeds_in(&cells_dir().join("tools"), &["def"])].concat()
}

/// `bytes` laid over the disk at `path`.
fn over_disk(path: &Path, bytes: Vec<u8>) -> Memory {
    Memory::over(Arc::new(Disk::unbounded())).with_file(path, bytes)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_mutated_cell_gives_a_cell_or_a_short_error(bytes in mutated(seeds_in(&cells_dir(), &["toml"]))) {
        let path = cells_dir().join("fuzzed.toml");
        let source = over_disk(&path, bytes);
        match Cell::load_from(&source, &path) {
            // A cell that reads also compiles to finite numbers.
            Ok(cell) => {
                let json = serde_json::to_string(&cell.compile()).expect("JSON");
                prop_assert!(!json.contains("null"), "{}", json);
            }
            Err(e) => assert_bounded(&message_chain(&e)),
        }
    }

    #[test]
    fn a_mutated_definition_gives_an_object_or_a_short_error(bytes in mutated(defs())) {
        let path = cells_dir().join("thesis/FUZZED.DEF");
        let source = over_disk(&path, bytes);
        if let Err(e) = read_def_from(&source, &path) {
            assert_bounded(&message_chain(&e));
        }
    }
}
