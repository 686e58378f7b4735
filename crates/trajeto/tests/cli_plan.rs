//! `trajeto plan` and the trajectory file tools as a user runs them: the thesis's examples,
//! the report's JSON contract, and bad input (clear message, non-zero exit, no partial file).

mod common;
use common::{assert_fails_with, example, files_in, run_in, stdout};
use serde_json::Value;

#[test]
fn chapter_8_tasks_plan_completely_with_report_esp_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["rectangle", "circle", "pin_insertion", "valve_turn"] {
        let task = example(&format!("chapter8/{name}.toml"));
        let o = run_in(
            dir.path(),
            &[
                "plan",
                task.to_str().unwrap(),
                "-o",
                &format!("{name}.ref"),
                "--report",
                &format!("{name}.json"),
                "--esp",
                &format!("{name}.esp"),
                "--csv",
                &format!("{name}.csv"),
            ],
            "",
        );
        assert!(o.status.success(), "{name}: {}", common::stderr(&o));
        let report: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(format!("{name}.json"))).unwrap()).unwrap();
        assert_eq!(report["complete"], true);
        let points = report["points"].as_u64().unwrap() as usize;
        for s in report["segments"].as_array().unwrap() {
            for key in [
                "index",
                "points",
                "converged",
                "target",
                "reached",
                "final_q_deg",
                "max_path_deviation_mm",
                "limited_joints",
            ] {
                assert!(s.get(key).is_some(), "{name}: segment lacks {key}");
            }
            assert_eq!(s["converged"], true);
            assert_eq!(s["target"]["xyz_mm"].as_array().unwrap().len(), 3);
        }
        let reference = std::fs::read_to_string(dir.path().join(format!("{name}.ref"))).unwrap();
        assert!(reference.starts_with("---   TRAJETORIA   ---\n"));
        assert_eq!(reference.lines().count(), 13 + points, "{name}: header + one line per point");
        let csv = std::fs::read_to_string(dir.path().join(format!("{name}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + points);
        let esp = std::fs::read_to_string(dir.path().join(format!("{name}.esp"))).unwrap();
        assert!(esp.contains("X       Y       Z"), "{}", &esp[..400.min(esp.len())]);
    }
}

/// §8.1.5 and §8.2: the valve turn's last segment interpolated and filtered, joined after the
/// approach.
#[test]
fn valve_turn_interpolated_filtered_and_joined() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let task = example("chapter8/valve_turn.toml");
    let o = run_in(
        d,
        &["plan", task.to_str().unwrap(), "--converged-only", "-o", "valve.ref", "--report", "valve.json"],
        "",
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(d.join("valve.json")).unwrap()).unwrap();
    let turn = &report["segments"][2];
    let (first, last) = (turn["first_point"].as_u64().unwrap(), turn["last_point"].as_u64().unwrap());
    let range = format!("{}..{}", first - 1, last);
    assert!(run_in(d, &["reduce", "valve.ref", "--range", &range, "-o", "turnvia.ref"], "").status.success());
    let approach = format!("1..{}", first - 1);
    assert!(run_in(d, &["reduce", "valve.ref", "--range", &approach, "-o", "approach.ref"], "").status.success());
    let o = run_in(
        d,
        &[
            "interp",
            "turnvia.ref",
            "--speed",
            "9",
            "--step-deg",
            "0.1",
            "--filter",
            "triangular",
            "--window",
            "5",
            "-o",
            "turnfl.ref",
        ],
        "",
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    let o = run_in(d, &["join", "approach.ref", "turnfl.ref", "-o", "valvejoin.ref"], "");
    assert!(o.status.success());
    let o = run_in(d, &["info", "valvejoin.ref", "--json"], "");
    let info: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let count = |f: &str| std::fs::read_to_string(d.join(f)).unwrap().lines().count() - 13;
    assert_eq!(info["points"].as_u64().unwrap() as usize, count("approach.ref") + count("turnfl.ref"));
    assert!(count("turnfl.ref") > 10 * count("turnvia.ref"), "interpolation adds points");
    // The filtered turn ends exactly on the turn's last via point (the via point may carry the
    // collision mark: the tool touches the panel while it turns the valve).
    let last_line = |f: &str| {
        std::fs::read_to_string(d.join(f)).unwrap().lines().last().unwrap().trim_end_matches(" *").to_string()
    };
    assert_eq!(last_line("turnvia.ref"), last_line("turnfl.ref"));
}

#[test]
fn bad_tasks_fail_clearly_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let head = "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n\n[[segment]]\n";
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "zero.toml",
            "to = [500.0, 0.0, 1495.0, 0, 0, 0]\npath = { semicircle = { plane = \"xy\", direction = \"+\" } }\n",
            &["segment 1", "diameter is zero"],
        ),
        (
            "off.toml",
            "to = [500.0, 0.0, 1000.0, 0, 0, 0]\npath = { semicircle = { plane = \"xy\", direction = \"+\" } }\n",
            &["segment 1", "off the xy plane"],
        ),
        ("nan.toml", "to = [nan, 0.0, 1000.0, 0, 0, 0]\npath = \"linear\"\n", &["segment 1", "not a finite number"]),
        ("kind.toml", "to = [600.0, 0.0, 1000.0, 0, 0, 0]\npath = \"spline\"\n", &["kind.toml:6:"]),
        (
            "field.toml",
            "to = [600.0, 0.0, 1000.0, 0, 0, 0]\npath = \"linear\"\nspeed = 3\n",
            &["field.toml:7:", "speed"],
        ),
    ];
    for (file, body, pieces) in cases {
        std::fs::write(d.join(file), format!("{head}{body}")).unwrap();
        let o = run_in(d, &["plan", file, "-o", "out.ref", "--report", "out.json"], "");
        assert_fails_with(&o, pieces);
        assert!(!d.join("out.ref").exists() && !d.join("out.json").exists(), "{file}: a partial output was left");
    }
    assert_eq!(files_in(d).iter().filter(|n| n.starts_with('.')).count(), 0, "no temporary file left behind");
}

