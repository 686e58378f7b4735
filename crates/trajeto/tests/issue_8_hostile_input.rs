//! Issue 8, hostile and huge input: files named in headers and definitions are never quoted
//! into messages, sizes are bounded, numbers stay physical and nothing non-finite is written,
//! and a target must be a pose.

mod common;

use std::process::Stdio;

use common::{
    assert_fails_with, assert_usage_error, command, example, finish_within, plan_example, run_in, stderr, stdout,
    with_slot,
};
use serde_json::Value;

/// Longest message a hostile input may provoke, bytes.
const SHORT: usize = 400;

fn assert_short_failure(o: &std::process::Output, pieces: &[&str]) {
    assert_fails_with(o, pieces);
    assert!(stderr(o).len() < SHORT, "{} bytes of stderr: {}", stderr(o).len(), &stderr(o)[..SHORT]);
}

/// A file whose lines must never reach a message.
const SECRET: &str = "root:$6$SECRET-HASH-LINE$xyz:19000:0:99999:7:::\n";

#[test]
fn files_named_in_headers_and_definitions_are_never_quoted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("shadow"), SECRET).unwrap();
    for entry in std::fs::read_dir(example("cells/thesis")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, d.join(path.file_name().unwrap())).unwrap();
    }
    let secret = d.join("shadow");
    let secret = secret.to_str().unwrap();
    plan_example(d, "chapter8/rectangle.toml", "r.ref");
    let planned = std::fs::read_to_string(d.join("r.ref")).unwrap();
    let header = with_slot(&with_slot(&planned, "modulo de atuacao", "NULO____"), "painel", secret);
    std::fs::write(d.join("leak.ref"), header).unwrap();
    let mut outputs = vec![run_in(d, &["check", "leak.ref", "--robot", "manutec-r3"], "")];
    // A COMPOSE child.
    let def = std::fs::read_to_string(example("cells/thesis/PAINEL31.DEF"))
        .unwrap()
        .replace("Cilind1.Def;", &format!("{secret};"));
    std::fs::write(d.join("EVIL.DEF"), def).unwrap();
    for args in [
        &["scene", "show", "EVIL.DEF"][..],
        &["scene", "compile", "EVIL.DEF", "-o", "x.json"],
        &["scene", "render", "EVIL.DEF", "-o", "x.svg"],
    ] {
        outputs.push(run_in(d, args, ""));
    }
    // A task, a robot and a cell that are not of their kind.
    std::fs::write(d.join("t.toml"), format!(
            "robot = \"{secret}\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n[[segment]]\nto = [600.0, 0.0, 1000.0, 0, 0, 0]\npath = \"linear\"\n"
        )).unwrap();
    outputs.push(run_in(d, &["plan", secret, "-o", "x.ref"], ""));
    outputs.push(run_in(d, &["plan", "t.toml", "-o", "x.ref"], ""));
    outputs.push(run_in(d, &["fk", "--robot", secret, "0", "0", "0", "0", "0", "0"], ""));
    outputs.push(run_in(d, &["scene", "show", secret], ""));
    outputs.push(run_in(d, &["info", secret, "--robot", "kraft"], ""));
    for o in &outputs {
        assert!(!o.status.success());
        let text = format!("{}{}", stderr(o), stdout(o));
        assert!(!text.contains("SECRET-HASH") && !text.contains("19000"), "{text}");
        assert!(text.contains("shadow"), "names the file: {text}");
    }
}

#[test]
fn a_one_mebibyte_token_gives_a_short_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // About a mebibyte, short enough for one batch line.
    let token = "7".repeat(1_000_000);
    let word = "x".repeat(1_000_000);
    std::fs::write(d.join("BIG.DEF"), format!("-- caixa\nPAVE\n-- POSICAO\n{token}\n0\n0\n")).unwrap();
    std::fs::write(d.join("WORD.DEF"), format!("-- caixa\nPAVE\n-- POSICAO\n{word}\n0\n0\n")).unwrap();
    std::fs::write(d.join("big.toml"), format!("robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n{word} = 1\n"))
        .unwrap();
    std::fs::write(d.join("big.ref"), format!("---   TRAJETORIA   ---\n{word}\n")).unwrap();
    assert_short_failure(&run_in(d, &["scene", "show", "BIG.DEF"], ""), &["BIG.DEF:4"]);
    assert_short_failure(&run_in(d, &["scene", "show", "WORD.DEF"], ""), &["WORD.DEF:4", "xxxxxxxx…"]);
    assert_short_failure(&run_in(d, &["plan", "big.toml", "-o", "x.ref"], ""), &["big.toml:3"]);
    assert_short_failure(&run_in(d, &["info", "big.ref", "--robot", "kraft"], ""), &["big.ref"]);
    // Batch lines: each answered in place, shortly.
    for (args, line) in [
        (&["fk", "--robot", "kraft", "--json"][..], format!("{{\"q_deg\":\"{word}\"}}\n")),
        (&["fk", "--robot", "kraft"][..], format!("{word}\n")),
        (&["ik", "--robot", "kraft", "--json"][..], format!("{{\"{word}\":1}}\n")),
    ] {
        let o = run_in(d, args, line);
        assert_eq!(o.status.code(), Some(1));
        assert!(stdout(&o).len() < SHORT, "{args:?}: {} bytes", stdout(&o).len());
        assert!(stdout(&o).contains("line 1"), "{}", stdout(&o));
    }
}

