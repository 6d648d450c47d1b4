//! LM: the compiler front end, LM-E, and the executive.
//!
//! See ARCHITECTURE.md at the top of the repository for the pipeline and the
//! direction of dependencies between these modules.

pub mod cell;
pub mod diagnostic;
pub mod math;
pub mod robot;
