//! `lm run --realtime [--speed K]` (cli.md, lm.md §9): the run paced to
//! the wall clock, K times faster than real time, and by the program's
//! `ECRIRE "DILATATION k" DANS SIMUL` (cell.md: k simulated seconds per
//! wall second from there on, times K), with the trace and the report of an
//! unpaced run byte for byte. The one wall-clock file of the suite: runs of
//! 1.5 s of executive time, measured against the same run unpaced (the
//! process's own start and the cell's loading are not paced), with a
//! tolerance and retries for a loaded machine.

#[path = "support/run.rs"]
mod run;

use std::process::Command;
use std::time::Instant;

/// One motion of 1.5 s.
const PROGRAM: &str =
    "PROGRAMME RYTHME;\nDEBUT\nDEPLACER AXE 1 DE 0.5 AVEC DUREE = 1.5;\nECRIRE TEMPS;\nFIN;\n";

/// A run's stdout, trace and report.
type Bytes = (Vec<u8>, Vec<u8>, Vec<u8>);

/// Held by each wall-clock test for its whole run: two of them at once
/// would measure each other's load (libtest runs tests in parallel).
static WALL_CLOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A run's wall time [s] and bytes.
fn timed(main: &std::path::Path, extra: &[&str]) -> (f64, Bytes) {
    let t = Instant::now();
    let bytes = run::run_bytes(main, extra);
    (t.elapsed().as_secs_f64(), bytes)
}

#[test]
fn speed_2_halves_the_wall_time_of_a_realtime_run_and_changes_no_byte() {
    let _alone = WALL_CLOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, PROGRAM).unwrap();
    let mut seen = Vec::new();
    for _ in 0..3 {
        let (plain, bytes) = timed(&main, &[]);
        let (real, real_bytes) = timed(&main, &["--realtime"]);
        let (fast, fast_bytes) = timed(&main, &["--realtime", "--speed", "2"]);
        assert!(real_bytes == bytes, "--realtime changed the run's bytes");
        assert!(fast_bytes == bytes, "--speed 2 changed the run's bytes");
        // the paced part of each run: what it took beyond the unpaced run
        let (r, f) = (real - plain, fast - plain);
        // a --realtime run of 1.5 s takes 1.5 s more than unpaced (a noisy
        // start of the unpaced run can make it look shorter: retried)
        let ratio = r / f;
        if r >= 1.45 && (1.8..=2.2).contains(&ratio) {
            return;
        }
        seen.push(format!(
            "realtime {r:.3} s, speed 2 {f:.3} s (ratio {ratio:.3})"
        ));
    }
    panic!("--speed 2 did not halve the wall time of a 1.5 s --realtime run within 10 %: {seen:?}");
}

#[test]
fn speed_needs_realtime_and_a_positive_number() {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, PROGRAM).unwrap();
    for args in [
        &["--speed", "2"][..],
        &["--realtime", "--speed", "0"],
        &["--realtime", "--speed=-1"],
        &["--realtime", "--speed", "inf"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_lm"))
            .arg("run")
            .arg(&main)
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--speed"),
            "{args:?}"
        );
    }
}

/// The motion of [`PROGRAM`] in two halves of 0.75 s, `DILATATION k` before
/// the second, or before both (`from_start`).
fn dilated(k: &str, from_start: bool) -> String {
    let d = format!("ECRIRE \"DILATATION {k}\" DANS SIMUL;\n");
    let (a, b) = if from_start {
        (d.as_str(), "")
    } else {
        ("", d.as_str())
    };
    format!(
        "PROGRAMME RYTHME;\nDEBUT\n{a}DEPLACER AXE 1 DE 0.25 AVEC DUREE = 0.75;\n{b}\
         DEPLACER AXE 1 DE 0.25 AVEC DUREE = 0.75;\nECRIRE TEMPS;\nFIN;\n"
    )
}

/// `DILATATION 2` from the start halves the wall time of a --realtime run;
/// `DILATATION 3` after its first 0.75 s makes it 0.75 + 0.25 s (1.5 times
/// shorter); neither changes a byte of the run, paced or not.
#[test]
fn dilatation_paces_a_realtime_run_from_where_it_is_written() {
    let _alone = WALL_CLOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (base, twice, later) = (
        dir.path().join("base.lm"),
        dir.path().join("twice.lm"),
        dir.path().join("later.lm"),
    );
    std::fs::write(&base, dilated("1", true)).unwrap();
    std::fs::write(&twice, dilated("2", true)).unwrap();
    std::fs::write(&later, dilated("3", false)).unwrap();
    let mut seen = Vec::new();
    for _ in 0..3 {
        let (plain, bytes) = timed(&base, &[]);
        let (real, real_bytes) = timed(&base, &["--realtime"]);
        let (plain2, bytes2) = timed(&twice, &[]);
        let (fast, fast_bytes) = timed(&twice, &["--realtime"]);
        let (plain3, bytes3) = timed(&later, &[]);
        let (mixed, mixed_bytes) = timed(&later, &["--realtime"]);
        assert!(real_bytes == bytes, "--realtime changed the run's bytes");
        assert!(fast_bytes == bytes2, "DILATATION changed the run's bytes");
        assert!(mixed_bytes == bytes3, "DILATATION changed the run's bytes");
        let (r, f, m) = (real - plain, fast - plain2, mixed - plain3);
        let (halved, third) = (r / f, r / m);
        if r >= 1.45 && (1.8..=2.2).contains(&halved) && (1.35..=1.65).contains(&third) {
            return;
        }
        seen.push(format!(
            "realtime {r:.3} s, DILATATION 2 {f:.3} s (ratio {halved:.3}), \
             DILATATION 3 after 0.75 s {m:.3} s (ratio {third:.3})"
        ));
    }
    panic!("DILATATION did not pace the run within 10 %: {seen:?}");
}
