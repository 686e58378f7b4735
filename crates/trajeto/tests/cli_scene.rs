//! `trajeto scene …` and `trajeto check` as a user runs them, and the thesis's Simulation 3
//! collision study (§8.5.1, Table 8.5).

mod common;

use common::{assert_fails_with, assert_usage_error, example, run, run_in, stdout};
use serde_json::Value;

fn json(o: &std::process::Output) -> Value {
    serde_json::from_str(stdout(o).trim()).expect("JSON output")
}

/// The robot/robot intervals of the pin-insertion task at a safety margin, and the point
/// range of segments 7–10.
fn simulation_3(dir: &std::path::Path, safety: &str) -> (Vec<(u64, u64)>, (u64, u64)) {
    let task = example("chapter8/pin_insertion.toml");
    let o = run_in(
        dir,
        &["plan", task.to_str().expect("path"), "-o", "pin.ref", "--report", "pin.json", "--safety", safety],
        "",
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("pin.json")).expect("report")).expect("JSON");
    let segments = report["segments"].as_array().expect("segments");
    let span = (segments[6]["first_point"].as_u64().expect("first"), segments[9]["last_point"].as_u64().expect("last"));
    let cell = example("cells/simulation3.toml");
    let o = run_in(
        dir,
        &[
            "check",
            "pin.ref",
            "--cell",
            cell.to_str().expect("path"),
            "--tests",
            "robot/robot",
            "--safety",
            safety,
            "--json",
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(4), "a collision is found: {}", stdout(&o));
    let v = json(&o);
    let intervals = v["collisions"]
        .as_array()
        .expect("collisions")
        .iter()
        .map(|c| (c["first"].as_u64().expect("first"), c["last"].as_u64().expect("last")))
        .collect();
    (intervals, span)
}

#[test]
fn simulation_3_collides_with_itself_in_segments_7_to_10_as_table_8_5() {
    let dir = tempfile::tempdir().unwrap();
    let (near, span) = simulation_3(dir.path(), "0.05");
    let inside: Vec<_> = near.iter().filter(|(a, b)| *a >= span.0 && *b <= span.1).collect();
    assert!(!inside.is_empty(), "no robot/robot interval within segments 7–10 {span:?}: {near:?}");
    let (first, last) = *inside[0];
    // With a 10 mm margin the collision is seen earlier and left later.
    let (wide, _) = simulation_3(dir.path(), "10");
    let covering = wide.iter().find(|(a, b)| *a <= first && *b >= last);
    assert!(covering.is_some(), "at safety 10 no interval covers {first}–{last}: {wide:?}");
    // The plan's own report files the interval under those segments.
    let report: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("pin.json")).unwrap()).unwrap();
    let seg7 = &report["segments"][6]["collisions"];
    assert!(seg7.as_array().unwrap().iter().any(|c| c["test"] == "robot/robot"), "{seg7}");
}

#[test]
fn check_reads_the_cell_from_the_trajectory_header() {
    let dir = tempfile::tempdir().unwrap();
    let task = example("chapter8/pin_insertion.toml");
    assert!(run_in(dir.path(), &["plan", task.to_str().unwrap(), "-o", "pin.ref"], "").status.success());
    let o = run_in(dir.path(), &["check", "pin.ref", "--tests", "tool/panel", "--json"], "");
    assert_eq!(o.status.code(), Some(4));
    let v = json(&o);
    assert!(v["collisions"].as_array().unwrap().iter().all(|c| c["test"] == "tool/panel"));
    assert_eq!(
        v["checked_points"].as_u64().unwrap() as usize,
        std::fs::read_to_string(dir.path().join("pin.ref")).unwrap().lines().count() - 13
    );
    // Marked for the plot: colliding points end with ` *`.
    let o = run_in(dir.path(), &["check", "pin.ref", "--tests", "tool/panel", "--mark", "marked.ref"], "");
    assert_eq!(o.status.code(), Some(4));
    let marked = std::fs::read_to_string(dir.path().join("marked.ref")).unwrap();
    assert!(marked.lines().any(|l| l.ends_with(" *")));
    assert!(run_in(dir.path(), &["plot", "marked.ref", "--spatial", "xz", "-o", "xz.svg"], "").status.success());
    let svg = std::fs::read_to_string(dir.path().join("xz.svg")).unwrap();
    assert!(
        svg.contains("#FF0000") || svg.contains("rgb(255,0,0)") || svg.to_lowercase().contains("#ff0000"),
        "red for colliding points"
    );
}

#[test]
fn a_free_trajectory_checks_clean_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let task = example("chapter8/rectangle.toml");
    assert!(run_in(dir.path(), &["plan", task.to_str().unwrap(), "-o", "rect.ref"], "").status.success());
    let o = run_in(dir.path(), &["check", "rect.ref", "--tests", "robot/robot", "--engine", "exact", "--json"], "");
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert_eq!(json(&o)["collisions"].as_array().unwrap().len(), 0);
}

