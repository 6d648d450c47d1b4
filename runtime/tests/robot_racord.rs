//! RACORD: the cartesian level carried out over the axis level on the
//! default cell's PUMA, through a recording axis controller plugged in
//! where the simulated one is.

#[path = "support/robot_common.rs"]
mod robot_common;

use lm::cell::{Cell, CellOptions};
use lm::math::{translat, trsf, Iso3, Real, Rot3, Vec3};
use lm::robot::racord::{AxisError, AxisLimits, CartesianOverAxes, IdealAxes, RacordError};
use lm::robot::{AxisLevel, AxisSample, CartesianLevel, CartesianSample, IkConfig, JointVec};
use robot_common::*;

/// An axis controller of the test's own: records what reaches it and
/// passes it on to the ideal axes.
struct Recorder {
    inner: IdealAxes,
    samples: Vec<AxisSample>,
}

impl AxisLevel for Recorder {
    type Error = AxisError;
    fn axis_limits(&self) -> AxisLimits {
        self.inner.axis_limits()
    }
    fn position(&self) -> JointVec {
        self.inner.position()
    }
    fn send_axes(&mut self, sample: &AxisSample) -> Result<(), AxisError> {
        self.inner.send_axes(sample)?;
        self.samples.push(*sample);
        Ok(())
    }
}

fn puma_controller() -> CartesianOverAxes<Recorder> {
    let cell = Cell::load(&model("cells/default.toml"), &CellOptions::default()).unwrap();
    let puma = cell.robots.into_iter().next().unwrap();
    let limits = IdealAxes::limits_of(&puma.arm, &puma.joint_acceleration);
    CartesianOverAxes {
        axes: Recorder {
            inner: IdealAxes::new(limits, puma.home),
            samples: Vec::new(),
        },
        arm: puma.arm,
        cartesian: puma.cartesian,
        ik: IkConfig::default(),
        period: cell.executive.trajectory_period,
    }
}

#[test]
fn free_segment_is_synchronised_and_within_limits() {
    let mut c = puma_controller();
    let start = c.axes.position();
    let goal =
        translat(&Vec3::new(-150.0, 250.0, -100.0)) * c.cp() * trsf(0.0, 0.0, 0.0, 0.3, 0.2, -0.1);
    c.move_free(&goal, 0.5).unwrap();
    let (dp, da) = pose_diff(&c.cp(), &goal);
    assert!(dp < 1e-9 && da < 1e-9, "{dp} {da}");
    let end = c.axes.position();
    let limits = c.axes.axis_limits();
    let samples = &c.axes.samples;
    assert!(samples.len() > 10);
    let mut previous_velocity = c.arm.chain.zero();
    for s in samples {
        assert!((s.period - 0.02).abs() < 0.02);
        // Every axis is at the same fraction of its way.
        let fractions: Vec<Real> = (0..6)
            .filter(|&i| (end[i] - start[i]).abs() > 1e-6)
            .map(|i| (s.position[i] - start[i]) / (end[i] - start[i]))
            .collect();
        for f in &fractions {
            assert!((f - fractions[0]).abs() < 1e-9, "{fractions:?}");
        }
        for i in 0..6 {
            assert!(
                s.velocity[i].abs() <= 0.5 * limits.speed[i] + 1e-9,
                "axis {i} too fast"
            );
            let accel = (s.velocity[i] - previous_velocity[i]) / s.period;
            assert!(
                accel.abs() <= 0.25 * limits.acceleration[i] * 1.000001 + 1e-9,
                "axis {i}: {accel}"
            );
        }
        previous_velocity = s.velocity;
    }
    assert_eq!(
        samples
            .last()
            .unwrap()
            .velocity
            .iter()
            .map(|v| v.abs())
            .sum::<Real>(),
        0.0
    );
    // The coefficient C makes the motion take T₁/C.
    let slow: Real = samples.iter().map(|s| s.period).sum();
    let mut fast = puma_controller();
    fast.move_free(&goal, 1.0).unwrap();
    let quick: Real = fast.axes.samples.iter().map(|s| s.period).sum();
    assert!((slow - 2.0 * quick).abs() < 1e-9, "{slow} vs 2 × {quick}");
    assert!(matches!(
        c.move_free(&goal, 0.0),
        Err(RacordError::SpeedFactor(_))
    ));
    assert!(matches!(
        c.move_free(&goal, 1.5),
        Err(RacordError::SpeedFactor(_))
    ));
}

