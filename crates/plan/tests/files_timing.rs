//! The time law behind the CSV's time column and `info`'s duration: within every joint's
//! speed and acceleration, at rest at both ends, the classic synchronised trapezoid for a
//! single move.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::Robot;
use trajeto_plan::PlanError;
use trajeto_plan::timing::{JointLimits, TimeLaw, TimingError};
use trajeto_plan::trajectory::{Header, Trajectory};

fn limits(speed_deg_s: [f64; 6], accel_deg_s2: [f64; 6]) -> [JointLimits; 6] {
    std::array::from_fn(|i| JointLimits { max_speed_deg_s: speed_deg_s[i], max_accel_deg_s2: accel_deg_s2[i] })
}

fn uniform(speed: f64, accel: f64) -> [JointLimits; 6] {
    limits([speed; 6], [accel; 6])
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

/// Closed form of the synchronised move `Δ`: every joint follows `Δ_i · u(t)`, and `u` from 0
/// to 1 has the speed and acceleration of its most constrained joints.
fn synchronised_duration_s(delta_deg: [f64; 6], limits: &[JointLimits; 6]) -> f64 {
    let speed = (0..6).map(|i| limits[i].max_speed_deg_s / delta_deg[i].abs()).fold(f64::INFINITY, f64::min);
    let accel = (0..6).map(|i| limits[i].max_accel_deg_s2 / delta_deg[i].abs()).fold(f64::INFINITY, f64::min);
    if speed * speed / accel < 1.0 { 1.0 / speed + speed / accel } else { 2.0 / accel.sqrt() }
}

#[test]
fn a_single_move_is_the_synchronised_trapezoid() {
    // Joint 1: 90° at 30°/s, 60°/s² alone would take 90/30 + 30/60 = 3.5 s.
    let l = uniform(30.0, 60.0);
    let law = TimeLaw::new(&[[0.0; 6], [90.0, 0.0, 0.0, 0.0, 0.0, 0.0]], &l).unwrap();
    assert!(close(law.duration_s(), 3.5), "{}", law.duration_s());
    assert_eq!(law.point_times_s().len(), 2);
}

#[test]
fn a_short_move_is_the_triangle() {
    // 10° at 60°/s², never reaching 30°/s: 2·√(10/60) s.
    let law = TimeLaw::new(&[[0.0; 6], [0.0, 0.0, -10.0, 0.0, 0.0, 0.0]], &uniform(30.0, 60.0)).unwrap();
    assert!(close(law.duration_s(), 2.0 * (10.0f64 / 60.0).sqrt()), "{}", law.duration_s());
}

#[test]
fn joints_are_synchronised_by_the_most_constrained_one() {
    // Joint 2 limits the speed, joint 6 the acceleration: slower than either alone.
    let l = limits([100.0, 20.0, 100.0, 100.0, 100.0, 100.0], [100.0, 100.0, 100.0, 100.0, 100.0, 10.0]);
    let delta = [50.0, 40.0, -10.0, 0.0, 5.0, -30.0];
    let law = TimeLaw::new(&[[0.0; 6], delta], &l).unwrap();
    let expected = synchronised_duration_s(delta, &l);
    assert!(close(law.duration_s(), expected), "{} vs {expected}", law.duration_s());
    let alone_2: f64 = 40.0 / 20.0 + 20.0 / 100.0;
    let alone_6 = 2.0 * (30.0f64 / 10.0).sqrt();
    assert!(expected > alone_2.max(alone_6));
}

#[test]
fn collinear_points_take_the_time_of_the_single_move() {
    let l = limits([30.0, 40.0, 50.0, 60.0, 70.0, 80.0], [60.0, 50.0, 40.0, 30.0, 20.0, 10.0]);
    let end = [90.0, -20.0, 30.0, 0.0, 12.0, -7.0];
    let single = TimeLaw::new(&[[0.0; 6], end], &l).unwrap().duration_s();
    let points: Vec<[f64; 6]> = (0..=500).map(|k| end.map(|e| e * k as f64 / 500.0)).collect();
    let split = TimeLaw::new(&points, &l).unwrap().duration_s();
    assert!(close(split, single), "{split} vs {single}");
}

#[test]
fn a_sharp_corner_slows_the_arm_by_the_turn_bound() {
    // Joint 1 out 10°, then joint 2 out 10°: at the corner joint 1 stops and joint 2 starts,
    // a velocity change of σ·v on each; with σ² ≤ a·(L + L)/(2v) the corner speed is
    // σ = √(a·L/v), L = 10/v.
    let (v, a) = (30.0, 60.0);
    let points = [[0.0; 6], [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], [10.0, 10.0, 0.0, 0.0, 0.0, 0.0]];
    let law = TimeLaw::new(&points, &uniform(v, a)).unwrap();
    let length_s = 10.0 / v;
    let corner = (a * length_s / v).sqrt();
    // Each leg: from rest to σ = corner (or back) under α = a/v within L, peak √((σ²)/2 + αL).
    let alpha = a / v;
    let peak = ((corner * corner) / 2.0 + alpha * length_s).min(1.0_f64).sqrt();
    let accel_len = peak * peak / (2.0 * alpha);
    let decel_len = (peak * peak - corner * corner) / (2.0 * alpha);
    let leg = peak / alpha + (peak - corner) / alpha + (length_s - accel_len - decel_len) / peak;
    assert!(close(law.duration_s(), 2.0 * leg), "{} vs {}", law.duration_s(), 2.0 * leg);
    let state = |t| law.state_at(&points, t).unwrap();
    let t1 = law.point_times_s()[1];
    assert!((state(t1 - 1e-9).velocity_deg_s[0] - corner * v).abs() < 1e-6);
    assert_eq!(state(t1 - 1e-9).velocity_deg_s[1], 0.0);
    assert!((state(t1).velocity_deg_s[1] - corner * v).abs() < 1e-9);
    assert_eq!(state(t1).velocity_deg_s[0], 0.0);
}

/// Checks a law by sampling: limits, rest at the ends, points reached at their times.
fn check(points: &[[f64; 6]], l: &[JointLimits; 6], law: &TimeLaw) {
    let times = law.point_times_s();
    assert_eq!(times.len(), points.len());
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "time goes back");
    for (t, p) in times.iter().zip(points) {
        let s = law.state_at(points, *t).expect("state");
        assert!(s.q_deg.iter().zip(p).all(|(a, b)| (a - b).abs() < 1e-6), "at {t}: {:?} vs {p:?}", s.q_deg);
    }
    let at_start = law.state_at(points, 0.0).expect("state");
    let at_end = law.state_at(points, law.duration_s()).expect("state");
    assert!(at_start.velocity_deg_s.iter().all(|v| v.abs() < 1e-9), "{at_start:?}");
    assert!(at_end.velocity_deg_s.iter().all(|v| *v == 0.0), "{at_end:?}");
    let samples = 20 * points.len();
    for k in 0..=samples {
        let t = law.duration_s() * k as f64 / samples as f64;
        let s = law.state_at(points, t).expect("state");
        for (j, limit) in l.iter().enumerate() {
            assert!(s.velocity_deg_s[j].abs() <= limit.max_speed_deg_s * (1.0 + 1e-9), "t {t} joint {j}: {s:?}");
            assert!(s.acceleration_deg_s2[j].abs() <= limit.max_accel_deg_s2 * (1.0 + 1e-9), "t {t} joint {j}: {s:?}");
        }
    }
}

