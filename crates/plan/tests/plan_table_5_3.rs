//! Thesis Table 5.3: the final joints of the Chapter 5 simulations (SPEC.md §2.1 lists the rows
//! that reproduce their targets; rows 7 and 9 are typos in the thesis and are not compared).

use std::path::PathBuf;

use trajeto_plan::{Parameters, PlanOptions, Task, plan};

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/chapter5").join(name)
}

/// (file, the final joints of each segment in deg)
const ROWS: [(&str, &[[f64; 6]]); 8] = [
    ("sim01.toml", &[[-16.5, -12.95, 52.56, -40.9, -27.92, 81.15]]),
    ("sim02.toml", &[[1.03, -10.46, 39.08, 20.89, -25.21, 10.29]]),
    ("sim03.toml", &[[1.02, -10.45, 39.08, 20.89, -25.21, 10.29]]),
    ("sim04.toml", &[[-42.35, -2.41, 12.68, 99.71, 24.73, -24.57]]),
    ("sim05.toml", &[[1.02, 22.07, 9.11, 19.12, -27.62, 12.27]]),
    ("sim06.toml", &[[20.52, -15.29, 50.04, 17.66, -34.35, -5.11]]),
    ("sim08.toml", &[[0.0, -16.12, 33.63, 0.0, -17.51, 0.0], [0.0; 6]]),
    ("sim10.toml", &[[1.16, -0.89, 4.71, -112.01, 9.56, 113.65], [1.19, -5.87, 26.06, -155.06, 21.77, 158.47]]),
];

#[test]
fn table_5_3_final_joints() {
    let mut report = String::new();
    let mut worst = 0.0f64;
    for (file, expected) in ROWS {
        let task = Task::from_file(example(file)).unwrap();
        let robot = task.load_robot_from(&trajeto_io::Disk::unbounded(), "task").unwrap();
        let result = plan(&robot, &task, &PlanOptions::default(), &mut trajeto_plan::Job::unattended()).unwrap();
        assert!(result.complete(), "{file}: {:?}", result.failure);
        for (seg, want) in result.segments.iter().zip(expected.iter()) {
            let got = seg.final_q.map(f64::to_degrees);
            report.push_str(&format!(
                "{file} seg {}: {:?} vs {:?}\n",
                seg.index,
                got.map(|v| (v * 100.0).round() / 100.0),
                want
            ));
            // The first segment of sim 10 is 4.3 mm / 0.5° off its own target in the thesis.
            let approximate = file == "sim10.toml" && seg.index == 1;
            for j in 0..6 {
                let tol = if approximate {
                    3.0
                } else if j < 3 {
                    0.5
                } else {
                    1.0
                };
                let d = (got[j] - want[j]).abs();
                worst = worst.max(d);
                assert!(
                    d <= tol,
                    "{file} segment {} joint {}: {} vs {} (tol {tol})\n{report}",
                    seg.index,
                    j + 1,
                    got[j],
                    want[j]
                );
            }
        }
    }
    eprintln!("{report}worst {worst:.3}°");
}

/// The default generator (slerp orientation, 5° step cap) lands on the thesis's joints too,
/// except for simulation 10: it starts at the wrist singularity with a roll the wrist cannot
/// make there, and the default reaches the same poses with the wrist flipped.
#[test]
fn table_5_3_with_the_default_generator() {
    for (file, expected) in ROWS.iter().filter(|(f, _)| *f != "sim10.toml") {
        let mut task = Task::from_file(example(file)).unwrap();
        let defaults = Parameters::default();
        task.parameters.orientation = defaults.orientation;
        task.parameters.max_step_deg = defaults.max_step_deg;
        let robot = task.load_robot_from(&trajeto_io::Disk::unbounded(), "task").unwrap();
        let result = plan(&robot, &task, &PlanOptions::default(), &mut trajeto_plan::Job::unattended()).unwrap();
        assert!(result.complete(), "{file}: {:?}", result.failure);
        for (seg, want) in result.segments.iter().zip(expected.iter()) {
            let got = seg.final_q.map(f64::to_degrees);
            for j in 0..6 {
                let tol = if j < 3 { 0.5 } else { 1.0 };
                assert!(
                    (got[j] - want[j]).abs() <= tol,
                    "{file} segment {} joint {}: {} vs {}",
                    seg.index,
                    j + 1,
                    got[j],
                    want[j]
                );
            }
        }
    }
}
