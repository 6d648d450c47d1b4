//! A path sample's shortcuts are the general functions bit for bit (issue
//! #15): the FK pass's joint transforms, the RNEA from them, the written-out
//! LU of the square Jacobian and the tracking IK (with its fit to the
//! limits), on random states of the project's models and, where
//! example-robot-data is installed, its UR3, Z1 and Panda.

#[path = "support/robot_common.rs"]
mod robot_common;

use lm::math::{Iso3, Real, Vec3};
use lm::robot::arm::Arm;
use lm::robot::{load_urdf, Chain, DynamicsWorkspace, GeometryLoading, IkConfig, UrdfOptions};
use lm::robot::{IkSolver, Lu6, MAX_JOINTS};
use nalgebra as na;
use robot_common::*;

fn same(a: Real, b: Real) -> bool {
    a.to_bits() == b.to_bits()
}

fn same_iso(a: &Iso3, b: &Iso3) -> bool {
    let (qa, qb) = (a.rotation.coords, b.rotation.coords);
    (0..3).all(|i| same(a.translation.vector[i], b.translation.vector[i]))
        && (0..4).all(|i| same(qa[i], qb[i]))
}

/// The project's models and, where installed, example-robot-data's arms.
fn chains() -> Vec<(String, Chain)> {
    let mut out: Vec<(String, Chain)> = [
        "puma560/puma560.urdf",
        "scara/scara.urdf",
        "gantry/gantry.urdf",
    ]
    .iter()
    .map(|m| (m.to_string(), load(m)))
    .collect();
    match example_robot_data_share() {
        Some(share) => {
            for (name, urdf, flange) in [
                ("ur3", "robots/ur_description/urdf/ur3_robot.urdf", "tool0"),
                ("z1", "robots/z1_description/urdf/z1.urdf", "link06"),
                (
                    "panda",
                    "robots/panda_description/urdf/panda.urdf",
                    "panda_hand",
                ),
            ] {
                let options = UrdfOptions {
                    flange: Some(flange.into()),
                    geometry: GeometryLoading::None,
                    ..UrdfOptions::default()
                };
                match load_urdf(&share.join(urdf), &options) {
                    Ok(l) => out.push((name.into(), l.chain)),
                    Err(e) => panic!("{name}: {e}"),
                }
            }
        }
        None => eprintln!("example-robot-data not found: the project's models only"),
    }
    out
}

#[test]
fn the_fk_pass_gives_the_joint_transforms_and_the_rnea_from_them_the_same_torques() {
    for (name, chain) in chains() {
        let mut rng = Rng(15);
        let mut ws = DynamicsWorkspace::default();
        let gravity = Vec3::new(0.0, 0.0, -9810.0);
        for _ in 0..500 {
            let q = random_q(&chain, &mut rng, 0.0);
            let mut bodies = [Iso3::identity(); MAX_JOINTS + 1];
            let mut joints = [Iso3::identity(); MAX_JOINTS];
            let (flange, jac) =
                chain.bodies_joints_flange_and_jacobian(&q, &mut bodies, &mut joints);
            let (b2, f2, j2) = chain.bodies_flange_and_jacobian(&q);
            assert!(same_iso(&flange, &chain.flange_in_base(&q)), "{name}");
            assert!(same_iso(&flange, &f2), "{name}");
            let poses = chain.body_poses(&q);
            for i in 0..=chain.dof() {
                assert!(same_iso(&bodies[i], &poses[i]), "{name} body {i}");
                assert!(same_iso(&bodies[i], &b2[i]), "{name} body {i}");
            }
            let reference = chain.jacobian(&q);
            for (a, (b, c)) in jac.iter().zip(reference.iter().zip(j2.iter())) {
                assert!(same(*a, *b) && same(*a, *c), "{name}: the Jacobian");
            }
            for (i, j) in chain.joints.iter().enumerate() {
                assert!(
                    same_iso(&joints[i], &j.child_in_parent(q[i])),
                    "{name} joint {i}"
                );
            }
            let mut qd = chain.zero();
            let mut qdd = chain.zero();
            for i in 0..chain.dof() {
                qd[i] = rng.uniform(-2.0, 2.0);
                qdd[i] = rng.uniform(-10.0, 10.0);
            }
            let g = Vec3::new(rng.uniform(-1.0, 1.0), 0.0, 0.0) + gravity;
            let tau = chain.inverse_dynamics(&q, &qd, &qdd, &g, &mut ws);
            let of = chain.inverse_dynamics_of(&joints[..chain.dof()], &qd, &qdd, &g, &mut ws);
            for i in 0..chain.dof() {
                assert!(
                    same(tau[i], of[i]),
                    "{name} joint {i}: {} vs {}",
                    tau[i],
                    of[i]
                );
            }
        }
    }
}

