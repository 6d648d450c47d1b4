//! Known answers for lmtraj: closed forms, the numpy fine-grid reference,
//! the convex optimum, TOPP-RA, angular limits, corners, and the tables
//! themselves (composition, limits judged on the table).

use lm::diagnostic::FileId;
use lm::math::{Iso3, Vec3};
use lm::traj::TrajTable;
use lm_planner::check::{excesses, figures};
use lm_planner::path::JoinKind;
use lm_planner::{plan, Method, Plan, PlanConfig};
use std::path::{Path, PathBuf};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn plan_text(text: &str, method: Method) -> Plan {
    let cfg = PlanConfig {
        method,
        ..PlanConfig::default()
    };
    match plan(text, FileId(0), &cfg) {
        Ok(p) => p,
        Err(d) => panic!("{d:?}\nin\n{text}"),
    }
}

fn plan_file(path: &Path, method: Method) -> Plan {
    let text = std::fs::read_to_string(path).unwrap();
    plan_text(&text, method)
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(data("planner_reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Every `.lmt` the tests and examples hold (all must plan).
fn all_specs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [
        root.join("tests/data/peers"),
        root.join("tests/data/circles"),
        root.join("tests/data/cases"),
        root.join("../examples/colle_semelle"),
    ] {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in rd {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "lmt") {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(out.len() >= 8, "{out:?}");
    out
}

fn rel_diff(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn straight_line_above_the_limits_is_the_trapezoid() {
    // L = 500, v = 300, a = 2000: L/v + v/a.
    let p = plan_file(&data("peers/line_x.lmt"), Method::Pass);
    let want = 500.0 / 300.0 + 300.0 / 2000.0;
    let got = p.sampled.planned_duration;
    assert!(rel_diff(got, want) < 1e-5, "{got} vs {want}");
    // Too short to reach the speed limit: the triangle 2·√(L/a).
    let p = plan_text(
        "TRAJECTOIRE tri; PERIODE 1*MS; LIMITES VITESSE 300, ACCELERATION 2000;
         SEGMENT C DE 0 A 1; X = 10*C; Y = 20*C; Z = -20*C; V = 1E6; FINSEGMENT; FIN;",
        Method::Pass,
    );
    let want = 2.0 * (30.0f64 / 2000.0).sqrt();
    let got = p.sampled.planned_duration;
    assert!(rel_diff(got, want) < 1e-5, "{got} vs {want}");
}

#[test]
fn circles_match_the_fine_grid_reference_and_respect_sqrt_a_r() {
    let r = reference();
    for c in r["circles"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let p = plan_file(&data(&format!("circles/{name}.lmt")), Method::Pass);
        let want = c["duration_s"].as_f64().unwrap();
        let got = p.sampled.planned_duration;
        assert!(rel_diff(got, want) < 1e-3, "{name}: {got} vs {want}");
        let (rad, v, vmax, amax) = (
            c["radius"].as_f64().unwrap(),
            c["v"].as_f64().unwrap(),
            c["vmax"].as_f64().unwrap(),
            c["amax"].as_f64().unwrap(),
        );
        let bound = (amax * rad).sqrt().min(v).min(vmax);
        assert!(
            p.figures.max_speed <= bound * (1.0 + 1e-6),
            "{name}: {}",
            p.figures.max_speed
        );
        // …and reaches it: the bound is what limits the circle.
        assert!(
            p.figures.max_speed >= bound * 0.99,
            "{name}: {}",
            p.figures.max_speed
        );
    }
}

#[test]
fn the_pass_agrees_with_the_convex_optimum() {
    for spec in all_specs() {
        let pass = plan_file(&spec, Method::Pass);
        let opt = plan_file(&spec, Method::Optimal);
        let (a, b) = (pass.sampled.planned_duration, opt.sampled.planned_duration);
        assert!(
            rel_diff(a, b) <= 5e-3,
            "{}: pass {a} vs optimal {b}",
            spec.display()
        );
    }
}

#[test]
fn durations_are_never_much_longer_than_toppra() {
    let r = reference();
    for c in r["toppra"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let theirs = c["duration_s"].as_f64().unwrap();
        let p = plan_file(&data(&format!("peers/{name}.lmt")), Method::Pass);
        let ours = p.sampled.planned_duration;
        assert!(
            ours <= theirs * 1.005,
            "{name}: ours {ours} vs TOPP-RA {theirs}"
        );
        // TOPP-RA with the norm limits as its own conic constraint (the exact
        // problem, collocated at its grid points): never much longer, and
        // not faster either (that would mean a limit broken somewhere).
        let conic = c["duration_conic_s"].as_f64().unwrap();
        assert!(
            rel_diff(ours, conic) <= 5e-3 && ours >= conic * (1.0 - 1e-4),
            "{name}: ours {ours} vs TOPP-RA (conic) {conic}"
        );
    }
}

#[test]
fn euler_angle_segments_respect_the_angular_limits() {
    // The rotation follows the parameter: ψ turns 2 rad per 100 mm, so with
    // |ω| ≤ 0.5 rad/s the linear speed is held to 25 mm/s.
    let p = plan_text(
        "TRAJECTOIRE tourne; PERIODE 10*MS;
         LIMITES VITESSE 300, ACCELERATION 2000, VITESSE_ANGULAIRE 0.5, ACCELERATION_ANGULAIRE 2;
         SEGMENT C DE 0 A 1; X = 100*C; Y = 0; Z = 0; V = 200;
            PSI = 2*C; THETA = 0.3*sin(C); PHI = 0.2*C; FINSEGMENT; FIN;",
        Method::Pass,
    );
    let f = &p.figures;
    assert!(f.max_rot_speed <= 0.5 * (1.0 + 1e-9), "{f:?}");
    assert!(f.max_rot_speed >= 0.5 * 0.99, "the limit binds: {f:?}");
    assert!(f.max_rot_acceleration <= 2.0 * 1.01, "{f:?}");
    assert!(f.max_speed < 30.0, "{f:?}");
    assert!(p
        .report
        .slowdowns
        .iter()
        .any(|s| s.reason.contains("VITESSE_ANGULAIRE")));
    // A pure rotation: V is the angular speed.
    let p = plan_text(
        "TRAJECTOIRE pivot; PERIODE 10*MS;
         LIMITES VITESSE 300, ACCELERATION 2000, VITESSE_ANGULAIRE 1, ACCELERATION_ANGULAIRE 4;
         SEGMENT A DE 0 A PI/2; X = 10; Y = 20; Z = 30; V = 0.8; PSI = A; THETA = A/2; FINSEGMENT; FIN;",
        Method::Pass,
    );
    let f = &p.figures;
    assert!(f.max_speed < 1e-6, "{f:?}");
    assert!(
        f.max_rot_speed <= 0.8 * (1.0 + 1e-6) && f.max_rot_speed > 0.79,
        "{f:?}"
    );
    assert!(f.max_rot_acceleration <= 4.0 * 1.01, "{f:?}");
}

fn corner_spec(radius: &str) -> String {
    format!(
        "TRAJECTOIRE coin; PERIODE 2*MS; LIMITES VITESSE 300, ACCELERATION 2000;
         SEGMENT C DE 0 A 1; X = 100*C; Y = 0; Z = 0; V = 100; FINSEGMENT;
         SEGMENT C DE 0 A 1 {radius}; X = 100; Y = 80*C; Z = 0; V = 100; FINSEGMENT; FIN;"
    )
}

#[test]
fn a_rayon_corner_stays_within_its_radius_and_a_bare_one_stops() {
    let corner = Vec3::new(100.0, 0.0, 0.0);
    let p = plan_text(&corner_spec("[RAYON 5]"), Method::Pass);
    assert!(matches!(p.path.joins[0].kind, JoinKind::Rounded { .. }));
    let near: Vec<_> = p
        .sampled
        .samples
        .iter()
        .filter(|s| (s.pose.translation.vector - corner).norm() < 10.0)
        .collect();
    assert!(!near.is_empty());
    // Off the sharp path only inside the radius.
    for s in &p.sampled.samples {
        let q = s.pose.translation.vector;
        let off = if q.x < 100.0 - 1e-9 && q.y > 1e-9 {
            (q - corner).norm()
        } else {
            0.0
        };
        assert!(off <= 5.0 + 1e-9, "{q:?}");
    }
    let dev = p.report.corners[0].deviation.unwrap();
    assert!(dev > 0.5 && dev <= 5.0, "{dev}");
    // The corner is taken moving: √(a·r)-ish speeds, not a stop.
    let slowest = near
        .iter()
        .map(|s| s.linear_velocity.norm())
        .fold(f64::MAX, f64::min);
    assert!(slowest > 20.0, "{slowest}");
    // Without RAYON the motion stops at the corner.
    let p = plan_text(&corner_spec(""), Method::Pass);
    assert!(matches!(p.path.joins[0].kind, JoinKind::Stop { .. }));
    let at_corner = p
        .sampled
        .samples
        .iter()
        .filter(|s| (s.pose.translation.vector - corner).norm() < 0.5)
        .map(|s| s.linear_velocity.norm())
        .fold(f64::MAX, f64::min);
    assert!(at_corner < 2000.0 * 0.002 * 1.5, "{at_corner}");
    assert!(p
        .report
        .slowdowns
        .iter()
        .any(|s| s.reason.contains("corner after segment 1")));
}

#[test]
fn composing_the_rows_returns_the_planned_end_pose() {
    for spec in all_specs() {
        let p = plan_file(&spec, Method::Pass);
        let start: Iso3 = p.path.start_pose().unwrap();
        let end: Iso3 = p.path.end_pose().unwrap();
        // Through the text, as a player would read it.
        let table = TrajTable::parse(&p.table_text()).unwrap();
        let got = start * table.end_pose();
        let dp = (got.translation.vector - end.translation.vector).norm();
        let dr = got.rotation.angle_to(&end.rotation);
        assert!(
            dp < 1e-6 && dr < 1e-9,
            "{}: {dp} mm, {dr} rad",
            spec.display()
        );
        // Every intermediate sample too.
        for (k, pose) in table.poses().iter().enumerate() {
            let want = p.sampled.samples[k].pose;
            let d = ((start * pose).translation.vector - want.translation.vector).norm();
            assert!(d < 1e-6, "{}: sample {k}: {d}", spec.display());
        }
    }
}

#[test]
fn no_written_table_breaks_a_limit() {
    for spec in all_specs() {
        // The convex solution is checked on a few (it is slow); the pass
        // writes every table lmtraj writes by default.
        let optimal_too = spec.components().any(|c| c.as_os_str() == "peers");
        let methods: &[Method] = if optimal_too {
            &[Method::Pass, Method::Optimal]
        } else {
            &[Method::Pass]
        };
        for &method in methods {
            let p = plan_file(&spec, method);
            let table = TrajTable::parse(&p.table_text()).unwrap();
            let e = excesses(&table, &p.spec.limits);
            assert!(e.is_empty(), "{}: {e:?}", spec.display());
            let f = figures(&table);
            assert_eq!(f.points, table.rows.len());
            assert!((f.duration_s - f.points as f64 * p.spec.period).abs() < 1e-12);
            // Starts and ends at rest.
            assert_eq!(table.rows.last().unwrap().linear_velocity, Vec3::zeros());
        }
    }
}

#[test]
fn an_ellipse_follows_its_varying_curvature() {
    // a = 100, b = 50, V far above: the speed is held where the curvature
    // κ(C) = ab / (a² sin²C + b² cos²C)^{3/2} makes v²κ reach |a| ≤ 2000,
    // most at the ends of the major axis (κ = a/b², v = √(2000·b²/a)).
    let (a, b, amax) = (100.0f64, 50.0f64, 2000.0f64);
    let p = plan_text(
        "TRAJECTOIRE ellipse; PERIODE 2*MS; LIMITES VITESSE 1000, ACCELERATION 2000;
         SEGMENT C DE 0 A 2*PI; X = 100*cos(C); Y = 50*sin(C); Z = 0; V = 1E6; FINSEGMENT; FIN;",
        Method::Pass,
    );
    let kappa = |c: f64| a * b / (a * a * c.sin().powi(2) + b * b * c.cos().powi(2)).powf(1.5);
    let mut worst = 0.0f64;
    let mut at_vertex = Vec::new();
    for s in &p.sampled.samples {
        let c = p.path.param(s.piece, s.u);
        let v = s.linear_velocity.norm();
        worst = worst.max(v * v * kappa(c) / amax);
        // Near C = π (the vertex half way round, away from start and end).
        if (c - std::f64::consts::PI).abs() < 0.01 {
            at_vertex.push(v);
        }
    }
    // The normal acceleration alone meets the limit (0.9991 of it at the
    // worst sample) and never passes it.
    assert!(
        (0.99..=1.0 + 1e-4).contains(&worst),
        "normal acceleration / limit {worst}"
    );
    let bound = (amax * b * b / a).sqrt();
    assert!(!at_vertex.is_empty());
    for v in at_vertex {
        assert!(
            v >= 0.99 * bound && v <= bound * (1.0 + 1e-4),
            "{v} vs {bound}"
        );
    }
    // The report puts the slowdown at the vertex on the curve.
    assert!(
        p.report
            .slowdowns
            .iter()
            .any(|s| s.reason.starts_with("curve") && (s.from - std::f64::consts::PI).abs() < 0.01),
        "{:?}",
        p.report.slowdowns
    );
}
