//! LM: the compiler front end, LM-E, and the executive.
//!
//! See ARCHITECTURE.md at the top of the repository for the pipeline and the
//! direction of dependencies between these modules.

pub mod cell;
pub mod check;
#[cfg(feature = "cli")]
pub mod cli;
pub mod codegen;
pub mod collision;
pub mod diagnostic;
pub mod executive;
pub mod fmt;
pub mod frontend;
pub mod hash;
pub mod link;
pub mod lme;
pub mod math;
pub mod path;
/// Charts for `lm run --plot`: plotters is a dependency of the binary only.
#[cfg(feature = "cli")]
pub mod plot;
pub mod profile;
pub mod render;
pub mod replay;
pub mod robot;
pub mod session;
pub mod syntax;
pub mod traj;
pub mod validate;
pub mod vm;
