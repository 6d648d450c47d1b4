//! What a newcomer meets on the first day, through the command lines: `lm
//! check` links, state variables passed ETAT, every command documents
//! itself, missing files are reported alike.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/first_day")
        .join(name)
}

fn thesis(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/thesis-programs")
        .join(name)
}

fn lm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lm"))
        .args(args)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn check_links_and_reports_an_undefined_ext_procedure() {
    let demo = thesis("demo_palettisation.lm");
    let o = lm(&["check", demo.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("demo_palettisation.lm:30:5: error: PRENDRE is called by DEMO but defined in no object file or library"),
        "{err}"
    );
    assert!(
        err.contains("PRENDRE(PRISE,50.,90.);"),
        "the source line is shown: {err}"
    );
    assert!(
        err.contains("help: give `lm check` the file that defines PRENDRE"),
        "{err}"
    );

    let with = fixture("prendre_depose.lm");
    let o = lm(&["check", demo.to_str().unwrap(), with.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn check_links_in_json_too() {
    let demo = thesis("demo_palettisation.lm");
    let o = lm(&["check", "--format", "json", demo.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v[0]["line"], 30);
    assert_eq!(v[0]["column"], 5);
}

#[test]
fn a_unit_file_without_programme_is_checked_not_linked() {
    let with = fixture("prendre_depose.lm");
    let o = lm(&["check", with.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn state_variables_pass_as_etat_arguments() {
    let f = fixture("etat_state_variables.lm");
    let o = lm(&["check", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = lm(&["run", f.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("internal"), "{err}");
    // AXE(1,1) of a robot at rest stays; TEMPS, re-read after a loop, grows.
    assert_eq!(text(&o.stdout), "same\ngrows\nTRSF(0.,0.,0.,0.,0.,0.)\n");
}

#[test]
fn version_and_a_missing_file_without_an_empty_snippet() {
    let o = lm(&["--version"]);
    assert!(o.status.success());
    assert!(text(&o.stdout).starts_with("lm "));
    for cmd in ["check", "run"] {
        let o = lm(&[cmd, "/nonexistent/x.lm"]);
        assert_eq!(o.status.code(), Some(1));
        let err = text(&o.stderr);
        assert!(
            err.starts_with("/nonexistent/x.lm:1:1: error: cannot read /nonexistent/x.lm:"),
            "{cmd}: {err}"
        );
        assert!(!err.contains('│'), "{cmd}: no empty source snippet: {err}");
    }
}

#[test]
fn every_option_of_lm_run_has_a_help_line() {
    let o = lm(&["run", "--help"]);
    assert!(o.status.success());
    let help = text(&o.stdout);
    let options: Vec<&str> = help
        .lines()
        .map(str::trim_start)
        .filter(|l| l.starts_with("--") || l.starts_with("-h"))
        .collect();
    assert!(options.len() >= 16, "{help}");
    for l in options {
        // `--name <VALUE>   text`: something after the option's own words
        let words: Vec<&str> = l.split_whitespace().collect();
        let described = words.iter().skip(1).any(|w| !w.starts_with('<'));
        assert!(described, "no help text: {l}");
    }
}

/// Every form of ETAT argument the checks accept compiles: a
/// parameterless state variable, one with a robot, a joint, a frame.
#[test]
fn every_etat_argument_the_checks_accept_compiles() {
    let dir = std::env::temp_dir().join(format!("lm-etat-forms-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for arg in [
        "SUIVRE(TEMPS)",
        "SUIVRE(FZ)",
        "SUIVRE(FX(1))",
        "SUIVRE(AXE(1))",
        "SUIVRE(AXE(1, 2))",
        "SUIVRET(STATION)",
        "SUIVRET(ROBOT(1))",
        "SUIVRET(VISION(1))",
        "SUIVRET(VISION(1, 2))",
        "SUIVRE(X)",
    ] {
        let src = dir.join("etat.lm");
        std::fs::write(
            &src,
            format!(
                "PROGRAMME E;\nREEL X;\nPROCEDURE SUIVRE(ETAT REEL F);\nDEBUT ECRIRE F; FIN;\n\
                 PROCEDURE SUIVRET(ETAT REPERE F);\nDEBUT ECRIRE F; FIN;\nDEBUT\n{arg};\nFIN;\n"
            ),
        )
        .unwrap();
        let out = dir.join("etat.lmo");
        let o = lm(&[
            "compile",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{arg}: {}", text(&o.stderr));
    }
}

/// No message a user can reach says "internal": the string literals of
/// the libraries and binaries are read for it (comments may say it).
#[test]
fn no_message_says_internal() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut stack = vec![
        root.join("runtime/src"),
        root.join("lm-geo/src"),
        root.join("planner/src"),
    ];
    let mut read = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                read += 1;
                let src = std::fs::read_to_string(&p).unwrap();
                for (n, line) in src.lines().enumerate() {
                    let code = line.split("//").next().unwrap_or("");
                    // a string literal holding the word
                    let quoted = code.split('"').skip(1).step_by(2);
                    for s in quoted {
                        assert!(
                            !s.to_lowercase().contains("internal"),
                            "{}:{}: {line}",
                            p.display(),
                            n + 1
                        );
                    }
                }
            }
        }
    }
    assert!(read > 50, "read only {read} files");
}
