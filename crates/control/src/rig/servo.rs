//! The slave's joint servos: the MSC's proportional amplifier drives each joint's servo valve,
//! whose flow moves the joint's actuator. [`Servo::Ideal`] is a linear valve with a first-order
//! lag that saturates at the joint's top speed: it closes any error, however small, and never
//! sticks, so the tracking it shows is optimistic. [`Servo::Hydraulic`] adds what a real valve
//! and actuator do: the spool's overlap (a dead band), the seals' stiction and Coulomb friction,
//! and a flow bounded by the pressure the supply leaves across the valve.

use serde::Serialize;

use crate::ControlError;

/// How the slave's joints answer their servo commands (`trajeto rig --servo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "servo", rename_all = "snake_case")]
pub enum Servo {
    /// The joint's speed follows the amplifier's command (clamped to the joint's top speed)
    /// through the valve's lag: the rig's model before issue 18, kept for comparison.
    Ideal,
    /// Valve overlap, stiction and friction, and the supply pressure's limit.
    Hydraulic(Hydraulics),
}

impl Default for Servo {
    /// The hydraulic model with its defaults: the tracking figures measured on it are honest
    /// ones, and a healthy arm on it passes the supervisor's follow and following-error checks.
    fn default() -> Self {
        Servo::Hydraulic(Hydraulics::default())
    }
}

/// A hydraulic servo valve and actuator per joint, all fed from one supply. Shares of the
/// spool's stroke are of its full stroke, where the amplifier saturates. The works cited are
/// Merritt, "Hydraulic Control Systems" (Wiley, 1967), and Jelali & Kroll, "Hydraulic
/// Servo-systems" (Springer, 2003), in their chapters on servovalves and valve-controlled
/// actuators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Hydraulics {
    /// The spool's overlap, % of its stroke: the lands cover the ports, and no oil flows, while
    /// the spool is nearer its centre than this (a dead band in the command). Default 0.25:
    /// servovalves are ground critically lapped, to within a fraction of a percent of the
    /// stroke, and Merritt and Jelali & Kroll model the lap that tolerances and wear leave as a
    /// dead zone of at most a few % (a worn valve: set it higher; proportional valves, lapped
    /// 10–20 %, are another class). A joint comes to rest short of its reference by its
    /// amplifier's error for overlap and Coulomb friction: at the defaults under 0.015° (J4–J6,
    /// whose amplifiers saturate at 4° of error), within the 0.02° the guided calibration
    /// waits for at its marks.
    pub overlap_percent: f64,
    /// The valve opening (% of full, beyond the overlap) that a joint at rest needs before its
    /// seals' static friction breaks away: the stick band of Choudhury, Thornhill & Shah's
    /// stiction model ("Modelling valve stiction", Control Engineering Practice 13, 2005).
    /// Default 0.5. Seals' breakaway friction is a few % of an actuator's stall force (Jelali &
    /// Kroll, after Armstrong-Hélouvry's survey of friction), but a servovalve builds pressure across a
    /// joint held still steeply: its null pressure gain is some 30 % of the supply per 1 % of
    /// opening (Merritt; servovalve
    /// makers' data sheets), so a fraction of a percent of
    /// opening breaks a healthy joint away. 2 % (with a 1 % overlap) already made the
    /// supervisor's follow check stop the Kraft's J6 (its amplifier saturates at only 4° of
    /// error) at the start of a motion, in two runs of four; a healthy arm must pass it.
    pub breakaway_percent: f64,
    /// The share of the drive (% of full opening) the moving joint's Coulomb friction takes;
    /// a moving joint whose drive falls below it sticks again. Default 0.1: Coulomb friction
    /// lies below the breakaway level (the Stribeck curve).
    pub coulomb_percent: f64,
    /// The supply pressure, bar. Default 207 (3000 psi, a common supply of subsea hydraulic
    /// manipulators; industrial servo systems run at 70–210 bar).
    pub supply_bar: f64,
    /// The supply at which the joints reach the robot description's top speeds, bar. Default
    /// 207.
    pub rated_supply_bar: f64,
    /// The pressure the joints' loads (the arm's weight, inertia and seal friction) take across
    /// their actuators while moving, bar. The valve's flow goes as the square root of the
    /// pressure left across it (the orifice equation), so the top
    /// speed is the rated one times √((supply − load) / (rated supply − load)). Default 70, a
    /// third of the supply: under the ⅔ of it at which a valve delivers the most power, which
    /// bounds a sized actuator's load (Merritt).
    pub load_bar: f64,
}

impl Default for Hydraulics {
    fn default() -> Self {
        Self {
            overlap_percent: 0.25,
            breakaway_percent: 0.5,
            coulomb_percent: 0.1,
            supply_bar: 207.0,
            rated_supply_bar: 207.0,
            load_bar: 70.0,
        }
    }
}

impl Hydraulics {
    /// Every field finite and in its range: shares of the stroke under half of it, the
    /// friction's breakaway at least its Coulomb level, and both supplies above the load (a
    /// supply that cannot carry the load would stall every joint).
    pub fn validate(&self) -> Result<(), ControlError> {
        let share = "at least 0 and under 50 %";
        let checks: [(&'static str, f64, bool, &'static str); 6] = [
            ("the servo's overlap_percent", self.overlap_percent, (0.0..50.0).contains(&self.overlap_percent), share),
            ("the servo's coulomb_percent", self.coulomb_percent, (0.0..50.0).contains(&self.coulomb_percent), share),
            (
                "the servo's breakaway_percent",
                self.breakaway_percent,
                (self.coulomb_percent..50.0).contains(&self.breakaway_percent),
                "at least coulomb_percent and under 50 %",
            ),
            ("the servo's load_bar", self.load_bar, self.load_bar >= 0.0 && self.load_bar.is_finite(), "at least 0"),
            (
                "the servo's supply_bar",
                self.supply_bar,
                self.supply_bar > self.load_bar && self.supply_bar.is_finite(),
                "finite and above load_bar",
            ),
            (
                "the servo's rated_supply_bar",
                self.rated_supply_bar,
                self.rated_supply_bar > self.load_bar && self.rated_supply_bar.is_finite(),
                "finite and above load_bar",
            ),
        ];
        match checks.into_iter().find(|(_, _, ok, _)| !ok) {
            Some((what, value, _, range)) => Err(ControlError::BadValue { what, value, range }),
            None => Ok(()),
        }
    }

