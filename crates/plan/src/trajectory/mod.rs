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
//!   byte: a point flagged by the collision checker ends with ` *`, and a trajectory whose
//!   planning stopped early has ` [INCOMPLETA]` after its name ([`INCOMPLETE_MARK`]).
//!
//! What is read: any blanks between words and values, any case in labels and column names,
//! `\r\n` line ends, blank lines and a DOS `^Z`; numbers as Rust parses them, finite only.

mod atomic;
mod csv;
mod decimal;
mod edit;
mod error;
mod header;
mod info;
mod spatial;
mod table;

use std::io::Write;
use std::path::Path;

use trajeto_kin::{DOF, JointVector};

pub use atomic::write_atomically;
pub use edit::{Reduction, delete_point, insert_after, join, reduce, simula_path};
pub use error::{EditError, TrajectoryFileError};
pub use header::{Header, INCOMPLETE_MARK, LABELS, NONE_WORD};
pub use info::{JointRange, TrajectoryInfo};
pub use spatial::SpatialTrace;

/// A joint trajectory as the files hold it: a header and points of joint angles in degrees,
/// each with a flag set by the collision checker.
///
/// The flags always match the points one to one; the fields are private to keep it so.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub header: Header,
    points_deg: Vec<[f64; DOF]>,
    colliding: Vec<bool>,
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

    /// Reads a `.ref` file.
    pub fn read_ref(path: &Path) -> Result<Self, TrajectoryFileError> {
        Self::parse_ref(&read_text(path)?, path)
    }

    /// Parses the text of a `.ref` file; `file` names it in errors.
    pub fn parse_ref(text: &str, file: &Path) -> Result<Self, TrajectoryFileError> {
        let table = table::parse(text, file, table::JOINT_COLUMNS)?;
        Ok(Self { header: table.header, points_deg: table.rows, colliding: table.colliding })
    }

    /// Writes a `.ref` file atomically (see [`write_atomically`]).
    pub fn write_ref(&self, path: &Path) -> Result<(), TrajectoryFileError> {
        self.table().write_file(path)
    }

    /// Writes the `.ref` text to `out` (standard output, say); `file` names it in errors.
    pub fn write_ref_to(&self, out: &mut dyn Write, file: &Path) -> Result<(), TrajectoryFileError> {
        self.table().write_to(out, file)
    }

    fn table(&self) -> table::TableRef<'_, DOF> {
        table::TableRef {
            header: &self.header,
            columns: table::JOINT_COLUMNS,
            rows: &self.points_deg,
            colliding: &self.colliding,
        }
    }
}

/// Reads a whole file as UTF-8, naming the line of the first byte that is not.
fn read_text(path: &Path) -> Result<String, TrajectoryFileError> {
    let bytes = std::fs::read(path).map_err(|source| table::io_error(path, source))?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        TrajectoryFileError::NotText { file: path.to_path_buf(), line }
    })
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
