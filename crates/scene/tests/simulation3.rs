//! The Simulation 3 cell (§8.1.3): its holes are where Table 8.3's targets put the pin, and
//! the pin meets a hole when it is pushed in.

use std::path::Path;

use nalgebra::Vector3;
use trajeto_kin::Pose;
use trajeto_scene::{Cell, Checker, CollisionTest, Engine, EnvironmentData};

fn cell() -> Cell {
    Cell::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cells/simulation3.toml"))
        .expect("example cell")
}

/// Table 8.3's hole targets: position and tool orientation (ψ, θ, φ).
const TARGETS: [([f64; 3], [f64; 3]); 8] = [
    ([900.0, 60.0, 1400.0], [0.0, 89.0, 0.0]),
    ([900.0, 60.0, 1100.0], [0.0, 89.0, 0.0]),
    ([900.0, 60.0, 800.0], [0.0, 89.0, 0.0]),
    ([900.0, 210.0, 1100.0], [0.0, 89.0, 0.0]),
    ([900.0, -90.0, 1100.0], [0.0, 89.0, 0.0]),
    ([100.0, 800.0, 1100.0], [-89.0, 0.0, 0.0]),
    ([400.0, 800.0, 1100.0], [-89.0, 0.0, 0.0]),
    ([700.0, 800.0, 1100.0], [-89.0, 0.0, 0.0]),
];

#[test]
fn holes_lie_on_the_task_targets_of_table_8_3() {
    let cell = cell();
    let data = EnvironmentData::of_cell(&cell, &Pose::IDENTITY);
    let holes: Vec<(Vector3<f64>, Vector3<f64>)> = cell
        .objects
        .iter()
        .flat_map(|o| o.object.parts(&o.mount))
        .filter(|p| p.object.name.starts_with("Cilindro"))
        .map(|p| (p.pose.position_mm, p.pose.rotation.column(2).into_owned()))
        .collect();
    assert_eq!(holes.len(), 8);
    assert_eq!(data.parts.iter().filter(|p| p.name.starts_with("Cilindro")).count(), 8);
    for (xyz, [psi, theta, phi]) in TARGETS {
        let target = Vector3::from(xyz);
        let tool_axis = Pose::from_xyz_rpy(0.0, 0.0, 0.0, psi, theta, phi).rotation.column(2).into_owned();
        let hole = holes.iter().find(|(base, _)| (base - target).norm() <= 1.0);
        let Some((_, axis)) = hole else { panic!("no hole at {xyz:?}: {holes:?}") };
        // The hole's axis runs into the panel along the tool's approach, within the 1° the
        // targets tilt it by.
        assert!(axis.angle(&tool_axis).to_degrees() < 1.01, "{xyz:?}: axis {axis:?}, tool {tool_axis:?}");
    }
}

#[test]
fn show_prints_a_hole_as_the_cli_documents() {
    let cell = cell();
    let data = EnvironmentData::of_cell(&cell, &Pose::IDENTITY);
    let meio = data.parts.iter().find(|p| p.file == "CILIND_M.DEF").unwrap();
    assert_eq!(
        serde_json::to_string(meio).unwrap(),
        r#"{"name":"Cilindro Meio","path":"Painel5p/Cilindros Horizontais/Cilindro Meio","kind":"cylinder","file":"CILIND_M.DEF","local":{"xyz_mm":[0,250,500],"rpy_deg":[0,90,0]},"world":{"xyz_mm":[900,60,1100],"rpy_deg":[0,90,0]},"dims_mm":{"radius":15,"height":20}}"#
    );
    let plate = data.parts.iter().find(|p| p.file == "PAINEL_1.DEF").unwrap();
    assert_eq!(serde_json::to_string(&plate.dims_mm).unwrap(), r#"{"x":13,"y":200,"z":900}"#);
}

/// Joints that put the tool centre point (the flange, as in the thesis) at `xyz` with the
/// tool orientation `rpy`.
fn reach(cell: &Cell, xyz: [f64; 3], rpy: [f64; 3]) -> (trajeto_kin::Robot, trajeto_kin::JointVector) {
    let robot = cell.robot().expect("robot");
    let target = Pose::from_xyz_rpy(xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]);
    let q = robot.ik_analytic_nearest(&target, &robot.home()).expect("reachable").q;
    assert!((robot.tcp_pose(&q).position_mm - Vector3::from(xyz)).norm() < 1e-6);
    (robot, q)
}

/// The panel tests only: near its base the arm meets itself on these tasks, as the thesis
/// found (§8.5.1), and the thesis's engine says so with its margin of cover.
const PANEL_TESTS: [CollisionTest; 2] = [CollisionTest::ToolPanel, CollisionTest::RobotPanel];

#[test]
fn the_pin_meets_the_hole_only_once_pushed_in() {
    let cell = cell();
    // Inserted: the flange 60 mm short of the panel's face (the thesis engine covers the flange
    // disc with spheres that stand out of its face), the 120 mm pin through the hole.
    for (approach, inserted, rpy, hole) in [
        (
            [650.0, 60.0, 1100.0],
            [840.0, 60.0, 1100.0],
            [0.0, 89.0, 0.0],
            "Painel5p/Cilindros Horizontais/Cilindro Meio",
        ),
        ([400.0, 550.0, 1100.0], [400.0, 740.0, 1100.0], [-89.0, 0.0, 0.0], "Painel31/Cilindro Meio"),
    ] {
        for engine in [Engine::Thesis, Engine::Exact] {
            let (robot, q) = reach(&cell, approach, rpy);
            let checker = Checker::new(&robot, &cell);
            let free = checker.check(&q, &PANEL_TESTS, 0.0, engine);
            assert!(free.is_empty(), "{approach:?} {engine}: {free:?}");
            let (_, q) = reach(&cell, inserted, rpy);
            let contacts = checker.check(&q, &PANEL_TESTS, 0.0, engine);
            assert!(
                contacts
                    .iter()
                    .any(|c| c.test == CollisionTest::ToolPanel && c.parts[0] == "Pino" && c.parts[1] == hole),
                "{inserted:?} {engine}: {contacts:?}"
            );
            assert!(contacts.iter().all(|c| c.test == CollisionTest::ToolPanel), "{contacts:?}");
            assert!(checker.any_contact(&q, &[CollisionTest::ToolPanel], 0.0, engine));
            assert!(!checker.any_contact(&q, &[CollisionTest::RobotPanel, CollisionTest::RobotTool], 0.0, engine));
            if engine == Engine::Exact {
                assert!(contacts.iter().all(|c| c.distance_mm == Some(0.0)), "{contacts:?}");
            }
        }
    }
}
