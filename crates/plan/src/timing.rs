//! Time along a joint trajectory, from each joint's top speed and acceleration: the time
//! column of the CSV export and the duration that `info` reports.
//!
//! # Model
//! The points are passed in order and, between two points, the joints move proportionally on
//! the straight segment joining them (as the controller interpolates). Segment `k` is
//! measured by `L_k = max_i |Δq_ki| / v_i`, its duration at full speed, so a path coordinate
//! `s` in seconds-at-full-speed has the speed `σ = ds/dt` with `σ ≤ 1` exactly where every
//! joint is within its speed limit. Along segment `k` the joint velocities are `d_k σ` with
//! `d_k = Δq_k / L_k`, and the accelerations `d_k σ̇`, so `|σ̇| ≤ α_k = min_i a_i / |d_ki|`
//! keeps every joint within its acceleration limit.
//!
//! Where the path turns at a point, the joint velocity changes direction. That change is held
//! to what the acceleration limit gives over the time between the two segments' midpoints:
//! `|Δd_i| σ² · 2 / (L_{k-1} + L_k) ≤ a_i` (the central-difference acceleration; collinear
//! points cost nothing, a sharp corner between short segments nearly stops the arm).
//!
//! The time-optimal `σ` under these bounds, at rest at both ends, comes from the standard
//! forward/backward pass on `σ²` over the points; each segment is then a trapezoid or
//! triangle of `σ` (full acceleration, cruise, full deceleration). A single two-point move is
//! the classic synchronised trapezoid.
//!
//! Consecutive equal points take no time (they share a time stamp).

use trajeto_kin::{DOF, Robot};

/// One joint's limits, in the units of the trajectory files.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub max_speed_deg_s: f64,
    pub max_accel_deg_s2: f64,
}

impl JointLimits {
    /// The limits of `robot`'s joints.
    pub fn of(robot: &Robot) -> [JointLimits; DOF] {
        robot.joints().clone().map(|j| JointLimits {
            max_speed_deg_s: j.max_speed_rad_s.to_degrees(),
            max_accel_deg_s2: j.max_accel_rad_s2.to_degrees(),
        })
    }
}

/// What prevents timing a trajectory. Joints and points are 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimingError {
    #[error("joint {joint}: the {what} limit is {value}; it must be positive and finite")]
    BadLimit { joint: usize, what: &'static str, value: f64 },

    #[error("point {point}, joint {joint} is {value}")]
    NonFinite { point: usize, joint: usize, value: f64 },

    /// [`TimeLaw::state_at`] was asked for the state at NaN seconds.
    #[error("the time is NaN")]
    NanTime,

    /// [`TimeLaw::state_at`] was given other points than the law was made for.
    #[error("the time law is for {expected} points, not {found}")]
    PointsMismatch { expected: usize, found: usize },
}

/// Position, velocity and acceleration of every joint at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    pub q_deg: [f64; DOF],
    pub velocity_deg_s: [f64; DOF],
    /// Right-hand value where the acceleration switches.
    pub acceleration_deg_s2: [f64; DOF],
}

/// When each point of a trajectory is reached.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeLaw {
    limits: [JointLimits; DOF],
    times_s: Vec<f64>,
    /// `σ` at each point.
    speed: Vec<f64>,
}

