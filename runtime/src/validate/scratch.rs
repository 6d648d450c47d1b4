//! The runs' own folders for the files they write.
//!
//! Runs of one program in parallel would otherwise write the same files
//! in its folder, each over the others; with its own folder as the run's
//! overlay (`vm::FilePolicy::overlay`) a run reads its own writes first,
//! then the program's files. The batch makes one private temporary folder
//! (random name, removed with the batch); a run's folder in it is only
//! named, and made by the VM at the run's first write: most runs write
//! nothing, and making a folder costs milliseconds on some file systems.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

/// The batch's folder of run folders, deleted on drop.
pub struct RunFolders {
    root: tempfile::TempDir,
    next: AtomicU64,
}

impl RunFolders {
    pub fn new() -> std::io::Result<RunFolders> {
        Ok(RunFolders {
            root: tempfile::Builder::new().prefix("lm-validate-").tempdir()?,
            next: AtomicU64::new(0),
        })
    }

    /// A new run's folder (not made yet).
    pub fn take(&self) -> RunFolder {
        let k = self.next.fetch_add(1, Ordering::Relaxed);
        RunFolder(self.root.path().join(format!("run-{k}")))
    }
}

/// A run's folder, removed (if the run made it) on drop.
pub struct RunFolder(PathBuf);

impl RunFolder {
    pub fn path(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for RunFolder {
    fn drop(&mut self) {
        if self.0.exists() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
