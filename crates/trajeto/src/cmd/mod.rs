//! One module per subcommand.

pub mod fk;
pub mod ik;
pub mod plan;
pub mod plot;
pub mod robot;
pub mod trajectory;
