//! Issue 8, "wrong answers with no warning": a trajectory opened alone brings back its whole
//! cell and its robot from its header, and nothing falls back on a default robot.

mod common;

use std::path::Path;

use common::{assert_usage_error, example, plan_example, run_in, stderr, stdout, with_slot};
use serde_json::Value;

fn json(o: &std::process::Output) -> Value {
    serde_json::from_str(stdout(o).trim()).expect("JSON output")
}

/// `(test, first, last, parts)` of every interval `check --json` lists.
fn intervals(o: &std::process::Output) -> Vec<(String, u64, u64, String)> {
    json(o)["collisions"]
        .as_array()
        .expect("collisions")
        .iter()
        .map(|c| {
            let field = |k: &str| c[k].as_u64().expect("point");
            (c["test"].to_string(), field("first"), field("last"), c["parts"].to_string())
        })
        .collect()
}

/// The example tasks that name a cell, with the cell.
fn tasks_with_cells() -> Vec<(String, String)> {
    let dir = example("chapter8");
    let mut tasks: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("examples/chapter8")
        .filter_map(|e| {
            let path = e.expect("entry").path();
            let text = std::fs::read_to_string(&path).ok()?;
            let cell = text.lines().find_map(|l| l.strip_prefix("cell = "))?.trim_matches('"');
            Some((format!("chapter8/{}", path.file_name()?.to_str()?), cell.trim_start_matches("../").to_string()))
        })
        .collect();
    tasks.sort();
    tasks
}

#[test]
fn checking_from_the_header_gives_the_intervals_of_the_cell_itself() {
    let tasks = tasks_with_cells();
    let mut cells: Vec<String> = std::fs::read_dir(example("cells"))
        .expect("examples/cells")
        .filter_map(|e| e.ok()?.file_name().to_str().filter(|n| n.ends_with(".toml")).map(|n| format!("cells/{n}")))
        .collect();
    cells.sort();
    let mut covered: Vec<String> = tasks.iter().map(|(_, c)| c.clone()).collect();
    covered.sort();
    covered.dedup();
    assert_eq!(covered, cells, "every example cell is used by a chapter 8 task");
    let dir = tempfile::tempdir().unwrap();
    for (task, cell) in &tasks {
        plan_example(dir.path(), task, "t.ref");
        let alone = run_in(dir.path(), &["check", "t.ref", "--json"], "");
        let cell_path = example(cell);
        let given = run_in(dir.path(), &["check", "t.ref", "--cell", cell_path.to_str().unwrap(), "--json"], "");
        assert_eq!(alone.status.code(), given.status.code(), "{task}: {}", stderr(&alone));
        let (a, g) = (intervals(&alone), intervals(&given));
        // The Kraft's rectangle is planned clear of its cell (the supervisor runs it); every
        // other task meets its cell, so that the comparison below is not between two nothings.
        let clear = task.ends_with("kraft_rectangle.toml");
        assert_eq!(g.is_empty(), clear, "{task}: the cell's contacts are found, or none for a clear task");
        assert_eq!(a, g, "{task}: the header names {cell} whole");
    }
    // Simulation 3's Painel31 contacts, which a header of one slot per role lost.
    plan_example(dir.path(), "chapter8/pin_insertion.toml", "pin.ref");
    let found = intervals(&run_in(dir.path(), &["check", "pin.ref", "--json"], ""));
    for span in [(401, 413), (491, 503), (581, 593), (392, 422), (482, 512), (572, 602)] {
        assert!(
            found.iter().any(|(_, first, last, parts)| (*first, *last) == span && parts.contains("Painel31")),
            "no Painel31 interval {span:?}: {found:?}"
        );
    }
}

#[test]
fn a_planned_header_names_its_cell_relative_to_itself_without_dot_slash() {
    // Beside the repository (in its target directory), so that the cell is named relatively.
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let root = common::root().canonicalize().unwrap();
    let task = example("chapter8/pin_insertion.toml");
    let inside = dir.path().canonicalize().unwrap();
    let from_root = inside.strip_prefix(&root).map(|p| Path::new(".").join(p)).unwrap_or(inside.clone());
    for (cwd, output) in [(root.clone(), from_root.join("a.ref")), (inside.clone(), Path::new("./b.ref").to_path_buf())]
    {
        let o = run_in(&cwd, &["plan", task.to_str().unwrap(), "-o", output.to_str().unwrap()], "");
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(cwd.join(&output)).unwrap();
        let slot = text.lines().find(|l| l.starts_with("arquivo obstaculos")).unwrap();
        let value = slot.split_once(": ").unwrap().1;
        assert!(!value.starts_with("./"), "{slot}");
        let resolved = cwd.join(&output).parent().unwrap().join(value);
        assert_eq!(resolved.canonicalize().unwrap(), example("cells/simulation3.toml").canonicalize().unwrap());
    }
}

