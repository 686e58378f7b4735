//! The spatial trace (`.esp`, Annex XI.2): where the tool centre point is at each point of a
//! joint trajectory, for plots and for a look at the path in the world.

use std::path::Path;

use serde::Serialize;
use trajeto_io::{Disk, Source, TRAJECTORY_FILE_LIMIT, decode_utf8};
use trajeto_kin::Robot;

use super::table::{self, SPACE_COLUMNS, TableRef};
use super::{Contents, Header, RefStyle, Trajectory, Writable};
use crate::PlanError;

/// TCP positions in mm, one per point of a trajectory, with the trajectory's header and
/// colliding flags. The file's last three columns (`- - -`) are written as zeros and ignored
/// when read.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

    /// Reads an `.esp` file from disk.
    pub fn read_esp(path: &Path) -> Result<Self, PlanError> {
        Self::read_esp_from(&Disk::unbounded(), path)
    }

    /// Reads an `.esp` file through `source`.
    pub fn read_esp_from(source: &dyn Source, path: &Path) -> Result<Self, PlanError> {
        let text = decode_utf8(source.read(path, TRAJECTORY_FILE_LIMIT)?, path)?;
        Self::parse_esp(&text, path)
    }

    /// Parses the text of an `.esp` file; `file` names it in errors.
    pub fn parse_esp(text: &str, file: &Path) -> Result<Self, PlanError> {
        let table = table::parse(text, file, SPACE_COLUMNS)?;
        let points_mm = table.rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
        Ok(Self { header: table.header, points_mm, colliding: table.colliding })
    }

    /// The `.esp` text (six columns, as Annex XI.2, unless `style` asks for the colliding
    /// marks), checked: `file` names it in errors.
    pub fn esp_file(&self, file: &Path, style: RefStyle) -> Result<Writable<'_>, PlanError> {
        let table = TableRef {
            header: &self.header,
            columns: SPACE_COLUMNS,
            rows: &self.points_mm,
            colliding: &self.colliding,
            marks: style == RefStyle::Marked,
        };
        table.validate(file)?;
        Ok(Writable(Contents::Space(table)))
    }

    /// Writes an `.esp` file atomically.
    pub fn write_esp(&self, path: &Path, style: RefStyle) -> Result<(), PlanError> {
        self.esp_file(path, style)?.write_to_file(path)
    }
}
