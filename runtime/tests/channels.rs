//! ESVOIE channels (lm.md §6, cell.md, thesis ch. 2 §4.3): the cell's
//! scripted channels read and written by `ECRIRE/LIRE … SUR VOIE` and the
//! SIGN_ functions, their names ENTIER constants of the program; a channel
//! served by another process through pipes; unknown channels, wrong types
//! and a closed peer as runtime errors at their line.

#[path = "support/run.rs"]
mod run;
use run::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    root().join("runtime/tests/data/channels")
}

fn cell() -> String {
    data().join("cell.toml").display().to_string()
}

/// `src` as main.lm in a fresh folder, run on `cell_path`.
fn run_in(src: &str, cell_path: &str) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("main.lm");
    std::fs::write(&f, src).unwrap();
    run_file(&f, &["--cell", cell_path])
}

#[test]
fn a_program_reads_and_writes_the_scripted_channels() {
    let r = run_file(&data().join("main.lm"), &["--cell", &cell()]);
    assert!(r.ok, "{}", r.stderr);
    // VERROU_1 is channel 12 (an ENTIER constant), false until 2.5 s, then
    // true; MESURE has no value before 1 s, 2.5 then 3.25 from 2 s; a
    // written value holds until the script's next entry; an ENTIER written
    // to a REEL channel is a REEL, one read into a REEL variable too
    assert_eq!(
        r.stdout,
        "VERROU_1 = 12 : FAUX\n\
         lu FAUX\n\
         mesure 2.5\n\
         verrou a 2.5 s : VRAI, mesure 3.25\n\
         verrou ecrit : FAUX\n\
         compte 7 x 7. mesure 8.\n\
         point VECT(1.,2.,3.)\n\
         pose TRSF(400.,0.,300.,0.,0.,3.141593)\n"
    );
}

#[test]
fn channel_names_are_constants_only_in_their_cell() {
    let lm = env!("CARGO_BIN_EXE_lm");
    let main = data().join("main.lm");
    let without = Command::new(lm).arg("check").arg(&main).output().unwrap();
    assert!(!without.status.success());
    let e = String::from_utf8_lossy(&without.stderr);
    assert!(e.contains("main.lm:7:") && e.contains("VERROU_1"), "{e}");
    let with = Command::new(lm)
        .arg("check")
        .arg(&main)
        .arg("--cell")
        .arg(cell())
        .output()
        .unwrap();
    assert!(
        with.status.success(),
        "{}",
        String::from_utf8_lossy(&with.stderr)
    );
}

#[test]
fn lm_compile_takes_the_cell_whose_channel_names_the_program_uses() {
    // compiled apart, linked, then run: the object file holds the numbers
    let lm = env!("CARGO_BIN_EXE_lm");
    let dir = tempfile::tempdir().unwrap();
    let (obj, exe) = (dir.path().join("m.lmo"), dir.path().join("m.lmx"));
    let main = data().join("main.lm");
    let compile = |cell: Option<&str>| {
        let mut c = Command::new(lm);
        c.arg("compile").arg(&main).arg("-o").arg(&obj);
        if let Some(cell) = cell {
            c.arg("--cell").arg(cell);
        }
        c.output().unwrap()
    };
    let without = compile(None);
    assert!(!without.status.success());
    assert!(String::from_utf8_lossy(&without.stderr).contains("`VERROU_1` is not declared"));
    let with = compile(Some(&cell()));
    assert!(
        with.status.success(),
        "{}",
        String::from_utf8_lossy(&with.stderr)
    );
    let link = Command::new(lm)
        .arg("link")
        .arg(&obj)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap();
    assert!(
        link.status.success(),
        "{}",
        String::from_utf8_lossy(&link.stderr)
    );
    let linked = run_file(&exe, &["--cell", &cell()]);
    let source = run_file(&main, &["--cell", &cell()]);
    assert!(linked.ok, "{}", linked.stderr);
    assert_eq!(linked.stdout, source.stdout);
    // a cell that does not load is the cell's error, status 1
    let bad = compile(Some("no/such/cell.toml"));
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no/such/cell.toml"));
}

#[test]
fn unknown_channels_wrong_types_and_missing_values_are_errors_at_their_line() {
    let cases = [
        (
            "ECRIRE SIGN_BOO(99);",
            "there is no channel 99 in the cell (its channels: 12 VERROU_1, 13 COMPTE, 14 POINT, 15 POSE, 16 MESURE)",
        ),
        (
            "ECRIRE SIGN_ENT(VERROU_1);",
            "channel 12 (VERROU_1) carries BOOLEEN values: an ENTIER cannot be read from it",
        ),
        (
            "ECRIRE 2.5 SUR VOIE VERROU_1;",
            "channel 12 (VERROU_1) carries BOOLEEN values: a REEL cannot be written to it",
        ),
        (
            "ECRIRE 2 SUR VOIE VERROU_1;",
            "channel 12 (VERROU_1) carries BOOLEEN values: the ENTIER 2 (only 0 or 1) cannot be written to it",
        ),
        (
            "ECRIRE SIGN_ENT(2048 + 2);",
            "channel 2050 (FZ of robot 1) carries REEL values: an ENTIER cannot be read from it",
        ),
        (
            "ECRIRE SIGN_REE(MESURE);",
            "channel 16 (MESURE) has no value at t = 0.000 s: its script starts at 1.000 s",
        ),
    ];
    for (stmt, msg) in cases {
        let r = run_in(
            &format!("PROGRAMME E;\nDEBUT\nECRIRE \"a\";\n{stmt}\nFIN;\n"),
            &cell(),
        );
        assert!(!r.ok, "{stmt}");
        assert_eq!(r.stdout, "a\n", "{stmt}");
        assert!(
            r.stderr.contains(&format!("main.lm:4:1: error: {msg}")),
            "{stmt}: {}",
            r.stderr
        );
        assert_eq!(r.report["status"], "error");
    }
}

