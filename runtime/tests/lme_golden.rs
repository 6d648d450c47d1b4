//! Golden tests of the compiler and the executive: every `NAME.lm` in
//! tests/golden/run is run with `lm run` in a scratch folder and its stdout,
//! its stderr (runtime diagnostics) and its exit status are compared with
//! `NAME.out`, `NAME.err` and `NAME.status`; `NAME.dis`, when present, is
//! the `lm dis` listing of its object file. `NAME.in` is its standard input,
//! `NAME.args` extra arguments of `lm run`; `NAME_*` files (data files,
//! included sources) travel with it. One test per program; `LM_BLESS=1`
//! rewrites the expected files from what the programs do.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

#[path = "support/golden.rs"]
mod golden;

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

/// One program: run in a scratch folder of its own (removed afterwards),
/// every expected file compared.
fn program(dir: &Path, name: &str) -> Result<(), String> {
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let scratch = scratch.path();
    // The program and its data files (NAME.*) travel together.
    for e in fs::read_dir(dir).unwrap() {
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
    let o = run_in(scratch, &args, input.as_deref());
    let status = if o.status == 0 {
        String::new()
    } else {
        format!("{}\n", o.status)
    };
    let mut failures: Vec<String> = [("out", &o.stdout), ("err", &o.stderr), ("status", &status)]
        .into_iter()
        .filter_map(|(ext, got)| {
            golden::compare(&dir.join(format!("{name}.{ext}")), got, true).err()
        })
        .collect();
    let dis_path = dir.join(format!("{name}.dis"));
    if dis_path.exists() || (golden::bless() && name.starts_with("dis_")) {
        let obj = format!("{name}.lmo");
        let c = run_in(scratch, &["compile", &lm_file, "-o", &obj], None);
        if c.status != 0 {
            return Err(format!("{name}: lm compile failed: {}", c.stderr));
        }
        let d = run_in(scratch, &["dis", &obj], None);
        if d.status != 0 {
            return Err(format!("{name}: lm dis failed: {}", d.stderr));
        }
        failures.extend(golden::compare(&dis_path, &d.stdout, true).err());
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}

fn main() {
    let dir = golden_dir();
    let mut names: Vec<String> = golden::files(&dir, "lm", 10)
        .iter()
        .filter_map(|p| Some(p.file_stem()?.to_string_lossy().into_owned()))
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
    let tests = names
        .into_iter()
        .map(|name| {
            let dir = dir.clone();
            let test_name = format!("{name}.lm");
            let test = move || program(&dir, &name);
            (test_name, Box::new(test) as golden::Test)
        })
        .collect();
    golden::run(tests)
}
