//! The `lmtraj` command line as cli.md gives it: exit status 0 / 1 / 2,
//! diagnostics as `FILE:LINE:COL: error: …` (the same lines the library
//! tests of tests/diagnostics.rs expect, now with the file), the table
//! written where `-o` says, and the `--report` JSON keys.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn lmtraj(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lmtraj"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lmtraj-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sorted(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(data(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

#[test]
fn malformed_files_exit_1_with_file_line_col() {
    let dir = scratch("bad");
    let out = dir.join("never.traj");
    let outs = out.to_str().unwrap();
    for p in sorted("lmt_errors", "lmt") {
        let ps = p.to_str().unwrap();
        let (code, _, se) = lmtraj(&[ps, "-o", outs]);
        assert_eq!(code, 1, "{ps}: {se}");
        let want = std::fs::read_to_string(p.with_extension("expected")).unwrap();
        let first = want.lines().next().unwrap();
        assert!(
            se.lines().next() == Some(&format!("{ps}:{first}")),
            "{ps}: {se} vs {first}"
        );
        assert!(!out.exists(), "{ps}: a table was written");
    }
    for p in sorted("traj_errors", "traj") {
        let ps = p.to_str().unwrap();
        let (code, _, se) = lmtraj(&["--check", ps]);
        assert_eq!(code, 1, "{ps}: {se}");
        let want = std::fs::read_to_string(p.with_extension("expected")).unwrap();
        let (line, msg) = want.trim_end().split_once(": error: ").unwrap();
        assert_eq!(se.trim_end(), format!("{ps}:{line}:1: error: {msg}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(lmtraj(&[]).0, 2);
    assert_eq!(lmtraj(&["--no-such-flag"]).0, 2);
    let spec = data("cases/spec_example.lmt");
    let spec = spec.to_str().unwrap();
    // --check and a specification together; --cell without --from.
    assert_eq!(lmtraj(&[spec, "--check", "x.traj"]).0, 2);
    assert_eq!(lmtraj(&[spec, "--cell", "c.toml"]).0, 2);
}

#[test]
fn a_plan_writes_its_table_and_the_report_cli_md_asks_for() {
    let dir = scratch("ok");
    let (out, report, plot) = (dir.join("t.traj"), dir.join("r.json"), dir.join("p.svg"));
    let spec = data("cases/polyline_rounded.lmt");
    let (code, so, se) = lmtraj(&[
        spec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{so}{se}");
    let text = std::fs::read_to_string(&out).unwrap();
    let table = lm::traj::TrajTable::parse(&text).unwrap();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in [
        "duration_s",
        "points",
        "period_s",
        "max_speed",
        "max_acceleration",
        "max_rot_speed",
        "max_rot_acceleration",
    ] {
        assert!(r[key].is_number(), "{key}: {r}");
    }
    assert_eq!(r["points"].as_u64().unwrap() as usize, table.rows.len());
    assert!((r["duration_s"].as_f64().unwrap() - table.duration()).abs() < 1e-12);
    let slow = r["slowdowns"].as_array().unwrap();
    assert!(!slow.is_empty());
    for s in slow {
        assert!(s["segment"].is_u64() && s["from"].is_number() && s["to"].is_number());
        assert!(s["reason"].is_string());
    }
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg"), "{svg}");
    // Both charts have their axis names, tick labels and a grid, so values
    // read off the chart.
    for label in ["x [mm]", "y [mm]", "t [s]", "|v| [mm/s]"] {
        assert!(svg.contains(label), "no {label} in the plot");
    }
    assert!(svg.matches("<text").count() > 20, "too few labels: {svg}");
    assert!(svg.matches("<line").count() + svg.matches("<polyline").count() > 20);
    // --check reads it back.
    let (code, so, _) = lmtraj(&["--check", out.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(so.contains(&format!("{} points", table.rows.len())), "{so}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rayon_is_written_without_brackets_and_brackets_get_a_note() {
    let dir = scratch("rayon");
    let spec = |r: &str| {
        format!(
            "TRAJECTOIRE T;\nPERIODE 0.01;\nLIMITES VITESSE 300, ACCELERATION 2000;\n\
             SEGMENT C DE 0 A 1;\n X = 40*C; Y = 0; Z = 0; V = 50;\nFINSEGMENT;\n\
             SEGMENT C DE 0 A 1 {r};\n X = 40; Y = 40*C; Z = 0; V = 50;\nFINSEGMENT;\nFIN;\n"
        )
    };
    let plain = dir.join("plain.lmt");
    let bracketed = dir.join("bracketed.lmt");
    std::fs::write(&plain, spec("RAYON 5")).unwrap();
    std::fs::write(&bracketed, spec("[RAYON 5]")).unwrap();
    let (code, so, se) = lmtraj(&[plain.to_str().unwrap()]);
    assert_eq!(code, 0, "{se}");
    assert!(so.contains("rounded"), "{so}");
    assert!(se.is_empty(), "no note for the plain form: {se}");
    let (code, _, se) = lmtraj(&[bracketed.to_str().unwrap()]);
    assert_eq!(code, 0, "{se}");
    let ps = bracketed.to_str().unwrap();
    assert!(
        se.starts_with(&format!(
            "{ps}:7:20: note: the brackets around RAYON are not needed"
        )),
        "{se}"
    );
    assert!(se.contains("help: write `RAYON r`"), "{se}");
    assert!(se.contains("[RAYON 5]"), "the source is shown: {se}");
    let a = std::fs::read_to_string(plain.with_extension("traj")).unwrap();
    let b = std::fs::read_to_string(bracketed.with_extension("traj")).unwrap();
    assert_eq!(a, b, "both spellings give the same table");
}

#[test]
fn version_and_a_missing_file_like_lm() {
    let (code, so, _) = lmtraj(&["--version"]);
    assert_eq!(code, 0);
    assert!(so.starts_with("lmtraj "), "{so}");
    let (code, _, se) = lmtraj(&["/nonexistent/x.lmt"]);
    assert_eq!(code, 1);
    assert!(
        se.starts_with("/nonexistent/x.lmt:1:1: error: cannot read /nonexistent/x.lmt:"),
        "{se}"
    );
    assert!(!se.contains('│'), "no empty source snippet: {se}");
    let (code, _, se) = lmtraj(&["--check", "/nonexistent/x.traj"]);
    assert_eq!(code, 1);
    assert!(
        se.starts_with("/nonexistent/x.traj:1:1: error: cannot read"),
        "{se}"
    );
}
