//! Fuzz pass of the batch-line parsers of `fk` and `ik`: mutated lines of both kinds (JSON
//! and plain numbers) are each answered in place, in order, with an answer or a short error
//! naming the line, never a panic (issue 8). A process runs per case, so this pass runs a
//! sixteenth of the cases of the library parsers' passes, each of up to 32 lines.

mod common;

use proptest::prelude::*;
use serde_json::Value;
use trajeto_io::fuzz::{assert_bounded, config, mutated};

const FK_LINES: &[&str] = &["{\"q_deg\":[0,60,-100,40,0,0]}", "0 60 -100 40 0 0", "0, 90, 0, 0, 0, 0"];
const IK_LINES: &[&str] = &[
    "{\"xyz_mm\":[600.966,-48.06,691.877],\"rpy_deg\":[90,0,0],\"seed_deg\":[0,60,-100,40,0,0]}",
    "{\"T\":[[1,0,0,600.966],[0,0,-1,-48.06],[0,1,0,691.877],[0,0,0,1]]}",
    "600.966 -48.06 691.877 90 0 0",
];

/// Up to 32 mutated lines, one input.
fn input(seeds: &[&str]) -> impl Strategy<Value = Vec<u8>> {
    let seeds: Vec<Vec<u8>> = seeds.iter().map(|s| s.as_bytes().to_vec()).collect();
    prop::collection::vec(mutated(seeds), 1..32).prop_map(|lines| lines.join(&b'\n'))
}

/// The lines `trajeto` answers: all but the blank ones.
fn answered_lines(input: &[u8]) -> usize {
    input.split(|&b| b == b'\n').filter(|l| std::str::from_utf8(l).map_or(true, |l| !l.trim().is_empty())).count()
}

fn check(command: &str, input: &[u8]) -> Result<(), TestCaseError> {
    let o = common::run(&[command, "--robot", "kraft", "--json"], input);
    let answers: Vec<Value> =
        common::stdout(&o).lines().map(|l| serde_json::from_str(l).expect("one JSON object per line")).collect();
    prop_assert_eq!(answers.len(), answered_lines(input), "{}", common::stderr(&o));
    let failed: Vec<&str> = answers.iter().filter_map(|a| a["error"].as_str()).collect();
    for error in &failed {
        prop_assert!(error.starts_with("line "), "{}", error);
        assert_bounded(error);
    }
    prop_assert_eq!(o.status.code(), Some(if failed.is_empty() { 0 } else { 1 }), "{}", common::stderr(&o));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: config().cases / 16, ..config() })]

    #[test]
    fn every_mutated_fk_line_is_answered_in_place(bytes in input(FK_LINES)) {
        check("fk", &bytes)?;
    }

    #[test]
    fn every_mutated_ik_line_is_answered_in_place(bytes in input(IK_LINES)) {
        check("ik", &bytes)?;
    }
}
