//! A simulation session (the thesis's Simula, §7.2.3 and Annex VIII.2): a trajectory in its
//! cell, a cursor on its points, the joints the arm is at, jogging in joint and Cartesian
//! space, edits with undo and redo, the collision state live, and what a viewer draws.
//!
//! No HTTP here: the console serves a [`Session`] per browser tab.

pub mod demo;
mod error;
mod history;
pub mod jog;
mod session;
mod snapshot;

pub use error::SimError;
pub use history::{Edit, History};
pub use jog::{JogState, Space};
pub use session::{CheckInput, Session};
pub use snapshot::{PartModel, SceneModel, Snapshot, column_major};
pub use trajeto_kin::JogFrame;

#[cfg(test)]
mod tests {
    #[test]
    fn types_are_send_and_sync() {
        fn shareable<T: Send + Sync>() {}
        shareable::<crate::Session>();
        shareable::<crate::CheckInput>();
        shareable::<crate::Snapshot>();
        shareable::<crate::SceneModel>();
        shareable::<crate::SimError>();
    }
}
