//! `DEPLACER … EN EVITANT` run by `lm run` on the default cell (a PUMA over
//! a table): a goal with nothing in the way keeps the margin (the report's
//! motion clearance), the same seed gives the same trace bytes, and a goal
//! inside the table is an error naming the finger and the table.

#[path = "support/run.rs"]
mod run;
use run::{run_file, run_main as run, Run};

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

/// From one side of a wall across the table to the other, 60 mm above
/// the table top (the wall is 150 mm high), with a margin of 20 mm.
fn over_the_wall(mode: &str) -> String {
    format!(
        "PROGRAMME MUR;
DEBUT
DEPLACER ROBOT(1) A TRSF(523.3, -150., 60., 3.141593, 0.870793, 3.141593) {mode};
DEPLACER ROBOT(1) A TRSF(523.3, 150., 60., 3.141593, 0.870793, 3.141593) {mode};
FIN;
"
    )
}

fn wall_cell() -> String {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/avoid/wall.toml"
    )
    .to_string()
}

#[test]
fn a_free_move_through_the_wall_collides() {
    let o = run(&over_the_wall("EN LIBRE"), &["--cell", &wall_cell()]);
    assert!(!o.ok);
    assert!(
        o.stderr
            .lines()
            .next()
            .unwrap()
            .contains(":4:1: error: collision of puma/")
            && o.stderr.contains("with wall"),
        "{}",
        o.stderr
    );
}

#[test]
fn an_avoiding_move_passes_the_wall_with_its_margin() {
    let src = over_the_wall("EN EVITANT AVEC MARGE = 20.");
    let o = run(&src, &["--cell", &wall_cell()]);
    assert!(o.ok, "{}", o.stderr);
    let rep = &o.report;
    assert_eq!(rep["collisions"].as_array().unwrap().len(), 0);
    let m = rep["motions"].as_array().unwrap();
    assert_eq!(m.len(), 2);
    for m in m {
        let c = m["clearance_mm"].as_f64().unwrap();
        assert!(c >= 20.0 - 0.01, "clearance {c}: {m}");
    }
    // deterministic: the same trace bytes again
    let again = run(&src, &["--cell", &wall_cell()]);
    let bits = |r: &Run| -> Vec<u64> { r.rows.iter().flatten().map(|x| x.to_bits()).collect() };
    assert_eq!(bits(&o), bits(&again));
}

#[test]
fn the_transfert_example_carries_the_cube_over_the_wall_with_its_margin() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/transfert");
    let o = run_file(
        std::path::Path::new(&format!("{root}/main.lm")),
        &["--cell", &format!("{root}/cell.toml")],
    );
    assert!(o.ok, "{}", o.stderr);
    let m = o.report["motions"].as_array().unwrap();
    let over = m
        .iter()
        .find(|m| m["line"] == 18)
        .expect("the motion over the wall");
    let c = over["clearance_mm"].as_f64().unwrap();
    assert!(c >= 10.0 - 0.01, "clearance {c}");
    // the held cube is the robot's: its clearance is the motion's
    assert_eq!(over["clearance_bodies"][0], "cube");
    assert_eq!(o.report["collisions"].as_array().unwrap().len(), 0);
}
