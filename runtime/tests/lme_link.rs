//! Separate compilation: object files, a library and the linker through
//! the `lm` command line, link errors, and refusal of damaged files.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lm-link-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    for e in fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/link")).unwrap() {
        let p = e.unwrap().path();
        fs::copy(&p, d.join(p.file_name().unwrap())).unwrap();
    }
    d
}

fn lm(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lm"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let o = lm(dir, args);
    assert!(
        o.status.success(),
        "lm {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails(dir: &Path, args: &[&str]) -> String {
    let o = lm(dir, args);
    assert_eq!(o.status.code(), Some(1), "lm {args:?}: {o:?}");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn build(dir: &Path) {
    ok(dir, &["compile", "principal.lm", "-o", "principal.lmo"]);
    ok(dir, &["compile", "ajouter.lm", "-o", "ajouter.lmo"]);
    ok(dir, &["compile", "carre.lm", "-o", "carre.lmo"]);
    ok(dir, &["lib", "add", "outils.lml", "carre.lmo"]);
    ok(
        dir,
        &[
            "link",
            "principal.lmo",
            "ajouter.lmo",
            "outils.lml",
            "-o",
            "prog.lmx",
        ],
    );
}

#[test]
fn three_files_with_ext_globals_and_a_library_link_and_run() {
    let d = scratch("three");
    build(&d);
    assert_eq!(ok(&d, &["run", "prog.lmx"]), "total 10 carre 36.\n");
    // The linker takes from a library only what the program needs.
    let listing = ok(&d, &["dis", "prog.lmx"]);
    assert!(
        listing.contains("FONCTION CARRE(VAL REEL): REEL"),
        "{listing}"
    );
    assert!(!listing.contains("INUTILE"), "{listing}");
    assert!(
        listing.contains("ECRIRE \"total \""),
        "source lines in the listing:\n{listing}"
    );
    // The same sources compiled and linked on the fly.
    assert_eq!(
        ok(&d, &["run", "principal.lm", "ajouter.lm", "carre.lm"]),
        "total 10 carre 36.\n"
    );
    // Adding the same object again replaces it.
    ok(&d, &["lib", "add", "outils.lml", "carre.lmo"]);
    let lib = ok(&d, &["dis", "outils.lml"]);
    assert_eq!(lib.matches("FONCTION CARRE").count(), 1, "{lib}");
}

#[test]
fn link_errors_name_the_reference() {
    let d = scratch("errors");
    build(&d);
    let e = fails(&d, &["link", "principal.lmo", "-o", "x.lmx"]);
    assert!(
        e.contains("AJOUTER is called by PRINCIPAL but defined in no object file or library"),
        "{e}"
    );
    assert!(e.starts_with("principal.lm:11:1: error:"), "{e}");
    ok(&d, &["compile", "ajouter_faux.lm", "-o", "faux.lmo"]);
    let e = fails(
        &d,
        &[
            "link",
            "principal.lmo",
            "faux.lmo",
            "outils.lml",
            "-o",
            "x.lmx",
        ],
    );
    assert!(
        e.contains("declares EXT REEL TOTAL; the PROGRAMME declares it ENTIER"),
        "{e}"
    );
    ok(&d, &["compile", "principal_faux.lm", "-o", "pf.lmo"]);
    let e = fails(&d, &["link", "pf.lmo", "ajouter.lmo", "-o", "x.lmx"]);
    assert!(
        e.contains("PRINCIPAL calls PROCEDURE AJOUTER(VAL ENTIER) as PROCEDURE AJOUTER(VAL REEL)"),
        "{e}"
    );
    let e = fails(&d, &["link", "principal.lmo", "pf.lmo", "-o", "x.lmx"]);
    assert!(e.contains("PRINCIPAL is defined twice"), "{e}");
}

#[test]
fn lme_exemple_compiles_as_two_units_links_and_stops_at_e1() {
    let d = scratch("exemple");
    fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/thesis-programs/lme_exemple.lm"),
        d.join("lme_exemple.lm"),
    )
    .or_else(|_| {
        fs::copy(
            "/work/shared/thesis-programs/lme_exemple.lm",
            d.join("lme_exemple.lm"),
        )
    })
    .unwrap();
    ok(&d, &["compile", "lme_exemple.lm", "-o", "ex.lmo"]);
    let listing = ok(&d, &["dis", "ex.lmo"]);
    assert!(
        listing.contains("PROCEDURE PROC(VAL TABLEAU ENTIER)"),
        "{listing}"
    );
    assert!(listing.contains("PROGRAMME MAIN"), "{listing}");
    ok(&d, &["link", "ex.lmo", "-o", "ex.lmx"]);
    let e = fails(&d, &["run", "ex.lmx"]);
    assert!(
        e.starts_with("lme_exemple.lm:9:1: error: E1 is read before it is given a value"),
        "{e}"
    );
}

/// Truncations, flipped bytes, another version and another kind of file
/// are refused with a message by every command that loads LM-E.
#[test]
fn damaged_files_are_refused() {
    let d = scratch("damaged");
    build(&d);
    for (file, cmds) in [
        ("principal.lmo", vec!["link", "dis"]),
        ("prog.lmx", vec!["run", "dis"]),
        ("outils.lml", vec!["link", "dis"]),
    ] {
        let good = fs::read(d.join(file)).unwrap();
        let mut variants: Vec<(String, Vec<u8>)> = vec![
            ("empty".into(), vec![]),
            ("header".into(), good[..10].to_vec()),
            ("half".into(), good[..good.len() / 2].to_vec()),
            ("less one".into(), good[..good.len() - 1].to_vec()),
        ];
        let mut v = good.clone();
        v[4] = 7;
        variants.push(("version".into(), v));
        let mut f = good.clone();
        let mid = f.len() / 2;
        f[mid] ^= 0x55;
        variants.push(("flipped".into(), f));
        let mut m = good.clone();
        m[0] = b'X';
        variants.push(("magic".into(), m));
        let mut extra = good.clone();
        extra.push(0);
        variants.push(("trailing".into(), extra));
        for (what, bytes) in variants {
            let ext = Path::new(file).extension().unwrap().to_str().unwrap();
            let bad = format!("bad.{ext}");
            fs::write(d.join(&bad), &bytes).unwrap();
            for cmd in &cmds {
                let args: Vec<&str> = match *cmd {
                    "link" => vec!["link", &bad, "-o", "out.lmx"],
                    "run" => vec!["run", &bad],
                    _ => vec!["dis", &bad],
                };
                let e = fails(&d, &args);
                assert!(e.contains("error:"), "{file} {what} {cmd}: {e}");
                assert!(!e.contains("panicked"), "{file} {what} {cmd}: {e}");
            }
        }
    }
    let e = fails(&d, &["run", "principal.lmo"]);
    assert!(e.contains("error"), "{e}");
    let v = {
        let mut v = fs::read(d.join("prog.lmx")).unwrap();
        v[4] = 9;
        fs::write(d.join("v9.lmx"), &v).unwrap();
        fails(&d, &["run", "v9.lmx"])
    };
    assert!(
        v.contains(&format!(
            "format version 9; this lm reads version {}",
            lm::lme::codec::VERSION
        )),
        "{v}"
    );
}

/// A DEPLACER's typed descriptor: what codegen records, that it survives
/// the object file, and that the loader refuses a slot past the operands.
#[test]
fn motion_descriptors_are_typed_round_trip_and_are_checked_at_load() {
    use lm::lme::codec::{read_object, write_object};
    use lm::lme::motion::{Mode, Motion, Statement};
    let src = "PROGRAMME D;\nREEL C;\nDEBUT\nC := 0.5;\n\
               DEPLACER IMMEDIAT ROBOT(1) DE TRANSLAT(VZ, 10.) EN CARTESIEN \
               AVEC VITESSE = C JUSQUA FAUX AVEC FREQUENCE = 50;\n\
               DEPLACER AXE 2 A 0.3, AXE 3 DE 0.1 DU ROBOT 1 SANS ATTENTE;\nFIN;\n";
    let c = lm::frontend::compile_sources(
        &[("d.lm".to_string(), src.to_string())],
        lm::frontend::Depth::Check,
        &lm::check::CheckOptions::default(),
        &mut lm::frontend::FsLoader,
    );
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .unwrap();
    let unit = &objects[0].units[0];
    let [line, axes] = &unit.motions[..] else {
        panic!("{:?}", unit.motions)
    };
    assert_eq!(
        line.kind,
        Statement::Move(Motion::Frame {
            relative: true,
            mode: Mode::Cartesian
        })
    );
    assert!(line.immediate && !line.no_wait);
    assert_eq!(
        (line.speed, line.frequency, line.until),
        (Some(0), Some(1), Some(0))
    );
    assert_eq!(line.pops, [2, 0, 1, 1]);
    assert_eq!(
        line.to_string(),
        "DEPLACER IMMEDIAT DE CARTESIEN VITESSE JUSQUA FREQUENCE"
    );
    // joint k's number in slot 2k, its value in 2k + 1, then the robot
    assert_eq!(
        axes.kind,
        Statement::Move(Motion::Axes {
            relative: vec![false, true],
            robot: Some(4)
        })
    );
    assert!(axes.no_wait && axes.until.is_none());
    assert_eq!(axes.to_string(), "DEPLACER AXE A DE SANS ATTENTE");

    let bytes = write_object(&objects[0]);
    assert_eq!(read_object(&bytes).unwrap(), objects[0]);
    let mut bad = objects[0].clone();
    bad.units[0].motions[0].speed = Some(7);
    let e = read_object(&write_object(&bad)).unwrap_err().to_string();
    assert!(
        e.contains("operand slot 7") && e.contains("past its 2 scalars"),
        "{e}"
    );
    let mut bad = objects[0].clone();
    bad.units[0].motions[0].until = Some(3);
    let e = read_object(&write_object(&bad)).unwrap_err().to_string();
    assert!(e.contains("condition 3") && e.contains("1 blocks"), "{e}");
}