#[test]
fn the_square_jacobian_lu_is_nalgebras_on_six_axis_arms() {
    for (name, chain) in chains().into_iter().filter(|(_, c)| c.dof() == 6) {
        let mut rng = Rng(16);
        for k in 0..500 {
            let mut q = random_q(&chain, &mut rng, 0.0);
            if k % 4 == 0 {
                q[4] = rng.uniform(-1e-6, 1e-6); // near the wrist singularity
            }
            let square: na::Matrix6<Real> =
                chain.jacobian(&q).fixed_view::<6, 6>(0, 0).into_owned();
            let theirs = square.lu();
            let ours = Lu6::new(&square);
            assert!(same(ours.determinant(), theirs.determinant()), "{name}");
            let b = na::Vector6::from_fn(|_, _| rng.uniform(-100.0, 100.0));
            match (ours.solve(&b), theirs.solve(&b)) {
                (Some(x), Some(y)) => {
                    assert!((0..6).all(|i| same(x[i], y[i])), "{name}: {x} vs {y}")
                }
                (None, None) => {}
                (x, y) => panic!("{name}: {x:?} vs {y:?}"),
            }
        }
    }
}

/// `solve_tracking` in the configuration of the previous joints is
/// `solve_in` bit for bit (the closed form of that configuration alone,
/// the fit to the limits' shortcut, one FK pass), and its joint speeds
/// from the kept LU are `joint_velocity`'s.
#[test]
fn tracking_ik_is_solve_in_bit_for_bit() {
    let config = IkConfig::default();
    for (name, chain) in chains() {
        let ik = IkSolver::for_chain(&chain);
        let arm = Arm::new(chain.clone(), Iso3::identity(), Iso3::identity());
        let mut rng = Rng(17);
        let mut compared = 0;
        for _ in 0..400 {
            let current = random_q(&chain, &mut rng, 0.02);
            let wanted = ik.configuration_of(&chain, &current);
            // a target near the current pose, as along a path, and one a
            // whole random pose away
            let mut near = current;
            for v in near.iter_mut() {
                *v += rng.uniform(-0.05, 0.05);
            }
            let far = random_q(&chain, &mut rng, 0.02);
            for goal in [near, far] {
                let target = chain.flange_in_base(&goal);
                let reference = ik.solve_in(&chain, &target, &current, wanted, &config);
                let tracked = ik.solve_tracking(&chain, &target, &current, wanted, &config);
                match (&reference, &tracked) {
                    (Ok(a), Ok(t)) => {
                        assert!(
                            a.iter().zip(t.q.iter()).all(|(x, y)| same(*x, *y)),
                            "{name}: {a:?} vs {:?}",
                            t.q
                        );
                        let v = Vec3::new(30.0, -20.0, 10.0);
                        let w = Vec3::new(0.1, 0.2, -0.3);
                        let qd = arm.joint_velocity(&t.q, &v, &w);
                        let from = match &t.square {
                            Some(lu) => arm.joint_velocity_lu(lu, &t.jacobian, &v, &w),
                            None => arm.joint_velocity_from(&t.jacobian, &v, &w),
                        };
                        assert!(
                            qd.iter().zip(from.iter()).all(|(x, y)| same(*x, *y)),
                            "{name}: {qd:?} vs {from:?}"
                        );
                        compared += 1;
                    }
                    (Err(_), Err(_)) => {}
                    (a, t) => {
                        // the singularity bound of the square LU is the
                        // same within rounding: only a measure at the
                        // threshold itself may tell them apart
                        panic!("{name}: {a:?} vs {:?}", t.as_ref().map(|t| t.q))
                    }
                }
            }
        }
        assert!(compared > 100, "{name}: only {compared} answers compared");
    }
}
