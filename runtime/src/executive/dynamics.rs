//! Dynamic checks of every trajectory sample (thesis ch. 3 §10, dynamic
//! anticipation's model): joint position, speed, acceleration and the RNEA
//! torques against the URDF efforts.

use super::*;

impl Executive {
    /// Joint position, speed, acceleration and torque limits of one sample;
    /// `known_tau`: its RNEA torques when planning computed them already
    /// (a checked path sample).
    pub(super) fn check_sample(
        &mut self,
        robot: usize,
        states: &[State],
        known_tau: Option<JointVec>,
    ) -> Result<(), MotionError> {
        let rs = &mut self.robots[robot];
        let rid = robot as u32 + 1;
        let n = states.len();
        // the slices cut to the joints once: no bound check per joint
        let joints = &rs.arm.chain.joints[..n];
        let rates = &rs.limits[..n];
        // A path sample's own state (`known_tau`: its set point is the
        // planned sample exactly) had its positions checked when the path
        // was planned with these very bounds (check_path_sample: the same
        // slack, the same comparisons, the same values): that check could
        // not fail, so it is left out. Its rates are checked again: the
        // ratios are the report's, and they are divisions, not the
        // planner's products.
        let planned = known_tau.is_some();
        for (j, ((s, joint), l)) in states.iter().zip(joints).zip(rates).enumerate() {
            let lim = &joint.limits;
            let slack = || LIMIT_SLACK * (1.0 + lim.max.abs().max(lim.min.abs()).min(1e12));
            if !planned && (s.pos < lim.min - slack() || s.pos > lim.max + slack()) {
                return Err(MotionError::JointLimit {
                    joint: rs.joint_ref(rid, j),
                    value: s.pos,
                    min: lim.min,
                    max: lim.max,
                });
            }
            let vr = s.vel.abs() / l.velocity;
            let ar = s.acc.abs() / l.acceleration;
            if vr > 1.0 + LIMIT_SLACK {
                return Err(MotionError::JointRate {
                    joint: rs.joint_ref(rid, j),
                    what: Quantity::Speed,
                    value: s.vel.abs(),
                    limit: l.velocity,
                });
            }
            if ar > 1.0 + LIMIT_SLACK {
                return Err(MotionError::JointRate {
                    joint: rs.joint_ref(rid, j),
                    what: Quantity::Acceleration,
                    value: s.acc.abs(),
                    limit: l.acceleration,
                });
            }
            rs.max_speed_ratio = rs.max_speed_ratio.max(vr);
            rs.max_acc_ratio = rs.max_acc_ratio.max(ar);
        }
        let tau = match known_tau {
            Some(tau) => tau,
            None => {
                let mut q = [0.0; MAX_JOINTS];
                let mut qd = [0.0; MAX_JOINTS];
                let mut qdd = [0.0; MAX_JOINTS];
                for (j, s) in states.iter().enumerate() {
                    q[j] = s.pos;
                    qd[j] = s.vel;
                    qdd[j] = s.acc;
                }
                rs.arm.chain.inverse_dynamics(
                    &q[..n],
                    &qd[..n],
                    &qdd[..n],
                    &rs.arm.gravity_in_base(),
                    &mut self.ws,
                )
            }
        };
        for (peak, &t) in rs.peak_torque.iter_mut().zip(tau.iter()) {
            *peak = peak.max(t.abs());
        }
        // A path sample's own torques (`known_tau`) were checked against
        // these very limits when the path was planned (check_path_sample in
        // joint_path.rs: the same values, the same comparison, and a chain's
        // efforts never change): the check could not fail, so it is left out.
        if known_tau.is_some() {
            return Ok(());
        }
        // the effort limits by joint index (the chain's check names the
        // joint only by its URDF name)
        for (j, (joint, &effort)) in rs.arm.chain.joints.iter().zip(tau.iter()).enumerate() {
            if let Some(limit) = joint.limits.effort {
                if effort.abs() > limit {
                    return Err(MotionError::JointRate {
                        joint: rs.joint_ref(rid, j),
                        what: Quantity::Torque,
                        value: effort.abs(),
                        limit,
                    });
                }
            }
        }
        Ok(())
    }
}
