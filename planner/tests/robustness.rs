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

/// `lmtraj --check` on a two-row table whose first row is `row`.
fn check_row(name: &str, row: &str) -> (Option<i32>, String) {
    let d = dir(name);
    let t = d.join("t.traj");
    std::fs::write(
        &t,
        format!(
            "LMTRAJ 1\nNOM t\nPERIODE 0.01\nPOINTS 2\nDUREE 0.02\n{row}\n0 0 0 0 0 0 0 0 0 0 0 0\n"
        ),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lmtraj"))
        .arg("--check")
        .arg(&t)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn check_refuses_rows_that_are_not_finite_or_jump() {
    for (name, row, msg) in [
        (
            "nan",
            "NaN 0 0 0 0 0 0 0 0 0 0 0",
            "t.traj:6:1: error: field 1 `NaN` is not a finite number",
        ),
        (
            "inf",
            "0 0 0 0 0 0 inf 0 0 0 0 0",
            "t.traj:6:1: error: field 7 `inf` is not a finite number",
        ),
        (
            "overflow",
            "1e308 1e308 0 0 0 0 1e308 1e308 0 0 0 0",
            "t.traj:6:1: error: row 1: its values overflow",
        ),
        (
            "jump",
            "5000 0 0 0 0 0 0 0 0 0 0 0",
            "t.traj:6:1: error: row 1 moves 5000 mm in one period, its velocities allow at most 0.000001 mm: the table jumps",
        ),
        (
            "turn",
            "0 0 0 0 0 3 0 0 0 0 0 1",
            "t.traj:6:1: error: row 1 turns 3 rad in one period, its velocities allow at most 0.015001 rad: the table jumps",
        ),
    ] {
        let (code, e) = check_row(name, row);
        assert_eq!(code, Some(1), "{name}: {e}");
        assert!(e.contains(msg), "{name}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // a row its velocities explain is valid
    let (code, e) = check_row("fine", "0.5 0 0 0 0 0 100 0 0 0 0 0");
    assert_eq!(code, Some(0), "{e}");
}
