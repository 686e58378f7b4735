//! One module per subcommand.

pub mod check;
pub mod control;
pub mod fk;
pub mod ik;
pub mod plan;
pub mod plot;
pub mod robot;
pub mod scene;
pub mod serve;
pub mod trajectory;
