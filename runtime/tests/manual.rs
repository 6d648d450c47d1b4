//! The manuals' code blocks, run (issue #21): every fenced block of
//! `docs/manual.md` and `docs/manual.en.md` is extracted and run, and what
//! it prints is compared with what the manual prints. One test per manual;
//! `LM_BLESS=1` rewrites the printed outputs from what the tools do
//! (review the diff by hand).
//!
//! The blocks (docs/manual.en.md, "About this manual", says it to readers):
//! - ```` ```LANG NAME ```` with a file name (`main.lm`, `cell.toml`, …):
//!   the file, written into the section's folder (each `## ` section has
//!   its own, holding `models` and `examples` links to the repository's,
//!   as a reader working in the repository's root has them);
//! - ```` ```console ````: a transcript; each `$ ` line is a command (`lm`,
//!   `lmgeo`, `lmtraj`, or `cat FILE`, with `< FILE` for standard input),
//!   run in the section's folder, and the lines below it, up to the next
//!   `$ `, are what it prints: standard output, then standard error, then
//!   `[exit status N]` when it is not 0;
//! - ```` ```lm ```` with no name: a fragment of statements or
//!   declarations, which `lm check --syntax` must accept without a word.
//!
//! Any other block fails the test: a manual shows nothing it does not run.

#[path = "support/golden.rs"]
mod golden;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

/// A tool's binary: `lm` is this package's; `lmgeo` and `lmtraj` are the
/// other crates', built beside it by `cargo test --workspace`.
fn tool(name: &str) -> Result<PathBuf, String> {
    let lm = PathBuf::from(env!("CARGO_BIN_EXE_lm"));
    if name == "lm" {
        return Ok(lm);
    }
    let p = lm.with_file_name(name);
    if p.exists() {
        Ok(p)
    } else {
        Err(format!(
            "{} is not built: run `cargo build --release --workspace` (or the whole \
             `cargo test --workspace --release`) first",
            p.display()
        ))
    }
}

/// One fenced block: its info string, its first line's index in the file,
/// and its lines.
struct Block {
    info: String,
    /// index of the opening fence's line
    open: usize,
    /// index of the closing fence's line
    close: usize,
    body: Vec<String>,
    /// the `## ` section it is in (its heading)
    section: String,
}

fn blocks(lines: &[String]) -> Result<Vec<Block>, String> {
    let mut out = Vec::new();
    let mut section = String::from("(top)");
    let mut i = 0;
    while i < lines.len() {
        let l = &lines[i];
        if let Some(h) = l.strip_prefix("## ") {
            section = h.trim().to_string();
        }
        if let Some(info) = l.strip_prefix("```") {
            let open = i;
            let mut body = Vec::new();
            i += 1;
            while i < lines.len() && !lines[i].starts_with("```") {
                body.push(lines[i].clone());
                i += 1;
            }
            if i == lines.len() {
                return Err(format!("line {}: a block that is never closed", open + 1));
            }
            out.push(Block {
                info: info.trim().to_string(),
                open,
                close: i,
                body,
                section: section.clone(),
            });
        }
        i += 1;
    }
    Ok(out)
}

/// A command line of a transcript split into words (`"…"` keeps spaces).
fn words(cmd: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in cmd.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

/// What one command prints, as the manual shows it.
fn run_command(cmd: &str, dir: &Path) -> Result<String, String> {
    let mut w = words(cmd);
    let mut stdin = None;
    if let Some(k) = w.iter().position(|x| x == "<") {
        let f = w.get(k + 1).ok_or(format!("`{cmd}`: `<` without a file"))?;
        stdin = Some(dir.join(f));
        w.truncate(k);
    }
    let Some(prog) = w.first() else {
        return Err("an empty command".into());
    };
    if prog == "cat" {
        let mut s = String::new();
        for f in &w[1..] {
            s += &std::fs::read_to_string(dir.join(f)).map_err(|e| format!("cat {f}: {e}"))?;
        }
        return Ok(s);
    }
    if !["lm", "lmgeo", "lmtraj"].contains(&prog.as_str()) {
        return Err(format!(
            "`{cmd}`: a transcript runs lm, lmgeo, lmtraj or cat"
        ));
    }
    let mut c = Command::new(tool(prog)?);
    c.args(&w[1..]).current_dir(dir).env("NO_COLOR", "1");
    match &stdin {
        Some(f) => {
            let file = std::fs::File::open(f).map_err(|e| format!("{}: {e}", f.display()))?;
            c.stdin(file);
        }
        None => {
            c.stdin(Stdio::null());
        }
    }
    let out = c.output().map_err(|e| format!("`{cmd}`: {e}"))?;
    let mut s = String::from_utf8_lossy(&out.stdout).into_owned();
    s += &String::from_utf8_lossy(&out.stderr);
    if let Some(code) = out.status.code().filter(|&c| c != 0) {
        if !s.is_empty() && !s.ends_with('\n') {
            s.push('\n');
        }
        s += &format!("[exit status {code}]\n");
    }
    // the section's folder and the repository as a reader sees them
    let dir_s = dir.display().to_string();
    Ok(s.replace(&format!("{dir_s}/"), "").replace(&dir_s, "."))
}

/// A text's lines without their trailing blanks (editors drop them).
fn norm(s: &str) -> Vec<String> {
    s.lines().map(|l| l.trim_end().to_string()).collect()
}

/// Whether the tool's line `got` is what the manual's line `want` shows:
/// equal, or equal but for the manual's `[..]`, each of which stands for
/// any text (a wall-clock time, say).
fn line_matches(want: &str, got: &str) -> bool {
    let parts: Vec<&str> = want.split("[..]").collect();
    if parts.len() == 1 {
        return want == got;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !got.starts_with(first) || !got.ends_with(last) || got.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &got[first.len()..got.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(k) => rest = &rest[k + p.len()..],
            None => return false,
        }
    }
    true
}

/// A transcript block run: its lines as they should read (a manual's line
/// with `[..]` that matches the tool's is kept as the manual has it).
fn transcript(body: &[String], dir: &Path) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut i = 0;
    if body.first().is_some_and(|l| !l.starts_with("$ ")) {
        return Err("a transcript starts with a `$ ` command".into());
    }
    while i < body.len() {
        let cmd = body[i].strip_prefix("$ ").unwrap().to_string();
        out.push(body[i].clone());
        i += 1;
        let from = i;
        while i < body.len() && !body[i].starts_with("$ ") {
            i += 1;
        }
        let shown = norm(&body[from..i].join("\n"));
        let got = norm(&run_command(&cmd, dir)?);
        let same =
            shown.len() == got.len() && shown.iter().zip(&got).all(|(w, g)| line_matches(w, g));
        out.extend(if same { shown } else { got });
    }
    Ok(out)
}

