//! Dynamic checks of every trajectory sample (thesis ch. 3 §10, dynamic
//! anticipation's model): joint position, speed, acceleration and the RNEA
//! torques against the URDF efforts.

use super::*;

impl Executive {
    /// Joint position, speed, acceleration and torque limits of one sample.
    pub(super) fn check_sample(
        &mut self,
        robot: usize,
        states: &[State],
        line: u32,
    ) -> Result<(), ErrorKind> {
        let _ = line;
        let rs = &mut self.robots[robot];
        let rid = robot as u32 + 1;
        let mut q = [0.0; MAX_JOINTS];
        let mut qd = [0.0; MAX_JOINTS];
        let mut qdd = [0.0; MAX_JOINTS];
        for (j, s) in states.iter().enumerate() {
            let lim = &rs.arm.chain.joints[j].limits;
            let slack = LIMIT_SLACK * (1.0 + lim.max.abs().max(lim.min.abs()).min(1e12));
            if s.pos < lim.min - slack || s.pos > lim.max + slack {
                return Err(ErrorKind::JointLimit {
                    robot: rid,
                    joint: j + 1,
                    value: s.pos,
                    min: lim.min,
                    max: lim.max,
                });
            }
            let l = rs.limits[j];
            let vr = s.vel.abs() / l.velocity;
            let ar = s.acc.abs() / l.acceleration;
            if vr > 1.0 + LIMIT_SLACK {
                return Err(ErrorKind::JointRate {
                    robot: rid,
                    joint: j + 1,
                    what: "speed",
                    value: s.vel.abs(),
                    limit: l.velocity,
                });
            }
            if ar > 1.0 + LIMIT_SLACK {
                return Err(ErrorKind::JointRate {
                    robot: rid,
                    joint: j + 1,
                    what: "acceleration",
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
        let tau = rs.arm.chain.inverse_dynamics(
            &q[..n],
            &qd[..n],
            &qdd[..n],
            &rs.arm.gravity_in_base(),
            &mut self.ws,
        );
        for (j, &t) in tau.iter().enumerate() {
            rs.peak_torque[j] = rs.peak_torque[j].max(t.abs());
        }
        rs.arm.chain.check_efforts(&tau).map_err(|e| match e {
            DynamicsError::EffortLimit {
                joint,
                effort,
                limit,
                ..
            } => {
                let k = rs
                    .arm
                    .chain
                    .joints
                    .iter()
                    .position(|j| j.name == joint)
                    .unwrap_or(0);
                ErrorKind::JointRate {
                    robot: rid,
                    joint: k + 1,
                    what: "torque",
                    value: effort.abs(),
                    limit,
                }
            }
            other => motion_err("DEPLACER", other.to_string()),
        })
    }
}
