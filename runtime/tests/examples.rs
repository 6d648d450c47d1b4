//! Every `examples/*/main.lm` runs with `lm run` and prints exactly its
//! `expected.txt` (when the example has one).

use std::path::PathBuf;
use std::process::Command;

#[test]
fn examples_print_their_expected_output() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut ran = 0;
    for entry in std::fs::read_dir(&root).expect("examples/ exists") {
        let dir = entry.expect("dir entry").path();
        let (main, expected) = (dir.join("main.lm"), dir.join("expected.txt"));
        if !main.exists() || !expected.exists() {
            continue;
        }
        let out = Command::new(env!("CARGO_BIN_EXE_lm"))
            .arg("run")
            .arg(&main)
            .output()
            .expect("run lm");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{}: {stderr}", main.display());
        let want = std::fs::read_to_string(&expected).expect("expected.txt");
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            want,
            "{}",
            main.display()
        );
        ran += 1;
    }
    assert!(ran >= 1, "no example with an expected.txt ran");
}
