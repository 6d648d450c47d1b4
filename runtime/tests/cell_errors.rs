//! Golden cell and URDF errors: every `fixtures/cells/errors/*.toml` is
//! loaded as a cell and every `fixtures/urdf_errors/*.urdf` as a URDF; the
//! error, rendered as `lm run` writes it (first line, snippet, help), is
//! compared with the `.expected` file beside it. `LM_BLESS=1` rewrites the
//! expected files; review the diff by hand before committing.

use lm::cell::{Cell, CellOptions};
use lm::robot::{load_urdf, UrdfOptions};
use std::path::{Path, PathBuf};

#[path = "support/golden.rs"]
mod golden;

/// `text` with the folder of `path` left out of the paths it names.
fn relative(path: &Path, text: String) -> String {
    let dir = format!("{}/", path.parent().unwrap().display());
    text.replace(&dir, "")
}

fn cell(path: &Path) -> String {
    match Cell::load(path, &CellOptions::default()) {
        Ok(_) => "(loaded)\n".into(),
        Err(e) => relative(path, lm::render::cell_error(&e)),
    }
}

fn urdf(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    // `<!-- flange: NAME -->` gives the flange
    let flange = text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("<!-- flange: ")
            .and_then(|r| r.strip_suffix(" -->"))
            .map(str::to_string)
    });
    let options = UrdfOptions {
        flange,
        ..UrdfOptions::default()
    };
    match load_urdf(path, &options) {
        Ok(_) => "(loaded)\n".into(),
        Err(e) => relative(path, lm::render::urdf_error(&e)),
    }
}

fn main() {
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut tests = Vec::new();
    for (dir, ext, min, render) in [
        ("cells/errors", "toml", 40, cell as fn(&Path) -> String),
        ("urdf_errors", "urdf", 15, urdf),
    ] {
        for f in golden::files(&fixtures.join(dir), ext, min) {
            let name = format!("{dir}/{}", golden::name_of(&f));
            let test = move || golden::compare(&f.with_extension("expected"), &render(&f), false);
            tests.push((name, Box::new(test) as golden::Test));
        }
    }
    golden::run(tests)
}
