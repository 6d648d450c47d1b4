//! Direct kinematics and Jacobians of the models: the PUMA against an
//! independent standard-DH evaluation and the toolbox data, every model's
//! Jacobian against finite differences of its FK.

#[path = "support/robot_common.rs"]
mod robot_common;

use lm::math::{Iso3, Real, Rot3, Vec3};
use nalgebra as na;
use robot_common::*;

/// Standard DH, evaluated directly (not through the URDF): the PUMA 560 of
/// the issue, in mm.
fn puma_dh(q: &[Real]) -> Iso3 {
    let d = [671.83, 0.0, 150.05, 431.8, 0.0, 0.0];
    let a = [0.0, 431.8, 20.3, 0.0, 0.0, 0.0];
    let h = std::f64::consts::FRAC_PI_2;
    let alpha = [h, 0.0, -h, h, -h, 0.0];
    let mut t = Iso3::identity();
    for i in 0..6 {
        t =
            t * Iso3::from_parts(
                na::Translation3::identity(),
                Rot3::from_axis_angle(&Vec3::z_axis(), q[i]),
            ) * Iso3::translation(a[i], 0.0, d[i])
                * Iso3::from_parts(
                    na::Translation3::identity(),
                    Rot3::from_axis_angle(&Vec3::x_axis(), alpha[i]),
                );
    }
    t
}

#[test]
fn puma_urdf_equals_standard_dh() {
    let chain = load("puma560/puma560.urdf");
    assert_eq!(chain.dof(), 6);
    assert_eq!(chain.flange_link, "link6");
    let mut rng = Rng(560);
    for _ in 0..1000 {
        let q = random_q(&chain, &mut rng, 0.0);
        let (dp, da) = pose_diff(&chain.flange_in_base(&q), &puma_dh(&q));
        assert!(dp < 1e-9 && da < 1e-12, "q={q:?}: {dp} mm, {da} rad");
    }
}

#[test]
fn link_poses_end_at_the_flange() {
    let chain = load("puma560/puma560.urdf");
    let q = [0.1, 0.2, -0.3, 0.4, 0.5, -0.6];
    let links = chain.link_poses(&q);
    let names: Vec<&str> = links.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        [
            "base_link",
            "link1",
            "link2",
            "link3",
            "link4",
            "link5",
            "link6"
        ]
    );
    let (dp, da) = pose_diff(&links[6].1, &chain.flange_in_base(&q));
    assert!(dp < 1e-12 && da < 1e-12);
    let l3 = chain.link_in_base(&q, "link3").unwrap();
    assert!((l3.translation.vector - links[3].1.translation.vector).norm() < 1e-12);
    assert!(chain.link_in_base(&q, "nope").is_none());
}

/// Column j of the geometric Jacobian from central differences of FK.
fn numeric_jacobian(chain: &lm::robot::Chain, q: &[Real], point: &Vec3) -> lm::robot::Jacobian {
    let mut jac = lm::robot::Jacobian::zeros();
    let h = 1e-6;
    for j in 0..chain.dof() {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[j] += h;
        qm[j] -= h;
        let tp = chain.flange_in_base(&qp);
        let tm = chain.flange_in_base(&qm);
        let pp = tp * na::Point3::from(*point);
        let pm = tm * na::Point3::from(*point);
        let v = (pp - pm) / (2.0 * h);
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        for r in 0..3 {
            jac[(r, j)] = v[r];
            jac[(r + 3, j)] = w[r];
        }
    }
    jac
}

#[test]
fn jacobians_equal_finite_differences() {
    for model in [
        "puma560/puma560.urdf",
        "scara/scara.urdf",
        "gantry/gantry.urdf",
    ] {
        let chain = load(model);
        let mut rng = Rng(7);
        for _ in 0..200 {
            let q = random_q(&chain, &mut rng, 0.01);
            let point = Vec3::new(
                rng.uniform(-100.0, 100.0),
                rng.uniform(-100.0, 100.0),
                rng.uniform(0.0, 200.0),
            );
            let analytic = chain.jacobian_at(&q, &point);
            let numeric = numeric_jacobian(&chain, &q, &point);
            let err = (analytic - numeric).abs().max();
            assert!(err < 1e-5, "{model} q={q:?}: max difference {err}");
        }
    }
}

// The cell.md home pose, written as there (0.7854 ≈ π/4 on purpose).
#[allow(clippy::approx_constant)]
#[test]
fn singularity_measure_drops_at_the_puma_wrist_singularity() {
    let chain = load("puma560/puma560.urdf");
    let regular = chain.singularity_measure(&[0.0, 0.7854, -3.1416, 0.0, 0.7854, 0.0]);
    let wrist = chain.singularity_measure(&[0.0, 0.7854, -3.1416, 0.0, 0.0, 0.0]);
    assert!(regular > 1e-2, "{regular}");
    assert!(wrist < 1e-12, "{wrist}");
}

/// The cheap singularity check agrees with the measure, near and far from
/// singularities, on every model.
#[test]
fn singularity_check_agrees_with_the_measure() {
    for model in [
        "puma560/puma560.urdf",
        "scara/scara.urdf",
        "gantry/gantry.urdf",
    ] {
        let chain = load(model);
        let mut rng = Rng(5);
        for k in 0..300 {
            let mut q = random_q(&chain, &mut rng, 0.0);
            if k % 3 == 0 && chain.dof() == 6 {
                // Close to the wrist singularity.
                q[4] = rng.uniform(-1e-4, 1e-4);
            }
            let m = chain.singularity_measure(&q);
            for t in [1e-6, 1e-3, 1e-2, 0.05, 0.2] {
                let below = chain.singularity_below(&q, t);
                assert_eq!(below.is_some(), m < t, "{model} q={q:?} m={m} t={t}");
                if let Some(b) = below {
                    assert_eq!(b, m);
                }
            }
        }
    }
}
