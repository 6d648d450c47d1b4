//! Inverse kinematics: FK∘IK round trips over random reachable poses for
//! every model and every closed-form configuration, the configuration
//! policy, the numeric solver, and the errors.

#[path = "support/robot_common.rs"]
mod robot_common;

use lm::math::{trsf, Iso3, Real};
use lm::robot::ik::{dls, empty_solutions, ConfigurationPolicy};
use lm::robot::{Chain, IkConfig, IkError, IkSolver};
use robot_common::*;

const MODELS: [(&str, usize); 3] = [
    ("puma560/puma560.urdf", 8),
    ("scara/scara.urdf", 2),
    ("gantry/gantry.urdf", 1),
];

/// Raw closed-form solutions polished by the numeric solver, as `solve`
/// does, then checked through FK.
fn round_trip_every_configuration(model: &str, configurations: usize, seed: u64) {
    let chain = load(model);
    let ik = IkSolver::for_chain(&chain);
    assert_eq!(ik.configurations(), configurations, "{model}");
    let config = IkConfig::default();
    let mut rng = Rng(seed);
    let mut solved = vec![0usize; configurations];
    for _ in 0..300 {
        let q = random_q(&chain, &mut rng, 0.02);
        if chain.singularity_measure(&q) < 1e-3 {
            continue;
        }
        let target = chain.flange_in_base(&q);
        let mut sols = empty_solutions();
        assert_eq!(ik.solve_all(&target, &q, &mut sols), configurations);
        for (c, s) in sols.iter().take(configurations).enumerate() {
            let raw = s.unwrap_or_else(|e| panic!("{model} q={q:?} configuration {c}: {e:?}"));
            let (dp, da) = pose_diff(&chain.flange_in_base(&raw), &target);
            assert!(
                dp < 1e-6 && da < 1e-9,
                "{model} raw configuration {c}: {dp} mm {da} rad"
            );
            let polished = dls(
                &chain,
                &target,
                &raw,
                &IkConfig {
                    limit_tolerance: Real::INFINITY,
                    ..config
                },
            );
            if let Ok(p) = polished {
                let (dp, da) = pose_diff(&chain.flange_in_base(&p), &target);
                assert!(
                    dp <= 1e-9 && da <= 1e-9,
                    "{model} configuration {c}: {dp} mm {da} rad"
                );
                solved[c] += 1;
            }
        }
        // Kept configuration: the answer is q itself.
        let back = ik
            .solve(&chain, &target, &q, &config)
            .unwrap_or_else(|e| panic!("{model} q={q:?}: {e}"));
        for (a, b) in back.iter().zip(q.iter()) {
            assert!((a - b).abs() < 1e-7, "{model}: {back:?} vs {q:?}");
        }
        let (dp, da) = pose_diff(&chain.flange_in_base(&back), &target);
        assert!(dp <= 1e-9 && da <= 1e-9, "{model}: {dp} mm {da} rad");
    }
    for (c, n) in solved.iter().enumerate() {
        assert!(*n > 50, "{model} configuration {c} polished only {n} times");
    }
}

#[test]
fn puma_round_trips_in_all_8_configurations() {
    round_trip_every_configuration(MODELS[0].0, MODELS[0].1, 1);
}

#[test]
fn scara_round_trips_in_both_configurations() {
    round_trip_every_configuration(MODELS[1].0, MODELS[1].1, 2);
}

#[test]
fn gantry_round_trips() {
    round_trip_every_configuration(MODELS[2].0, MODELS[2].1, 3);
}

/// Nearby targets keep the configuration and move the joints little.
#[test]
fn small_moves_keep_the_configuration_and_stay_near() {
    let chain = load("puma560/puma560.urdf");
    let ik = IkSolver::for_chain(&chain);
    let config = IkConfig::default();
    let mut rng = Rng(11);
    for _ in 0..200 {
        let q = random_q(&chain, &mut rng, 0.1);
        if chain.singularity_measure(&q) < 0.02 {
            continue;
        }
        let before = ik.configuration_of(&chain, &q).unwrap();
        let target = chain.flange_in_base(&q) * trsf(1.0, -1.0, 0.5, 0.002, -0.001, 0.003);
        let Ok(next) = ik.solve(&chain, &target, &q, &config) else {
            continue;
        };
        assert_eq!(ik.configuration_of(&chain, &next), Some(before));
        let moved: Real = next.iter().zip(q.iter()).map(|(a, b)| (a - b).abs()).sum();
        assert!(moved < 0.2, "{q:?} -> {next:?}");
    }
}

#[test]
fn nearest_policy_can_change_configuration() {
    let chain = load("puma560/puma560.urdf");
    let ik = IkSolver::for_chain(&chain);
    let q = [0.3, 0.6, -2.5, 2.0, 0.9, 0.2];
    let target = chain.flange_in_base(&q);
    // Start near the wrist-flipped solution (q4 − π, −q5, q6 − π): Keep
    // stays in the start's configuration, and Nearest picks no farther one.
    let pi = std::f64::consts::PI;
    let start = [0.3, 0.6, -2.5, 2.0 - pi + 0.1, -0.8, 0.2 - pi];
    let keep = ik.configuration_of(&chain, &start).unwrap();
    let nearest = ik
        .solve(
            &chain,
            &target,
            &start,
            &IkConfig {
                policy: ConfigurationPolicy::Nearest,
                ..IkConfig::default()
            },
        )
        .unwrap();
    let kept = ik
        .solve(&chain, &target, &start, &IkConfig::default())
        .unwrap();
    assert_eq!(ik.configuration_of(&chain, &kept), Some(keep));
    let d = |a: &[Real]| {
        a.iter()
            .zip(start.iter())
            .map(|(x, y)| (x - y).abs())
            .sum::<Real>()
    };
    assert!(d(&nearest) <= d(&kept) + 1e-12);
    assert_ne!(ik.configuration_of(&chain, &q), Some(keep));
    // From q's side, Keep gives q back.
    let back = ik.solve(&chain, &target, &q, &IkConfig::default()).unwrap();
    assert!(back.iter().zip(q.iter()).all(|(a, b)| (a - b).abs() < 1e-9));
}

