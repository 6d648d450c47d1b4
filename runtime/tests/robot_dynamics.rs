//! Inverse dynamics checked by physics that does not use the recursion:
//! gravity torques are the gradient of potential energy, the mass matrix
//! built from RNEA columns is symmetric positive definite and gives the
//! kinetic energy's rate, and effort limits are reported.

#[path = "support/robot_common.rs"]
mod robot_common;

use lm::math::{Real, Vec3};
use lm::robot::arm::Arm;
use lm::robot::{Chain, DynamicsError, DynamicsWorkspace};
use nalgebra as na;
use robot_common::*;

const MODELS: [&str; 3] = [
    "puma560/puma560.urdf",
    "scara/scara.urdf",
    "gantry/gantry.urdf",
];
const G: Real = 9810.0;

/// Potential energy [kg·mm²/s²] of the bodies at q.
fn potential(chain: &Chain, q: &[Real]) -> Real {
    let poses = chain.body_poses(q);
    (1..=chain.dof())
        .map(|b| {
            let i = &chain.bodies[b].inertial;
            let com = poses[b] * na::Point3::from(i.com);
            i.mass * G * com.z
        })
        .sum()
}

/// Mass matrix from RNEA with zero gravity and speed: column j = τ(q̈ = e_j).
fn mass_matrix(chain: &Chain, q: &[Real], ws: &mut DynamicsWorkspace) -> na::DMatrix<Real> {
    let n = chain.dof();
    let zero = vec![0.0; n];
    let mut m = na::DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let tau = chain.inverse_dynamics(q, &zero, &e, &Vec3::zeros(), ws);
        for i in 0..n {
            // Back to kg·mm² (τ is in N·mm = 10³ kg·mm²/s²).
            m[(i, j)] = tau[i] * 1e3;
        }
    }
    m
}

#[test]
fn gravity_torques_are_the_gradient_of_potential_energy() {
    let mut ws = DynamicsWorkspace::default();
    for model in MODELS {
        let chain = load(model);
        let mut rng = Rng(31);
        for _ in 0..50 {
            let q = random_q(&chain, &mut rng, 0.01);
            let tau = chain.gravity_torques(&q, &Vec3::new(0.0, 0.0, -G), &mut ws);
            for j in 0..chain.dof() {
                let h = if chain.joints[j].kind.is_prismatic() {
                    1e-2
                } else {
                    1e-5
                };
                let mut qp = q;
                let mut qm = q;
                qp[j] += h;
                qm[j] -= h;
                // dV/dq in kg·mm²/s² per unit → N·mm (or N) is ×1e-3.
                let dv = (potential(&chain, &qp) - potential(&chain, &qm)) / (2.0 * h) * 1e-3;
                // Truncation O(h²) plus the rounding of V's difference.
                let rounding = 8.0 * Real::EPSILON * potential(&chain, &q).abs() / h * 1e-3;
                let tol = 1e-6 * (1.0 + dv.abs()) + rounding;
                assert!(
                    (tau[j] - dv).abs() < tol,
                    "{model} joint {j}: {} vs {dv}",
                    tau[j]
                );
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_gives_kinetic_power() {
    let mut ws = DynamicsWorkspace::default();
    for model in MODELS {
        let chain = load(model);
        let n = chain.dof();
        let mut rng = Rng(47);
        for _ in 0..30 {
            let q = random_q(&chain, &mut rng, 0.05);
            let m = mass_matrix(&chain, &q, &mut ws);
            let asym = (&m - m.transpose()).abs().max();
            assert!(asym < 1e-6 * m.abs().max(), "{model}: asymmetry {asym}");
            assert!(
                m.clone().cholesky().is_some(),
                "{model}: not positive definite\n{m}"
            );
            // Power balance without gravity: q̇ᵀτ = d/dt(½ q̇ᵀ M q̇) along
            // q(t) = q + q̇t + ½q̈t².
            let qd: Vec<Real> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let qdd: Vec<Real> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let tau = chain.inverse_dynamics(&q, &qd, &qdd, &Vec3::zeros(), &mut ws);
            let power: Real = (0..n).map(|i| tau[i] * qd[i] * 1e3).sum();
            let kinetic = |t: Real, ws: &mut DynamicsWorkspace| {
                let qt: Vec<Real> = (0..n)
                    .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                    .collect();
                let vt = na::DVector::from_iterator(n, (0..n).map(|i| qd[i] + qdd[i] * t));
                let mt = mass_matrix(&chain, &qt, ws);
                0.5 * (vt.transpose() * mt * &vt)[(0, 0)]
            };
            let h = 1e-5;
            let dk = (kinetic(h, &mut ws) - kinetic(-h, &mut ws)) / (2.0 * h);
            assert!(
                (power - dk).abs() < 1e-5 * (1.0 + dk.abs()),
                "{model}: power {power} vs dK/dt {dk}"
            );
        }
    }
}

#[test]
fn effort_limits_are_reported_with_the_joint() {
    let chain = load("puma560/puma560.urdf");
    let arm = Arm::new(
        chain,
        lm::math::Iso3::identity(),
        lm::math::Iso3::identity(),
    );
    let mut ws = DynamicsWorkspace::default();
    let home = [0.1, 0.8, -3.0, 0.2, 0.7, 0.1];
    // Holding still near home is within every limit.
    let tau = arm
        .checked_efforts(&home, &[0.0; 6], &[0.0; 6], &mut ws)
        .unwrap();
    assert!(tau[1].abs() > 1000.0, "joint 2 carries the arm: {tau:?}");
    // Flinging joint 2 needs more than its 186.4 N·m.
    match arm.checked_efforts(&home, &[0.0; 6], &[0.0, 200.0, 0.0, 0.0, 0.0, 0.0], &mut ws) {
        Err(DynamicsError::EffortLimit {
            joint,
            effort,
            limit,
            unit,
        }) => {
            assert_eq!(joint, "joint2");
            assert_eq!(limit, 186_400.0);
            assert_eq!(unit, "N·mm");
            assert!(effort.abs() > limit);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        arm.checked_efforts(&home[..5], &[0.0; 6], &[0.0; 6], &mut ws),
        Err(DynamicsError::WrongJointCount {
            expected: 6,
            got: 5
        })
    ));
    // The gantry's prismatic efforts are forces [N].
    let gantry = load("gantry/gantry.urdf");
    let tau = gantry.gravity_torques(&[0.5, 0.3, 0.1, 0.0], &Vec3::new(0.0, 0.0, -G), &mut ws);
    let z_mass: Real = gantry.bodies[3..].iter().map(|b| b.inertial.mass).sum();
    // Axis z points down: holding the quill up takes −m g along it.
    assert!(
        (tau[2] + z_mass * 9.81).abs() < 1e-9,
        "{} vs {}",
        tau[2],
        z_mass * 9.81
    );
}
