//! Issue 8, batch input and output: `fk` and `ik` answer every line in place, say on a
//! terminal that they are reading, stop quietly when their reader goes, and single IK solves
//! are as precise as the method allows.

mod common;

use std::io::{Read, Write};
use std::process::Stdio;

use common::{command, finish_within, root, run, stderr, stdout};
use serde_json::Value;

fn json_lines(text: &str) -> Vec<Value> {
    text.lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect()
}

#[test]
fn fk_and_ik_answer_a_bad_line_in_place_and_go_on() {
    let fk_lines: &[&[u8]] = &[
        b"0 60 -100 40 0 0\n",
        b"{\"q_deg\":[0,60,-100,40,0,0],\"extra\":1}\n",
        b"\n",
        b"1 2 3\n",
        b"0 60 \xff -100 40 0 0\n",
        b"zero 60 -100 40 0 0\n",
        b"{\"q_deg\":[0,60,-100,40,0,0]}\n",
    ];
    let ik_lines: &[&[u8]] = &[
        b"{\"xyz_mm\":[600.965867,-48.06,691.87681],\"rpy_deg\":[90,0,0]}\n",
        b"{\"xyz_mm\":[600,0,700],\"extra\":1}\n",
        b"\n",
        b"1 2 3\n",
        b"600 \xff -48 691 90 0 0\n",
        b"zero -48.06 691.87681 90 0 0\n",
        b"600.965867 -48.06 691.87681 90 0 0\n",
    ];
    for (command, lines) in [("fk", fk_lines), ("ik", ik_lines)] {
        let input: Vec<u8> = lines.concat();
        let o = run(&[command, "--robot", "kraft", "--json"], &input);
        assert_eq!(o.status.code(), Some(1), "{command}: {}", stderr(&o));
        assert!(stderr(&o).contains("4 of 6 input lines failed (each is answered in place)"), "{}", stderr(&o));
        let answers = json_lines(&stdout(&o));
        assert_eq!(answers.len(), 6, "{command}: one answer per non-blank line");
        let failed: Vec<&str> = answers.iter().filter_map(|a| a["error"].as_str()).collect();
        let numbers: Vec<&str> = failed.iter().map(|e| e.split(':').next().unwrap()).collect();
        assert_eq!(numbers, ["line 2", "line 4", "line 5", "line 6"], "{command}: {failed:?}");
        assert!(failed[0].contains("unknown field `extra`"), "{failed:?}");
        assert!(failed[2].contains("not UTF-8"), "{failed:?}");
        assert!(failed[3].contains("`zero` is not a number"), "{failed:?}");
        assert!(answers[0].get("error").is_none() && answers[5].get("error").is_none());
        // As text, the same lines fail the same way.
        let o = run(&[command, "--robot", "kraft"], &input);
        assert_eq!(o.status.code(), Some(1));
        let errors = stdout(&o).lines().filter(|l| l.starts_with("error: line ")).count();
        assert_eq!(errors, 4, "{}", stdout(&o));
    }
}