#[test]
fn values_and_channels_are_taken_in_pairs() {
    let r = run_in(
        "PROGRAMME E;\nENTIER I, J;\nDEBUT\nECRIRE 1, 2 SUR VOIE COMPTE, MESURE, POINT;\n\
         LIRE I SUR VOIE COMPTE, MESURE;\nLIRE I, J SUR VOIE COMPTE;\nFIN;\n",
        &cell(),
    );
    assert!(!r.ok);
    assert!(
        r.stderr.contains(
            "main.lm:4:1: error: ECRIRE of 2 values SUR VOIE 3 channels: they are taken in pairs"
        ),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("main.lm:5:1: error: LIRE of 1 variables SUR VOIE 2 channels"),
        "{}",
        r.stderr
    );
    assert_eq!(r.stderr.matches(": error:").count(), 2, "{}", r.stderr);
}

/// A device process: COMPTEUR (20, integer) counts its reads, LAMPE (21,
/// boolean) keeps what is written to it, POSITION (23, real) answers the
/// executive time it is asked at, and a write to FIN_DEV (22) makes it
/// exit without answering.
const DEVICE: &str = "#!/bin/sh\n\
n=0\nlampe=false\n\
while read op ch t v; do\n\
  case \"$op $ch\" in\n\
    \"R 20\") n=$((n+1)); echo $n ;;\n\
    \"W 21\") lampe=$v; echo ok ;;\n\
    \"R 21\") echo $lampe ;;\n\
    \"R 23\") echo $t ;;\n\
    \"W 22\") exit 0 ;;\n\
    *) echo \"error no such request: $op $ch\" ;;\n\
  esac\n\
done\n";

/// The default cell with four channels served by `device` (its path
/// relative to the cell's folder).
fn device_cell(dir: &Path) -> String {
    let root = root();
    let default = std::fs::read_to_string(root.join("models/cells/default.toml")).unwrap();
    let models = root.join("models").display().to_string();
    let mut cell = default.replace("\"../", &format!("\"{models}/"));
    for (n, name, kind) in [
        (20, "COMPTEUR", "integer"),
        (21, "LAMPE", "boolean"),
        (22, "FIN_DEV", "integer"),
        (23, "POSITION", "real"),
    ] {
        cell.push_str(&format!(
            "\n[[channel]]\nnumber = {n}\nname = \"{name}\"\nkind = \"{kind}\"\ncommand = [\"./device.sh\"]\n"
        ));
    }
    let script = dir.join("device.sh");
    std::fs::write(&script, DEVICE).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let p = dir.join("cell.toml");
    std::fs::write(&p, cell).unwrap();
    p.display().to_string()
}

#[test]
fn a_channel_served_by_another_process_reads_and_writes_through_its_pipes() {
    let dir = tempfile::tempdir().unwrap();
    let cell = device_cell(dir.path());
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME D;\nENTIER I;\nBOOLEEN B;\nDEBUT\n\
         ECRIRE SIGN_ENT(COMPTEUR), \" \", SIGN_ENT(COMPTEUR);\n\
         LIRE I SUR VOIE COMPTEUR;\nECRIRE \"i \", I;\n\
         ECRIRE VRAI SUR VOIE LAMPE;\nLIRE B SUR VOIE LAMPE;\nECRIRE \"lampe \", B;\n\
         PAUSE TEMPS > 0.25 -> ECRIRE \"t \", SIGN_REE(POSITION) > 0.25; FINPAUSE;\n\
         ECRIRE 1 SUR VOIE FIN_DEV;\n\
         ECRIRE \"jamais\";\nFIN;\n",
    )
    .unwrap();
    let r = run_file(&main, &["--cell", &cell]);
    assert!(!r.ok);
    assert_eq!(r.stdout, "1 2\ni 3\nlampe VRAI\nt VRAI\n", "{}", r.stderr);
    // the peer went away: a runtime error at the write's line
    assert!(
        r.stderr
            .contains("main.lm:12:1: error: channel 22 (FIN_DEV): the device process")
            && r.stderr.contains("closed its end"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_device_that_cannot_start_or_refuses_a_request_is_an_error_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let cell = device_cell(dir.path());
    // a request the device does not know: its `error …` answer
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME D;\nDEBUT\nECRIRE 3 SUR VOIE COMPTEUR;\nFIN;\n",
    )
    .unwrap();
    let r = run_file(&main, &["--cell", &cell]);
    assert!(!r.ok);
    assert!(
        r.stderr.contains(
            "main.lm:3:1: error: channel 20 (COMPTEUR): the device says: no such request: W 20"
        ),
        "{}",
        r.stderr
    );
    // the command must exist when the cell is loaded
    let text = std::fs::read_to_string(&cell)
        .unwrap()
        .replace("./device.sh", "./missing.sh");
    std::fs::write(&cell, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(&main)
        .arg("--cell")
        .arg(&cell)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("missing.sh") && e.contains("command"), "{e}");
}

