//! Issue 8, collisions and drawings: a contact of the thesis's conservative envelopes comes
//! with the exact geometry's verdict, `iso` and `isometric` draw the same, a spatial trace
//! plots, and a plot's legend stays off its curves.

mod common;

use std::path::Path;

use common::{example, plan_example, run_in, stderr, stdout};
use serde_json::Value;

/// A plate 10 mm in front of the flange's path along the rectangle's edges (x = 900).
const PLATE_CELL: &str = "robot = \"manutec-r3\"\n[[obstacle]]\nname = \"Placa\"\nshape = { box = { x_mm = 20, y_mm = 400, z_mm = 600 } }\npose = [910, -100, 1000, 0, 0, 0]\n";

#[test]
fn an_envelope_contact_shows_the_exact_verdict_and_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan_example(d, "chapter8/rectangle.toml", "r.ref");
    std::fs::write(d.join("plate.toml"), PLATE_CELL).unwrap();
    let args = ["check", "r.ref", "--cell", "plate.toml", "--tests", "robot/environment"];
    let o = run_in(d, &args, "");
    assert_eq!(o.status.code(), Some(4), "the gate stays conservative");
    let row = stdout(&o).lines().find(|l| l.starts_with("robot/environment")).map(str::to_string).unwrap();
    assert!(row.contains("link6 × Placa  (exact: clear by ") && row.ends_with(" mm: the envelopes' margin)"), "{row}");
    let o = run_in(d, &[&args[..], &["--json"]].concat(), "");
    let interval = &serde_json::from_str::<Value>(stdout(&o).trim()).unwrap()["collisions"][0];
    assert_eq!(interval["confirmed"], false);
    let clearance = interval["min_distance_mm"].as_f64().unwrap();
    assert!((1.0..10.0).contains(&clearance), "{clearance}");
    // The exact engine finds no contact at all.
    assert_eq!(run_in(d, &[&args[..], &["--engine", "exact"]].concat(), "").status.code(), Some(0));
}

#[test]
fn scene_collide_shows_the_exact_verdict_beside_an_envelope_contact() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cube = |name: &str, at: u32| {
        format!("-- {name}\nPAVE\n-- POSICAO\n{at}\n{at}\n0\n-- ORIENTACAO\n0\n0\n0\n-- DIMENSOES\n100\n100\n100\n")
    };
    std::fs::write(d.join("A.DEF"), cube("A", 0)).unwrap();
    std::fs::write(d.join("B.DEF"), cube("B", 105)).unwrap();
    let o = run_in(d, &["scene", "collide", "A.DEF", "B.DEF"], "");
    assert_eq!(o.status.code(), Some(4));
    assert!(stdout(&o).contains("exact: clear by 7.1 mm: the envelopes' margin"), "{}", stdout(&o));
    let v: Value =
        serde_json::from_str(stdout(&run_in(d, &["scene", "collide", "A.DEF", "B.DEF", "--json"], "")).trim()).unwrap();
    assert!((v["exact_distance_mm"].as_f64().unwrap() - 50.0_f64.sqrt()).abs() < 1e-9, "{v}");
    let o = run_in(d, &["scene", "collide", "A.DEF", "A.DEF"], "");
    assert!(stdout(&o).contains("exact: contact, 0.0 mm"), "{}", stdout(&o));
}

/// A 300 mm square in xy at z = 1000, the tool pitched 45°.
const SQUARE: &str = "robot = \"manutec-r3\"\nstart_deg = [0, 0, 0, 0, 0, 0]\n\n[[segment]]\nto = [700.0, -150.0, 1000.0, 0, 45, 0]\npath = \"linear\"\n\n[[segment]]\nto = [1000.0, -150.0, 1000.0, 0, 45, 0]\npath = \"linear\"\n\n[[segment]]\nto = [1000.0, 150.0, 1000.0, 0, 45, 0]\npath = \"linear\"\n\n[[segment]]\nto = [700.0, 150.0, 1000.0, 0, 45, 0]\npath = \"linear\"\n\n[[segment]]\nto = [700.0, -150.0, 1000.0, 0, 45, 0]\npath = \"linear\"\n";

