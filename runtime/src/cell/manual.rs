//! The `[manual]` section: what MANUEL does in simulation.

use std::path::PathBuf;

use serde::Deserialize;

use super::{CellError, Ctx};

/// `[manual]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManualSection {
    /// A script of jog moves ending with `RENDRE`, or `"terminal"`.
    pub jog: String,
}

/// Where MANUEL's jog moves come from.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Jog {
    /// No `[manual]` section: MANUEL is a runtime error in this cell.
    #[default]
    None,
    /// Typed at the terminal.
    Terminal,
    /// Read from a script file.
    Script(PathBuf),
}

/// The checked `[manual]` section.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Manual {
    pub jog: Jog,
}

impl ManualSection {
    pub(crate) fn check(&self, ctx: &Ctx) -> Result<Manual, CellError> {
        let jog = if self.jog == "terminal" {
            Jog::Terminal
        } else if self.jog.is_empty() {
            return Err(ctx.invalid(
                "manual.jog",
                "\"terminal\" or the path of a jog script",
                "\"\"",
            ));
        } else {
            Jog::Script(ctx.existing_path("manual.jog", self.jog.as_ref())?)
        };
        Ok(Manual { jog })
    }
}