impl TimeLaw {
    /// The time-optimal law of the model above for `points_deg` within `limits`.
    pub fn new(points_deg: &[[f64; DOF]], limits: &[JointLimits; DOF]) -> Result<Self, TimingError> {
        for (i, limit) in limits.iter().enumerate() {
            for (what, value) in [("speed", limit.max_speed_deg_s), ("acceleration", limit.max_accel_deg_s2)] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(TimingError::BadLimit { joint: i + 1, what, value });
                }
            }
        }
        for (p, q) in points_deg.iter().enumerate() {
            if let Some(j) = q.iter().position(|v| !v.is_finite()) {
                return Err(TimingError::NonFinite { point: p + 1, joint: j + 1, value: q[j] });
            }
        }

        let n = points_deg.len();
        // σ² cap at each point: rest at the ends, the turn bound between moving segments.
        let mut squared = vec![1.0_f64; n];
        if let Some(first) = squared.first_mut() {
            *first = 0.0;
        }
        if let Some(last) = squared.last_mut() {
            *last = 0.0;
        }
        // Per segment, how much σ² can change along it: 2·α·L, 0 between equal points.
        let mut change = Vec::with_capacity(n.saturating_sub(1));
        let mut previous: Option<Segment> = None;
        for (k, pair) in points_deg.windows(2).enumerate() {
            let Some(segment) = Segment::new(&pair[0], &pair[1], limits) else {
                change.push(0.0);
                continue;
            };
            if let Some(before) = &previous {
                squared[k] = squared[k].min(turn_cap(before, &segment, limits));
            }
            change.push(2.0 * segment.accel * segment.length_s);
            previous = Some(segment);
        }
        // Forward pass (accelerate as hard as allowed), then backward (be able to stop).
        for (k, &c) in change.iter().enumerate() {
            squared[k + 1] = squared[k + 1].min(squared[k] + c);
        }
        for (k, &c) in change.iter().enumerate().rev() {
            squared[k] = squared[k].min(squared[k + 1] + c);
        }
        let speed: Vec<f64> = squared.iter().map(|x| x.max(0.0).sqrt()).collect();

        let mut times_s = Vec::with_capacity(n);
        let mut t = 0.0;
        if n > 0 {
            times_s.push(t);
        }
        for (k, pair) in points_deg.windows(2).enumerate() {
            if let Some(segment) = Segment::new(&pair[0], &pair[1], limits) {
                t += Profile::new(speed[k], speed[k + 1], &segment).duration_s();
            }
            times_s.push(t);
        }
        Ok(Self { limits: *limits, times_s, speed })
    }

    /// Time at which each point is reached, s; starts at 0, never decreases.
    pub fn point_times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// Time to run the whole trajectory, s.
    pub fn duration_s(&self) -> f64 {
        self.times_s.last().copied().unwrap_or(0.0)
    }

    /// The joints at time `t_s` (clamped to the trajectory), for the points the law was made
    /// for.
    pub fn state_at(&self, points_deg: &[[f64; DOF]], t_s: f64) -> Result<JointState, TimingError> {
        if points_deg.len() != self.times_s.len() {
            return Err(TimingError::PointsMismatch { expected: self.times_s.len(), found: points_deg.len() });
        }
        let rest = |q: [f64; DOF]| JointState { q_deg: q, velocity_deg_s: [0.0; DOF], acceleration_deg_s2: [0.0; DOF] };
        let Some(&last) = points_deg.last() else {
            return Ok(rest([0.0; DOF]));
        };
        if t_s.is_nan() {
            return Err(TimingError::NanTime);
        }
        let t = t_s.clamp(0.0, self.duration_s());
        // The segment that starts at or before t and ends after it.
        let k = self.times_s.partition_point(|&start| start <= t);
        if k >= self.times_s.len() {
            return Ok(rest(last));
        }
        let from = k - 1;
        let Some(segment) = Segment::new(&points_deg[from], &points_deg[k], &self.limits) else {
            return Ok(rest(points_deg[from]));
        };
        let (s, sigma, sigma_dot) = Profile::new(self.speed[from], self.speed[k], &segment).at(t - self.times_s[from]);
        Ok(JointState {
            q_deg: std::array::from_fn(|i| points_deg[from][i] + segment.rate[i] * s),
            velocity_deg_s: segment.rate.map(|d| d * sigma),
            acceleration_deg_s2: segment.rate.map(|d| d * sigma_dot),
        })
    }
}

