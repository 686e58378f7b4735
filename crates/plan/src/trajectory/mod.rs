//! Joint trajectories and their files.
//!
//! The legacy layout (Annex XI) is read and written exactly:
//!
//! ```text
//! ---   TRAJETORIA   ---
//! =====
//! nome da trajetoria      : pppppppp
//! trajetoria precedente   : PXYZ0000
//! correcao posicionamento : NULO____
//! modulo de atuacao       : NULO____
//! painel                  : NULO____
//! arquivo obstaculos      : NULO____
//! nome da ferramenta      : NULO____
//! base movel              : NULO____
//! ---   PONTOS   )   ---
//! =====
//! R1      R2      R3      R4      R5      R6
//! 0.0000  0.0000  0.0000  0.0000  0.0000  0.0000
//! -0.0573 0.0149  0.0496  0.0560  -0.0193 0.0560
//! ```
//!
//! What is written, always the same way:
//! - header labels padded to 24 characters, then `: ` and the value; `NULO____` for none;
//! - values with four decimals exactly as `format!("{:.4}")` (so a negative value that rounds
//!   to zero prints `-0.0000`, as C's `printf` does, and reads back as itself);
//! - each value but the last left-aligned in eight characters, with at least one blank after
//!   it (a value of eight or more characters gets exactly one); no trailing blanks; `\n` line
//!   ends;
//! - two extensions that legacy files never contain, so those read and write back byte for
//!   byte: with [`RefStyle::Marked`] a point flagged by the collision checker ends with ` *`
//!   (by default the files keep the thesis's six columns: the intervals are in the reports),
//!   and a trajectory whose planning stopped early has ` [INCOMPLETA]` after its name
//!   ([`INCOMPLETE_MARK`]).
//!
//! What is read: any blanks between words and values, any case in labels and column names,
//! `\r\n` line ends, blank lines and a DOS `^Z`; numbers as Rust parses them, finite only.

mod csv;
mod decimal;
mod edit;
mod error;
mod header;
mod info;
mod spatial;
mod table;

use std::io::{self, Write};
use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};
use trajeto_io::{Disk, Source, TRAJECTORY_FILE_LIMIT, decode_utf8, write_atomically};
use trajeto_kin::{DOF, JointVector};

use crate::PlanError;
use crate::timing::TimeLaw;
pub use edit::{Reduction, delete_point, insert_after, join, keep_range, reduce, simula_path};
pub use error::{EditError, TrajectoryFileError};
pub use header::{Header, INCOMPLETE_MARK, LABELS, NONE_WORD};
pub use info::{JointRange, TrajectoryInfo};
pub use spatial::SpatialTrace;

/// How a `.ref` is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RefStyle {
    /// The thesis's layout, six columns on every row (Annex XI.1).
    #[default]
    Legacy,
    /// Points flagged colliding end with ` *`: an extension that trajeto's own readers read,
    /// and a reader that scans six numbers a row does not.
    Marked,
}

/// A joint trajectory as the files hold it: a header and points of joint angles in degrees,
/// each with a flag set by the collision checker.
///
/// The flags always match the points one to one; the fields are private to keep it so (a
/// trajectory read from JSON is checked for it too).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    pub header: Header,
    points_deg: Vec<[f64; DOF]>,
    colliding: Vec<bool>,
}

impl<'de> Deserialize<'de> for Trajectory {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Fields {
            header: Header,
            points_deg: Vec<[f64; DOF]>,
            colliding: Option<Vec<bool>>,
        }
        let f = Fields::deserialize(deserializer)?;
        if f.points_deg.iter().flatten().any(|v| !v.is_finite()) {
            return Err(serde::de::Error::custom("a joint value is not a finite number"));
        }
        let colliding = f.colliding.unwrap_or_else(|| vec![false; f.points_deg.len()]);
        Trajectory::with_colliding(f.header, f.points_deg, colliding)
            .ok_or_else(|| serde::de::Error::custom("`colliding` must have one flag per point"))
    }
}

impl Trajectory {
    /// A trajectory through `points_deg`, none of them flagged.
    pub fn new(header: Header, points_deg: Vec<[f64; DOF]>) -> Self {
        let colliding = vec![false; points_deg.len()];
        Self { header, points_deg, colliding }
    }

