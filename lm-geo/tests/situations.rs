//! Situations whose answers are known in closed form, each with an
//! under-constrained and a contradictory variant, through the whole of
//! lmgeo (models, situation, solver, diagnostics, generated LM).

use lm::math::{rot, translat, Iso3, Mat3, Rot3, Vec3, PI};
use lm_geo::{translate, ModelSource, Options, Translation};
use nalgebra as na;
use std::collections::HashMap;
use std::path::PathBuf;

/// Models served from memory.
struct Mem(HashMap<String, String>);

impl ModelSource for Mem {
    fn model(&mut self, spelling: &str) -> Option<(PathBuf, String)> {
        let key = spelling.to_lowercase();
        self.0
            .get(&key)
            .map(|t| (PathBuf::from(format!("{key}.geo")), t.clone()))
    }
    fn cell(&mut self) -> Result<(PathBuf, String), String> {
        Err("no cell in these tests".into())
    }
}

fn run(models: &[(&str, &str)], program: &str) -> Translation {
    let mut m = Mem(models
        .iter()
        .map(|(n, t)| (n.to_string(), t.to_string()))
        .collect());
    translate("t.lmg", program, &mut m, &Options::default())
}

fn messages(t: &Translation) -> Vec<String> {
    t.diagnostics
        .iter()
        .map(|d| format!("{}: {}", d.severity, d.message))
        .collect()
}

fn solved(t: &Translation, name: &str) -> Iso3 {
    assert!(!t.has_errors(), "{:#?}", messages(t));
    t.geometry
        .situation(name)
        .and_then(|s| s.solution.as_ref())
        .map(|s| s.placed_in_reference)
        .unwrap_or_else(|| panic!("{name} not solved: {:#?}", messages(t)))
}

fn assert_iso(got: &Iso3, want: &Iso3) {
    let dt = (got.translation.vector - want.translation.vector).norm();
    let dr = got.rotation.angle_to(&want.rotation);
    assert!(
        dt < 1e-9 && dr < 1e-9,
        "got {got:?}\nwant {want:?}\n(dt {dt:e}, dr {dr:e})"
    );
}

fn one_error(t: &Translation) -> String {
    let errs: Vec<String> = t
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect();
    assert_eq!(errs.len(), 1, "{errs:#?}");
    errs[0].clone()
}

fn program(situation: &str) -> String {
    format!("{situation}\n")
}

// ---- a peg in a hole ----------------------------------------------------

const PEG: &str = "OBJET peg;
  LIGNE axe POINT (0, 0, 0) DIRECTION (0, 0, 1);
  PLAN bas POINT (0, 0, 0) NORMALE (0, 0, -1);
  PLAN dessus POINT (0, 0, 50) NORMALE (0, 0, 1);
  SYMETRIE AXE axe;
FINOBJET;";

const PEG_PLAIN: &str = "OBJET peg;
  LIGNE axe POINT (0, 0, 0) DIRECTION (0, 0, 1);
  PLAN bas POINT (0, 0, 0) NORMALE (0, 0, -1);
FINOBJET;";

const BLOCK: &str = "OBJET bloc;
  LIGNE trou POINT (30, 40, 0) DIRECTION (0, 0, 1);
  LIGNE trou2 POINT (60, 40, 0) DIRECTION (0, 0, 1);
  PLAN fond POINT (30, 40, -20) NORMALE (0, 0, 1);
FINOBJET;";

#[test]
fn peg_in_hole_symmetric_is_complete() {
    let t = run(
        &[("peg", PEG), ("bloc", BLOCK)],
        &program(
            "SITUATION dans_trou;
  axe DE peg EST-ALIGNE-AVEC trou DE bloc;
  bas DE peg EST-CONTRE(0) fond DE bloc;
FINSITUATION;",
        ),
    );
    assert_iso(
        &solved(&t, "DANS_TROU"),
        &translat(&Vec3::new(30.0, 40.0, -20.0)),
    );
    let s = t
        .geometry
        .situation("DANS_TROU")
        .and_then(|s| s.solution.clone());
    let s = s.expect("solved");
    assert_eq!(s.removed, vec![4, 1]);
    assert!(s.symmetry_pick.is_some());
    assert!(t.diagnostics.is_empty(), "{:#?}", messages(&t));
}