#[test]
fn unreachable_pose_is_an_error_with_values() {
    let chain = load("puma560/puma560.urdf");
    let ik = IkSolver::for_chain(&chain);
    let far = Iso3::translation(2000.0, 0.0, 600.0);
    match ik.solve(&chain, &far, &[0.0; 6], &IkConfig::default()) {
        // the wrist centre is about 2000 mm out: beyond what the upper arm
        // and forearm reach together [mm]
        Err(IkError::OutOfReach { distance, max, .. }) => {
            assert!(
                distance > max && distance > 1800.0 && max < 1000.0,
                "{distance} {max}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_limit_is_an_error_naming_the_joint() {
    let chain = load("puma560/puma560.urdf");
    let ik = IkSolver::for_chain(&chain);
    // Joint 1 at 175°: outside ±160° whatever the turn.
    let q = [175f64.to_radians(), 0.6, -2.5, 0.4, 0.9, 0.2];
    let mut unlimited: Chain = chain.clone();
    unlimited.joints[0].limits.min = -4.0;
    unlimited.joints[0].limits.max = 4.0;
    let target = unlimited.flange_in_base(&q);
    let start = [2.7, 0.6, -2.5, 0.4, 0.9, 0.2];
    match ik.solve(&chain, &target, &start, &IkConfig::default()) {
        Err(IkError::OutOfLimit {
            joint,
            index,
            value,
            min,
            max,
        }) => {
            assert_eq!(joint, "joint1");
            assert_eq!(index, 0);
            assert!(value > max || value < min, "{value} [{min}, {max}]");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn singular_target_is_an_error_with_the_measure() {
    let chain = load("puma560/puma560.urdf");
    let ik = IkSolver::for_chain(&chain);
    let q = [0.2, 0.7, -2.9, 0.3, 0.0, 0.1];
    let target = chain.flange_in_base(&q);
    match ik.solve(&chain, &target, &q, &IkConfig::default()) {
        Err(IkError::Singular { measure, threshold }) => assert!(measure < threshold),
        other => panic!("{other:?}"),
    }
}

/// The damped least-squares solver alone, on every model, from a start
/// near the answer.
#[test]
fn dls_converges_on_every_model() {
    for (model, _) in MODELS {
        let chain = load(model);
        let mut rng = Rng(99);
        let mut converged = 0;
        for _ in 0..100 {
            let q = random_q(&chain, &mut rng, 0.05);
            if chain.singularity_measure(&q) < 1e-2 {
                continue;
            }
            let target = chain.flange_in_base(&q);
            let mut start = q;
            for (s, j) in start.iter_mut().zip(&chain.joints) {
                let step = if j.kind.is_prismatic() { 20.0 } else { 0.15 };
                *s = (*s + rng.uniform(-step, step)).clamp(j.limits.min, j.limits.max);
            }
            let q2 = dls(&chain, &target, &start, &IkConfig::default())
                .unwrap_or_else(|e| panic!("{model}: {e}"));
            let (dp, da) = pose_diff(&chain.flange_in_base(&q2), &target);
            assert!(dp <= 1e-9 && da <= 1e-9, "{model}: {dp} {da}");
            for (v, j) in q2.iter().zip(&chain.joints) {
                assert!(*v >= j.limits.min && *v <= j.limits.max);
            }
            converged += 1;
        }
        assert!(converged > 50, "{model}: {converged}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]

    /// Property: for any joint vector inside the limits (away from
    /// singularities) of any model, its pose solved in the configuration it
    /// is in gives it back, and every configuration's answer, polished,
    /// reaches the pose to 1e-9 mm and 1e-9 rad.
    #[test]
    fn fk_ik_round_trip_property(
        m in 0usize..3,
        u in proptest::array::uniform8(0.02f64..0.98),
    ) {
        let (model, configurations) = MODELS[m];
        let chain = load(model);
        let mut q = chain.zero();
        for (i, j) in chain.joints.iter().enumerate() {
            q[i] = j.limits.min + u[i] * (j.limits.max - j.limits.min);
        }
        proptest::prop_assume!(chain.singularity_measure(&q) > 1e-3);
        let ik = IkSolver::for_chain(&chain);
        let target = chain.flange_in_base(&q);
        let config = IkConfig::default();
        let back = ik.solve(&chain, &target, &q, &config).map_err(|e| proptest::test_runner::TestCaseError::fail(e.to_string()))?;
        for (a, b) in back.iter().zip(q.iter()) {
            proptest::prop_assert!((a - b).abs() < 1e-7, "{:?} vs {:?}", back, q);
        }
        let mut sols = empty_solutions();
        proptest::prop_assert_eq!(ik.solve_all(&target, &q, &mut sols), configurations);
        for s in sols.iter().take(configurations) {
            let raw = s.map_err(|e| proptest::test_runner::TestCaseError::fail(format!("{e:?}")))?;
            let free = IkConfig { limit_tolerance: Real::INFINITY, ..config };
            if let Ok(p) = dls(&chain, &target, &raw, &free) {
                let (dp, da) = pose_diff(&chain.flange_in_base(&p), &target);
                proptest::prop_assert!(dp <= 1e-9 && da <= 1e-9, "{} mm {} rad", dp, da);
            }
        }
    }
}