/// A straight move between two different points.
#[derive(Debug, Clone, Copy)]
struct Segment {
    /// Duration at full speed, s.
    length_s: f64,
    /// `d = Δq / L`: joint velocities at full path speed, deg/s.
    rate: [f64; DOF],
    /// Largest `|σ̇|`, 1/s.
    accel: f64,
}

impl Segment {
    /// `None` for equal points.
    fn new(from: &[f64; DOF], to: &[f64; DOF], limits: &[JointLimits; DOF]) -> Option<Self> {
        let delta: [f64; DOF] = std::array::from_fn(|i| to[i] - from[i]);
        let length_s = delta.iter().zip(limits).map(|(d, l)| d.abs() / l.max_speed_deg_s).fold(0.0, f64::max);
        if length_s == 0.0 {
            return None;
        }
        let rate = delta.map(|d| d / length_s);
        let accel = rate
            .iter()
            .zip(limits)
            .filter(|(d, _)| **d != 0.0)
            .map(|(d, l)| l.max_accel_deg_s2 / d.abs())
            .fold(f64::INFINITY, f64::min);
        Some(Self { length_s, rate, accel })
    }
}

/// Largest `σ²` at the point between `before` and `after` (see the module notes).
fn turn_cap(before: &Segment, after: &Segment, limits: &[JointLimits; DOF]) -> f64 {
    let span_s = before.length_s + after.length_s;
    (0..DOF)
        .filter_map(|i| {
            let change = (after.rate[i] - before.rate[i]).abs();
            (change > 0.0).then(|| limits[i].max_accel_deg_s2 * span_s / (2.0 * change))
        })
        .fold(1.0, f64::min)
}

/// `σ` along one segment: accelerate at the limit, cruise at the peak, decelerate.
#[derive(Debug, Clone, Copy)]
struct Profile {
    start: f64,
    peak: f64,
    end: f64,
    accel: f64,
    accel_s: f64,
    cruise_s: f64,
    decel_s: f64,
}

impl Profile {
    fn new(start: f64, end: f64, segment: &Segment) -> Self {
        let accel = segment.accel;
        let peak_squared = ((start * start + end * end) / 2.0 + accel * segment.length_s).min(1.0);
        // The passes make the ends reachable; rounding may leave them a hair apart.
        let peak = peak_squared.sqrt().max(start).max(end);
        let accel_length = (peak * peak - start * start) / (2.0 * accel);
        let decel_length = (peak * peak - end * end) / (2.0 * accel);
        let cruise_length = (segment.length_s - accel_length - decel_length).max(0.0);
        Self {
            start,
            peak,
            end,
            accel,
            accel_s: (peak - start) / accel,
            cruise_s: if peak > 0.0 { cruise_length / peak } else { 0.0 },
            decel_s: (peak - end) / accel,
        }
    }

    fn duration_s(&self) -> f64 {
        self.accel_s + self.cruise_s + self.decel_s
    }

    /// `(s, σ, σ̇)` at `tau` seconds into the segment.
    fn at(&self, tau: f64) -> (f64, f64, f64) {
        let tau = tau.clamp(0.0, self.duration_s());
        let accel_length = self.start * self.accel_s + 0.5 * self.accel * self.accel_s * self.accel_s;
        if tau < self.accel_s {
            return (self.start * tau + 0.5 * self.accel * tau * tau, self.start + self.accel * tau, self.accel);
        }
        let cruised = tau - self.accel_s;
        if cruised < self.cruise_s {
            return (accel_length + self.peak * cruised, self.peak, 0.0);
        }
        let braked = (cruised - self.cruise_s).min(self.decel_s);
        let s = accel_length + self.peak * self.cruise_s + self.peak * braked - 0.5 * self.accel * braked * braked;
        let sigma = (self.peak - self.accel * braked).max(self.end);
        (s, sigma, if braked < self.decel_s { -self.accel } else { 0.0 })
    }
}
