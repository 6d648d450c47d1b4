//! Whole programs through lmgeo: the example's expected LM, and the
//! generated LM of every program checked clean by the LM front end.

use lm::check::CheckOptions;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm_geo::{translate, translate_path, FsModels, Options, Translation};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The generated LM checks with no diagnostic at all.
fn assert_checks_clean(lm: &str) {
    let c = compile_sources(
        &[("out.lm".to_string(), lm.to_string())],
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    let msgs: Vec<String> = c.diagnostics.iter().map(|d| d.message.clone()).collect();
    assert!(msgs.is_empty(), "{msgs:#?}\n{lm}");
}

fn example_models() -> FsModels {
    FsModels {
        program_dir: root().join("examples/prise_boite"),
        models_dir: None,
        cell: Some(root().join("examples/prise_boite/cell.toml")),
    }
}

fn run(program: &str) -> Translation {
    translate("p.lmg", program, &mut example_models(), &Options::default())
}

fn lm_of(t: &Translation) -> String {
    let msgs: Vec<String> = t
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect();
    t.lm.clone().unwrap_or_else(|| panic!("{msgs:#?}"))
}

#[test]
fn example_translates_to_its_expected_lm_and_checks() {
    let dir = root().join("examples/prise_boite");
    let t = translate_path(&dir.join("main.lmg"), &Options::default());
    let got = lm_of(&t);
    let want = std::fs::read_to_string(dir.join("main.lm")).expect("main.lm");
    assert_eq!(got, want);
    assert_checks_clean(&got);
}

#[test]
fn english_program_stays_english() {
    let t = run("PROGRAM p;
  OBJECT pince AFFIXED TO ROBOT;
  OBJECT boite;
  SITUATION grasp;
    haut OF pince AGAINST(50) r1 OF boite;
    mors_1 OF pince AGAINST(0) r2 OF boite;
    face_1 OF pince PARALLEL-TO(25) r4 OF boite;
  ENDSITUATION;
BEGIN
  boite := TRSF(400, 0, 0, 0, 0, 0);
  MOVE ROBOT TO ACHIEVE grasp;
END;
");
    let lm = lm_of(&t);
    assert!(lm.contains("ARRAY(2) FRAME OBJET;"), "{lm}");
    assert!(lm.contains("AFFIX OBJET(1) TO ROBOT BY ID;"), "{lm}");
    assert!(
        lm.contains("MOVE OBJET(1) TO OBJET(2) * SITUATION(1);"),
        "{lm}"
    );
    assert!(lm.contains("OBJET(2) := TRSF(400, 0, 0, 0, 0, 0);"), "{lm}");
    assert_checks_clean(&lm);
}

#[test]
fn realiser_sets_the_placed_frame_and_linked_objects_take_par() {
    let t = run("PROGRAMME p;
  TRSF outil;
  OBJET pince LIE A ROBOT PAR outil;
  OBJET boite;
  SITUATION pose;
    haut DE pince EST-CONTRE(50) r1 DE boite;
    mors_1 DE pince EST-CONTRE(0) r2 DE boite;
    face_1 DE pince EST-PARALLELE-A(25) r4 DE boite;
  FINSITUATION;
DEBUT
  REALISER pose;
  SI VRAI ALORS DEPLACER ROBOT POUR REALISER pose; FINSI;
FIN;
");
    let lm = lm_of(&t);
    assert!(lm.contains("LIER OBJET(1) A ROBOT PAR outil;"), "{lm}");
    assert!(lm.contains("OBJET(1) := OBJET(2) * SITUATION(1);"), "{lm}");
    assert!(
        lm.contains("DEPLACER OBJET(1) A OBJET(2) * SITUATION(1);"),
        "{lm}"
    );
    assert_checks_clean(&lm);
}

#[test]
fn arrays_are_renamed_when_the_program_uses_their_names() {
    let t = run("PROGRAMME p;
  ENTIER OBJET;
  OBJET pince;
  OBJET boite;
  SITUATION pose;
    haut DE pince EST-CONTRE(50) r1 DE boite;
    mors_1 DE pince EST-CONTRE(0) r2 DE boite;
    face_1 DE pince EST-PARALLELE-A(25) r4 DE boite;
  FINSITUATION;
DEBUT
  OBJET := 3;
  REALISER pose;
FIN;
");
    let lm = lm_of(&t);
    assert!(lm.contains("TABLEAU(2) REPERE OBJET_GEO;"), "{lm}");
    assert!(
        lm.contains("OBJET_GEO(1) := OBJET_GEO(2) * SITUATION(1);"),
        "{lm}"
    );
    assert!(
        t.diagnostics
            .iter()
            .any(|d| d.message.contains("lmgeo's array is called `OBJET_GEO`")),
        "{:#?}",
        t.diagnostics
    );
    assert_checks_clean(&lm);
}

#[test]
fn moving_the_robot_for_an_unlinked_object_is_an_error_at_the_statement() {
    let t = run("PROGRAMME p;
  OBJET pince;
  OBJET boite;
  SITUATION pose;
    haut DE pince EST-CONTRE(50) r1 DE boite;
    mors_1 DE pince EST-CONTRE(0) r2 DE boite;
    face_1 DE pince EST-PARALLELE-A(25) r4 DE boite;
  FINSITUATION;
DEBUT
  DEPLACER ROBOT POUR REALISER pose;
FIN;
");
    assert!(t.lm.is_none());
    let d = t
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("an error");
    assert!(
        d.message.contains("not linked to this robot"),
        "{}",
        d.message
    );
    assert_eq!(t.sources.locate(d.span).1, 10);
}

#[test]
fn a_sub_assembly_carries_both_parts_entities() {
    let mut models = example_models();
    models.models_dir = Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models"));
    let t = translate(
        "p.lmg",
        "PROGRAMME p;
  OBJET pince LIE A ROBOT;
  OBJET boite;
  OBJET couvercle;
  SITUATION pose_couvercle;
    dessus DE couvercle EST-CONTRE(0) r1 DE boite;
    bord_x DE couvercle EST-PARALLELE-A(0) r2 DE boite;
    bord_y DE couvercle EST-PARALLELE-A(0) r4 DE boite;
  FINSITUATION;
  ASSEMBLAGE bloc = boite + couvercle SELON pose_couvercle;
  SITUATION prise_bloc;
    haut DE pince EST-CONTRE(5) dessous DE couvercle DE bloc;
    mors_1 DE pince EST-CONTRE(0) r2 DE boite DE bloc;
    face_1 DE pince EST-PARALLELE-A(25) r4 DE bloc;
  FINSITUATION;
DEBUT
  bloc := TRSF(400, 0, 0, 0, 0, 0);
  DEPLACER ROBOT POUR REALISER prise_bloc;
FIN;
",
        &mut models,
        &Options::default(),
    );
    let lm = lm_of(&t);
    let g = &t.geometry;
    let lid = g
        .situation("POSE_COUVERCLE")
        .and_then(|s| s.solution.as_ref())
        .expect("lid solved")
        .placed_in_reference;
    let a = 6.0 * 2f64.sqrt();
    let want_lid = lm::math::translat(&lm::math::Vec3::new(-a, 30.0, 80.0 - a));
    assert!(
        (lid.translation.vector - want_lid.translation.vector).norm() < 1e-9,
        "{lid:?}"
    );
    assert!(lid.rotation.angle() < 1e-9, "{lid:?}");
    let grasp = g
        .situation("PRISE_BLOC")
        .and_then(|s| s.solution.as_ref())
        .expect("grasp solved")
        .placed_in_reference;
    // haut is 5 mm in front of the lid's underside, in the box's frame.
    let under = lid * nalgebra::Point3::new(0.0, 0.0, 0.0);
    let normal = lid.rotation * lm::math::Vec3::new(0.0, 0.0, -1.0);
    let haut = grasp * nalgebra::Point3::new(0.0, 0.0, 40.0);
    assert!(((haut - under).dot(&normal) - 5.0).abs() < 1e-9);
    assert!(lm.contains("OBJET(2) := TRSF(400, 0, 0, 0, 0, 0);"), "{lm}");
    assert!(
        lm.contains("DEPLACER OBJET(1) A OBJET(2) * SITUATION(2);"),
        "{lm}"
    );
    assert_checks_clean(&lm);
}

#[test]
fn the_thesis_fragment_asks_for_the_link_it_leaves_out() {
    // ch. 5 §5.2 moves ROBOT for prise-boite but never links pince to it.
    let text = "SITUATION prise-boite;
haut DE pince EST-CONTRE(50) r1 DE boite;
mors_1 DE pince EST-CONTRE(0) r2 DE boite;
mors_2 DE pince EST-CONTRE(0) r3 DE boite;
face_1 DE pince EST-PARALLELE-A(25) r4 DE boite;
FINSITUATION;

t:=TRANSLAT(VECT(-1,0,-1),12.)*ROT(VZ,PI);
DEPLACER ROBOT A boite *t;

DEPLACER ROBOT POUR REALISER prise-boite;
";
    let t = run(text);
    let errs: Vec<_> = t.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert_eq!(errs.len(), 1, "{:#?}", t.diagnostics);
    assert!(errs[0].message.contains("not linked to this robot"));
    assert_eq!(t.sources.locate(errs[0].span).1, 11);
    // With the link, the fragment translates.
    let linked = format!("OBJET pince LIE A ROBOT;\n{text}");
    let t = run(&linked);
    let lm = lm_of(&t);
    assert!(lm.contains("DEPLACER ROBOT A OBJET(2) *t;"), "{lm}");
    assert!(
        lm.contains("DEPLACER OBJET(1) A OBJET(2) * SITUATION(1);"),
        "{lm}"
    );
}
