//! Time-stamped trajectories in CSV, for plotting tools and controllers that want time.

use std::io::{self, Write};
use std::path::Path;

use trajeto_kin::DOF;

use super::decimal::push_fixed4;
use super::{Contents, Trajectory, Writable};
use crate::PlanError;
use crate::timing::{JointLimits, TimeLaw};

/// The first line of the CSV.
const CSV_HEADER: &str = "t_s,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,colliding";

impl Trajectory {
    /// `t_s,q1_deg,…,q6_deg,colliding`: the time of each point by [`TimeLaw`] within
    /// `limits` (microseconds), the joints with four decimals, and the colliding flag as 0 or
    /// 1. Checked: the time law is computed here.
    pub fn csv_file(&self, limits: &[JointLimits; DOF]) -> Result<Writable<'_>, PlanError> {
        let law = TimeLaw::new(self.points_deg(), limits)?;
        Ok(Writable(Contents::Csv(self, law)))
    }

    /// Writes the CSV atomically.
    pub fn write_csv(&self, limits: &[JointLimits; DOF], path: &Path) -> Result<(), PlanError> {
        self.csv_file(limits)?.write_to_file(path)
    }

    pub(super) fn write_csv_rows(&self, law: &TimeLaw, out: &mut dyn Write) -> io::Result<()> {
        let mut buffer = Vec::with_capacity(1 << 16);
        buffer.extend_from_slice(CSV_HEADER.as_bytes());
        buffer.push(b'\n');
        let rows = law.point_times_s().iter().zip(self.points_deg()).zip(self.colliding());
        for ((t_s, q_deg), &colliding) in rows {
            write!(buffer, "{t_s:.6}")?;
            for &q in q_deg {
                buffer.push(b',');
                push_fixed4(&mut buffer, q);
            }
            buffer.extend_from_slice(if colliding { b",1\n" } else { b",0\n" });
            if buffer.len() >= 1 << 16 {
                out.write_all(&buffer)?;
                buffer.clear();
            }
        }
        out.write_all(&buffer)?;
        out.flush()
    }
}