#[test]
fn a_real_contact_is_found_by_both_engines() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("square.toml"), SQUARE).unwrap();
    assert!(run_in(d, &["plan", "square.toml", "-o", "sq.ref"], "").status.success());
    for engine in ["thesis", "exact"] {
        let o = run_in(d, &["check", "sq.ref", "--tests", "robot/robot", "--engine", engine, "--json"], "");
        assert_eq!(o.status.code(), Some(4), "{engine}: {}", stderr(&o));
        let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        let first = &v["collisions"][0];
        assert_eq!(first["parts"], serde_json::json!(["base", "link3"]), "{engine}: {v}");
        assert_eq!(first["confirmed"], true, "{engine}: the forearm's rear end meets the foot");
    }
    let o = run_in(d, &["check", "sq.ref", "--tests", "robot/robot"], "");
    assert!(stdout(&o).contains("base × link3  (exact: contact, 0.0 mm)"), "{}", stdout(&o));
}

#[test]
fn iso_and_isometric_draw_the_same_view() {
    let dir = tempfile::tempdir().unwrap();
    let cell = example("cells/simulation3.toml");
    let draw = |view: &str| {
        let file = format!("{view}.svg");
        let o = run_in(dir.path(), &["scene", "render", cell.to_str().unwrap(), "--view", view, "-o", &file], "");
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(dir.path().join(file)).unwrap()
    };
    assert_eq!(draw("iso"), draw("isometric"));
    assert_ne!(draw("iso"), draw("plan"));
}

/// The x coordinates of `svg`'s text labels `label` and of its curves (2 px wide lines).
fn label_and_curve_xs(svg: &str, label: &str) -> (Vec<f64>, Vec<f64>) {
    let number = |s: &str| s.split('"').nth(1).and_then(|v| v.parse::<f64>().ok());
    let lines: Vec<&str> = svg.lines().collect();
    let labels = lines
        .windows(2)
        .filter(|w| w[0].starts_with("<text") && w[1].trim() == label)
        .filter_map(|w| w[0].split(" x=").nth(1).and_then(number))
        .collect();
    let curves = lines
        .iter()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"2\""))
        .filter_map(|l| l.split("points=\"").nth(1))
        .flat_map(|points| points.split_whitespace().filter_map(|p| p.split(',').next()?.parse::<f64>().ok()))
        .collect();
    (labels, curves)
}

fn assert_legend_beside_curves(svg: &Path, label: &str) {
    let text = std::fs::read_to_string(svg).expect("the SVG");
    let (labels, curves) = label_and_curve_xs(&text, label);
    assert!(!labels.is_empty() && !curves.is_empty(), "{}", svg.display());
    let right = curves.iter().copied().fold(f64::MIN, f64::max);
    assert!(labels.iter().all(|x| *x > right), "legend at {labels:?}, curves up to {right}");
}

#[test]
fn a_spatial_trace_plots_and_legends_stay_off_the_curves() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let task = example("chapter8/pin_insertion.toml");
    assert!(run_in(d, &["plan", task.to_str().unwrap(), "-o", "pin.ref", "--esp", "pin.esp"], "").status.success());
    let o = run_in(d, &["plot", "pin.esp", "--spatial", "xz", "-o", "esp.svg"], "");
    assert!(o.status.success(), "{}", stderr(&o));
    assert_legend_beside_curves(&d.join("esp.svg"), "TCP");
    let o = run_in(d, &["plot", "pin.esp", "-o", "esp.svg"], "");
    common::assert_usage_error(&o, &["--spatial xy|xz|yz"]);
    assert!(run_in(d, &["plot", "pin.ref", "-o", "joints.svg"], "").status.success());
    assert_legend_beside_curves(&d.join("joints.svg"), "R1");
    assert!(run_in(d, &["plot", "pin.ref", "-o", "joints.png"], "").status.success());
    assert!(std::fs::read(d.join("joints.png")).unwrap().starts_with(b"\x89PNG\r\n\x1a\n"));
}
