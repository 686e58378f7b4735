//! Time-stamped trajectories in CSV, for plotting tools and controllers that want time.

use std::io::{self, Write};
use std::path::Path;

use trajeto_kin::DOF;

use super::decimal::push_fixed4;
use super::table::io_error;
use super::{Trajectory, TrajectoryFileError, write_atomically};
use crate::timing::{JointLimits, TimeLaw};

/// The first line of the CSV.
const CSV_HEADER: &str = "t_s,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,colliding";

impl Trajectory {
    /// Writes `t_s,q1_deg,…,q6_deg,colliding` atomically: the time of each point by
    /// [`TimeLaw`] within `limits` (microseconds), the joints with four decimals, and the
    /// colliding flag as 0 or 1.
    pub fn write_csv(&self, limits: &[JointLimits; DOF], path: &Path) -> Result<(), TrajectoryFileError> {
        let law = self.time_law(limits, path)?;
        write_atomically(path, |out| self.write_csv_unchecked(&law, out)).map_err(|e| io_error(path, e))
    }

    /// The same CSV to `out`; `file` names it in errors.
    pub fn write_csv_to(
        &self,
        limits: &[JointLimits; DOF],
        out: &mut dyn Write,
        file: &Path,
    ) -> Result<(), TrajectoryFileError> {
        let law = self.time_law(limits, file)?;
        self.write_csv_unchecked(&law, out).map_err(|e| io_error(file, e))
    }

    fn time_law(&self, limits: &[JointLimits; DOF], file: &Path) -> Result<TimeLaw, TrajectoryFileError> {
        TimeLaw::new(self.points_deg(), limits)
            .map_err(|source| TrajectoryFileError::Timing { file: file.to_path_buf(), source })
    }

    fn write_csv_unchecked(&self, law: &TimeLaw, out: &mut dyn Write) -> io::Result<()> {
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