#[cfg(target_os = "linux")]
#[test]
fn endless_and_oversized_inputs_are_refused_quickly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("zero.toml"),
        "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\ncell = \"/dev/zero\"\n\n[[segment]]\nto = [600.0, 0.0, 1000.0, 0, 0, 0]\npath = \"linear\"\n",
    )
    .unwrap();
    for (args, pieces) in [
        (&["plan", "/dev/zero", "-o", "x.ref"][..], &["/dev/zero: not a regular file"][..]),
        (&["fk", "--robot", "/dev/zero", "0", "0", "0", "0", "0", "0"], &["/dev/zero: not a regular file"]),
        (&["plan", "zero.toml", "-o", "x.ref"], &["the task's `cell` = /dev/zero", "not a regular file"]),
        (&["check", "/dev/zero", "--robot", "kraft"], &["not a regular file"]),
    ] {
        let child = command(d, args).stdin(Stdio::null()).spawn().unwrap();
        assert_short_failure(&finish_within(child, 10), pieces);
    }
    let stdin = std::fs::File::open("/dev/zero").unwrap();
    let child = command(d, &["fk", "--robot", "kraft", "--json"]).stdin(stdin).spawn().unwrap();
    assert_short_failure(&finish_within(child, 10), &["standard input line 1: longer than 1048576 bytes"]);
    // A regular file larger than any hand-written file may be.
    let big = std::fs::File::create(d.join("huge.toml")).unwrap();
    big.set_len(17 << 20).unwrap();
    assert_short_failure(&run_in(d, &["plan", "huge.toml", "-o", "x.ref"], ""), &["huge.toml", "larger than"]);
    assert!(!d.join("x.ref").exists());
}

#[test]
fn a_cell_of_more_than_1000_entries_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut entries = String::from("robot = \"manutec-r3\"\n");
    for _ in 0..1001 {
        entries.push_str("[[panel]]\nshape = { sphere = { radius_mm = 1 } }\n");
    }
    std::fs::write(d.join("entries.toml"), entries).unwrap();
    for args in [&["scene", "show", "entries.toml"][..], &["scene", "compile", "entries.toml", "-o", "x.json"]] {
        assert_short_failure(&run_in(d, args, ""), &["entries.toml:2002", "more than 1000 entries"]);
    }
    assert!(!d.join("x.json").exists());
}

#[test]
fn the_iteration_budget_has_one_bound_everywhere() {
    let pose = ["--pose", "950", "-250", "1430", "0", "25", "30"];
    let args = |n: &'static str| [&["ik", "--robot", "manutec-r3", "--max-iterations", n][..], &pose].concat();
    assert_usage_error(&run(&args("1000000000")), &["max iterations", "100000"]);
    assert_usage_error(&run(&args("0")), &["max iterations"]);
    assert!(run(&args("100000")).status.success());
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.toml"),
        "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n[parameters]\nmax_iterations = 1000000000\n[[segment]]\nto = [600.0, 0.0, 1000.0, 0, 0, 0]\npath = \"linear\"\n",
    )
    .unwrap();
    assert_fails_with(&run_in(dir.path(), &["plan", "t.toml", "-o", "x.ref"], ""), &["max_iterations", "100000"]);
}

fn run(args: &[&str]) -> std::process::Output {
    common::run(args, "")
}

/// A `.def` of one sphere at `x` with `radius`.
fn sphere(x: &str, radius: &str) -> String {
    format!("-- s\nSPHERE\n-- POSICAO\n{x}\n0\n0\n-- ORIENTACAO\n0\n0\n0\n-- DIMENSOES\n{radius}\n")
}

