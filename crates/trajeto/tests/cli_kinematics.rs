//! `trajeto robot`, `fk` and `ik` as a user runs them, including the JSON contract and bad
//! input.

mod common;

use common::{assert_fails_with, run, stdout};
use serde_json::Value;

fn json_lines(text: &str) -> Vec<Value> {
    text.lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect()
}

#[test]
fn robot_list_and_show() {
    let o = run(&["robot", "list", "--json"], "");
    assert!(o.status.success());
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 2);
    let o = run(&["robot", "show", "kraft", "--json"], "");
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["joint"][1]["a_mm"], 532.65, "the description file's own fields");
    let o = run(&["robot", "show", "robots/manutec-r3.toml"], "");
    assert!(stdout(&o).contains("R6"), "{}", stdout(&o));
}

/// Table 4.5 through the JSON batch interface.
#[test]
fn fk_json_batch_reproduces_table_4_5() {
    let input = "{\"q_deg\":[0,90,90,0,0,0]}\n{\"q_deg\":[0,-180,-90,0,0,0]}\n0 0 0 0 0 0\n";
    let o = run(&["fk", "--robot", "manutec-r3", "--json", "--jacobian"], input);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let lines = json_lines(&stdout(&o));
    assert_eq!(lines.len(), 3);
    let xyz = |v: &Value| -> Vec<f64> { v["xyz_mm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    for (line, want) in lines.iter().zip([[0.0, 0.0, -665.0], [330.0, 0.0, 665.0], [500.0, 0.0, 1495.0]]) {
        for (g, w) in xyz(line).iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{line}");
        }
        assert_eq!(line["T"].as_array().unwrap().len(), 4);
        assert_eq!(line["jacobian"].as_array().unwrap().len(), 6);
    }
}

#[test]
fn fk_points_lists_o0_to_o9() {
    let o = run(&["fk", "--robot", "manutec-r3", "--points", "--json", "0", "0", "0", "0", "0", "0"], "");
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    assert_eq!(points[9]["name"], "O9");
    assert_eq!(points[9]["xyz_mm"][2], 1495.0);
}

#[test]
fn fk_bad_input_is_refused_clearly() {
    assert_fails_with(
        &run(&["fk", "--robot", "puma", "0", "0", "0", "0", "0", "0"], ""),
        &["unknown robot `puma`", "manutec-r3"],
    );
    assert_fails_with(&run(&["fk", "--robot", "kraft", "1", "2", "3"], ""), &["expected 6 joint values, got 3"]);
    assert_fails_with(
        &run(&["fk", "--robot", "kraft", "0", "60", "-100", "40", "0", "nan"], ""),
        &["joint 6", "not a finite"],
    );
    assert_fails_with(
        &run(&["fk", "--robot", "kraft", "--json"], "{\"q_deg\":[0,60,-100,40,0,0]}\n{\"q\":[1]}\n"),
        &["line 2"],
    );
    assert_fails_with(
        &run(&["fk", "--robot", "kraft", "--strict", "0", "0", "0", "0", "0", "0"], ""),
        &["joint 3", "outside its limits"],
    );
    // Without --strict, a joint outside its limits is a warning and the pose is computed.
    let o = run(&["fk", "--robot", "kraft", "0", "0", "0", "0", "0", "0"], "");
    assert!(o.status.success());
    assert!(common::stderr(&o).contains("warning"), "{}", common::stderr(&o));
}

#[test]
fn broken_robot_file_names_line_column_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(common::root().join("robots/kraft.toml")).unwrap().replacen("a_mm = 532.65\n", "", 1);
    let file = dir.path().join("broken.toml");
    std::fs::write(&file, text).unwrap();
    let o = run(&["fk", "--robot", file.to_str().unwrap(), "0", "60", "-100", "40", "0", "0"], "");
    assert_fails_with(&o, &["broken.toml:", "a_mm"]);
    let typo = dir.path().join("typo.toml");
    std::fs::write(&typo, "name = \"x\"\nhome_deg = [0, 0, 0, 0, 0, 0]\nwheels = 3\n").unwrap();
    assert_fails_with(&run(&["robot", "show", typo.to_str().unwrap()], ""), &["typo.toml:3:1", "wheels"]);
}

#[test]
fn ik_json_contract_and_batch_failures_keep_reading() {
    let input = concat!(
        "{\"xyz_mm\":[950,-250,1430],\"rpy_deg\":[0,25,30]}\n",
        "{\"xyz_mm\":[5000,0,0],\"rpy_deg\":[0,0,0]}\n",
        "not json at all\n",
        "{\"T\":[[1,0,0,500],[0,1,0,0],[0,0,1,1495],[0,0,0,1]],\"seed_deg\":[1,1,1,1,1,1]}\n",
    );
    let o = run(&["ik", "--robot", "manutec-r3", "--json", "--method", "numeric"], input);
    let lines = json_lines(&stdout(&o));
    assert_eq!(lines.len(), 4, "{}", stdout(&o));
    assert_eq!(lines[0]["ok"], true);
    assert!(lines[0]["position_error_mm"].as_f64().unwrap() <= 0.5);
    assert!(lines[0]["iterations"].as_u64().unwrap() > 0);
    assert_eq!(lines[1]["ok"], false);
    let e = lines[1]["error"].as_str().unwrap();
    assert!(e.contains("line 2") && e.contains("mm"), "{e}");
    assert_eq!(lines[2]["ok"], false);
    assert_eq!(lines[2]["error"], "line 3: `not` is not a number");
    assert_eq!(lines[3]["ok"], true);
    assert!(!o.status.success(), "failed targets give a non-zero exit");
}