    /// A trajectory from joints in radians, as the planner and the kinematics use them.
    pub fn from_radians(header: Header, points: &[JointVector]) -> Self {
        Self::new(header, points.iter().map(|q| q.map(f64::to_degrees)).collect())
    }

    /// Points with their flags; `None` if the lengths differ.
    pub fn with_colliding(header: Header, points_deg: Vec<[f64; DOF]>, colliding: Vec<bool>) -> Option<Self> {
        (points_deg.len() == colliding.len()).then_some(Self { header, points_deg, colliding })
    }

    /// Joint angles, deg, one row per point (`R1 … R6`).
    pub fn points_deg(&self) -> &[[f64; DOF]] {
        &self.points_deg
    }

    pub fn points_deg_mut(&mut self) -> &mut [[f64; DOF]] {
        &mut self.points_deg
    }

    /// One flag per point: true where the collision checker found a contact.
    pub fn colliding(&self) -> &[bool] {
        &self.colliding
    }

    /// Replaces the flags; `None` (and nothing changed) if there is not one per point.
    pub fn set_colliding(&mut self, colliding: Vec<bool>) -> Option<()> {
        (colliding.len() == self.points_deg.len()).then(|| self.colliding = colliding)
    }

    pub fn colliding_mut(&mut self) -> &mut [bool] {
        &mut self.colliding
    }

    pub fn len(&self) -> usize {
        self.points_deg.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points_deg.is_empty()
    }

    /// The points in radians, for the kinematics.
    pub fn points_rad(&self) -> impl ExactSizeIterator<Item = JointVector> + '_ {
        self.points_deg.iter().map(|q| q.map(f64::to_radians))
    }

    /// Reads a `.ref` file from disk.
    pub fn read_ref(path: &Path) -> Result<Self, PlanError> {
        Self::read_ref_from(&Disk::unbounded(), path)
    }

    /// Reads a `.ref` file through `source`.
    pub fn read_ref_from(source: &dyn Source, path: &Path) -> Result<Self, PlanError> {
        let text = decode_utf8(source.read(path, TRAJECTORY_FILE_LIMIT)?, path)?;
        Self::parse_ref(&text, path)
    }

    /// Parses the text of a `.ref` file; `file` names it in errors.
    pub fn parse_ref(text: &str, file: &Path) -> Result<Self, PlanError> {
        let table = table::parse(text, file, table::JOINT_COLUMNS)?;
        Ok(Self { header: table.header, points_deg: table.rows, colliding: table.colliding })
    }

    /// The `.ref` text, checked: `file` names it in errors.
    pub fn ref_file(&self, file: &Path, style: RefStyle) -> Result<Writable<'_>, PlanError> {
        let table = self.table(style);
        table.validate(file)?;
        Ok(Writable(Contents::Joints(table)))
    }

    /// Writes a `.ref` file atomically.
    pub fn write_ref(&self, path: &Path, style: RefStyle) -> Result<(), PlanError> {
        self.ref_file(path, style)?.write_to_file(path)
    }

    fn table(&self, style: RefStyle) -> table::TableRef<'_, DOF> {
        table::TableRef {
            header: &self.header,
            columns: table::JOINT_COLUMNS,
            rows: &self.points_deg,
            colliding: &self.colliding,
            marks: style == RefStyle::Marked,
        }
    }
}

/// A file's content checked and ready to write: writing it can only fail on I/O. Stage it
/// with [`trajeto_io::Outputs::stage`] or write it with [`Writable::write_to_file`].
#[derive(Debug)]
pub struct Writable<'a>(Contents<'a>);

#[derive(Debug)]
enum Contents<'a> {
    Joints(table::TableRef<'a, DOF>),
    Space(table::TableRef<'a, 3>),
    Csv(&'a Trajectory, TimeLaw),
}

impl Writable<'_> {
    pub fn write(&self, out: &mut dyn Write) -> io::Result<()> {
        match &self.0 {
            Contents::Joints(t) => t.write(out),
            Contents::Space(t) => t.write(out),
            Contents::Csv(trajectory, law) => trajectory.write_csv_rows(law, out),
        }
    }

    /// Writes `path` atomically.
    pub fn write_to_file(&self, path: &Path) -> Result<(), PlanError> {
        Ok(write_atomically(path, |out| self.write(out))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn types_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Trajectory>();
        check::<SpatialTrace>();
        check::<TrajectoryFileError>();
        check::<EditError>();
    }
}
