//! One module per subcommand.

pub mod fk;
pub mod ik;
pub mod robot;
