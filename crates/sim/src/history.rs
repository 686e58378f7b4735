//! The edit history of a trajectory: every edit can be undone and redone, in order.

use trajeto_kin::DOF;
use trajeto_plan::trajectory::Trajectory;

/// One edit of the points, with what it needs to be undone.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// A point put in at `index` (0-based).
    Insert { index: usize, q_deg: [f64; DOF], colliding: bool },
    /// The point at `index` taken out.
    Delete { index: usize, q_deg: [f64; DOF], colliding: bool },
    /// The point at `index` replaced.
    Replace { index: usize, before: ([f64; DOF], bool), after: ([f64; DOF], bool) },
}

impl Edit {
    /// Applies the edit; returns the index the cursor should go to.
    pub fn apply(&self, t: &mut Trajectory) -> usize {
        match *self {
            Edit::Insert { index, q_deg, colliding } => {
                insert(t, index, q_deg, colliding);
                index
            }
            Edit::Delete { index, .. } => {
                remove(t, index);
                index.min(t.len().saturating_sub(1))
            }
            Edit::Replace { index, after: (q_deg, colliding), .. } => {
                set(t, index, q_deg, colliding);
                index
            }
        }
    }

    /// The edit that takes this one back.
    pub fn inverse(&self) -> Edit {
        match *self {
            Edit::Insert { index, q_deg, colliding } => Edit::Delete { index, q_deg, colliding },
            Edit::Delete { index, q_deg, colliding } => Edit::Insert { index, q_deg, colliding },
            Edit::Replace { index, before, after } => Edit::Replace { index, before: after, after: before },
        }
    }
}

fn insert(t: &mut Trajectory, index: usize, q_deg: [f64; DOF], colliding: bool) {
    let mut points = t.points_deg().to_vec();
    let mut flags = t.colliding().to_vec();
    points.insert(index, q_deg);
    flags.insert(index, colliding);
    rebuild(t, points, flags);
}

fn remove(t: &mut Trajectory, index: usize) {
    let mut points = t.points_deg().to_vec();
    let mut flags = t.colliding().to_vec();
    points.remove(index);
    flags.remove(index);
    rebuild(t, points, flags);
}

fn set(t: &mut Trajectory, index: usize, q_deg: [f64; DOF], colliding: bool) {
    t.points_deg_mut()[index] = q_deg;
    t.colliding_mut()[index] = colliding;
}

fn rebuild(t: &mut Trajectory, points: Vec<[f64; DOF]>, flags: Vec<bool>) {
    if let Some(rebuilt) = Trajectory::with_colliding(t.header.clone(), points, flags) {
        *t = rebuilt;
    }
}

/// Undo and redo stacks. A new edit clears the redo stack.
#[derive(Debug, Clone, Default)]
pub struct History {
    undo: Vec<Edit>,
    redo: Vec<Edit>,
}

impl History {
    pub fn record(&mut self, edit: Edit) {
        self.undo.push(edit);
        self.redo.clear();
    }

    /// The edit to apply to undo the last one, moved to the redo stack.
    pub fn undo(&mut self) -> Option<Edit> {
        let edit = self.undo.pop()?;
        let inverse = edit.inverse();
        self.redo.push(edit);
        Some(inverse)
    }

    /// The edit to apply again, moved back to the undo stack.
    pub fn redo(&mut self) -> Option<Edit> {
        let edit = self.redo.pop()?;
        self.undo.push(edit.clone());
        Some(edit)
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
    }
}