#[test]
fn peg_without_symmetry_names_the_turn() {
    let t = run(
        &[("peg", PEG_PLAIN), ("bloc", BLOCK)],
        "SITUATION dans_trou;
  axe DE peg EST-ALIGNE-AVEC trou DE bloc;
  bas DE peg EST-CONTRE(0) fond DE bloc;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "DANS_TROU is not explicit enough: the placed object PEG can still turn about the axis through (30, 40, -20) along (0, 0, 1) (1 free DOF)"
    );
}

#[test]
fn peg_without_bottom_slides_along_the_axis() {
    let t = run(
        &[("peg", PEG), ("bloc", BLOCK)],
        "SITUATION s; axe DE peg EST-ALIGNE-AVEC trou DE bloc; FINSITUATION;",
    );
    // The turn about the symmetry axis is no freedom: only the slide is.
    assert_eq!(
        one_error(&t),
        "S is not explicit enough: the placed object PEG can still slide along (0, 0, 1) (1 free DOF)"
    );
}

#[test]
fn peg_in_two_holes_is_contradictory() {
    let t = run(
        &[("peg", PEG), ("bloc", BLOCK)],
        "SITUATION s;
  axe DE peg EST-ALIGNE-AVEC trou DE bloc;
  axe DE peg EST-ALIGNE-AVEC trou2 DE bloc;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "relations 1 and 2 of S are incompatible: trou and trou2 are 30 mm apart but axe must lie on each (off by 30 mm)"
    );
}

#[test]
fn peg_bottom_and_top_on_one_plane_is_contradictory() {
    let t = run(
        &[("peg", PEG), ("bloc", BLOCK)],
        "SITUATION s;
  axe DE peg EST-ALIGNE-AVEC trou DE bloc;
  bas DE peg EST-CONTRE(0) fond DE bloc;
  dessus DE peg EST-PARALLELE-A(10) fond DE bloc;
FINSITUATION;",
    );
    // The normals agree (bas faces down, dessus up); the heights do not.
    assert_eq!(
        one_error(&t),
        "relations 2 and 3 of S are incompatible: bas and dessus require the plane fond at two places 40 mm apart"
    );
}

// ---- a box against a corner of three planes -----------------------------

const BOX: &str = "OBJET caisse;
  PLAN dessous POINT (0, 0, 0) NORMALE (0, 0, -1);
  PLAN gauche  POINT (0, 0, 0) NORMALE (-1, 0, 0);
  PLAN arriere POINT (0, 0, 0) NORMALE (0, -1, 0);
  PLAN droite  POINT (40, 0, 0) NORMALE (1, 0, 0);
FINOBJET;";

fn corner() -> String {
    // Walls of a corner turned 30° about z, meeting at (100, 50, 0).
    let (c, s) = ((PI / 6.0).cos(), (PI / 6.0).sin());
    format!(
        "OBJET coin;
  PLAN sol POINT (100, 50, 0) NORMALE (0, 0, 1);
  PLAN mur_x POINT (100, 50, 0) NORMALE ({c:.17}, {s:.17}, 0);
  PLAN mur_y POINT (100, 50, 0) NORMALE ({:.17}, {c:.17}, 0);
  PLAN mur_x2 POINT ({:.17}, {:.17}, 0) NORMALE ({:.17}, {:.17}, 0);
FINOBJET;",
        -s,
        100.0 + 35.0 * c,
        50.0 + 35.0 * s,
        -c,
        -s
    )
}

const BOX_IN_CORNER: &str = "SITUATION en_coin;
  dessous DE caisse EST-CONTRE(0) sol DE coin;
  gauche DE caisse EST-CONTRE(0) mur_x DE coin;
  arriere DE caisse EST-CONTRE(0) mur_y DE coin;
FINSITUATION;";

