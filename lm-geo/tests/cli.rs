//! The `lmgeo` binary: exit codes, diagnostics at the LM-GEO source, and
//! `--explain`.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn lmgeo(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lmgeo"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("lmgeo runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn explain_shows_the_transform_the_dof_and_no_fallback() {
    let (code, stdout, stderr) = lmgeo(&["examples/prise_boite/main.lmg", "--explain"]);
    assert_eq!(code, 0, "{stderr}");
    let want =
        std::fs::read_to_string(root().join("examples/prise_boite/main.lm")).expect("main.lm");
    assert_eq!(stdout, want);
    assert!(
        stderr.contains("situation prise-boite = SITUATION(2)"),
        "{stderr}"
    );
    assert!(stderr.contains("— removes 3 DOF"), "{stderr}");
    assert!(stderr.contains("no numerical fallback"), "{stderr}");
    assert!(
        stderr.contains("main.lmg:21:5: warning: relation 3"),
        "{stderr}"
    );
}

#[test]
fn errors_point_at_the_source_and_exit_1() {
    let dir = std::env::temp_dir().join(format!("lmgeo-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let prog = dir.join("p.lmg");
    std::fs::write(
        &prog,
        "PROGRAMME p;\n  SITUATION s;\n    haut DE pince EST-CONTRE(50) r1 DE boite;\n  FINSITUATION;\nDEBUT\nFIN;\n",
    )
    .expect("write");
    let models = root().join("examples/prise_boite/models");
    let (code, stdout, stderr) = lmgeo(&[
        prog.to_str().unwrap_or_default(),
        "--models",
        models.to_str().unwrap_or_default(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty());
    assert!(
        stderr.contains("p.lmg:2:13: error: S is not explicit enough"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_command_line_exits_2() {
    let (code, _, stderr) = lmgeo(&["--no-such-flag"]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn version_and_a_missing_file_like_lm() {
    let (code, so, _) = lmgeo(&["--version"]);
    assert_eq!(code, 0);
    assert!(so.starts_with("lmgeo "), "{so}");
    let (code, _, se) = lmgeo(&["/nonexistent/x.lmg"]);
    assert_eq!(code, 1);
    assert!(
        se.starts_with("/nonexistent/x.lmg:1:1: error: cannot read /nonexistent/x.lmg:"),
        "{se}"
    );
    assert!(!se.contains('│'), "no empty source snippet: {se}");
}
