//! examples/colle_semelle: the glued sole is planned as its expected table
//! and report say (same rows to 1e-9, same figures and corners).

use lm::diagnostic::FileId;
use lm::traj::TrajTable;
use lm_planner::{plan, PlanConfig};
use std::path::Path;

#[test]
fn colle_semelle_plans_as_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/colle_semelle");
    let text = std::fs::read_to_string(dir.join("semelle.lmt")).unwrap();
    let p = plan(&text, FileId(0), &PlanConfig::default()).unwrap();
    let want =
        TrajTable::parse(&std::fs::read_to_string(dir.join("expected_semelle.traj")).unwrap())
            .unwrap();
    let got = p.table();
    assert_eq!(got.name, want.name);
    assert_eq!(got.period, want.period);
    assert_eq!(got.rows.len(), want.rows.len());
    for (k, (a, b)) in got.rows.iter().zip(&want.rows).enumerate() {
        let d = (a.translation - b.translation).norm()
            + (a.rotation - b.rotation).norm()
            + (a.linear_velocity - b.linear_velocity).norm() * 1e-3
            + (a.angular_velocity - b.angular_velocity).norm();
        assert!(d < 1e-9, "row {}: {a:?} vs {b:?}", k + 1);
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected_report.json")).unwrap())
            .unwrap();
    assert_eq!(report["points"].as_u64().unwrap() as usize, p.report.points);
    let close = |key: &str, v: f64| {
        let w = report[key].as_f64().unwrap();
        assert!(
            (w - v).abs() <= 1e-9 * w.abs().max(1.0),
            "{key}: {v} vs {w}"
        );
    };
    close("planned_duration_s", p.report.planned_duration_s);
    close("max_speed", p.report.max_speed);
    close("max_acceleration", p.report.max_acceleration);
    let corners = report["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 2);
    for (c, got) in corners.iter().zip(&p.report.corners) {
        assert_eq!(c["kind"], "rounded");
        let dev = got.deviation.unwrap();
        assert!(dev <= got.radius.unwrap(), "{got:?}");
        assert!((c["deviation"].as_f64().unwrap() - dev).abs() < 1e-9);
    }
    // The bead closes: the end pose is the start pose.
    let end = got.end_pose();
    assert!(end.translation.vector.norm() < 1e-6, "{end:?}");
}