#[test]
fn ik_all_gives_every_configuration() {
    let o =
        run(&["ik", "--robot", "manutec-r3", "--pose", "600", "200", "900", "10", "30", "40", "--all", "--json"], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let solutions = v["solutions_deg"].as_array().unwrap();
    assert!(!solutions.is_empty());
    // Every solution reproduces the pose.
    for s in solutions {
        let q: Vec<String> = s.as_array().unwrap().iter().map(|x| x.to_string()).collect();
        let mut args = vec!["fk", "--robot", "manutec-r3", "--json"];
        args.extend(q.iter().map(String::as_str));
        let f: Value = serde_json::from_str(stdout(&run(&args, "")).trim()).unwrap();
        let xyz: Vec<f64> = f["xyz_mm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert!((xyz[0] - 600.0).abs() < 1e-6 && (xyz[1] - 200.0).abs() < 1e-6 && (xyz[2] - 900.0).abs() < 1e-6);
    }
    assert_fails_with(
        &run(&["ik", "--robot", "kraft", "--pose", "700", "0", "600", "0", "0", "0", "--all"], ""),
        &["no analytic"],
    );
}

fn fk_xyz(robot: &str, extra: &[&str], q: &[&str]) -> Vec<f64> {
    let mut args = vec!["fk", "--robot", robot, "--json"];
    args.extend(extra);
    args.extend(q);
    let o = run(&args, "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).expect("a JSON line");
    v["xyz_mm"].as_array().expect("xyz_mm").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

/// A URDF is a robot wherever one is asked for; `robot import` writes its description and
/// `robot export` writes any robot's URDF, each giving the same forward kinematics.
#[test]
fn urdf_robots_import_and_export() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = "examples/robots/urdf/kr16_2.urdf";
    let q = ["10", "-30", "40", "20", "30", "40"];
    let o = run(&["robot", "show", urdf], "");
    let text = stdout(&o);
    assert!(
        text.contains("general chain") && text.contains("generated from the links") && text.contains("mesh"),
        "{text}"
    );
    assert!(text.contains("closed-form IK: yes"), "{text}");

    let toml = dir.path().join("kr16.toml");
    let o = run(&["robot", "import", urdf, "-o", toml.to_str().unwrap()], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(close(&fk_xyz(toml.to_str().unwrap(), &[], &q), &fk_xyz(urdf, &[], &q)));
    let copy = dir.path().join("copy.urdf");
    std::fs::copy(common::root().join(urdf), &copy).unwrap();
    assert_fails_with(
        &run(&["robot", "import", copy.to_str().unwrap(), "-o", copy.to_str().unwrap()], ""),
        &["overwrite"],
    );
    assert_fails_with(&run(&["robot", "import", "robots/kraft.toml", "-o", "/dev/null"], ""), &["reads a URDF"]);

    let exported = dir.path().join("manutec.urdf");
    let o = run(&["robot", "export", "manutec-r3", "-o", exported.to_str().unwrap()], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(close(&fk_xyz(exported.to_str().unwrap(), &[], &q), &fk_xyz("manutec-r3", &[], &q)));
    let o = run(&["robot", "show", exported.to_str().unwrap()], "");
    assert!(stdout(&o).contains("standard DH") && !stdout(&o).contains("generated from the links"), "{}", stdout(&o));

    // The tip: the UR5's ee_link is 0.0823 m beyond wrist 3 along y, as tool0.
    let ur5 = "examples/robots/urdf/ur5.urdf";
    assert!(close(&fk_xyz(ur5, &["--tip", "ee_link"], &q), &fk_xyz(ur5, &[], &q)));
    assert_fails_with(
        &run(&["fk", "--robot", ur5, "--tip", "nowhere", "0", "0", "0", "0", "0", "0"], ""),
        &["no link `nowhere`"],
    );
    assert_fails_with(
        &run(
            &[
                "fk",
                "--robot",
                "crates/kin/tests/fixtures/urdf_bad/prismatic_joint_in_chain.urdf",
                "0",
                "0",
                "0",
                "0",
                "0",
                "0",
            ],
            "",
        ),
        &["joint `joint_3` is prismatic"],
    );
}

/// The closed form on any spherical wrist, and the numeric method where there is none.
#[test]
fn ik_on_any_arm() {
    let puma = "examples/robots/puma560.toml";
    let o = run(&["ik", "--robot", puma, "--pose", "500", "200", "600", "10", "100", "40", "--all", "--json"], "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(!v["solutions_deg"].as_array().unwrap().is_empty(), "{v}");
    let ur5 = "examples/robots/urdf/ur5.urdf";
    let pose = ["400", "100", "300", "180", "0", "90"];
    let mut args = vec!["ik", "--robot", ur5, "--method", "analytic", "--pose"];
    args.extend(pose);
    assert_fails_with(&run(&args, ""), &["axes 4 and 6 are parallel and 94.65 mm apart", "numeric"]);
    let mut args = vec!["ik", "--robot", ur5, "--json", "--seed", "0", "-90", "90", "-90", "-90", "0", "--pose"];
    args.extend(pose);
    let o = run(&args, "");
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["position_error_mm"].as_f64().unwrap() < 1e-6, "{v}");
}