    /// The top speed at this supply, as a share of the rated one.
    pub fn top_speed_share(&self) -> f64 {
        ((self.supply_bar - self.load_bar) / (self.rated_supply_bar - self.load_bar)).sqrt()
    }
}

impl Servo {
    /// The models' names, as `trajeto rig --servo` takes them.
    pub const NAMES: [&'static str; 2] = ["hydraulic", "ideal"];

    /// The model named `name` (one of [`Servo::NAMES`]), with its default parameters.
    pub fn named(name: &str) -> Option<Servo> {
        match name {
            "hydraulic" => Some(Servo::default()),
            "ideal" => Some(Servo::Ideal),
            _ => None,
        }
    }

    pub fn validate(&self) -> Result<(), ControlError> {
        match self {
            Servo::Ideal => Ok(()),
            Servo::Hydraulic(hydraulics) => hydraulics.validate(),
        }
    }
}

/// One joint's valve and actuator as they stand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Actuator {
    /// The joint's speed under its valve, deg/s.
    speed_deg_s: f64,
    /// Where the spool stands, share of its stroke (−1 … 1); the ideal valve has none.
    spool: f64,
    /// The seals hold the joint (the hydraulic model: a joint at rest sticks).
    stuck: bool,
}

impl Actuator {
    /// Still, spool centred, held by its seals.
    pub fn at_rest() -> Self {
        Self { speed_deg_s: 0.0, spool: 0.0, stuck: true }
    }

    pub fn speed_deg_s(&self) -> f64 {
        self.speed_deg_s
    }

    /// One step under pressure: `wanted_deg_s` is what the MSC's amplifier asks for (its gain
    /// times the error), `top_deg_s` the joint's rated top speed (where the amplifier
    /// saturates), `lag` the valve lag's share of the step and `leak_deg_s` what the valve
    /// lets by at null. Gives the joint's rate of motion over the step, deg/s.
    pub fn step(&mut self, servo: &Servo, wanted_deg_s: f64, top_deg_s: f64, lag: f64, leak_deg_s: f64) -> f64 {
        match servo {
            Servo::Ideal => {
                self.speed_deg_s += (wanted_deg_s.clamp(-top_deg_s, top_deg_s) - self.speed_deg_s) * lag;
                self.speed_deg_s + leak_deg_s
            }
            Servo::Hydraulic(h) => {
                // The spool follows the amplifier's current through the valve's lag.
                self.spool += ((wanted_deg_s / top_deg_s).clamp(-1.0, 1.0) - self.spool) * lag;
                let opening = dead_zone(self.spool, h.overlap_percent / 100.0);
                if self.stuck && opening.abs() > h.breakaway_percent / 100.0 {
                    self.stuck = false;
                }
                let drive = dead_zone(opening, h.coulomb_percent / 100.0);
                // Friction holds a joint whose drive it takes whole, against the leak too.
                self.stuck |= drive == 0.0;
                if self.stuck {
                    self.speed_deg_s = 0.0;
                    return 0.0;
                }
                self.speed_deg_s = drive * top_deg_s * h.top_speed_share();
                self.speed_deg_s + leak_deg_s
            }
        }
    }
}

/// `x` (a share, −1 … 1) less a dead zone of `width` about 0, stretched back to full scale.
fn dead_zone(x: f64, width: f64) -> f64 {
    x.signum() * (x.abs() - width).max(0.0) / (1.0 - width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dead_zone_keeps_full_scale() {
        assert_eq!(dead_zone(0.01, 0.02), 0.0);
        assert_eq!(dead_zone(-0.02, 0.02), 0.0);
        assert!((dead_zone(1.0, 0.02) - 1.0).abs() < 1e-12);
        assert!((dead_zone(-0.51, 0.02) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let bad = |h: Hydraulics| Servo::Hydraulic(h).validate().unwrap_err().to_string();
        let good = Hydraulics::default();
        assert!(bad(Hydraulics { overlap_percent: -1.0, ..good }).contains("overlap_percent"));
        assert!(bad(Hydraulics { supply_bar: 0.0, ..good }).contains("supply_bar"));
        assert!(bad(Hydraulics { supply_bar: f64::NAN, ..good }).contains("supply_bar"));
        assert!(bad(Hydraulics { breakaway_percent: 0.05, ..good }).contains("breakaway_percent"));
        assert!(bad(Hydraulics { rated_supply_bar: 60.0, ..good }).contains("rated_supply_bar"));
        assert!(Servo::default().validate().is_ok() && Servo::Ideal.validate().is_ok());
    }

    #[test]
    fn a_lower_supply_lowers_the_top_speed_as_its_square_root() {
        let h = Hydraulics { supply_bar: 139.0, ..Hydraulics::default() };
        assert!((h.top_speed_share() - (69.0f64 / 137.0).sqrt()).abs() < 1e-12);
        assert_eq!(Hydraulics::default().top_speed_share(), 1.0);
    }
}
