//! Joint interpolation and filtering reproduce the thesis's tables (§5.2): 5.5 and 5.6 (the
//! worked example), 5.7 (the triangular window) and 5.9 (the start of the filtered
//! trajectory of Table 5.8's via points), to the printed decimals.

use trajeto_plan::interp::{Filter, InterpError, InterpOptions, MAX_WINDOW, filter, interpolate, intervals};
use trajeto_plan::{CancelToken, Job, Limits, PlanError, Stop};

/// Rounds as the thesis prints.
fn printed(value: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (value * scale).round() / scale
}

/// Table 5.4.
const TABLE_5_4: [[f64; 2]; 4] = [[10.0, 10.0], [20.0, 100.0], [400.0, 5.0], [200.0, 500.0]];

/// Table 5.8.
const TABLE_5_8: [[f64; 6]; 4] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.10, 0.04, 0.02, -0.05, -0.02, -0.05],
    [0.18, 0.08, -0.04, 65.28, -0.04, -65.5],
    [0.34, 0.16, -0.07, 73.86, -0.02, -74.21],
];

/// "V_it = 10.0 (graus)".
const WORKED_EXAMPLE: InterpOptions = InterpOptions { speed: 10, full_speed_step_deg: 10.0 };

/// The run of Table 5.9 steps joint 1 by 0.00516° per point; 90 % of a 0.1 mrad step does.
/// The thesis's own step at speed 9 (the default step).
fn table_5_9_options() -> InterpOptions {
    InterpOptions { speed: 9, ..InterpOptions::default() }
}

#[test]
fn the_default_step_is_the_thesis_s() {
    assert!((InterpOptions::default().full_speed_step_deg - 1e-4_f64.to_degrees()).abs() < 1e-15);
    assert!((table_5_9_options().step_deg() - 0.00516).abs() < 5e-6);
}

#[test]
fn table_5_5_displacements_and_their_maxima() {
    let found = intervals(&TABLE_5_4, &WORKED_EXAMPLE).unwrap();
    let rows: Vec<([f64; 2], f64)> = found.iter().map(|i| (i.displacement_deg, i.max_displacement_deg)).collect();
    assert_eq!(rows, [([10.0, 90.0], 90.0), ([380.0, -95.0], 380.0), ([-200.0, 495.0], 495.0)]);
}

#[test]
fn table_5_6_steps_and_increments() {
    let found = intervals(&TABLE_5_4, &WORKED_EXAMPLE).unwrap();
    let rows: Vec<(usize, [f64; 2])> =
        found.iter().map(|i| (i.steps, i.increment_deg.map(|d| printed(d, 2)))).collect();
    assert_eq!(rows, [(9, [1.11, 10.0]), (38, [10.0, -2.5]), (49, [-4.04, 10.0])]);
    // 49.5 steps: 49 full ones and a half step onto the via point.
    assert_eq!(found.iter().map(|i| i.points).collect::<Vec<_>>(), [9, 38, 50]);
}

#[test]
fn the_worked_example_interpolates_through_every_via_point() {
    let points = interpolate(&TABLE_5_4, &WORKED_EXAMPLE, &mut Job::unattended()).unwrap();
    assert_eq!(points.len(), 9 + 38 + 50 + 1);
    assert_eq!(points[0], TABLE_5_4[0]);
    assert_eq!(points[9], TABLE_5_4[1]);
    assert_eq!(points[9 + 38], TABLE_5_4[2]);
    assert_eq!(points.last(), Some(&TABLE_5_4[3]));
    let step = |k: usize| [points[k + 1][0] - points[k][0], points[k + 1][1] - points[k][1]];
    assert!((step(0)[0] - 10.0 / 9.0).abs() < 1e-12 && (step(0)[1] - 10.0).abs() < 1e-12);
    // The last step of the third interval is the half step: 5° on joint 2.
    let last = step(points.len() - 2);
    assert!((last[1] - 5.0).abs() < 1e-9 && (last[0] + 200.0 / 99.0).abs() < 1e-9, "{last:?}");
    // No joint ever steps more than V_it.
    for k in 0..points.len() - 1 {
        assert!(step(k).iter().all(|d| d.abs() <= 10.0 + 1e-9), "step {k}: {:?}", step(k));
    }
}