#[test]
fn box_in_a_corner() {
    let c = corner();
    let t = run(&[("caisse", BOX), ("coin", &c)], BOX_IN_CORNER);
    let want = translat(&Vec3::new(100.0, 50.0, 0.0)) * rot(&Vec3::z(), PI / 6.0).expect("axis");
    assert_iso(&solved(&t, "EN_COIN"), &want);
    let s = t
        .geometry
        .situation("EN_COIN")
        .and_then(|s| s.solution.clone());
    assert_eq!(s.expect("solved").removed, vec![3, 2, 1]);
}

#[test]
fn box_on_the_floor_against_one_wall_slides() {
    let c = corner();
    let t = run(
        &[("caisse", BOX), ("coin", &c)],
        "SITUATION s;
  dessous DE caisse EST-CONTRE(0) sol DE coin;
  gauche DE caisse EST-CONTRE(0) mur_x DE coin;
FINSITUATION;",
    );
    let e = one_error(&t);
    // Free: the slide along the wall, direction (−sin 30°, cos 30°, 0).
    assert!(
        e.ends_with("can still slide along (-0.5, 0.866025, 0) (1 free DOF)")
            || e.ends_with("can still slide along (0.5, -0.866025, 0) (1 free DOF)"),
        "{e}"
    );
}

#[test]
fn box_wider_than_the_gap_is_contradictory() {
    let c = corner();
    let t = run(
        &[("caisse", BOX), ("coin", &c)],
        "SITUATION s;
  dessous DE caisse EST-CONTRE(0) sol DE coin;
  gauche DE caisse EST-CONTRE(0) mur_x DE coin;
  arriere DE caisse EST-CONTRE(0) mur_y DE coin;
  droite DE caisse EST-CONTRE(0) mur_x2 DE coin;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "relations 2 and 4 of S are incompatible: planes mur_x and mur_x2 are 35 mm apart but gauche and droite require 40 mm"
    );
}

// ---- a gripper on a box: the thesis' pair (ch. 5 §5.2) -------------------

/// The example's models, read from disk (pince's face_1 comes from its mesh).
fn run_thesis(program: &str) -> Translation {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/prise_boite");
    let mut m = lm_geo::FsModels {
        program_dir: dir,
        models_dir: None,
        cell: None,
    };
    translate("t.lmg", program, &mut m, &Options::default())
}

const PRISE: &str = "SITUATION prise-boite;
haut DE pince EST-CONTRE(50) r1 DE boite;
mors_1 DE pince EST-CONTRE(0) r2 DE boite;
mors_2 DE pince EST-CONTRE(0) r3 DE boite;
face_1 DE pince EST-PARALLELE-A(25) r4 DE boite;
FINSITUATION;";

/// The thesis' LM version: `TRANSLAT(VECT(-1,0,-1),12.)*ROT(VZ,PI)`.
fn thesis_t() -> Iso3 {
    let v = Vec3::new(-1.0, 0.0, -1.0).normalize() * 12.0;
    translat(&v) * rot(&Vec3::z(), PI).expect("axis")
}

#[test]
fn prise_boite_solves_to_the_thesis_transform() {
    let t = run_thesis(PRISE);
    assert_iso(&solved(&t, "PRISE_BOITE"), &thesis_t());
    // mors_2 against r3 says nothing mors_1 against r2 does not: a warning
    // naming both.
    let w: Vec<String> = t
        .diagnostics
        .iter()
        .filter(|d| !d.is_error())
        .map(|d| d.message.clone())
        .collect();
    assert_eq!(
        w,
        vec!["relation 3 of `PRISE_BOITE` is redundant: it removes no DOF that relation 2 does not already remove"]
    );
}

#[test]
fn prise_boite_without_face_1_slides() {
    let t = run_thesis(
        "SITUATION s;
haut DE pince EST-CONTRE(50) r1 DE boite;
mors_1 DE pince EST-CONTRE(0) r2 DE boite;
FINSITUATION;",
    );
    let e = one_error(&t);
    assert!(
        e.ends_with("can still slide along (0, 1, 0) (1 free DOF)")
            || e.ends_with("can still slide along (0, -1, 0) (1 free DOF)"),
        "{e}"
    );
}

