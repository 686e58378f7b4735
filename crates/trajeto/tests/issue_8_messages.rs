//! Issue 8, "errors that don't help": why a target is out of reach, bare file names, the
//! messages of bad tasks, usage errors that exit 2, and the wording of counts.

mod common;

use std::path::Path;

use common::{assert_fails_with, assert_usage_error, example, plan_example, run_in, stderr, stdout};

/// A one-segment task for the Manutec to `to`, with extra `[parameters]` or tables before.
fn task(dir: &Path, name: &str, before: &str, to: &str) {
    let text = format!(
        "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n{before}\n[[segment]]\nto = {to}\npath = \"linear\"\n"
    );
    std::fs::write(dir.join(name), text).expect("the task is written");
}

#[test]
fn an_unreachable_target_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    task(d, "far.toml", "", "[3000.0, 0.0, 1000.0, 0, 90, 0]");
    task(d, "limit.toml", "[joint_limits]\nR1 = [-10.0, 10.0]\n", "[500.0, 500.0, 1200.0, 0, 0, 0]");
    task(d, "narrow.toml", "", "[1250.0, 0.0, 700.0, 0, 0, 0]");
    let cases = [
        ("far.toml", "beyond_reach", "mm beyond the arm's reach"),
        ("limit.toml", "joint_limits", "joint limits are binding (J1 held at a limit)"),
        ("narrow.toml", "narrow_miss", "missed by little more than the tolerance"),
    ];
    for (file, kind, words) in cases {
        let o = run_in(d, &["plan", file, "-o", "x.ref", "--report", "x.json"], "");
        assert_eq!(o.status.code(), Some(3), "{file}: {}", stderr(&o));
        assert!(stdout(&o).contains(words), "{file}: {}", stdout(&o));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("x.json")).unwrap()).unwrap();
        let cause = &report["failure"]["cause"];
        assert_eq!(cause["kind"], kind, "{file}: {cause}");
        if kind == "beyond_reach" {
            // The Manutec reaches about 1.3 m from its shoulder: 3 m is 1.7 m beyond.
            let beyond = cause["distance_mm"].as_f64().unwrap();
            assert!((1600.0..1800.0).contains(&beyond), "{beyond} mm");
        }
    }
}

#[test]
fn bare_file_names_are_found_in_the_current_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for entry in std::fs::read_dir(example("cells/thesis")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, d.join(path.file_name().unwrap())).unwrap();
    }
    let o = run_in(d, &["scene", "show", "PAINEL31.DEF"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("Painel31/Cilindro Superior"), "{}", stdout(&o));
    let o = run_in(d, &["scene", "compile", "PAINEL31.DEF", "-o", "p.json"], "");
    assert!(stdout(&o).starts_with("4 primitives: p.json"), "{}{}", stdout(&o), stderr(&o));
    assert!(run_in(d, &["scene", "render", "PAINEL31.DEF", "-o", "p.svg"], "").status.success());
    assert!(run_in(d, &["scene", "collide", "PAINEL_2.DEF", "CILIND_M.DEF"], "").status.code() == Some(4));
}

#[test]
fn bad_tasks_are_told_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let to = "[600.0, 0.0, 1000.0, 0, 0, 0]";
    std::fs::write(
        d.join("spline.toml"),
        format!("robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n[[segment]]\nto = {to}\npath = \"spline\"\n"),
    )
    .unwrap();
    task(d, "divisions.toml", "[parameters]\ndivisions = -5\n", to);
    task(d, "cell.toml", "cell = \"nocell.toml\"\n", to);
    std::fs::write(
        d.join("latin1.toml"),
        b"robot = \"manutec-r3\"\n# ORIENTA\xc7\xc3O\nstart_deg = [0, 0, 0, 0, 0, 0]\n",
    )
    .unwrap();
    let cases: [(&str, &[&str]); 4] = [
        ("spline.toml", &["spline.toml:5:8", "`spline`", "linear", "semicircle", "arc", "circle"]),
        ("divisions.toml", &["divisions.toml:4:", "`divisions` must be a whole number from 1, not -5"]),
        ("cell.toml", &["cell.toml: the task's `cell` = nocell.toml", "nocell.toml: no such file"]),
        ("latin1.toml", &["latin1.toml:2: not UTF-8 text"]),
    ];
    for (file, pieces) in cases {
        let o = run_in(d, &["plan", file, "-o", "x.ref"], "");
        assert_eq!(o.status.code(), Some(1), "{file}");
        assert_fails_with(&o, pieces);
        assert!(!stderr(&o).contains("untagged") && !stderr(&o).contains("expected usize"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("./nocell"), "{}", stderr(&o));
    }
}