#[test]
fn unreachable_target_writes_the_trajectory_so_far_marked_incomplete() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let task = "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n\n[[segment]]\nto = [700.0, 0.0, 1200.0, 0, 45, 0]\npath = \"linear\"\n\n[[segment]]\nto = [2500.0, 0.0, 900.0, 0, 45, 0]\npath = \"linear\"\n";
    std::fs::write(d.join("far.toml"), task).unwrap();
    let o = run_in(d, &["plan", "far.toml", "-o", "far.ref", "--report", "far.json"], "");
    assert_eq!(o.status.code(), Some(3), "{}", common::stderr(&o));
    assert!(stdout(&o).contains("INCOMPLETE: segment 2"), "{}", stdout(&o));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(d.join("far.json")).unwrap()).unwrap();
    assert_eq!(report["complete"], false);
    assert_eq!(report["failure"]["segment"], 2);
    assert!(report["failure"]["position_error_mm"].as_f64().unwrap() > 0.5, "the stopping pose was missed");
    assert!(report["failure"]["remaining_mm"].as_f64().unwrap() > 1000.0, "the target is far beyond");
    let reference = std::fs::read_to_string(d.join("far.ref")).unwrap();
    assert!(reference.lines().nth(2).unwrap().contains("[INCOMPLETA]"), "{}", &reference[..300]);
    let o = run_in(d, &["info", "far.ref"], "");
    assert!(stdout(&o).contains("INCOMPLETE"));
}

#[test]
fn bad_trajectory_files_and_options_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let header = "---   TRAJETORIA   ---\n=====\nnome da trajetoria      : t\ntrajetoria precedente   : NULO____\ncorrecao posicionamento : NULO____\nmodulo de atuacao       : NULO____\npainel                  : NULO____\narquivo obstaculos      : NULO____\nnome da ferramenta      : NULO____\nbase movel              : NULO____\n---   PONTOS   )   ---\n=====\nR1      R2      R3      R4      R5      R6\n";
    std::fs::write(d.join("cols.ref"), format!("{header}0 0 0 0 0 0\n1 2 3 4 5\n")).unwrap();
    assert_fails_with(&run_in(d, &["info", "cols.ref"], ""), &["cols.ref:15", "5 values where 6"]);
    std::fs::write(d.join("short.ref"), "---   TRAJETORIA   ---\n=====\nnome da trajetoria      : t\n").unwrap();
    assert_fails_with(&run_in(d, &["info", "short.ref"], ""), &["short.ref:4"]);
    std::fs::write(d.join("empty.ref"), header).unwrap();
    assert_fails_with(&run_in(d, &["interp", "empty.ref", "-o", "x.ref"], ""), &["no via points"]);
    std::fs::write(d.join("ok.ref"), format!("{header}0 0 0 0 0 0\n1 2 3 4 5 6\n")).unwrap();
    assert_fails_with(&run_in(d, &["interp", "ok.ref", "--speed", "11", "-o", "x.ref"], ""), &["speed 11"]);
    assert_fails_with(&run_in(d, &["interp", "ok.ref", "--speed", "0", "-o", "x.ref"], ""), &["speed 0"]);
    assert!(!d.join("x.ref").exists());
    assert_fails_with(&run_in(d, &["edit", "ok.ref", "--delete", "3", "-o", "x.ref"], ""), &["point 3 does not exist"]);
    assert_fails_with(&run_in(d, &["plot", "ok.ref", "-o", "x.gif"], ""), &[".svg or .png"]);
    assert!(!d.join("x.ref").exists() && !d.join("x.gif").exists());
}