#[test]
fn prise_boite_with_a_wide_box_is_contradictory() {
    let t = run_thesis(
        "SITUATION s;
haut DE pince EST-CONTRE(50) r1 DE boite;
mors_1 DE pince EST-CONTRE(0) r2 DE boite;
mors_2 DE pince EST-CONTRE(0) r5 DE boite;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "relations 2 and 3 of S are incompatible: planes r2 and r5 are 52 mm apart but mors_1 and mors_2 require 40 mm"
    );
}

// ---- a shaft aligned with a bore at a distance ---------------------------

const SHAFT: &str = "OBJET arbre;
  LIGNE axe POINT (0, 0, 0) DIRECTION (0, 0, 1);
  PLAN epaulement POINT (0, 0, 0) NORMALE (0, 0, -1);
  LIGNE clavette POINT (5, 0, 0) DIRECTION (1, 0, 0);
FINOBJET;";

const CASE: &str = "OBJET carter;
  LIGNE alesage POINT (10, 0, 100) DIRECTION (0, 1, 0);
  PLAN face POINT (0, -20, 0) NORMALE (0, 1, 0);
  LIGNE rainure POINT (0, 0, 0) DIRECTION (0, 0, -1);
  LIGNE rainure_mal POINT (0, 0, 0) DIRECTION (0, 1, 0);
FINOBJET;";

#[test]
fn shaft_in_a_bore_at_a_distance() {
    let t = run(
        &[("arbre", SHAFT), ("carter", CASE)],
        "SITUATION monte;
  axe DE arbre EST-ALIGNE-AVEC alesage DE carter;
  epaulement DE arbre EST-CONTRE(15) face DE carter;
  clavette DE arbre EST-PARALLELE-A rainure DE carter;
FINSITUATION;",
    );
    let r = Mat3::from_columns(&[
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ]);
    let want = Iso3::from_parts(
        na::Translation3::new(10.0, -5.0, 100.0),
        Rot3::from_matrix(&r),
    );
    assert_iso(&solved(&t, "MONTE"), &want);
    let s = t
        .geometry
        .situation("MONTE")
        .and_then(|s| s.solution.clone());
    assert_eq!(s.expect("solved").removed, vec![4, 1, 1]);
}

#[test]
fn shaft_without_key_turns_about_the_bore() {
    let t = run(
        &[("arbre", SHAFT), ("carter", CASE)],
        "SITUATION monte;
  axe DE arbre EST-ALIGNE-AVEC alesage DE carter;
  epaulement DE arbre EST-CONTRE(15) face DE carter;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "MONTE is not explicit enough: the placed object ARBRE can still turn about the axis through (10, -5, 100) along (0, 1, 0) (1 free DOF)"
    );
}

#[test]
fn shaft_key_along_the_bore_is_contradictory() {
    let t = run(
        &[("arbre", SHAFT), ("carter", CASE)],
        "SITUATION monte;
  axe DE arbre EST-ALIGNE-AVEC alesage DE carter;
  epaulement DE arbre EST-CONTRE(15) face DE carter;
  clavette DE arbre EST-PARALLELE-A rainure_mal DE carter;
FINSITUATION;",
    );
    assert_eq!(
        one_error(&t),
        "relations 1 and 3 of MONTE are incompatible: alesage and rainure_mal make an angle of 0 rad but axe and clavette make 1.570796 rad (off by 1.570796 rad)"
    );
}

// ---- errors that point at the source -------------------------------------

#[test]
fn wrong_kinds_and_unknown_entities_point_at_the_relation() {
    let t = run(
        &[("arbre", SHAFT), ("carter", CASE)],
        "SITUATION s;\n  axe DE arbre EST-CONTRE(0) face DE carter;\n  nez DE arbre EST-SUR face DE carter;\nFINSITUATION;",
    );
    let m = messages(&t);
    assert_eq!(m.len(), 2, "{m:#?}");
    assert!(
        m[0].contains("needs two planes, but `AXE` is a line"),
        "{m:#?}"
    );
    assert!(m[1].contains("has no entity `NEZ`"), "{m:#?}");
    let (_, line, col) = t.sources.locate(t.diagnostics[1].span);
    assert_eq!((line, col), (3, 3));
}
