//! Golden tests of the compiler and the executive: every `NAME.lm` in
//! tests/golden/run is run with `lm run` in a scratch folder and its stdout,
//! its stderr (runtime diagnostics) and its exit status are compared with
//! `NAME.out`, `NAME.err` and `NAME.status`; `NAME.dis`, when present, is
//! the `lm dis` listing of its object file. `NAME.in` is its standard input,
//! `NAME.args` extra arguments of `lm run`; `NAME_*` files (data files,
//! included sources) travel with it. `LM_BLESS=1` rewrites the
//! expected files from what the programs do.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/run")
}

fn lm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lm"))
}

struct Outcome {
    stdout: String,
    stderr: String,
    status: i32,
}

fn run_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    use std::io::Write;
    let mut child = lm()
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("lm starts");
    if let Some(input) = stdin {
        child.stdin.as_mut().unwrap().write_all(input).unwrap();
    }
    drop(child.stdin.take());
    let out = child.wait_with_output().unwrap();
    Outcome {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        status: out.status.code().unwrap_or(-1),
    }
}

fn compare(path: &Path, actual: &str, bless: bool, failures: &mut Vec<String>) {
    if bless {
        if actual.is_empty() {
            let _ = fs::remove_file(path);
        } else {
            fs::write(path, actual).unwrap();
        }
        return;
    }
    let expected = fs::read_to_string(path).unwrap_or_default();
    if expected != actual {
        failures.push(format!(
            "{}:\n--- expected\n{expected}\n--- actual\n{actual}",
            path.display()
        ));
    }
}

#[test]
fn golden_programs() {
    let bless = std::env::var("LM_BLESS").is_ok_and(|v| v == "1");
    let dir = golden_dir();
    let mut names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            if p.extension()? != "lm" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    // NAME_*.lm next to NAME.lm is NAME's data (an included file), not a
    // program of its own.
    let all = names.clone();
    names.retain(|n| {
        !all.iter()
            .any(|p| p != n && n.starts_with(&format!("{p}_")))
    });
    assert!(names.len() >= 10, "the golden folder lost its programs");
    let scratch_root = std::env::temp_dir().join(format!("lm-golden-{}", std::process::id()));
    let mut failures = Vec::new();
    for name in &names {
        let scratch = scratch_root.join(name);
        fs::create_dir_all(&scratch).unwrap();
        // The program and its data files (NAME.*) travel together.
        for e in fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let file = p.file_name().unwrap().to_string_lossy().into_owned();
            let stem = file.split('.').next().unwrap_or("");
            if stem == name || file.starts_with(&format!("{name}_")) {
                fs::copy(&p, scratch.join(&file)).unwrap();
            }
        }
        let lm_file = format!("{name}.lm");
        let extra = fs::read_to_string(dir.join(format!("{name}.args"))).unwrap_or_default();
        let mut args = vec!["run", lm_file.as_str()];
        args.extend(extra.split_whitespace());
        let input = fs::read(dir.join(format!("{name}.in"))).ok();
        let o = run_in(&scratch, &args, input.as_deref());
        compare(
            &dir.join(format!("{name}.out")),
            &o.stdout,
            bless,
            &mut failures,
        );
        compare(
            &dir.join(format!("{name}.err")),
            &o.stderr,
            bless,
            &mut failures,
        );
        let status = if o.status == 0 {
            String::new()
        } else {
            format!("{}\n", o.status)
        };
        compare(
            &dir.join(format!("{name}.status")),
            &status,
            bless,
            &mut failures,
        );
        let dis_path = dir.join(format!("{name}.dis"));
        if dis_path.exists() || (bless && name.starts_with("dis_")) {
            let obj = format!("{name}.lmo");
            let c = run_in(&scratch, &["compile", &lm_file, "-o", &obj], None);
            assert_eq!(c.status, 0, "{name}: lm compile failed: {}", c.stderr);
            let d = run_in(&scratch, &["dis", &obj], None);
            assert_eq!(d.status, 0, "{name}: lm dis failed: {}", d.stderr);
            compare(&dis_path, &d.stdout, bless, &mut failures);
        }
    }
    let _ = fs::remove_dir_all(&scratch_root);
    assert!(
        failures.is_empty(),
        "{} golden mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
