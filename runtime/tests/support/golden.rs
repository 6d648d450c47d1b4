//! The golden-folder harness: one test per input file (libtest-mimic, so a
//! failure names its file and `cargo test -- NAME` runs one), and one bless
//! convention, `LM_BLESS=1`, which rewrites the expected files from what the
//! code does (review the diff by hand before committing).
#![allow(dead_code)]

use libtest_mimic::{Arguments, Failed, Trial};
use std::path::{Path, PathBuf};

/// Whether this run rewrites the expected files (`LM_BLESS=1`).
pub fn bless() -> bool {
    std::env::var("LM_BLESS").is_ok_and(|v| v == "1")
}

/// The files of `dir` whose name ends with `.ext`, sorted; at least `min`
/// of them, so that a folder that lost its files fails instead of passing
/// with nothing to test.
pub fn files(dir: &Path, ext: &str, min: usize) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    assert!(
        v.len() >= min,
        "{} lost its files ({} left, at least {min} expected)",
        dir.display(),
        v.len()
    );
    v
}

/// The case folders of `dir` (those holding a file `marker`), sorted; at
/// least `min` of them, as [`files`] asks.
pub fn case_dirs(dir: &Path, marker: &str, min: usize) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(marker).is_file())
        .collect();
    v.sort();
    assert!(
        v.len() >= min,
        "{} lost its cases ({} left, at least {min} expected)",
        dir.display(),
        v.len()
    );
    v
}

/// Compare `got` with the file `expected` (a missing file reads as empty),
/// or rewrite it when blessing; an empty `got` removes the file when
/// `remove_empty`.
pub fn compare(expected: &Path, got: &str, remove_empty: bool) -> Result<(), String> {
    if bless() {
        if got.is_empty() && remove_empty {
            let _ = std::fs::remove_file(expected);
        } else {
            std::fs::write(expected, got)
                .map_err(|e| format!("cannot write {}: {e}", expected.display()))?;
        }
        return Ok(());
    }
    let want = std::fs::read_to_string(expected).unwrap_or_default();
    if want == got {
        Ok(())
    } else {
        Err(format!(
            "{} differs (LM_BLESS=1 rewrites it):\n--- expected\n{want}--- got\n{got}",
            expected.display()
        ))
    }
}

/// One golden test: `Err` holds what differs.
pub type Test = Box<dyn FnOnce() -> Result<(), String> + Send>;

/// Run one test per `(name, test)`; exits the process with the result.
pub fn run(tests: Vec<(String, Test)>) -> ! {
    let trials = tests
        .into_iter()
        .map(|(name, f)| Trial::test(name, move || f().map_err(Failed::from)))
        .collect();
    libtest_mimic::run(&Arguments::from_args(), trials).exit()
}

/// The test name of a golden input: its file name.
pub fn name_of(path: &Path) -> String {
    path.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}