#[test]
fn show_world_puts_the_holes_on_the_task_targets() {
    let o = run(&["scene", "show", "examples/cells/simulation3.toml", "--world", "--json"], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v = json(&o);
    let holes: Vec<[f64; 3]> = v["parts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["kind"] == "cylinder" && p["name"].as_str().unwrap().starts_with("Cilindro"))
        .map(|p| std::array::from_fn(|i| p["world"]["xyz_mm"][i].as_f64().unwrap()))
        .collect();
    // Table 8.3's segments end at these hole mouths.
    for target in [
        [900.0, 60.0, 1400.0],
        [900.0, 60.0, 1100.0],
        [900.0, 60.0, 800.0],
        [900.0, 210.0, 1100.0],
        [900.0, -90.0, 1100.0],
        [100.0, 800.0, 1100.0],
        [400.0, 800.0, 1100.0],
        [700.0, 800.0, 1100.0],
    ] {
        assert!(
            holes.iter().any(|h| (0..3).all(|i| (h[i] - target[i]).abs() <= 1.0)),
            "no hole at {target:?}: {holes:?}"
        );
    }
}

#[test]
fn compile_render_and_collide() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cell = example("cells/simulation3.toml");
    let o = run_in(d, &["scene", "compile", cell.to_str().unwrap(), "-o", "sim3.json"], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let compiled: Value = serde_json::from_str(&std::fs::read_to_string(d.join("sim3.json")).unwrap()).unwrap();
    let parts = compiled["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 11, "two plates, eight holes and the pin");
    assert!(
        parts.iter().all(|p| p["envelope"]["radius_mm"].as_f64().unwrap() > 0.0 && p["line"].as_u64().unwrap() > 0)
    );
    let o = run_in(
        d,
        &[
            "scene",
            "render",
            cell.to_str().unwrap(),
            "--view",
            "plan,face,left,iso",
            "--joints",
            "0",
            "30",
            "20",
            "0",
            "40",
            "0",
            "-o",
            "sim3.svg",
        ],
        "",
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(std::fs::read_to_string(d.join("sim3.svg")).unwrap().starts_with("<svg"));
    let panel = example("cells/thesis/PAINEL_2.DEF");
    let hole = example("cells/thesis/CILIND_M.DEF");
    let o =
        run(&["scene", "collide", panel.to_str().unwrap(), hole.to_str().unwrap(), "--engine", "exact", "--json"], "");
    assert_eq!(o.status.code(), Some(4));
    let v = json(&o);
    assert_eq!(v["collide"], true);
    assert_eq!(v["distance_mm"], 0.0);
    assert_eq!(v["pairs"][0][0], "Painel_Vertical");
    let pin = example("cells/tools/PINO.DEF");
    let far =
        run(&["scene", "collide", pin.to_str().unwrap(), hole.to_str().unwrap(), "--engine", "exact", "--json"], "");
    let v = json(&far);
    assert_eq!(v["collide"], false);
    assert!(v["distance_mm"].as_f64().unwrap() > 100.0);
    let thesis = run(&["scene", "collide", pin.to_str().unwrap(), hole.to_str().unwrap(), "--json"], "");
    assert_eq!(json(&thesis)["distance_mm"], Value::Null, "the thesis engine gives no distance");
}

#[test]
fn bad_scene_input_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("BAD.DEF"), "-- caixa\nPAVE\n-- POSICAO\n0.0\nabc\n0.0\n").unwrap();
    assert_fails_with(&run_in(d, &["scene", "show", "BAD.DEF"], ""), &["BAD.DEF:5", "abc"]);
    std::fs::write(
        d.join("NEG.DEF"),
        "-- caixa\nPAVE\n-- POSICAO\n0\n0\n0\n-- ORIENTACAO\n0\n0\n0\n-- DIMENSOES\n13\n-500\n1000\n",
    )
    .unwrap();
    assert_fails_with(&run_in(d, &["scene", "show", "NEG.DEF"], ""), &["NEG.DEF:13", "width", "out of range"]);
    std::fs::write(d.join("cell.toml"), "robot = \"manutec-r3\"\n[[panel]]\nfile = \"MISSING.DEF\"\n").unwrap();
    assert_fails_with(&run_in(d, &["scene", "show", "cell.toml"], ""), &["MISSING.DEF"]);
    assert_usage_error(&run_in(d, &["check", "x.ref", "--tests", "robot/sky"], ""), &["robot/sky", "robot/robot"]);
    std::fs::write(d.join("t.ref"), "---   TRAJETORIA   ---\n=====\nnome da trajetoria      : t\ntrajetoria precedente   : NULO____\ncorrecao posicionamento : NULO____\nmodulo de atuacao       : NULO____\npainel                  : NULO____\narquivo obstaculos      : NULO____\nnome da ferramenta      : NULO____\nbase movel              : NULO____\n---   PONTOS   )   ---\n=====\nR1      R2      R3      R4      R5      R6\n0 0 0 0 0 0\n").unwrap();
    // Values are checked by the argument parser: a usage error, exit 2, the valid values listed.
    assert_usage_error(&run_in(d, &["check", "t.ref", "--engine", "magic"], ""), &["magic", "thesis, exact"]);
    assert_usage_error(
        &run_in(d, &["scene", "render", "cell.toml", "--view", "top", "-o", "x.svg"], ""),
        &["top", "plan, face, left, iso, isometric"],
    );
}
