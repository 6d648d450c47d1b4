//! `lm run` with collisions on the default cell: the tool driven 20 mm into
//! the table is stopped at the contact with an error naming the finger, the
//! table, the time and the line (trace and report written); with
//! `--collisions warn` the contact is reported once and the run goes on; the
//! report carries each motion's clearance and each robot's over the run.

#[path = "support/run.rs"]
mod run;
use run::run_main as run;

/// Down to the table (fingers 174 mm above it), then a straight line that
/// would put ROBOT(1), between the finger tips, 20 mm into the table top.
const DIVE: &str = "PROGRAMME PLONGE;
DEBUT
DEPLACER AXE 2 DE -0.7;
DEPLACER ROBOT(1) A TRSF(523.312066, -150.05, -20., 3.141593, 0.870793, 3.141593) EN CARTESIEN;
DEPLACER AXE 2 DE 0.3;
FIN;
";

#[test]
fn a_tool_driven_into_the_table_is_stopped_with_an_error() {
    let o = run(DIVE, &[]);
    assert!(!o.ok);
    let first = o.stderr.lines().next().unwrap();
    assert!(
        first.ends_with(":4:1: error: collision of puma/finger1 with table at t = 1.2024 s"),
        "{first}"
    );
    let rep = &o.report;
    assert_eq!(rep["status"], "error");
    let c = rep["collisions"].as_array().unwrap();
    assert_eq!(c.len(), 1);
    assert_eq!(c[0]["line"], 4);
    assert_eq!(c[0]["a"], "puma/finger1");
    assert_eq!(c[0]["b"], "table");
    let t = c[0]["t"].as_f64().unwrap();
    // the motion ends at the contact, the robot is at rest there
    let m = rep["motions"].as_array().unwrap();
    assert_eq!(m.len(), 2);
    assert_eq!(m[1]["end_s"].as_f64().unwrap(), t);
    assert!(m[1]["clearance_mm"].as_f64().unwrap() <= 1e-3);
    assert_eq!(m[1]["clearance_bodies"][1], "table");
    // the first motion kept its distance: the fingers 174 mm above the table
    let c0 = m[0]["clearance_mm"].as_f64().unwrap();
    assert!((c0 - 174.04).abs() < 0.01, "{c0}");
    assert!(rep["robots"][0]["min_clearance_mm"].as_f64().unwrap() <= 1e-3);
    // the trace is written up to the last sample before the contact
    assert!(o.rows.len() > 10);
}

#[test]
fn with_collisions_warn_the_contact_is_reported_and_the_run_goes_on() {
    let o = run(DIVE, &["--collisions", "warn"]);
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stderr
            .contains(":4:1: warning: collision of puma/finger1 with table at t = 1.2024 s"),
        "{}",
        o.stderr
    );
    let rep = &o.report;
    assert_eq!(rep["status"], "ok");
    let c = rep["collisions"].as_array().unwrap();
    // finger 1 first; finger 2 reaches the table later on the same line;
    // each pair once, however long it stays in
    assert!(!c.is_empty());
    let mut pairs: Vec<(String, String)> = c
        .iter()
        .map(|e| {
            (
                e["a"].as_str().unwrap().into(),
                e["b"].as_str().unwrap().into(),
            )
        })
        .collect();
    let n = pairs.len();
    pairs.dedup();
    assert_eq!(pairs.len(), n, "a pair reported twice while touching");
    assert!(c.iter().all(|e| e["line"] == 4));
    assert_eq!(rep["motions"].as_array().unwrap().len(), 3);
}

