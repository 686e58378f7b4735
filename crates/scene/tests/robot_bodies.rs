//! The robot bodies of the built-in descriptions: free of themselves where an arm works, and
//! in contact where the thesis found contact.

use trajeto_kin::{JointVector, Robot};
use trajeto_scene::{Cell, Checker, CollisionTest, Contact, Engine};

fn deg(q: [f64; 6]) -> JointVector {
    q.map(f64::to_radians)
}

fn self_contacts(robot: &Robot, q: [f64; 6], safety_mm: f64, engine: Engine) -> Vec<Contact> {
    let checker = Checker::new(robot, &Cell::empty(robot.name()));
    checker.check(&deg(q), &[CollisionTest::RobotRobot], safety_mm, engine)
}

/// Home, Table 5.3's final joints (sims 1–6) and a few more poses inside the limits.
const MANUTEC_POSES: [[f64; 6]; 9] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-16.5, -12.95, 52.56, -40.9, -27.92, 81.15],
    [1.03, -10.46, 39.08, 20.89, -25.21, 10.29],
    [-42.35, -2.41, 12.68, 99.71, 24.73, -24.57],
    [1.02, 22.07, 9.11, 19.12, -27.62, 12.27],
    [20.52, -15.29, 50.04, 17.66, -34.35, -5.11],
    [90.0, 10.0, 30.0, 45.0, 60.0, 90.0],
    [-120.0, 10.0, 80.0, -90.0, -90.0, 180.0],
    [45.0, 20.0, -30.0, 30.0, 45.0, 0.0],
];

const KRAFT_POSES: [[f64; 6]; 5] = [
    [0.0, 60.0, -100.0, 40.0, 0.0, 0.0],
    [30.0, 45.0, -80.0, 20.0, 20.0, 45.0],
    [-45.0, 90.0, -120.0, 0.0, -30.0, -60.0],
    [0.0, 30.0, -40.0, 10.0, 0.0, 0.0],
    [60.0, 100.0, -60.0, -30.0, 50.0, 90.0],
];

#[test]
fn bodies_are_free_of_themselves_at_home_and_ordinary_poses() {
    for (name, poses) in [("manutec-r3", &MANUTEC_POSES[..]), ("kraft", &KRAFT_POSES[..])] {
        let robot = Robot::builtin(name).unwrap();
        assert!(robot.body().len() >= 7, "{name} has a body");
        for q in poses {
            robot.check_limits(&deg(*q)).unwrap();
            for engine in [Engine::Thesis, Engine::Exact] {
                let contacts = self_contacts(&robot, *q, 0.0, engine);
                assert!(contacts.is_empty(), "{name} {q:?} {engine}: {contacts:?}");
            }
        }
    }
}

#[test]
fn manutec_is_free_of_itself_at_zero_even_with_a_margin() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let contacts = self_contacts(&robot, [0.0; 6], 10.0, Engine::Thesis);
    assert!(contacts.is_empty(), "{contacts:?}");
}

/// §8.5.1, Table 8.5: in Simulation 3 the base meets the lower end of a link at the start
/// and end points of the collision, at safety 0.05.
#[test]
fn simulation_3_collision_of_table_8_5_is_base_against_forearm() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    for q in [[6.23, 38.91, -25.91, -6.41, 76.08, 1.44], [3.79, 41.41, -31.37, -4.4, 44.74, 0.94]] {
        for engine in [Engine::Thesis, Engine::Exact] {
            let contacts = self_contacts(&robot, q, 0.05, engine);
            assert!(
                contacts.iter().any(|c| c.parts == ["base".to_string(), "link3".to_string()]),
                "{q:?} {engine}: {contacts:?}"
            );
        }
    }
    // Before the collision (the arm on its way down, segment 7), the base is clear.
    let before = self_contacts(&robot, [6.0, 20.0, -5.0, -6.0, 70.0, 1.0], 0.05, Engine::Exact);
    assert!(before.is_empty(), "{before:?}");
}

/// The example arms of every chain form, with bodies generated from their links, and every
/// robot exported as URDF and read back (its body then comes from the URDF's primitives):
/// free of themselves at home with both engines.
#[test]
fn generated_and_urdf_bodies_are_free_of_themselves_at_home() {
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots");
    let mut robots: Vec<Robot> = Robot::builtin_names().map(|n| Robot::builtin(n).unwrap()).collect();
    let files = ["puma560.toml", "ur5.toml", "ur10.toml", "kr5.toml", "irb140.toml", "random-mdh.toml"]
        .map(String::from)
        .into_iter()
        .chain(["kr16_2", "kr120r2500pro", "kr6r900sixx", "ur5", "random-6r"].map(|f| format!("urdf/{f}.urdf")));
    for file in files {
        let robot = Robot::load(examples.join(&file).to_str().unwrap()).unwrap();
        assert!(robot.body_generated(), "{file}");
        robots.push(robot);
    }
    let exported: Vec<Robot> = robots
        .iter()
        .map(|r| {
            let source = trajeto_io::Memory::new().with_file("r.urdf", trajeto_kin::urdf::to_urdf(r));
            Robot::load_from(&source, "r.urdf").unwrap()
        })
        .collect();
    for robot in robots.iter().chain(&exported) {
        let home = robot.home().map(f64::to_degrees);
        for engine in [Engine::Thesis, Engine::Exact] {
            let contacts = self_contacts(robot, home, 0.0, engine);
            assert!(contacts.is_empty(), "{} ({}) {engine}: {contacts:?}", robot.name(), robot.chain().form_name());
        }
    }
}

/// The cell tests on a general chain: an obstacle where a KUKA's forearm is at home is hit by
/// that link, and missed once the arm turns away.
#[test]
fn a_general_chain_meets_an_obstacle() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/urdf/kr16_2.urdf");
    let robot = Robot::load(path.to_str().unwrap()).unwrap();
    let elbow = robot.link_frames(&robot.home())[3].position_mm;
    let text = format!(
        "robot = \"{}\"\ntip = \"tool0\"\n[[obstacle]]\nname = \"post\"\nshape = {{ sphere = {{ radius_mm = 60 }} }}\npose = [{}, {}, {}, 0, 0, 0]\n",
        path.display(),
        elbow.x + 300.0,
        elbow.y,
        elbow.z
    );
    let cell = Cell::from_toml_str(&text, "cell.toml").unwrap();
    assert_eq!(cell.tip.as_deref(), Some("tool0"));
    assert_eq!(cell.robot().unwrap().tcp_pose(&robot.home()), robot.tcp_pose(&robot.home()));
    let checker = Checker::new(&robot, &cell);
    let hits = checker.check(&robot.home(), &[CollisionTest::RobotEnvironment], 0.0, Engine::Exact);
    assert!(hits.iter().any(|c| c.parts[0] == "link3"), "{hits:?}");
    let turned = deg([90.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(checker.check(&turned, &[CollisionTest::RobotEnvironment], 0.0, Engine::Exact).is_empty());
}