fn press_turned() -> String {
    root()
        .join("runtime/tests/fixtures/sensors/press_turned.toml")
        .display()
        .to_string()
}

#[test]
fn the_force_channels_read_the_force_sensor() {
    // lm.md §6: FX..MZ of robot 1 are channels 2048..2053. The press of
    // fixtures/sensors/press_turned.toml goes 1 mm into its plate (half its
    // face, 50 N/mm, noise-free) under a condition on channel 2048, which
    // guards the motion as FX does (the contact is expected); by hand, in
    // ROBOT(1)'s axes (its x the flange's −z): F = (−50, 0, 0) N, M = (0,
    // −1250, 0) N·mm about its origin, at the pressed half's centre
    let src = "PROGRAMME VOIES;\nREEL A, B;\nDEBUT\n\
               DEPLACER AXE 1 A 281. JUSQUA SIGN_REE(2048) < -1.E6;\n\
               LIRE A SUR VOIE 2048;\n\
               LIRE B SUR VOIE 2052;\n\
               ECRIRE A, \" \", SIGN_REE(2049), \" \", SIGN_REE(2050);\n\
               ECRIRE SIGN_REE(2051), \" \", B, \" \", SIGN_REE(2053);\n\
               ECRIRE SIGN_REE(2048) = FX(1), \" \", SIGN_REE(2052) = MY(1);\nFIN;\n";
    let r = run_in(src, &press_turned());
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "-50. 0. 0.\n0. -1250. 0.\nVRAI VRAI\n");
    assert_eq!(r.report["collisions"].as_array().unwrap().len(), 0);

    // a guarded approach stopped by the channel where FX would stop it: at
    // 10 mm/s, seen at the first 20 ms sample past 0.4 mm (−20 N), braked
    // 0.05 mm more
    let src = "PROGRAMME GUIDE;\nDEBUT\n\
               DEPLACER AXE 1 A 270.;\n\
               DEPLACER AXE 1 A 285. AVEC VITESSE = 0.05 JUSQUA SIGN_REE(2048) < -20.;\n\
               ECRIRE \"fx=\", FX(1), \" q=\", AXE(1);\nFIN;\n";
    let r = run_in(src, &press_turned());
    assert!(r.ok, "{}", r.stderr);
    let word = |k: &str| -> f64 {
        r.stdout
            .split_whitespace()
            .find_map(|w| w.strip_prefix(k))
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("{k} in {}", r.stdout))
    };
    let (fx, q) = (word("fx="), word("q="));
    assert!(
        (-20.0 - 50.0 * (0.2 + 0.05) - 1e-6..-20.0).contains(&fx),
        "{}",
        r.stdout
    );
    assert!((q - (280.0 - fx / 50.0)).abs() < 1e-6, "{}", r.stdout);
    assert_eq!(r.motions()[1]["stopped_by"], 4, "{}", r.report);
}

#[test]
fn the_force_channels_are_read_only_reels_of_the_cells_robots() {
    let cases = [
        (
            "ECRIRE 1. SUR VOIE 2050;",
            "channel 2050 is FZ of robot 1: a force sensor's channel is only read, not written",
        ),
        (
            "ECRIRE SIGN_ENT(2048);",
            "channel 2048 (FX of robot 1) carries REEL values: an ENTIER cannot be read from it",
        ),
        (
            "ECRIRE SIGN_VEC(2053);",
            "channel 2053 (MZ of robot 1) carries REEL values: a VECTEUR cannot be read from it",
        ),
        // robot 2's FX (2048 + 128) in a cell of one robot; 2054 is no
        // component
        (
            "ECRIRE SIGN_REE(2176);",
            "there is no channel 2176 in the cell (it has none)",
        ),
        (
            "ECRIRE SIGN_REE(2054);",
            "there is no channel 2054 in the cell (it has none)",
        ),
    ];
    for (stmt, want) in cases {
        let src = format!("PROGRAMME P;\nDEBUT\n{stmt}\nFIN;\n");
        let r = run_in(&src, &press_turned());
        assert!(!r.ok, "{stmt}: {}", r.stdout);
        let first = r.stderr.lines().next().unwrap_or("");
        assert!(
            first.contains("main.lm:3:") && first.contains(want),
            "{stmt}: {}",
            r.stderr
        );
    }
}
