//! `DEPLACER … EN EVITANT` run by `lm run` on the default cell (a PUMA over
//! a table): a goal with nothing in the way keeps the margin (the report's
//! motion clearance), the same seed gives the same trace bytes, and a goal
//! inside the table is an error naming the finger and the table.

#[path = "support/run.rs"]
mod run;
use run::{run_file, Run};

fn run(src: &str, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    run_file(&main, extra)
}

/// Down towards the table (fingers 174 mm above it), then 150 mm sideways
/// and 100 mm back along the tool axis EN EVITANT with a margin of 30 mm.
const SIDEWAYS: &str = "PROGRAMME EVITE;
DEBUT
DEPLACER AXE 2 DE -0.7;
DEPLACER ROBOT(1) DE TRSF(150., 0., -100., 0., 0., 0.) EN EVITANT AVEC MARGE = 30.;
FIN;
";

#[test]
fn an_avoiding_move_keeps_its_margin() {
    let o = run(SIDEWAYS, &[]);
    assert!(o.ok, "{}", o.stderr);
    let m = o.report["motions"].as_array().unwrap();
    assert_eq!(m.len(), 2, "{m:?}");
    let c = m[1]["clearance_mm"].as_f64().unwrap();
    assert!(c >= 30.0 - 0.01, "clearance {c}");
    assert!(c < 174.0, "the move goes down towards the table: {c}");
}

#[test]
fn the_same_seed_gives_the_same_trace() {
    let a = run(SIDEWAYS, &[]);
    let b = run(SIDEWAYS, &[]);
    assert!(a.ok && b.ok);
    let bits = |r: &Run| -> Vec<u64> { r.rows.iter().flatten().map(|x| x.to_bits()).collect() };
    assert!(!a.rows.is_empty());
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn a_goal_inside_the_table_is_an_error_naming_it() {
    let src = "PROGRAMME PLONGE;
DEBUT
DEPLACER AXE 2 DE -0.7;
DEPLACER ROBOT(1) A TRSF(523.312066, -150.05, -20., 3.141593, 0.870793, 3.141593) EN EVITANT;
FIN;
";
    let o = run(src, &[]);
    assert!(!o.ok);
    let first = o.stderr.lines().next().unwrap();
    assert!(first.contains(":4:1: error:"), "{first}");
    assert!(first.contains("goal") && first.contains("table"), "{first}");
}