#[test]
fn cartesian_samples_give_joint_speeds_matching_the_twist() {
    let mut c = puma_controller();
    let start = c.cp();
    let v = Vec3::new(100.0, -50.0, 30.0);
    let w = Vec3::new(0.0, 0.0, 0.2);
    let dt = 0.02;
    for k in 1..=25 {
        let t = k as Real * dt;
        // CP's origin moves along v, its axes turn about w.
        let pose = Iso3::from_parts(
            (start.translation.vector + v * t).into(),
            Rot3::from_scaled_axis(w * t) * start.rotation,
        );
        let sample = CartesianSample {
            cp_in_station: pose,
            linear_velocity: v,
            angular_velocity: w,
            period: dt,
        };
        c.send_cartesian(&sample).unwrap();
        let q = c.axes.position();
        assert!(pose_diff(&c.cp(), &pose).0 < 1e-9);
        let jac = c.arm.chain.jacobian(&q);
        let qd = c.axes.inner.velocity();
        let mut twist = [0.0; 6];
        for (r, t) in twist.iter_mut().enumerate() {
            *t = (0..6).map(|j| jac[(r, j)] * qd[j]).sum();
        }
        for r in 0..3 {
            assert!((twist[r] - v[r]).abs() < 1e-6, "{twist:?} vs {v}");
            assert!((twist[r + 3] - w[r]).abs() < 1e-9);
        }
    }
    assert_eq!(c.axes.samples.len(), 25);
    assert!(matches!(
        c.send_cartesian(&CartesianSample {
            period: 0.0,
            ..CartesianSample {
                cp_in_station: start,
                linear_velocity: v,
                angular_velocity: w,
                period: 1.0,
            }
        }),
        Err(RacordError::Period(_))
    ));
}

#[test]
fn ideal_axes_refuse_what_the_axes_cannot_do() {
    let c = puma_controller();
    let limits = c.axes.axis_limits();
    let mut axes = IdealAxes::new(limits, c.axes.position());
    let zero = c.arm.chain.zero();
    let mut beyond = axes.position();
    beyond[1] = 4.0;
    let e = axes
        .send_axes(&AxisSample {
            position: beyond,
            velocity: zero,
            period: 0.02,
        })
        .unwrap_err();
    assert_eq!(
        e,
        AxisError::OutOfLimit {
            axis: 1,
            value: 4.0,
            min: limits.min[1],
            max: limits.max[1]
        }
    );
    let mut fast = zero;
    fast[5] = 6.0;
    let e = axes
        .send_axes(&AxisSample {
            position: axes.position(),
            velocity: fast,
            period: 0.02,
        })
        .unwrap_err();
    assert!(matches!(e, AxisError::OverSpeed { axis: 5, .. }));
    let short = JointVec::from_slice(&[0.0; 5]).unwrap();
    let e = axes
        .send_axes(&AxisSample {
            position: short,
            velocity: short,
            period: 0.02,
        })
        .unwrap_err();
    assert_eq!(
        e,
        AxisError::WrongAxisCount {
            expected: 6,
            got: 5
        }
    );
    let e = axes
        .send_axes(&AxisSample {
            position: axes.position(),
            velocity: zero,
            period: -1.0,
        })
        .unwrap_err();
    assert!(matches!(e, AxisError::BadPeriod { .. }));
    // A good sample moves the axes and the clock.
    let mut next = axes.position();
    next[0] += 0.01;
    axes.send_axes(&AxisSample {
        position: next,
        velocity: zero,
        period: 0.02,
    })
    .unwrap();
    assert_eq!(axes.position(), next);
    assert!((axes.time - 0.02).abs() < 1e-15);
}

/// The direct coordinate changer ((θ, θ̇) → CP and its twist) and the
/// inverse one (CP and twist → (θ, θ̇)) undo each other on every model,
/// placed off the STATION origin and turned.
#[test]
fn coordinate_changers_are_inverse() {
    use lm::robot::arm::Arm;
    for model in [
        "puma560/puma560.urdf",
        "scara/scara.urdf",
        "gantry/gantry.urdf",
    ] {
        let chain = load(model);
        let arm = Arm::new(
            chain,
            trsf(300.0, -100.0, 50.0, 0.4, 0.1, -0.2),
            trsf(0.0, 0.0, 80.0, 0.0, 0.0, 0.0),
        );
        let mut rng = Rng(21);
        let config = IkConfig::default();
        for _ in 0..100 {
            let q = random_q(&arm.chain, &mut rng, 0.05);
            if arm.chain.singularity_measure(&q) < 1e-2 {
                continue;
            }
            let mut qd = arm.chain.zero();
            for v in qd.iter_mut() {
                *v = rng.uniform(-1.0, 1.0);
            }
            let (cp, v, w) = arm.cp_state(&q, &qd);
            let (q2, qd2) = arm.joint_state_for_cp(&cp, &v, &w, &q, &config).unwrap();
            for i in 0..q.len() {
                assert!((q2[i] - q[i]).abs() < 1e-8, "{model}: q {q:?} vs {q2:?}");
                assert!(
                    (qd2[i] - qd[i]).abs() < 1e-6,
                    "{model}: qd {qd:?} vs {qd2:?}"
                );
            }
            // The twist is CP's: its origin's velocity by finite differences.
            let h = 1e-6;
            let mut qp = q;
            for i in 0..q.len() {
                qp[i] += qd[i] * h;
            }
            let dp = (arm.cp_in_station(&qp).translation.vector - cp.translation.vector) / h;
            assert!(
                (dp - v).norm() < 1e-3 * (1.0 + v.norm()),
                "{model}: {dp} vs {v}"
            );
        }
    }
}
