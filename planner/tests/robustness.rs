//! Issue #13: no input makes `lmtraj` panic; extreme values are errors that
//! name the value. Each test runs the built binary.

use std::path::PathBuf;
use std::process::{Command, Stdio};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lmtraj-robustness-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn x_1e308_times_c_is_an_error_not_a_panic() {
    let d = dir("big");
    let spec = d.join("big.lmt");
    std::fs::write(
        &spec,
        "TRAJECTOIRE t;\nPERIODE 10*MS;\nLIMITES VITESSE 300, ACCELERATION 2000;\n\
         SEGMENT C DE 0 A 1;\n   X = 1E308*C; Y = 0; Z = 0; V = 10;\nFINSEGMENT;\nFIN;\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lmtraj"))
        .arg(&spec)
        .arg("-o")
        .arg(d.join("big.traj"))
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        e.contains("big.lmt:4:1: error: segment 1 is too long to plan: its length is inf mm"),
        "{e}"
    );
}