#[test]
fn random_paths_respect_the_limits() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for _ in 0..200 {
        let l: [JointLimits; 6] = std::array::from_fn(|_| JointLimits {
            max_speed_deg_s: rng.random_range(5.0..200.0),
            max_accel_deg_s2: rng.random_range(5.0..500.0),
        });
        let len = rng.random_range(1..40);
        let mut q = [0.0; 6];
        let points: Vec<[f64; 6]> = (0..len)
            .map(|_| {
                // Some steps repeat the point, some are tiny, some large.
                if rng.random_bool(0.1) {
                    return q;
                }
                let scale = 10f64.powi(rng.random_range(-3..2));
                for v in &mut q {
                    *v += rng.random_range(-1.0..1.0) * scale;
                }
                q
            })
            .collect();
        let law = TimeLaw::new(&points, &l).unwrap();
        assert!(law.duration_s().is_finite());
        check(&points, &l, &law);
    }
}

#[test]
fn a_planned_looking_trajectory_on_the_manutec_respects_its_limits() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let l = JointLimits::of(&robot);
    let points: Vec<[f64; 6]> = (0..=300)
        .map(|k| {
            let s = k as f64 / 300.0 * std::f64::consts::PI;
            [40.0 * s.sin(), 20.0 * s, -15.0 * s.cos(), 5.0, 30.0 * (2.0 * s).sin(), 0.0]
        })
        .collect();
    let law = TimeLaw::new(&points, &l).unwrap();
    check(&points, &l, &law);
}

