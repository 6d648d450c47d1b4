//! The cell a command runs in when it is given none: the working
//! directory's `models/cells/default.toml`, else that of the source tree
//! the binary was built from (its path is compiled in).

use std::path::PathBuf;

/// `--cell` if given, else the default cell.
pub fn cell_or_default(cell: Option<&PathBuf>) -> PathBuf {
    if let Some(c) = cell {
        return c.clone();
    }
    let local = PathBuf::from("models/cells/default.toml");
    if local.exists() {
        return local;
    }
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/cells/default.toml"
    ))
}