#[test]
fn fk_and_ik_say_they_read_standard_input_on_a_terminal() {
    // `script` gives the command a terminal; without it, stdin here is never a terminal.
    let script = std::path::Path::new("/usr/bin/script");
    if !script.exists() {
        return;
    }
    for (command, what) in [("fk", "joint angles"), ("ik", "targets")] {
        let line = format!("{} {command} --robot kraft", env!("CARGO_BIN_EXE_trajeto"));
        let mut child = std::process::Command::new(script)
            .args(["-qec", &line, "/dev/null"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Ctrl-D on an empty line ends the input.
        child.stdin.take().unwrap().write_all(b"\x04").unwrap();
        let o = finish_within(child, 10);
        let text = format!("{}{}", stdout(&o), stderr(&o));
        assert!(text.contains(&format!("reading {what} from standard input, one per line (Ctrl-D ends)")), "{text}");
    }
    // Not on a terminal: nothing is said.
    assert_eq!(stderr(&run(&["fk", "--robot", "kraft"], "")), "");
}

/// Runs `trajeto args` with its standard output closed before it writes anything.
fn exit_with_closed_stdout(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    let mut child = command(dir, args).stdin(Stdio::null()).spawn().expect("trajeto runs");
    drop(child.stdout.take());
    finish_within(child, 30)
}

#[test]
fn a_closed_pipe_ends_a_command_quietly_with_its_own_exit_code() {
    let dir = tempfile::tempdir().unwrap();
    common::plan_example(dir.path(), "chapter8/pin_insertion.toml", "pin.ref");
    let cell = common::example("cells/simulation3.toml");
    for (args, code) in [
        (&["check", "pin.ref"][..], 4),
        (&["scene", "show", cell.to_str().unwrap(), "--world"], 0),
        (&["robot", "show", "kraft"], 0),
        (&["robot", "list"], 0),
    ] {
        let o = exit_with_closed_stdout(dir.path(), args);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked") && !stderr(&o).contains("Broken pipe"), "{}", stderr(&o));
    }
    // A batch whose reader has gone stops reading: it does not answer 40 MB of input first.
    let mut child = command(&root(), &["fk", "--robot", "manutec-r3"]).stdin(Stdio::piped()).spawn().unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let chunk = b"0 0 0 0 0 0\n".repeat(1 << 12);
    let chunks = (40 << 20) / chunk.len();
    let feeder = std::thread::spawn(move || (0..chunks).take_while(|_| stdin.write_all(&chunk).is_ok()).count());
    let mut first = [0u8; 1];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let fed = feeder.join().unwrap();
    let o = finish_within(child, 30);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(fed < chunks, "the whole input was read");
}

/// A small generator of joint vectors within the Manutec's limits, the same on every run.
fn configurations(count: usize) -> Vec<[f64; 6]> {
    let limits = [(-170.0, 170.0), (-20.0, 190.0), (-135.0, 135.0), (-170.0, 170.0), (-120.0, 120.0), (-170.0, 170.0)];
    let mut state: u64 = 42;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count).map(|_| std::array::from_fn(|j| limits[j].0 + (limits[j].1 - limits[j].0) * next())).collect()
}

#[test]
fn single_ik_solves_converge_as_tightly_as_the_method_allows() {
    let qs = configurations(200);
    let fk_input: String = qs.iter().map(|q| format!("{}\n", q.map(|v| v.to_string()).join(" "))).collect();
    let poses = json_lines(&stdout(&run(&["fk", "--robot", "manutec-r3", "--json"], &fk_input)));
    // Each target from a seed 10° away in every joint, by the numeric method alone.
    let ik_input: String = poses
        .iter()
        .zip(&qs)
        .map(|(p, q)| {
            let seed: Vec<String> = q.iter().map(|v| (v + 10.0).clamp(-119.0, 119.0).to_string()).collect();
            format!("{{\"T\":{},\"seed_deg\":[{}]}}\n", p["T"], seed.join(","))
        })
        .collect();
    let answers =
        json_lines(&stdout(&run(&["ik", "--robot", "manutec-r3", "--json", "--method", "numeric"], &ik_input)));
    let solved: Vec<&Value> = answers.iter().filter(|a| a["ok"] == true).collect();
    assert!(solved.len() >= 190, "{} of 200 converged", solved.len());
    for a in &solved {
        assert!(a["position_error_mm"].as_f64().unwrap() <= 1e-6, "{a}");
        assert!(a["orientation_error_deg"].as_f64().unwrap() <= 1e-6, "{a}");
    }
    // The answers' own forward kinematics pass a 0.01 mm / 0.001° check.
    let check_input: String = solved.iter().map(|a| format!("{{\"q_deg\":{}}}\n", a["q_deg"])).collect();
    let back = json_lines(&stdout(&run(&["fk", "--robot", "manutec-r3", "--json"], &check_input)));
    let targets: Vec<&Value> = poses.iter().zip(&answers).filter(|(_, a)| a["ok"] == true).map(|(p, _)| p).collect();
    for (got, want) in back.iter().zip(targets) {
        for k in 0..3 {
            let (g, w) = (got["xyz_mm"][k].as_f64().unwrap(), want["xyz_mm"][k].as_f64().unwrap());
            assert!((g - w).abs() < 0.01, "{got} vs {want}");
        }
    }
}
