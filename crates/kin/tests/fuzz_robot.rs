//! Fuzz pass of the robot description parser: the built-in and example descriptions,
//! mutated, give a robot or a short error, never a panic (issue 8).

use std::path::Path;

use proptest::prelude::*;
use trajeto_io::fuzz::{assert_bounded, config, mutated, seeds_in};
use trajeto_io::{Memory, message_chain};
use trajeto_kin::Robot;

fn seeds() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    [seeds_in(&root.join("robots"), &["toml"]), seeds_in(&root.join("examples/robots"), &["toml"])].concat()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_mutated_description_gives_a_robot_or_a_short_error(bytes in mutated(seeds())) {
        let source = Memory::new().with_file("robot.toml", bytes);
        if let Err(e) = Robot::load_from(&source, "robot.toml") {
            assert_bounded(&message_chain(&e));
        }
    }
}
