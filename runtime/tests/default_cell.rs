//! The default cell keeps its promise (issue "Motion I"): from its home pose
//! the tool moves 100 mm in every direction, cartesian and free, at full
//! speed, and turns half a radian about every axis, without meeting a joint,
//! cartesian or torque limit or a singularity.

#[path = "support/run.rs"]
mod run;
use run::*;

const DIRECTIONS: [&str; 14] = [
    "VX",
    "-1.*VX",
    "VY",
    "-1.*VY",
    "VZ",
    "-1.*VZ",
    "VECT(1,1,1)",
    "VECT(-1,1,1)",
    "VECT(1,-1,1)",
    "VECT(1,1,-1)",
    "VECT(-1,-1,1)",
    "VECT(-1,1,-1)",
    "VECT(1,-1,-1)",
    "VECT(-1,-1,-1)",
];

#[test]
fn from_home_the_tool_moves_100_mm_every_way_cartesian_and_free() {
    let mut src = String::from("PROGRAMME CENT;\nTRSF HOME;\nDEBUT\nHOME := ROBOT(1);\n");
    for d in DIRECTIONS {
        for mode in ["CARTESIEN", "LIBRE"] {
            src += &format!("DEPLACER ROBOT(1) DE TRANSLAT({d}, 100.) EN {mode};\n");
            src += &format!("DEPLACER ROBOT(1) A HOME EN {mode};\n");
        }
    }
    src += "ECRIRE DISTANCE(ROBOT(1), HOME) < 0.001;\nFIN;\n";
    let r = run_src(&src, &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "VRAI\n");
    assert_eq!(
        r.report["motions"].as_array().unwrap().len(),
        4 * DIRECTIONS.len()
    );
    let ratio = r.report["robots"][0]["max_joint_speed_ratio"]
        .as_f64()
        .unwrap();
    assert!(ratio <= 1.0 + 1e-9, "{ratio}");
}

#[test]
fn from_home_the_tool_turns_half_a_radian_about_every_axis() {
    let mut src = String::from("PROGRAMME TOUR;\nTRSF HOME;\nDEBUT\nHOME := ROBOT(1);\n");
    for d in DIRECTIONS {
        src += &format!("DEPLACER ROBOT(1) DE ROT({d}, 0.5) EN CARTESIEN;\n");
        src += "DEPLACER ROBOT(1) A HOME EN CARTESIEN;\n";
    }
    src += "ECRIRE DISTANCE(ROBOT(1), HOME) < 0.001;\nFIN;\n";
    let r = run_src(&src, &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout, "VRAI\n");
}