#[test]
fn values_out_of_their_list_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan_example(d, "chapter8/rectangle.toml", "r.ref");
    let cell = example("cells/simulation3.toml");
    let cell = cell.to_str().unwrap();
    let def = example("cells/tools/PINO.DEF");
    let def = def.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 9] = [
        (&["check", "r.ref", "--engine", "foo"], &["foo", "thesis, exact"]),
        (&["plan", "x.toml", "-o", "x.ref", "--engine", "foo"], &["foo", "thesis, exact"]),
        (&["scene", "collide", def, def, "--engine", "foo"], &["foo", "thesis, exact"]),
        (&["scene", "render", cell, "--view", "top", "-o", "x.svg"], &["top", "plan, face, left, iso, isometric"]),
        (&["interp", "r.ref", "--filter", "gauss", "-o", "x.ref"], &["gauss", "none, triangular, rectangular"]),
        (&["ik", "--robot", "kraft", "--method", "magic"], &["magic", "auto, numeric, analytic"]),
        (&["plot", "r.ref", "--spatial", "xw", "-o", "x.svg"], &["xw", "xy, xz, yz"]),
        (&["check", "r.ref", "--tests", "robot/sky"], &["robot/sky", "robot/robot"]),
        (&["check", "r.ref", "--safety", "20000"], &["--safety", "from 0 to 10000 mm"]),
    ];
    for (args, pieces) in cases {
        assert_usage_error(&run_in(d, args, ""), pieces);
    }
    assert_usage_error(&run_in(d, &["fk", "--robot", "kraft", "1", "2", "3"], ""), &["expected 6 joint values, got 3"]);
    assert_usage_error(&run_in(d, &["plot", "r.ref", "-o", "x.gif"], ""), &[".svg or .png"]);
}

#[test]
fn counts_read_as_english() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("S.DEF"), "-- s\nSPHERE\n-- POSICAO\n0\n0\n0\n-- ORIENTACAO\n0\n0\n0\n-- DIMENSOES\n10\n")
        .unwrap();
    assert_eq!(stdout(&run_in(d, &["scene", "compile", "S.DEF", "-o", "s.json"], "")), "1 primitive: s.json\n");
    let o = run_in(d, &["scene", "collide", "S.DEF", "S.DEF"], "");
    assert!(stdout(&o).starts_with("collide: 1 part pair\n"), "{}", stdout(&o));
    plan_example(d, "chapter8/rectangle.toml", "r.ref");
    let o = run_in(d, &["reduce", "r.ref", "--range", "5..5", "-o", "one.ref"], "");
    assert!(stdout(&o).ends_with("points -> 1 point: one.ref\n"), "{}", stdout(&o));
    let o = run_in(d, &["check", "one.ref", "--tests", "limits"], "");
    assert_eq!(stdout(&o), "1 point checked (thesis engine, safety 0.05 mm)\nevery point within the joint limits\n");
}

#[test]
fn scene_show_names_every_part_by_its_path() {
    let o = common::run(&["scene", "show", "examples/cells/simulation3.toml"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows: Vec<&str> =
        text.lines().skip(1).filter_map(|l| l.split_whitespace().next()).filter(|p| p.contains("Vertical")).collect();
    assert_eq!(rows, ["Painel5p/Painel_Vertical", "Painel31/Painel_Vertical"], "{text}");
}
