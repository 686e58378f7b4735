//! Fuzz pass of the task and trajectory parsers: the example tasks and the test `.ref` and
//! `.esp` files, mutated, give a value or a short error, never a panic (issue 8).

use std::path::Path;

use proptest::prelude::*;
use trajeto_io::fuzz::{assert_bounded, config, mutated, seeds_in};
use trajeto_io::{Memory, message_chain};
use trajeto_plan::Task;
use trajeto_plan::trajectory::{SpatialTrace, Trajectory};

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tasks() -> Vec<Vec<u8>> {
    [seeds_in(&root().join("examples/chapter5"), &["toml"]), seeds_in(&root().join("examples/chapter8"), &["toml"])]
        .concat()
}

fn tables(extension: &str) -> Vec<Vec<u8>> {
    seeds_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data"), &[extension])
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_mutated_task_gives_a_task_or_a_short_error(bytes in mutated(tasks())) {
        let source = Memory::new().with_file("task.toml", bytes);
        match Task::load_from(&source, Path::new("task.toml")) {
            // The robot and cell it names are read through the same source.
            Ok(task) => if let Err(e) = task.load_robot_from(&source, "task.toml") {
                assert_bounded(&message_chain(&e));
            },
            Err(e) => assert_bounded(&message_chain(&e)),
        }
    }

    #[test]
    fn a_mutated_ref_gives_a_trajectory_or_a_short_error(bytes in mutated(tables("ref"))) {
        let source = Memory::new().with_file("t.ref", bytes);
        match Trajectory::read_ref_from(&source, Path::new("t.ref")) {
            // What was read writes back, or says why not.
            Ok(t) => if let Err(e) = t.ref_file(Path::new("out.ref"), Default::default()) {
                assert_bounded(&message_chain(&e));
            },
            Err(e) => assert_bounded(&message_chain(&e)),
        }
    }

    #[test]
    fn a_mutated_esp_gives_a_trace_or_a_short_error(bytes in mutated(tables("esp"))) {
        let source = Memory::new().with_file("t.esp", bytes);
        if let Err(e) = SpatialTrace::read_esp_from(&source, Path::new("t.esp")) {
            assert_bounded(&message_chain(&e));
        }
    }
}