#[test]
fn a_run_that_touches_nothing_reports_its_clearances() {
    let o = run(
        "PROGRAMME LIBRE;\nDEBUT\nDEPLACER AXE 1 DE 0.3;\nDEPLACER AXE 2 DE -0.7;\nFIN;\n",
        &[],
    );
    assert!(o.ok, "{}", o.stderr);
    let rep = &o.report;
    assert_eq!(rep["collisions"].as_array().unwrap().len(), 0);
    let m = rep["motions"].as_array().unwrap();
    let c: Vec<f64> = m
        .iter()
        .map(|m| m["clearance_mm"].as_f64().unwrap())
        .collect();
    // the second motion brings the arm down towards the table
    assert!(c[1] < c[0], "{c:?}");
    let min = rep["robots"][0]["min_clearance_mm"].as_f64().unwrap();
    assert_eq!(min, c[1]);
    assert!(rep["robots"][0]["clearance_bodies"][0]
        .as_str()
        .unwrap()
        .starts_with("puma/"));
}

/// The DIVE's line at 5 % of the cartesian speed, with a stop condition
/// `until` (or none): the fingers reach the table top on the way; then back
/// 30 mm along the tool axis.
fn guarded(until: &str) -> String {
    format!(
        "PROGRAMME GUIDE;
BOOLEEN B;
DEBUT
B := FAUX;
DEPLACER AXE 2 DE -0.7;
DEPLACER ROBOT(1) A TRSF(523.312066, -150.05, -20., 3.141593, 0.870793, 3.141593) EN CARTESIEN AVEC VITESSE = 0.05{until};
DEPLACER ROBOT(1) DE TRANSLAT(VZ, -30.) EN CARTESIEN;
FIN;
"
    )
}

/// Where the unguarded approach meets the table: its collision time.
fn touch_time() -> f64 {
    let o = run(&guarded(""), &[]);
    assert!(!o.ok);
    assert!(
        o.stderr
            .contains(":6:1: error: collision of puma/finger1 with table"),
        "{}",
        o.stderr
    );
    o.report["collisions"][0]["t"].as_f64().unwrap()
}

#[test]
fn a_guarded_approach_touches_the_table_and_stops_there() {
    let t_touch = touch_time();
    let o = run(&guarded(" JUSQUA CONTACT(1)"), &[]);
    assert!(o.ok, "{}", o.stderr);
    let rep = &o.report;
    assert_eq!(rep["status"], "ok");
    assert_eq!(rep["collisions"].as_array().unwrap().len(), 0);
    let m = rep["motions"].as_array().unwrap();
    assert_eq!(m.len(), 3);
    // stopped by its condition, touching the table: the monitor sees the
    // contact at its first evaluation after the touch (every 20 ms), then
    // the robot brakes (25 mm/s at 1,500 mm/s²: 17 ms)
    assert_eq!(m[1]["stopped_by"], 6);
    let end = m[1]["end_s"].as_f64().unwrap();
    assert!(
        end > t_touch && end < t_touch + 0.020 + 0.020,
        "{end} vs {t_touch}"
    );
    assert_eq!(m[1]["clearance_mm"].as_f64().unwrap(), 0.0);
    assert_eq!(m[1]["clearance_bodies"][1], "table");
    // the withdrawal from an expected contact is no collision either: it
    // runs to its end
    assert!(m[2]["stopped_by"].is_null());
    let took = m[2]["end_s"].as_f64().unwrap() - m[2]["start_s"].as_f64().unwrap();
    assert!(took >= m[2]["planned_s"].as_f64().unwrap() - 1e-9);
}

#[test]
fn an_expected_contact_deeper_than_max_penetration_is_an_error() {
    let t_touch = touch_time();
    // the condition reads CONTACT(1) but never holds: the tool goes on
    let o = run(&guarded(" JUSQUA CONTACT(1) ET B"), &[]);
    assert!(!o.ok);
    let first = o.stderr.lines().next().unwrap();
    assert!(
        first.contains(
            ":6:1: error: the tool's contact of puma/finger1 with table is 2.000 mm deep at t = "
        ) && first.ends_with(" s, beyond max_penetration = 2 mm"),
        "{first}"
    );
    let c = &o.report["collisions"][0];
    let t = c["t"].as_f64().unwrap();
    // 2 mm further along a line at 25 mm/s whose descent is sloped: after
    // the touch, well within the motion
    assert!(t > t_touch + 0.05 && t < t_touch + 1.0, "{t} vs {t_touch}");
    assert_eq!(o.report["status"], "error");
}
