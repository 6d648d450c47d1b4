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
        let mut q = [0.0; MAX_JOINTS];
        let mut qd = [0.0; MAX_JOINTS];
        let mut qdd = [0.0; MAX_JOINTS];
        for (j, s) in states.iter().enumerate() {
            let lim = &rs.arm.chain.joints[j].limits;
            let slack = LIMIT_SLACK * (1.0 + lim.max.abs().max(lim.min.abs()).min(1e12));
            if s.pos < lim.min - slack || s.pos > lim.max + slack {
                return Err(MotionError::JointLimit {
                    joint: rs.joint_ref(rid, j),
                    value: s.pos,
                    min: lim.min,
                    max: lim.max,
                });
            }
            let l = rs.limits[j];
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
            q[j] = s.pos;
            qd[j] = s.vel;
            qdd[j] = s.acc;
        }
        let n = states.len();
        let tau = match known_tau {
            Some(tau) => tau,
            None => rs.arm.chain.inverse_dynamics(
                &q[..n],
                &qd[..n],
                &qdd[..n],
                &rs.arm.gravity_in_base(),
                &mut self.ws,
            ),
        };
        for (j, &t) in tau.iter().enumerate() {
            rs.peak_torque[j] = rs.peak_torque[j].max(t.abs());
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
