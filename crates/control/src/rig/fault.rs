//! The faults the rig can be told to have (`trajeto rig --fault …`).

use std::str::FromStr;

use serde::Serialize;

use crate::ControlError;
use crate::io::ANALOG_INPUTS;

/// A fault injected into the virtual rig. The sensor faults start with the rig, or at
/// `@SECONDS` on its clock (`stuck-pot=5@2.5`: joint 5's potentiometer sticks 2.5 s after the
/// rig started, where the joint is then); `from_s` is that time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "fault", rename_all = "kebab-case")]
pub enum Fault {
    /// `link-drop-after=SECONDS`: from then on the rig neither answers nor accepts connections
    /// (a cut cable); its watchdog then drops the coils.
    LinkDropAfter { after_s: f64 },
    /// `broken-channel=N`: A/D channel N (0–15) reads the negative rail (an open input).
    BrokenChannel { channel: usize, from_s: f64 },
    /// `stuck-pot=JOINT`: the slave's potentiometer of joint JOINT (1–6) sticks where it is:
    /// the A/D and the MSC both see it still while the joint moves.
    StuckPot { joint: usize, from_s: f64 },
    /// `noisy-channel=N`: A/D channel N (0–15) picks up ±[`NOISY_LSB`] of noise.
    NoisyChannel { channel: usize, from_s: f64 },
}

/// The noise amplitude of a noisy channel, counts.
pub const NOISY_LSB: f64 = 400.0;

impl FromStr for Fault {
    type Err = ControlError;

    fn from_str(text: &str) -> Result<Self, ControlError> {
        let bad = |problem| ControlError::BadFault { text: text.to_string(), problem };
        let (name, value) = text.split_once('=').ok_or(bad("write NAME=VALUE"))?;
        let (value, from_s) = match value.split_once('@') {
            None => (value, 0.0),
            Some((value, at)) => match at.trim().parse::<f64>() {
                Ok(s) if s.is_finite() && s >= 0.0 => (value, s),
                _ => return Err(bad("the time after @ is a number of seconds, 0 or more")),
            },
        };
        let channel = || match value.trim().parse::<usize>() {
            Ok(n) if n < ANALOG_INPUTS => Ok(n),
            _ => Err(bad("the channel is a whole number from 0 to 15")),
        };
        match name.trim() {
            "link-drop-after" => match value.trim().parse::<f64>() {
                Ok(s) if s.is_finite() && s >= 0.0 && from_s == 0.0 => Ok(Fault::LinkDropAfter { after_s: s }),
                _ => Err(bad("the delay is a number of seconds, 0 or more")),
            },
            "broken-channel" => Ok(Fault::BrokenChannel { channel: channel()?, from_s }),
            "noisy-channel" => Ok(Fault::NoisyChannel { channel: channel()?, from_s }),
            "stuck-pot" => match value.trim().parse::<usize>() {
                Ok(j) if (1..=6).contains(&j) => Ok(Fault::StuckPot { joint: j, from_s }),
                _ => Err(bad("the joint is a whole number from 1 to 6")),
            },
            _ => Err(bad("the faults are link-drop-after, broken-channel, stuck-pot and noisy-channel")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_parse_and_bad_ones_say_why() {
        assert_eq!("link-drop-after=2.5".parse::<Fault>().unwrap(), Fault::LinkDropAfter { after_s: 2.5 });
        assert_eq!("broken-channel=3".parse::<Fault>().unwrap(), Fault::BrokenChannel { channel: 3, from_s: 0.0 });
        assert_eq!("stuck-pot=6".parse::<Fault>().unwrap(), Fault::StuckPot { joint: 6, from_s: 0.0 });
        assert_eq!("stuck-pot=5@2.5".parse::<Fault>().unwrap(), Fault::StuckPot { joint: 5, from_s: 2.5 });
        assert_eq!("noisy-channel=15".parse::<Fault>().unwrap(), Fault::NoisyChannel { channel: 15, from_s: 0.0 });
        let bad_faults =
            ["stuck-pot=0", "broken-channel=16", "link-drop-after=-1", "melt=1", "noisy-channel", "stuck-pot=2@-1"];
        for bad in bad_faults.into_iter().chain(["link-drop-after=1@2", "stuck-pot=2@x"]) {
            let e = bad.parse::<Fault>().unwrap_err();
            assert_eq!(e.kind(), trajeto_io::ErrorKind::BadInput, "{bad}");
        }
    }
}