#[test]
fn table_5_7_triangular_window() {
    let window = Filter::Triangular { a: 5 }.window().unwrap();
    let expected = [0.0, 0.04, 0.08, 0.12, 0.16, 0.2, 0.16, 0.12, 0.08, 0.04, 0.0];
    assert_eq!(window.len(), expected.len());
    for (w, e) in window.iter().zip(expected) {
        assert!((w - e).abs() < 1e-15, "{window:?}");
    }
    assert!((window.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    let rectangle = Filter::Rectangular { a: 5 }.window().unwrap();
    assert_eq!(rectangle.iter().filter(|&&w| w != 0.0).count(), 9);
    assert!(rectangle[1..10].iter().all(|&w| w == 1.0 / 9.0));
    assert!((rectangle.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

fn joint_1(points: &[[f64; 6]], count: usize) -> Vec<f64> {
    points.iter().take(count).map(|q| printed(q[0], 4)).collect()
}

#[test]
fn table_5_9_interpolated_and_filtered_start_of_joint_1() {
    let interpolated = interpolate(&TABLE_5_8, &table_5_9_options(), &mut Job::unattended()).unwrap();
    assert_eq!(joint_1(&interpolated, 6), [0.0, 0.0052, 0.0103, 0.0155, 0.0206, 0.0258]);

    let triangular = filter(&interpolated, Filter::Triangular { a: 5 }).unwrap();
    assert_eq!(joint_1(&triangular, 10), [0.0, 0.0002, 0.0008, 0.0021, 0.0041, 0.0072, 0.0111, 0.0157, 0.0206, 0.0258]);
    let rectangular = filter(&interpolated, Filter::Rectangular { a: 5 }).unwrap();
    assert_eq!(
        joint_1(&rectangular, 10),
        [0.0, 0.0006, 0.0017, 0.0034, 0.0057, 0.0086, 0.0120, 0.0160, 0.0206, 0.0258]
    );
}

#[test]
fn table_5_9_needs_a_step_of_0_00515_to_0_00516_degrees() {
    // The steps of a whole setting either side miss the table: the test above is not loose.
    for speed in [8, 10] {
        let options = InterpOptions { speed, ..table_5_9_options() };
        let interpolated = interpolate(&TABLE_5_8, &options, &mut Job::unattended()).unwrap();
        assert_ne!(joint_1(&interpolated, 6), [0.0, 0.0052, 0.0103, 0.0155, 0.0206, 0.0258], "speed {speed}");
    }
}

#[test]
fn filtering_keeps_the_ends_adds_2a_minus_2_points_and_starts_and_ends_at_rest() {
    let interpolated = interpolate(&TABLE_5_8, &table_5_9_options(), &mut Job::unattended()).unwrap();
    for a in [1, 2, 5, 12] {
        for window in [Filter::Triangular { a }, Filter::Rectangular { a }] {
            let filtered = filter(&interpolated, window).unwrap();
            assert_eq!(filtered.len(), interpolated.len() + 2 * (a - 1), "{window:?}");
            assert_eq!(filtered.first(), interpolated.first());
            assert_eq!(filtered.last(), interpolated.last());
            if a < 2 {
                assert_eq!(filtered, interpolated);
                continue;
            }
            // Speeds grow from rest over the first a − 1 steps and shrink to rest at the end.
            for j in 0..6 {
                let steps: Vec<f64> = filtered.windows(2).map(|w| (w[1][j] - w[0][j]).abs()).collect();
                let interpolated_step = (interpolated[1][j] - interpolated[0][j]).abs();
                let last_step =
                    (interpolated[interpolated.len() - 1][j] - interpolated[interpolated.len() - 2][j]).abs();
                if interpolated_step > 0.0 {
                    assert!(steps[0] < interpolated_step, "{window:?} joint {j}");
                    assert!(steps[..a - 1].windows(2).all(|s| s[0] <= s[1] + 1e-15), "{window:?} joint {j}");
                }
                if last_step > 0.0 {
                    assert!(steps[steps.len() - 1] < last_step, "{window:?} joint {j}");
                }
            }
        }
    }
}

#[test]
fn filtering_spreads_every_speed_change() {
    // Joint 1 of Table 5.8 starts from rest at 0.00516° per point and, at via point 2, drops
    // (through a last step of 0.002°) to almost nothing. Interpolated, the speed changes by
    // up to 0.00516° per point; filtered by the triangle, by at most w(0) = 1/a of that.
    let interpolated = interpolate(&TABLE_5_8, &table_5_9_options(), &mut Job::unattended()).unwrap();
    let largest_speed_change = |points: &[[f64; 6]]| {
        let steps = points.windows(2).map(|w| w[1][0] - w[0][0]);
        let at_rest = std::iter::once(0.0).chain(steps).chain(std::iter::once(0.0)).collect::<Vec<_>>();
        at_rest.windows(2).map(|s| (s[1] - s[0]).abs()).fold(0.0, f64::max)
    };
    let jump = largest_speed_change(&interpolated);
    assert!((jump - table_5_9_options().step_deg()).abs() < 1e-15, "{jump}");
    for a in [2, 5, 9] {
        let filtered = filter(&interpolated, Filter::Triangular { a }).unwrap();
        let change = largest_speed_change(&filtered);
        assert!(change <= jump / a as f64 + 1e-12, "a = {a}: {change}");
    }
}

#[test]
fn filtering_rounds_the_turns_but_stays_between_the_via_points() {
    let interpolated = interpolate(&TABLE_5_8, &table_5_9_options(), &mut Job::unattended()).unwrap();
    let filtered = filter(&interpolated, Filter::default()).unwrap();
    for j in 0..6 {
        let (lo, hi) =
            TABLE_5_8.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| (l.min(q[j]), h.max(q[j])));
        assert!(filtered.iter().all(|q| q[j] >= lo - 1e-12 && q[j] <= hi + 1e-12), "joint {j}");
    }
}

#[test]
fn the_valve_turn_flow_of_section_8_1_5() {
    // Eighteen via points of a wrist turn, as in §8.1.5 (the thesis's own points are not
    // printed): the output is the interpolation plus 2(a − 1) points.
    let via: Vec<[f64; 6]> =
        (0..18).map(|k| [0.5, 10.0, 80.0, -45.0 * k as f64 / 17.0, 0.3 * k as f64, 45.0 * k as f64 / 17.0]).collect();
    let options = InterpOptions { speed: 10, full_speed_step_deg: 0.025 };
    let interpolated = interpolate(&via, &options, &mut Job::unattended()).unwrap();
    let filtered = filter(&interpolated, Filter::default()).unwrap();
    assert_eq!(filtered.len(), interpolated.len() + 8);
    assert_eq!(interpolated.len(), 17 * 106 + 1);
}

#[test]
fn a_single_via_point_is_the_trajectory() {
    let one = [[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]];
    let coarse = InterpOptions { full_speed_step_deg: 10.0, ..InterpOptions::default() };
    assert_eq!(interpolate(&one, &coarse, &mut Job::unattended()).unwrap(), one);
    assert_eq!(filter(&one, Filter::default()).unwrap(), vec![one[0]; 9]);
    let repeated = [one[0], one[0], [2.0; 6]];
    assert_eq!(interpolate(&repeated, &coarse, &mut Job::unattended()).unwrap(), [one[0], [2.0; 6]]);
}

/// The interpolation problem behind an error.
fn problem<T: std::fmt::Debug>(result: Result<T, PlanError>) -> InterpError {
    match result {
        Err(PlanError::Interp(e)) => e,
        other => panic!("expected an interpolation error, got {other:?}"),
    }
}

#[test]
fn errors() {
    let none: [[f64; 6]; 0] = [];
    let job = || Job::unattended();
    assert_eq!(problem(interpolate(&none, &InterpOptions::default(), &mut job())), InterpError::NoViaPoints);
    for speed in [0, 11] {
        let options = InterpOptions { speed, ..InterpOptions::default() };
        assert_eq!(problem(interpolate(&TABLE_5_8, &options, &mut job())), InterpError::Speed { speed });
    }
    for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = InterpOptions { full_speed_step_deg: step, ..InterpOptions::default() };
        assert!(matches!(problem(interpolate(&TABLE_5_8, &options, &mut job())), InterpError::Step { .. }), "{step}");
    }
    let tiny = InterpOptions { speed: 1, full_speed_step_deg: 1e-9 };
    assert!(matches!(problem(interpolate(&TABLE_5_8, &tiny, &mut job())), InterpError::TooManyPoints { .. }));
    let mut bad = TABLE_5_8;
    bad[2][3] = f64::NAN;
    assert!(matches!(
        problem(interpolate(&bad, &InterpOptions::default(), &mut job())),
        InterpError::NonFinite { point: 3, joint: 4, .. }
    ));
    assert!(matches!(problem(filter(&bad, Filter::default())), InterpError::NonFinite { point: 3, joint: 4, .. }));
    for a in [0, MAX_WINDOW + 1] {
        assert_eq!(problem(filter(&TABLE_5_8, Filter::Triangular { a })), InterpError::Window { a });
        assert_eq!(problem(filter(&TABLE_5_8, Filter::Rectangular { a })), InterpError::Window { a });
    }
    assert_eq!(filter(&TABLE_5_8, Filter::None).unwrap(), TABLE_5_8);
}

#[test]
fn an_interpolation_too_big_for_its_job_is_refused_before_it_starts() {
    let small = Limits { max_points: 100, ..Limits::default() };
    let mut job = Job::new(small, CancelToken::new(), |_| std::ops::ControlFlow::Continue(()));
    let e = interpolate(&TABLE_5_8, &table_5_9_options(), &mut job).unwrap_err();
    assert!(matches!(e, PlanError::Stopped(Stop::PointLimit { limit: 100 })), "{e:?}");
}
