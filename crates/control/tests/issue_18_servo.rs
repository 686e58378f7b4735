//! Issue 18, item 6: the rig's hydraulic servo model — the spool's overlap, the seals'
//! stiction, the supply pressure's limit on speed — beside the ideal model it replaced, which
//! stays an option; and a healthy automatic run on the hydraulic one.
//!
//! The physics is stepped in process on the rig's own clock (no wall clock, so every figure is
//! exact and repeatable); the run goes through the real Modbus driver and supervisor.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use common::{Bench, kraft, project, rig_config, root};
use trajeto_control::ControllerConfig;
use trajeto_control::io::map::coil;
use trajeto_control::io::with_bit;
use trajeto_control::rig::{Hydraulics, Model, RigConfig, Servo};
use trajeto_control::state::{Event, RunEnd};
use trajeto_control::{RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

/// The rig's step, s (as its clock's).
const STEP_S: f64 = 0.002;
/// J1's top speed in the Kraft's description, deg/s, and the MSC's gain, 1/s: the error at
/// which J1's amplifier puts its spool at full stroke is their ratio, deg.
const J1_TOP_DEG_S: f64 = 45.0;
const GAIN_PER_S: f64 = 15.0;
const FULL_STROKE_ERROR_DEG: f64 = J1_TOP_DEG_S / GAIN_PER_S;

/// A pressurised cell, the master driving the slave, on `servo`, without the valves' leak (it
/// would blur the dead band's and the friction's figures by a few thousandths of a degree).
fn cell(servo: Servo) -> Model {
    let robot = kraft();
    let config = RigConfig { servo, drift_deg_s: [0.0; 6], ..RigConfig::for_robot(&robot) };
    let mut m = Model::new(&robot, config);
    m.set_coils(with_bit(0, coil::HYDRAULIC_PRESSURE, true));
    m
}

fn hydraulic(h: Hydraulics) -> Model {
    cell(Servo::Hydraulic(h))
}

/// Steps `m` for `seconds`, feeding its watchdog as the controller would; gives J1's fastest
/// speed meanwhile, deg/s.
fn run(m: &mut Model, seconds: f64) -> f64 {
    let mut fastest_deg_s = 0.0_f64;
    for _ in 0..(seconds / STEP_S).round() as usize {
        m.feed_watchdog();
        m.step(STEP_S);
        fastest_deg_s = fastest_deg_s.max(m.state().slave_speed_deg_s[0].abs());
    }
    fastest_deg_s
}

/// Moves the master's J1 target by `step_deg`, lets the cell settle, and gives how far the
/// slave's J1 moved, deg.
fn nudge(m: &mut Model, step_deg: f64) -> f64 {
    let before = m.state().slave_deg;
    let mut target = m.master_target();
    target[0] += step_deg;
    m.set_master_target(target);
    run(m, 2.0);
    m.state().slave_deg[0] - before[0]
}

#[test]
fn the_spools_overlap_is_a_dead_band() {
    // Overlap alone (no friction): 5 % of the stroke is J1's error of 0.15°.
    let h = Hydraulics { overlap_percent: 5.0, breakaway_percent: 0.0, coulomb_percent: 0.0, ..Hydraulics::default() };
    let dead_band_deg = 0.05 * FULL_STROKE_ERROR_DEG;
    let mut m = hydraulic(h);
    assert_eq!(nudge(&mut m, 0.1), 0.0, "a command inside the overlap lets no oil through");
    // A larger one (0.5° in all) moves the joint, which stops where its error re-enters the
    // dead band (the spool's lag carries it a little way in).
    let moved = nudge(&mut m, 0.4);
    let short_deg = 0.5 - moved;
    assert!((0.8 * dead_band_deg..dead_band_deg).contains(&short_deg), "moved {moved}°, short by {short_deg}°");
    // The ideal valve has none: the same small command moves the joint to its reference.
    let mut ideal = cell(Servo::Ideal);
    assert!((nudge(&mut ideal, 0.1) - 0.1).abs() < 1e-3);
}

#[test]
fn a_joint_at_rest_breaks_away_only_past_its_static_friction() {
    // Friction alone (no overlap): breakaway at 5 % of the drive (0.15° of J1's error), the
    // moving joint's Coulomb friction at 1 % (0.03°).
    let h = Hydraulics { overlap_percent: 0.0, breakaway_percent: 5.0, coulomb_percent: 1.0, ..Hydraulics::default() };
    let mut m = hydraulic(h);
    assert_eq!(nudge(&mut m, 0.1), 0.0, "under the breakaway level the seals hold the joint");
    // At 0.2° it breaks away, and, moving, runs on down to the Coulomb level (the spool's lag
    // carries it a little below): beyond the 0.1° a joint at rest would not have moved for.
    let moved = nudge(&mut m, 0.1);
    let short_deg = 0.2 - moved;
    let coulomb_deg = 0.01 * FULL_STROKE_ERROR_DEG;
    assert!((0.6 * coulomb_deg..coulomb_deg).contains(&short_deg), "moved {moved}°, short by {short_deg}°");
    assert!(short_deg < 0.1, "stick-slip: the moving joint goes nearer than it starts from");
    assert_eq!(m.state().slave_speed_deg_s[0], 0.0, "it sticks again");
}

#[test]
fn a_lower_supply_pressure_lowers_the_top_speed() {
    // A 60° step saturates J1's amplifier for over a second.
    let fastest = |supply_bar: f64| {
        let mut m = hydraulic(Hydraulics { supply_bar, ..Hydraulics::default() });
        let mut target = m.state().slave_deg;
        target[0] += 60.0;
        m.set_master_target(target);
        run(&mut m, 3.0)
    };
    let rated = Hydraulics::default();
    let full_deg_s = fastest(rated.supply_bar);
    assert!((full_deg_s - J1_TOP_DEG_S).abs() < 0.01, "at the rated supply, the rated top speed: {full_deg_s}");
    // At 139 bar the valve has 69 bar across it where it had 137: √(69/137) of the speed.
    let low_deg_s = fastest(139.0);
    let share = ((139.0 - rated.load_bar) / (rated.rated_supply_bar - rated.load_bar)).sqrt();
    assert!((low_deg_s - share * J1_TOP_DEG_S).abs() < 0.01, "{low_deg_s} deg/s at 139 bar");
    assert!(fastest(100.0) < low_deg_s, "lower still, slower still");
}

#[test]
fn the_ideal_option_is_the_rig_as_it_was() {
    // The model before issue 18, written out: the amplifier's command, clamped to the top
    // speed, through the valve's first-order lag; the joint integrates it.
    let mut m = cell(Servo::Ideal);
    let config = m.config().clone();
    let lag = (STEP_S / config.valve_lag_s).min(1.0);
    let (mut deg, mut speed_deg_s) = (m.state().slave_deg[0], 0.0);
    let mut target = m.state().slave_deg;
    target[0] += 20.0;
    m.set_master_target(target);
    for _ in 0..1000 {
        m.feed_watchdog();
        m.step(STEP_S);
        let state = m.state();
        let wanted = (config.servo_gain_per_s * (state.master_deg[0] - deg)).clamp(-J1_TOP_DEG_S, J1_TOP_DEG_S);
        speed_deg_s += (wanted - speed_deg_s) * lag;
        deg += speed_deg_s * STEP_S;
        assert!((state.slave_deg[0] - deg).abs() < 1e-9, "at {} s: {} vs {deg}", state.time_s, state.slave_deg[0]);
    }
    assert!((deg - target[0]).abs() < 0.01, "it got there");
}

#[test]
fn the_hydraulic_model_is_deterministic() {
    let go = || {
        let mut m = cell(Servo::default());
        let mut target = m.state().slave_deg;
        target = std::array::from_fn(|i| target[i] + [12.0, -8.0, 15.0, 30.0, -20.0, 5.0][i]);
        m.set_master_target(target);
        run(&mut m, 1.5);
        (m.state(), m.sample())
    };
    assert_eq!(go(), go());
}

#[test]
fn a_healthy_arm_on_the_hydraulic_model_runs_the_kraft_rectangle() {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    let rectangle = Trajectory::from_radians(Header::named("rectangle"), &planned.points);
    let rig = RigConfig { servo: Servo::default(), ..rig_config(&[]) };
    assert!(matches!(rig.servo, Servo::Hydraulic(_)), "the hydraulic model, the rig's default");
    let bench = Bench::with(rig, project(None), ControllerConfig::for_robot(&kraft()));
    let items = vec![RunItem::new("rectangle", &rectangle, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    let Event::RunFinished { summary } = finished.event else { unreachable!() };
    // Neither the follow check nor the following error stops a healthy arm, and it tracks as
    // rig_run.rs states for the ideal one (5° at half speed, on a shared machine).
    assert_eq!(summary.end, RunEnd::Completed, "{summary:?}");
    for (joint, e) in summary.max_tracking_error_deg.iter().enumerate() {
        assert!(*e < 5.0, "J{} lagged {e:.2}°: {summary:?}", joint + 1);
    }
    // It holds the last point: friction leaves each joint within its dead band and stick band
    // (hundredths of a degree at the defaults), well inside half a degree.
    let last = rectangle.points_deg().last().unwrap();
    let settled = |truth: [f64; 6]| (0..6).all(|i| (truth[i] - last[i]).abs() < 0.5);
    let s = bench.wait(2.0, |_| settled(bench.rig.state().slave_deg));
    assert!(s.stop.is_none(), "{s:?}");
}
