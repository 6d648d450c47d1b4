//! A run's own folder for the files it writes, removed when the run ends.
//!
//! Runs of one program in parallel would otherwise write the same files
//! in its folder, each over the others; with this folder as the run's
//! overlay (`vm::FilePolicy::overlay`) a run reads its own writes first,
//! then the program's files.

/// A temporary folder, deleted on drop.
pub struct Scratch(tempfile::TempDir);

impl Scratch {
    pub fn new() -> std::io::Result<Scratch> {
        tempfile::Builder::new()
            .prefix("lm-validate-")
            .tempdir()
            .map(Scratch)
    }

    pub fn path(&self) -> &std::path::Path {
        self.0.path()
    }
}
