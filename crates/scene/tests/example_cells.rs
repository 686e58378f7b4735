//! Every example cell loads, compiles, shows, draws and builds a checker.

use std::path::{Path, PathBuf};

use trajeto_scene::{Cell, Checker, CollisionTest, Drawing, Engine, EnvironmentData, RenderOptions, Role, View};

fn cell_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cells");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples directory")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_example_cell_loads_and_is_usable() {
    let files = cell_files();
    assert!(files.len() >= 2, "{files:?}");
    for path in files {
        let cell = Cell::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let robot = cell.robot().unwrap();
        assert!(cell.tool().is_some(), "{}", path.display());
        assert!(cell.with_role(Role::Panel).count() >= 1);
        let compiled = cell.compile();
        let json = serde_json::to_string(&compiled).unwrap();
        assert!(json.contains("\"role\":\"panel\"") && json.contains("\"frame\":\"flange\""), "{json}");
        let show = EnvironmentData::of_cell(&cell, &robot.flange_pose(&robot.home()));
        assert_eq!(show.parts.len(), compiled.parts.len());
        let svg = Drawing::of_cell(&cell, Some((&robot, &robot.home())))
            .to_svg(&View::ALL, &RenderOptions::default())
            .unwrap();
        assert!(svg.len() > 1000);
        // At home the arm is clear of everything in the thesis's cells.
        let checker = Checker::new(&robot, &cell);
        for engine in [Engine::Thesis, Engine::Exact] {
            let contacts = checker.check(&robot.home(), &[CollisionTest::All], 0.0, engine);
            assert!(contacts.is_empty(), "{} {engine}: {contacts:?}", path.display());
        }
    }
}
