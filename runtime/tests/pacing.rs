//! `lm run --realtime [--speed K]` (cli.md, lm.md §9): the run paced to
//! the wall clock, K times faster than real time, with the trace and the
//! report of an unpaced run byte for byte. The one wall-clock test of the
//! suite: a run of 1.5 s of executive time, measured against the same run
//! unpaced (the process's own start and the cell's loading are not paced),
//! with a tolerance and retries for a loaded machine.

#[path = "support/run.rs"]
mod run;

use std::process::Command;
use std::time::Instant;

/// One motion of 1.5 s.
const PROGRAM: &str =
    "PROGRAMME RYTHME;\nDEBUT\nDEPLACER AXE 1 DE 0.5 AVEC DUREE = 1.5;\nECRIRE TEMPS;\nFIN;\n";

/// A run's stdout, trace and report.
type Bytes = (Vec<u8>, Vec<u8>, Vec<u8>);

/// A run's wall time [s] and bytes.
fn timed(main: &std::path::Path, extra: &[&str]) -> (f64, Bytes) {
    let t = Instant::now();
    let bytes = run::run_bytes(main, extra);
    (t.elapsed().as_secs_f64(), bytes)
}

#[test]
fn speed_2_halves_the_wall_time_of_a_realtime_run_and_changes_no_byte() {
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
        assert!(
            r >= 1.45,
            "a --realtime run of 1.5 s took {r:.3} s more than unpaced"
        );
        let ratio = r / f;
        if (1.8..=2.2).contains(&ratio) {
            return;
        }
        seen.push(format!(
            "realtime {r:.3} s, speed 2 {f:.3} s (ratio {ratio:.3})"
        ));
    }
    panic!("--speed 2 did not halve the wall time within 10 %: {seen:?}");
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