#[test]
fn numbers_beyond_physical_ranges_are_refused_and_nothing_non_finite_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("FAR.DEF"), sphere("1e308", "10")).unwrap();
    std::fs::write(d.join("TINY.DEF"), sphere("0", "1e-320")).unwrap();
    for (file, pieces) in [
        ("FAR.DEF", &["FAR.DEF:4", "position x = 1e308", "±1e6 mm"][..]),
        ("TINY.DEF", &["TINY.DEF:12", "radius = 1e-320", "from 1e-6"]),
    ] {
        let path = d.join(file);
        for sub in [&["compile", "-o"][..], &["render", "-o"]] {
            let output = out.path().join(if sub[0] == "compile" { "x.json" } else { "x.svg" });
            let o = run(&["scene", sub[0], path.to_str().unwrap(), sub[1], output.to_str().unwrap()]);
            assert_short_failure(&o, pieces);
        }
    }
    let o = run(&["ik", "--robot", "manutec-r3", "--pose", "500", "-1e308", "1000", "0", "0", "0"]);
    assert_usage_error(&o, &["-1e308 mm, beyond ±1000000 mm"]);
    let o =
        common::run(&["ik", "--robot", "manutec-r3", "--json"], "{\"xyz_mm\":[500,-1e308,1000],\"rpy_deg\":[0,0,0]}\n");
    assert!(stdout(&o).contains("\"ok\":false") && stdout(&o).contains("-1e308 mm") && stdout(&o).len() < SHORT);
    std::fs::write(
        d.join("far.toml"),
        "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n[[segment]]\nto = [600.0, -1e308, 1000.0, 0, 0, 0]\npath = \"linear\"\n",
    )
    .unwrap();
    let report = out.path().join("far.json");
    let o = run_in(
        d,
        &["plan", "far.toml", "-o", out.path().join("far.ref").to_str().unwrap(), "--report", report.to_str().unwrap()],
        "",
    );
    assert_short_failure(&o, &["segment 1", "-1e308", "±1e6 mm"]);
    // Joints far out of any range are computed (and warned about) but never print 300 digits.
    let o = common::run(&["fk", "--robot", "manutec-r3", "--json"], "{\"q_deg\":[0,0,1e308,0,0,0]}\n");
    assert!(stderr(&o).contains("1.0000e308°") && stderr(&o).len() < SHORT, "{}", stderr(&o));
    assert!(!stdout(&o).contains("NaN") && !stdout(&o).contains("inf"));
    assert!(common::files_in(out.path()).is_empty(), "refused before anything was written");
}

#[test]
fn a_target_must_be_a_pose_and_both_batch_commands_reject_unknown_fields() {
    let lines = [
        ("[[2,0,0,500],[0,2,0,0],[0,0,2,1495],[0,0,0,1]]", "not orthonormal"),
        ("[[1,1,1,500],[1,1,1,0],[1,1,1,1495],[0,0,0,1]]", "not orthonormal"),
        ("[[-1,0,0,500],[0,1,0,0],[0,0,1,1495],[0,0,0,1]]", "a reflection"),
        ("[[1,0,0,500],[0,1,0,0],[0,0,1,1495],[5,5,5,5]]", "bottom row"),
    ];
    let input: String = lines.iter().map(|(t, _)| format!("{{\"T\":{t}}}\n")).collect();
    let o = common::run(
        &["ik", "--robot", "manutec-r3", "--json"],
        format!("{input}{{\"T\":[[1,0,0,500],[0,1,0,0],[0,0,1,1495],[0,0,0,1]]}}\n"),
    );
    let answers: Vec<Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(answers.len(), 5);
    for (i, (answer, (_, problem))) in answers.iter().zip(lines).enumerate() {
        assert_eq!(answer["ok"], false, "{answer}");
        let error = answer["error"].as_str().unwrap();
        assert!(error.starts_with(&format!("line {}: \"T\": ", i + 1)) && error.contains(problem), "{error}");
    }
    assert_eq!(answers[4]["ok"], true, "a rounded rotation is a pose");
    assert_eq!(o.status.code(), Some(1));
    for (args, line) in [
        (&["fk", "--robot", "manutec-r3", "--json"][..], "{\"q_deg\":[0,0,0,0,0,0],\"speed\":1}"),
        (&["ik", "--robot", "manutec-r3", "--json"][..], "{\"xyz_mm\":[500,0,1495],\"rpy_deg\":[0,0,0],\"speed\":1}"),
    ] {
        let o = common::run(args, format!("{line}\n"));
        let answer: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        assert_eq!(answer["ok"], false, "{args:?}");
        assert!(answer["error"].as_str().unwrap().contains("unknown field `speed`"), "{answer}");
        assert_eq!(o.status.code(), Some(1));
    }
}