/// A Kraft trajectory, planned (its header names the robot) and as a legacy file naming none.
fn kraft_trajectories(dir: &Path) {
    std::fs::write(
        dir.join("kraft.toml"),
        "robot = \"kraft\"\nstart_deg = [0, 60, -100, 40, 0, 0]\n\n[[segment]]\nto = [800.0, -48.06, 500.0, 90, 0, 0]\npath = \"linear\"\n\n[[segment]]\nto = [601.2, -48.06, 691.9, 90, 0, 0]\npath = \"linear\"\n",
    )
    .expect("the task is written");
    let o = run_in(dir, &["plan", "kraft.toml", "-o", "kraft.ref"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    let planned = std::fs::read_to_string(dir.join("kraft.ref")).expect("the trajectory");
    assert!(planned.contains("modulo de atuacao       : kraft\n"), "the header names the robot");
    std::fs::write(dir.join("legacy.ref"), with_slot(&planned, "modulo de atuacao", "NULO____")).expect("written");
}

#[test]
fn commands_use_the_robot_the_trajectory_names_and_require_it_where_none_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    kraft_trajectories(d);
    let kraft_info = json(&run_in(d, &["info", "kraft.ref", "--robot", "kraft", "--json"], ""));
    let info = run_in(d, &["info", "kraft.ref"], "");
    assert!(stdout(&info).contains("for kraft"), "{}", stdout(&info));
    assert_eq!(json(&run_in(d, &["info", "kraft.ref", "--json"], "")), kraft_info);
    let manutec = json(&run_in(d, &["info", "legacy.ref", "--robot", "manutec-r3", "--json"], ""));
    assert_ne!(manutec["duration_s"], kraft_info["duration_s"], "the robot changes the duration");
    // The final TCP of the trace is the Kraft's, near (601.2, -48.06, 691.9).
    assert!(run_in(d, &["spatial", "kraft.ref", "-o", "kraft.esp"], "").status.success());
    let esp = std::fs::read_to_string(d.join("kraft.esp")).unwrap();
    let last: Vec<f64> = esp.lines().last().unwrap().split_whitespace().take(3).map(|v| v.parse().unwrap()).collect();
    assert!((last[0] - 601.2).abs() < 1.0 && (last[2] - 691.9).abs() < 1.0, "final TCP {last:?}");
    assert!(run_in(d, &["plot", "kraft.ref", "--spatial", "xz", "-o", "k.svg"], "").status.success());
    assert!(run_in(d, &["check", "kraft.ref", "--tests", "robot/robot"], "").status.success());
    // A robot given that is not the one named is refused.
    let o = run_in(d, &["info", "kraft.ref", "--robot", "manutec-r3"], "");
    common::assert_fails_with(&o, &["for robot `kraft`, not `manutec-r3`"]);
    // Nothing names the robot of the legacy file: every command asks for it.
    for args in [
        &["info", "legacy.ref"][..],
        &["spatial", "legacy.ref", "-o", "l.esp"],
        &["plot", "legacy.ref", "--spatial", "xy", "-o", "l.svg"],
        &["check", "legacy.ref"],
        &["check", "legacy.ref", "--tests", "limits"],
    ] {
        assert_usage_error(&run_in(d, args, ""), &["legacy.ref", "names no robot", "--robot"]);
    }
    assert!(!d.join("l.esp").exists() && !d.join("l.svg").exists());
}

#[test]
fn a_limits_check_needs_no_cell_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan_example(d, "chapter8/pin_insertion.toml", "pin.ref");
    let planned = std::fs::read_to_string(d.join("pin.ref")).unwrap();
    // A legacy header whose .def files are not there, and a cell slot naming a missing cell.
    let legacy = with_slot(&with_slot(&planned, "arquivo obstaculos", "NULO____"), "painel", "PAINEL99");
    std::fs::write(d.join("via.ref"), legacy).unwrap();
    let missing = with_slot(&planned, "arquivo obstaculos", "gone/cell.toml");
    std::fs::write(d.join("gone.ref"), missing).unwrap();
    for file in ["via.ref", "gone.ref"] {
        let o = run_in(d, &["check", file, "--tests", "limits", "--robot", "manutec-r3"], "");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
        assert!(stdout(&o).contains("every point within the joint limits"), "{}", stdout(&o));
        assert!(!stdout(&o).contains("no collision"), "a limits check speaks of limits");
        // A collision test does need the cell, and says which file it could not find.
        let o = run_in(d, &["check", file, "--robot", "manutec-r3"], "");
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains(if file == "via.ref" { "PAINEL99" } else { "gone/cell.toml" }), "{}", stderr(&o));
    }
    // Without --robot, the missing cell is the only place the robot is named: the error says
    // which file is missing and how to go on.
    let o = run_in(d, &["check", "gone.ref", "--tests", "limits"], "");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("gone/cell.toml") && stderr(&o).contains("give the robot with --robot"),
        "{}",
        stderr(&o)
    );
    let o = run_in(d, &["check", "gone.ref"], "");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("give the cell with --cell CELL.toml"), "{}", stderr(&o));
}
