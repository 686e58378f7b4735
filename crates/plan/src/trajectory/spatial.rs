//! The spatial trace (`.esp`, Annex XI.2): where the tool centre point is at each point of a
//! joint trajectory, for plots and for a look at the path in the world.

use std::io::Write;
use std::path::Path;

use trajeto_kin::Robot;

use super::table::{self, SPACE_COLUMNS, TableRef};
use super::{Header, Trajectory, TrajectoryFileError, read_text};

/// TCP positions in mm, one per point of a trajectory, with the trajectory's header and
/// colliding flags. The file's last three columns (`- - -`) are written as zeros and ignored
/// when read.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialTrace {
    pub header: Header,
    points_mm: Vec<[f64; 3]>,
    colliding: Vec<bool>,
}

impl SpatialTrace {
    /// The trace of `trajectory` by `robot`'s forward kinematics ([`Robot::tcp_pose`]).
    pub fn of(trajectory: &Trajectory, robot: &Robot) -> Self {
        let points_mm = trajectory.points_rad().map(|q| robot.tcp_pose(&q).xyz()).collect();
        Self { header: trajectory.header.clone(), points_mm, colliding: trajectory.colliding().to_vec() }
    }

    /// TCP positions `[x, y, z]`, mm.
    pub fn points_mm(&self) -> &[[f64; 3]] {
        &self.points_mm
    }

    /// One flag per point, copied from the trajectory.
    pub fn colliding(&self) -> &[bool] {
        &self.colliding
    }

    pub fn len(&self) -> usize {
        self.points_mm.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points_mm.is_empty()
    }

    /// Reads an `.esp` file.
    pub fn read_esp(path: &Path) -> Result<Self, TrajectoryFileError> {
        Self::parse_esp(&read_text(path)?, path)
    }

    /// Parses the text of an `.esp` file; `file` names it in errors.
    pub fn parse_esp(text: &str, file: &Path) -> Result<Self, TrajectoryFileError> {
        let table = table::parse(text, file, SPACE_COLUMNS)?;
        let points_mm = table.rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
        Ok(Self { header: table.header, points_mm, colliding: table.colliding })
    }

    /// Writes an `.esp` file atomically.
    pub fn write_esp(&self, path: &Path) -> Result<(), TrajectoryFileError> {
        self.table().write_file(path)
    }

    /// Writes the `.esp` text to `out`; `file` names it in errors.
    pub fn write_esp_to(&self, out: &mut dyn Write, file: &Path) -> Result<(), TrajectoryFileError> {
        self.table().write_to(out, file)
    }

    fn table(&self) -> TableRef<'_, 3> {
        TableRef { header: &self.header, columns: SPACE_COLUMNS, rows: &self.points_mm, colliding: &self.colliding }
    }
}