#[test]
fn no_points_one_point_and_repeats_take_no_time() {
    let l = uniform(10.0, 10.0);
    assert_eq!(TimeLaw::new(&[], &l).unwrap().duration_s(), 0.0);
    assert_eq!(TimeLaw::new(&[[1.0; 6]], &l).unwrap().point_times_s(), [0.0]);
    let law = TimeLaw::new(&[[1.0; 6], [1.0; 6], [2.0; 6], [2.0; 6]], &l).unwrap();
    let t = law.point_times_s();
    assert_eq!(t[0], t[1]);
    assert_eq!(t[2], t[3]);
    assert!(t[2] > 0.0);
}

#[test]
fn bad_limits_and_points_are_errors() {
    let point = [[0.0; 6], [1.0; 6]];
    for (speed, accel, what) in [
        (0.0, 1.0, "speed"),
        (f64::NAN, 1.0, "speed"),
        (1.0, -1.0, "acceleration"),
        (1.0, f64::INFINITY, "acceleration"),
    ] {
        let mut l = uniform(1.0, 1.0);
        l[3] = JointLimits { max_speed_deg_s: speed, max_accel_deg_s2: accel };
        let err = TimeLaw::new(&point, &l).unwrap_err();
        assert!(matches!(err, TimingError::BadLimit { joint: 4, what: w, .. } if w == what), "{err:?}");
    }
    let err = TimeLaw::new(&[[0.0; 6], [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]], &uniform(1.0, 1.0)).unwrap_err();
    assert!(matches!(err, TimingError::NonFinite { point: 2, joint: 3, .. }), "{err:?}");
    let law = TimeLaw::new(&point, &uniform(1.0, 1.0)).unwrap();
    assert_eq!(law.state_at(&point[..1], 0.0), Err(TimingError::PointsMismatch { expected: 2, found: 1 }));
    assert_eq!(law.state_at(&point, f64::NAN), Err(TimingError::NanTime));
    assert_eq!(law.state_at(&point, f64::INFINITY).map(|s| s.q_deg), Ok([1.0; 6]));
    assert_eq!(law.state_at(&point, -1.0).map(|s| s.q_deg), Ok([0.0; 6]));
}

#[test]
fn the_csv_has_a_time_column_and_the_colliding_flag() {
    let l = uniform(30.0, 60.0);
    let points = vec![[0.0; 6], [90.0, 0.0, 0.0, 0.0, 0.0, -0.00001], [90.0, 0.0, 0.0, 0.0, 0.0, 12.5]];
    let t = Trajectory::with_colliding(Header::named("csv"), points, vec![false, true, false]).unwrap();
    let mut out = Vec::new();
    t.csv_file(&l).unwrap().write(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let law = TimeLaw::new(t.points_deg(), &l).unwrap();
    let times = law.point_times_s();
    let expected = format!(
        "t_s,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,colliding\n\
         0.000000,0.0000,0.0000,0.0000,0.0000,0.0000,0.0000,0\n\
         {:.6},90.0000,0.0000,0.0000,0.0000,0.0000,-0.0000,1\n\
         {:.6},90.0000,0.0000,0.0000,0.0000,0.0000,12.5000,0\n",
        times[1], times[2]
    );
    assert_eq!(text, expected);
    assert!(times[1] > 0.0 && times[2] > times[1]);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.csv");
    t.write_csv(&l, &path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
    let mut bad = l;
    bad[0].max_speed_deg_s = 0.0;
    let err = t.write_csv(&bad, &dir.path().join("bad.csv")).unwrap_err();
    assert!(matches!(err, PlanError::Timing(TimingError::BadLimit { joint: 1, .. })), "{err:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