/// Runs every block of `manual`; returns the manual as it should read (the
/// transcripts' outputs from the tools) and the failures.
fn run_manual(manual: &Path) -> Result<(String, Vec<String>), String> {
    let text = std::fs::read_to_string(manual).map_err(|e| format!("{}: {e}", manual.display()))?;
    let lines: Vec<String> = text.lines().map(str::to_string).collect();
    let blocks = blocks(&lines)?;
    if blocks.len() < 10 {
        return Err(format!(
            "{}: only {} blocks",
            manual.display(),
            blocks.len()
        ));
    }
    let mut failures = Vec::new();
    let mut new_lines = lines.clone();
    // replacements from the end, so earlier indices stay valid
    let mut edits: Vec<(usize, usize, Vec<String>)> = Vec::new();
    let mut section = String::new();
    let mut dir: Option<tempfile::TempDir> = None;
    for b in &blocks {
        if dir.is_none() || b.section != section {
            section = b.section.clone();
            let d = tempfile::tempdir().map_err(|e| e.to_string())?;
            #[cfg(unix)]
            for shared in ["models", "examples"] {
                std::os::unix::fs::symlink(root().join(shared), d.path().join(shared))
                    .map_err(|e| e.to_string())?;
            }
            dir = Some(d);
        }
        let d = dir.as_ref().unwrap().path().canonicalize().unwrap();
        let at = format!("{}:{} ({})", manual.display(), b.open + 1, b.section);
        let mut info = b.info.split_whitespace();
        let lang = info.next().unwrap_or("");
        let name = info.next();
        match (lang, name) {
            ("console", None) => match transcript(&b.body, &d) {
                Ok(want) => {
                    if want != norm(&b.body.join("\n")) {
                        failures.push(format!(
                            "{at}: the transcript differs (LM_BLESS=1 rewrites it):\n--- manual\n{}\n--- tools\n{}",
                            b.body.join("\n"),
                            want.join("\n")
                        ));
                        edits.push((b.open + 1, b.close, want));
                    }
                }
                Err(e) => failures.push(format!("{at}: {e}")),
            },
            (_, Some(file)) => {
                if file.contains('/') || file.starts_with('.') {
                    failures.push(format!("{at}: a file of the section's folder, not {file}"));
                    continue;
                }
                let mut body = b.body.join("\n");
                body.push('\n');
                if let Err(e) = std::fs::write(d.join(file), body) {
                    failures.push(format!("{at}: {e}"));
                }
            }
            ("lm", None) => {
                let f = d.join("fragment.lm");
                let mut body = b.body.join("\n");
                body.push('\n');
                std::fs::write(&f, body).map_err(|e| e.to_string())?;
                let got = run_command("lm check --syntax fragment.lm", &d)?;
                if !got.is_empty() {
                    failures.push(format!("{at}: the fragment is refused:\n{got}"));
                }
            }
            _ => failures.push(format!(
                "{at}: a block that is not run (```console, ```LANG FILE or an ```lm fragment)"
            )),
        }
    }
    for (from, to, want) in edits.into_iter().rev() {
        new_lines.splice(from..to, want);
    }
    let mut new_text = new_lines.join("\n");
    new_text.push('\n');
    Ok((new_text, failures))
}

fn check(manual: PathBuf) -> Result<(), String> {
    let (new_text, failures) = run_manual(&manual)?;
    if failures.is_empty() {
        return Ok(());
    }
    if golden::bless() {
        std::fs::write(&manual, new_text).map_err(|e| e.to_string())?;
        let left: Vec<&String> = failures
            .iter()
            .filter(|f| !f.contains("the transcript differs"))
            .collect();
        return match left.is_empty() {
            true => Ok(()),
            false => Err(left
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join("\n\n")),
        };
    }
    Err(failures.join("\n\n"))
}

fn main() {
    let docs = root().join("docs");
    let tests: Vec<(String, golden::Test)> = ["manual.md", "manual.en.md"]
        .into_iter()
        .map(|name| {
            let path = docs.join(name);
            (
                name.to_string(),
                Box::new(move || check(path)) as golden::Test,
            )
        })
        .collect();
    golden::run(tests)
}
