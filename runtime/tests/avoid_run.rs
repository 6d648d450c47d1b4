//! `DEPLACER … EN EVITANT` run by `lm run` on the default cell (a PUMA over
//! a table): a goal with nothing in the way keeps the margin (the report's
//! motion clearance), the same seed gives the same trace bytes, and a goal
//! inside the table is an error naming the finger and the table. Then, for
//! the arm and for the gantry of models/gantry, scenes from nothing in the
//! way to a narrow passage: the motion the executive ran (its trace's
//! samples) keeps the margin at every sample and between samples, measured
//! here in the cell's own world (each step cut in 20, and the planner's
//! continuous check of the straight joint steps).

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

/// The cell file `name` of tests/fixtures/avoid.
fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/avoid/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `src` run on `cell`; the EN EVITANT motion at `line` (its samples with
/// the one before it) keeps `margin` at every sample, at 19 points between
/// each two, and by the planner's continuous check of each step. Returns
/// the smallest clearance measured.
fn keeps_margin(src: &str, cell: &str, line: u32, margin: f64) -> f64 {
    use lm::cell::{Cell, CellOptions};
    use lm::collision::{check_path, PlanConfig};
    let o = run(src, &["--cell", cell]);
    assert!(o.ok, "{}", o.stderr);
    assert_eq!(o.report["collisions"].as_array().unwrap().len(), 0);
    let (lc, q1) = (o.col("line"), o.col("q1"));
    let n = o
        .header
        .iter()
        .filter(|h| h.starts_with("q") && !h.starts_with("qd"))
        .count();
    let first = o
        .rows
        .iter()
        .position(|r| r[lc] == line as f64)
        .expect("the motion's samples");
    let samples: Vec<Vec<f64>> = o.rows[first.saturating_sub(1)..]
        .iter()
        .take_while(|r| r[lc] == line as f64 || std::ptr::eq(*r, &o.rows[first.saturating_sub(1)]))
        .map(|r| r[q1..q1 + n].to_vec())
        .collect();
    assert!(samples.len() > 10, "{} samples", samples.len());
    let cell = Cell::load(std::path::Path::new(cell), &CellOptions::default()).unwrap();
    let mut world = lm::executive::contacts::Contacts::for_cell(&cell).world;
    let mut least = f64::INFINITY;
    for w in samples.windows(2) {
        for k in 0..20 {
            let s = k as f64 / 20.0;
            let q: Vec<f64> = (0..n).map(|j| w[0][j] + s * (w[1][j] - w[0][j])).collect();
            world.place(0, &q);
            if let Some(c) = world.clearance(0, 1e9) {
                least = least.min(c.distance);
            }
        }
    }
    // the trace prints the joints rounded: a hair under the run's margin
    assert!(least >= margin - 0.02, "clearance {least} < {margin}");
    let check = PlanConfig {
        margin: margin - 0.02,
        ..PlanConfig::default()
    };
    let refs = samples.iter().map(|q| q.as_slice());
    assert_eq!(check_path(&world, 0, refs, &check), None);
    least
}

/// From one side of the wall across the table to the other (60 mm above
/// the table), margin 10 mm.
const ARM_ACROSS: &str = "PROGRAMME MUR;
DEBUT
DEPLACER ROBOT(1) A TRSF(523.3, -150., 60., 3.141593, 0.870793, 3.141593);
DEPLACER ROBOT(1) A TRSF(523.3, 150., 60., 3.141593, 0.870793, 3.141593) EN EVITANT AVEC MARGE = 10.;
FIN;
";

#[test]
fn the_arm_keeps_its_margin_from_nothing_in_the_way_to_a_window() {
    let cell = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/cells/default.toml");
    // nothing but the table: the direct move
    let free = keeps_margin(SIDEWAYS, cell, 4, 30.0);
    let wall = keeps_margin(ARM_ACROSS, &fixture("wall.toml"), 4, 10.0);
    // the window between the wall and the lintel, 150 mm high
    let window = keeps_margin(ARM_ACROSS, &fixture("window.toml"), 4, 10.0);
    assert!(
        free < 174.0 && wall < 60.0 && window < 60.0,
        "{free} {wall} {window}"
    );
}

/// The gantry from one side of x = 650 to the other, the flange frame
/// 150 mm above the floor (its cylinder 40 mm lower), margin 10 mm (the
/// default).
const GANTRY_ACROSS: &str = "PROGRAMME PORTIQUE;
DEBUT
  DEPLACER ROBOT(1) A TRSF(400., 100., 150., 0., 0., PI);
  DEPLACER ROBOT(1) A TRSF(1000., 100., 150., 0., 0., PI) EN EVITANT;
  ECRIRE ROBOT(1);
FIN;
";

#[test]
fn the_gantry_keeps_its_margin_from_nothing_in_the_way_to_a_slot() {
    keeps_margin(GANTRY_ACROSS, &fixture("gantry_free.toml"), 4, 10.0);
    // over the wall 250 mm high: the flange's bottom 10 mm above it at least
    keeps_margin(GANTRY_ACROSS, &fixture("gantry_wall.toml"), 4, 10.0);
    // through the slot 120 mm wide for a quill 80 mm wide
    let slot = keeps_margin(GANTRY_ACROSS, &fixture("gantry_slot.toml"), 4, 10.0);
    assert!(
        slot < 20.0 + 0.02,
        "the slot leaves 20 mm a side at most: {slot}"
    );
    let o = run(GANTRY_ACROSS, &["--cell", &fixture("gantry_slot.toml")]);
    assert_eq!(o.stdout.trim(), "TRSF(1000.,100.,150.,0.,0.,3.141593)");
}

#[test]
fn the_gantry_plans_the_same_path_with_the_same_seed_and_another_with_another() {
    let cell = fixture("gantry_slot.toml");
    let a = run(GANTRY_ACROSS, &["--cell", &cell]);
    let b = run(GANTRY_ACROSS, &["--cell", &cell]);
    let c = run(GANTRY_ACROSS, &["--cell", &cell, "--seed", "2"]);
    let bits = |r: &Run| -> Vec<u64> { r.rows.iter().flatten().map(|x| x.to_bits()).collect() };
    assert!(a.ok && b.ok && c.ok);
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c), "the seed draws the random joints");
}

#[test]
fn a_gantry_goal_inside_the_wall_names_the_statement_the_start_the_goal_and_the_wall() {
    let src = "PROGRAMME DANS_LE_MUR;
DEBUT
  DEPLACER ROBOT(1) A TRSF(400., 100., 150., 0., 0., PI);
  DEPLACER ROBOT(1) A TRSF(650., 100., 150., 0., 0., PI) EN EVITANT;
FIN;
";
    let o = run(src, &["--cell", &fixture("gantry_wall.toml")]);
    assert!(!o.ok);
    let first = o.stderr.lines().next().unwrap();
    assert!(
        first.contains(
            ":4:3: error: DEPLACER: EN EVITANT: no path found from [250.0000, 100.0000, 300.0000, "
        ),
        "{first}"
    );
    assert!(
        first.contains(" to [500.0000, 100.0000, 300.0000, "),
        "{first}"
    );
    assert!(
        first.contains("the goal is blocked: gantry/") && first.contains(" from wall"),
        "{first}"
    );
}
